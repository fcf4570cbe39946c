/* Decay of a periodic shear wave u_x(y) = U sin(k y): the amplitude decays
 * as exp(-nu k^2 t), nu = (tau - 1/2)/3. Measured nu within 1e-3 relative
 * (the bound). The scheme's own dispersion error grows as k^2 with a
 * tau-dependent coefficient: measured 1.6e-3 at N = 128 for tau = 2, hence
 * N = 256 (k = 2 pi/256), where it is 4x smaller.
 * Float storage: the decay per step is nu k^2 ~ 2e-5 of the amplitude at
 * tau = 0.6, resolved to eps_float / 2e-5 ~ 3e-3 per step with a bias that
 * accumulates (measured 5.9e-3): float tolerance 1e-2. This is the cost of
 * float storage for slow dynamics that the speed/accuracy chart measures. The fit window starts after 5 relaxation
 * times of the slowest non-hydrodynamic mode, so the start-up from a pure
 * equilibrium (no non-equilibrium part) has died out. */
#include "lbm.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static double amplitude(cp_lbm *l, int N)
{
    cp_lbm_compute_moments(l);
    double a = 0;
    for (int j = 0; j < N; j++) a += l->ux[j] * sin(2 * M_PI * (j + 0.5) / N);
    return 2 * a / N;
}

int main(void)
{
    const int N = 256;
    const double taus[] = {0.6, 1.0, 2.0};
    for (int t = 0; t < 3; t++) {
        double tau = taus[t], nu = (tau - 0.5) / 3, k = 2 * M_PI / N;
        cp_lbm_params p;
        cp_lbm_params_default(&p);
        p.nx = 1; p.ny = N; p.nz = 1;
        p.tau = tau;
        cp_lbm *l;
        cp_msg m;
        if (cp_lbm_create(&l, &p, &m) != CP_OK) { printf("%s\n", m.text); return 2; }
        cp_real *ux = calloc(N, sizeof *ux);
        for (int j = 0; j < N; j++) ux[j] = (cp_real)(1e-3 * sin(2 * M_PI * (j + 0.5) / N));
        cp_lbm_init_equilibrium(l, NULL, ux, NULL, NULL);
        free(ux);
        /* non-hydrodynamic modes relax at rate ~min(w, 2 - w) per step */
        double w = 1 / tau, rate = fmin(w, 2 - w);
        long t0 = (long)(5 / rate) + 20;
        t0 += t0 & 1;
        long span = (long)(0.5 / (nu * k * k)); /* amplitude falls to e^-0.5 */
        span += span & 1;
        cp_lbm_run(l, t0, 0);
        double a0 = amplitude(l, N);
        cp_lbm_run(l, span, 0);
        double a1 = amplitude(l, N);
        double nu_meas = log(a0 / a1) / (k * k * span);
        char what[96];
        snprintf(what, sizeof what, "shear wave tau=%.1f: measured nu vs (tau-1/2)/3", tau);
        cp_check_rel(nu_meas, nu, CP_TOL(1e-3, 1e-2), what);
        cp_lbm_destroy(&l);
    }
    return cp_test_finish();
}
