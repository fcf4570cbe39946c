/* ARD unit tests: positivity limit and its accounting, refused parameters
 * with their messages, 1 vs 2 threads bitwise, buoyancy sign and mean
 * removal, M = 0. */
#include "ard.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double urand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (*s >> 8) / 16777216.0;
}

static cp_ard *make(int nx, int ny, int nz, const int per[3], int M, int src,
                    const cp_real *init0, double dt)
{
    cp_ard_params p;
    cp_ard_params_default(&p);
    p.nx = nx; p.ny = ny; p.nz = nz;
    for (int k = 0; k < 3; k++) p.periodic[k] = per[k];
    p.dt = dt;
    p.nspecies = M;
    for (int j = 0; j < M; j++) {
        p.sp[j].D = 0.03 + 0.02 * j;
        p.sp[j].g_beta = j ? -5e-4 : 1e-3;
        p.sp[j].c0 = 1.0 + j;
        p.sp[j].init = j == 0 ? init0 : NULL;
        p.sp[j].use_source = src;
    }
    cp_ard *a;
    cp_msg m;
    if (cp_ard_create(&a, &p, &m) != CP_OK) { printf("%s\n", m.text); exit(2); }
    return a;
}

/* Positivity: one cell holding C = 1 gets a sink of 100 per unit time. */
static void positivity(void)
{
    const int walls[3] = {0, 0, 0};
    const int nx = 7, ny = 6, nz = 5;
    size_t n = (size_t)nx * ny * nz;
    cp_real *init = calloc(n, sizeof *init);
    const size_t hot = 3 + nx * (2 + ny * 2);
    init[hot] = 1;
    for (int trial = 0; trial < 2; trial++) {
        cp_ard *a = make(nx, ny, nz, walls, 1, 1, init, 1.0);
        cp_real *u[3];
        for (int k = 0; k < 3; k++) {
            u[k] = malloc(n * sizeof(cp_real));
            unsigned s = 99u + k;
            for (size_t c = 0; c < n; c++) u[k][c] = (cp_real)(0.01 * (urand(&s) - 0.5));
        }
        double cmin = INFINITY, worst_acc = 0;
        for (int step = 0; step < 20; step++) {
            memset(a->src[0], 0, n * sizeof(cp_real));
            /* trial 0: sink only in the hot cell; trial 1: everywhere */
            if (trial == 0) a->src[0][hot] = -100;
            else for (size_t c = 0; c < n; c++) a->src[0][c] = -100;
            double before = cp_ard_total(a, 0);
            cp_ard_step(a, u[0], u[1], u[2]);
            double after = cp_ard_total(a, 0), applied = cp_ard_source_total(a, 0);
            /* the amount actually removed is what the source field now says */
            worst_acc = fmax(worst_acc, fabs(after - (before + applied)));
            for (size_t c = 0; c < n; c++) cmin = fmin(cmin, a->c[0][c]);
            if (step == 0 && trial == 0)
                cp_check(applied > -1.0 - 1e-12 && applied < 0,
                         "requested removal 100 from a cell holding <= 1: applied "
                         "amount %.6g is limited to the content", applied);
        }
        cp_check(cmin >= 0, "%s: sink 100x the content never drives C below 0 (min %.3g)",
                 trial ? "sink in every cell" : "sink in one cell", cmin);
        /* accounting: total' = total + dt sum(src applied); round-off of a few
         * ulps of the total (<= 1) per step */
        cp_check(worst_acc <= CP_TOL(1e-14, 1e-6),
                 "total' - total equals the applied source amount to %.2e (tol %.0e, round-off)",
                 worst_acc, CP_TOL(1e-14, 1e-6));
        for (int k = 0; k < 3; k++) free(u[k]);
        cp_ard_destroy(&a);
    }
    free(init);
}

