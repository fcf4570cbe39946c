/* Conservation with walls and an LBM flow, no reaction.
 *
 * A closed 12 x 10 x 8 box (walls on all faces), two species coupled back to
 * the LBM by their own buoyancy: A starts as 1 + 0.4 cos(pi x / nx) plus
 * noise (gb = 2e-3, a convection roll),
 * B as a Gaussian blob (gb = -1e-3, with an all-zero source field so the
 * source path runs). Each step, inside one parallel region: FTCS with the
 * LBM velocity, zero fz, add buoyancy, one LBM sweep with moments. 10^4
 * steps.
 *
 * Theory: every face flux enters its two cells with opposite signs and the
 * same bits, wall faces carry none, so the total changes only by the
 * rounding of each cell's update, a random walk: per step the sum of ncells
 * roundings of ~ulp(C)/sqrt(12) each, relative eps/sqrt(12 ncells), times
 * sqrt(steps). Double: 2.2e-16 / 107 * 100 = 2e-16 (measured ~1e-16..3e-16);
 * the bound is the 1e-12.
 * Float: once the flow is (quasi-)steady a cell's increment dt*div is often
 * below half an ulp of C, the update rounds back to C every step and the
 * rounding is no longer random but systematic; the worst case is eps/2 per
 * step, 6e-8 * 1e4 = 6e-4 relative, and that derived bound is the float
 * tolerance (measured: 6.3e-6 for A, 4e-7 for B). Float storage of C loses
 * slow changes this way; see kernels/ard.h (store the deviation from a
 * reference value, or use double, for long runs).
 */
#include "ard.h"
#include "lbm.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <stdio.h>
#include <stdlib.h>

static double urand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (*s >> 8) / 16777216.0;
}

int main(void)
{
    const int nx = 12, ny = 10, nz = 8;
    const long steps = 10000;
    cp_msg m;
    cp_lbm_params lp;
    cp_lbm_params_default(&lp);
    lp.nx = nx; lp.ny = ny; lp.nz = nz;
    lp.periodic[0] = lp.periodic[1] = lp.periodic[2] = 0;
    lp.tau = 0.8;
    cp_lbm *l;
    if (cp_lbm_create(&l, &lp, &m) != CP_OK) { printf("%s\n", m.text); return 2; }
    l->use_force_field = 1;

    size_t n = (size_t)nx * ny * nz;
    cp_real *ia = malloc(n * sizeof *ia), *ib = malloc(n * sizeof *ib);
    unsigned seed = 4242u;
    for (size_t c = 0; c < n; c++) {
        /* a horizontal gradient (drives a convection roll) plus noise */
        int x = (int)(c % (size_t)nx);
        ia[c] = (cp_real)(1.0 + 0.4 * cos(M_PI * (x + 0.5) / nx) + 0.1 * (urand(&seed) - 0.5));
    }
    const int walls[3] = {0, 0, 0};
    const double r0[3] = {4.0, 6.0, 3.0};
    cp_ard_fill_gaussian(ib, nx, ny, nz, walls, r0, 1.5, 2.0, 0.1);

    cp_ard_params p;
    cp_ard_params_default(&p);
    p.nx = nx; p.ny = ny; p.nz = nz;
    p.periodic[0] = p.periodic[1] = p.periodic[2] = 0;
    p.nspecies = 2;
    p.sp[0] = (cp_ard_species){.name = "A", .D = 0.02, .g_beta = 2e-3, .init = ia};
    p.sp[1] = (cp_ard_species){.name = "B", .D = 0.1, .g_beta = -1e-3, .init = ib,
                               .use_source = 1};
    cp_ard *a;
    if (cp_ard_create(&a, &p, &m) != CP_OK) { printf("%s\n", m.text); return 2; }
    const double t0[2] = {cp_ard_total(a, 0), cp_ard_total(a, 1)};

    double umax_seen = 0;
    for (long done = 0; done < steps; done += 1000) {
        /* the first 1000 steps with the default team (2 threads), then one:
         * 4 barriers per step in a tiny box cost milliseconds each when a
         * vCPU of this VM is descheduled; thread independence is tested
         * bitwise in test_ard_unit */
        omp_set_num_threads(done == 0 ? omp_get_num_procs() : 1);
#pragma omp parallel
        {
            for (long s = done; s < done + 1000; s++) {
                cp_ard_step(a, l->ux, l->uy, l->uz);
#pragma omp for schedule(static)
                for (size_t c = 0; c < n; c++) l->fz[c] = 0;
                cp_ard_add_buoyancy(a, l->fz);
                cp_lbm_sweep(l, (int)(s & 1), 1);
            }
        }
        cp_status st = cp_ard_check_flow(a, l->ux, l->uy, l->uz, &m);
        if (st != CP_OK) { cp_check_ok(st, &m, "Peclet during run"); break; }
        for (size_t c = 0; c < n; c++) {
            double u2 = sqrt((double)l->ux[c] * l->ux[c] + (double)l->uy[c] * l->uy[c] +
                             (double)l->uz[c] * l->uz[c]);
            if (u2 > umax_seen) umax_seen = u2;
        }
    }
    cp_check(umax_seen > 1e-4, "the buoyancy drives a flow: max |u| = %.3e > 1e-4",
             umax_seen);
    const double tol = CP_TOL(1e-12, 6e-4);
    for (int j = 0; j < 2; j++) {
        double t1 = cp_ard_total(a, j);
        double rel = fabs(t1 - t0[j]) / t0[j];
        cp_check(rel <= tol,
                 "species %s: total %.15g -> %.15g after %ld steps, relative change "
                 "%.3e (tol %.0e, round-off bound)",
                 a->name[j], t0[j], t1, steps, rel, tol);
    }
    double cmin = INFINITY;
    for (int j = 0; j < 2; j++)
        for (size_t c = 0; c < n; c++) cmin = fmin(cmin, a->c[j][c]);
    cp_check(cmin > 0, "no cell went negative (min C = %.3e)", cmin);
    cp_ard_destroy(&a);
    cp_lbm_destroy(&l);
    free(ia);
    free(ib);
    return cp_test_finish();
}
