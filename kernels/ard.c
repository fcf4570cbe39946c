/* ard.c — species storage, FTCS advection-diffusion with sources, buoyancy.
 * The contract of every function is in ard.h.
 *
 * Sweep: rows (y, z) of the thread's static partition, in y-blocks of
 * block_rows rows walked bottom to top in z (cp_ard_step). Each face flux
 * is evaluated once: x faces in a per-row pre-pass, north and top faces in
 * the main loop, kept in per-thread scratch for the row above in y and the
 * row above in z (ftcs_row_reuse); the first row of a block or of a
 * thread's range recomputes its south/bottom fluxes with the same
 * expression, so the bits are those of the two-sided sweep (ftcs_row, the
 * fallback for threads without scratch), which test_ard_unit checks.
 *
 * Vectorisation (gcc 12, -O3 -march=native on AMD EPYC Zen 5, checked with
 * -fopt-info-vec-optimized and in the disassembly: zmm registers, 8
 * doubles / 16 floats per instruction): in all four instances (with or
 * without velocity, with or without source) the main loop of
 * ftcs_row_reuse, its three flux pre-passes (x faces, south and bottom
 * faces), and the interior loop of the fallback ftcs_row are "loop
 * vectorized using 64 byte vectors" (with a 32-byte epilogue); the
 * positivity write-back of the source becomes a masked store behind a
 * kortest branch. The buoyancy loop and the 8-lane row sums vectorise too.
 * Scalar: only the two end cells of a row in the fallback path.
 * Re-checked for issue 4 (2026-12-13, gcc 12.2.0, -march=native = znver3 +
 * AVX-512 on this Zen 5): `gcc -O3 -march=native -fopenmp -ffp-contract=off
 * -fopt-info-vec-optimized -c kernels/ard.c` prints "loop vectorized using
 * 64 byte vectors" for every loop of ftcs_row_reuse and ftcs_row, and
 * `perf annotate` of `bench --kernel ard_ftcs` shows the hot loop as zmm
 * vmovupd/vaddpd/vmulpd with one vcmpltpd + kortestb per 8 cells.
 *
 * Why it stays near half of the in-run roofline on the 256x128x128 box
 * (issue 4 asks >= 80 %; ~46 % before ftcs_row_vext, ~52-56 % with it, by
 * CPU time; perf/RESULTS.md "FTCS kernel, rewritten for large fields
 * (issue 4)"): not for want of vector code. In L1 the row loops cost ~2.3 cycles per cell
 * (main loop 1.55, x-face pre-pass 0.75), i.e. ~1.5 G updates/s at 3.4 GHz,
 * while the box runs at 0.3-0.45 G/s: the loop is starved by memory, yet it
 * draws only ~22-24 GB/s of DRAM traffic where a plain 5-read + 1-write
 * stream of the same arrays (bench ard_stream) draws ~45. Measured with the
 * same code paths and found not to help (bitwise-identical variants, same
 * session): y-block heights 1 to 128 rows, software prefetch of the next
 * row (all hints, 1-4 rows ahead), non-temporal stores of C_new, padding
 * the scratch against 4K aliasing, x faces recomputed in the main loop
 * (unaligned loads: 10-40 % slower), the same with aligned loads and
 * two-source shuffles (GCC vector extensions: no gain alone), no per-row
 * division, no face masks. What did help on the large box: the aligned
 * shuffle loop AND software prefetch 1 KB ahead inside it, together
 * (ftcs_row_vext, used for fields of 4 MB and more). */
#include "ard.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

typedef cp_real cp_r; /* arithmetic precision = storage precision */

/* 1: the vector-extension row loop (GCC only; see ftcs_row_vext). */
#ifndef CP_ARD_VEXT
#if defined(__GNUC__) && !defined(__clang__)
#define CP_ARD_VEXT 1
#else
#define CP_ARD_VEXT 0
#endif
#endif

/* Bytes of one array's rows in a y-block of the FTCS sweep (cp_ard_step). */
#ifndef CP_ARD_BLOCK_BYTES
#define CP_ARD_BLOCK_BYTES 49152
#endif

void cp_ard_params_default(cp_ard_params *p)
{
    memset(p, 0, sizeof *p);
    p->nx = p->ny = p->nz = 1;
    p->periodic[0] = p->periodic[1] = p->periodic[2] = 1;
    p->dt = 1.0;
}

/* Rows [r0, r1) of this thread: the LBM's partition (cp_team_rows), so a
 * thread reads the velocities it wrote in the sweep and first-touched. */
#define thread_rows cp_team_rows

/* Neighbour index of v on an axis of n cells; -1 behind a wall. */
static inline int neighbour(int v, int n, int periodic)
{
    if (v >= 0 && v < n) return v;
    if (!periodic) return -1;
    return v < 0 ? v + n : v - n;
}

static const char *species_name(const cp_ard_species *s, int j, char *buf,
                                size_t len)
{
    if (s->name && s->name[0]) return s->name;
    snprintf(buf, len, "species %d", j);
    return buf;
}

/* ---- checks ----------------------------------------------------------- */

cp_status cp_ard_check_diffusion(const char *name, double D, double dt,
                                 cp_msg *msg)
{
    if (!name) name = "species";
    if (!(D >= 0) || !isfinite(D))
        return cp_fail(msg, CP_ERR_PARAM,
                       "diffusivity D = %.6g of %s must be finite and >= 0",
                       D, name);
    if (!(dt > 0) || !isfinite(dt))
        return cp_fail(msg, CP_ERR_PARAM,
                       "chemistry time step dt = %.6g must be finite and > 0",
                       dt);
    double dn = D * dt;
    if (dn > CP_ARD_DIFF_MAX)
        return cp_fail(msg, CP_ERR_UNSTABLE,
                       "diffusion number D dt/dx^2 = %.6g of %s (D = %.6g, "
                       "dt = %.6g, lattice units) exceeds the 3-D FTCS limit "
                       "1/6 = %.6g; lower dt to <= %.6g or D to <= %.6g",
                       dn, name, D, dt, CP_ARD_DIFF_MAX, CP_ARD_DIFF_MAX / D,
                       CP_ARD_DIFF_MAX / dt);
    return CP_OK;
}

