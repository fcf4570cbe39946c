/* The tau = 1 moment kernel (kernels/lbm_tau1.h) against the population
 * kernel at tau = 1 BGK, against Poiseuille theory, and 1 vs 2 threads.
 *
 * Equivalence tolerance. Both kernels evaluate the same post-collision
 * populations f*_i = f^eq + F_i/2 and sum them in the same order; they
 * round differently because the moment kernel groups the terms of f*_i
 * otherwise (per-cell combinations, kernels/lbm_tau1.c), because FMA
 * contraction differs, and because the population kernel stores the 19
 * populations in cp_real between steps (the moment kernel keeps drho and j
 * instead). Per step the moments of a cell
 * are sums of 19 terms, each a product of ~6 rounded operations, so two
 * evaluations differ by at most ~25 ulp of the largest term; with shifted
 * populations those terms are ~w (|drho| + 3|u|) <= U, U the scale
 * max(max |u|, max |rho - 1|) of the run. The update at tau = 1 is a
 * weighted average of neighbours' values with weights w_i summing to 1, so
 * it does not amplify a difference: after N steps the difference is at most
 * N * 25 * eps * U * (sum_i w_i-weighted term ratio <= 2.5), taken here as
 *     |delta rho|, |delta u|  <=  64 N eps U
 * (double, N = 256: 3.6e-12 U; float: 2.0e-3 U). Both are checked on every
 * step's rho^n, u^n (the arrays the coupled step reads).
 */
#include "lbm.h"
#include "lbm_reference.h"
#include "lbm_tau1.h"
#include "cp_test.h"

#include <float.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(CP_REAL_FLOAT)
#define EPS FLT_EPSILON
#else
#define EPS DBL_EPSILON
#endif


/* A lattice at tau = 1 BGK with random initial moments and a smooth,
 * non-uniform force field (force_field = 0: the constant body force). */
static cp_lbm *make(int nx, int ny, int nz, const int per[3], int force_field, unsigned seed)
{
    cp_lbm_params p;
    cp_lbm_params_default(&p);
    p.nx = nx; p.ny = ny; p.nz = nz;
    for (int a = 0; a < 3; a++) p.periodic[a] = per[a];
    p.tau = 1.0;
    p.collision = CP_COLLIDE_BGK;
    p.body_force[0] = 2e-5; p.body_force[1] = -1e-5; p.body_force[2] = 3e-5;
    cp_lbm *l = ref_random_lattice(&p, &seed);
    size_t n = l->ncells;
    if (force_field) {
        l->use_force_field = 1;
        for (size_t c = 0; c < n; c++) {
            int x = (int)(c % (size_t)nx), y = (int)(c / (size_t)nx % (size_t)ny),
                z = (int)(c / ((size_t)nx * ny));
            l->fx[c] = (cp_real)(1e-4 * sin(2 * M_PI * (y + 0.5) / ny) * cos(2 * M_PI * z / nz));
            l->fy[c] = (cp_real)(-5e-5 * cos(2 * M_PI * (x + 0.5) / nx));
            l->fz[c] = (cp_real)(8e-5 * sin(2 * M_PI * (x + 0.5) / nx) * sin(M_PI * (y + 0.5) / ny));
        }
    }
    return l;
}

static cp_tau1 *bind(cp_lbm *l)
{
    cp_tau1 *t;
    cp_msg m;
    if (cp_tau1_create(&t, l, &m) != CP_OK) { printf("%s\n", m.text); exit(2); }
    return t;
}

/* Population kernel a, moment kernel on b (the same initial lattice), N
 * steps; the largest difference of rho^n and u^n over all steps, relative
 * to the run's scale U. */
