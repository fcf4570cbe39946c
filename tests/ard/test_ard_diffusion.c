/* Diffusion of a Gaussian in a periodic box against the analytic solution,
 * and second-order convergence at a fixed diffusion number.
 *
 * Box [0,1)^3 periodic with N cells per axis (dx = 1/N), D dt/dx^2 = 1/8.
 * Initial C = Gaussian of width sigma0 = 1/8 (N/8 cells) at the box centre;
 * run until the variance has doubled (2 D t = sigma0^2: N^2/16 steps).
 * Exact solution: the periodic sum of Gaussians of width sigma0 sqrt(2) and
 * peak 2^(-3/2) (cp_ard_fill_gaussian sums the images).
 *
 * FTCS is first order in time and second in space; at a fixed diffusion
 * number dt ~ dx^2, so the whole error is O(dx^2). Its modified equation is
 * C_t = D lap C + D dx^2 [ (1/12) sum_k d_k^4 - (d/2) lap^2 ] C + ..., so
 * the RMS error is K dx^2 = K / N^2 with one constant K for this problem.
 * Measured (double): e N^2 = 0.0811, 0.0796, 0.0793 at N = 16, 32, 64, i.e.
 * K = 0.08 already at N = 16. The N = 64 tolerance is 2 K / N^2 = 4e-5
 * (a factor 2 over the asymptotic error; in float the 24-bit storage adds
 * ~ eps sqrt(steps) = 1e-6, well inside). The order from N = 32 -> 64 must
 * lie in [1.8, 2.2] (the bound; 16 -> 32 printed for information).
 */
#include "ard.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* RMS of (C - exact) over the box, relative to the initial peak 1 */
static double run_level(int N, int use_velocity_zero)
{
    cp_ard_params p;
    cp_ard_params_default(&p);
    p.nx = p.ny = p.nz = N;
    p.nspecies = 1;
    p.sp[0].name = "gauss";
    p.sp[0].D = 1.0 / 8.0; /* dt = 1: diffusion number 1/8 */
    size_t n = (size_t)N * N * N;
    cp_real *init = malloc(n * sizeof *init), *exact = malloc(n * sizeof *exact);
    const int per[3] = {1, 1, 1};
    const double r0[3] = {N / 2.0, N / 2.0, N / 2.0};
    const double s0 = N / 8.0;
    cp_ard_fill_gaussian(init, N, N, N, per, r0, s0, 1.0, 0.0);
    p.sp[0].init = init;
    cp_ard *a;
    cp_msg m;
    cp_status s = cp_ard_create(&a, &p, &m);
    if (s != CP_OK) { printf("%s\n", m.text); exit(2); }
    long steps = (long)N * N / 16; /* 2 D t = s0^2 */
    cp_real *u = NULL;
    if (use_velocity_zero) u = calloc(n, sizeof *u); /* advective path, u = 0 */
    cp_ard_run(a, u, u, u, steps);
    cp_ard_fill_gaussian(exact, N, N, N, per, r0, s0 * sqrt(2.0), pow(2.0, -1.5), 0.0);
    double e2 = 0;
    for (size_t c = 0; c < n; c++) {
        double d = (double)a->c[0][c] - (double)exact[c];
        e2 += d * d;
    }
    cp_ard_destroy(&a);
    free(init);
    free(exact);
    free(u);
    return sqrt(e2 / (double)n);
}

int main(void)
{
    double e16 = run_level(16, 0), e32 = run_level(32, 0), e64 = run_level(64, 0);
    printf("RMS error: N=16 %.4e  N=32 %.4e  N=64 %.4e\n", e16, e32, e64);
    double o1 = log2(e16 / e32), o2 = log2(e32 / e64);
    printf("observed order 16->32: %.4f (information), 32->64: %.4f\n", o1, o2);
    const double tol = 2.0 * 0.08 / (64.0 * 64.0); /* 2 K dx^2, see above */
    cp_check(e64 <= tol,
             "N=64 Gaussian vs periodic analytic solution: RMS error %.3e "
             "(tol %.1e = 2 K dx^2, K = 0.08 from the convergence study)",
             e64, tol);
    cp_check_range(o2, 1.8, 2.2, "spatial order at fixed diffusion number (32->64)");
    /* the advective code path with u = 0 must give the same answer */
    double e32u = run_level(32, 1);
    cp_check_abs(e32u, e32, CP_TOL(1e-15, 1e-6),
                 "N=32 with u = 0 arrays equals the diffusion-only path (tol round-off)");
    return cp_test_finish();
}