cp_status cp_ard_check_peclet(const cp_ard *a, double umax, cp_msg *msg)
{
    if (!isfinite(umax))
        return cp_fail(msg, CP_ERR_UNSTABLE, "velocity is not finite");
    umax = fabs(umax);
    for (int j = 0; j < a->nspecies; j++) {
        const double D = a->D[j];
        if (umax == 0) continue;
        if (D == 0)
            return cp_fail(msg, CP_ERR_UNSTABLE,
                           "%s has D = 0: central advection without "
                           "diffusion is unstable (cell Peclet |u| dx/D is "
                           "infinite, limit %.3g); give D >= %.6g for |u| = "
                           "%.6g",
                           a->name[j], CP_ARD_PECLET_MAX,
                           umax / CP_ARD_PECLET_MAX, umax);
        double pe = umax / D;
        if (pe > CP_ARD_PECLET_MAX)
            return cp_fail(msg, CP_ERR_UNSTABLE,
                           "cell Peclet number |u| dx/D = %.6g of %s (|u| = "
                           "%.6g, D = %.6g, lattice units) exceeds the "
                           "central-flux limit %.3g; raise D to >= %.6g, "
                           "lower |u| to <= %.6g, or refine dx by %.3g x",
                           pe, a->name[j], umax, D, CP_ARD_PECLET_MAX,
                           umax / CP_ARD_PECLET_MAX, CP_ARD_PECLET_MAX * D,
                           pe / CP_ARD_PECLET_MAX);
    }
    return CP_OK;
}

cp_status cp_ard_check_flow(const cp_ard *a, const cp_real *ux,
                            const cp_real *uy, const cp_real *uz, cp_msg *msg)
{
    const cp_real *u[3] = {ux, uy, uz};
    double umax = 0;
    for (int k = 0; k < 3; k++) {
        if (!u[k]) continue;
        for (size_t c = 0; c < a->ncells; c++) {
            double v = fabs((double)u[k][c]);
            if (!(v <= umax)) umax = v; /* NaN propagates */
        }
    }
    return cp_ard_check_peclet(a, umax, msg);
}

double cp_ard_reaction_fraction(double rate, double conc, double dt,
                                double cell_volume)
{
    double removed = fabs(rate) * dt, content = conc * cell_volume;
    if (removed == 0) return 0;
    if (!(content > 0)) return INFINITY;
    return removed / content;
}

cp_status cp_ard_check_reaction(const char *name, double rate, double conc,
                                double dt, cp_msg *msg)
{
    if (!name) name = "species";
    double f = cp_ard_reaction_fraction(rate, conc, dt, 1.0);
    if (!(f <= CP_ARD_REACT_FRAC_MAX))
        return cp_fail(msg, CP_ERR_UNSTABLE,
                       "reaction step of %s removes a fraction r dt/(C dx^3) "
                       "= %.6g of a cell's content per step (r = %.6g, C = "
                       "%.6g, dt = %.6g, lattice units), above the limit "
                       "%.3g; lower dt to <= %.6g",
                       name, f, rate, conc, dt, CP_ARD_REACT_FRAC_MAX,
                       conc > 0 && rate != 0
                           ? CP_ARD_REACT_FRAC_MAX * conc / fabs(rate)
                           : 0.0);
    return CP_OK;
}

/* ---- create / destroy ------------------------------------------------- */

