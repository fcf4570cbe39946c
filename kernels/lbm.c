/* lbm.c — storage, AA even/odd fused stream-collide, moments, walls.
 * The contract of every function is in lbm.h. */
#include "lbm.h"
#include "lbm_collide.h"

#include <math.h>
#include <stdint.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif
/* How far ahead the vector sweeps prefetch (see CP_PF_AHEAD below); the
 * population allocation has this much tail, so that a prefetch from the
 * top rows of the last direction array still points into it. */
#define CP_PF_BYTES 512

#if defined(__AVX512F__)
#include <immintrin.h>
#define CP_VEC_SWEEPS 1 /* the vector sweeps need masked loads and stores */
#else
#define CP_VEC_SWEEPS 0
#endif

void cp_lbm_params_default(cp_lbm_params *p)
{
    memset(p, 0, sizeof *p);
    p->nx = p->ny = p->nz = 1;
    p->periodic[0] = p->periodic[1] = p->periodic[2] = 1;
    p->tau = 1.0;
    p->collision = CP_COLLIDE_BGK;
    p->magic = 3.0 / 16.0;
}

/* Elements between direction arrays: whole pages plus 128 bytes, so the 19
 * arrays start at distinct offsets modulo 4 KiB (no cache-set aliasing when
 * ncells is a power of two). */
static size_t direction_stride(size_t ncells)
{
    size_t bytes = ncells * sizeof(cp_real);
    bytes = (bytes + 4095) / 4096 * 4096 + 128;
    return bytes / sizeof(cp_real);
}

size_t cp_lbm_bytes(const cp_lbm_params *p)
{
    if (p->nx < 1 || p->ny < 1 || p->nz < 1) return 0;
    double n = (double)p->nx * p->ny * p->nz;
    double b = (double)CP_Q * (n * sizeof(cp_real) + 4096 + 128) + CP_PF_BYTES +
               7.0 * (n * sizeof(cp_real) + CP_ALIGN);
    return b > (double)SIZE_MAX ? SIZE_MAX : (size_t)b;
}

/* Rows (y, z) of this thread (cp_team_rows): sweeps, moments, first touch. */
static void thread_rows(const cp_lbm *l, size_t *r0, size_t *r1)
{
    cp_team_rows((size_t)l->ny * l->nz, r0, r1);
}

cp_status cp_lbm_create(cp_lbm **out, const cp_lbm_params *p, cp_msg *msg)
{
    *out = NULL;
    const int n[3] = {p->nx, p->ny, p->nz};
    const char *ax = "xyz";
    for (int a = 0; a < 3; a++) {
        if (n[a] < 1)
            return cp_fail(msg, CP_ERR_PARAM,
                           "lattice size n%c = %d must be at least 1", ax[a],
                           n[a]);
        if (p->periodic[a] != 0 && p->periodic[a] != 1)
            return cp_fail(msg, CP_ERR_PARAM,
                           "periodic[%c] = %d must be 0 (walls) or 1", ax[a],
                           p->periodic[a]);
    }
    if (!(p->tau > CP_LBM_TAU_MIN) || !isfinite(p->tau))
        return cp_fail(msg, CP_ERR_PARAM,
                       "tau = %.6g is below the stability margin %.4g; raise "
                       "the viscosity or lower the time step",
                       p->tau, CP_LBM_TAU_MIN);
    if (p->collision != CP_COLLIDE_BGK && p->collision != CP_COLLIDE_TRT)
        return cp_fail(msg, CP_ERR_PARAM, "unknown collision model %d",
                       (int)p->collision);
    double magic = p->magic > 0 ? p->magic : 3.0 / 16.0;
    if (p->collision == CP_COLLIDE_TRT && !(magic > 1e-6 && magic < 1e3))
        return cp_fail(msg, CP_ERR_PARAM,
                       "TRT magic parameter %.6g is outside (1e-6, 1e3)",
                       magic);
    for (int a = 0; a < 3; a++)
        if (!isfinite(p->body_force[a]))
            return cp_fail(msg, CP_ERR_PARAM, "body force %c is not finite",
                           ax[a]);
    double ncd = (double)p->nx * p->ny * p->nz;
    if (ncd > 1e11)
        return cp_fail(msg, CP_ERR_NOMEM,
                       "lattice of %.3g cells is too large (limit 1e11)", ncd);

    cp_lbm *l = cp_alloc(sizeof *l);
    if (!l) return cp_fail(msg, CP_ERR_NOMEM, "cannot allocate lattice");
    l->nx = p->nx;
    l->ny = p->ny;
    l->nz = p->nz;
    for (int a = 0; a < 3; a++) {
        l->periodic[a] = p->periodic[a];
        l->body_force[a] = p->body_force[a];
    }
    l->ncells = (size_t)p->nx * p->ny * p->nz;
    l->stride = direction_stride(l->ncells);
    l->collision = p->collision;
    l->tau = p->tau;
    l->magic = magic;
    l->omega_plus = 1.0 / p->tau;
    l->omega_minus = p->collision == CP_COLLIDE_TRT
                         ? 1.0 / (0.5 + magic / (p->tau - 0.5))
                         : l->omega_plus;
    l->vec_sweeps = CP_VEC_SWEEPS;

    size_t fbytes = (size_t)CP_Q * l->stride * sizeof(cp_real) + CP_PF_BYTES;
    l->fbuf = cp_alloc(fbytes);
    cp_real **fields[7] = {&l->rho, &l->ux, &l->uy, &l->uz,
                           &l->fx,  &l->fy, &l->fz};
    int ok = l->fbuf != NULL;
    for (int k = 0; k < 7 && ok; k++) {
        *fields[k] = cp_alloc(l->ncells * sizeof(cp_real));
        ok = *fields[k] != NULL;
    }
    if (!ok) {
        size_t need = cp_lbm_bytes(p);
        cp_lbm_destroy(&l);
        return cp_fail(msg, CP_ERR_NOMEM,
                       "cannot allocate %zu bytes for a %dx%dx%d lattice", need,
                       p->nx, p->ny, p->nz);
    }
    for (int i = 0; i < CP_Q; i++) l->f[i] = l->fbuf + (size_t)i * l->stride;

    /* cp_alloc zeroed the memory from this thread; touch it again with the
     * sweeps' schedule so that, where the OS migrates or first-touches pages
     * lazily, they belong to the thread that sweeps them. */
#pragma omp parallel
    {
        size_t r0, r1;
        thread_rows(l, &r0, &r1);
        size_t c0 = r0 * l->nx, c1 = r1 * l->nx;
        for (int i = 0; i < CP_Q; i++)
            memset(l->f[i] + c0, 0, (c1 - c0) * sizeof(cp_real));
        for (int k = 0; k < 7; k++)
            memset(*fields[k] + c0, 0, (c1 - c0) * sizeof(cp_real));
    }
    cp_lbm_init_equilibrium(l, NULL, NULL, NULL, NULL);
    *out = l;
    return CP_OK;
}

