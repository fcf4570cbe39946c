/* ib.h — immersed boundary: interpolate grid fields to beads, spread bead
 * quantities onto the grid, with one of the delta kernels of delta.h.
 *
 * Coordinates: lattice units, origin on the wall face (or the low face of
 * cell 0 on a periodic axis): cell (i, j, k) has its centre at
 * (i + 0.5, j + 0.5, k + 0.5) and linear index i + nx*(j + ny*k), as in
 * lbm.h. Bead positions, forces and interpolated values are double (the
 * mechanics needs them); grid fields are cp_real.
 *
 * Use: create once at setup (this allocates every buffer; nothing is
 * allocated later), then each time step
 *   cp_ib_set_positions()   stencils (1-D weights per axis) and tile bins;
 *   cp_ib_interp_vec/_scalar   read-only, parallel over beads;
 *   cp_ib_spread_vec/_scalar   tiled, colour by colour, bitwise identical
 *                              for any thread count.
 * Interpolation and spreading with the same positions use the same stored
 * weights, so they are exact adjoints: <spread(F), u> = <F, interp(u)>.
 * The scalar versions serve the chemistry (a concentration interpolated at a
 * bead, a reaction sink spread from it) with the same kernel.
 *
 * Spreading ACCUMULATES: it adds onto whatever the field holds (buoyancy, the
 * force of another object); the caller zeroes the field when it wants only
 * the spread quantity. Lattice units make the spread value per cell a
 * density: a bead force F becomes force density F*phi per unit volume.
 *
 * Threads: every routine work-shares with orphaned "omp for"/"omp single"
 * constructs, so it can be called by all threads of an enclosing parallel
 * region (like cp_lbm_sweep) or serially outside one. Each ends with a
 * barrier. The spreads and the interpolation at selected beads also have
 * _alone twins for ONE thread (e.g. inside an "omp single" that holds a
 * whole phase), and the bead update has _span pieces for one thread's share
 * of the beads: plain loops, no work-sharing, no barrier, the same result
 * bit for bit. For the paper's scenes (tens of beads) the barriers cost more
 * than the work, so the coupled step runs its IB and posts phases alone
 * below a number of beads (step.h).
 *
 * Tiles are at least the kernel width wide and processed in up to 2x2x2
 * colours, so no two threads write one cell within a colour; within a
 * tile beads are added in increasing index order and colours and tiles in a
 * fixed order, which fixes the order of additions into every cell.
 */
#ifndef CP_IB_H
#define CP_IB_H

#include "cp_common.h"

typedef enum {
    CP_IB_PESKIN4 = 0, /* default */
    CP_IB_ROMA3 = 1,
    CP_IB_LINEAR2 = 2
} cp_ib_kernel;

/* Kernel by name: "peskin4", "roma3" or "linear2" (NULL or "" -> peskin4).
 * Errors: CP_ERR_PARAM naming the unknown name and the valid ones. */
cp_status cp_ib_kernel_from_name(const char *name, cp_ib_kernel *k, cp_msg *msg);
const char *cp_ib_kernel_name(cp_ib_kernel k);
/* Support width in cells per axis (4, 3, 2). */
int cp_ib_kernel_width(cp_ib_kernel k);

typedef struct {
    int nx, ny, nz;     /* grid cells per axis, as the lattice            */
    int periodic[3];    /* 1: periodic axis, 0: walls on both faces        */
    cp_ib_kernel kernel;
    long max_beads;     /* capacity: set_positions refuses more            */
    int tile;           /* tile edge in cells (0 -> 8; raised to width)     */
    long slab_below;    /* below this many beads the team spreads by slabs
                           (each thread adds all beads into its own planes:
                           one barrier instead of one per colour, which
                           cost more than the work; < 0 -> 256; same
                           result bit for bit)                             */
} cp_ib_params;

void cp_ib_params_default(cp_ib_params *p);

typedef struct cp_ib cp_ib;

/* Create the IB object: validates sizes, builds the tiling and colours and
 * allocates stencil and bin buffers for max_beads beads.
 * Errors: CP_ERR_PARAM (sizes, kernel), CP_ERR_NOMEM. */
cp_status cp_ib_create(cp_ib **out, const cp_ib_params *p, cp_msg *msg);

/* Free and set *ib = NULL. Safe on NULL. */
void cp_ib_destroy(cp_ib **ib);

/* Bind nb bead positions (SoA x, y, z; lattice units as above): computes the
 * stencil of every bead and bins beads into tiles (stable counting sort).
 * Positions on a periodic axis may lie anywhere (they are wrapped); on a wall
 * axis they are clamped to [0, n] for the stencil. The arrays are read only
 * here. Work-shared; all threads of a team must call it with the same
 * arguments and get the same status.
 * Errors: CP_ERR_PARAM if nb > max_beads or nb < 0, CP_ERR_UNSTABLE if a
 * position is not finite (a blown-up run; the bead is then ignored). */
