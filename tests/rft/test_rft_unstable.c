/* A time step beyond the scheme's limit is refused at setup when it is
 * predictable (the explicit length penalty) and detected while stepping when
 * it is not (an explicit flow gradient); bad parameters are refused. */
#include "rft.h"
#include "cp_test.h"
#include "rft_shapes.h"

#include <math.h>
#include <stdio.h>

static cp_status make(cp_rft_params p, cp_msg *m)
{
    cp_rft *r = NULL;
    cp_status s = cp_rft_create(&r, &p, m);
    cp_rft_destroy(&r);
    return s;
}

/* u = (-G x, 0, 0): relaxes x at rate G, integrated explicitly */
static void squeeze(void *ctx, const double x[3], double u[3])
{
    u[0] = -*(const double *)ctx * x[0];
    u[1] = u[2] = 0.0;
}

int main(void)
{
    cp_msg m = {""};
    cp_rft_params p;
    cp_rft_params_default(&p);
    const double dtmax = cp_rft_dt_max(&p);
    printf("dt_max = %g elastic times (explicit bending would need ~ds^4/(8 zeta M0 B) = %g)\n",
           dtmax, pow(1.0 / 40, 4) / 16.0);
    /* the point of the semi-implicit scheme: >= 1000x the explicit limit */
    cp_check(dtmax > 1e3 * pow(1.0 / 40, 4) / 16.0, "dt_max = %.3g is > 1000x the explicit bending limit", dtmax);

    p.dt = 10.0 * dtmax;
    cp_check_error(make(p, &m), CP_ERR_UNSTABLE, &m, "exceeds the largest stable step", "dt = 10 dt_max refused at setup");
    p.dt = 1.01 * dtmax;
    cp_check_error(make(p, &m), CP_ERR_UNSTABLE, &m, "lower dt or alpha", "dt = 1.01 dt_max refused, with the remedy");
    p.dt = 0.99 * dtmax;
    {
        /* at the limit the scheme must be stable: small bend, 2 elastic times */
        cp_rft *r = NULL;
        cp_check_ok(cp_rft_create(&r, &p, &m), &m, "dt = 0.99 dt_max accepted");
        double x[3 * 41];
        rft_mode1_shape(41, 1.0, p.anchor, 1e-2, x);
        cp_check_ok(cp_rft_set_shape(r, x, &m), &m, "bent shape");
        cp_check_ok(cp_rft_run(r, lround(2.0 / p.dt), &m), &m, "dt = 0.99 dt_max runs stably for 2 elastic times");
        double tip[3];
        cp_rft_tip(r, tip);
        /* decayed by exp(-12.36 * 2) from ~0.02: far below 1e-8 */
        cp_check(fabs(tip[0]) < 1e-8, "the bend has decayed (tip x = %.2e)", tip[0]);
        cp_rft_destroy(&r);
    }

    /* unpredictable: a flow gradient G with G dt = 10 (explicit limit ~4/3) */
    {
        cp_rft_params q;
        cp_rft_params_default(&q);
        q.dt = 0.5 * cp_rft_dt_max(&q);
        double G = 10.0 / q.dt;
        q.flow = squeeze;
        q.flow_ctx = &G;
        cp_rft *r = NULL;
        cp_check_ok(cp_rft_create(&r, &q, &m), &m, "squeeze flow accepted at setup");
        double x[3 * 41];
        rft_mode1_shape(41, 1.0, q.anchor, 1e-3, x);
        cp_check_ok(cp_rft_set_shape(r, x, &m), &m, "bent shape");
        cp_status st = cp_rft_run(r, 1000, &m);
        printf("detected after %ld steps: %s\n", cp_rft_steps(r), m.text);
        cp_check_error(st, CP_ERR_UNSTABLE, &m, "lower dt", "G dt = 10 detected while stepping");
        cp_check(cp_rft_steps(r) < 1000, "detected within %ld steps", cp_rft_steps(r));
        cp_check_error(cp_rft_step(r, &m), CP_ERR_STATE, &m, "previous step", "a failed filament refuses to step on");
        cp_check_ok(cp_rft_set_shape(r, x, &m), &m, "a new shape revives it");
        cp_rft_set_flow(r, NULL, NULL);
        cp_check_ok(cp_rft_run(r, 10, &m), &m, "and it steps again without the flow");
        cp_rft_destroy(&r);
    }

    /* bad parameters */
    cp_rft_params b;
    cp_rft_params_default(&b);
    b.n = 4;
    cp_check_error(make(b, &m), CP_ERR_PARAM, &m, "n = 4", "n = 4 refused");
    cp_rft_params_default(&b);
    b.zeta = 0;
    cp_check_error(make(b, &m), CP_ERR_PARAM, &m, "zeta = 0", "zeta = 0 refused");
    cp_rft_params_default(&b);
    b.bending = NAN;
    cp_check_error(make(b, &m), CP_ERR_PARAM, &m, "bending stiffness", "B = NaN refused");
    cp_rft_params_default(&b);
    b.alpha = 0;
    cp_check_error(make(b, &m), CP_ERR_PARAM, &m, "give dt explicitly", "alpha = 0 with automatic dt refused");
    b.dt = 1e-3;
    cp_check_ok(make(b, &m), &m, "alpha = 0 with a given dt");
    cp_check_error(cp_rft_params_si(&b, 0.8e-3, 1e-20, 1e-3, 1.5, &m), CP_ERR_PARAM, &m, "eps = a/L = 1.5", "eps = 1.5 refused");
    cp_check_error(cp_rft_params_dimensionless(&b, -1, &m), CP_ERR_PARAM, &m, "eta~", "eta~ < 0 refused");
    /* M0 = ln(e/eps^2)/(8 pi eta): eps = 0.1, eta = 1e-3 Pa s -> (1 + 2 ln 10)/(8 pi 1e-3) */
    cp_check_rel(cp_rft_mobility(1e-3, 0.1), (1.0 + 2.0 * log(10.0)) / (8.0 * M_PI * 1e-3), 1e-14, "M0 formula");
    {
        cp_rft *r = NULL;
        cp_rft_params_default(&b);
        cp_check_ok(cp_rft_create(&r, &b, &m), &m, "default filament");
        double x[3 * 41];
        rft_mode1_shape(41, 1.0, b.anchor, 1e-3, x);
        x[0] = 1e-6;
        cp_check_error(cp_rft_set_shape(r, x, &m), CP_ERR_PARAM, &m, "not the anchor", "shape off the anchor refused");
        rft_mode1_shape(41, 1.1, b.anchor, 1e-3, x);
        cp_check_error(cp_rft_set_shape(r, x, &m), CP_ERR_PARAM, &m, "by more than 1 %", "shape 10 % too long refused");
        cp_rft_destroy(&r);
        cp_rft_destroy(&r); /* safe on NULL */
    }
    return cp_test_finish();
}
