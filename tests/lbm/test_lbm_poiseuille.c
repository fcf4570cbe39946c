/* Body-force-driven Poiseuille flow between two plates (walls in y, periodic
 * x and z). Walls sit on cell faces: y_w = 0 and H = ny; cell j has its
 * centre at y = j + 1/2. Exact profile u(y) = F/(2 nu) y (H - y).
 *
 * - TRT with Lambda = 3/16 puts half-way bounce-back exactly mid-link, so the
 *   parabola is reproduced to round-off for any tau (Ginzburg & d'Humieres
 *   2003): asserted to 1e-10 relative to u_max (double), 1e-5 in float.
 * - BGK (Lambda = (tau - 1/2)^2) adds a constant slip (16 Lambda - 3) F/(24 nu)
 *   (the same analysis); it is checked against that formula, and because it
 *   is fixed in lattice units the relative error falls as 1/H^2: the
 *   measured order is asserted in [1.8, 2.2].
 * Float storage: each step adds ~w F to populations of size ~w u, so the
 * steady balance is resolved only to eps_float |u| / |F| ~ eps H^2 / nu
 * relative (measured 7.8e-5 at tau = 0.6, H = 16): float tolerance 2e-4. For
 * the same reason float round-off overtakes the 1/H^2 discretisation error
 * near H ~ (nu/eps)^(1/4) ~ 35, so the float build measures the order on
 * H = 4, 8, 16.
 */
#include "lbm.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct {
    double max_rel; /* max |u - u_exact| / u_max              */
    double l2_rel;  /* L2 norm of the error / L2 norm of u     */
    double slip;    /* mean of u - u_exact (a constant for BGK) */
} profile_error;

static profile_error run(int H, double tau, cp_collision col, double umax, double efolds)
{
    const double nu = (tau - 0.5) / 3.0;
    const double F = 8.0 * nu * umax / ((double)H * H);
    cp_lbm_params p;
    cp_lbm_params_default(&p);
    p.nx = 8; p.ny = H; p.nz = 1;
    p.periodic[0] = 1; p.periodic[1] = 0; p.periodic[2] = 1;
    p.tau = tau;
    p.collision = col;
    p.body_force[0] = F;
    cp_lbm *l;
    cp_msg m;
    if (cp_lbm_create(&l, &p, &m) != CP_OK) { printf("%s\n", m.text); exit(2); }
    /* the slowest mode decays as exp(-nu pi^2 t / H^2) */
    long steps = (long)(efolds * H * H / (nu * M_PI * M_PI));
    steps += steps & 1;
    cp_lbm_run(l, steps, 0);
    cp_lbm_compute_moments(l);
    profile_error e = {0, 0, 0};
    double n2 = 0, e2 = 0;
    for (int j = 0; j < H; j++) {
        double y = j + 0.5;
        double ue = F / (2 * nu) * y * (H - y);
        double u = l->ux[(size_t)8 * j]; /* cell (0, j, 0) */
        double d = u - ue;
        e.max_rel = fmax(e.max_rel, fabs(d) / umax);
        e.slip += d / H;
        n2 += ue * ue;
        e2 += d * d;
    }
    e.l2_rel = sqrt(e2 / n2);
    cp_lbm_destroy(&l);
    return e;
}

int main(void)
{
    const double umax = 0.01;
    /* TRT, Lambda = 3/16: exact for any tau */
    const double taus[] = {0.6, 1.0, 1.7};
    for (int k = 0; k < 3; k++) {
        profile_error e = run(16, taus[k], CP_COLLIDE_TRT, umax, 40);
        char what[128];
        snprintf(what, sizeof what, "TRT Lambda=3/16 tau=%.1f H=16: max error / u_max", taus[k]);
        cp_check(e.max_rel <= CP_TOL(1e-10, 2e-4), "%s = %.3e (tol %.0e: exact up to round-off)",
                 what, e.max_rel, CP_TOL(1e-10, 2e-4));
    }
    /* BGK: the slip is (16 Lambda - 3) F / (48 nu), Lambda = (tau - 1/2)^2 */
    for (int k = 0; k < 3; k++) {
        double tau = taus[k], nu = (tau - 0.5) / 3, H = 16;
        double F = 8.0 * nu * umax / (H * H);
        double lam = (tau - 0.5) * (tau - 0.5);
        double slip = (16 * lam - 3) * F / (24 * nu);
        profile_error e = run(16, tau, CP_COLLIDE_BGK, umax, 40);
        char what[128];
        snprintf(what, sizeof what, "BGK tau=%.1f H=16: slip vs (16 Lambda - 3) F/(24 nu)", tau);
        cp_check_abs(e.slip, slip, CP_TOL(1e-12, 1e-6), what);
    }
    /* BGK second-order convergence at fixed tau (diffusive scaling) */
    double prev = 0;
#if defined(CP_REAL_FLOAT)
    int Hs[] = {4, 8, 16};
#else
    int Hs[] = {8, 16, 32, 64};
#endif
    for (int k = 0; k < (int)(sizeof Hs / sizeof Hs[0]); k++) {
        profile_error e = run(Hs[k], 0.9, CP_COLLIDE_BGK, umax, 20) /* error ~1e-4: 20 e-folds leave 2e-9 */;
        printf("      BGK tau=0.9 H=%2d: L2 relative error %.4e\n", Hs[k], e.l2_rel);
        if (k > 0) {
            double order = log(prev / e.l2_rel) / log(2.0);
            char what[96];
            snprintf(what, sizeof what, "BGK convergence order H=%d -> %d", Hs[k - 1], Hs[k]);
            cp_check_range(order, 1.8, 2.2, what);
        }
        prev = e.l2_rel;
    }
    return cp_test_finish();
}
