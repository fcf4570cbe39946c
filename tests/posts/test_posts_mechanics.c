/* Post mechanics without fluid: forces are minus the gradient of the energy,
 * internal forces sum to zero, overdamped relaxation to the static deflection
 * of a clamped discrete beam (against the directly solved linear problem and
 * against Euler-Bernoulli), release from a bent shape, monotone energy,
 * thread independence, the cell list and the neighbour list, and bad input. */
#include "posts.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static double urand(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

static double *coord(cp_posts *ps, int a) { return a == 0 ? ps->x : a == 1 ? ps->y : ps->z; }
static double *force(cp_posts *ps, int a) { return a == 0 ? ps->fx : a == 1 ? ps->fy : ps->fz; }

/* ---- forces = -grad E, sum of forces = external ------------------------ */
static void test_gradient(void)
{
    cp_posts_params p;
    cp_posts_params_default(&p);
    p.nx = 20; p.ny = 16; p.nz = 10;
    cp_post_spec s[3];
    for (int q = 0; q < 3; q++) {
        cp_post_spec_default(&s[q]);
        s[q].kappa_b = 0.01;
    }
    s[0].x0 = 2.0; s[0].y0 = 8.0;  /* near the x = 0 wall */
    s[1].x0 = 5.0; s[1].y0 = 8.5;
    s[2].x0 = 7.0; s[2].y0 = 6.0; s[2].nbeads = 4;
    cp_posts *ps;
    cp_msg m;
    if (!cp_check_ok(cp_posts_create(&ps, &p, 3, s, &m), &m, "create 3 posts")) return;
    /* bend them towards each other and the walls so that every term acts */
    unsigned long long r = 5;
    for (long b = 0; b < ps->nbeads; b++) {
        int i = (int)(b - ps->first[ps->post_of[b]]);
        ps->x[b] += (ps->post_of[b] == 0 ? -0.3 : 0.5) * i + 0.2 * (urand(&r) - 0.5);
        ps->y[b] += 0.2 * (urand(&r) - 0.5);
        ps->z[b] += 0.2 * (urand(&r) - 0.5) + (i == ps->spec[ps->post_of[b]].nbeads - 1 ? 1.5 : 0);
    }
    cp_posts_forces(ps);
    double maxerr = 0, fmaxv = 0, sum[3] = {0, 0, 0}, ext[3];
    for (long b = 0; b < ps->nbeads; b++)
        for (int a = 0; a < 3; a++) {
            double *X = coord(ps, a), x0 = X[b], h = 1e-6;
            X[b] = x0 + h;
            double ep = cp_posts_energy(ps);
            X[b] = x0 - h;
            double em = cp_posts_energy(ps);
            X[b] = x0;
            double fd = -(ep - em) / (2 * h);
            maxerr = fmax(maxerr, fabs(fd - force(ps, a)[b]));
            fmaxv = fmax(fmaxv, fabs(force(ps, a)[b]));
            sum[a] += force(ps, a)[b];
        }
    /* central differences with h = 1e-6: truncation ~h^2 E''' ~ 1e-12, round-off
     * ~1e-16 E / h ~ 1e-11: 1e-7 relative to the largest force is safe */
    cp_check(maxerr <= 1e-7 * fmaxv,
             "forces = -dE/dr by central differences: max err %.2e, max |F| %.3e (tol 1e-7 relative)",
             maxerr, fmaxv);
    cp_check(fmaxv > 1e-3, "the configuration exercises the Morse terms (max |F| = %.3g)", fmaxv);
    cp_posts_external_force(ps, ext);
    for (int a = 0; a < 3; a++) {
        char w[128];
        snprintf(w, sizeof w, "sum of bead forces %c = anchor + wall forces (round-off 1e-14)", "xyz"[a]);
        cp_check_abs(sum[a], ext[a], 1e-14, w);
    }
    cp_posts_destroy(&ps);
}

/* ---- static deflection ------------------------------------------------- */

/* Dense Gaussian elimination with partial pivoting, n <= 128. */
static void solve(int n, double *A, double *b)
{
    for (int k = 0; k < n; k++) {
        int piv = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(A[i * n + k]) > fabs(A[piv * n + k])) piv = i;
        for (int j = 0; j < n; j++) {
            double t = A[k * n + j]; A[k * n + j] = A[piv * n + j]; A[piv * n + j] = t;
        }
        double t = b[k]; b[k] = b[piv]; b[piv] = t;
        for (int i = k + 1; i < n; i++) {
            double f = A[i * n + k] / A[k * n + k];
            for (int j = k; j < n; j++) A[i * n + j] -= f * A[k * n + j];
            b[i] -= f * b[k];
        }
    }
    for (int k = n - 1; k >= 0; k--) {
        for (int j = k + 1; j < n; j++) b[k] -= A[k * n + j] * b[j];
        b[k] /= A[k * n + k];
    }
}

