/* bench_ard.c — FTCS advection-diffusion throughput (kernels/ard.c).
 *
 * Cases (unit: cell-species update, "CSUP"):
 *   ard_ftcs    M = 1 species with a source field, frozen random velocity;
 *               model 48 B/update in double (24 in float): read C, write
 *               C_new, read src, read ux, uy, uz (write-allocate of C_new
 *               not counted).
 *   ard_ftcs2   M = 2 species (one with a source), the velocity read once
 *               per cell for both: (24 + 16 + 24) / 2 = 32 B/update.
 *   ard_buoy    cp_ard_add_buoyancy, M = 1: row sums (read C) then
 *               fz += ... (read C, read and write fz): 32 B per cell.
 *   ard_stream  not a kernel: the ceiling of ard_ftcs's access pattern, the
 *               same five reads (C, src, ux, uy, uz) and one write (C_new)
 *               of the same arrays and row partition as one unit-stride
 *               loop with no stencil (48 B per cell in double, 24 in
 *               float). ard_ftcs / ard_stream in the same run is how far
 *               the FTCS loop is from streaming its own bytes; ard_stream
 *               against the in-place 19-array baseline is how far this
 *               5-read + 1-write pattern is from that baseline.
 * The velocity and force arrays are first-touched with the kernels' row
 * partition, as the LBM does for its own.
 */
#include "bench.h"
#include "ard.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif


typedef struct {
    cp_ard *a;
    cp_real *u[3];
    cp_real *fz;
    int buoy;
} ard_state;

static double urand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (*s >> 8) / 16777216.0;
}

static void *setup_m(const cp_bench_size *sz, char *err, int M, int buoy)
{
    ard_state *st = calloc(1, sizeof *st);
    if (!st) { snprintf(err, 256, "out of memory"); return NULL; }
    cp_ard_params p;
    cp_ard_params_default(&p);
    p.nx = sz->nx; p.ny = sz->ny; p.nz = sz->nz;
    for (int k = 0; k < 3; k++) p.periodic[k] = sz->walls ? 0 : 1;
    p.nspecies = M;
    for (int j = 0; j < M; j++) {
        p.sp[j].D = 0.1;
        p.sp[j].g_beta = 1e-3;
        p.sp[j].c0 = 1.0;
        p.sp[j].use_source = j == 0;
    }
    cp_msg m;
    if (cp_ard_create(&st->a, &p, &m) != CP_OK) {
        snprintf(err, 256, "%.255s", m.text);
        free(st);
        return NULL;
    }
    const size_t n = st->a->ncells, nrows = st->a->nrows, nx = (size_t)sz->nx;
    for (int k = 0; k < 3; k++) st->u[k] = cp_alloc(n * sizeof(cp_real));
    st->fz = cp_alloc(n * sizeof(cp_real));
    if (!st->u[0] || !st->u[1] || !st->u[2] || !st->fz) {
        snprintf(err, 256, "cannot allocate velocity fields of %zu cells", n);
        for (int k = 0; k < 3; k++) cp_free(st->u[k]);
        cp_free(st->fz);
        cp_ard_destroy(&st->a);
        free(st);
        return NULL;
    }
    st->buoy = buoy;
    cp_ard *a = st->a;
#pragma omp parallel
    {
        int t = 0, nt = 1;
#ifdef _OPENMP
        t = omp_get_thread_num();
        nt = omp_get_num_threads();
#endif
        size_t r0 = nrows * (size_t)t / (size_t)nt, r1 = nrows * (size_t)(t + 1) / (size_t)nt;
        for (size_t c = r0 * nx; c < r1 * nx; c++) {
            unsigned s = (unsigned)c * 2654435761u + 1u;
            /* |u| <= 0.01 against D = 0.1: cell Peclet <= 0.1; a source
             * far from the positivity limit */
            for (int k = 0; k < 3; k++) st->u[k][c] = (cp_real)(0.02 * (urand(&s) - 0.5));
            a->src[0][c] = (cp_real)(1e-6 * (urand(&s) - 0.5));
            a->c[0][c] = (cp_real)(1.0 + 0.01 * urand(&s));
            st->fz[c] = 0;
        }
    }
    return st;
}

