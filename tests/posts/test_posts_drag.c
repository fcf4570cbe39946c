/* The drag per length of the paper's upright post in the coupled model (LBM +
 * IB + bead chain), against the resistive-force theory's 1/M0 of
 * `chemopost rft` (issue 18, item 3b), and the static deflection of a
 * flexible post against the RFT filament with the mapped B (item 3c).
 *
 * Set-up: a channel periodic in x and y with the floor and a ceiling (walls
 * in z), tau = 1 (the paper's nu = 1e-6 m^2/s with dx = 100 um, dt =
 * 1.67e-3 s), driven by a uniform body force f along x to a Poiseuille flow
 * u0(z) of 5 um/s (8.35e-5 lattice) at mid-post height z = 4. One post of
 * the paper's shape (5 beads, l0 = 1.75, d = 1, L = 8) stands at the box
 * centre; a stiff one (kappa_b = 1, 358 pN mm^2) bends by < 0.01 dx, so it
 * is held upright by its own springs. In the steady state the beads are at
 * rest, so the interpolated fluid velocity at every bead is zero (the IB
 * no-slip), and the beads' forces on the fluid are the drag: D = -sum F_x.
 *
 * What the measurement includes: the floor and the ceiling (a post on the
 * floor of a closed chamber, as in the paper), the periodic images of the
 * post (an array of spacing nx), and the bead chain's own shape (five
 * overlapping Peskin beads). The drag per length is referred to the flow
 * the RFT would see, the undisturbed u0 along the filament's axis (the same
 * box without the post, sampled with the trilinear no-slip interpolator of
 * `chemopost rft`, cp_rft_grid_sample):
 *   zeta_c = D / int_0^L u0(z) dz,   zeta_RFT = 1 / M0 = 8 pi eta / ln(e / eps^2),
 * eps = a / L with the scenario's default a = 1.3 dx (what `chemopost rft`
 * uses). The first moment (about the floor) is compared the same way.
 *
 * A flexible post (kappa_b = 0.3) in the same flow: its static tip
 * deflection against the linear Euler-Bernoulli deflection of the RFT
 * filament (clamped at z = 0, length L) under q(z) = zeta u0(z):
 *   delta = int_0^L q(z) z^2 (3L - z) / (6 B) dz,
 * with zeta = 1/M0 and B = kappa_b (no mapping), and with the mapping
 * (B = FACTOR_B kappa_b, zeta = FACTOR_DRAG / M0): the mapped filament must
 * give the coupled post's deflection. */
#include "posts.h"
#include "ib.h"
#include "lbm.h"
#include "rft.h"
#include "step.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* stated figures (measured here, 2026-12-14; the drag remeasured 2026-12-22
 * after the wall-cut stencil of peskin4 kept its even-odd condition, which
 * moved the anchor bead's weights: -0.24 % and -0.35 %; kernels/POSTS.md) */
#define DRAG_RATIO_16 1.7264 /* zeta_c M0, 24 x 24 x 16 */
#define DRAG_RATIO_10 2.0083 /* zeta_c M0, 24 x 24 x 10 (the paper's 1 mm) */
#define DRAG_TOL 1e-3
#define BEND_MAP_24 0.4850   /* B / kappa_b of the RFT filament, 24 x 24 x 10 */
#define BEND_MAP_TOL 3e-3
#define U_MID 8.35e-5   /* 5 um/s in lattice units */

typedef struct {
    int nx, ny, nz;
    double kappa;     /* 0: no post */
    long max_steps;
} box_case;

typedef struct {
    double *ux;       /* copy of the final ux field (double)             */
    double D, Mz;     /* drag and its moment about the floor             */
    double F[8], z[8], x[8]; /* per bead: -F_x, height, x displacement    */
    long steps;
} box_result;

static double f_body(const box_case *c)
{
    /* Poiseuille u0 = f z (H - z) / (2 eta) with eta = 1/6: U_MID at z = 4 */
    return U_MID / (3.0 * 4.0 * (c->nz - 4.0));
}

static void die(const char *w, const cp_msg *m)
{
    printf("FAIL  %s: %s\n", w, m->text);
    exit(1);
}

/* run the channel to a steady state (drag and flux change < 1e-7 per 1000
 * steps) and record the result */