/* Linearised lateral statics of the discrete clamped chain: K u = f with
 * K = k_a e0 e0^T + (kappa/l0^3) A^T A, A the clamp row [-1 1] and the
 * second differences [1 -2 1] at joints 1..N-2 (E_b ~ kappa/(2 l0) sum th^2). */
static void discrete_linear(int N, double kappa, double l0, double ka,
                            const double *f, double *u)
{
    double *K = calloc((size_t)N * N, sizeof(double)), *A = calloc((size_t)(N - 1) * N, sizeof(double));
    A[0] = -1; A[1] = 1;
    for (int r = 1; r < N - 1; r++) {
        A[r * N + r - 1] = 1; A[r * N + r] = -2; A[r * N + r + 1] = 1;
    }
    const double c = kappa / (l0 * l0 * l0);
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            double s = 0;
            for (int r = 0; r < N - 1; r++) s += A[r * N + i] * A[r * N + j];
            K[i * N + j] = c * s;
        }
    K[0] += ka;
    for (int i = 0; i < N; i++) u[i] = f[i];
    solve(N, K, u);
    free(K); free(A);
}

/* Relax a chain (no fluid, mobility only) under lateral load Fb per bead
 * (half on the tip if trapezoid) and compare with the discrete solution. */
static void test_static(int N, int trapezoid)
{
    cp_posts_params p;
    cp_posts_params_default(&p);
    p.nx = 6; p.ny = 6; p.nz = N + 4;
    p.no_fluid = 1;
    p.k_anchor = 2.0; /* lateral statics do not depend on k_s, k_a only
                         shifts bead 0: soft values speed up relaxation */
    cp_post_spec s;
    cp_post_spec_default(&s);
    s.x0 = 3; s.y0 = 3; s.d = 1.0; s.nbeads = N; s.l0 = 1.0; s.a = 1.0;
    s.kappa_b = 1.0; s.k_s = 1.0;
    cp_posts_stability st;
    cp_msg m;
    p.dt = 1.0;
    cp_posts_check(&p, 1, &s, &st, &m);
    p.dt = 0.9 * st.dt_total;
    cp_posts *ps;
    if (!cp_check_ok(cp_posts_create(&ps, &p, 1, &s, &m), &m, "create chain")) return;
    const double L = (N - 1) * s.l0;
    const double delta_target = 3e-4 * L; /* small-deflection limit */
    const double q = 8.0 * s.kappa_b * delta_target / pow(L, 4); /* load per length */
    double *f = calloc(N, sizeof(double)), *u = calloc(N, sizeof(double));
    for (int i = 1; i < N; i++) f[i] = q * s.l0 * (trapezoid && i == N - 1 ? 0.5 : 1.0);
    discrete_linear(N, s.kappa_b, s.l0, p.k_anchor, f, u);
    double fnorm = 0;
    for (int i = 0; i < N; i++) fnorm = fmax(fnorm, fabs(f[i]));
    long it = 0, maxit = 3000000;
    double res = 0;
    for (; it < maxit; it++) {
        cp_posts_forces(ps);
        res = 0;
        for (int i = 0; i < N; i++) {
            ps->fx[i] += f[i];
            /* lateral residual: the axial forces sit at a round-off floor
             * ~1e-14 (k_s times the ulp of z ~ 10), far below the load */
            res = fmax(res, fabs(ps->fx[i]));
        }
        if (res < 3e-9 * fnorm) break;
        cp_posts_advance(ps);
    }
    double err = 0, umax = 0;
    for (int i = 0; i < N; i++) {
        err = fmax(err, fabs((ps->x[i] - s.x0) - u[i]));
        umax = fmax(umax, fabs(u[i]));
    }
    char w[200];
    snprintf(w, sizeof w,
             "N = %d%s: relaxed (%ld steps, residual %.1e |f|) deflection vs discrete "
             "linear solution, max err / max u (tol 1e-6: nonlinearity (delta/L)^2 ~ 1e-7 "
             "+ residual 3e-9)",
             N, trapezoid ? " (half load on tip)" : "", it, res / fnorm);
    cp_check_abs(err / umax, 0.0, 1e-6, w);
    cp_posts_destroy(&ps);
    free(f); free(u);
}

