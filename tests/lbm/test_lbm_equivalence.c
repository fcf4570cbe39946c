/* AA kernels against the plain two-array reference, and 1 vs 2 threads.
 *
 * Tolerance: both do the same arithmetic in a different order, so they
 * differ by round-off that grows slowly with the step count: 1e-13 absolute
 * on populations of size ~0.1 (double, the bound); in float the
 * kernel stores 24-bit populations, so 2e-6 (a few float ulps of 0.3 after
 * tens of steps). */
#include "lbm.h"
#include "lbm_reference.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


/* a lattice with random moments and a random force field */
static cp_lbm *make(int nx, int ny, int nz, const int per[3], cp_collision col,
                    double tau, int force_field, unsigned seed)
{
    cp_lbm_params p;
    cp_lbm_params_default(&p);
    p.nx = nx; p.ny = ny; p.nz = nz;
    for (int a = 0; a < 3; a++) p.periodic[a] = per[a];
    p.collision = col;
    p.tau = tau;
    p.body_force[0] = 1e-5; p.body_force[1] = -2e-5; p.body_force[2] = 3e-5;
    cp_lbm *l = ref_random_lattice(&p, &seed);
    size_t n = l->ncells;
    if (force_field) {
        l->use_force_field = 1;
        for (size_t c = 0; c < n; c++) {
            l->fx[c] = (cp_real)(1e-4 * (ref_urand(&seed) - 0.5));
            l->fy[c] = (cp_real)(1e-4 * (ref_urand(&seed) - 0.5));
            l->fz[c] = (cp_real)(1e-4 * (ref_urand(&seed) - 0.5));
        }
    }
    return l;
}

static double max_diff_ref(const cp_lbm *l, const ref_lbm *r)
{
    double e = 0;
    for (size_t c = 0; c < l->ncells; c++) {
        double g[CP_Q];
        cp_lbm_get_cell(l, c, g);
        for (int i = 0; i < CP_Q; i++) {
            int j;
            static const int CX[19] = {0, 1, -1, 0, 0, 0, 0, 1, -1, 1, -1, 1, -1, 1, -1, 0, 0, 0, 0};
            static const int CY[19] = {0, 0, 0, 1, -1, 0, 0, 1, -1, -1, 1, 0, 0, 0, 0, 1, -1, 1, -1};
            static const int CZ[19] = {0, 0, 0, 0, 0, 1, -1, 0, 0, 0, 0, 1, -1, -1, 1, 1, -1, -1, 1};
            for (j = 0; j < 19; j++)
                if (CX[j] == cp_d3q19_cx[i] && CY[j] == cp_d3q19_cy[i] && CZ[j] == cp_d3q19_cz[i]) break;
            double d = fabs((g[i] + cp_d3q19_w[i]) - r->f[c * 19 + j]);
            if (d > e) e = d;
        }
    }
    return e;
}

static void equivalence(const char *name, int nx, int ny, int nz, const int per[3],
                        cp_collision col, double tau, int ff)
{
    const double tol = CP_TOL(1e-13, 2e-6);
    for (int nsteps = 7; nsteps <= 8; nsteps++) {
        cp_lbm *l = make(nx, ny, nz, per, col, tau, ff, 12345u);
        ref_lbm r;
        ref_create(&r, l);
        cp_lbm_run(l, nsteps, 1);
        for (int s = 0; s < nsteps; s++) ref_step(&r);
        double e = max_diff_ref(l, &r);
        cp_check(e <= tol, "%s, %d steps: max |f_AA - f_ref| = %.3e (tol %.0e)", name,
                 nsteps, e, tol);
        ref_destroy(&r);
        cp_lbm_destroy(&l);
    }
}

/* populations and all four moment arrays bitwise equal */
static int same_state(const cp_lbm *a, const cp_lbm *b)
{
    int same = memcmp(a->fbuf, b->fbuf, CP_Q * a->stride * sizeof(cp_real)) == 0;
    const cp_real *ma[4] = {a->rho, a->ux, a->uy, a->uz}, *mb[4] = {b->rho, b->ux, b->uy, b->uz};
    for (int k = 0; k < 4; k++)
        same = same && memcmp(ma[k], mb[k], a->ncells * sizeof(cp_real)) == 0;
    return same;
}

static void threads_bitwise(const char *name, int nx, int ny, int nz, const int per[3],
                            cp_collision col, int ff)
{
    cp_lbm *a = make(nx, ny, nz, per, col, 0.8, ff, 777u);
    cp_lbm *b = make(nx, ny, nz, per, col, 0.8, ff, 777u);
    omp_set_num_threads(1);
    cp_lbm_run(a, 100, 1);
    omp_set_num_threads(2);
    cp_lbm_run(b, 100, 1);
    cp_check(same_state(a, b), "%s: populations and moments after 100 steps bitwise equal for 1 and 2 threads", name);
    cp_lbm_destroy(&a);
    cp_lbm_destroy(&b);
}

