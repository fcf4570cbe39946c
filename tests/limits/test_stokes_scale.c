/* test_stokes_scale.c — [numerics] stokes_scale: a buoyancy-driven Stokes flow
 * is the same in physical units for s = 1 and s > 1, up to the inertia the
 * scaling lets in (relative size Re = s U H / nu).
 *
 * Scene: a closed 1 mm cube (10^3 cells), a Gaussian blob of a heavier solute
 * (no reaction) at the centre sinks and drives a toroidal flow. The blob
 * diffuses slowly (w^2/D = 64 s) while the flow relaxes in H^2/(3 pi^2 nu/s)
 * = 0.034 s s, so at t = T = 10 s the flow is quasi-steady Stokes flow of the
 * current blob for every s tried. Scaling divides nu and every force by s:
 * in the Stokes limit u = F/nu is unchanged, so the velocity field in m/s at
 * t = T must agree with s = 1; what differs is the inertial term u.grad u,
 * which grows with the model's Re = s Re_1 relative to the viscous term.
 *
 * Checked: (1) relative L2 error |u_s - u_1| / |u_1| <= 0.1 Re(s), Re(s) =
 * s max|u| H / nu: the inertia/viscous ratio is O(Re); measured here
 * 0.04 (s - 1) Re_1 (printed), and 0.1 leaves a factor 2.5 for other scenes of
 * this kind while failing if the error is not of inertial size;
 * (2) the error grows linearly in s - 1 (inertial origin): err(4)/err(2)
 * within [2, 4] (linear in s - 1: 3); (3) a refused s: Re above
 * CP_STOKES_RE_MAX and a missing velocity_scale, with their messages;
 * (4) the derived Re and dt of the scaled scenario.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cp_test.h"
#include "scenario.h"
#include "sim.h"

static const char *scene =
    "[domain]\nsize = 1 mm x 1 mm x 1 mm\ndx = 100 um\n"
    "[fluid]\nnu = 1e-6 m^2/s\nrho0 = 1000 kg/m^3\ng = 9.81 m/s^2\ndt = 1.67e-3 s\n"
    "[species S]\nD = 1.4e-9 m^2/s\nbeta = 2e-4 1/mM\nC0 = 0 mM\ninitial = gaussian\n"
    "centre = 0.5 mm, 0.5 mm, 0.5 mm\nwidth = 0.2 mm\namplitude = AMP mM\n"
    "[run]\nduration = 10 s\noutput_interval = 10 s\n"
    "[analysis]\nvelocity_scale = 5 um/s\n";

/* velocity field in m/s after [run] duration, for stokes_scale s */
static int run(double amp, double s, double **u, size_t *n, double *umax)
{
    char text[2048], ov[64];
    const char *a = strstr(scene, "AMP");
    snprintf(text, sizeof text, "%.*s%g%s", (int)(a - scene), scene, amp, a + 3);
    snprintf(ov, sizeof ov, "numerics.stokes_scale=%g", s);
    const char *ovs[1] = {ov};
    cp_scenario *sc = NULL;
    cp_msg m;
    cp_status st = cp_scenario_load_string(text, "stokes.ini", ovs, 1, &sc, &m);
    if (!cp_check_ok(st, &m, "scene loads")) return 0;
    cp_sim sim;
    st = cp_sim_create(&sim, sc, &m);
    if (!cp_check_ok(st, &m, "scene builds")) return 0;
    cp_coupled_run(sim.cpl, sc->steps);
    st = cp_coupled_check(sim.cpl, 0.9, 1.1, &m);
    cp_check_ok(st, &m, "run stays stable");
    const cp_lbm *l = sim.lbm;
    *n = l->ncells;
    *u = malloc(3 * *n * sizeof **u);
    const double conv = sc->dx / sc->dt;
    *umax = 0;
    for (size_t c = 0; c < *n; c++) {
        (*u)[3 * c] = l->ux[c] * conv;
        (*u)[3 * c + 1] = l->uy[c] * conv;
        (*u)[3 * c + 2] = l->uz[c] * conv;
        double v = sqrt((*u)[3 * c] * (*u)[3 * c] + (*u)[3 * c + 1] * (*u)[3 * c + 1] +
                        (*u)[3 * c + 2] * (*u)[3 * c + 2]);
        if (v > *umax) *umax = v;
    }
    printf("  s = %-3g: %ld steps of %g s, max |u| = %.4g m/s\n", s, sc->steps, sc->dt, *umax);
    cp_sim_destroy(&sim);
    cp_scenario_destroy(&sc);
    return 1;
}