static void errors(void)
{
    cp_msg m;
    cp_ard_params p;
    cp_ard_params_default(&p);
    p.nx = 4; p.ny = 4; p.nz = 4;
    p.nspecies = 1;
    p.sp[0].name = "H2O2";
    p.sp[0].D = 0.2; /* 0.2 > 1/6 */
    cp_ard *a = NULL;
    cp_status s = cp_ard_create(&a, &p, &m);
    cp_check_error(s, CP_ERR_UNSTABLE, &m, "1/6", "D dt = 0.2 refused, names the limit");
    cp_check_error(s, CP_ERR_UNSTABLE, &m, "= 0.2 of H2O2", "... and the value and species");
    cp_check_error(s, CP_ERR_UNSTABLE, &m, "lower dt to <= 0.833333", "... and the largest dt");
    cp_check(a == NULL, "no object on failure");
    p.sp[0].D = 0.05;
    p.dt = 4.0; /* sub-cycled chemistry: 0.2 again */
    s = cp_ard_create(&a, &p, &m);
    cp_check_error(s, CP_ERR_UNSTABLE, &m, "lower dt to <= 3.33333", "sub-cycled dt = 4 refused with the largest dt");
    p.dt = 1.0;
    p.sp[0].D = -1;
    s = cp_ard_create(&a, &p, &m);
    cp_check_error(s, CP_ERR_PARAM, &m, "D = -1", "negative D refused");
    p.sp[0].D = 0.05;
    p.sp[0].c0 = -0.1;
    s = cp_ard_create(&a, &p, &m);
    cp_check_error(s, CP_ERR_PARAM, &m, "C0 = -0.1", "negative C0 refused");
    p.sp[0].c0 = 1;
    p.nspecies = 5;
    s = cp_ard_create(&a, &p, &m);
    cp_check_error(s, CP_ERR_PARAM, &m, "M = 5", "too many species refused");
    p.nspecies = 1;
    s = cp_ard_create(&a, &p, &m);
    cp_check_ok(s, &m, "D = 0.05, dt = 1 accepted");
    /* cell Peclet: |u| = 0.15, D = 0.05 -> Pe = 3 */
    s = cp_ard_check_peclet(a, 0.15, &m);
    cp_check_error(s, CP_ERR_UNSTABLE, &m, "= 3 of H2O2", "Pe = 3 refused, names the value");
    cp_check_error(s, CP_ERR_UNSTABLE, &m, "limit 2", "... and the limit");
    cp_check_error(s, CP_ERR_UNSTABLE, &m, "raise D to >= 0.075", "... and the smallest D");
    cp_check_ok(cp_ard_check_peclet(a, 0.1, &m), &m, "Pe = 2 accepted");
    /* the run-time form finds the max component */
    size_t n = a->ncells;
    cp_real *u0 = calloc(n, sizeof *u0), *u1 = calloc(n, sizeof *u1);
    u1[17] = (cp_real)-0.125;
    s = cp_ard_check_flow(a, u0, u1, u0, &m);
    cp_check_error(s, CP_ERR_UNSTABLE, &m, "= 2.5 of H2O2", "check_flow finds |uy| = 0.125 (Pe 2.5)");
    free(u0);
    free(u1);
    /* reaction step: r = 0.5 per step from C = 2 -> fraction 0.25 > 0.1 */
    s = cp_ard_check_reaction("H2O2", 0.5, 2.0, 1.0, &m);
    cp_check_error(s, CP_ERR_UNSTABLE, &m, "= 0.25", "reaction fraction 0.25 refused, names the value");
    cp_check_error(s, CP_ERR_UNSTABLE, &m, "lower dt to <= 0.4", "... and the largest dt");
    cp_check_ok(cp_ard_check_reaction("H2O2", 0.05, 2.0, 1.0, &m), &m, "fraction 0.025 accepted");
    cp_check(cp_ard_reaction_fraction(1e-3, 0, 1, 1) == INFINITY, "fraction of an empty cell is inf");
    cp_ard_destroy(&a);
    cp_check(a == NULL, "destroy sets the pointer to NULL");
    cp_ard_destroy(&a); /* safe on NULL */
    cp_ard_destroy(NULL);
}

