/* The lattice's checkerboard stays decoupled from the posts (issue 18).
 *
 * In a box of bounce-back walls the D3Q19 lattice carries the staggered
 * momentum j_z = A (-1)^(z + n), uniform in x and y, as an exact eigenmode
 * of eigenvalue -1 at any tau: its populations stay at equilibrium and
 * bounce-back maps it onto itself, so nothing damps it (kernels/delta.h).
 * Peskin's 4-point kernel does not see it (its even-odd condition: the
 * weights on even and on odd cells sum to 1/2 each). Where a wall cut the
 * stencil of the anchor beads and the weights were renormalised as one sum,
 * the anchors saw the mode and their stiff springs pumped it: the Fig. 8A
 * array (25 posts) grew it e-fold every ~5 min until the Re watchdog
 * stopped the run.
 *
 * Here: 4 upright passive posts (the Fig. 8A stiffness at stokes_scale 2:
 * 0.057 x 46 pN mm^2 -> 3.7e-3 in lattice units), one post per 36 cells of
 * floor (Fig. 8A: one per 64), the mode seeded at A = 1e-6, 60 000 steps.
 * With the one-sum renormalisation |A| grew 3.9x over these steps (measured
 * with it put back); with the parity renormalisation the mode must stay
 * neutral: |A(N)| / |A(0)| within [0.99, 1.01] (the bulk lattice keeps it
 * exactly up to its O(u^2) terms, 1e-12 relative here; 1 % leaves room for
 * the round-off of 60 000 steps and nothing for a growth rate of the old
 * kind, which gives +290 %).
 */
#include "scene.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

/* The mean of (-1)^z u_z over the fluid cells: the checkerboard's amplitude */
static double staggered(const cp_lbm *l)
{
    double m = 0;
    for (size_t c = 0; c < l->ncells; c++) {
        int z = (int)(c / ((size_t)l->nx * l->ny));
        m += (z & 1 ? -1.0 : 1.0) * (double)l->uz[c];
    }
    return m / (double)l->ncells;
}

int main(void)
{
    scene_spec p;
    scene_spec_default(&p);
    p.nx = p.ny = 12;
    p.nz = 10;
    const double xy[4][2] = {{3, 3}, {9, 3}, {3, 9}, {9, 9}};
    for (int i = 0; i < 4; i++) {
        scene_add_post(&p, xy[i][0], xy[i][1], CP_COAT_NONE);
        p.post[i].kappa_b = 3.7e-3;
    }
    scene sc;
    scene_build(&sc, &p);
    cp_lbm *l = sc.lbm;
    cp_real *uz = malloc(l->ncells * sizeof *uz);
    const double A = 1e-6;
    for (size_t c = 0; c < l->ncells; c++) {
        int z = (int)(c / ((size_t)l->nx * l->ny));
        uz[c] = (cp_real)(z & 1 ? -A : A);
    }
    cp_lbm_init_equilibrium(l, NULL, NULL, NULL, uz);
    free(uz);
    const double a0 = fabs(staggered(l));
    omp_set_num_threads(1);
    double lo = 1, hi = 1;
    const long chunk = 6000, nchunks = 10;
    for (long k = 1; k <= nchunks; k++) {
        cp_coupled_run(sc.s, chunk);
        double r = fabs(staggered(l)) / a0;
        lo = fmin(lo, r);
        hi = fmax(hi, r);
        if (k == nchunks / 2 || k == nchunks)
            printf("step %ld: |A| / |A(0)| = %.6f\n", k * chunk, r);
    }
    cp_check(a0 > 0.99 * A && a0 < 1.01 * A,
             "the seeded checkerboard reads back: |A(0)| = %.4g (seeded %.4g)", a0, A);
    cp_check(hi <= 1.01 && lo >= 0.99,
             "4 anchored posts leave the checkerboard neutral over %ld steps: "
             "|A| / |A(0)| in [%.6f, %.6f] (tolerance [0.99, 1.01]; the one-sum "
             "renormalisation at the floor grew it 3.9x)",
             chunk * nchunks, lo, hi);
    scene_destroy(&sc);
    return cp_test_finish();
}
