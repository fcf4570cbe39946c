/* No flow, small initial bend: the deflection decays at the rate of the first
 * clamped-free beam mode, lambda_1 = (beta_1 L)^4 B / (zeta_perp L^4) with
 * zeta_perp = 1/M0, beta_1 L = 1.8751; second-order convergence in ds. */
#include "rft.h"
#include "cp_test.h"
#include "rft_shapes.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* measured decay rate of the tip deflection between t1 and t2 (elastic times) */
static double decay_rate(int n, double *lerr, cp_msg *m, cp_status *st)
{
    cp_rft_params p;
    cp_rft_params_default(&p);
    p.n = n;
    /* SI units of a chemopost post, to exercise the dimensional interface:
     * L = 0.8 mm, B = 0.057 pN mm^2, water, eps = 0.1625 (0.26 mm / 2 / 0.8 mm) */
    *st = cp_rft_params_si(&p, 0.8e-3, 0.057e-18, 1e-3, 0.1625, m);
    if (*st != CP_OK) return NAN;
    const double te = cp_rft_elastic_time(&p);
    cp_rft *r = NULL;
    if ((*st = cp_rft_create(&r, &p, m)) != CP_OK) return NAN;
    double *x = malloc(3 * (size_t)n * sizeof *x);
    rft_mode1_shape(n, p.length, p.anchor, 1e-3, x); /* tip deflection ~2e-3 L: linear */
    if ((*st = cp_rft_set_shape(r, x, m)) != CP_OK) { free(x); cp_rft_destroy(&r); return NAN; }
    free(x);
    /* t1 = 0.1 te: the second mode (rate 485/te) has decayed by e^-48 */
    const double t1 = 0.1 * te, t2 = 0.3 * te, dt = cp_rft_dt(r);
    const long n1 = lround(t1 / dt), n2 = lround(t2 / dt);
    double tip[3], a1 = 0, tt1 = 0;
    *lerr = 0;
    for (long k = 1; k <= n2; ++k) {
        if ((*st = cp_rft_step(r, m)) != CP_OK) { cp_rft_destroy(&r); return NAN; }
        double e = fabs(cp_rft_length(r) / p.length - 1.0);
        if (e > *lerr) *lerr = e;
        if (k == n1) { cp_rft_tip(r, tip); a1 = tip[0]; tt1 = cp_rft_time(r); }
    }
    cp_rft_tip(r, tip);
    double rate = log(a1 / tip[0]) / (cp_rft_time(r) - tt1) * te;
    cp_rft_destroy(&r);
    return rate;
}

int main(void)
{
    cp_msg m = {""};
    const double b = rft_beta1();
    const double expect = pow(b, 4.0); /* per elastic time L^4/(M0 B) */
    printf("beta1 L = %.8f, expected rate (beta1 L)^4 = %.6f per elastic time\n", b, expect);
    const int ns[3] = {21, 41, 81};
    double err[3];
    for (int k = 0; k < 3; ++k) {
        double lerr = 0.0;
        cp_status st;
        double rate = decay_rate(ns[k], &lerr, &m, &st);
        cp_check_ok(st, &m, "mode-1 relaxation runs");
        err[k] = fabs(rate / expect - 1.0);
        printf("n = %3d: rate = %.6f, relative error %.3e, max length error %.2e\n", ns[k], rate, err[k], lerr);
        /* length: linear regime, the chord shortfall of the initial shape is
         * O(amp^2 ds^2) ~ 1e-9; 1e-6 leaves room for the penalty transient */
        cp_check(lerr < 1e-6, "n = %d: length error %.2e < 1e-6", ns[k], lerr);
    }
    /* 1 %: the brief's accuracy target at the default resolution (n = 41) */
    cp_check_rel(err[1] + 1.0, 1.0, 1e-2, "n = 41 (default): first-mode rate within 1 %");
    /* second order: error ratio per halving of ds near 4; accept > 3 */
    cp_check(err[0] / err[1] > 3.0, "21 -> 41 points: error falls by %.2f (second order: 4)", err[0] / err[1]);
    cp_check(err[1] / err[2] > 3.0, "41 -> 81 points: error falls by %.2f (second order: 4)", err[1] / err[2]);
    return cp_test_finish();
}
