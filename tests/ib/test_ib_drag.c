/* Hydrodynamic radius of one IB bead, coupled with the LBM.
 *
 * One bead in a fully periodic box of L^3 cells carries a constant force F
 * (x) which it spreads into the fluid; a uniform body force g = -F/L^3 in
 * every cell balances it, so the total momentum stays zero: Hasimoto's
 * sedimenting simple cubic array. The bead moves with the interpolated fluid
 * velocity (paper eq. 1). In the steady state its velocity V relative to the
 * box-averaged fluid velocity (the k = 0 Fourier mode; here exactly 0, and
 * checked) is Hasimoto's U, i.e. the mean over the whole cell of the relative
 * velocity (a superficial velocity; the interstitial mean differs by a factor
 * 1 - phi ~ 1 - 3e-4 here, negligible):
 *   F = 6 pi eta a U / (1 - 1.7601 c + c^3 - 1.5593 c^6 + 3.9799 c^8 - 3.0734 c^10),
 *   c = phi^(1/3), phi = 4 pi a^3 / (3 L^3)   (Hasimoto 1959; Sangani & Acrivos 1982),
 * solved for the effective radius a by fixed-point iteration.
 * Why not a bead held by a spring against a body-force-driven flow: in the
 * bead's frame it is the same Stokes problem, but the total momentum then
 * relaxes only through the drag of one bead, with time constant
 * L^3 / (6 pi eta a) ~ 5000 steps at L = 32, against L^2 / (4 pi^2 nu) ~ 150
 * for this set-up.
 * Re = U a / nu ~ 1e-2: the Oseen correction (~3 Re/16) is below 0.2 %.
 */
#include "ib.h"
#include "lbm.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static double hasimoto_inv(double a, double L)
{
    double c = cbrt(4.0 * M_PI * a * a * a / (3.0 * L * L * L));
    return 1 - 1.7601 * c + pow(c, 3) - 1.5593 * pow(c, 6) + 3.9799 * pow(c, 8) -
           3.0734 * pow(c, 10);
}

/* returns the effective radius; *spread = (max - min)/mean of the bead
 * velocity over the averaging window (the kernel's translation dependence as
 * the bead crosses cells) */
static double measure(cp_ib_kernel k, int L, const double X0[3], int full_cell,
                      double *spread, double *umean_rel)
{
    cp_lbm_params lp;
    cp_lbm_params_default(&lp);
    lp.nx = lp.ny = lp.nz = L;
    lp.tau = 1.0;
    cp_lbm *l;
    cp_msg m;
    if (cp_lbm_create(&l, &lp, &m) != CP_OK) { printf("%s\n", m.text); return -1; }
    l->use_force_field = 1;
    cp_ib_params ip;
    cp_ib_params_default(&ip);
    ip.nx = ip.ny = ip.nz = L;
    ip.kernel = k;
    ip.max_beads = 1;
    cp_ib *ib;
    if (cp_ib_create(&ib, &ip, &m) != CP_OK) { printf("%s\n", m.text); return -1; }
    const double eta = (l->tau - 0.5) / 3.0; /* rho nu, rho = 1 */
    const double F[3] = {6 * M_PI * eta * 1.3 * 1e-3, 0, 0}; /* U ~ 1e-3 */
    const size_t nc = l->ncells;
    const double g = -F[0] / (double)nc;
    double X[3] = {X0[0], X0[1], X0[2]}, U[3];
    const long tau_visc = (long)((double)L * L / (4 * M_PI * M_PI * eta)); /* slowest mode */
    /* full_cell: average over >= 1 cell of travel (V ~ 8e-4), so that the
     * kernel's dependence on the sub-cell position shows up as the spread */
    const long nsteps = 12 * tau_visc,
               navg = (full_cell && 2 * tau_visc < 1300) ? 1300 : 2 * tau_visc;
    double vsum = 0, vmin = 1e300, vmax = -1e300;
#pragma omp parallel
    for (long s = 0; s < nsteps + navg; s++) {
        cp_ib_set_positions(ib, 1, &X[0], &X[1], &X[2]);
        cp_ib_interp_vec(ib, l->ux, l->uy, l->uz, &U[0], &U[1], &U[2]);
#pragma omp for schedule(static)
        for (size_t c = 0; c < nc; c++) {
            l->fx[c] = (cp_real)g;
            l->fy[c] = 0;
            l->fz[c] = 0;
        }
        cp_ib_spread_vec(ib, &F[0], &F[1], &F[2], l->fx, l->fy, l->fz);
        cp_lbm_sweep(l, (int)(s & 1), 1);
#pragma omp single
        {
            for (int a = 0; a < 3; a++) X[a] += U[a];
            if (s >= nsteps) {
                vsum += U[0];
                vmin = fmin(vmin, U[0]);
                vmax = fmax(vmax, U[0]);
            }
        }
    }
    const double V = vsum / navg;
    double sum = 0;
    for (size_t c = 0; c < nc; c++) sum += l->ux[c];
    *umean_rel = fabs(sum / nc) / V;
    double a = F[0] / (6 * M_PI * eta * V);
    const double a0 = a;
    for (int it = 0; it < 50; it++) a = a0 * hasimoto_inv(a, L);
    *spread = (vmax - vmin) / V;
    printf("      %s L = %d: %ld + %ld steps, bead velocity %.6e (spread %.2e over %.1f cells "
           "travelled), a (no correction) = %.4f, a (Hasimoto) = %.4f\n",
           cp_ib_kernel_name(k), L, nsteps, navg, V, *spread, V * navg, a0, a);
    cp_ib_destroy(&ib);
    cp_lbm_destroy(&l);
    return a;
}

