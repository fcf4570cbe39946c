/* The effective bending stiffness of the paper's 5-bead post (issue 18,
 * item 3a): what Euler-Bernoulli stiffness B_eff names the same post as the
 * chain's kappa_b, measured with the post module's own forces (no fluid).
 *
 * The post: N = 5 beads, l0 = 1.75, bead 0 at d = 1 above the floor, so its
 * tip is at L = d + (N - 1) l0 = 8 (0.8 mm), the length the RFT filament of
 * `chemopost rft` has, clamped at the floor. A lateral load is held fixed
 * and the chain relaxed (overdamped beads, no_fluid) to equilibrium; the tip
 * deflection delta = x_tip - x_bead0 (a displaced anchor translates the whole
 * chain: the clamp's ghost tangent is fixed, so bending does not see it) is
 * compared with the clamped-free beam of length L:
 *   uniform q per length, equal forces q L / N on all N beads (what a uniform
 *     flow gives beads of equal drag; bead 0's share goes into the anchor):
 *     delta = q L^4 / (8 B_eff);
 *   a tip force P: delta = P L^3 / (3 B_eff).
 * B_eff / kappa_b is the factor; deflections are 1e-3 L (linear regime:
 * the factor changes by (delta/L)^2 ~ 1e-6), so it does not depend on
 * kappa_b. The stated figures below are the measured ones; the tolerances
 * cover the relaxation residual (1e-8 of the load) and round-off, so any
 * change of the bending discretisation (clamp, lumping, N, l0) fails them.
 *
 * The first clamped-free mode: the model's beads have no mass (they move
 * with the fluid, paper eq. 1), so there is no vibration frequency; the
 * meaningful dynamic figure of an overdamped post is the decay rate of its
 * slowest bending mode, sigma_1 = (beta_1 L)^4 B / (zeta L^4),
 * (beta_1 L)^4 = 12.362, for a drag zeta per length. With overdamped beads
 * of mobility M each (the same drag on every bead, as for the static load)
 * zeta = N / (M L); the released chain's tip decays at the measured rate,
 * which names a dynamic B_eff. */
#include "posts.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* Stated figures (measured here, 2026-12-14; kernels/POSTS.md). */
#define FACTOR_UNIFORM 0.918592 /* B_eff / kappa_b, uniform load, L = 8   */
#define FACTOR_SHEAR 0.823243   /* B_eff / kappa_b, load q ~ z, L = 8     */
#define FACTOR_TIP 1.061484     /* B_eff / kappa_b, tip force, L = 8      */
/* first-mode decay, B_eff / kappa_b with zeta = N/(M L), at kappa_b = 1 and
 * k_anchor = 2; the linear chain model gives 0.7973 for kappa_b << k_anchor
 * (the paper's 1.6e-4 .. 1.4e-3 against 0.5): POSTS.md */
#define FACTOR_MODE 0.792752
#define FACTOR_TOL 2e-4         /* relative                               */

#define BETA1L4 12.3623633      /* (1.87510407)^4 */

/* the paper's post in a box with walls only in z (no lateral wall force) */
static cp_posts *make_post(double kappa, cp_msg *m)
{
    cp_posts_params p;
    cp_posts_params_default(&p);
    p.nx = 16; p.ny = 16; p.nz = 14;
    p.periodic[0] = p.periodic[1] = 1;
    p.no_fluid = 1;
    p.k_anchor = 2.0; /* the anchor shifts bead 0 only; stiffer: faster */
    cp_post_spec s;
    cp_post_spec_default(&s);
    s.x0 = 8; s.y0 = 8; s.a = 1.327; s.kappa_b = kappa;
    cp_posts_stability st;
    p.dt = 1.0;
    cp_posts_check(&p, 1, &s, &st, m);
    p.dt = 0.9 * st.dt_total;
    cp_posts *ps = NULL;
    if (cp_posts_create(&ps, &p, 1, &s, m) != CP_OK) return NULL;
    return ps;
}

/* Relax under the fixed lateral loads f[] (x, per bead) until the largest
 * lateral force residual is below tol * max|f|; returns the steps taken. */
static long relax(cp_posts *ps, const double *f, double tol, double *res_out)
{
    const int N = (int)ps->nbeads;
    double fbig = 0;
    for (int i = 0; i < N; i++) fbig = fmax(fbig, fabs(f[i]));
    for (long it = 0; it < 2000000; it++) {
        cp_posts_forces(ps);
        double res = 0;
        for (int i = 0; i < N; i++) {
            ps->fx[i] += f[i];
            res = fmax(res, fabs(ps->fx[i]));
        }
        *res_out = res / fbig;
        if (res < tol * fbig) return it;
        cp_posts_advance(ps);
    }
    return -1;
}

static double tip_deflection(const cp_posts *ps)
{
    return ps->x[ps->nbeads - 1] - ps->x[0];
}

/* B_eff / kappa_b from a static load: shape 0 uniform q, 1 growing as z
 * (q(z) = q z / L, a shear flow over the floor), 2 a tip force */
