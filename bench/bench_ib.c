/* bench_ib.c — immersed-boundary and posts cases for the bench harness.
 *
 * Sizes: "NXxNYxNZ:BEADS" (":BEADS" goes to cp_bench_size.nitems). For the
 * posts case nitems is the number of 5-bead posts. Without it, ib cases use
 * 1000 beads and the posts case uses 5 posts.
 *   ib_spread_interp  set_positions + vector spread + vector interpolation
 *   ib_spread         set_positions + vector spread
 *   ib_interp         vector interpolation, stencils bound once
 *   posts_phase       the whole posts phase of a step: set_positions, interpolate
 *                     u, forces, spread, advance (paper: 5 posts x 5 beads)
 * Work unit: one bead. Bytes per bead: the width^3 cells x 3 components read
 * (and written, for spread) plus the bead's stored stencil, as counted by
 * cp_ib_bytes_per_bead. Beads are uniform random in the box (a throughput
 * case; 100 000 beads in 40x40x10 is ~6 per cell). Spread accumulates into the
 * field across iterations, as in the time loop; the field is not re-zeroed.
 */
#include "bench.h"
#include "ib.h"
#include "posts.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    int mode;             /* 0 spread+interp, 1 spread, 2 interp, 3 posts */
    cp_ib *ib;
    cp_posts *ps;
    long nb;
    size_t ncells;
    double *x, *y, *z, *F[3], *U[3];
    cp_real *f[3], *u[3];
} ib_state;

