/* flowfield.h — read the velocity field of one snapshot back from a chemopost
 * run file (the layout of driver/README.md: root attributes cells [3], dx,
 * origin [3], size [3]; /fields/NNNNNN/u [nz][ny][nx][3] in m/s with the
 * group attributes time and step).
 *
 * Used by `chemopost rft` to drive the RFT filament (kernels/rft.h) with a
 * simulated flow. Everything read is checked: a file that is not HDF5, is
 * truncated or damaged, lacks the root attributes or the snapshot, or whose u
 * has another shape than the root attributes say, or non-finite values, is
 * refused with CP_ERR_IO and a sentence naming the file and the reason.
 */
#ifndef CP_FLOWFIELD_H
#define CP_FLOWFIELD_H

#include "cp_common.h"

typedef struct {
    int n[3];           /* cells along x, y, z (root attribute cells)          */
    double dx;          /* m                                                   */
    double origin[3];   /* m, the chamber corner                              */
    long snapshot;      /* the snapshot read (NNNNNN)                          */
    long n_snapshots;   /* snapshots in the file                               */
    double time;        /* s, its time attribute (NaN if absent)               */
    long step;          /* its step attribute (-1 if absent)                   */
    double u_max;       /* largest |u| over the cells, m/s                     */
    double *ux, *uy, *uz; /* SoA, nx*ny*nz each, cell i + nx (j + ny k), m/s  */
} cp_flowfield;

/* Read snapshot `snapshot` (0, 1, ...; -1 = the last one) of the run file
 * path into *f (zeroed first; free with cp_flowfield_free). Errors:
 * CP_ERR_IO (unreadable, not HDF5, truncated or damaged, wrong layout, no such
 * snapshot — the message lists how many there are), CP_ERR_NOMEM. On error
 * *f holds no memory. */
cp_status cp_flowfield_read(const char *path, long snapshot, cp_flowfield *f, cp_msg *msg);

/* Free the arrays and zero *f (safe on a zeroed struct). */
void cp_flowfield_free(cp_flowfield *f);

#endif /* CP_FLOWFIELD_H */