static void equivalence(const char *what, int nx, int ny, int nz, const int per[3], int ff,
                        long N)
{
    cp_lbm *a = make(nx, ny, nz, per, ff, 7u), *b = make(nx, ny, nz, per, ff, 7u);
    cp_tau1 *t = bind(b);
    const double mass0 = cp_lbm_mass(a), mass0t = cp_tau1_mass(t);
    double dmax = 0, U = 0;
    for (long s = 0; s < N; s++) {
        cp_lbm_sweep(a, (int)(s & 1), 1);
        a->step++;
        cp_tau1_sweep(t, (int)(s & 1));
        b->step++;
        for (size_t c = 0; c < a->ncells; c++) {
            U = fmax(U, fabs(a->rho[c] - 1.0));
            U = fmax(U, fmax(fabs(a->ux[c]), fmax(fabs(a->uy[c]), fabs(a->uz[c]))));
            dmax = fmax(dmax, fabs((double)a->rho[c] - b->rho[c]));
            dmax = fmax(dmax, fabs((double)a->ux[c] - b->ux[c]));
            dmax = fmax(dmax, fabs((double)a->uy[c] - b->uy[c]));
            dmax = fmax(dmax, fabs((double)a->uz[c] - b->uz[c]));
        }
    }
    const double tol = 64.0 * (double)N * EPS;
    cp_check(dmax <= tol * U,
             "%s, %ld steps: max |delta rho|, |delta u| / U = %.3e (U = %.3e; tol 64 N eps = %.2e)",
             what, N, dmax / U, U, tol);
    /* the state itself: drho, j of step N against the populations' sums */
    double dstate = 0;
    for (size_t c = 0; c < a->ncells; c++) {
        double g[CP_Q], mt[4], m[4] = {0, 0, 0, 0};
        cp_lbm_get_cell(a, c, g);
        for (int i = 0; i < CP_Q; i++) {
            m[0] += g[i];
            m[1] += cp_d3q19_cx[i] * g[i];
            m[2] += cp_d3q19_cy[i] * g[i];
            m[3] += cp_d3q19_cz[i] * g[i];
        }
        cp_tau1_get_cell(t, c, mt);
        for (int k = 0; k < 4; k++) dstate = fmax(dstate, fabs(m[k] - mt[k]));
    }
    cp_check(dstate <= tol * U, "%s: state drho, j at step %ld: max difference / U = %.3e (tol %.2e)",
             what, N, dstate / U, tol);
    /* mass: both conserve it (walls and periodic axes) to the round-off of
     * a sum of ncells values per step */
    const double mtol = CP_TOL(1e-13, 1e-5);
    cp_check(fabs(cp_tau1_mass(t) - mass0t) <= mtol * mass0t,
             "%s: moment kernel mass drift %.3e relative (tol %.0e; population kernel %.3e)", what,
             fabs(cp_tau1_mass(t) - mass0t) / mass0t, mtol, fabs(cp_lbm_mass(a) - mass0) / mass0);
    cp_tau1_destroy(&t);
    cp_lbm_destroy(&a);
    cp_lbm_destroy(&b);
}

/* Force-driven channel between plates y = 0 and H (walls on cell faces),
 * periodic x and z. BGK at tau = 1 has Lambda = (tau - 1/2)^2 = 1/4: the
 * profile is the parabola F/(2 nu) y (H - y) plus the constant slip
 * (16 Lambda - 3) F/(24 nu) = F/(24 nu) (as in test_lbm_poiseuille.c). */