void cp_lbm_destroy(cp_lbm **lp)
{
    if (!lp || !*lp) return;
    cp_lbm *l = *lp;
    cp_free(l->fbuf);
    cp_free(l->rho);
    cp_free(l->ux);
    cp_free(l->uy);
    cp_free(l->uz);
    cp_free(l->fx);
    cp_free(l->fy);
    cp_free(l->fz);
    cp_free(l);
    *lp = NULL;
}

void cp_lbm_init_equilibrium(cp_lbm *l, const cp_real *rho, const cp_real *ux,
                             const cp_real *uy, const cp_real *uz)
{
#pragma omp parallel
    {
        size_t r0, r1;
        thread_rows(l, &r0, &r1);
        for (size_t c = r0 * l->nx; c < r1 * l->nx; c++) {
            double r = rho ? rho[c] : 1.0;
            double u[3] = {ux ? ux[c] : 0.0, uy ? uy[c] : 0.0,
                           uz ? uz[c] : 0.0};
            double usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
            for (int i = 0; i < CP_Q; i++) {
                double cu = cp_d3q19_cx[i] * u[0] + cp_d3q19_cy[i] * u[1] +
                            cp_d3q19_cz[i] * u[2];
                double w = cp_d3q19_w[i];
                l->f[i][c] = (cp_real)(w * (r - 1.0) +
                                       w * r * (3 * cu + 4.5 * cu * cu - 1.5 * usq));
            }
            l->rho[c] = (cp_real)r;
            l->ux[c] = (cp_real)u[0];
            l->uy[c] = (cp_real)u[1];
            l->uz[c] = (cp_real)u[2];
        }
    }
    l->step = 0;
}

/* ---- addressing ------------------------------------------------------- */

/* Wrap coordinate v on an axis of n cells; returns -1 if it crosses a wall. */
static inline int wrap(int v, int n, int periodic)
{
    if (v >= 0 && v < n) return v;
    if (!periodic) return -1;
    return v < 0 ? v + n : v - n;
}

/* Index into fbuf from which the odd step at (x,y,z) reads direction i:
 * f[opp i][x - c_i], or f[i][x] by half-way bounce-back at a wall. */
static inline size_t odd_read_index(const cp_lbm *l, int x, int y, int z,
                                    int i)
{
    int sx = wrap(x - cp_d3q19_cx[i], l->nx, l->periodic[0]);
    int sy = wrap(y - cp_d3q19_cy[i], l->ny, l->periodic[1]);
    int sz = wrap(z - cp_d3q19_cz[i], l->nz, l->periodic[2]);
    size_t self = (size_t)x + (size_t)l->nx * ((size_t)y + (size_t)l->ny * z);
    if (sx < 0 || sy < 0 || sz < 0) return (size_t)i * l->stride + self;
    size_t src = (size_t)sx + (size_t)l->nx * ((size_t)sy + (size_t)l->ny * sz);
    return (size_t)cp_d3q19_opp[i] * l->stride + src;
}

/* ---- sweeps ----------------------------------------------------------- */

/* Force of cell c: the field when in use, else the constant body force. */
#define CP_LOAD_FORCE(c)                                                       \
    const cp_r Fx = ff ? fxa[c] : bfx;                                         \
    const cp_r Fy = ff ? fya[c] : bfy;                                         \
    const cp_r Fz = ff ? fza[c] : bfz;

#define CP_STORE_MOM(c)                                                        \
    if (sm) {                                                                  \
        rhoa[c] = rho;                                                         \
        uxa[c] = vx;                                                           \
        uya[c] = vy;                                                           \
        uza[c] = vz;                                                           \
    }

