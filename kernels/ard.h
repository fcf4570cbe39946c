/* ard.h — advection-reaction-diffusion of M dissolved species (FTCS).
 *
 * Lattice units, as the LBM (lbm.h): dx = 1, time in LBM steps, cell (x,y,z)
 * at index c = x + nx*(y + ny*z), walls on cell faces, per-axis periodic
 * flags. Each species j has a diffusivity D_j and a buoyancy coefficient
 * gb_j = g rho0 beta_j (already in lattice force units per unit
 * concentration), one concentration field and, when asked for, one per-cell
 * source field.
 *
 * Scheme (explicit Euler in time, conservative finite volumes in space):
 *   C'_c = C_c + dt * [ sum_faces (F_in - F_out) ] + dt * S_c,
 * and on the face between cells a and b = a + e_k (k = x, y, z):
 *   F_ab = u_f (C_a + C_b)/2 - D (C_b - C_a),   u_f = (u_k,a + u_k,b)/2,
 * the central advective flux with the face velocity (mean of the two LBM
 * cell velocities) and the central diffusive flux. A wall face carries zero
 * flux (n . grad C = 0 and u = 0: paper eq. (6)). Each face flux is one
 * inline expression with the operands in the same order on both sides, so
 * the two neighbours see bitwise the same number and the total changes only
 * by the round-off of the per-cell sums (and by the sources).
 *
 * Positivity: for D dt <= 1/6 and cell Peclet |u_k|/D <= 2 every neighbour
 * weight of the update is >= 0, so transport alone keeps C >= 0 (up to the
 * small compressibility of the LBM velocity). Sinks are limited: see
 * cp_ard_step.
 *
 * Threading: every kernel work-shares rows (y, z) with the same static
 * partition as the LBM sweeps (thread t of nt gets rows [R t/nt, R (t+1)/nt)),
 * computed from omp_get_thread_num(), so it can be called by all threads
 * inside one long-lived parallel region, or serially outside one. No result
 * depends on the number of threads (no thread-order reductions).
 */
#ifndef CP_ARD_H
#define CP_ARD_H

#include "cp_common.h"

#define CP_ARD_MAX_SPECIES 4

/* Limits used by the checks. */
#define CP_ARD_DIFF_MAX (1.0 / 6.0) /* 3-D FTCS: D dt / dx^2 <= 1/6            */
#define CP_ARD_PECLET_MAX 2.0       /* central flux: |u_k| dx / D <= 2         */
/* Reaction step: the fraction of a cell's content a sink removes in one
 * step, r dt / (C dx^3). Explicit Euler of a first-order decay has a decay
 * factor 1 - x per step instead of exp(-x): the rate is wrong by about x/2
 * relative, so x <= 0.1 keeps that error under 5 % and far from the
 * positivity limit x = 1. */
#define CP_ARD_REACT_FRAC_MAX 0.1

typedef struct {
    const char *name;    /* for messages ("H2O2"); NULL -> "species j"      */
    double D;            /* diffusivity, lattice units (dx^2 per step), >= 0 */
    double g_beta;       /* gb_j = g rho0 beta_j, lattice units             */
    double c0;           /* uniform initial concentration (when init NULL)  */
    const cp_real *init; /* or an initial field of nx*ny*nz values (copied) */
    int use_source;      /* 1: allocate the per-cell source field src[j]    */
} cp_ard_species;

typedef struct {
    int nx, ny, nz;      /* must match the LBM the velocities come from     */
    int periodic[3];     /* 1 periodic, 0 walls on both faces of the axis   */
    double dt;           /* chemistry step in LBM steps (1; k if sub-cycled) */
    int nspecies;        /* M, 0 .. CP_ARD_MAX_SPECIES                       */
    cp_ard_species sp[CP_ARD_MAX_SPECIES];
} cp_ard_params;