static void poiseuille(int ff)
{
    const int H = 16, nx = 4;
    const double nu = 1.0 / 6.0, umax = 0.01;
    const double F = 8.0 * nu * umax / ((double)H * H);
    cp_lbm_params p;
    cp_lbm_params_default(&p);
    p.nx = nx; p.ny = H; p.nz = 1;
    p.periodic[0] = 1; p.periodic[1] = 0; p.periodic[2] = 1;
    p.tau = 1.0;
    p.body_force[0] = F;
    cp_lbm *l;
    cp_msg m;
    if (cp_lbm_create(&l, &p, &m) != CP_OK) { printf("%s\n", m.text); exit(2); }
    if (ff) {
        l->use_force_field = 1;
        for (size_t c = 0; c < l->ncells; c++) l->fx[c] = (cp_real)F;
    }
    cp_tau1 *t = bind(l);
    /* 40 e-folds of the slowest mode exp(-nu pi^2 t / H^2) */
    long steps = (long)(40.0 * H * H / (nu * M_PI * M_PI));
    cp_tau1_run(t, steps);
    const double slip = F / (24 * nu);
    double emax = 0, smean = 0;
    for (int j = 0; j < H; j++) {
        double y = j + 0.5, ue = F / (2 * nu) * y * (H - y);
        double u = l->ux[(size_t)nx * j];
        emax = fmax(emax, fabs(u - ue - slip) / umax);
        smean += (u - ue) / H;
    }
    char what[128];
    snprintf(what, sizeof what, "Poiseuille (%s), H = %d: mean slip vs F/(24 nu)",
             ff ? "force field" : "body force", H);
    cp_check_abs(smean, slip, CP_TOL(1e-12, 1e-6), what);
    cp_check(emax <= CP_TOL(1e-10, 2e-4),
             "Poiseuille (%s): max |u - parabola - slip| / u_max = %.3e (tol %.0e: exact up to "
             "round-off; float: eps H^2/nu, test_lbm_poiseuille.c)",
             ff ? "force field" : "body force", emax, CP_TOL(1e-10, 2e-4));
    cp_tau1_destroy(&t);
    cp_lbm_destroy(&l);
}

static void threads(void)
{
    const int per[3] = {0, 1, 0};
    cp_lbm *a = make(13, 9, 7, per, 1, 3u), *b = make(13, 9, 7, per, 1, 3u);
    cp_tau1 *ta = bind(a), *tb = bind(b);
    omp_set_num_threads(1);
    cp_tau1_run(ta, 101);
    omp_set_num_threads(2);
    cp_tau1_run(tb, 101);
    size_t nb = a->ncells * sizeof(cp_real);
    int same = 1;
    for (int k = 0; k < 4; k++) same &= memcmp(ta->state[1][k], tb->state[1][k], nb) == 0;
    same &= memcmp(a->rho, b->rho, nb) == 0 && memcmp(a->ux, b->ux, nb) == 0 &&
            memcmp(a->uy, b->uy, nb) == 0 && memcmp(a->uz, b->uz, nb) == 0;
    cp_check(same, "1 vs 2 threads, 101 steps, 13x9x7 walls x/z, periodic y: bitwise identical");
    cp_tau1_destroy(&ta);
    cp_tau1_destroy(&tb);
    cp_lbm_destroy(&a);
    cp_lbm_destroy(&b);
}

static void refusals(void)
{
    cp_lbm_params p;
    cp_lbm_params_default(&p);
    cp_msg m;
    p.tau = 1.001;
    cp_check_error(cp_tau1_check(&p, &m), CP_ERR_PARAM, &m, "tau = 1 exactly",
                   "tau = 1.001 is refused");
    p.tau = 1.0;
    p.collision = CP_COLLIDE_TRT; /* Lambda = 3/16: w- != 1 */
    cp_check_error(cp_tau1_check(&p, &m), CP_ERR_PARAM, &m, "TRT", "TRT with Lambda = 3/16 is refused");
    p.magic = 0.25;
    cp_check_ok(cp_tau1_check(&p, &m), &m, "TRT with Lambda = 1/4 at tau = 1 (= BGK) is accepted");
    p.collision = CP_COLLIDE_BGK;
    cp_check_ok(cp_tau1_check(&p, &m), &m, "BGK at tau = 1 is accepted");
}

int main(void)
{
    omp_set_num_threads(1);
    refusals();
    const int walls_xy[3] = {0, 0, 1}, per_x[3] = {1, 1, 0};
    equivalence("walls x, y, periodic z, force field", 12, 10, 8, walls_xy, 1, 256);
    equivalence("periodic x, y, walls z, force field", 11, 6, 9, per_x, 1, 256);
    equivalence("closed box, body force", 7, 5, 6, (const int[3]){0, 0, 0}, 0, 256);
    poiseuille(0);
    poiseuille(1);
    threads();
    return cp_test_finish();
}
