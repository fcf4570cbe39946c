/* Large eta~ in linear shear over the wall z = 0 (paper eq (12) units: time
 * 1/gamma_dot, velocity gamma_dot L): the filament bends over and stays
 * bounded: finite, length held, tip above the anchor plane (the flow reverses
 * below it), tip inside the sphere of radius L, and it settles. Pure RFT has
 * no wall, so nothing else holds the tip up. */
#include "rft.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>

int main(void)
{
    cp_msg m = {""};
    const double etas[3] = {140.0, 1e3, 1e4}; /* the paper's ~140 and far beyond */
    for (int k = 0; k < 3; ++k) {
        cp_rft_params p;
        cp_rft_params_default(&p);
        cp_check_ok(cp_rft_params_dimensionless(&p, etas[k], &m), &m, "dimensionless parameters");
        cp_rft_shear sh = {1.0, 0.0};
        p.flow = cp_rft_flow_shear;
        p.flow_ctx = &sh;
        /* tip speed <= gamma_dot L: U dt = 0.1 ds keeps the start-up length
         * error under 1e-4 (RFT.md) */
        p.dt = 0.1 / (p.n - 1);
        cp_rft *r = NULL;
        cp_check_ok(cp_rft_create(&r, &p, &m), &m, "shear filament");
        const long nsteps = lround(40.0 / p.dt);
        double lerr = 0, zmin = 1, rmax = 0, tip[3], tip30[3] = {0, 0, 0};
        cp_status st = CP_OK;
        for (long s = 1; s <= nsteps && st == CP_OK; ++s) {
            st = cp_rft_step(r, &m);
            lerr = fmax(lerr, fabs(cp_rft_length(r) - 1.0));
            cp_rft_tip(r, tip);
            zmin = fmin(zmin, tip[2]);
            rmax = fmax(rmax, sqrt(tip[0] * tip[0] + tip[1] * tip[1] + tip[2] * tip[2]));
            if (s == lround(30.0 / p.dt)) cp_rft_tip(r, tip30);
        }
        cp_check_ok(st, &m, "40 shear times");
        cp_rft_tip(r, tip);
        printf("eta~ = %g: tip (%.5f, %.5f, %.5f), min tip z %.4f, max |tip| %.6f, max length error %.2e, T(0) = %.4g\n",
               etas[k], tip[0], tip[1], tip[2], zmin, rmax, lerr, cp_rft_tension(r)[0]);
        cp_check(tip[0] > 0.5, "eta~ = %g: bent over downstream (tip x = %.3f > 0.5)", etas[k], tip[0]);
        cp_check(zmin > 0.0, "eta~ = %g: tip stays above the wall plane (min z = %.4f)", etas[k], zmin);
        /* inextensible and clamped at the origin: |tip| <= L (1 + length error) */
        cp_check(rmax <= 1.0 + 1e-4, "eta~ = %g: |tip| <= L (max %.6f)", etas[k], rmax);
        cp_check(lerr <= 1e-4, "eta~ = %g: length held to %.2e <= 1e-4", etas[k], lerr);
        /* settled: the slowest bent mode relaxes at >= 12/eta~ per shear time;
         * 1e-3 over the last 10 shear times is steadiness, not a precision claim */
        double drift = fabs(tip[0] - tip30[0]) + fabs(tip[2] - tip30[2]);
        cp_check(drift < 1e-3, "eta~ = %g: settled, tip drift over t = 30..40 is %.2e < 1e-3", etas[k], drift);
        cp_rft_destroy(&r);
    }
    return cp_test_finish();
}