cp_status cp_ard_create(cp_ard **out, const cp_ard_params *p, cp_msg *msg)
{
    *out = NULL;
    const int n[3] = {p->nx, p->ny, p->nz};
    const char *ax = "xyz";
    for (int k = 0; k < 3; k++) {
        if (n[k] < 1)
            return cp_fail(msg, CP_ERR_PARAM,
                           "ARD lattice size n%c = %d must be at least 1",
                           ax[k], n[k]);
        if (p->periodic[k] != 0 && p->periodic[k] != 1)
            return cp_fail(msg, CP_ERR_PARAM,
                           "periodic[%c] = %d must be 0 (walls) or 1", ax[k],
                           p->periodic[k]);
    }
    if (p->nspecies < 0 || p->nspecies > CP_ARD_MAX_SPECIES)
        return cp_fail(msg, CP_ERR_PARAM,
                       "number of species M = %d is outside 0..%d",
                       p->nspecies, CP_ARD_MAX_SPECIES);
    double ncd = (double)p->nx * p->ny * p->nz;
    if (ncd > 1e11)
        return cp_fail(msg, CP_ERR_NOMEM,
                       "ARD lattice of %.3g cells is too large (limit 1e11)",
                       ncd);
    const size_t ncells = (size_t)p->nx * p->ny * p->nz;
    for (int j = 0; j < p->nspecies; j++) {
        const cp_ard_species *s = &p->sp[j];
        char buf[32];
        const char *nm = species_name(s, j, buf, sizeof buf);
        CP_TRY(cp_ard_check_diffusion(nm, s->D, p->dt, msg));
        if (!isfinite(s->g_beta))
            return cp_fail(msg, CP_ERR_PARAM,
                           "buoyancy coefficient g beta of %s is not finite",
                           nm);
        if (!s->init && !(s->c0 >= 0 && isfinite(s->c0)))
            return cp_fail(msg, CP_ERR_PARAM,
                           "initial concentration C0 = %.6g of %s must be "
                           "finite and >= 0",
                           s->c0, nm);
        if (s->init)
            for (size_t c = 0; c < ncells; c++)
                if (!(s->init[c] >= 0 && isfinite((double)s->init[c])))
                    return cp_fail(msg, CP_ERR_PARAM,
                                   "initial field of %s has C = %.6g at cell "
                                   "%zu; must be finite and >= 0",
                                   nm, (double)s->init[c], c);
    }
    if (!(p->dt > 0) || !isfinite(p->dt))
        return cp_fail(msg, CP_ERR_PARAM,
                       "chemistry time step dt = %.6g must be finite and > 0",
                       p->dt);

    cp_ard *a = cp_alloc(sizeof *a);
    if (!a) return cp_fail(msg, CP_ERR_NOMEM, "cannot allocate ARD state");
    a->nx = p->nx;
    a->ny = p->ny;
    a->nz = p->nz;
    for (int k = 0; k < 3; k++) a->periodic[k] = p->periodic[k];
    a->ncells = ncells;
    a->nrows = (size_t)p->ny * p->nz;
    a->dt = p->dt;
    a->nspecies = p->nspecies;
    int ok = 1;
    for (int j = 0; j < p->nspecies && ok; j++) {
        const cp_ard_species *s = &p->sp[j];
        a->D[j] = s->D;
        a->g_beta[j] = s->g_beta;
        char buf[32];
        snprintf(a->name[j], sizeof a->name[j], "%s",
                 species_name(s, j, buf, sizeof buf));
        a->c[j] = cp_alloc(ncells * sizeof(cp_real));
        a->c_next[j] = cp_alloc(ncells * sizeof(cp_real));
        ok = a->c[j] && a->c_next[j];
        if (ok && s->use_source) {
            a->src[j] = cp_alloc(ncells * sizeof(cp_real));
            ok = a->src[j] != NULL;
        }
    }
    if (ok && p->nspecies > 0) {
        a->rowsum = cp_alloc((size_t)p->nspecies * a->nrows * sizeof(double));
        ok = a->rowsum != NULL;
    }
    /* y-block height of the sweep and the per-thread face-flux scratch:
     * x faces (nx + 1, padded), north faces (M nx), top faces (M by nx) */
    {
        size_t by = (size_t)CP_ARD_BLOCK_BYTES / ((size_t)a->nx * sizeof(cp_real));
        if (by < 1) by = 1;
        if (by > (size_t)a->ny) by = (size_t)a->ny;
        a->block_rows = by;
        a->reuse_fluxes = 1;
        a->prefetch = ncells * sizeof(cp_real) >= ((size_t)4 << 20);
    }
    if (ok && p->nspecies > 0) {
        int nt = 1;
#ifdef _OPENMP
        nt = omp_get_max_threads();
#endif
        const size_t nx = (size_t)a->nx, M = (size_t)p->nspecies;
        size_t per = (nx + 8) / 8 * 8 + M * nx + M * a->block_rows * nx;
        per = (per + 7) / 8 * 8; /* whole cache lines per thread */
        a->scratch_stride = per;
        a->nscratch = nt;
        a->scratch = cp_alloc((size_t)nt * per * sizeof(cp_real));
        ok = a->scratch != NULL;
    }
    if (!ok) {
        cp_ard_destroy(&a);
        return cp_fail(msg, CP_ERR_NOMEM,
                       "cannot allocate %d species fields of %zu cells", 
                       p->nspecies, ncells);
    }

    /* first touch (and the initial values) with the kernels' row schedule */
#pragma omp parallel
    {
        size_t r0, r1;
        thread_rows(a->nrows, &r0, &r1);
        const size_t c0 = r0 * (size_t)a->nx, c1 = r1 * (size_t)a->nx;
        for (int j = 0; j < a->nspecies; j++) {
            const cp_ard_species *s = &p->sp[j];
            for (size_t c = c0; c < c1; c++)
                a->c[j][c] = s->init ? s->init[c] : (cp_real)s->c0;
            memset(a->c_next[j] + c0, 0, (c1 - c0) * sizeof(cp_real));
            if (a->src[j])
                memset(a->src[j] + c0, 0, (c1 - c0) * sizeof(cp_real));
        }
        int tid = 0;
#ifdef _OPENMP
        tid = omp_get_thread_num();
#endif
        if (a->scratch && tid < a->nscratch)
            memset(a->scratch + (size_t)tid * a->scratch_stride, 0,
                   a->scratch_stride * sizeof(cp_real));
    }
    *out = a;
    return CP_OK;
}

void cp_ard_destroy(cp_ard **ap)
{
    if (!ap || !*ap) return;
    cp_ard *a = *ap;
    for (int j = 0; j < CP_ARD_MAX_SPECIES; j++) {
        cp_free(a->c[j]);
        cp_free(a->c_next[j]);
        cp_free(a->src[j]);
    }
    cp_free(a->rowsum);
    cp_free(a->scratch);
    cp_free(a);
    *ap = NULL;
}

/* ---- FTCS ------------------------------------------------------------- */

/* Flux through the face from cell a to cell b = a + e_k (positive along
 * +k). Both neighbours call this with the same operand order, so they get
 * bitwise the same value (C11 ISO mode: no FMA contraction). */
static inline __attribute__((always_inline)) cp_r
face_flux(const cp_r ca, const cp_r cb, const cp_r ua, const cp_r ub,
          const cp_r D, const int hu)
{
    const cp_r dif = D * (cb - ca);
    if (hu) return (cp_r)0.25 * (ua + ub) * (ca + cb) - dif;
    return -dif;
}

/* Per-row neighbour rows (y +- 1, z +- 1) with face masks: 1 for a fluid
 * face, 0 for a wall face (then the neighbour pointer is the row itself,
 * valid memory whose flux is multiplied by 0). */
typedef struct {
    size_t self, s, n, b, t; /* row start offsets                       */
    cp_r ms, mn, mb, mt;     /* face masks: south, north, bottom, top   */
} row_nb;

/* Row r = y + ny z (y and z passed in: the sweep knows them, and two
 * integer divisions per row cost about a cycle per cell of a 40-cell row). */