/* 1 vs 2 threads: FTCS (advection, diffusion, limited sinks) + buoyancy */
static void threads(const char *what, int nx, int ny, int nz, const int per[3], int vext)
{
    size_t n = (size_t)nx * ny * nz;
    cp_real *init = malloc(n * sizeof *init), *u[3], *src = malloc(n * sizeof *src);
    unsigned s = 1234u;
    for (size_t c = 0; c < n; c++) init[c] = (cp_real)(0.5 + urand(&s));
    for (int k = 0; k < 3; k++) {
        u[k] = cp_alloc(n * sizeof(cp_real)); /* 64-byte aligned, as the LBM's */
        for (size_t c = 0; c < n; c++) u[k][c] = (cp_real)(0.04 * (urand(&s) - 0.5));
    }
    for (size_t c = 0; c < n; c++) src[c] = (cp_real)(urand(&s) < 0.05 ? -3.0 : 0.01 * urand(&s));
    cp_ard *a[2];
    cp_real *fz[2];
    for (int t = 0; t < 2; t++) {
        a[t] = make(nx, ny, nz, per, 2, 1, init, 1.0);
        a[t]->prefetch = vext; /* the large-field vector loop on both sides */
        fz[t] = calloc(n, sizeof(cp_real));
        omp_set_num_threads(t + 1);
#pragma omp parallel
        {
            for (int step = 0; step < 40; step++) {
#pragma omp for schedule(static)
                for (size_t c = 0; c < n; c++) {
                    a[t]->src[0][c] = src[c];
                    a[t]->src[1][c] = -src[c];
                    fz[t][c] = 0;
                }
                cp_ard_step(a[t], u[0], u[1], u[2]);
                cp_ard_add_buoyancy(a[t], fz[t]);
            }
        }
    }
    omp_set_num_threads(2);
    int same = 1;
    for (int j = 0; j < 2; j++) {
        same &= memcmp(a[0]->c[j], a[1]->c[j], n * sizeof(cp_real)) == 0;
        same &= memcmp(a[0]->src[j], a[1]->src[j], n * sizeof(cp_real)) == 0;
        same &= memcmp(&a[0]->mean[j], &a[1]->mean[j], sizeof(double)) == 0;
    }
    same &= memcmp(fz[0], fz[1], n * sizeof(cp_real)) == 0;
    cp_check(same, "%s%s: C, applied sources, means and fz after 40 steps bitwise equal "
                   "for 1 and 2 threads", what, vext ? " (large-field vector loop)" : "");
    double t0 = cp_ard_total(a[1], 0);
    cp_check(a[1]->mean[0] == t0 / (double)n,
             "%s: buoyancy mean equals cp_ard_total/ncells bitwise", what);
    for (int t = 0; t < 2; t++) {
        cp_ard_destroy(&a[t]);
        free(fz[t]);
    }
    for (int k = 0; k < 3; k++) cp_free(u[k]);
    free(init);
    free(src);
}

/* The face-flux-reuse sweep against the plain one (each cell computes all
 * six of its face fluxes): bitwise equal, for 1 and 2 threads, with blocks
 * smaller than ny (a 300-wide row gives 20-row blocks in double). */