/* Row buffer (odd step): cells are collided in chunks of CP_LBM_CHUNK
 * consecutive x, gathered into a small SoA buffer with a compile-time stride. The collision
 * loop then addresses one base pointer with constant offsets (19 separate
 * runtime offsets would not fit the registers, and their spills cost more
 * than the two extra L1 copies), and the odd step's irregular addressing
 * (walls, periodic wrap, row ends) lives in the simple copy loops. 19 x 64
 * values = 9.7 KB in double: the buffer stays in L1. */
#define CP_LBM_CHUNK 64

/* Collide n <= CP_LBM_CHUNK cells held in buf[i*CHUNK + k]; c0 is the cell
 * index of k = 0 (for the force field and the moments). */
static inline __attribute__((always_inline)) void
collide_chunk(const cp_lbm *l, cp_real *restrict buf, size_t c0, int n,
              const int ff, const int sm)
{
    const cp_r wp = (cp_r)l->omega_plus, wm = (cp_r)l->omega_minus;
    const cp_r bfx = (cp_r)l->body_force[0], bfy = (cp_r)l->body_force[1],
               bfz = (cp_r)l->body_force[2];
    const cp_real *restrict fxa = l->fx + c0, *restrict fya = l->fy + c0,
                            *restrict fza = l->fz + c0;
    cp_real *restrict rhoa = l->rho + c0, *restrict uxa = l->ux + c0,
                      *restrict uya = l->uy + c0, *restrict uza = l->uz + c0;
#pragma GCC ivdep
    for (int k = 0; k < n; k++) {
        cp_r g[CP_Q];
#define CP_X_LD(i, o, cx, cy, cz, w) g[i] = buf[(i) * CP_LBM_CHUNK + k];
        CP_D3Q19_LIST(CP_X_LD)
#undef CP_X_LD
        CP_LOAD_FORCE(k)
        cp_r rho, vx, vy, vz;
        cp_collide_cell(g, wp, wm, Fx, Fy, Fz, &rho, &vx, &vy, &vz);
#define CP_X_ST(i, o, cx, cy, cz, w) buf[(i) * CP_LBM_CHUNK + k] = g[i];
        CP_D3Q19_LIST(CP_X_ST)
#undef CP_X_ST
        CP_STORE_MOM(k)
    }
}

/* Even step over cells [c0, c1): purely local, read f[i][c], write
 * f[opp i][c]; co = 0 leaves out the collision (stream-only benchmark).
 * Direct, without the row buffer: its 38 streams are contiguous over the
 * whole range, and the buffer's extra copies cost more than the register
 * spills of 38 offsets (measured: 132 vs 108 MFLUP/s, 1 thread, paper box,
 * perf/RESULTS.md). */
static inline __attribute__((always_inline)) void
sweep_even_range(cp_lbm *l, size_t c0, size_t c1, const int ff, const int sm,
                 const int co)
{
    cp_real *restrict fb = l->fbuf;
    const size_t S = l->stride;
    const cp_r wp = (cp_r)l->omega_plus, wm = (cp_r)l->omega_minus;
    const cp_r bfx = (cp_r)l->body_force[0], bfy = (cp_r)l->body_force[1],
               bfz = (cp_r)l->body_force[2];
    const cp_real *restrict fxa = l->fx, *restrict fya = l->fy, *restrict fza = l->fz;
    cp_real *restrict rhoa = l->rho, *restrict uxa = l->ux, *restrict uya = l->uy,
                      *restrict uza = l->uz;
#pragma GCC ivdep
    for (size_t c = c0; c < c1; c++) {
        cp_r g[CP_Q];
#define CP_X_LD(i, o, cx, cy, cz, w) g[i] = fb[(size_t)(i) * S + c];
        CP_D3Q19_LIST(CP_X_LD)
#undef CP_X_LD
        CP_LOAD_FORCE(c)
        cp_r rho, vx, vy, vz;
        if (co) cp_collide_cell(g, wp, wm, Fx, Fy, Fz, &rho, &vx, &vy, &vz);
        else rho = vx = vy = vz = 0;
#define CP_X_ST(i, o, cx, cy, cz, w) fb[(size_t)(o) * S + c] = g[i];
        CP_D3Q19_LIST(CP_X_ST)
#undef CP_X_ST
        CP_STORE_MOM(c)
    }
}

/* dst[k] = src[k] for k in [k0, k1): the odd step's 38 row copies. A plain
 * loop with a start of 0 or 1 and a short, runtime length (40 cells in the
 * paper's box) vectorises with a peel and a remainder per copy, and those
 * dominate a 40-cell row; here whole 64-byte vectors go from k0 on, and
 * the last one is placed to end at k1, overlapping the one before it (it
 * stores the same values again). Reads and writes stay inside [k0, k1).
 * Spans shorter than one vector take the scalar loop. */
typedef cp_real cp_copy_vec __attribute__((vector_size(64)));
#define CP_COPY_LANES ((int)(sizeof(cp_copy_vec) / sizeof(cp_real)))
static inline __attribute__((always_inline)) void
copy_span(cp_real *restrict dst, const cp_real *restrict src, int k0, int k1)
{
    if (k1 - k0 < CP_COPY_LANES) {
        for (int k = k0; k < k1; k++) dst[k] = src[k];
        return;
    }
    cp_copy_vec v;
    int k = k0;
    for (; k + CP_COPY_LANES < k1; k += CP_COPY_LANES) {
        memcpy(&v, src + k, sizeof v);
        memcpy(dst + k, &v, sizeof v);
    }
    memcpy(&v, src + k1 - CP_COPY_LANES, sizeof v);
    memcpy(dst + k1 - CP_COPY_LANES, &v, sizeof v);
}