int main(void)
{
    omp_set_num_threads(2);
    const double X0[3] = {10.27, 11.61, 12.83};
    double sp, um;
    double a32 = measure(CP_IB_PESKIN4, 32, X0, 0, &sp, &um);
    cp_check(um < CP_TOL(1e-7, 1e-3),
             "box-averaged fluid velocity stays zero: |<u>|/V = %.2e (momentum conserved to "
             "round-off; tol 1e-7 double, 1e-3 float)", um);
    cp_check_range(a32, 1.1, 1.5,
                   "peskin4 effective hydrodynamic radius (L = 32; the paper assumes 1.3)");
    double a24 = measure(CP_IB_PESKIN4, 24, X0, 1, &sp, &um);
    cp_check(sp < 0.01, "peskin4 drag nearly translation invariant: bead velocity spread %.2e "
             "over a full cell of travel (L = 24; tol 1%%)", sp);
#if !defined(__SANITIZE_ADDRESS__)
    /* box-size independence after the Hasimoto correction: uncorrected, the
     * radius changes by 2.84 a^2 (1/16 - 1/32) ~ 15 %; corrected it should not */
    const double X16[3] = {5.27, 6.61, 7.83};
    double a16 = measure(CP_IB_PESKIN4, 16, X16, 1, &sp, &um);
    cp_check(fabs(a16 - a32) < 0.01 * a32 && fabs(a24 - a32) < 0.01 * a32,
             "Hasimoto-corrected radius independent of the box: L = 16 %.4f, 24 %.4f, 32 %.4f "
             "(tol 1%%)", a16, a24, a32);
    double ar = measure(CP_IB_ROMA3, 24, X0, 1, &sp, &um);
    double sr = sp;
    double al = measure(CP_IB_LINEAR2, 24, X0, 1, &sp, &um);
    cp_check(ar > 0.5 && al > 0.5 && ar < 1.5 && al < 1.5,
             "recorded (L = 24): roma3 radius %.4f (velocity spread %.1e), linear2 radius %.4f "
             "(spread %.1e); peskin4 %.4f", ar, sr, al, sp, a32);
#else
    cp_check(fabs(a24 - a32) < 0.01 * a32, "ASan build: L = 24 %.4f vs 32 %.4f (tol 1%%)",
             a24, a32);
#endif
    return cp_test_finish();
}
