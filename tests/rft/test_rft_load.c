/* Uniform flow past a clamped filament.
 *  1. cross-flow, small deflection: steady tip displacement = Euler-Bernoulli
 *     cantilever under a uniform load q = U/M0, delta = q L^4 / (8 B);
 *  2. axial flow along a straight filament: it stays put and the tension is
 *     the integrated parallel drag, T(s) = U (L - s) / (zeta M0) (checks the
 *     clamped-end tension condition);
 *  3. strong cross-flow bends the filament over: length conserved to 1e-4. */
#include "rft.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>

/* steady tip deflection (x) in a cross-flow u = (U, 0, 0), units L = B = M0 = 1 */
static double eb_tip(int n, double U, double *tip_z, cp_msg *m, cp_status *st)
{
    cp_rft_params p;
    cp_rft_params_default(&p);
    p.n = n;
    cp_rft_uniform flow = {{U, 0.0, 0.0}};
    p.flow = cp_rft_flow_uniform;
    p.flow_ctx = &flow;
    cp_rft *r = NULL;
    if ((*st = cp_rft_create(&r, &p, m)) != CP_OK) return NAN;
    /* 1.5 elastic times: the slowest mode (rate 12.36) has relaxed to 1e-8 */
    *st = cp_rft_run(r, lround(1.5 / cp_rft_dt(r)), m);
    double tip[3];
    cp_rft_tip(r, tip);
    *tip_z = tip[2];
    cp_rft_destroy(&r);
    return tip[0];
}

int main(void)
{
    cp_msg m = {""};
    cp_status st;

    /* 1. delta / L = 1e-3: nonlinear corrections O((delta/L)^2) ~ 1e-6 */
    const double U = 8e-3, expect = U * 1.0 / 8.0; /* q L^4 / (8 B), q = U/M0 */
    const int ns[3] = {21, 41, 81};
    double err[3];
    for (int k = 0; k < 3; ++k) {
        double tz, d = eb_tip(ns[k], U, &tz, &m, &st);
        cp_check_ok(st, &m, "cross-flow run");
        err[k] = fabs(d / expect - 1.0);
        printf("n = %3d: tip deflection %.9e (Euler-Bernoulli %.9e), relative error %.3e\n", ns[k], d, expect, err[k]);
    }
    /* 1 %: the brief's target at the default resolution */
    cp_check(err[1] < 1e-2, "n = 41: tip deflection within 1 %% of q L^4/(8B) (error %.2e)", err[1]);
    cp_check(err[2] < err[1] && err[1] < err[0], "error falls under refinement (%.2e, %.2e, %.2e)", err[0], err[1], err[2]);

    /* 2. axial flow */
    {
        cp_rft_params p;
        cp_rft_params_default(&p);
        cp_rft_uniform flow = {{0.0, 0.0, 1.0}};
        p.flow = cp_rft_flow_uniform;
        p.flow_ctx = &flow;
        cp_rft *r = NULL;
        cp_check_ok(cp_rft_create(&r, &p, &m), &m, "axial-flow filament");
        st = cp_rft_run(r, 1000, &m);
        cp_check_ok(st, &m, "axial-flow run");
        const double *T = cp_rft_tension(r), *x = cp_rft_positions(r);
        const int n = cp_rft_n(r);
        double terr = 0, xerr = 0;
        for (int i = 0; i < n; ++i) {
            double s = i * p.length / (n - 1);
            double te = flow.u[2] * (p.length - s) / (p.zeta * p.mobility);
            terr = fmax(terr, fabs(T[i] - te));
            xerr = fmax(xerr, fabs(x[3 * i]) + fabs(x[3 * i + 1]) + fabs(x[3 * i + 2] - s));
        }
        /* the discrete tension equation is exact for a linear T; what is left
         * is round-off amplified by the 1/ds^2 conditioning (~n^2 1e-13) */
        cp_check(terr < 1e-7, "axial flow: T(s) = U (L - s)/(zeta M0) to %.2e (round-off, tol 1e-7)", terr);
        cp_check(xerr < 1e-9, "axial flow: the filament stays straight and in place (%.2e, tol 1e-9)", xerr);
        cp_rft_destroy(&r);
    }

    /* 3. strong cross-flow: q L^3 / B = 1000 (Euler-Bernoulli would give
     * delta = 125 L), the filament bends over towards the flow direction.
     * Started impulsively, the explicit tension lags the clamp boundary layer:
     * the transient length error scales with (U dt/ds)^2 (RFT.md), so dt is
     * chosen for U dt = 0.1 ds (measured 3e-5; 3.5e-3 at dt_max/2 = 1.3 ds) */
    for (int k = 0; k < 2; ++k) {
        cp_rft_params p;
        cp_rft_params_default(&p);
        p.n = k == 0 ? 41 : 81;
        cp_rft_uniform flow = {{1000.0, 0.0, 0.0}};
        p.flow = cp_rft_flow_uniform;
        p.flow_ctx = &flow;
        p.dt = 0.1 * (p.length / (p.n - 1)) / flow.u[0];
        cp_rft *r = NULL;
        cp_check_ok(cp_rft_create(&r, &p, &m), &m, "strong-flow filament");
        double lerr = 0, tip[3] = {0, 0, 0};
        long nsteps = lround(0.05 / cp_rft_dt(r)); /* 50 L/U: steady */
        st = CP_OK;
        for (long s = 0; s < nsteps && st == CP_OK; ++s) {
            st = cp_rft_step(r, &m);
            lerr = fmax(lerr, fabs(cp_rft_length(r) / p.length - 1.0));
        }
        cp_check_ok(st, &m, "strong-flow run");
        cp_rft_tip(r, tip);
        printf("n = %d, U L^3/(M0 B) = 1000: tip (%.4f, %.4f, %.4f), T(0) = %.4g, max length error %.2e\n",
               p.n, tip[0], tip[1], tip[2], cp_rft_tension(r)[0], lerr);
        cp_check(tip[0] > 0.7 && tip[2] < 0.7, "n = %d: bent over (tip x = %.3f > 0.7, z = %.3f < 0.7)", p.n, tip[0], tip[2]);
        /* 1e-4: the brief's inextensibility target */
        cp_check(lerr <= 1e-4, "n = %d: length conserved to %.2e <= 1e-4 relative", p.n, lerr);
        cp_rft_destroy(&r);
    }
    return cp_test_finish();
}