static void run_box(const box_case *c, box_result *r)
{
    cp_msg m;
    cp_lbm_params lp;
    cp_lbm_params_default(&lp);
    lp.nx = c->nx; lp.ny = c->ny; lp.nz = c->nz;
    lp.periodic[0] = lp.periodic[1] = 1;
    lp.periodic[2] = 0;
    lp.tau = 1.0;
    lp.body_force[0] = f_body(c);
    cp_lbm *l = NULL;
    if (cp_lbm_create(&l, &lp, &m) != CP_OK) die("lattice", &m);
    cp_posts *ps = NULL;
    cp_ib *ib = NULL;
    if (c->kappa > 0) {
        cp_posts_params pp;
        cp_posts_params_default(&pp);
        pp.nx = c->nx; pp.ny = c->ny; pp.nz = c->nz;
        pp.periodic[0] = pp.periodic[1] = 1;
        cp_post_spec s;
        cp_post_spec_default(&s);
        s.x0 = c->nx / 2.0; s.y0 = c->ny / 2.0; s.kappa_b = c->kappa;
        if (cp_posts_create(&ps, &pp, 1, &s, &m) != CP_OK) die("posts", &m);
        cp_ib_params ip;
        cp_ib_params_default(&ip);
        ip.nx = c->nx; ip.ny = c->ny; ip.nz = c->nz;
        ip.periodic[0] = ip.periodic[1] = 1;
        ip.periodic[2] = 0;
        ip.max_beads = ps->nbeads;
        if (cp_ib_create(&ib, &ip, &m) != CP_OK) die("ib", &m);
    }
    cp_coupled_params cpp;
    cp_coupled_params_default(&cpp);
    cp_coupled *s = NULL;
    if (cp_coupled_create(&s, &cpp, l, ps, ib, NULL, 0, NULL, &m) != CP_OK) die("coupled", &m);
    double last = 0;
    long done = 0;
    for (; done < c->max_steps; done += 1000) {
        cp_coupled_run(s, 1000);
        if (cp_coupled_check(s, 0.9, 1.1, &m) != CP_OK) die("run", &m);
        double flux = 0, D = 0;
        for (size_t k = 0; k < l->ncells; k++) flux += l->ux[k];
        for (long b = 0; ps && b < ps->nbeads; b++) D -= ps->fx[b];
        double now = flux + 1e3 * D; /* both of order U ncells */
        if (done > 0 && fabs(now - last) < 1e-7 * fabs(now)) break;
        last = now;
    }
    r->steps = done + 1000;
    r->ux = malloc(l->ncells * sizeof *r->ux);
    for (size_t k = 0; k < l->ncells; k++) r->ux[k] = l->ux[k];
    r->D = r->Mz = 0;
    for (long b = 0; ps && b < ps->nbeads; b++) {
        r->F[b] = -ps->fx[b];
        r->z[b] = ps->z[b];
        r->x[b] = ps->x[b] - ps->spec[0].x0;
        r->D += r->F[b];
        r->Mz += r->F[b] * ps->z[b];
    }
    cp_coupled_destroy(&s);
    cp_ib_destroy(&ib);
    cp_posts_destroy(&ps);
    cp_lbm_destroy(&l);
}

/* u_x along the vertical line (x0, y0) of a stored field, as chemopost rft's
 * grid interpolator sees it (no-slip faces; x and y faces are far away) */
static double sample(const box_case *c, const double *ux, double z)
{
    /* only u_x is used; uy, uz point at ux (the sampler needs three arrays) */
    cp_rft_grid g = {c->nx, c->ny, c->nz, 1.0, {0, 0, 0}, ux, ux, ux, NULL, NULL, NULL};
    double X[3] = {c->nx / 2.0, c->ny / 2.0, z}, u[3];
    cp_rft_grid_sample(&g, X, u);
    return u[0];
}

/* int_0^L w(z) u(z) dz by the midpoint rule on 800 points (u is piecewise
 * linear between cell centres, so the error is ~1e-6 relative) */
static double integrate(const box_case *c, const double *ux, double L, int weight)
{
    const int n = 800;
    double s = 0;
    for (int i = 0; i < n; i++) {
        double z = (i + 0.5) * L / n;
        double w = weight == 0 ? 1 : weight == 1 ? z : z * z * (3 * L - z) / 6;
        s += w * sample(c, ux, z);
    }
    return s * L / n;
}

/* stiff post in box c: prints the drag figures, returns zeta_c M0; *r0 gets
 * the no-post field (caller frees r0->ux) */
static double measure_drag(const box_case *c, double zeta_rft, box_result *r0, double *u4)
{
    const double L = 8.0;
    box_case c0 = *c;
    c0.kappa = 0;
    box_result r1;
    run_box(&c0, r0);
    run_box(c, &r1);
    const double I0 = integrate(&c0, r0->ux, L, 0), I1 = integrate(&c0, r0->ux, L, 1);
    const double Is = integrate(&c0, r1.ux, L, 0);
    const double ratio = r1.D / I0 / zeta_rft;
    *u4 = sample(&c0, r0->ux, 4.0);
    printf("      box %d x %d x %d, kappa_b = %g: u0(4) = %.4e (Poiseuille %.4e), %ld + %ld "
           "steps\n        drag D = %.5e, zeta_c = D / int_0^L u0 = %.5f = %.4f / M0; moment "
           "about the floor %.5e = %.4f x RFT's\n        the flow with the post, sampled on "
           "its axis: int u = %.4f of int u0; tip displaced %.2e\n        per bead -F_x / "
           "(u0(z) L/5):", c->nx, c->ny, c->nz, c->kappa, sample(&c0, r0->ux, 4.0), U_MID,
           r0->steps, r1.steps, r1.D, r1.D / I0, ratio, r1.Mz, r1.Mz / (zeta_rft * I1),
           Is / I0, r1.x[4]);
    for (int b = 0; b < 5; b++)
        printf(" z %.2f: %.3f", r1.z[b], r1.F[b] / (sample(&c0, r0->ux, r1.z[b]) * L / 5));
    printf("\n");
    free(r1.ux);
    return ratio;
}

