/* flowfield.h — read the velocity field of one snapshot back from a chemopost
 * run file (the layout of driver/README.md: root attributes cells [3], dx,
 * origin [3], size [3]; /fields/NNNNNN/u [nz][ny][nx][3] in m/s with the
 * group attributes time and step; /fields/NNNNNN is an external link to the
 * snapshot file PREFIX.fields/NNNNNN.h5, followed by HDF5, or, in older or
 * hand-made files, a group of the run file).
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
#include "rft.h"

typedef struct {
    int n[3];           /* cells along x, y, z (root attribute cells)          */
    double dx;          /* m                                                   */
    double origin[3];   /* m, the chamber corner                              */
    long snapshot;      /* the snapshot read (NNNNNN)                          */
    long n_snapshots;   /* snapshots in the file                               */
    long *ids;          /* their numbers NNNNNN, ascending (n_snapshots; a
                           restart that left a damaged snapshot out leaves a gap) */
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

/* ---- the time-dependent flow: every snapshot of a run file, in time --------
 *
 * u(x, t) is linear in t between the two snapshots around t, each sampled
 * trilinearly in space (cp_rft_flow_grid, no-slip walls):
 *     u(x, t) = u_k(x) + w (u_{k+1}(x) - u_k(x)),  w = (t - t_k)/(t_{k+1} - t_k),
 * so a flow that is linear in time between snapshots is reproduced exactly
 * and two equal snapshots give exactly their flow. Two snapshots are held in
 * memory; the next pair is read when t passes t_{k+1} (forward or backward).
 */
typedef struct {
    char *path;
    long n;             /* snapshots in the file, all of them                 */
    long *ids;          /* their numbers, ascending (gaps allowed: the flow is
                           linear in time across a snapshot left out)         */
    double *times;      /* s, their time attributes, strictly increasing      */
    double u_max;       /* largest |u| over every cell of every snapshot      */
    double u_max_time;  /* s, the snapshot where it occurs                    */
    long k;             /* the loaded pair is (k, k+1); -1: none              */
    double w;           /* weight of snapshot k+1 at the current time         */
    double t;           /* the current time, s                                */
    cp_flowfield a, b;  /* snapshots k and k+1                                */
    cp_rft_grid ga, gb; /* their grids                                        */
} cp_flowseq;

/* Open the run file path as a sequence: reads every snapshot once (each
 * checked as by cp_flowfield_read), then holds the first two at t = t_0.
 * Errors: CP_ERR_IO as cp_flowfield_read (the message names the snapshot),
 * and also if the file has fewer than two snapshots, a snapshot without a
 * time attribute, or times that do not increase; CP_ERR_NOMEM. On error *s
 * holds nothing. */
cp_status cp_flowseq_open(const char *path, cp_flowseq *s, cp_msg *msg);

/* Set the time to t, t_0 <= t <= t_{n-1} (a bound within 1e-9 of the span
 * is taken as the bound), reading the snapshot pair around t if it changes.
 * Errors: CP_ERR_PARAM naming t and the span, CP_ERR_IO / CP_ERR_NOMEM from
 * the read (the file changed since cp_flowseq_open). */
cp_status cp_flowseq_set_time(cp_flowseq *s, double t, cp_msg *msg);

/* u(x, t) at the current time: a cp_rft_flow_fn, ctx = the cp_flowseq. */
void cp_flowseq_sample(void *ctx, const double x[3], double u[3]);

/* Free everything and zero *s (safe on a zeroed struct). */
void cp_flowseq_free(cp_flowseq *s);

#endif /* CP_FLOWFIELD_H */