static const char *const shape_name[3] = {"uniform", "shear (q ~ z)", "tip"};
static double static_factor(double kappa, int shape, double *delta_over_L)
{
    cp_msg m;
    cp_posts *ps = make_post(kappa, &m);
    if (!ps) {
        cp_check(0, "create the paper's post: %s", m.text);
        return NAN;
    }
    const int N = (int)ps->nbeads;
    const double L = ps->spec[0].d + (N - 1) * ps->spec[0].l0;
    /* loads giving delta ~ 1e-3 L with B_eff ~ kappa; bead i carries the
     * load of a length L/N at its height z_i */
    const double q = 8 * kappa * 1e-3 / pow(L, 3), P = 3 * kappa * 1e-3 / (L * L);
    const int tip = shape == 2;
    double f[64] = {0};
    for (int i = 0; i < N; i++)
        f[i] = tip ? (i == N - 1 ? P : 0) : q * L / N * (shape == 1 ? ps->z[i] / L : 1.0);
    double res;
    long it = relax(ps, f, 1e-8, &res);
    const double d = tip_deflection(ps);
    *delta_over_L = d / L;
    /* EB clamped-free tip deflections: q L^4/8B, 11 q L^4/120B (q z/L), P L^3/3B */
    const double B_eff = tip ? P * L * L * L / (3 * d)
                             : q * pow(L, 4) / d * (shape == 1 ? 11.0 / 120.0 : 1.0 / 8.0);
    printf("      %s load, kappa_b = %g: relaxed in %ld steps (residual %.1e), tip deflection %.6e L, "
           "B_eff = %.6g kappa_b (L = %g; with the clamp half a bond below bead 0, "
           "L_c = %g: %.6g)\n", shape_name[shape], kappa, it, res, d / L, B_eff / kappa, L,
           L - ps->spec[0].d + 0.5 * ps->spec[0].l0,
           B_eff / kappa * pow((L - ps->spec[0].d + 0.5 * ps->spec[0].l0) / L, tip ? 3 : 4));
    cp_posts_destroy(&ps);
    return B_eff / kappa;
}

/* decay rate of the slowest mode of the released chain -> B_eff / kappa_b */
static double mode_factor(double kappa)
{
    cp_msg m;
    cp_posts *ps = make_post(kappa, &m);
    if (!ps) {
        cp_check(0, "create the paper's post: %s", m.text);
        return NAN;
    }
    const int N = (int)ps->nbeads;
    const double L = ps->spec[0].d + (N - 1) * ps->spec[0].l0;
    double f[64] = {0};
    for (int i = 0; i < N; i++) f[i] = 8 * kappa * 1e-3 / pow(L, 3) * L / N;
    double res;
    relax(ps, f, 1e-6, &res);
    /* released: the tip decays as a sum of modes; the second decays
     * (4.694 / 1.875)^4 = 39x faster, so between 1e-2 and 1e-4 of the start
     * the first alone is left (its share of the others < 1e-30) */
    const double d0 = tip_deflection(ps), dt = ps->par.dt;
    double t = 0, t1 = -1, d1 = 0, rate = NAN;
    for (long it = 0; it < 50000000; it++) {
        cp_posts_forces(ps);
        cp_posts_advance(ps);
        t += dt;
        double d = tip_deflection(ps);
        if (t1 < 0 && d < 1e-2 * d0) { t1 = t; d1 = d; }
        if (d < 1e-4 * d0) {
            rate = log(d1 / d) / (t - t1);
            break;
        }
    }
    /* the explicit update damps exp(-sigma dt) as (1 - sigma dt): the
     * measured per-step factor gives sigma = -ln(1 - s dt) / dt exactly;
     * undo that to get the continuous-time rate */
    const double s_cont = (1 - exp(-rate * dt)) / dt;
    const double M = 1.0 / (6 * M_PI * ps->par.eta * ps->spec[0].a);
    const double zeta = N / (M * L);
    const double B_eff = s_cont * zeta * pow(L, 4) / BETA1L4;
    printf("      released chain: slowest-mode rate %.6e per unit time (continuous-time "
           "%.6e, dt = %.4g), bead mobility M = %.5g, zeta = N / (M L) = %.5g: B_eff = "
           "%.6g kappa_b\n", rate, s_cont, dt, M, zeta, B_eff / kappa);
    cp_posts_destroy(&ps);
    return B_eff / kappa;
}

int main(void)
{
    double dl = 0;
    /* linear statics: the factor does not depend on kappa_b; two values
     * (the second relaxes 10x slower) show it */
    const double kappas[2] = {1.0, 0.1};
    const double stated[3] = {FACTOR_UNIFORM, FACTOR_SHEAR, FACTOR_TIP};
    static const char *const eb[3] = {"q L^4/(8B)", "11 q L^4/(120B)", "P L^3/(3B)"};
    for (int k = 0; k < 2; k++)
        for (int sh = 0; sh < 3; sh++) {
            char w[320];
            double F = static_factor(kappas[k], sh, &dl);
            snprintf(w, sizeof w, "%s load, kappa_b = %g: B_eff / kappa_b vs EB %s, L = 8 "
                     "(stated %.6f, tol %.0e: relaxation residual 1e-8 of the load + "
                     "(delta/L)^2 = %.0e)", shape_name[sh], kappas[k], eb[sh], stated[sh],
                     FACTOR_TOL, dl * dl);
            cp_check_rel(F, stated[sh], FACTOR_TOL, w);
        }
    double fm = mode_factor(1.0);
    cp_check_rel(fm, FACTOR_MODE, FACTOR_TOL,
                 "first clamped-free mode of the overdamped chain: B_eff / kappa_b from its decay "
                 "rate 12.362 B/(zeta L^4), zeta = N/(M L), L = 8, kappa_b = 1, k_anchor = 2 (stated, tol 2e-4: the fit "
                 "window's share of the second mode < 1e-30, rate read to round-off)");
    return cp_test_finish();
}