static inline row_nb row_neighbours(const cp_ard *a, size_t r, int y, int z)
{
    const int ny = a->ny, nz = a->nz, nx = a->nx;
    row_nb q;
    q.self = r * (size_t)nx;
    int ys = neighbour(y - 1, ny, a->periodic[1]);
    int yn = neighbour(y + 1, ny, a->periodic[1]);
    int zb = neighbour(z - 1, nz, a->periodic[2]);
    int zt = neighbour(z + 1, nz, a->periodic[2]);
    q.ms = ys < 0 ? 0 : 1;
    q.mn = yn < 0 ? 0 : 1;
    q.mb = zb < 0 ? 0 : 1;
    q.mt = zt < 0 ? 0 : 1;
    q.s = ys < 0 ? q.self : (size_t)nx * ((size_t)ys + (size_t)ny * z);
    q.n = yn < 0 ? q.self : (size_t)nx * ((size_t)yn + (size_t)ny * z);
    q.b = zb < 0 ? q.self : (size_t)nx * ((size_t)y + (size_t)ny * zb);
    q.t = zt < 0 ? q.self : (size_t)nx * ((size_t)y + (size_t)ny * zt);
    return q;
}

/* The update of one cell x of a row (w, e: x-neighbour indices in the row;
 * mw, me: their face masks). Pointers are row starts. */
#define CP_ARD_CELL(x, w, e, mw, me)                                           \
    do {                                                                       \
        const cp_r cc = c[x];                                                  \
        cp_r fw, fe, fs, fn, fb, ft;                                           \
        if (hu) {                                                              \
            fw = face_flux(c[w], cc, ux[w], ux[x], D, 1);                      \
            fe = face_flux(cc, c[e], ux[x], ux[e], D, 1);                      \
            fs = face_flux(cs[x], cc, uys[x], uy[x], D, 1);                    \
            fn = face_flux(cc, cn[x], uy[x], uyn[x], D, 1);                    \
            fb = face_flux(cb[x], cc, uzb[x], uz[x], D, 1);                    \
            ft = face_flux(cc, ct[x], uz[x], uzt[x], D, 1);                    \
        } else {                                                               \
            fw = face_flux(c[w], cc, 0, 0, D, 0);                              \
            fe = face_flux(cc, c[e], 0, 0, D, 0);                              \
            fs = face_flux(cs[x], cc, 0, 0, D, 0);                             \
            fn = face_flux(cc, cn[x], 0, 0, D, 0);                             \
            fb = face_flux(cb[x], cc, 0, 0, D, 0);                             \
            ft = face_flux(cc, ct[x], 0, 0, D, 0);                             \
        }                                                                      \
        const cp_r div = (fw * (mw) - fe * (me)) + (fs * q.ms - fn * q.mn) +   \
                         (fb * q.mb - ft * q.mt);                              \
        const cp_r ctr = cc + dt * div;                                        \
        if (hs) {                                                              \
            const cp_r cnew = ctr + dt * src[x];                               \
            /* positivity: remove at most what the cell holds, and record   \
             * the rate actually applied */                                    \
            if (cnew < 0) src[x] = -ctr * inv_dt;                              \
            out[x] = cnew < 0 ? (cp_r)0 : cnew;                                \
        } else {                                                               \
            out[x] = ctr < 0 ? (cp_r)0 : ctr;                                  \
        }                                                                      \
    } while (0)

/* One row of one species. hu: velocities present; hs: source present. */
static inline __attribute__((always_inline)) void
ftcs_row(const cp_ard *a, const row_nb q, const cp_real *restrict C,
         cp_real *restrict OUT, cp_real *restrict SRC,
         const cp_real *restrict UX, const cp_real *restrict UY,
         const cp_real *restrict UZ, const cp_r D, const int hu, const int hs)
{
    const int nx = a->nx;
    const cp_r dt = (cp_r)a->dt, inv_dt = (cp_r)(1.0 / a->dt);
    const cp_real *restrict c = C + q.self;
    const cp_real *restrict cs = C + q.s;
    const cp_real *restrict cn = C + q.n;
    const cp_real *restrict cb = C + q.b;
    const cp_real *restrict ct = C + q.t;
    cp_real *restrict out = OUT + q.self;
    cp_real *restrict src = hs ? SRC + q.self : NULL;
    const cp_real *restrict ux = hu ? UX + q.self : NULL;
    const cp_real *restrict uy = hu ? UY + q.self : NULL;
    const cp_real *restrict uys = hu ? UY + q.s : NULL;
    const cp_real *restrict uyn = hu ? UY + q.n : NULL;
    const cp_real *restrict uz = hu ? UZ + q.self : NULL;
    const cp_real *restrict uzb = hu ? UZ + q.b : NULL;
    const cp_real *restrict uzt = hu ? UZ + q.t : NULL;

    /* x ends: wall (mask 0, neighbour = self) or periodic wrap */
    const int perx = a->periodic[0];
    {
        const int w = perx ? nx - 1 : 0, e = nx > 1 ? 1 : 0;
        const cp_r mw = perx ? 1 : 0, me = nx > 1 ? 1 : (perx ? 1 : 0);
        CP_ARD_CELL(0, w, e, mw, me);
    }
    /* interior: unit stride, no branches but the vectorised selects */
#pragma omp simd
    for (int x = 1; x < nx - 1; x++) CP_ARD_CELL(x, x - 1, x + 1, 1, 1);
    if (nx > 1) {
        const int x = nx - 1;
        const int e = perx ? 0 : x;
        const cp_r me = perx ? 1 : 0;
        CP_ARD_CELL(x, x - 1, e, 1, me);
    }
}