/* The discrete clamped beam against Euler-Bernoulli, tip deflection under a
 * uniform load (trapezoidal lumping, half a bond's load on the tip):
 * delta = q L^4 / (8 B). The clamp term bends the first bond against a
 * vertical ghost bond below bead 0, which clamps the discrete beam half a
 * bond below bead 0: it converges to EB at first order in h = l0/L, and at
 * second order to EB with the effective length L + l0/2. */
static void test_euler_bernoulli(void)
{
    const double kappa = 1.0, ka = 1e9;
    int Ns[5] = {5, 9, 17, 33, 65};
    double errs[5], errs_eff[5];
    for (int k = 0; k < 5; k++) {
        int N = Ns[k];
        double l0 = 1.0 / (N - 1), q = 1.0; /* L = 1 */
        double *f = calloc(N, sizeof(double)), *u = calloc(N, sizeof(double));
        for (int i = 1; i < N; i++) f[i] = q * l0 * (i == N - 1 ? 0.5 : 1.0);
        discrete_linear(N, kappa, l0, ka, f, u);
        double tip = u[N - 1] - u[0], eb = q / (8 * kappa), eb_eff = eb * pow(1 + 0.5 * l0, 4);
        errs[k] = (tip - eb) / eb;
        errs_eff[k] = (tip - eb_eff) / eb_eff;
        printf("      N = %2d: tip %.8f, EB %.8f (rel err %+.4e), EB with L + l0/2 %.8f "
               "(rel err %+.4e)\n", N, tip, eb, errs[k], eb_eff, errs_eff[k]);
        free(f); free(u);
    }
    double r1 = errs[3] / errs[4], r2 = errs_eff[3] / errs_eff[4];
    cp_check(r1 > 1.9 && r1 < 2.1,
             "discrete beam -> Euler-Bernoulli at first order: error ratio N = 33 -> 65 "
             "is %.3f (2 for O(h); error ~ 2 h, %.4f at N = 65)", r1, errs[4]);
    cp_check(r2 > 3.6 && r2 < 4.4,
             "with the effective length L + l0/2 at second order: ratio %.3f (4 for O(h^2))", r2);
    cp_check(fabs(errs_eff[0]) < 0.03 && fabs(errs_eff[4]) < 2e-4,
             "EB(L + l0/2) within 3%% for the paper's N = 5 (%.3e) and 2e-4 at N = 65 (%.2e); "
             "EB(L) is off by %.0f%% at N = 5", errs_eff[0], errs_eff[4], 100 * errs[0]);
}

/* ---- release from a bent shape: back to vertical, energy monotone ------- */
static void test_release(void)
{
    cp_posts_params p;
    cp_posts_params_default(&p);
    p.nx = 40; p.ny = 40; p.nz = 10;
    p.no_fluid = 1;
    cp_post_spec s;
    cp_post_spec_default(&s);
    s.x0 = 20; s.y0 = 20;
    s.kappa_b = 0.5; /* stiffer than the paper so that it relaxes in ~1e4 steps */
    s.k_s = 0.5;     /* the bonds of the earlier default: this test is about bending */
    p.dt = 0.5;      /* which needs a smaller step (the dt check says 0.9) */
    cp_posts *ps;
    cp_msg m;
    if (!cp_check_ok(cp_posts_create(&ps, &p, 1, &s, &m), &m, "create paper post")) return;
    /* bend onto an arc of 60 degrees total turning */
    const double th = (M_PI / 3) / (s.nbeads - 1);
    double ang = 0;
    for (int i = 1; i < s.nbeads; i++) {
        ang += th;
        ps->x[i] = ps->x[i - 1] + s.l0 * sin(ang);
        ps->z[i] = ps->z[i - 1] + s.l0 * cos(ang);
    }
    double E0 = cp_posts_energy(ps), Ep = E0;
    int mono = 1;
    long it;
    for (it = 0; it < 200000; it++) {
        cp_posts_forces(ps);
        cp_posts_advance(ps);
        double E = cp_posts_energy(ps);
        if (E > Ep + 1e-14 * E0) mono = 0; /* round-off of E near 0 */
        Ep = E;
        if (E < 1e-16 * E0) break;
    }
    const int N = s.nbeads;
    double dev = 0;
    for (int i = 0; i < N; i++) dev = fmax(dev, hypot(ps->x[i] - s.x0, ps->y[i] - s.y0));
    cp_check(mono, "energy decreases monotonically during the release (%ld steps, E %.3e -> %.3e)",
             it, E0, Ep);
    cp_check(dev < 1e-6, "released chain returns to vertical: max lateral offset %.2e (tol 1e-6)", dev);
    cp_check_abs(ps->z[N - 1], s.d + (N - 1) * s.l0, 1e-6, "tip back at d + (N-1) l0");
    cp_posts_destroy(&ps);
}