static void reuse_equivalence(const char *what, int nx, int ny, int nz, const int per[3],
                              int threads, int vext)
{
    size_t n = (size_t)nx * ny * nz;
    cp_real *init = malloc(n * sizeof *init), *u[3];
    unsigned s = 777u;
    for (size_t c = 0; c < n; c++) init[c] = (cp_real)(0.5 + urand(&s));
    for (int k = 0; k < 3; k++) {
        u[k] = cp_alloc(n * sizeof(cp_real)); /* 64-byte aligned, as the LBM's */
        for (size_t c = 0; c < n; c++) u[k][c] = (cp_real)(0.04 * (urand(&s) - 0.5));
    }
    cp_ard *a[2];
    omp_set_num_threads(threads);
    for (int t = 0; t < 2; t++) {
        a[t] = make(nx, ny, nz, per, 2, 1, init, 1.0);
        a[t]->reuse_fluxes = t == 0;
        /* the large-field row loop (ftcs_row_vext) on the flux-reuse side:
         * used where nx is a whole number of 64-byte vectors */
        a[t]->prefetch = t == 0 && vext;
        for (int step = 0; step < 10; step++) {
            for (size_t c = 0; c < n; c++) a[t]->src[0][c] = (cp_real)(c % 17 == 0 ? -2.0 : 0.001);
            for (size_t c = 0; c < n; c++) a[t]->src[1][c] = 0;
            cp_ard_run(a[t], step & 1 ? NULL : u[0], step & 1 ? NULL : u[1],
                       step & 1 ? NULL : u[2], 1);
        }
    }
    omp_set_num_threads(2);
    int same = 1;
    for (int j = 0; j < 2; j++) {
        same &= memcmp(a[0]->c[j], a[1]->c[j], n * sizeof(cp_real)) == 0;
        same &= memcmp(a[0]->src[j], a[1]->src[j], n * sizeof(cp_real)) == 0;
    }
    cp_check(same, "%s, %d thread(s)%s: flux-reuse sweep (block %zu rows) bitwise equal to "
                   "the recompute-both-sides sweep", what, threads,
             vext ? ", large-field vector loop" : "", a[0]->block_rows);
    for (int t = 0; t < 2; t++) cp_ard_destroy(&a[t]);
    for (int k = 0; k < 3; k++) cp_free(u[k]);
    free(init);
}

static void buoyancy_sign(void)
{
    const int walls[3] = {0, 0, 0};
    cp_ard *a = make(4, 4, 4, walls, 1, 0, NULL, 1.0);
    cp_real *fz = calloc(a->ncells, sizeof *fz);
    for (size_t c = 0; c < a->ncells; c++) a->c[0][c] = 1;
    a->c[0][5] = (cp_real)0.5; /* fuel depleted in one cell, gb = 1e-3 > 0 */
    cp_ard_add_buoyancy(a, fz);
    cp_check(fz[5] > 0, "depleted fuel (C < <C>, gb > 0) gives fz = %.3e > 0: lighter fluid rises",
             (double)fz[5]);
    cp_check(fz[6] < 0, "the other cells get fz = %.3e < 0 (mean removed)", (double)fz[6]);
    double sum = 0;
    for (size_t c = 0; c < a->ncells; c++) sum += fz[c];
    cp_check(fabs(sum) <= CP_TOL(1e-17, 1e-9), "sum of fz = %.2e: no net force (mean removed)", sum);
    for (size_t c = 0; c < a->ncells; c++) a->c[0][c] = (cp_real)0.7;
    for (size_t c = 0; c < a->ncells; c++) fz[c] = (cp_real)0.25;
    cp_ard_add_buoyancy(a, fz);
    int exact = 1;
    for (size_t c = 0; c < a->ncells; c++) exact &= fz[c] == (cp_real)0.25;
    cp_check(exact, "uniform C adds exactly nothing to fz (and adds, not overwrites)");
    free(fz);
    cp_ard_destroy(&a);
}

/* cp_ard_set_force: the field equals body force + cp_ard_add_buoyancy bit for
 * bit (it replaces a memset and that call in the coupled step), on 1 and 2
 * threads; clear_sources = 1 zeroes every source field, 0 leaves it alone. */