/* Where a row (y, z) of the odd step reads (rd) and writes (wr) each
 * direction, as offsets from x into fbuf, with its y/z neighbours resolved
 * (periodic wrap or wall). That offset is right for every x except at the
 * row end that a direction with cx != 0 crosses; rde/wre address that one
 * edge cell: the x wrap on a periodic axis, else half-way bounce-back at the
 * x wall (the rule of odd_read_index, and its mirror for writes: f[i][x +
 * c_i], or f[opp i][x] behind a wall). */
typedef struct {
    ptrdiff_t rd[CP_Q], wr[CP_Q];
    size_t rde[CP_Q], wre[CP_Q];
} odd_row;

static inline void odd_row_offsets(const cp_lbm *l, size_t r, odd_row *o)
{
    const size_t S = l->stride;
    const int nx = l->nx, ny = l->ny, nz = l->nz;
    const int y = (int)(r % (size_t)ny), z = (int)(r / (size_t)ny);
    const size_t row = r * (size_t)nx;
    const int px = l->periodic[0];
    for (int i = 0; i < CP_Q; i++) {
        const int cx = cp_d3q19_cx[i], op = cp_d3q19_opp[i];
        int sy = wrap(y - cp_d3q19_cy[i], ny, l->periodic[1]);
        int sz = wrap(z - cp_d3q19_cz[i], nz, l->periodic[2]);
        const int xr = cx > 0 ? 0 : nx - 1; /* reading edge cell */
        if (sy < 0 || sz < 0) {
            o->rd[i] = (ptrdiff_t)((size_t)i * S + row);
            o->rde[i] = (size_t)i * S + row + (size_t)xr;
        } else {
            const size_t src = (size_t)nx * ((size_t)sy + (size_t)ny * sz);
            o->rd[i] = (ptrdiff_t)((size_t)op * S + src) - cx;
            o->rde[i] = px ? (size_t)op * S + src + (size_t)(cx > 0 ? nx - 1 : 0)
                           : (size_t)i * S + row + (size_t)xr;
        }
        int dy = wrap(y + cp_d3q19_cy[i], ny, l->periodic[1]);
        int dz = wrap(z + cp_d3q19_cz[i], nz, l->periodic[2]);
        const int xw = cx < 0 ? 0 : nx - 1; /* writing edge cell */
        if (dy < 0 || dz < 0) {
            o->wr[i] = (ptrdiff_t)((size_t)op * S + row);
            o->wre[i] = (size_t)op * S + row + (size_t)xw;
        } else {
            const size_t dst = (size_t)nx * ((size_t)dy + (size_t)ny * dz);
            o->wr[i] = (ptrdiff_t)((size_t)i * S + dst) + cx;
            o->wre[i] = px ? (size_t)i * S + dst + (size_t)(cx < 0 ? nx - 1 : 0)
                           : (size_t)op * S + row + (size_t)xw;
        }
    }
}

/* The offsets of row r: from the template of an interior row t (its y, z
 * neighbours all inside the box; tmpl_ok) by adding (r - t) nx to every
 * address when r is interior too: interior rows differ only by that shift,
 * and the add replaces 76 wrap tests per row. Other rows take the full
 * rule. */
static inline void odd_row_at(const cp_lbm *l, size_t r, odd_row *o,
                              const odd_row *tmpl, size_t t, int tmpl_ok)
{
    const int ny = l->ny, nz = l->nz;
    const int y = (int)(r % (size_t)ny), z = (int)(r / (size_t)ny);
    if (!tmpl_ok || y < 1 || y > ny - 2 || z < 1 || z > nz - 2) {
        odd_row_offsets(l, r, o);
        return;
    }
    const ptrdiff_t d = ((ptrdiff_t)r - (ptrdiff_t)t) * l->nx;
    for (int i = 0; i < CP_Q; i++) {
        o->rd[i] = tmpl->rd[i] + d;
        o->wr[i] = tmpl->wr[i] + d;
        o->rde[i] = (size_t)((ptrdiff_t)tmpl->rde[i] + d);
        o->wre[i] = (size_t)((ptrdiff_t)tmpl->wre[i] + d);
    }
}

/* Odd step over rows [r0, r1), chunk by chunk (CP_LBM_CHUNK cells of a
 * row): gather the 19 incoming populations into the row buffer, collide,
 * scatter them to where they go. The gather's loads all come at once, so
 * the collision would wait for them; instead, while a chunk collides, the
 * lines of the next chunk's gather (the rest of the row, or the next row)
 * are prefetched, and its gather then finds them in L1. */