/* ---- many posts: cell list vs brute force, thread independence --------- */
static void test_many(void)
{
    cp_posts_params p;
    cp_posts_params_default(&p);
    p.nx = 120; p.ny = 140; p.nz = 10;
    p.periodic[1] = 1; /* one periodic axis exercises the wrapped cell list */
    const int np = 2000;
    cp_post_spec *s = malloc(np * sizeof *s);
    for (int q = 0; q < np; q++) {
        cp_post_spec_default(&s[q]);
        s[q].x0 = 2.0 + 2.9 * (q % 40);
        s[q].y0 = 2.0 + 2.7 * (q / 40); /* anchors 2.9 and 2.7 apart, > 2a */
    }
    cp_posts *ps;
    cp_msg m;
    if (!cp_check_ok(cp_posts_create(&ps, &p, np, s, &m), &m, "create 2000 posts")) { free(s); return; }
    unsigned long long r = 9;
    for (long b = 0; b < ps->nbeads; b++) {
        int i = (int)(b - ps->first[ps->post_of[b]]);
        ps->x[b] += 0.3 * i * (urand(&r) - 0.5);
        ps->y[b] += 0.6 * i * (urand(&r) - 0.5); /* neighbours touch */
    }
    const long nb = ps->nbeads;
    double *f1 = malloc(3 * nb * sizeof(double));
    omp_set_num_threads(1);
    cp_posts_forces(ps);
    memcpy(f1, ps->fx, nb * sizeof(double));
    memcpy(f1 + nb, ps->fy, nb * sizeof(double));
    memcpy(f1 + 2 * nb, ps->fz, nb * sizeof(double));
    omp_set_num_threads(2);
#pragma omp parallel
    cp_posts_forces(ps);
    int same = memcmp(f1, ps->fx, nb * sizeof(double)) == 0 &&
               memcmp(f1 + nb, ps->fy, nb * sizeof(double)) == 0 &&
               memcmp(f1 + 2 * nb, ps->fz, nb * sizeof(double)) == 0;
    cp_check(same, "%ld beads: forces bitwise identical, 1 thread vs 2 threads in a parallel region", nb);
    /* steric part against a brute-force pair sum: the energy's pair loop is
     * O(N^2) and independent of the cell list; compare -dE/dx on samples.
     * Only the first 400 posts enter (cheap enough for the ASan build). */
    ps->nposts = 400;
    ps->nbeads = ps->first[400];
    double maxerr = 0, fm = 0;
    int contacts = 0;
    cp_posts_forces(ps);
    memcpy(f1, ps->fx, ps->nbeads * sizeof(double));
    for (long b = 0; b < ps->nbeads; b += 7) {
        double x0 = ps->x[b], h = 1e-6;
        ps->x[b] = x0 + h;
        double ep = cp_posts_energy(ps);
        ps->x[b] = x0 - h;
        double em = cp_posts_energy(ps);
        ps->x[b] = x0;
        double fd = -(ep - em) / (2 * h);
        maxerr = fmax(maxerr, fabs(fd - f1[b]));
        fm = fmax(fm, fabs(f1[b]));
        if (fabs(f1[b]) > 1e-4) contacts++;
    }
    cp_check(maxerr <= 1e-6 * fm + 1e-12,
             "cell-list forces = -dE/dx of the brute-force energy on %ld sampled beads: "
             "max err %.2e (max |F| %.2e, %d with contacts; tol 1e-6 relative)",
             (ps->nbeads + 6) / 7, maxerr, fm, contacts);
    cp_posts_destroy(&ps);
    free(s);
    free(f1);
}

/* ---- the neighbour list: forces independent of its skin and rebuilds ---- */
/* Four copies of one scene move through the same random displacements: the
 * default skin, no skin (rebuilt at every move: exactly the pairs of the
 * moment), a wide skin, and a list too small to fit (the cell-walk
 * fallback). The first three must give the same forces bit for bit (each
 * bead sums its partners in increasing index, so only a missed pair could
 * differ); the fallback adds the same pairs in cell order, so it agrees to
 * round-off: tol 1e-12 of the largest force (a handful of additions). */