#if CP_ARD_VEXT
/* The FTCS row loop for fields beyond the caches (a->prefetch), in GCC
 * vector extensions (64-byte vectors of CP_ARD_VL cp_real): every load is
 * aligned, the x-neighbour vectors c[x-1], c[x+1], ux[x-1], ux[x+1] are
 * built from aligned loads by one two-source shuffle each (vpermt2pd on
 * AVX-512: seen in the disassembly), so the x faces need neither the
 * pre-pass nor unaligned loads, and the six streams that come from memory
 * are prefetched 1 KB ahead. Why: this loop is starved by memory, not by
 * arithmetic (header); unaligned loads of lines still in flight and the
 * short hardware-prefetch reach of a compute-dense loop are what the
 * measurements point at; neither change alone helped, the two together
 * gave 1.3-1.5x on the 256x128x128 box and 0.65x on the cached paper box,
 * hence only for large fields (perf/RESULTS.md, issue 4). The arithmetic
 * is that of ftcs_row_reuse operation by operation (no FMA contraction in
 * this file), so the bits are the same; test_ard_unit compares it with the
 * two-sided sweep (a->prefetch forced on). */
#define CP_ARD_VL (64 / (int)sizeof(cp_real))
typedef cp_real vr __attribute__((vector_size(64)));
#ifdef CP_REAL_FLOAT
typedef int vi __attribute__((vector_size(64)));
#define CP_ARD_SHL {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}
#define CP_ARD_SHR {15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30}
#else
typedef long long vi __attribute__((vector_size(64)));
#define CP_ARD_SHL {1, 2, 3, 4, 5, 6, 7, 8}
#define CP_ARD_SHR {7, 8, 9, 10, 11, 12, 13, 14}
#endif

static inline int aligned64(const void *p) { return ((size_t)p & 63) == 0; }

/* Whole aligned vectors, and a row before and after (read as the x-1 / x+1
 * neighbours of the end lanes, whose results are then replaced). */
static inline int vrow_ok(const cp_ard *a, const row_nb q, const cp_real *c,
                          const cp_real *out, const cp_real *src,
                          const cp_real *ux, const cp_real *uy,
                          const cp_real *uyn, const cp_real *uz,
                          const cp_real *uzt)
{
    return a->nx % CP_ARD_VL == 0 && q.self > 0 &&
           q.self + (size_t)a->nx < a->ncells && aligned64(c) &&
           aligned64(out) && (!src || aligned64(src)) && aligned64(ux) &&
           aligned64(uy) && aligned64(uyn) && aligned64(uz) && aligned64(uzt);
}

static inline __attribute__((always_inline)) vr
vflux(const vr ca, const vr cb, const vr ua, const vr ub, const cp_r D)
{
    const vr dif = D * (cb - ca);
    return (cp_r)0.25 * (ua + ub) * (ca + cb) - dif;
}

static inline __attribute__((always_inline)) void
ftcs_row_vext(const cp_ard *a, const row_nb q, const cp_real *restrict c,
              const cp_real *restrict cn, const cp_real *restrict ct,
              cp_real *restrict out, cp_real *restrict src,
              const cp_real *restrict ux, const cp_real *restrict uy,
              const cp_real *restrict uyn, const cp_real *restrict uz,
              const cp_real *restrict uzt, const cp_r D, const int hs,
              cp_real *restrict fnb, cp_real *restrict ftb)
{
    const int nx = a->nx, l = nx - 1, VL = CP_ARD_VL;
    const int PF = 1024 / (int)sizeof(cp_real);
    const cp_r dt = (cp_r)a->dt, inv_dt = (cp_r)(1.0 / a->dt);
    const cp_r ms = q.ms, mn = q.mn, mb = q.mb, mt = q.mt;
    const vi shl = CP_ARD_SHL, shr = CP_ARD_SHR;
    /* the one periodic x face (wall: 0), for lanes x = 0 and x = nx - 1 */
    cp_r fx0 = 0;
    if (a->periodic[0]) fx0 = face_flux(c[l], c[0], ux[l], ux[0], D, 1);
    vr cp = *(const vr *)(c - VL), cc = *(const vr *)c;
    vr up = *(const vr *)(ux - VL), uc = *(const vr *)ux;
    for (int x = 0; x < nx; x += VL) {
        /* the streams that come from memory, 1 KB ahead (a prefetch
         * past the end of an array is harmless: it never faults) */
        __builtin_prefetch(ct + x + PF, 0, 3);
        __builtin_prefetch(uzt + x + PF, 0, 3);
        __builtin_prefetch(ux + x + PF, 0, 3);
        __builtin_prefetch(uyn + x + PF, 0, 3);
        if (hs) __builtin_prefetch(src + x + PF, 1, 3);
        __builtin_prefetch(out + x + PF, 1, 3);
        const vr cnx = *(const vr *)(c + x + VL), unx = *(const vr *)(ux + x + VL);
        const vr cw = __builtin_shuffle(cp, cc, shr), ce = __builtin_shuffle(cc, cnx, shl);
        const vr uw = __builtin_shuffle(up, uc, shr), ue = __builtin_shuffle(uc, unx, shl);
        vr fw = vflux(cw, cc, uw, uc, D), fe = vflux(cc, ce, uc, ue, D);
        if (x == 0) fw[0] = fx0;
        if (x + VL == nx) fe[VL - 1] = fx0;
        const vr fn = vflux(cc, *(const vr *)(cn + x), *(const vr *)(uy + x),
                            *(const vr *)(uyn + x), D);
        const vr ft = vflux(cc, *(const vr *)(ct + x), *(const vr *)(uz + x),
                            *(const vr *)(uzt + x), D);
        vr fs, fb; /* scratch rows need not be aligned */
        memcpy(&fs, fnb + x, sizeof fs);
        memcpy(&fb, ftb + x, sizeof fb);
        const vr div = (fw - fe) + (fs * ms - fn * mn) + (fb * mb - ft * mt);
        memcpy(fnb + x, &fn, sizeof fn);
        memcpy(ftb + x, &ft, sizeof ft);
        const vr ctr = cc + dt * div;
        vr cnew = ctr;
        if (hs) cnew = ctr + dt * *(const vr *)(src + x);
        const vi neg = cnew < 0;
        /* cnew < 0 ? 0 : cnew, bit for bit (+0 is all zero bits) */
        *(vr *)(out + x) = (vr)((vi)cnew & ~neg);
        if (hs) {
            int any = 0;
            for (int k = 0; k < VL; k++) any |= neg[k] != 0;
            if (any)
                for (int k = 0; k < VL; k++)
                    if (neg[k]) src[x + k] = -ctr[k] * inv_dt; /* positivity limit */
        }
        cp = cc; cc = cnx; up = uc; uc = unx;
    }
}
#endif