static inline __attribute__((always_inline)) void
sweep_odd_rows(cp_lbm *l, size_t r0, size_t r1, const int ff, const int sm,
               const int co)
{
    cp_real *const fb = l->fbuf;
    const int nx = l->nx;
    const int line = CP_ALIGN / (int)sizeof(cp_real);
    cp_real buf[CP_Q * CP_LBM_CHUNK] __attribute__((aligned(CP_ALIGN)));
    odd_row rows[2], tmpl;
    const int tmpl_ok = l->ny >= 3 && l->nz >= 3;
    const size_t t = 1 + (size_t)l->ny; /* y = 1, z = 1 */
    if (tmpl_ok) odd_row_offsets(l, t, &tmpl);
    if (r0 < r1) odd_row_at(l, r0, &rows[0], &tmpl, t, tmpl_ok);

    for (size_t r = r0; r < r1; r++) {
        const odd_row *cur = &rows[(r - r0) & 1];
        odd_row *nxt = &rows[((r - r0) & 1) ^ 1];
        if (r + 1 < r1) odd_row_at(l, r + 1, nxt, &tmpl, t, tmpl_ok);
        const size_t row = r * (size_t)nx;
        for (int a = 0; a < nx; a += CP_LBM_CHUNK) {
            const int n = nx - a < CP_LBM_CHUNK ? nx - a : CP_LBM_CHUNK;
            for (int i = 0; i < CP_Q; i++) {
                const int cx = cp_d3q19_cx[i];
                /* cells whose x - cx leaves the row take the general path */
                const int k0 = (cx > 0 && a == 0) ? 1 : 0;
                const int k1 = (cx < 0 && a + n == nx) ? n - 1 : n;
                const cp_real *restrict src = fb + cur->rd[i] + a;
                cp_real *restrict dst = buf + i * CP_LBM_CHUNK;
                copy_span(dst, src, k0, k1);
                if (k0 == 1) dst[0] = fb[cur->rde[i]];
                if (k1 == n - 1 && n > 0) dst[n - 1] = fb[cur->rde[i]];
            }
            /* the next chunk: later in this row, or the next row's first */
            const ptrdiff_t *prd = NULL;
            int pa = 0, pn = 0;
            if (a + CP_LBM_CHUNK < nx) {
                prd = cur->rd;
                pa = a + CP_LBM_CHUNK;
            } else if (r + 1 < r1) {
                prd = nxt->rd;
            }
            if (prd) {
                pn = nx - pa < CP_LBM_CHUNK ? nx - pa : CP_LBM_CHUNK;
                for (int i = 0; i < CP_Q; i++) {
                    const cp_real *p = fb + prd[i] + pa;
                    for (int k = 0; k < pn; k += line) __builtin_prefetch(p + k, 0, 3);
                    __builtin_prefetch(p + pn - 1, 0, 3);
                }
            }
            if (co) collide_chunk(l, buf, row + (size_t)a, n, ff, sm);
            for (int i = 0; i < CP_Q; i++) {
                const int cx = cp_d3q19_cx[i];
                /* cells whose x + cx leaves the row take the general path */
                const int k0 = (cx < 0 && a == 0) ? 1 : 0;
                const int k1 = (cx > 0 && a + n == nx) ? n - 1 : n;
                const cp_real *restrict src = buf + i * CP_LBM_CHUNK;
                cp_real *restrict dst = fb + cur->wr[i] + a;
                copy_span(dst, src, k0, k1);
                if (k0 == 1) fb[cur->wre[i]] = src[0];
                if (k1 == n - 1 && n > 0) fb[cur->wre[i]] = src[n - 1];
            }
        }
    }
}



#if CP_VEC_SWEEPS
/* The odd step without the row buffer: whole vectors of CP_RV_LANES cells
 * of a row load their 19 populations straight from where odd_row says
 * (unaligned loads), collide as vectors (cp_collide_vec: the same text as
 * cp_collide_cell) and store straight back. What the buffer did at the row
 * ends, lane masks do here: in the first and last vector of a row, a
 * direction whose neighbour is outside the row takes that one lane from
 * rde (load) or gives it to wre (store), and a row shorter than a whole
 * number of vectors masks the lanes past its end; masked lanes are not
 * touched in memory. Every population slot is read and written by exactly
 * one cell in a sweep (the odd step reads array a at x + c_a and writes it
 * there), so the order of cells is free and no lane ever reads a slot
 * another cell writes.
 *
 * Why not the buffer: its 38 copies per cell cost more than the collision
 * (odd step without collision: 4.9 ns per cell against the even step's
 * 1.9, paper box, 1 thread, perf/RESULTS.md), and a direct loop written
 * for the auto-vectoriser gets a peel and a remainder on every 40-cell
 * row; vectors written out have neither. The even step below takes the
 * same form: with the lattice's fields in locals (sweep_ctx) it beats the
 * auto-vectorised loop by ~5 % on the paper box (perf/RESULTS.md). */
#if defined(CP_REAL_FLOAT)
typedef __mmask16 cp_vmask;
#define CP_VMASK_ALL ((cp_vmask)0xFFFF)
#define CP_VLOADZ(m, p) ((cp_rv)_mm512_maskz_loadu_ps((m), (p)))
#define CP_VSTOREM(p, m, v) _mm512_mask_storeu_ps((p), (m), (__m512)(v))
#else
typedef __mmask8 cp_vmask;
#define CP_VMASK_ALL ((cp_vmask)0xFF)
#define CP_VLOADZ(m, p) ((cp_rv)_mm512_maskz_loadu_pd((m), (p)))
#define CP_VSTOREM(p, m, v) _mm512_mask_storeu_pd((p), (m), (__m512d)(v))
#endif

/* Software prefetch distance of the vector sweeps, in elements (512 bytes:
 * 8 lines ahead in double, 4 in float), with write intent (the slot read is
 * the slot written). On the large box the hardware prefetcher alone leaves
 * the sweeps waiting on memory. Paired, lbm-bgk 256x128x128: the even
 * step's prefetch +9 % (1 and 2 threads); then the odd step's +68 % (1
 * thread) and 2.0x (2 threads), to 96 % / 87 % of the in-run roofline;
 * 256 to 1024 bytes about the same; paper box neutral to +5 %
 * (perf/RESULTS.md). */