static double rel_l2(const double *a, const double *b, size_t n)
{
    double d = 0, r = 0;
    for (size_t i = 0; i < 3 * n; i++) {
        d += (a[i] - b[i]) * (a[i] - b[i]);
        r += b[i] * b[i];
    }
    return sqrt(d / r);
}

int main(void)
{
    const double H = 1e-3, nu = 1e-6;
    const double amp = 10.0; /* mM: Re_1 = max|u| H / nu ~ 1e-3 */
    double *u1, *u2, *u4, *u8, m1, m2, m4, m8;
    size_t n;
    if (!run(amp, 1, &u1, &n, &m1) || !run(amp, 2, &u2, &n, &m2) || !run(amp, 4, &u4, &n, &m4) ||
        !run(amp, 8, &u8, &n, &m8))
        return cp_test_finish();
    const double re1 = m1 * H / nu;
    const double e2 = rel_l2(u2, u1, n), e4 = rel_l2(u4, u1, n), e8 = rel_l2(u8, u1, n);
    printf("  Re_1 = max|u| H / nu = %.4g; relative L2 error: s=2 %.3g, s=4 %.3g, s=8 %.3g; "
           "error / (s Re_1): %.3g %.3g %.3g\n", re1, e2, e4, e8, e2 / (2 * re1), e4 / (4 * re1),
           e8 / (8 * re1));
    cp_check(e4 <= 0.1 * 4 * re1, "s = 4: |u_4 - u_1|/|u_1| = %.3g <= 0.1 Re(4) = %.3g (inertia/"
             "viscous ratio O(Re))", e4, 0.1 * 4 * re1);
    cp_check(e8 <= 0.1 * 8 * re1, "s = 8: |u_8 - u_1|/|u_1| = %.3g <= 0.1 Re(8) = %.3g", e8,
             0.1 * 8 * re1);
    cp_check(e4 / e2 >= 2 && e4 / e2 <= 4, "error linear in s - 1 (inertial): err(4)/err(2) = "
             "%.3g in [2, 4] (3 if linear)", e4 / e2);
    free(u1);
    free(u2);
    free(u4);
    free(u8);

    /* refusals */
    cp_scenario *sc = NULL;
    cp_msg m;
    const char *big[1] = {"numerics.stokes_scale=40"};
    char text[2048];
    const char *a = strstr(scene, "AMP");
    snprintf(text, sizeof text, "%.*s%g%s", (int)(a - scene), scene, amp, a + 3);
    cp_status st = cp_scenario_load_string(text, "stokes.ini", big, 1, &sc, &m);
    cp_check_error(st, CP_ERR_UNSTABLE, &m, "exceeds 0.1",
                   "s = 40 with U = 5 um/s (Re = 0.2) refused");
    cp_check(strstr(m.text, "stokes_scale <= 20 passes") != NULL, "message names the largest s: %s",
             m.text);
    cp_scenario_destroy(&sc);
    const char *ovs[2] = {"numerics.stokes_scale=4", "analysis.velocity_scale=0 m/s"};
    st = cp_scenario_load_string(text, "stokes.ini", ovs, 2, &sc, &m);
    cp_check_error(st, CP_ERR_PARAM, &m, "needs [analysis] velocity_scale",
                   "s = 4 without velocity_scale refused");
    cp_scenario_destroy(&sc);
    const char *half[1] = {"numerics.stokes_scale=0.5"};
    st = cp_scenario_load_string(text, "stokes.ini", half, 1, &sc, &m);
    cp_check_error(st, CP_ERR_PARAM, &m, "must lie in [1, 1e6]", "s = 0.5 refused");
    cp_scenario_destroy(&sc);

    /* derived numbers */
    const char *s10[1] = {"numerics.stokes_scale=10"};
    st = cp_scenario_load_string(text, "stokes.ini", s10, 1, &sc, &m);
    if (cp_check_ok(st, &m, "s = 10 loads")) {
        cp_derived_list dl;
        memset(&dl, 0, sizeof dl);
        cp_scenario_derive(sc, &dl, &m);
        cp_check_rel(cp_derived_get(&dl, "Re"), 10 * 5e-6 * H / nu, 1e-12, "Re = s U H / nu");
        cp_check_rel(sc->dt, 10 * 1.67e-3, 1e-12, "dt = s dt_unscaled");
        cp_check_rel(sc->tau, 0.5 + 3 * nu * 1.67e-3 / 1e-8, 1e-12, "tau unchanged");
        cp_check_rel(cp_derived_get(&dl, "D_lattice.S"), 10 * 1.4e-9 * 1.67e-3 / 1e-8, 1e-12,
                     "D dt/dx^2 grows by s (D physical)");
        cp_derived_list_free(&dl);
    }
    cp_scenario_destroy(&sc);
    return cp_test_finish();
}
