/* The flow a coated post drives (paper Fig. 1c) and its symmetry.
 *
 * A post at the centre of the paper's 40 x 40 x 10 box consumes the fuel.
 * CAT: the fuel is the denser component (g beta > 0), so the depleted fluid
 * at the post is lighter, rises, and the box circulates inward along the
 * floor and outward along the ceiling. UR (one field per reaction, beta_eff
 * < 0 as in DESIGN.md): the reverse. Posts frozen, exaggerated diffusion and
 * rate so the flow forms within a few thousand steps.
 *
 * Symmetry: the box and a centred post are invariant under x -> 40 - x,
 * y -> 40 - y and x <-> y; so must the flow be after 10^4 steps (posts
 * free). The arithmetic is not mirror-symmetric bit for bit (sums run in
 * one direction), so the flow agrees with its mirror image to round-off that
 * the stable flow does not amplify: 1e-10 of max |u| in double, 1e-4 in
 * float (eps_float ~ 6e-8 times the growth of differences over 10^4 steps). */
#include "scene.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>

static void centred(scene_spec *p, int coating, double g_beta)
{
    scene_spec_default(p);
    scene_add_post(p, 20.0, 20.0, coating);
    p->nspecies = 1;
    p->sp[0] = (cp_ard_species){.name = "fuel", .D = 0.02, .g_beta = g_beta, .c0 = 1.0,
                                .use_source = 1};
    p->nenz = 1;
    p->enz[0] = (cp_enzyme){.coating = coating, .reactant = 0, .product = -1, .rate = 0.02,
                            .K_M = 1.0};
}

/* mean radial velocity in the ring 4 <= r <= 16 around the centre, layer z */
static double radial(const cp_lbm *l, int z)
{
    double s = 0;
    int n = 0;
    for (int y = 0; y < l->ny; y++)
        for (int x = 0; x < l->nx; x++) {
            double dx = x + 0.5 - 20, dy = y + 0.5 - 20, r = sqrt(dx * dx + dy * dy);
            if (r < 4 || r > 16) continue;
            size_t c = (size_t)x + l->nx * ((size_t)y + (size_t)l->ny * z);
            s += (l->ux[c] * dx + l->uy[c] * dy) / r;
            n++;
        }
    return s / n;
}

static void direction(int coating, double g_beta, const char *name, double sign_floor)
{
    scene_spec p;
    centred(&p, coating, g_beta);
    p.cp.freeze_posts = 1;
    scene sc;
    scene_build(&sc, &p);
    cp_coupled_run(sc.s, 3000);
    double fl = radial(sc.lbm, 0), ce = radial(sc.lbm, sc.lbm->nz - 1);
    cp_check(sign_floor * fl > 0 && sign_floor * ce < 0,
             "%s post: radial velocity at the floor %.3e (%s), at the ceiling %.3e (%s)", name, fl,
             sign_floor < 0 ? "inward expected" : "outward expected", ce,
             sign_floor < 0 ? "outward expected" : "inward expected");
    scene_destroy(&sc);
}

static void symmetry(void)
{
    scene_spec p;
    centred(&p, CP_COAT_CAT, 1e-3);
    scene sc;
    scene_build(&sc, &p);
    cp_coupled_run(sc.s, 10000);
    const cp_lbm *l = sc.lbm;
    int N = l->nx, nz = l->nz;
    double umax = 0, dmx = 0, dmy = 0, dxy = 0;
#define U(a, i, j, k) ((double)l->a[(size_t)(i) + (size_t)N * ((size_t)(j) + (size_t)N * (k))])
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                umax = fmax(umax, fabs(U(ux, i, j, k)) + fabs(U(uy, i, j, k)) + fabs(U(uz, i, j, k)));
                /* x -> 40 - x: ux flips, uy and uz stay */
                dmx = fmax(dmx, fabs(U(ux, i, j, k) + U(ux, N - 1 - i, j, k)) +
                                    fabs(U(uy, i, j, k) - U(uy, N - 1 - i, j, k)) +
                                    fabs(U(uz, i, j, k) - U(uz, N - 1 - i, j, k)));
                dmy = fmax(dmy, fabs(U(uy, i, j, k) + U(uy, i, N - 1 - j, k)) +
                                    fabs(U(ux, i, j, k) - U(ux, i, N - 1 - j, k)) +
                                    fabs(U(uz, i, j, k) - U(uz, i, N - 1 - j, k)));
                /* x <-> y: ux and uy swap */
                dxy = fmax(dxy, fabs(U(ux, i, j, k) - U(uy, j, i, k)) +
                                    fabs(U(uz, i, j, k) - U(uz, j, i, k)));
            }
    const double tol = CP_TOL(1e-10, 1e-4);
    cp_check(umax > 1e-6, "the centred CAT post drives a flow (max |u| = %.3e)", umax);
    cp_check(dmx <= tol * umax, "mirror x -> L - x: max deviation / max |u| = %.3e (tol %.0e)", dmx / umax, tol);
    cp_check(dmy <= tol * umax, "mirror y -> L - y: max deviation / max |u| = %.3e (tol %.0e)", dmy / umax, tol);
    cp_check(dxy <= tol * umax, "diagonal x <-> y: max deviation / max |u| = %.3e (tol %.0e)", dxy / umax, tol);
    /* and the post stays upright */
    const cp_posts *ps = sc.posts;
    long tip = ps->nbeads - 1;
    double off = hypot(ps->x[tip] - 20.0, ps->y[tip] - 20.0);
    cp_check(off <= CP_TOL(1e-9, 1e-3), "centred CAT post stays upright: tip offset %.3e cells", off);
    scene_destroy(&sc);
}

int main(void)
{
    direction(CP_COAT_CAT, 1e-3, "CAT (fuel denser than products)", -1);
    direction(CP_COAT_UR, -1e-3, "UR (beta_eff < 0)", +1);
    symmetry();
    return cp_test_finish();
}