#define CP_PF_AHEAD ((size_t)CP_PF_BYTES / sizeof(cp_real))


static inline __attribute__((always_inline)) cp_rv
vload(const cp_real *p, cp_vmask m)
{
    if (m == CP_VMASK_ALL) {
        cp_rv v;
        memcpy(&v, p, sizeof v);
        return v;
    }
    return CP_VLOADZ(m, p);
}

static inline __attribute__((always_inline)) void
vstore(cp_real *p, cp_vmask m, cp_rv v)
{
    if (m == CP_VMASK_ALL) memcpy(p, &v, sizeof v);
    else CP_VSTOREM(p, m, v);
}

/* What the vector sweeps read of the lattice, copied to locals once per
 * sweep: read through l, every store into fbuf could alias l's fields, and
 * the compiler would reload them and redo the collision's scalar set-up per
 * vector. */
typedef struct {
    cp_real *fb;
    const cp_real *fx, *fy, *fz;
    cp_real *rho, *ux, *uy, *uz;
    cp_r wp, wm, bfx, bfy, bfz;
} sweep_ctx;

static inline sweep_ctx sweep_ctx_of(const cp_lbm *l)
{
    const sweep_ctx k = {l->fbuf, l->fx, l->fy, l->fz, l->rho, l->ux, l->uy,
                         l->uz, (cp_r)l->omega_plus, (cp_r)l->omega_minus,
                         (cp_r)l->body_force[0], (cp_r)l->body_force[1],
                         (cp_r)l->body_force[2]};
    return k;
}

/* The lanes of a vector that hold cells: the first n (1 <= n <= lanes). */
static inline cp_vmask live_lanes(int n)
{
    return n == CP_RV_LANES ? CP_VMASK_ALL : (cp_vmask)((1u << n) - 1u);
}

/* Collide the vector of cells [c, c + lanes of live) held in g: the
 * force field or constant force, the collision (co = 0: none, the
 * stream-only benchmark) and the moments (sm). Shared by both sweeps. */
static inline __attribute__((always_inline)) void
collide_vec_at(const sweep_ctx k, cp_rv g[CP_Q], size_t c, cp_vmask live,
               const int ff, const int sm, const int co)
{
    cp_rv Fx, Fy, Fz;
    if (ff) {
        Fx = vload(k.fx + c, live);
        Fy = vload(k.fy + c, live);
        Fz = vload(k.fz + c, live);
    } else {
        Fx = (cp_rv){0} + k.bfx;
        Fy = (cp_rv){0} + k.bfy;
        Fz = (cp_rv){0} + k.bfz;
    }
    cp_rv rho, vx, vy, vz;
    if (co)
        cp_collide_vec(g, k.wp, k.wm, Fx, Fy, Fz, &rho, &vx, &vy, &vz);
    else
        rho = vx = vy = vz = (cp_rv){0};
    if (sm) {
        vstore(k.rho + c, live, rho);
        vstore(k.ux + c, live, vx);
        vstore(k.uy + c, live, vy);
        vstore(k.uz + c, live, vz);
    }
}

/* Cells [x0, x0 + n) of row `row` (n <= CP_RV_LANES); lo / hi: this vector
 * holds the row's first / last cell (compile-time at every call). */
static inline __attribute__((always_inline)) void
odd_vec(const sweep_ctx k, const odd_row *o, size_t row, int x0, int n,
        const int lo, const int hi, const int pf, const int ff, const int sm,
        const int co)
{
    cp_real *const fb = k.fb;
    const cp_vmask live = live_lanes(n);
    const cp_vmask first = (cp_vmask)1u, last = (cp_vmask)(1u << (n - 1));
    cp_rv g[CP_Q];
#define CP_X_LD(i, op, cx, cy, cz, w)                                          \
    {                                                                          \
        const int edge_lo = lo && (cx) > 0, edge_hi = hi && (cx) < 0;          \
        cp_vmask m = live;                                                     \
        if (edge_lo) m = (cp_vmask)(m & ~first);                               \
        if (edge_hi) m = (cp_vmask)(m & ~last);                                \
        if (pf) __builtin_prefetch(fb + o->rd[i] + x0 + CP_PF_AHEAD, 1, 3);   \
        g[i] = vload(fb + o->rd[i] + x0, m);                                   \
        if (edge_lo) g[i][0] = fb[o->rde[i]];                                  \
        if (edge_hi) g[i][n - 1] = fb[o->rde[i]];                              \
    }
    CP_D3Q19_LIST(CP_X_LD)
#undef CP_X_LD
    collide_vec_at(k, g, row + (size_t)x0, live, ff, sm, co);
#define CP_X_ST(i, op, cx, cy, cz, w)                                          \
    {                                                                          \
        const int edge_lo = lo && (cx) < 0, edge_hi = hi && (cx) > 0;          \
        cp_vmask m = live;                                                     \
        if (edge_lo) m = (cp_vmask)(m & ~first);                               \
        if (edge_hi) m = (cp_vmask)(m & ~last);                                \
        vstore(fb + o->wr[i] + x0, m, g[i]);                                   \
        if (edge_lo) fb[o->wre[i]] = g[i][0];                                  \
        if (edge_hi) fb[o->wre[i]] = g[i][n - 1];                              \
    }
    CP_D3Q19_LIST(CP_X_ST)
#undef CP_X_ST
}