/* The sweeps' two forms, explicit vectors (the default where the build has
 * AVX-512: both steps direct, no row buffer) and the auto-vectorised even
 * loop with the odd step's row buffer: the same results bit for bit, after
 * an odd and an even number of steps. Row lengths around the vector width
 * (8 lanes in double, 16 in float) exercise the edge and tail masks. */
static void sweep_paths_bitwise(const char *name, int nx, int ny, int nz,
                                const int per[3], cp_collision col, int ff)
{
    for (int nsteps = 5; nsteps <= 6; nsteps++) {
        cp_lbm *a = make(nx, ny, nz, per, col, 0.7, ff, 4242u);
        cp_lbm *b = make(nx, ny, nz, per, col, 0.7, ff, 4242u);
        if (!a->vec_sweeps) {
            printf("# %s: this build has no vector sweeps (no AVX-512); "
                   "both runs take the plain path\n", name);
        }
        b->vec_sweeps = 0;
        cp_lbm_run(a, nsteps, 1);
        cp_lbm_run(b, nsteps, 1);
        cp_check(same_state(a, b), "%s, %d steps: vector and plain sweeps bitwise equal", name, nsteps);
        cp_lbm_destroy(&a);
        cp_lbm_destroy(&b);
    }
}

int main(void)
{
    const int walls[3] = {0, 0, 0}, per[3] = {1, 1, 1}, mixed[3] = {1, 0, 0}, mixed2[3] = {0, 1, 1};
    equivalence("walls, BGK, force field", 9, 7, 6, walls, CP_COLLIDE_BGK, 0.7, 1);
    equivalence("walls, TRT, force field", 9, 7, 6, walls, CP_COLLIDE_TRT, 1.3, 1);
    equivalence("periodic, BGK, body force", 8, 5, 6, per, CP_COLLIDE_BGK, 1.0, 0);
    equivalence("periodic x, walls y z, TRT, field", 10, 6, 5, mixed, CP_COLLIDE_TRT, 0.9, 1);
    equivalence("walls x, periodic y z, BGK, field", 6, 5, 7, mixed2, CP_COLLIDE_BGK, 0.6, 1);
    equivalence("thin: 2 x 1 x 3, walls in x and z", 2, 1, 3, (const int[3]){0, 1, 0}, CP_COLLIDE_TRT, 0.8, 1);
    equivalence("one cell in x, periodic", 1, 4, 5, mixed, CP_COLLIDE_BGK, 0.8, 1);
    /* rows of at least one 64-byte vector in float too (16 lanes), and rows
     * of more than one odd-step chunk (64 cells: a row of 70 is 64 + 6) */
    equivalence("20 x 6 x 5, walls, BGK, field (vector row copies)", 20, 6, 5, walls, CP_COLLIDE_BGK, 0.9, 1);
    equivalence("70 x 4 x 5, periodic x, TRT, field (two chunks per row)", 70, 4, 5, mixed, CP_COLLIDE_TRT, 1.1, 1);
    /* rows of several 64-byte vectors: whole vectors only (48 in double),
     * or a partial last one (48 in float, 32 + 0 / 16 + 16) */
    equivalence("48 x 5 x 4, walls, BGK, field (direct odd loop)", 48, 5, 4, walls, CP_COLLIDE_BGK, 0.8, 1);
    equivalence("48 x 4 x 6, periodic x, TRT, body force (direct odd loop)", 48, 4, 6, mixed, CP_COLLIDE_TRT, 1.2, 0);
    equivalence("32 x 5 x 5, periodic, BGK, field (direct odd loop in double)", 32, 5, 5, per, CP_COLLIDE_BGK, 0.9, 1);
    const int nxs[] = {1, 2, 7, 8, 9, 15, 16, 17, 24, 40, 70};
    for (size_t k = 0; k < sizeof nxs / sizeof nxs[0]; k++) {
        char name[96];
        snprintf(name, sizeof name, "sweep paths, %d x 5 x 4, walls, BGK, field", nxs[k]);
        sweep_paths_bitwise(name, nxs[k], 5, 4, walls, CP_COLLIDE_BGK, 1);
        snprintf(name, sizeof name, "sweep paths, %d x 4 x 3, periodic x, TRT, body force", nxs[k]);
        sweep_paths_bitwise(name, nxs[k], 4, 3, mixed, CP_COLLIDE_TRT, 0);
    }
    sweep_paths_bitwise("sweep paths, paper box 40x40x10, walls, TRT, field", 40, 40, 10, walls, CP_COLLIDE_TRT, 1);
    sweep_paths_bitwise("sweep paths, 16x6x5 periodic all, BGK, field", 16, 6, 5, per, CP_COLLIDE_BGK, 1);
    threads_bitwise("paper box 40x40x10, walls, field", 40, 40, 10, walls, CP_COLLIDE_BGK, 1);
    threads_bitwise("17x13x11 periodic x, TRT", 17, 13, 11, mixed, CP_COLLIDE_TRT, 0);
    return cp_test_finish();
}
