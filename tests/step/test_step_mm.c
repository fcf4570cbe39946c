/* Well-mixed Michaelis-Menten and positivity through the whole coupled step.
 *
 * One CAT-coated post of two beads in a closed 6^3 box, diffusion close to
 * the FTCS limit (D = 0.16) so the box stays mixed: the mean concentration
 * follows dC/dt = -(S r_m / V) C / (K_M + C), whose solution is given
 * implicitly by K_M ln(C/C0) + C - C0 = -(S r_m / V) t (equivalently a Lambert
 * W). Tolerance 1e-3 relative: the bead sees the locally depleted C, lower
 * than the mean by ~ r/(D L) ~ 2e-4 of C here (half-life 1e5 steps), and
 * explicit Euler adds (k dt)/2 ~ 1e-5; both well inside. Compared up to the
 * time C falls to 0.2 C0 (below that the depleted zone dominates for
 * K_M << C0).
 *
 * Mass balances (consumed = lost, fuel + product = initial): 1e-10 in
 * double; in float 1e-3. A float cell changes by ~3e-6 of C per step (175
 * of 216 units over ~2.4e5 steps in 216 cells) against half an ulp of
 * 3e-8 C, so every stored update can round by up to 1 % of itself, and the
 * rounding of a slowly varying increment has a sign that persists: the
 * balance can drift by up to ~1e-2 of the amount, it drifted by 1.07e-4
 * (consumed = lost) and 0.99e-4 (fuel + product) in the runs of
 * 2026-12-22. 1e-3 keeps a factor 10 over what was seen and still catches a
 * lost source (a bead's share is 1/2 of the amount). */
#include "scene.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>

/* C(t) from K_M ln(C/C0) + C - C0 + k t = 0 (Newton on ln C, monotone) */
static double mm_exact(double C0, double KM, double k, double t)
{
    double L = log(C0), target = KM * log(C0) + C0 - k * t;
    for (int it = 0; it < 200; it++) {
        double C = exp(L);
        double f = KM * L + C - target, df = KM + C;
        double dL = f / df;
        L -= dL;
        if (fabs(dL) < 1e-15) break;
    }
    return exp(L);
}

static void well_mixed(double KM, const char *label)
{
    const double C0 = 1.0, V = 216.0, t_half = 1e5;
    const double k = (KM * log(2.0) + 0.5 * C0) / t_half; /* S r_m / V */
    scene_spec p;
    scene_spec_default(&p);
    p.nx = p.ny = p.nz = 6;
    scene_add_post(&p, 3.0, 3.0, CP_COAT_CAT);
    p.post[0].nbeads = 2;
    p.nspecies = 1;
    p.sp[0] = (cp_ard_species){.name = "fuel", .D = 0.16, .g_beta = 0, .c0 = C0, .use_source = 1};
    p.nenz = 1;
    p.enz[0] = (cp_enzyme){.coating = CP_COAT_CAT, .reactant = 0, .product = -1,
                           .rate = k * V / 2, .K_M = KM};
    scene sc;
    scene_build(&sc, &p);
    double worst = 0;
    long t = 0;
    for (int block = 0; block < 40; block++) {
        long n = 10000;
        cp_coupled_run(sc.s, n);
        t += n;
        double mean = cp_ard_total(sc.ard, 0) / V;
        double ex = mm_exact(C0, KM, k, (double)t);
        if (ex < 0.2 * C0) break;
        worst = fmax(worst, fabs(mean - ex) / ex);
    }
    char what[160];
    snprintf(what, sizeof what, "well-mixed MM, %s: max relative error of the mean C over time", label);
    cp_check(worst <= CP_TOL(1e-3, 2e-3), "%s = %.3e (tol %.0e)", what, worst, CP_TOL(1e-3, 2e-3));
    double consumed = sc.s->consumed[0], lost = C0 * V - cp_ard_total(sc.ard, 0);
    cp_check_rel(consumed, lost, CP_TOL(1e-10, 1e-3), "amount consumed by the enzyme = amount lost from the box");
    scene_destroy(&sc);
}

static void positivity(void)
{
    /* a fast enzyme at the reaction-step limit (r dt / K_M = 0.1) in a small
     * box with slow diffusion: it empties its neighbourhood */
    scene_spec p;
    scene_spec_default(&p);
    p.nx = p.ny = 6;
    p.nz = 6;
    scene_add_post(&p, 3.0, 3.0, CP_COAT_CAT);
    p.post[0].nbeads = 2;
    p.nspecies = 2;
    p.sp[0] = (cp_ard_species){.name = "fuel", .D = 0.01, .c0 = 1.0, .use_source = 1};
    p.sp[1] = (cp_ard_species){.name = "product", .D = 0.01, .c0 = 0.0, .use_source = 1};
    p.nenz = 1;
    p.enz[0] = (cp_enzyme){.coating = CP_COAT_CAT, .reactant = 0, .product = 1, .rate = 0.005,
                           .K_M = 0.05};
    scene sc;
    scene_build(&sc, &p);
    double cmin = 1e300, t0 = cp_ard_total(sc.ard, 0);
    for (int b = 0; b < 40; b++) {
        cp_coupled_run(sc.s, 1000);
        for (size_t c = 0; c < sc.ard->ncells; c++)
            cmin = fmin(cmin, fmin((double)sc.ard->c[0][c], (double)sc.ard->c[1][c]));
    }
    cp_check(cmin >= 0, "fast enzyme: concentrations never negative (min %.3e)", cmin);
    double f = cp_ard_total(sc.ard, 0), pr = cp_ard_total(sc.ard, 1);
    cp_check(f < 0.5 * t0, "the enzyme consumed most of the fuel (%.3g of %.3g left)", f, t0);
    cp_check_rel(f + pr, t0, CP_TOL(1e-10, 1e-3), "fuel + product = initial fuel (what is consumed is produced)");
    scene_destroy(&sc);
}

int main(void)
{
    /* a 6^3 box: one thread (a team's barriers would cost more than the
     * 216-cell sweeps); thread independence is test_step_threads' job */
    omp_set_num_threads(1);
    well_mixed(0.01, "K_M = C0/100");
    well_mixed(1.0, "K_M = C0");
    well_mixed(100.0, "K_M = 100 C0");
    positivity();
    return cp_test_finish();
}