typedef struct cp_ard {
    int nx, ny, nz;
    int periodic[3];
    size_t ncells, nrows; /* nx*ny*nz and ny*nz                             */
    double dt;
    int nspecies;
    double D[CP_ARD_MAX_SPECIES], g_beta[CP_ARD_MAX_SPECIES];
    char name[CP_ARD_MAX_SPECIES][32];
    cp_real *c[CP_ARD_MAX_SPECIES];      /* concentration at the current step */
    cp_real *c_next[CP_ARD_MAX_SPECIES]; /* FTCS target, swapped with c     */
    cp_real *src[CP_ARD_MAX_SPECIES];    /* source rate per cell, or NULL   */
    double *rowsum;       /* nspecies * nrows scratch for fixed-order means */
    /* per-thread face-flux scratch of the FTCS sweep (each face flux is
     * computed once and reused by its second cell): nscratch threads'
     * worth, scratch_stride elements each; threads beyond nscratch, or
     * reuse_fluxes = 0, recompute both sides (bitwise the same result) */
    cp_real *scratch;
    int nscratch;
    size_t scratch_stride;
    size_t block_rows;    /* rows per y-block of the sweep                  */
    int reuse_fluxes;     /* 1 (default): use the scratch                   */
    int prefetch;         /* 1: fields beyond the caches (>= 4 MB each): the
                           * aligned vector row loop with software prefetch
                           * (ard.c, ftcs_row_vext); same bits either way   */
    double mean[CP_ARD_MAX_SPECIES]; /* <C_j> used by the last buoyancy call */
    long step;            /* FTCS steps taken                               */
} cp_ard;

/* Defaults: 1x1x1 periodic, dt = 1, no species. */
void cp_ard_params_default(cp_ard_params *p);

/* Create the species fields. Checks sizes, flags, dt > 0, D >= 0, initial
 * values finite and >= 0, and the diffusion number of every species
 * (cp_ard_check_diffusion). Allocates 2 (+1 with a source) 64-byte aligned
 * arrays per species, first-touched with the kernels' row partition; M = 0
 * allocates no field. Errors: CP_ERR_PARAM, CP_ERR_UNSTABLE, CP_ERR_NOMEM,
 * each with a message naming the value and the limit. */
cp_status cp_ard_create(cp_ard **out, const cp_ard_params *p, cp_msg *msg);

/* Free everything and set *a = NULL. Safe on NULL. */
void cp_ard_destroy(cp_ard **a);

/* D dt / dx^2 <= 1/6 (dx = 1). Refusal names the species, the value, the
 * limit, the largest dt and the largest D that pass. */
cp_status cp_ard_check_diffusion(const char *name, double D, double dt,
                                 cp_msg *msg);

/* Cell Peclet |u| dx / D <= 2 for every species, given the largest velocity
 * component umax (lattice units). Refusal names the species, Pe, the limit,
 * the smallest D and the largest |u| that pass. CP_ERR_UNSTABLE. */
cp_status cp_ard_check_peclet(const cp_ard *a, double umax, cp_msg *msg);

/* Run-time form: umax = max over cells and axes of |u_k| of the given
 * fields (NULL fields count as 0), then cp_ard_check_peclet. Serial. */
cp_status cp_ard_check_flow(const cp_ard *a, const cp_real *ux,
                            const cp_real *uy, const cp_real *uz, cp_msg *msg);

/* Fraction of a cell's content that a sink of `rate` (amount per unit time
 * removed from the cell) takes in one step: rate dt / (conc * cell_volume).
 * Returns +inf for conc <= 0 and rate > 0. */
double cp_ard_reaction_fraction(double rate, double conc, double dt,
                                double cell_volume);

/* Refuse a reaction step whose fraction exceeds CP_ARD_REACT_FRAC_MAX; the
 * message names the fraction, the limit and the largest dt that passes.
 * For Michaelis-Menten r = r_m C/(K_M + C) the worst case is C -> 0: pass
 * rate = r_m and conc = K_M. Cell volume dx^3 = 1 in lattice units. */
cp_status cp_ard_check_reaction(const char *name, double rate, double conc,
                                double dt, cp_msg *msg);

/* One FTCS step of every species with the cell velocities ux/uy/uz (the LBM
 * moments, ncells each; all three NULL: diffusion only). Reads c[j] and
 * src[j], writes c_next[j], then swaps c and c_next and increments step.
 *
 * Sources: src[j][c] is a rate (amount per unit volume per unit time,
 * negative = sink) added as dt * src. The caller fills it (zero it first
 * each step); the kernel does not clear it.
 * Positivity limit: where C + dt * (transport + src) < 0 the new C is set
 * to 0 and src[j][c] is OVERWRITTEN with the rate actually applied,
 * -C_transport/dt (its magnitude is smaller than requested). So after the
 * step, dt * src[j] is exactly what was added per cell, and
 * cp_ard_source_total() is the amount actually added (negative: removed):
 * the enzyme code can scale its product by applied/requested. Species
 * without a source are clamped at 0 too; with the checks met that never
 * fires (transport is monotone), and if it does the total shows it.
 *
 * Work-shared over rows; ends with a barrier, then one thread swaps the
 * buffers (omp single, implied barrier): call it from all threads of a
 * parallel region or serially. Each face flux is computed once, using
 * per-thread scratch allocated at create for omp_get_max_threads()
 * threads; a larger team still gives the same bits, only its extra threads
 * run the slower two-sided sweep.
 *
 * Float builds: C is stored in 24 bits, so a per-step change below half an
 * ulp of C rounds away (systematically, not randomly, in a quasi-steady
 * flow: see test_ard_conservation). For long runs with small gradients use
 * CP_REAL=double (or a future shifted storage C - C_ref). */