cp_status cp_ib_set_positions(cp_ib *ib, long nb, const double *restrict x,
                              const double *restrict y,
                              const double *restrict z);

/* Number of beads bound by the last set_positions. */
long cp_ib_nbeads(const cp_ib *ib);

/* The _alone twins (see "Threads" above): called by one thread, no barrier. */
void cp_ib_interp_scalar_some_alone(const cp_ib *ib, const cp_real *restrict field,
                                    long n, const long *beads, double *restrict out);
/* Pieces of a bead update fused per bead (interpolate, move, re-stencil;
 * coupled step): one thread's share [b0, b1) of the bound beads, in bead
 * order, no work-sharing, no barrier. cp_ib_interp_vec_span reads the
 * stencils of the last binding; cp_ib_stencil_span overwrites those of
 * [b0, b1) from new positions (arrays of all beads); once every thread has
 * written its stencils (a barrier), ONE thread calls cp_ib_bin(ib, nb) to
 * rebuild the tile bins. Together: cp_ib_set_positions, bit for bit.
 * cp_ib_bin errors as cp_ib_set_positions. */
void cp_ib_interp_vec_span(const cp_ib *ib, long b0, long b1, const cp_real *restrict fx,
                           const cp_real *restrict fy, const cp_real *restrict fz,
                           double *restrict ox, double *restrict oy, double *restrict oz);
void cp_ib_stencil_span(cp_ib *ib, long b0, long b1, const double *restrict x,
                        const double *restrict y, const double *restrict z);
cp_status cp_ib_bin(cp_ib *ib, long nb);
void cp_ib_spread_scalar_alone(const cp_ib *ib, const double *restrict val,
                               cp_real *restrict field);
void cp_ib_spread_vec_alone(const cp_ib *ib, const double *restrict vx,
                            const double *restrict vy, const double *restrict vz,
                            cp_real *restrict fx, cp_real *restrict fy,
                            cp_real *restrict fz);

/* The cells a spread of the current binding adds into, kept across a
 * rebinding: cp_ib_footprint_save copies the bound beads' stencils (cell
 * indices only); cp_ib_footprint_fill sets f[c] = value at every cell of
 * the saved stencils (a superset of what the spread changed: beads with a
 * zero value are skipped by the spread, not here). The coupled step resets
 * fx, fy this way instead of rewriting them whole. One thread, no barrier. */
void cp_ib_footprint_save(cp_ib *ib);
void cp_ib_footprint_fill(const cp_ib *ib, cp_real *restrict f, cp_real value);

/* out[b] = sum_c phi_b(c) field[c] for every bound bead b. Read-only on the
 * field; parallel over beads. */
void cp_ib_interp_scalar(const cp_ib *ib, const cp_real *restrict field,
                         double *restrict out);

/* The same for the n bound beads beads[] only (e.g. the coated beads of the
 * enzymes); out[beads[k]] is written, the other entries are left alone. */
void cp_ib_interp_scalar_some(const cp_ib *ib, const cp_real *restrict field, long n,
                              const long *beads, double *restrict out);

/* The same for three components (e.g. the fluid velocity ux, uy, uz). */
void cp_ib_interp_vec(const cp_ib *ib, const cp_real *restrict fx,
                      const cp_real *restrict fy, const cp_real *restrict fz,
                      double *restrict ox, double *restrict oy,
                      double *restrict oz);

/* field[c] += sum_b phi_b(c) val[b] (accumulates; see above). Tiled,
 * bitwise identical for any thread count. Beads whose value is zero (every
 * component, for the vector form) are skipped: they would add nothing. */
void cp_ib_spread_scalar(const cp_ib *ib, const double *restrict val,
                         cp_real *restrict field);

/* The same for three components (bead forces onto the lattice force field). */
void cp_ib_spread_vec(const cp_ib *ib, const double *restrict vx,
                      const double *restrict vy, const double *restrict vz,
                      cp_real *restrict fx, cp_real *restrict fy,
                      cp_real *restrict fz);

/* Tiling facts, for tests and the benchmark's report. */
void cp_ib_tiling(const cp_ib *ib, int ntiles[3], int *ncolours);

/* Bytes of grid and bead data touched per bead by one vector spread or
 * interpolation (performance model: width^3 cells x 3 components read and,
 * for spread, written, plus the bead's stencil). */
double cp_ib_bytes_per_bead(const cp_ib *ib, int spread);

#endif /* CP_IB_H */