static inline __attribute__((always_inline)) void
sweep_odd_direct(cp_lbm *l, size_t r0, size_t r1, const int ff, const int sm,
                 const int co)
{
    const int nx = l->nx, L = CP_RV_LANES;
    const sweep_ctx k = sweep_ctx_of(l);
    odd_row cur, tmpl;
    const int tmpl_ok = l->ny >= 3 && l->nz >= 3;
    const size_t t = 1 + (size_t)l->ny; /* y = 1, z = 1 */
    if (tmpl_ok) odd_row_offsets(l, t, &tmpl);
    /* the last vector of a row starts at xl and holds nl cells */
    const int xl = (nx - 1) / L * L, nl = nx - xl;
    for (size_t r = r0; r < r1; r++) {
        odd_row_at(l, r, &cur, &tmpl, t, tmpl_ok);
        const size_t row = r * (size_t)nx;
        /* prefetch along each direction's stream; an interior row's next
         * row follows it in memory, so the lines ahead of a row's end are
         * the next row's first (not past the thread's last row) */
        const int pf = r + 1 < r1;
        if (xl == 0) {
            odd_vec(k, &cur, row, 0, nl, 1, 1, pf, ff, sm, co);
            continue;
        }
        odd_vec(k, &cur, row, 0, L, 1, 0, pf, ff, sm, co);
        for (int x0 = L; x0 < xl; x0 += L)
            odd_vec(k, &cur, row, x0, L, 0, 0, pf, ff, sm, co);
        odd_vec(k, &cur, row, xl, nl, 0, 1, pf, ff, sm, co);
    }
}

/* The even step in the same vector form: cells [c0, c1) of one thread,
 * whole vectors and a masked tail. */
static inline __attribute__((always_inline)) void
sweep_even_direct(cp_lbm *l, size_t c0, size_t c1, const int ff, const int sm,
                  const int co)
{
    const sweep_ctx k = sweep_ctx_of(l);
    const size_t S = l->stride, L = CP_RV_LANES;
    cp_real *const fb = k.fb;
    for (size_t c = c0; c < c1; c += L) {
        const size_t n = c1 - c < L ? c1 - c : L;
        const cp_vmask live = live_lanes((int)n);
        cp_rv g[CP_Q];
        if (c + CP_PF_AHEAD < c1) {
#define CP_X_PF(i, op, cx, cy, cz, w)                                          \
    __builtin_prefetch(fb + (size_t)(i) * S + c + CP_PF_AHEAD, 1, 3);
            CP_D3Q19_LIST(CP_X_PF)
#undef CP_X_PF
        }
#define CP_X_LD(i, op, cx, cy, cz, w) g[i] = vload(fb + (size_t)(i) * S + c, live);
        CP_D3Q19_LIST(CP_X_LD)
#undef CP_X_LD
        collide_vec_at(k, g, c, live, ff, sm, co);
#define CP_X_ST(i, op, cx, cy, cz, w) vstore(fb + (size_t)(op) * S + c, live, g[i]);
        CP_D3Q19_LIST(CP_X_ST)
#undef CP_X_ST
    }
}
#endif /* CP_VEC_SWEEPS */

/* Specialised instances: force field or constant force, moments or not. */
#if CP_VEC_SWEEPS
#define SWEEP_ODD_DIRECT sweep_odd_direct
#define SWEEP_EVEN_DIRECT sweep_even_direct
#else
#define SWEEP_EVEN_DIRECT(...) ((void)0)
#define SWEEP_ODD_DIRECT(...) ((void)0)
#endif
#define CP_SWEEP_INSTANCES(FF, SM)                                             \
    static void sweep_even_##FF##SM(cp_lbm *l, size_t c0, size_t c1)           \
    {                                                                          \
        if (CP_VEC_SWEEPS && l->vec_sweeps)                                    \
            SWEEP_EVEN_DIRECT(l, c0, c1, FF, SM, 1);                           \
        else                                                                   \
            sweep_even_range(l, c0, c1, FF, SM, 1);                            \
    }                                                                          \
    static void sweep_odd_##FF##SM(cp_lbm *l, size_t r0, size_t r1)            \
    {                                                                          \
        if (CP_VEC_SWEEPS && l->vec_sweeps)                                    \
            SWEEP_ODD_DIRECT(l, r0, r1, FF, SM, 1);                            \
        else                                                                   \
            sweep_odd_rows(l, r0, r1, FF, SM, 1);                              \
    }
CP_SWEEP_INSTANCES(0, 0)
CP_SWEEP_INSTANCES(0, 1)
CP_SWEEP_INSTANCES(1, 0)
CP_SWEEP_INSTANCES(1, 1)

void cp_lbm_sweep(cp_lbm *l, int parity, int store_moments)
{
    size_t r0, r1;
    thread_rows(l, &r0, &r1);
    const int ff = l->use_force_field ? 1 : 0, sm = store_moments ? 1 : 0;
    const int k = ff * 2 + sm;
    if ((parity & 1) == 0) {
        static void (*const even[4])(cp_lbm *, size_t, size_t) = {
            sweep_even_00, sweep_even_01, sweep_even_10, sweep_even_11};
        even[k](l, r0 * (size_t)l->nx, r1 * (size_t)l->nx);
    } else {
        static void (*const odd[4])(cp_lbm *, size_t, size_t) = {
            sweep_odd_00, sweep_odd_01, sweep_odd_10, sweep_odd_11};
        odd[k](l, r0, r1);
    }
    cp_team_barrier();
}