static double urand(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

static void ib_teardown(void *vs)
{
    ib_state *s = vs;
    if (!s) return;
    cp_ib_destroy(&s->ib);
    cp_posts_destroy(&s->ps);
    if (s->mode != 3) {
        free(s->x); free(s->y); free(s->z);
        for (int a = 0; a < 3; a++) { free(s->F[a]); free(s->U[a]); }
    }
    for (int a = 0; a < 3; a++) { cp_free(s->f[a]); cp_free(s->u[a]); }
    free(s);
}

static ib_state *alloc_fields(const cp_bench_size *sz, ib_state *s, char *err)
{
    s->ncells = (size_t)sz->nx * sz->ny * sz->nz;
    for (int a = 0; a < 3; a++) {
        s->f[a] = cp_alloc(s->ncells * sizeof(cp_real));
        s->u[a] = cp_alloc(s->ncells * sizeof(cp_real));
        if (!s->f[a] || !s->u[a]) {
            snprintf(err, 256, "cannot allocate fields for %dx%dx%d", sz->nx, sz->ny, sz->nz);
            return NULL;
        }
    }
    return s;
}

static void *ib_setup_mode(const cp_bench_size *sz, char *err, int mode)
{
    ib_state *s = calloc(1, sizeof *s);
    if (!s) { snprintf(err, 256, "out of memory"); return NULL; }
    s->mode = mode;
    s->nb = sz->nitems > 0 ? sz->nitems : 1000;
    if (!alloc_fields(sz, s, err)) { ib_teardown(s); return NULL; }
    unsigned long long r = 42;
    for (int a = 0; a < 3; a++)
        for (size_t c = 0; c < s->ncells; c++) s->u[a][c] = (cp_real)(1e-4 * (urand(&r) - 0.5));
    s->x = malloc(s->nb * sizeof(double));
    s->y = malloc(s->nb * sizeof(double));
    s->z = malloc(s->nb * sizeof(double));
    int ok = s->x && s->y && s->z;
    for (int a = 0; a < 3; a++) {
        s->F[a] = malloc(s->nb * sizeof(double));
        s->U[a] = malloc(s->nb * sizeof(double));
        ok = ok && s->F[a] && s->U[a];
    }
    if (!ok) { snprintf(err, 256, "cannot allocate %ld beads", s->nb); ib_teardown(s); return NULL; }
    for (long b = 0; b < s->nb; b++) {
        s->x[b] = sz->nx * urand(&r);
        s->y[b] = sz->ny * urand(&r);
        s->z[b] = sz->nz * urand(&r);
        for (int a = 0; a < 3; a++) s->F[a][b] = 1e-9 * (urand(&r) - 0.5);
    }
    cp_ib_params p;
    cp_ib_params_default(&p);
    p.nx = sz->nx; p.ny = sz->ny; p.nz = sz->nz;
    for (int a = 0; a < 3; a++) p.periodic[a] = sz->walls ? 0 : 1;
    p.max_beads = s->nb;
    cp_msg m;
    if (cp_ib_create(&s->ib, &p, &m) != CP_OK) {
        snprintf(err, 256, "%.255s", m.text);
        ib_teardown(s);
        return NULL;
    }
    cp_ib_set_positions(s->ib, s->nb, s->x, s->y, s->z);
    return s;
}

static void *setup_si(const cp_bench_size *sz, char *err) { return ib_setup_mode(sz, err, 0); }
static void *setup_s(const cp_bench_size *sz, char *err) { return ib_setup_mode(sz, err, 1); }
static void *setup_i(const cp_bench_size *sz, char *err) { return ib_setup_mode(sz, err, 2); }

/* the paper's posts: N = 5, l0 = 1.75, a = 1.3, on a grid of spacing 4.4
 * (the Fig. 2 lattice) centred in the box */
static void *setup_posts(const cp_bench_size *sz, char *err)
{
    ib_state *s = calloc(1, sizeof *s);
    if (!s) { snprintf(err, 256, "out of memory"); return NULL; }
    s->mode = 3;
    const int np = sz->nitems > 0 ? (int)sz->nitems : 5;
    if (!alloc_fields(sz, s, err)) { ib_teardown(s); return NULL; }
    cp_post_spec *spec = calloc(np, sizeof *spec);
    if (!spec) { snprintf(err, 256, "out of memory"); ib_teardown(s); return NULL; }
    int side = (int)ceil(sqrt((double)np));
    /* the paper's 4.4 spacing, tightened to fit many posts in the box */
    const double dsp = fmin(4.4, (fmin(sz->nx, sz->ny) - 4.0) / side);
    for (int q = 0; q < np; q++) {
        cp_post_spec_default(&spec[q]);
        spec[q].x0 = 0.5 * sz->nx + dsp * ((q % side) - 0.5 * (side - 1));
        spec[q].y0 = 0.5 * sz->ny + dsp * ((q / side) - 0.5 * (side - 1));
        spec[q].coating = q == 0 ? CP_COAT_CAT : CP_COAT_NONE;
    }
    cp_posts_params pp;
    cp_posts_params_default(&pp);
    pp.nx = sz->nx; pp.ny = sz->ny; pp.nz = sz->nz;
    for (int a = 0; a < 3; a++) pp.periodic[a] = sz->walls ? 0 : 1;
    cp_msg m;
    cp_status st = cp_posts_create(&s->ps, &pp, np, spec, &m);
    free(spec);
    if (st != CP_OK) { snprintf(err, 256, "%.255s", m.text); ib_teardown(s); return NULL; }
    s->nb = s->ps->nbeads;
    cp_ib_params p;
    cp_ib_params_default(&p);
    p.nx = sz->nx; p.ny = sz->ny; p.nz = sz->nz;
    for (int a = 0; a < 3; a++) p.periodic[a] = sz->walls ? 0 : 1;
    p.max_beads = s->nb;
    if (cp_ib_create(&s->ib, &p, &m) != CP_OK) {
        snprintf(err, 256, "%.255s", m.text);
        ib_teardown(s);
        return NULL;
    }
    /* the velocity field stays zero so that repeated iterations leave the
     * posts where they are: every operation still runs in full */
    return s;
}

static void ib_run(void *vs, long iters)
{
    ib_state *s = vs;
#pragma omp parallel
    for (long it = 0; it < iters; it++) {
        switch (s->mode) {
        case 0:
            cp_ib_set_positions(s->ib, s->nb, s->x, s->y, s->z);
            cp_ib_spread_vec(s->ib, s->F[0], s->F[1], s->F[2], s->f[0], s->f[1], s->f[2]);
            cp_ib_interp_vec(s->ib, s->u[0], s->u[1], s->u[2], s->U[0], s->U[1], s->U[2]);
            break;
        case 1:
            cp_ib_set_positions(s->ib, s->nb, s->x, s->y, s->z);
            cp_ib_spread_vec(s->ib, s->F[0], s->F[1], s->F[2], s->f[0], s->f[1], s->f[2]);
            break;
        case 2:
            cp_ib_interp_vec(s->ib, s->u[0], s->u[1], s->u[2], s->U[0], s->U[1], s->U[2]);
            break;
        default: {
            cp_posts *ps = s->ps;
            cp_ib_set_positions(s->ib, ps->nbeads, ps->x, ps->y, ps->z);
            cp_ib_interp_vec(s->ib, s->u[0], s->u[1], s->u[2], ps->ux, ps->uy, ps->uz);
            cp_posts_forces(ps);
            cp_ib_spread_vec(s->ib, ps->fx, ps->fy, ps->fz, s->f[0], s->f[1], s->f[2]);
            cp_posts_advance(ps);
        }
        }
    }
}

static double ib_work(void *vs) { return (double)((ib_state *)vs)->nb; }

static double ib_bytes(void *vs)
{
    ib_state *s = vs;
    switch (s->mode) {
    case 0: return cp_ib_bytes_per_bead(s->ib, 1) + cp_ib_bytes_per_bead(s->ib, 0);
    case 1: return cp_ib_bytes_per_bead(s->ib, 1);
    case 2: return cp_ib_bytes_per_bead(s->ib, 0);
    default: /* spread + interp + bead state (positions, forces, velocities) */
        return cp_ib_bytes_per_bead(s->ib, 1) + cp_ib_bytes_per_bead(s->ib, 0) +
               9 * 2 * sizeof(double);
    }
}

#define IB_SIZES                                                               \
    "40x40x10:25,40x40x10:1000,40x40x10:100000,128x128x128:25,"                \
    "128x128x128:1000,128x128x128:100000"

static cp_bench_case bench_ib_spread_interp = {
    "ib_spread_interp", "IB set_positions + spread + interpolate (peskin4, 3 components)",
    "bead", IB_SIZES, setup_si, ib_run, ib_work, ib_bytes, ib_teardown, NULL, NULL, NULL};
static cp_bench_case bench_ib_spread = {
    "ib_spread", "IB set_positions + tiled spread (peskin4, 3 components)", "bead", IB_SIZES,
    setup_s, ib_run, ib_work, ib_bytes, ib_teardown, NULL, NULL, NULL};
static cp_bench_case bench_ib_interp = {
    "ib_interp", "IB interpolation, stencils bound (peskin4, 3 components)", "bead", IB_SIZES,
    setup_i, ib_run, ib_work, ib_bytes, ib_teardown, NULL, NULL, NULL};
static cp_bench_case bench_posts_phase = {
    "posts_phase",
    "posts phase: set_positions, interp u, forces, spread, advance (5-bead paper posts)",
    "bead", "40x40x10:5,128x128x128:1000", setup_posts, ib_run, ib_work, ib_bytes,
    ib_teardown, NULL, NULL, NULL};


CP_BENCH_REGISTER(bench_ib_spread_interp)
CP_BENCH_REGISTER(bench_ib_spread)
CP_BENCH_REGISTER(bench_ib_interp)
CP_BENCH_REGISTER(bench_posts_phase)