/* The same row update with every face flux computed once. fxb (nx + 1):
 * x-face fluxes of this row, face k between cells k-1 and k (0 at walls).
 * fnb (nx): on entry the south-face fluxes if have_s (the north fluxes the
 * previous row of the same plane left there), on exit this row's north
 * fluxes. ftb (nx): the same for bottom/top with the row below in z. The
 * fluxes are the same face_flux() of the same operands as in ftcs_row, and
 * the masks are applied at the same place, so the result is bitwise that of
 * ftcs_row (test_ard_unit checks it); what changes is 3 flux evaluations
 * and 6 neighbour loads per cell instead of 6 and 12. */
static inline __attribute__((always_inline)) void
ftcs_row_reuse(const cp_ard *a, const row_nb q, const cp_real *restrict C,
               cp_real *restrict OUT, cp_real *restrict SRC,
               const cp_real *restrict UX, const cp_real *restrict UY,
               const cp_real *restrict UZ, const cp_r D, const int hu,
               const int hs, cp_real *restrict fxb, cp_real *restrict fnb,
               cp_real *restrict ftb, const int have_s, const int have_b)
{
    const int nx = a->nx;
    const cp_r dt = (cp_r)a->dt, inv_dt = (cp_r)(1.0 / a->dt);
    const cp_real *restrict c = C + q.self;
    const cp_real *restrict cs = C + q.s;
    const cp_real *restrict cn = C + q.n;
    const cp_real *restrict cb = C + q.b;
    const cp_real *restrict ct = C + q.t;
    cp_real *restrict out = OUT + q.self;
    cp_real *restrict src = hs ? SRC + q.self : NULL;
    const cp_real *restrict ux = hu ? UX + q.self : NULL;
    const cp_real *restrict uy = hu ? UY + q.self : NULL;
    const cp_real *restrict uys = hu ? UY + q.s : NULL;
    const cp_real *restrict uyn = hu ? UY + q.n : NULL;
    const cp_real *restrict uz = hu ? UZ + q.self : NULL;
    const cp_real *restrict uzb = hu ? UZ + q.b : NULL;
    const cp_real *restrict uzt = hu ? UZ + q.t : NULL;
    const cp_r ms = q.ms, mn = q.mn, mb = q.mb, mt = q.mt;

    if (!have_s) {
#pragma omp simd
        for (int x = 0; x < nx; x++)
            fnb[x] = hu ? face_flux(cs[x], c[x], uys[x], uy[x], D, 1)
                        : face_flux(cs[x], c[x], 0, 0, D, 0);
    }
    if (!have_b) {
#pragma omp simd
        for (int x = 0; x < nx; x++)
            ftb[x] = hu ? face_flux(cb[x], c[x], uzb[x], uz[x], D, 1)
                        : face_flux(cb[x], c[x], 0, 0, D, 0);
    }
#if CP_ARD_VEXT
    if (hu && a->prefetch && vrow_ok(a, q, c, out, src, ux, uy, uyn, uz, uzt)) {
        ftcs_row_vext(a, q, c, cn, ct, out, src, ux, uy, uyn, uz, uzt, D, hs,
                      fnb, ftb);
        return;
    }
#endif
    /* x faces; the end faces are walls (0) or the one periodic face */
#pragma omp simd
    for (int k = 1; k < nx; k++)
        fxb[k] = hu ? face_flux(c[k - 1], c[k], ux[k - 1], ux[k], D, 1)
                    : face_flux(c[k - 1], c[k], 0, 0, D, 0);
    if (a->periodic[0]) {
        const int l = nx - 1;
        fxb[0] = fxb[nx] = hu ? face_flux(c[l], c[0], ux[l], ux[0], D, 1)
                              : face_flux(c[l], c[0], 0, 0, D, 0);
    } else {
        fxb[0] = fxb[nx] = 0;
    }
#pragma omp simd
    for (int x = 0; x < nx; x++) {
        const cp_r cc = c[x];
        const cp_r fn = hu ? face_flux(cc, cn[x], uy[x], uyn[x], D, 1)
                           : face_flux(cc, cn[x], 0, 0, D, 0);
        const cp_r ft = hu ? face_flux(cc, ct[x], uz[x], uzt[x], D, 1)
                           : face_flux(cc, ct[x], 0, 0, D, 0);
        const cp_r div = (fxb[x] - fxb[x + 1]) + (fnb[x] * ms - fn * mn) +
                         (ftb[x] * mb - ft * mt);
        fnb[x] = fn;
        ftb[x] = ft;
        const cp_r ctr = cc + dt * div;
        if (hs) {
            const cp_r cnew = ctr + dt * src[x];
            if (cnew < 0) src[x] = -ctr * inv_dt; /* positivity limit */
            out[x] = cnew < 0 ? (cp_r)0 : cnew;
        } else {
            out[x] = ctr < 0 ? (cp_r)0 : ctr;
        }
    }
}

/* Instances: the flags are compile-time constants in each. */
#define CP_ARD_ROW_INSTANCE(HU, HS)                                            \
    static void ftcs_row_##HU##HS(const cp_ard *a, const row_nb q,             \
                                  const cp_real *C, cp_real *OUT,              \
                                  cp_real *SRC, const cp_real *UX,             \
                                  const cp_real *UY, const cp_real *UZ,        \
                                  cp_r D)                                      \
    {                                                                          \
        ftcs_row(a, q, C, OUT, SRC, UX, UY, UZ, D, HU, HS);                    \
    }                                                                          \
    static void ftcs_rowr_##HU##HS(                                            \
        const cp_ard *a, const row_nb q, const cp_real *C, cp_real *OUT,      \
        cp_real *SRC, const cp_real *UX, const cp_real *UY, const cp_real *UZ, \
        cp_r D, cp_real *fxb, cp_real *fnb, cp_real *ftb, int hs_, int hb_)    \
    {                                                                          \
        ftcs_row_reuse(a, q, C, OUT, SRC, UX, UY, UZ, D, HU, HS, fxb, fnb,     \
                       ftb, hs_, hb_);                                         \
    }
