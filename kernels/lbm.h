/* lbm.h — D3Q19 lattice Boltzmann in structure-of-arrays layout, AA pattern.
 *
 * Lattice units throughout (dx = dt = 1, rho0 = 1). Cell (x, y, z) has linear
 * index  c = x + nx*(y + ny*z); every per-cell array below uses that index.
 * Walls lie on cell faces: a 40 x 40 x 10 box with walls has 16 000 fluid
 * cells and its walls at x = -1/2 and x = 39.5 (cell centres at x + 1/2 in a
 * coordinate whose origin is the wall).
 *
 * Storage: populations are stored shifted, g_i = f_i - w_i, one 64-byte
 * aligned array per direction (f[i] below). The stride between directions is
 * padded so that the 19 arrays do not alias in the caches.
 *
 * AA pattern (Bailey et al. 2009): one population array, no copy.
 *   even step (parity 0): cell x reads its own slots f[i][x], writes the
 *                         post-collision value of direction i to f[opp i][x];
 *   odd  step (parity 1): cell x reads f[opp i][x - c_i], writes the
 *                         post-collision value of direction i to f[i][x + c_i].
 * After an odd step (an even number of steps in all) f[i][x] holds the
 * populations at x in their natural slots. Half-way bounce-back at walls
 * is folded into the odd step's addressing.
 *
 * Moments: each sweep computes rho and u = (sum c_i f_i + F/2)/rho from the
 * pre-collision populations and the force of that step and, when requested,
 * writes them to rho/ux/uy/uz. After a sweep from step n to n+1 those arrays
 * hold the macroscopic fields at time n, consistent with the force used.
 */
#ifndef CP_LBM_H
#define CP_LBM_H

#include "cp_common.h"
#include "d3q19.h"

typedef enum { CP_COLLIDE_BGK = 0, CP_COLLIDE_TRT = 1 } cp_collision;

/* Setup parameters. */
typedef struct {
    int nx, ny, nz;        /* fluid cells per axis (>= 1; >= 2 across walls) */
    int periodic[3];       /* 1: periodic axis, 0: no-slip walls on both faces */
    double tau;            /* BGK relaxation time / TRT symmetric time, > 1/2  */
    cp_collision collision;
    double magic;          /* TRT magic parameter Lambda (0 -> 3/16)          */
    double body_force[3];  /* constant force density when no force field      */
} cp_lbm_params;

/* Fill p with defaults: 1x1x1 periodic, tau = 1, BGK, Lambda = 3/16, F = 0. */
void cp_lbm_params_default(cp_lbm_params *p);

typedef struct cp_lbm {
    /* geometry */
    int nx, ny, nz;
    int periodic[3];
    size_t ncells;     /* nx*ny*nz                                     */
    size_t stride;     /* elements between direction arrays in fbuf    */
    /* relaxation */
    cp_collision collision;
    double tau, magic;
    double omega_plus, omega_minus; /* 1/tau and the TRT odd rate           */
    double body_force[3];
    /* state */
    cp_real *fbuf;         /* one allocation holding all 19 arrays          */
    cp_real *f[CP_Q];      /* f[i] = fbuf + i*stride, shifted populations   */
    cp_real *rho, *ux, *uy, *uz;  /* moments written by the sweeps          */
    cp_real *fx, *fy, *fz;        /* per-cell force field, zero-initialised */
    int use_force_field;          /* 1: sweeps read fx/fy/fz; 0: body_force */
    long step;                    /* steps taken: parity = step & 1         */
    int vec_sweeps;   /* 1: both sweeps as explicit 64-byte vectors (the
                       * default in AVX-512 builds), 0: the auto-vectorised
                       * even loop and the odd step's row buffer. Same
                       * results bit for bit; tests switch it.              */
} cp_lbm;

/* Create a lattice: checks the parameters (tau margin, sizes, memory), then
 * allocates and first-touches every array with the sweeps' own schedule, and
 * initialises the fluid at rest with rho = 1. Errors: CP_ERR_PARAM,
 * CP_ERR_NOMEM, each with a message naming the value and the limit. */
