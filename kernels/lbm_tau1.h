/* lbm_tau1.h — the BGK tau = 1 lattice Boltzmann kept as moments.
 *
 * At tau = 1 the BGK collision forgets the pre-collision populations: the
 * post-collision population of every cell is
 *     f_i* = f_i^eq(rho, u) + (1 - 1/(2 tau)) S_i(u, F),   S_i Guo's term,
 * a function of the cell's rho, u and force only. The state can therefore be
 * kept as moments, not as 19 populations: streaming gives
 *     f_i(x, n+1) = f_i*(x - c_i, n)      (fluid neighbour), or
 *     f_i(x, n+1) = f_opp(i)*(x, n)       (x - c_i behind a wall: half-way
 *                                          bounce-back, as in lbm.h),
 * and the new moments are sums of those. Same physics, same boundaries,
 * same conventions as cp_lbm (lbm.h) at tau = 1.
 *
 * State between steps (per cell, cp_real, two buffers):
 *     drho = rho - 1 and j = sum_i c_i f_i (no force correction)
 * of the populations at step n, in buffer n & 1. The force of step n is not
 * known before step n (the coupled step spreads it just before the sweep),
 * and u^n = (j + F^n/2)/rho needs it: so the state holds the raw sums, and a
 * sweep does two work-shared passes separated by a barrier:
 *   1. local:  rho = 1 + drho, u = (j + F/2)/rho, written to the lattice's
 *              rho/ux/uy/uz arrays (exactly the arrays and values the
 *              population sweep writes: rho^n, u^n with this step's force),
 *              and 13 per-cell combinations of rho, u, F (lbm_tau1.c);
 *   2. gather: for each cell, the 19 streamed populations computed on the
 *              fly from the neighbours' combinations (2-3 per link), summed
 *              into drho, j of step n+1 (the other buffer).
 * drho (not rho) is stored for the reason the populations are stored
 * shifted: rho - 1 ~ 1e-5 would lose its low digits in 1 + drho.
 * f_i* is the population kernel's (lbm_collide.h) at w+ = w- = 1, regrouped;
 * the two agree to round-off (tests/lbm/test_lbm_tau1.c states the bound).
 *
 * The object is bound to a cp_lbm: it uses its geometry, periodic flags,
 * force field (or constant body force when use_force_field = 0), moment
 * arrays rho/ux/uy/uz and step counter; the lattice's population arrays are
 * not used while the moment kernel runs (they stay allocated).
 *
 * Bytes per fluid-cell update (double): pass 1 reads drho, j, F (7) and
 * writes rho, u and the 13 combinations (17); pass 2 reads the 13 (the
 * stencil reuse in cache) and writes drho, j (4): 41 values = 328 B, against
 * 45 values = 360 B for the population sweep with force field and moments.
 * Kept in cache between the passes (fused, blocked in y and z: not done,
 * perf/RESULTS.md) it would be 15 values.
 */
#ifndef CP_LBM_TAU1_H
#define CP_LBM_TAU1_H

#include "cp_common.h"
#include "lbm.h"

typedef struct cp_tau1 {
    cp_lbm *lbm;           /* not owned                                    */
    cp_real *state[2][4];  /* [n & 1][drho, jx, jy, jz] at step n          */
    /* pass 1 -> pass 2 scratch per cell: B_x, B_y, B_z, A_x, A_y, A_z,
     * G+_xy, G-_xy, G+_xz, G-_xz, G+_yz, G-_yz, base (lbm_tau1.c) */
#define CP_TAU1_NAUX 13
    cp_real *aux[CP_TAU1_NAUX];
    /* links by cell class (first / interior / last on each axis, x + 3 y +
     * 9 z): where direction k comes from, as an offset from the cell, and
     * the sign of the pair's odd part (bounce-back flips it, offset 0) */
    ptrdiff_t off[27][CP_Q];
    cp_real sg[27][CP_Q];
} cp_tau1;

/* Whether lattice parameters p can run with the moment kernel: BGK with
 * tau == 1 exactly (or TRT whose both rates are 1, i.e. tau = 1 and
 * Lambda = 1/4, the same collision). Errors: CP_ERR_PARAM naming tau. */
cp_status cp_tau1_check(const cp_lbm_params *p, cp_msg *msg);

/* Bind a moment state to lattice l (checked as cp_tau1_check), allocate
 * and first-touch it with the sweeps' row partition, and load it from the
 * lattice's current populations (cp_tau1_load). Errors: CP_ERR_PARAM,
 * CP_ERR_NOMEM. */
cp_status cp_tau1_create(cp_tau1 **out, cp_lbm *l, cp_msg *msg);
void cp_tau1_destroy(cp_tau1 **t);

/* State of step l->step from the lattice's current populations (any parity,
 * through cp_lbm_get_cell), summed in the order the sweeps sum. */
void cp_tau1_load(cp_tau1 *t);

/* One step n -> n+1 with parity = n & 1 (state read from buffer parity,
 * written to the other). Writes rho^n, u^n to the lattice's moment arrays
 * (always). Work-shares like cp_lbm_sweep: call it from
 * every thread of a parallel region or outside one. Ends with a barrier.
 * Does not touch l->step. */
void cp_tau1_sweep(cp_tau1 *t, int parity);

/* nsteps from l->step in one parallel region; updates l->step. */
void cp_tau1_run(cp_tau1 *t, long nsteps);

/* drho, jx, jy, jz of cell c at the current step l->step. */
void cp_tau1_get_cell(const cp_tau1 *t, size_t c, double m[4]);

/* Total mass sum_c (1 + drho_c) at the current step, rows in a fixed order. */
double cp_tau1_mass(const cp_tau1 *t);

/* Bytes moved per fluid-cell update by a sweep (the model above). */
double cp_tau1_bytes_per_update(const cp_tau1 *t);

/* Bytes cp_tau1_create allocates for ncells cells. */
size_t cp_tau1_bytes(size_t ncells);

#endif /* CP_LBM_TAU1_H */