static void *setup_1(const cp_bench_size *sz, char *err) { return setup_m(sz, err, 1, 0); }
static void *setup_2(const cp_bench_size *sz, char *err) { return setup_m(sz, err, 2, 0); }
static void *setup_b(const cp_bench_size *sz, char *err) { return setup_m(sz, err, 1, 1); }

static void run_ftcs(void *state, long iters)
{
    ard_state *st = state;
    cp_ard_run(st->a, st->u[0], st->u[1], st->u[2], iters);
}

static void run_buoy(void *state, long iters)
{
    ard_state *st = state;
#pragma omp parallel
    {
        for (long i = 0; i < iters; i++) cp_ard_add_buoyancy(st->a, st->fz);
    }
}

/* ard_stream: out = C + 0.1 (src + ux + uy + uz), the kernels' row partition */
static void run_stream(void *state, long iters)
{
    ard_state *st = state;
    cp_ard *a = st->a;
#pragma omp parallel
    {
        size_t r0, r1;
        cp_team_rows(a->nrows, &r0, &r1);
        const size_t c0 = r0 * (size_t)a->nx, c1 = r1 * (size_t)a->nx;
        for (long i = 0; i < iters; i++) {
            const cp_real *restrict c = a->c[0], *restrict s = a->src[0];
            const cp_real *restrict ux = st->u[0], *restrict uy = st->u[1],
                                    *restrict uz = st->u[2];
            cp_real *restrict o = a->c_next[0];
#pragma omp simd
            for (size_t k = c0; k < c1; k++)
                o[k] = c[k] + (cp_real)0.1 * (s[k] + ux[k] + uy[k] + uz[k]);
#pragma omp barrier
        }
    }
}

static double work_ftcs(void *state)
{
    ard_state *st = state;
    return (double)st->a->ncells * st->a->nspecies;
}

static double bytes_ftcs(void *state)
{
    ard_state *st = state;
    return cp_ard_bytes_per_update(st->a, 1);
}

static double work_buoy(void *state)
{
    ard_state *st = state;
    return (double)st->a->ncells;
}

static double bytes_buoy(void *state)
{
    (void)state;
    return 4.0 * sizeof(cp_real); /* C twice, fz read + write */
}

static void teardown(void *state)
{
    ard_state *st = state;
    for (int k = 0; k < 3; k++) cp_free(st->u[k]);
    cp_free(st->fz);
    cp_ard_destroy(&st->a);
    free(st);
}

static cp_bench_case ard_ftcs = {
    .name = "ard_ftcs",
    .what = "FTCS advection-diffusion + source, 1 species, frozen velocity",
    .unit = "CSUP",
    .sizes = "40x40x10,256x128x128",
    .setup = setup_1,
    .run = run_ftcs,
    .work_per_iter = work_ftcs,
    .bytes_per_work = bytes_ftcs,
    .teardown = teardown,
};
CP_BENCH_REGISTER(ard_ftcs)

static cp_bench_case ard_ftcs2 = {
    .name = "ard_ftcs2",
    .what = "FTCS advection-diffusion, 2 species sharing the velocity",
    .unit = "CSUP",
    .sizes = "40x40x10,256x128x128",
    .setup = setup_2,
    .run = run_ftcs,
    .work_per_iter = work_ftcs,
    .bytes_per_work = bytes_ftcs,
    .teardown = teardown,
};
CP_BENCH_REGISTER(ard_ftcs2)

static cp_bench_case ard_buoy = {
    .name = "ard_buoy",
    .what = "buoyancy: fixed-order volume mean + fz += -gb (C - <C>), 1 species",
    .unit = "cell",
    .sizes = "40x40x10,256x128x128",
    .setup = setup_b,
    .run = run_buoy,
    .work_per_iter = work_buoy,
    .bytes_per_work = bytes_buoy,
    .teardown = teardown,
};
CP_BENCH_REGISTER(ard_buoy)

static cp_bench_case ard_stream = {
    .name = "ard_stream",
    .what = "ceiling of ard_ftcs's access pattern: 5 reads + 1 write, no stencil",
    .unit = "cell",
    .sizes = "40x40x10,256x128x128",
    .setup = setup_1,
    .run = run_stream,
    .work_per_iter = work_ftcs,
    .bytes_per_work = bytes_ftcs,
    .teardown = teardown,
};
CP_BENCH_REGISTER(ard_stream)