cp_status cp_lbm_create(cp_lbm **out, const cp_lbm_params *p, cp_msg *msg);

/* Free everything and set *l = NULL. Safe on NULL. */
void cp_lbm_destroy(cp_lbm **l);

/* Bytes the lattice would allocate for parameters p (for refusing early). */
size_t cp_lbm_bytes(const cp_lbm_params *p);

/* Initialise every cell at equilibrium with the given fields (NULL rho -> 1,
 * NULL u -> 0). Resets the step counter to 0. Also writes the moment arrays. */
void cp_lbm_init_equilibrium(cp_lbm *l, const cp_real *rho, const cp_real *ux,
                             const cp_real *uy, const cp_real *uz);

/* One stream-collide sweep of the given parity (0 even, 1 odd). The caller
 * alternates parity, starting with 0 after init. store_moments != 0 writes
 * rho/u. Work-shares with an orphaned "omp for": call it from inside a
 * parallel region (all threads) or outside one (serial). Ends with the
 * implied barrier. Does not touch l->step. */
void cp_lbm_sweep(cp_lbm *l, int parity, int store_moments);

/* The same AA access pattern with the collision left out (populations only
 * move): the practical bandwidth ceiling of a sweep, for the benchmarks. */
void cp_lbm_sweep_stream_only(cp_lbm *l, int parity);

/* Advance nsteps (from l->step) inside one parallel region, with the
 * current thread count. Updates l->step. */
void cp_lbm_run(cp_lbm *l, long nsteps, int store_moments);

/* Populations at cell c in their natural meaning (f_i - w_i), whatever the
 * current parity: after an odd number of steps they sit in swapped slots. */
void cp_lbm_get_cell(const cp_lbm *l, size_t c, double g[CP_Q]);

/* Macroscopic fields of the current populations (without force correction
 * unless the force is given per cell by the force field / body force).
 * Writes rho/u arrays. Serial-safe, work-shared like a sweep. */
void cp_lbm_compute_moments(cp_lbm *l);

/* Software prefetch for writing (no data changes) of the velocity lines in
 * the first and last plane of this thread's rows (cp_team_rows), the lines
 * that other threads read between sweeps (the FTCS's z-neighbours, the
 * beads' interpolation) and so hold shared: without it the next sweep's
 * moment stores wait for each line's invalidation in the other core
 * (measured: perf/RESULTS.md, "Session 7"). Call it from every thread after
 * those reads and well before the sweep; work-shared, no barrier. */
void cp_lbm_claim_moments(const cp_lbm *l);

/* Total mass sum_c rho_c of the current populations, summed in a fixed order
 * (bitwise independent of the thread count). */
double cp_lbm_mass(const cp_lbm *l);

/* Bytes moved per fluid-cell update by a sweep (populations, plus force field
 * and moments when used): the performance model's number. */
double cp_lbm_bytes_per_update(const cp_lbm *l, int store_moments);

/* Stability/accuracy checks for a given max |u| (lattice): Mach limit. */
cp_status cp_lbm_check_velocity(double umax, cp_msg *msg);

/* Limits used by the checks (documented in kernels/README.md). */
#define CP_LBM_TAU_MIN 0.5005  /* tau - 1/2 below 5e-4: refused            */
#define CP_LBM_UMAX 0.1        /* |u| above 0.1 (Ma = 0.17): refused        */
/* Largest cell Reynolds number |u| dx / nu (lattice: |u| / nu) the run-time
 * watchdog (cp_coupled_check) lets pass. Beyond it the LBM stays stable but
 * is no longer accurate near tau = 1/2: perf/stability_map.py measured TRT
 * body-force ducts at tau = 0.5008 ending 4 % below the Stokes solution at
 * u dx/nu = 8.7, 26 % at 26, 35 % at 36, all finite and below the Mach bound
 * (perf/RESULTS.md, "Stability map"). The paper's scenes run at ~0.006. */
#define CP_LBM_CELL_RE_MAX 10.0

#endif /* CP_LBM_H */