CP_ARD_ROW_INSTANCE(0, 0)
CP_ARD_ROW_INSTANCE(0, 1)
CP_ARD_ROW_INSTANCE(1, 0)
CP_ARD_ROW_INSTANCE(1, 1)

void cp_ard_step(cp_ard *a, const cp_real *ux, const cp_real *uy,
                 const cp_real *uz)
{
    if (a->nspecies == 0) return;
    CP_ASSERT((ux && uy && uz) || (!ux && !uy && !uz));
    const int hu = ux != NULL;
    size_t r0, r1;
    thread_rows(a->nrows, &r0, &r1);
    /* Spatial blocking in y: the stencil reads planes z-1, z, z+1 of C and
     * uz; for a 256 x 128 plane that is 1.5 MB, more than L2, and without
     * blocking the neighbour planes came from memory again (a stencil
     * micro-benchmark: 15 GB/s against 40 for the same streams without
     * plane neighbours). Walking z inside a block of `by` rows keeps the
     * three block-planes of every array (~CP_ARD_BLOCK_BYTES each) in L2.
     * A thread updates the same cells (its rows [r0, r1)), only the order
     * changes, so results are bitwise unchanged. */
    const size_t ny = (size_t)a->ny, nx = (size_t)a->nx, by = a->block_rows;
    /* this thread's face-flux scratch, if it has one */
    int tid = 0;
#ifdef _OPENMP
    tid = omp_get_thread_num();
#endif
    cp_real *fxb = NULL, *fnb0 = NULL, *ftb0 = NULL;
    if (a->reuse_fluxes && a->scratch && tid < a->nscratch) {
        fxb = a->scratch + (size_t)tid * a->scratch_stride;
        fnb0 = fxb + (nx + 8) / 8 * 8;                 /* M * nx        */
        ftb0 = fnb0 + (size_t)a->nspecies * nx;        /* M * by * nx   */
    }
    const size_t z0 = r0 / ny, z1 = r1 > r0 ? (r1 - 1) / ny : z0;
    for (size_t yb = 0; yb < ny && r1 > r0; yb += by) {
        const size_t ye = yb + by < ny ? yb + by : ny;
        for (size_t z = z0; z <= z1; z++) {
            size_t ra = z * ny + yb, re = z * ny + ye;
            if (ra < r0) ra = r0;
            if (re > r1) re = r1;
            for (size_t r = ra; r < re; r++) {
                const size_t yr = r - z * ny; /* this row's y */
                const row_nb q = row_neighbours(a, r, (int)yr, (int)z);
                /* south fluxes are in the buffer when the row before (same
                 * plane, same block) was just done; bottom fluxes when the
                 * row one plane down was done by this thread in this block */
                const int have_s = r > ra, have_b = r >= r0 + ny;
                const size_t yo = yr - yb;
                /* species inner: the velocity rows stay in L1 for the next */
                for (int j = 0; j < a->nspecies; j++) {
                    const cp_r D = (cp_r)a->D[j];
                    cp_real *s = a->src[j];
                    cp_real *cj = a->c[j], *oj = a->c_next[j];
                    if (fxb) {
                        cp_real *fnb = fnb0 + (size_t)j * nx;
                        cp_real *ftb = ftb0 + ((size_t)j * by + yo) * nx;
                        if (hu) {
                            if (s) ftcs_rowr_11(a, q, cj, oj, s, ux, uy, uz, D, fxb, fnb, ftb, have_s, have_b);
                            else   ftcs_rowr_10(a, q, cj, oj, s, ux, uy, uz, D, fxb, fnb, ftb, have_s, have_b);
                        } else {
                            if (s) ftcs_rowr_01(a, q, cj, oj, s, ux, uy, uz, D, fxb, fnb, ftb, have_s, have_b);
                            else   ftcs_rowr_00(a, q, cj, oj, s, ux, uy, uz, D, fxb, fnb, ftb, have_s, have_b);
                        }
                    } else if (hu) {
                        if (s) ftcs_row_11(a, q, cj, oj, s, ux, uy, uz, D);
                        else   ftcs_row_10(a, q, cj, oj, s, ux, uy, uz, D);
                    } else {
                        if (s) ftcs_row_01(a, q, cj, oj, s, ux, uy, uz, D);
                        else   ftcs_row_00(a, q, cj, oj, s, ux, uy, uz, D);
                    }
                }
            }
        }
    }
    /* every thread has finished reading c before anyone swaps */
#pragma omp barrier
#pragma omp single
    {
        for (int j = 0; j < a->nspecies; j++) {
            cp_real *t = a->c[j];
            a->c[j] = a->c_next[j];
            a->c_next[j] = t;
        }
        a->step++;
    }
}

void cp_ard_claim_next(const cp_ard *a)
{
    size_t r0, r1;
    thread_rows(a->nrows, &r0, &r1);
    cp_prefetch_row_ends((const cp_real *const *)a->c_next, a->nspecies, r0, r1,
                         (size_t)a->ny, (size_t)a->nx);
}

void cp_ard_run(cp_ard *a, const cp_real *ux, const cp_real *uy,
                const cp_real *uz, long nsteps)
{
#pragma omp parallel
    {
        for (long s = 0; s < nsteps; s++) cp_ard_step(a, ux, uy, uz);
    }
}

/* ---- sums and buoyancy ------------------------------------------------- */

/* Sum of n values in a fixed order: 8 interleaved partial sums (so the
 * compiler can keep them in one vector register), then the partials and
 * the tail in order. The same for any thread count. */