static void test_neighbour_list(void)
{
    cp_posts_params p;
    cp_posts_params_default(&p);
    p.nx = 60; p.ny = 54; p.nz = 10;
    p.periodic[1] = 1;
    const int np = 300;
    cp_post_spec *s = malloc(np * sizeof *s);
    for (int q = 0; q < np; q++) {
        cp_post_spec_default(&s[q]);
        s[q].x0 = 2.0 + 2.9 * (q % 20);
        s[q].y0 = 1.0 + 3.6 * (q / 20);
    }
    const double skins[4] = {0.0, -1.0, 2.0, 0.0};
    cp_posts *ps[4];
    cp_msg m;
    for (int v = 0; v < 4; v++) {
        p.skin = skins[v];
        if (!cp_check_ok(cp_posts_create(&ps[v], &p, np, s, &m), &m, "create 300 posts")) {
            for (int u = 0; u < v; u++) cp_posts_destroy(&ps[u]);
            free(s);
            return;
        }
    }
    ps[3]->nl_cap = ps[3]->nbeads / 4; /* cannot fit: the fallback every time */
    const long nb = ps[0]->nbeads;
    unsigned long long r = 77;
    /* bend the posts so that neighbours touch, as in test_many */
    for (long b = 0; b < nb; b++) {
        int i = (int)(b - ps[0]->first[ps[0]->post_of[b]]);
        double dx = 0.3 * i * (urand(&r) - 0.5), dy = 0.6 * i * (urand(&r) - 0.5);
        for (int v = 0; v < 4; v++) { ps[v]->x[b] += dx; ps[v]->y[b] += dy; }
    }
    const int moves = 120;
    int same = 1;
    double err = 0, fmx = 0;
    long pairs_in_range = 0;
    for (int k = 0; k < moves; k++) {
        for (int v = 0; v < 4; v++) cp_posts_forces_alone(ps[v]);
        for (int a = 0; a < 3; a++) {
            const double *f0 = force(ps[0], a);
            same &= memcmp(f0, force(ps[1], a), nb * sizeof(double)) == 0;
            same &= memcmp(f0, force(ps[2], a), nb * sizeof(double)) == 0;
            for (long b = 0; b < nb; b++) {
                err = fmax(err, fabs(force(ps[3], a)[b] - f0[b]));
                fmx = fmax(fmx, fabs(f0[b]));
            }
        }
        /* every bead takes a random step of up to 0.05 per axis */
        for (long b = 0; b < nb; b++)
            for (int a = 0; a < 3; a++) {
                double d = 0.1 * (urand(&r) - 0.5);
                for (int v = 0; v < 4; v++) coord(ps[v], a)[b] += d;
            }
    }
    for (long b = 0; b < nb; b++)
        for (long k = ps[1]->nl_start[b]; k < ps[1]->nl_start[b + 1]; k++) pairs_in_range++;
    cp_check(same, "%d moves of %ld beads: forces with the default skin %.2g, no skin and "
             "skin 2 bitwise identical", moves, nb, CP_POSTS_SKIN);
    cp_check(pairs_in_range > 50, "the scene has steric contacts (%ld listed pairs without skin)",
             pairs_in_range);
    cp_check(ps[0]->nl_builds > 1 && ps[0]->nl_builds < moves / 2,
             "default skin: %ld list builds in %d moves (rebuilt, and reused)",
             ps[0]->nl_builds, moves);
    cp_check(ps[3]->nl_ok == 0 && err <= 1e-12 * fmx,
             "a list over its capacity falls back to the cell walk: max |dF| %.2e "
             "(max |F| %.2e, tol 1e-12 relative)", err, fmx);
    for (int v = 0; v < 4; v++) cp_posts_destroy(&ps[v]);
    free(s);
}