static void set_force(void)
{
    const int walls[3] = {0, 0, 0};
    cp_ard *a = make(13, 7, 5, walls, 2, 1, NULL, 1.0);
    const size_t n = a->ncells;
    unsigned seed = 7;
    for (int j = 0; j < 2; j++)
        for (size_t c = 0; c < n; c++) a->c[j][c] = (cp_real)(0.5 + urand(&seed));
    cp_real *ref = calloc(n, sizeof *ref), *keep = malloc(n * sizeof(cp_real)), *f[3];
    for (int k = 0; k < 3; k++) f[k] = malloc(n * sizeof(cp_real));
    const double body[3] = {1e-4, -2e-4, 3e-4};
    for (size_t c = 0; c < n; c++) ref[c] = (cp_real)body[2];
    cp_ard_add_buoyancy(a, ref);
    for (int th = 1; th <= 2; th++)
        for (int clear = 0; clear <= 1; clear++) {
            for (int j = 0; j < 2; j++)
                for (size_t c = 0; c < n; c++) a->src[j][c] = (cp_real)(urand(&seed) - 0.5);
            memcpy(keep, a->src[1], n * sizeof(cp_real));
            for (int k = 0; k < 3; k++)
                for (size_t c = 0; c < n; c++) f[k][c] = (cp_real)99;
            omp_set_num_threads(th);
#pragma omp parallel
            cp_ard_set_force(a, body, f[0], f[1], f[2], clear);
            int same = memcmp(f[2], ref, n * sizeof(cp_real)) == 0, flat = 1, zero = 1;
            for (size_t c = 0; c < n; c++) {
                flat &= f[0][c] == (cp_real)body[0] && f[1][c] == (cp_real)body[1];
                for (int j = 0; j < 2; j++) zero &= a->src[j][c] == 0;
            }
            cp_check(same && flat, "set_force (%d thread%s, clear %d): fx, fy = body force, fz = "
                     "body + buoyancy bit for bit", th, th > 1 ? "s" : "", clear);
            int kept = memcmp(keep, a->src[1], n * sizeof(cp_real)) == 0;
            cp_check(clear ? zero : kept, "set_force clear_sources = %d: source fields %s", clear,
                     clear ? "all zero" : "untouched");
        }
    omp_set_num_threads(2);
    for (int k = 0; k < 3; k++) free(f[k]);
    free(ref);
    free(keep);
    cp_ard_destroy(&a);
}

static void empty(void)
{
    cp_ard_params p;
    cp_ard_params_default(&p);
    p.nx = 5; p.ny = 3; p.nz = 2;
    cp_ard *a;
    cp_msg m;
    cp_check_ok(cp_ard_create(&a, &p, &m), &m, "M = 0 is accepted");
    cp_check(a->c[0] == NULL && a->rowsum == NULL, "M = 0 allocates no field");
    cp_ard_step(a, NULL, NULL, NULL);
    cp_ard_add_buoyancy(a, NULL);
    cp_check(cp_ard_bytes_per_update(a, 1) == 0, "M = 0: no bytes moved");
    cp_ard_destroy(&a);
}

int main(void)
{
    positivity();
    set_force();
    errors();
    const int walls[3] = {0, 0, 0}, per[3] = {1, 1, 1}, mixed[3] = {1, 0, 1};
    threads("paper box 40x40x10, walls", 40, 40, 10, walls, 0);
    threads("17x13x11, periodic", 17, 13, 11, per, 0);
    threads("9x2x3, periodic x z, walls y", 9, 2, 3, mixed, 0);
    threads("1x5x4, periodic x z (one cell in x)", 1, 5, 4, mixed, 0);
    threads("64x24x10, walls", 64, 24, 10, walls, 1);
    threads("32x16x8, periodic x z, walls y", 32, 16, 8, mixed, 1);
    for (int th = 1; th <= 2; th++) {
        for (int v = 0; v <= 1; v++) {
            reuse_equivalence("300x45x7 walls", 300, 45, 7, walls, th, v);
            reuse_equivalence("300x41x6 periodic", 300, 41, 6, per, th, v);
            reuse_equivalence("40x40x10 periodic x z, walls y", 40, 40, 10, mixed, th, v);
            reuse_equivalence("1x3x5 periodic x z", 1, 3, 5, mixed, th, v);
            /* whole 64-byte vectors in double and float: the vector loop runs */
            reuse_equivalence("320x40x9 walls", 320, 40, 9, walls, th, v);
            reuse_equivalence("64x21x6 periodic", 64, 21, 6, per, th, v);
            reuse_equivalence("32x13x7 periodic x z, walls y", 32, 13, 7, mixed, th, v);
        }
    }
    buoyancy_sign();
    empty();
    return cp_test_finish();
}