static double row_sum(const cp_real *restrict p, int n)
{
    double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int x = 0;
    for (; x + 8 <= n; x += 8)
        for (int k = 0; k < 8; k++) s[k] += (double)p[x + k];
    double t = ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
    for (; x < n; x++) t += (double)p[x];
    return t;
}

double cp_ard_total(const cp_ard *a, int j)
{
    if (j < 0 || j >= a->nspecies) return 0;
    double t = 0;
    for (size_t r = 0; r < a->nrows; r++)
        t += row_sum(a->c[j] + r * (size_t)a->nx, a->nx);
    return t;
}

double cp_ard_source_total(const cp_ard *a, int j)
{
    if (j < 0 || j >= a->nspecies || !a->src[j]) return 0;
    double t = 0;
    for (size_t r = 0; r < a->nrows; r++)
        t += row_sum(a->src[j] + r * (size_t)a->nx, a->nx);
    return a->dt * t;
}

/* The buoyancy pass of cp_ard_add_buoyancy (body == NULL: fz += F_b) and of
 * cp_ard_set_force (fx = b0, fy = b1, fz = b2 + F_b: one pass instead of a
 * memset of three arrays and a second pass over fz). */
static void buoyancy_pass(cp_ard *a, const double *body, cp_real *fx, cp_real *fy, cp_real *fz,
                          int clear_sources)
{
    const int M = a->nspecies;
    const int nx = a->nx;
    const size_t nrows = a->nrows;
    size_t r0, r1;
    thread_rows(nrows, &r0, &r1);
    for (size_t r = r0; r < r1; r++)
        for (int j = 0; j < M; j++)
            a->rowsum[(size_t)j * nrows + r] = row_sum(a->c[j] + r * nx, nx);
#pragma omp barrier
    /* after the barrier: a thread still summing the last step's sources
     * (the coupled step's bead single, which ends without a barrier) has
     * finished before any thread clears them */
    if (clear_sources)
        for (int j = 0; j < M; j++)
            if (a->src[j]) memset(a->src[j] + r0 * nx, 0, (r1 - r0) * nx * sizeof(cp_real));
    /* every thread sums all rows in the same order: the same mean for any
     * team size, and equal to cp_ard_total()/ncells bitwise */
    double mean[CP_ARD_MAX_SPECIES];
    for (int j = 0; j < M; j++) {
        double t = 0;
        for (size_t r = 0; r < nrows; r++) t += a->rowsum[(size_t)j * nrows + r];
        mean[j] = t / (double)a->ncells;
    }
    for (size_t r = r0; r < r1; r++) {
        cp_real *restrict f = fz + r * nx;
        if (body && !fx) { /* fx, fy kept (the caller resets them) */
            const cp_real b2 = (cp_real)body[2];
#pragma omp simd
            for (int x = 0; x < nx; x++) f[x] = b2;
        } else if (body) {
            cp_real *restrict gx = fx + r * nx, *restrict gy = fy + r * nx;
            const cp_real b0 = (cp_real)body[0], b1 = (cp_real)body[1], b2 = (cp_real)body[2];
#pragma omp simd
            for (int x = 0; x < nx; x++) {
                gx[x] = b0;
                gy[x] = b1;
                f[x] = b2;
            }
        }
        for (int j = 0; j < M; j++) {
            const cp_real *restrict cj = a->c[j] + r * nx;
            const cp_r gb = (cp_r)a->g_beta[j], m = (cp_r)mean[j];
#pragma omp simd
            for (int x = 0; x < nx; x++) f[x] -= gb * (cj[x] - m);
        }
    }
    /* publish the means; the implied barrier also ends the call */
#pragma omp single
    for (int j = 0; j < M; j++) a->mean[j] = mean[j];
}

void cp_ard_add_buoyancy(cp_ard *a, cp_real *fz)
{
    if (a->nspecies == 0) return;
    buoyancy_pass(a, NULL, NULL, NULL, fz, 0);
}

void cp_ard_set_force(cp_ard *a, const double body[3], cp_real *fx, cp_real *fy, cp_real *fz,
                      int clear_sources)
{
    buoyancy_pass(a, body, fx, fy, fz, clear_sources);
}

/* ---- helpers ----------------------------------------------------------- */

void cp_ard_fill_gaussian(cp_real *restrict c, int nx, int ny, int nz,
                          const int periodic[3], const double r0[3],
                          double sigma, double peak, double base)
{
    const int n[3] = {nx, ny, nz};
    int img[3];
    /* images i = -img..img: an omitted image is at least img n - n/2 >= 9
     * sigma away, exp(-81/2) = 3e-18 relative */
    for (int k = 0; k < 3; k++)
        img[k] = periodic[k] ? (int)ceil(9.0 * sigma / n[k]) + 1 : 0;
    const double inv2s2 = 1.0 / (2.0 * sigma * sigma);
    for (int z = 0; z < nz; z++)
        for (int y = 0; y < ny; y++)
            for (int x = 0; x < nx; x++) {
                const double p[3] = {x + 0.5, y + 0.5, z + 0.5};
                double g[3];
                for (int k = 0; k < 3; k++) {
                    g[k] = 0;
                    for (int i = -img[k]; i <= img[k]; i++) {
                        double d = p[k] - r0[k] + (double)i * n[k];
                        g[k] += exp(-d * d * inv2s2);
                    }
                }
                c[x + (size_t)nx * (y + (size_t)ny * z)] =
                    (cp_real)(base + peak * g[0] * g[1] * g[2]);
            }
}

double cp_ard_bytes_per_update(const cp_ard *a, int with_velocity)
{
    if (a->nspecies == 0) return 0;
    double b = 0;
    for (int j = 0; j < a->nspecies; j++)
        b += (a->src[j] ? 3.0 : 2.0) * sizeof(cp_real);
    if (with_velocity) b += 3.0 * sizeof(cp_real);
    return b / a->nspecies;
}