void cp_ard_step(cp_ard *a, const cp_real *ux, const cp_real *uy,
                 const cp_real *uz);

/* nsteps of cp_ard_step with frozen velocities inside one parallel region
 * (benchmarks, tests). */
void cp_ard_run(cp_ard *a, const cp_real *ux, const cp_real *uy,
                const cp_real *uz, long nsteps);

/* Add the solutal buoyancy of the current C to the z force density:
 *   fz_c += -sum_j gb_j (C_j,c - <C_j>),       (x and y get nothing)
 * the paper's F_b = g rho0 sum_j beta_j C_j with g = -|g| z-hat and the
 * hydrostatic part rho0 g sum_j beta_j <C_j> removed (same physics in a
 * closed box; it is balanced by pressure alone). Sign: z points up, away
 * from gravity; gb_j > 0 when species j makes the fluid denser. With CAT the
 * fuel H2O2 is denser than its products (gb > 0): near the post the fuel is
 * depleted, C < <C>, so fz > 0 there: the lighter fluid rises.
 * <C_j> is the volume mean summed in a fixed order (per row, rows in order),
 * stored in a->mean[j]. ADDS to fz (the caller zeroes it, then adds IB).
 * Work-shared over rows, with barriers: all threads or serial. */
void cp_ard_add_buoyancy(cp_ard *a, cp_real *fz);

/* Set the whole force field in one pass: fx = body[0], fy = body[1],
 * fz = body[2] + the buoyancy of cp_ard_add_buoyancy (the same means, the
 * same species order). The coupled step calls it before spreading the IB
 * forces on top, instead of zeroing three arrays and adding the buoyancy in
 * a second pass over fz. With no species it only sets the constant body
 * force. fx = fy = NULL: only fz is set (the coupled step then resets fx
 * and fy where the last IB spread wrote, cp_ib_footprint_fill).
 * clear_sources = 1 also zeroes every source field (before the
 * enzymes spread this step's rates): the same rows, no pass or barrier of its
 * own, after the pass's first barrier (a thread may still be reading them
 * when the others enter). Work-shared over rows, ends with a barrier: all threads or serial. */
void cp_ard_set_force(cp_ard *a, const double body[3], cp_real *fx, cp_real *fy,
                      cp_real *fz, int clear_sources);

/* Prefetch for writing (a hint) the next FTCS step's target rows at the
 * ends of this thread's rows: they held C two steps ago and the
 * neighbouring threads read them then (cp_lbm_claim_moments explains why).
 * Every thread, no barrier, between the last cp_ard_step and the next. */
void cp_ard_claim_next(const cp_ard *a);

/* Total amount sum_c C_j,c (dx^3 = 1), summed in a fixed order. Serial. */
double cp_ard_total(const cp_ard *a, int j);

/* dt * sum_c src[j][c]: after a step, the amount the sources actually added
 * (sinks negative), fixed order. 0 without a source field. Serial. */
double cp_ard_source_total(const cp_ard *a, int j);

/* Fill c (nx*ny*nz) with base + peak * exp(-|r - r0|^2 / (2 sigma^2)),
 * r the cell centres (x + 1/2, y + 1/2, z + 1/2), summed over periodic
 * images on periodic axes (enough images for the tail to be below 1e-16
 * relative). Serial. */
void cp_ard_fill_gaussian(cp_real *restrict c, int nx, int ny, int nz,
                          const int periodic[3], const double r0[3],
                          double sigma, double peak, double base);

/* Bytes per cell-species update of cp_ard_step (performance model): read
 * C, write C_new, read src when present, and the three velocity fields once
 * per cell shared by all species (write-allocate of C_new not counted).
 * With sources on some species only, the average over species. */
double cp_ard_bytes_per_update(const cp_ard *a, int with_velocity);

#endif /* CP_ARD_H */