void cp_lbm_sweep_stream_only(cp_lbm *l, int parity)
{
    size_t r0, r1;
    thread_rows(l, &r0, &r1);
    if ((parity & 1) == 0 && CP_VEC_SWEEPS && l->vec_sweeps)
        SWEEP_EVEN_DIRECT(l, r0 * (size_t)l->nx, r1 * (size_t)l->nx, 0, 0, 0);
    else if ((parity & 1) == 0)
        sweep_even_range(l, r0 * (size_t)l->nx, r1 * (size_t)l->nx, 0, 0, 0);
    else if (CP_VEC_SWEEPS && l->vec_sweeps)
        SWEEP_ODD_DIRECT(l, r0, r1, 0, 0, 0);
    else
        sweep_odd_rows(l, r0, r1, 0, 0, 0);
    cp_team_barrier();
}

void cp_lbm_run(cp_lbm *l, long nsteps, int store_moments)
{
    const long s0 = l->step;
#pragma omp parallel
    {
        for (long s = 0; s < nsteps; s++)
            cp_lbm_sweep(l, (int)((s0 + s) & 1), store_moments);
    }
    l->step = s0 + nsteps;
}

/* ---- inspection ------------------------------------------------------- */

void cp_lbm_get_cell(const cp_lbm *l, size_t c, double g[CP_Q])
{
    if ((l->step & 1) == 0) {
        for (int i = 0; i < CP_Q; i++) g[i] = l->f[i][c];
        return;
    }
    /* after an even sweep the streamed populations are where the odd sweep
     * would read them */
    int x = (int)(c % (size_t)l->nx);
    int y = (int)((c / (size_t)l->nx) % (size_t)l->ny);
    int z = (int)(c / ((size_t)l->nx * l->ny));
    for (int i = 0; i < CP_Q; i++) g[i] = l->fbuf[odd_read_index(l, x, y, z, i)];
}

void cp_lbm_claim_moments(const cp_lbm *l)
{
    size_t r0, r1;
    thread_rows(l, &r0, &r1);
    const cp_real *const u[3] = {l->ux, l->uy, l->uz};
    cp_prefetch_row_ends(u, 3, r0, r1, (size_t)l->ny, (size_t)l->nx);
}

void cp_lbm_compute_moments(cp_lbm *l)
{
    size_t r0, r1;
    thread_rows(l, &r0, &r1);
    for (size_t c = r0 * l->nx; c < r1 * l->nx; c++) {
        double g[CP_Q];
        cp_lbm_get_cell(l, c, g);
        double d = 0, j[3] = {0, 0, 0};
        for (int i = 0; i < CP_Q; i++) {
            d += g[i];
            j[0] += cp_d3q19_cx[i] * g[i];
            j[1] += cp_d3q19_cy[i] * g[i];
            j[2] += cp_d3q19_cz[i] * g[i];
        }
        double F[3] = {l->body_force[0], l->body_force[1], l->body_force[2]};
        if (l->use_force_field) {
            F[0] = l->fx[c];
            F[1] = l->fy[c];
            F[2] = l->fz[c];
        }
        double rho = 1.0 + d;
        l->rho[c] = (cp_real)rho;
        l->ux[c] = (cp_real)((j[0] + 0.5 * F[0]) / rho);
        l->uy[c] = (cp_real)((j[1] + 0.5 * F[1]) / rho);
        l->uz[c] = (cp_real)((j[2] + 0.5 * F[2]) / rho);
    }
    cp_team_barrier();
}

double cp_lbm_mass(const cp_lbm *l)
{
    /* sum per row, then rows in order: a fixed order for any thread count */
    double total = 0;
    for (size_t r = 0; r < (size_t)l->ny * l->nz; r++) {
        double row = 0;
        for (size_t c = r * l->nx; c < (r + 1) * l->nx; c++) {
            double g[CP_Q];
            cp_lbm_get_cell(l, c, g);
            double d = 0;
            for (int i = 0; i < CP_Q; i++) d += g[i];
            row += 1.0 + d;
        }
        total += row;
    }
    return total;
}

double cp_lbm_bytes_per_update(const cp_lbm *l, int store_moments)
{
    double b = 2.0 * CP_Q * sizeof(cp_real);
    if (l->use_force_field) b += 3.0 * sizeof(cp_real);
    if (store_moments) b += 4.0 * sizeof(cp_real);
    return b;
}

cp_status cp_lbm_check_velocity(double umax, cp_msg *msg)
{
    if (!isfinite(umax))
        return cp_fail(msg, CP_ERR_UNSTABLE, "velocity is not finite");
    if (umax > CP_LBM_UMAX)
        return cp_fail(msg, CP_ERR_UNSTABLE,
                       "|u| = %.4g (lattice units, Ma = %.3g) exceeds the "
                       "limit %.3g (Ma = %.3g); lower the time step or the "
                       "forcing",
                       umax, umax * sqrt(3.0), CP_LBM_UMAX,
                       CP_LBM_UMAX * sqrt(3.0));
    return CP_OK;
}