/* ---- bad input ----------------------------------------------------------- */
static void test_errors(void)
{
    cp_posts_params p;
    cp_posts_params_default(&p);
    cp_post_spec s[2];
    cp_posts *ps;
    cp_msg m;
    cp_post_spec_default(&s[0]);
    cp_post_spec_default(&s[1]);
    s[0].x0 = 10; s[0].y0 = 10;
    s[1].x0 = 11; s[1].y0 = 10.5;
    cp_check_error(cp_posts_create(&ps, &p, 2, s, &m), CP_ERR_PARAM, &m,
                   "overlapping anchors", "overlapping anchors refused");
    s[1].x0 = 20;
    s[1].nbeads = 1;
    cp_check_error(cp_posts_create(&ps, &p, 2, s, &m), CP_ERR_PARAM, &m,
                   "post 1 has N = 1 beads; a post needs N >= 2", "N < 2 refused");
    s[1].nbeads = 7;
    cp_check_error(cp_posts_create(&ps, &p, 2, s, &m), CP_ERR_PARAM, &m,
                   "post 1 is taller than the chamber", "post taller than the chamber refused");
    s[1].nbeads = 5;
    s[1].kappa_b = -1e-4;
    cp_check_error(cp_posts_create(&ps, &p, 2, s, &m), CP_ERR_PARAM, &m,
                   "bending stiffness kappa_b = -0.0001", "negative bending stiffness refused");
    s[1].kappa_b = 1e-4;
    s[1].k_s = NAN;
    cp_check_error(cp_posts_create(&ps, &p, 2, s, &m), CP_ERR_PARAM, &m,
                   "stretching stiffness k_s = nan", "non-finite stretching stiffness refused");
    s[1].k_s = 0.5;
    p.k_anchor = -3;
    cp_check_error(cp_posts_create(&ps, &p, 2, s, &m), CP_ERR_PARAM, &m,
                   "anchor stiffness k_anchor = -3", "negative anchor stiffness refused");
    p.k_anchor = 0;
    p.skin = INFINITY;
    cp_check_error(cp_posts_create(&ps, &p, 2, s, &m), CP_ERR_PARAM, &m,
                   "neighbour-list skin = inf must be finite", "non-finite skin refused");
    p.skin = 0;
    s[1].x0 = 0.5;
    cp_check_error(cp_posts_create(&ps, &p, 2, s, &m), CP_ERR_PARAM, &m,
                   "closer than its radius", "anchor inside the wall range refused");
    s[1].x0 = 20;
    s[1].k_s = 20.0;
    cp_check_error(cp_posts_create(&ps, &p, 2, s, &m), CP_ERR_UNSTABLE, &m,
                   "stretching spring of post 1 (k_s = 20)", "too stiff a bond refused");
    printf("      message: %s\n", m.text);
    cp_check(strstr(m.text, "lambda M dt^2 = 19.6 exceeds 4") != NULL &&
                 strstr(m.text, "largest dt that passes is 0.45") != NULL,
             "message gives the fluid-coupled criterion and the largest dt "
             "(sqrt(4 / (4 k_s M)) = 0.452)");
    /* the same bond without fluid (overdamped beads): lambda M dt <= 1 */
    p.no_fluid = 1;
    cp_check_error(cp_posts_create(&ps, &p, 2, s, &m), CP_ERR_UNSTABLE, &m,
                   "lambda M dt = 19.6 exceeds 1", "too stiff a bond refused without fluid");
    cp_check(strstr(m.text, "largest dt that passes is 0.051") != NULL,
             "message gives the overdamped largest dt (1 / (4 k_s M) = 0.0510)");
    p.no_fluid = 0;
    s[1].k_s = 0;
    cp_posts_stability st;
    cp_check_ok(cp_posts_check(&p, 2, s, &st, &m), &m, "two paper posts pass the checks");
    printf("      paper post: M = %.4f, lambda stretch %.3g bend %.3g anchor %.3g morse %.3g "
           "wall %.3g total %.3g; dt_max total %.3f; overlaps at f_design: bead %.3f wall %.3f\n",
           st.mobility, st.lambda_stretch, st.lambda_bend, st.lambda_anchor, st.lambda_morse,
           st.lambda_wall, st.lambda_total, st.dt_total, st.morse_overlap, st.wall_overlap);
    cp_check(st.morse_overlap < 0.1 && st.wall_overlap < 0.1,
             "default Morse: overlap under the design force %.3f < 0.1 dx", st.morse_overlap);
    /* Fig. 2A(iii): L = 0.875 mm, l0 = 7.75/4, still fits (tip 8.75 < 10 - a/2) */
    s[1].l0 = 7.75 / 4;
    cp_check_ok(cp_posts_check(&p, 2, s, &st, &m), &m, "the paper's L = 0.875 mm post passes");
}

int main(void)
{
    test_gradient();
    test_static(5, 0);
    test_static(11, 1);
    test_euler_bernoulli();
    test_release();
    test_many();
    test_neighbour_list();
    test_errors();
    return cp_test_finish();
}