/* flexible post in box c (u0 from r0): returns the coupled tip deflection;
 * *eb1 gets the linear EB deflection of the RFT filament with B = 1 and
 * zeta = 1/M0 in the same u0 */
static double measure_bend(const box_case *c, const box_result *r0, double M0, double *eb1)
{
    box_result r;
    run_box(c, &r);
    box_case c0 = *c;
    c0.kappa = 0;
    *eb1 = integrate(&c0, r0->ux, 8.0, 2) / M0;
    printf("      flexible post kappa_b = %g in %d x %d x %d: %ld steps, tip deflection %.5e "
           "(bead 0 %.2e), drag %.5e\n", c->kappa, c->nx, c->ny, c->nz, r.steps, r.x[4], r.x[0],
           r.D);
    free(r.ux);
    return r.x[4];
}

int main(int argc, char **argv)
{
    omp_set_num_threads(1);
    const double L = 8.0, eta = 1.0 / 6.0;
    const double M0 = cp_rft_mobility(eta, 1.3 / L), zeta_rft = 1.0 / M0;
    printf("      RFT (chemopost rft, a = 1.3 dx, L = 8 dx): 1/M0 = 8 pi eta / ln(e/eps^2) = "
           "%.5f (lattice, eta = 1/6) = %.5f eta\n", zeta_rft, zeta_rft / eta);
    box_result r0;
    if (argc >= 4) { /* one box on request: test_posts_drag NX NY NZ [KAPPA] */
        box_case c = {atoi(argv[1]), atoi(argv[2]), atoi(argv[3]), 1.0, 200000};
        double u4;
        measure_drag(&c, zeta_rft, &r0, &u4);
        if (argc == 5) {
            c.kappa = atof(argv[4]);
            double eb1, dc = measure_bend(&c, &r0, M0, &eb1);
            printf("      the RFT filament (1/M0) deflects as the coupled post with B = %.4f "
                   "kappa_b\n", eb1 / dc / c.kappa);
        }
        free(r0.ux);
        return 0;
    }
    /* the ctest cases: the 24 x 24 cross-section at the paper's chamber
     * height (10 cells) and at 16; 32 x 32 and 48 x 48 boxes (RFT.md) by hand */
    box_case cases[2] = {{24, 24, 16, 1.0, 40000}, {24, 24, 10, 1.0, 40000}};
    const double stated[2] = {DRAG_RATIO_16, DRAG_RATIO_10};
    for (int k = 0; k < 2; k++) {
        double u4 = 0, ratio = measure_drag(&cases[k], zeta_rft, &r0, &u4);
        char w[300];
        snprintf(w, sizeof w, "%d x %d x %d: undisturbed u0(z = 4) vs Poiseuille %.4e (tol 1%%: "
                 "BGK bounce-back at tau = 1 moves the no-slip plane by O(1/H^2))", cases[k].nx,
                 cases[k].ny, cases[k].nz, U_MID);
        cp_check_rel(u4, U_MID, 0.01, w);
        snprintf(w, sizeof w, "%d x %d x %d: the stiff post's drag per length over the RFT's, "
                 "zeta_c M0 (stated %.4f; tol %.0e: the steady-state criterion, 1e-7 per 1000 "
                 "steps, and round-off)", cases[k].nx, cases[k].ny, cases[k].nz, stated[k],
                 DRAG_TOL);
        cp_check_rel(ratio, stated[k], DRAG_TOL, w);
        if (k == 0) free(r0.ux);
    }
    box_case flex = {24, 24, 10, 0.3, 200000};
    double eb1, dc = measure_bend(&flex, &r0, M0, &eb1);
    free(r0.ux);
    const double Bmap = eb1 / dc / flex.kappa; /* B / kappa_b of the RFT filament, own 1/M0 */
    printf("      RFT filament (1/M0, linear EB) in the same u0: B = kappa_b deflects %.5e; it "
           "deflects as the coupled post with B = %.4f kappa_b\n", eb1 / flex.kappa, Bmap);
    cp_check_rel(Bmap, BEND_MAP_24, BEND_MAP_TOL,
                 "24 x 24 x 10, kappa_b = 0.3: B of the RFT filament (own 1/M0) that gives the "
                 "coupled post's static tip deflection, over kappa_b (stated; tol 3e-3: the "
                 "nonlinearity (delta/L)^2 = 1e-3 of either side's linear reading, and the "
                 "steady-state criterion)");
    cp_check(CP_RFT_CHAIN_BENDING_FACTOR <= Bmap && CP_RFT_CHAIN_BENDING_FACTOR >= 0.90 * Bmap,
             "chemopost rft --map-kappa's factor %.3g (rft.h) lies between this 24 x 24 figure "
             "%.4f and 0.90 of it (larger boxes lower it: 48 x 48 gives 0.94 of it, RFT.md)",
             CP_RFT_CHAIN_BENDING_FACTOR, Bmap);
    return cp_test_finish();
}
