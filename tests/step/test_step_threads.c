/* The whole coupled step is bitwise identical for 1 and 2 threads: two posts
 * (CAT and passive), two species (fuel and an explicit product), buoyancy
 * of both, 300 steps; populations, moments, concentrations and beads. And
 * the few-beads path (IB, posts and enzymes by one thread inside a single)
 * is bitwise identical to the team path (every phase work-shared), both
 * with 2 threads. */
#include "scene.h"
#include "cp_test.h"

#include <omp.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static void build(scene *sc, long alone_below, int k_chem, int k_ib)
{
    scene_spec p;
    scene_spec_default(&p);
    scene_add_post(&p, 20.0, 20.0, CP_COAT_CAT);
    scene_add_post(&p, 33.0, 31.0, CP_COAT_NONE);
    p.nspecies = 2;
    p.sp[0] = (cp_ard_species){.name = "fuel", .D = 0.02, .g_beta = 2e-3, .c0 = 1.0, .use_source = 1};
    p.sp[1] = (cp_ard_species){.name = "product", .D = 0.03, .g_beta = -1e-3, .c0 = 0.0, .use_source = 1};
    p.nenz = 1;
    p.enz[0] = (cp_enzyme){.coating = CP_COAT_CAT, .reactant = 0, .product = 1, .rate = 0.05, .K_M = 0.5};
    /* IB every 2 steps needs softer bonds for the explicit bead update
     * (lambda M dt^2 <= 4, kernels/POSTS.md) */
    if (k_ib > 1)
        for (int i = 0; i < p.nposts; i++) p.post[i].k_s = 0.5;
    p.enz[0].rate /= k_chem; /* the reaction-step limit holds for k_chem dt */
    p.cp.alone_below = alone_below;
    p.cp.k_chem = k_chem;
    p.cp.k_ib = k_ib;
    scene_build(sc, &p);
}

/* 1 when the two scenes hold the same state bit for bit; says what differs */
static int same_state(const scene *a, const scene *b, const char *what)
{
    const cp_lbm *la = a->lbm, *lb = b->lbm;
    size_t n = la->ncells;
    int pops = memcmp(la->fbuf, lb->fbuf, CP_Q * la->stride * sizeof(cp_real)) == 0;
    int mom = memcmp(la->ux, lb->ux, n * sizeof(cp_real)) == 0 &&
              memcmp(la->uy, lb->uy, n * sizeof(cp_real)) == 0 &&
              memcmp(la->uz, lb->uz, n * sizeof(cp_real)) == 0 &&
              memcmp(la->rho, lb->rho, n * sizeof(cp_real)) == 0;
    int chem = 1;
    for (int j = 0; j < 2; j++) chem &= memcmp(a->ard->c[j], b->ard->c[j], n * sizeof(cp_real)) == 0;
    long nb = a->posts->nbeads;
    int beads = memcmp(a->posts->x, b->posts->x, nb * sizeof(double)) == 0 &&
                memcmp(a->posts->y, b->posts->y, nb * sizeof(double)) == 0 &&
                memcmp(a->posts->z, b->posts->z, nb * sizeof(double)) == 0;
    cp_check(pops, "%s: populations bitwise equal (300 coupled steps)", what);
    cp_check(mom, "%s: moments bitwise equal", what);
    cp_check(chem, "%s: both species bitwise equal", what);
    cp_check(beads, "%s: bead positions bitwise equal", what);
    cp_check(a->s->consumed[0] == b->s->consumed[0], "%s: consumed totals equal (%.17g)", what,
             a->s->consumed[0]);
    return pops && mom && chem && beads;
}

int main(void)
{
    /* every step complete (k = 1), then sub-cycled (chemistry and IB every
     * 2 steps: every other step starts with the sweep, where the few-beads
     * path must not let a thread run ahead) */
    const int ks[2][2] = {{1, 1}, {2, 2}};
    for (int v = 0; v < 2; v++) {
        const int kc = ks[v][0], ki = ks[v][1];
        char what[3][96];
        snprintf(what[0], sizeof what[0], "k_chem %d, k_ib %d: 1 vs 2 threads", kc, ki);
        snprintf(what[1], sizeof what[1], "k_chem %d, k_ib %d: few-beads vs team path", kc, ki);
        scene a, b, c;
        build(&a, -1, kc, ki);
        build(&b, -1, kc, ki);
        build(&c, 0, kc, ki);
        cp_check(a.s->alone && !c.s->alone,
                 "the default scene takes the few-beads path, alone_below = 0 the team path");
        omp_set_num_threads(1);
        cp_coupled_run(a.s, 300);
        omp_set_num_threads(2);
        cp_coupled_run(b.s, 300);
        cp_coupled_run(c.s, 300);
        same_state(&a, &b, what[0]);
        same_state(&b, &c, what[1]);
        cp_check(a.s->step == 300 && b.s->step == 300 && c.s->step == 300,
                 "300 steps counted (%ld, %ld, %ld)", a.s->step, b.s->step, c.s->step);
        /* the comparison means something only if the passive post moved */
        long tip = a.posts->nbeads - 1;
        double moved = hypot(a.posts->x[tip] - 33.0, a.posts->y[tip] - 31.0);
        cp_check(moved > 1e-9, "the passive post's tip moved (%.3e cells)", moved);
        scene_destroy(&a);
        scene_destroy(&b);
        scene_destroy(&c);
    }
    return cp_test_finish();
}
