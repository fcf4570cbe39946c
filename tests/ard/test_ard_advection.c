/* Advection of a Gaussian by a uniform velocity in a periodic box.
 *
 * u = (0.01, -0.006, 0.008), D = 0.005 (cell Peclet 2 along x, the limit),
 * 1000 steps: the centre must move by u t = (10, -6, 8) cells.
 * Theory: with conservative central fluxes and a uniform face velocity the
 * first moment obeys sum x C' = sum x C + dt u sum C exactly (the diffusive
 * fluxes telescope to zero), so the only deviations are the periodic wrap of
 * the tails and round-off. The centre is measured with minimum-image
 * distances from the expected position. At Pe = 2 the discrete kernel is
 * one-sided (the downstream weight D - u/2 is 0): a cell's mass moves by
 * Poisson-distributed jumps, mean u t = 10, so the tail beyond the cut half
 * a box (24 cells) away is P(N >= 34 | 10) ~ 1e-8 of the mass: a centre error
 * of ~1e-6 cells. (With u t = 20 and the same box the measured error was
 * 2.6e-4: the Poisson tail is much heavier than a Gaussian's.) Tolerance:
 * the 1e-3 cell (double and float; float sums ~1e-7 relative).
 * A second run along x only checks the width: the discrete second moment
 * obeys V' = V + 2 D dt - u^2 dt^2 exactly (forward Euler with a central
 * flux is anti-diffusive by u^2 dt / 2), and a point-sampled Gaussian of
 * width 2 cells has variance 4 to exp(-2 pi^2 sigma^2) ~ 1e-34.
 * Tolerance 1e-6 relative (wrapped tail ~1e-8, float round-off ~1e-7).
 */
#include "ard.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

static double wrapd(double d, double L)
{
    while (d >= 0.5 * L) d -= L;
    while (d < -0.5 * L) d += L;
    return d;
}

static void run(const double u[3], long steps, double D, int N, int check_width)
{
    cp_ard_params p;
    cp_ard_params_default(&p);
    p.nx = p.ny = p.nz = N;
    p.nspecies = 1;
    p.sp[0].name = "blob";
    p.sp[0].D = D;
    size_t n = (size_t)N * N * N;
    cp_real *init = malloc(n * sizeof *init);
    const int per[3] = {1, 1, 1};
    const double r0[3] = {N / 2.0 + 0.3, N / 2.0 - 0.2, N / 2.0 + 0.1};
    const double s0 = 2.0;
    cp_ard_fill_gaussian(init, N, N, N, per, r0, s0, 1.0, 0.0);
    p.sp[0].init = init;
    cp_ard *a;
    cp_msg m;
    if (cp_ard_create(&a, &p, &m) != CP_OK) { printf("%s\n", m.text); exit(2); }
    cp_real *uu[3];
    for (int k = 0; k < 3; k++) {
        uu[k] = malloc(n * sizeof(cp_real));
        for (size_t c = 0; c < n; c++) uu[k][c] = (cp_real)u[k];
    }
    cp_check_ok(cp_ard_check_flow(a, uu[0], uu[1], uu[2], &m), &m,
                "cell Peclet check passes at the limit");
    cp_ard_run(a, uu[0], uu[1], uu[2], steps);
    double t = (double)steps * p.dt, xe[3], mom[3] = {0, 0, 0}, m2 = 0, mass = 0;
    for (int k = 0; k < 3; k++) xe[k] = r0[k] + u[k] * t;
    for (int z = 0; z < N; z++)
        for (int y = 0; y < N; y++)
            for (int x = 0; x < N; x++) {
                double cv = a->c[0][x + (size_t)N * (y + (size_t)N * z)];
                double d[3] = {wrapd(x + 0.5 - xe[0], N), wrapd(y + 0.5 - xe[1], N),
                               wrapd(z + 0.5 - xe[2], N)};
                for (int k = 0; k < 3; k++) mom[k] += cv * d[k];
                m2 += cv * d[0] * d[0];
                mass += cv;
            }
    double err = 0;
    for (int k = 0; k < 3; k++) err = fmax(err, fabs(mom[k] / mass));
    cp_check(err <= 1e-3,
             "u = (%g, %g, %g), %ld steps: centre off u t by %.3e cells "
             "(tol 1e-3 cell, the issue's bound)",
             u[0], u[1], u[2], steps, err);
    if (check_width) {
        double var = m2 / mass - pow(mom[0] / mass, 2);
        double expect = s0 * s0 + (2 * D - u[0] * u[0] * p.dt) * t;
        cp_check_rel(var, expect, 1e-6,
                     "x variance grows by (2D - u^2 dt) t (tol 1e-6: tail, round-off)");
    }
    for (int k = 0; k < 3; k++) free(uu[k]);
    free(init);
    cp_ard_destroy(&a);
}

int main(void)
{
    /* one thread: 1000 steps with two barriers each on a shared 2-vCPU VM
     * ran 10x slower with two threads under load; the threaded path is
     * tested bitwise in test_ard_unit and used in test_ard_diffusion */
    omp_set_num_threads(1);
    const double u[3] = {0.01, -0.006, 0.008};
    run(u, 1000, 0.005, 48, 0);
    const double ux[3] = {0.01, 0, 0};
    run(ux, 1000, 0.005, 48, 1);
    return cp_test_finish();
}
