/* ib.c — tiled immersed-boundary spread and interpolation.
 *
 * Each kernel (delta.h) gets its own stencil, interpolate and spread routine,
 * generated below with the support width S a compile-time constant; cp_ib
 * picks the triple once at create, so no numerical loop branches on the
 * kernel. Per bead the stencil is stored as 3 x S cell indices and weights
 * (padded to 4): set_positions computes them once and interpolation and
 * spreading reuse them, which makes the two exact adjoints.
 * The contract of every public function is in ib.h.
 */
#include "ib.h"
#include "delta.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#define W4 CP_DELTA_MAX_WIDTH
#define SPB (3 * W4) /* stencil entries per bead */

typedef struct {
    void (*interp1)(const cp_ib *ib, const cp_real *restrict f,
                    double *restrict o, int team, long nsel, const long *sel);
    void (*interp3)(const cp_ib *ib, const cp_real *restrict fx,
                    const cp_real *restrict fy, const cp_real *restrict fz,
                    double *restrict ox, double *restrict oy,
                    double *restrict oz);
    void (*spread1)(const cp_ib *ib, const double *restrict v,
                    cp_real *restrict f, int team);
    void (*spread3)(const cp_ib *ib, const double *restrict vx,
                    const double *restrict vy, const double *restrict vz,
                    cp_real *restrict fx, cp_real *restrict fy,
                    cp_real *restrict fz, int team);
    void (*interp3_span)(const cp_ib *ib, long b0, long b1, const cp_real *restrict fx,
                         const cp_real *restrict fy, const cp_real *restrict fz,
                         double *restrict ox, double *restrict oy, double *restrict oz);
    void (*stencil_span)(cp_ib *ib, long b0, long b1, const double *restrict x,
                         const double *restrict y, const double *restrict z);
} cp_ib_ops;

struct cp_ib {
    int n[3], periodic[3];
    cp_ib_kernel kernel;
    int width;
    long cap, nb;
    /* tiling: per axis a cell -> tile map; tiles numbered tx + Tx*(ty + Ty*tz) */
    int ntiles[3], ntile_total, ncol[3], ncolours;
    int *tile_of_cell[3];
    int *tile_colour;  /* ntile_total */
    int *tile_start;   /* ntile_total + 1: beads of tile t are order[start[t]..] */
    int *nonempty;     /* non-empty tiles grouped by colour, ascending       */
    int ne_start[9];   /* colour c: nonempty[ne_start[c] .. ne_start[c+1])    */
    long *order;       /* cap: bead indices sorted by tile, stable            */
    int *bead_tile;    /* cap: tile of each bead, -1 if not finite           */
    int32_t *idx;      /* cap * SPB cell indices per axis                     */
    double *w;         /* cap * SPB weights                                   */
    int32_t *fp_idx;   /* cap * SPB: the stencils of cp_ib_footprint_save     */
    long fp_nb;        /* beads saved there                                   */
    cp_status status;  /* of the last set_positions (shared by the team)     */
    long slab_below;   /* below this many beads the team spreads by slabs    */
    int slab_axis;     /* 1 (y) or 2 (z, when nz > ny): the slabs' normal    */
    cp_ib_ops ops;
};

/* ---- per-kernel routines ------------------------------------------------ */

/* The range routines below take `team`: 1 when every thread of the team
 * calls them (work-shared "omp for", ending with its barrier), 0 when one
 * thread calls them alone (a plain loop, no barrier: the _alone entry
 * points). Both visit the same beads with the same arithmetic, so the
 * results are the same bit for bit. */

/* The tile of the cell that holds bead b's (wrapped or clamped) position on
 * every axis: the support reaches at most S/2 + 1 cells beyond it, less
 * than a tile width. The position must be finite. */
static inline int bead_tile_of(const cp_ib *ib, long b, const double *const pos[3])
{
    int cell[3];
    for (int a = 0; a < 3; a++) {
        double Xw = pos[a][b];
        if (ib->periodic[a]) Xw -= ib->n[a] * floor(Xw / ib->n[a]);
        int c = (int)floor(Xw);
        if (c < 0) c = 0;
        if (c >= ib->n[a]) c = ib->n[a] - 1;
        cell[a] = ib->tile_of_cell[a][c];
    }
    return cell[0] + ib->ntiles[0] * (cell[1] + ib->ntiles[1] * cell[2]);
}

static inline __attribute__((always_inline)) void
stencil_one(cp_ib *ib, long b, const double *const pos[3],
            double (*phi)(double), const int S)
{
    int32_t *ib_idx = ib->idx + b * SPB;
    double *ib_w = ib->w + b * SPB;
    for (int a = 0; a < 3; a++) {
        double X = pos[a][b];
        if (!isfinite(X)) {
            for (int k = 0; k < SPB; k++) { ib_idx[k] = 0; ib_w[k] = 0.0; }
            ib->bead_tile[b] = -1;
            return;
        }
        int id[W4];
        double wk[W4];
        cp_delta_stencil(phi, S, X, ib->n[a], ib->periodic[a], id, wk);
        for (int k = 0; k < W4; k++) {
            ib_idx[a * W4 + k] = k < S ? id[k] : id[0];
            ib_w[a * W4 + k] = k < S ? wk[k] : 0.0;
        }
    }
    ib->bead_tile[b] = bead_tile_of(ib, b, pos);
}

/* The inner loops below write their multiply-adds out with cp_delta_madd
 * (delta.h: a * b + c, rounded once where the machine has FMA), so that the
 * vector (x run) and scalar forms round alike in every instance (with
 * contraction left to the compiler, the two instances of one loop did not). */
#define madd cp_delta_madd

/* The x run as one 4-double vector (AVX + FMA, double builds): lane i does
 * exactly madd() of the scalar form, so both forms give the same bits. */
#if defined(__AVX__) && defined(__FMA__) && !defined(CP_REAL_FLOAT)
#include <immintrin.h>
#define CP_IB_V4 1
#else
#define CP_IB_V4 0
#endif

/* 1 when the bead's S = 4 x cells are one run id[0] .. id[0] + 3 (no
 * periodic wrap, no wall clamp): with CP_IB_V4 the inner loops then take
 * the four cells as one vector; otherwise every bead takes the general
 * form, which gives the same bits. */
static inline int x_run(const int32_t *id, const int S)
{
    return S == W4 && id[1] == id[0] + 1 && id[2] == id[0] + 2 && id[3] == id[0] + 3;
}

#if CP_IB_V4
/* peskin4 stencils of beads b .. b + 3 at once, one bead per vector lane:
 * the operations of cp_delta_stencil's shared-root form (delta.h spells
 * out its multiply-adds for this), so a lane gives the bits the scalar form
 * would. Lanes whose support leaves the grid on some axis (a wall cut, a
 * periodic wrap) or whose position is not finite are redone by stencil_one. */
static void stencil4_peskin4(cp_ib *ib, long b, const double *const pos[3])
{
    const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0),
                  half = _mm256_set1_pd(0.5), two = _mm256_set1_pd(2.0),
                  c15 = _mm256_set1_pd(1.5), eighth = _mm256_set1_pd(0.125);
    int redo = 0;
    int32_t i0[3][4];
    for (int a = 0; a < 3; a++) {
        const double n = ib->n[a];
        const __m256d nv = _mm256_set1_pd(n);
        __m256d X = _mm256_loadu_pd(pos[a] + b);
        /* x - x is 0 for finite x, NaN otherwise */
        redo |= ~_mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(X, X), zero, _CMP_EQ_OQ));
        if (ib->periodic[a]) {
            X = _mm256_fmadd_pd(_mm256_set1_pd(-n), _mm256_floor_pd(_mm256_div_pd(X, nv)), X);
            X = _mm256_sub_pd(X, _mm256_and_pd(_mm256_cmp_pd(X, nv, _CMP_GE_OQ), nv));
        } else {
            X = _mm256_min_pd(_mm256_max_pd(X, zero), nv);
        }
        const __m256d f = _mm256_floor_pd(_mm256_sub_pd(_mm256_add_pd(X, half), two));
        /* the four cells i0 .. i0 + 3 all inside [0, n) */
        redo |= ~_mm256_movemask_pd(_mm256_and_pd(_mm256_cmp_pd(f, zero, _CMP_GE_OQ),
                                                  _mm256_cmp_pd(f, _mm256_set1_pd(n - 4.0),
                                                                _CMP_LE_OQ)));
        _mm_storeu_si128((__m128i *)i0[a], _mm256_cvttpd_epi32(f));
        const __m256d t = _mm256_sub_pd(_mm256_sub_pd(X, f), c15);
        const __m256d arg = _mm256_fmadd_pd(_mm256_mul_pd(_mm256_set1_pd(-4.0), t), t,
                                            _mm256_fmadd_pd(_mm256_set1_pd(4.0), t, one));
        /* max(arg, 0) takes 0 for a NaN or a -0 argument, as cp_delta_pos */
        const __m256d q = _mm256_sqrt_pd(_mm256_max_pd(arg, zero));
        const __m256d lo = _mm256_fmadd_pd(_mm256_set1_pd(-2.0), t, _mm256_set1_pd(3.0));
        const __m256d hi = _mm256_fmadd_pd(two, t, one);
        const __m256d w0 = _mm256_mul_pd(eighth, _mm256_sub_pd(lo, q)),
                      w1 = _mm256_mul_pd(eighth, _mm256_add_pd(lo, q)),
                      w2 = _mm256_mul_pd(eighth, _mm256_add_pd(hi, q)),
                      w3 = _mm256_mul_pd(eighth, _mm256_sub_pd(hi, q));
        /* transpose: lane l of w0..w3 -> the four weights of bead b + l */
        const __m256d t0 = _mm256_unpacklo_pd(w0, w1), t1 = _mm256_unpackhi_pd(w0, w1),
                      t2 = _mm256_unpacklo_pd(w2, w3), t3 = _mm256_unpackhi_pd(w2, w3);
        _mm256_storeu_pd(ib->w + (b + 0) * SPB + a * W4, _mm256_permute2f128_pd(t0, t2, 0x20));
        _mm256_storeu_pd(ib->w + (b + 1) * SPB + a * W4, _mm256_permute2f128_pd(t1, t3, 0x20));
        _mm256_storeu_pd(ib->w + (b + 2) * SPB + a * W4, _mm256_permute2f128_pd(t0, t2, 0x31));
        _mm256_storeu_pd(ib->w + (b + 3) * SPB + a * W4, _mm256_permute2f128_pd(t1, t3, 0x31));
    }
    for (int l = 0; l < 4; l++) {
        if (redo & (1 << l)) {
            stencil_one(ib, b + l, pos, cp_delta_peskin4, 4);
            continue;
        }
        int32_t *id = ib->idx + (b + l) * SPB;
        for (int a = 0; a < 3; a++)
            for (int k = 0; k < W4; k++) id[a * W4 + k] = i0[a][l] + k;
        ib->bead_tile[b + l] = bead_tile_of(ib, b + l, pos);
    }
}
#endif

/* stencils of beads [b0, b1) */
static inline __attribute__((always_inline)) void
stencil_range(cp_ib *ib, long b0, long b1, const double *const pos[3],
              double (*phi)(double), const int S)
{
    long b = b0;
#if CP_IB_V4
    if (S == 4 && phi == cp_delta_peskin4)
        for (; b + 4 <= b1; b += 4) stencil4_peskin4(ib, b, pos);
#endif
    for (; b < b1; b++) stencil_one(ib, b, pos, phi, S);
}

/* interpolate ncomp (1 or 3) fields at beads [all bound beads]. Each of the
 * S x-lanes keeps its own sum over the S x S (y, z) rows, and the lanes are
 * added at the end ((0 + 1) + (2 + 3)): the same order whether the four x
 * cells are one run (one vector load and multiply-add per row) or not. */
static inline __attribute__((always_inline)) void
interp_one(const cp_ib *ib, long b, const cp_real *const *f, double *const *o,
           const int ncomp, const int S)
{
    const size_t nx = (size_t)ib->n[0], nxy = nx * (size_t)ib->n[1];
    {
        const int32_t *id = ib->idx + b * SPB;
        const double *w = ib->w + b * SPB;
        double acc[3][W4] = {{0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0}};
#if CP_IB_V4
        if (x_run(id, S)) {
            const __m256d wx = _mm256_loadu_pd(w);
            __m256d va[3] = {_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd()};
            for (int k = 0; k < W4; k++) {
                const size_t cz = (size_t)id[2 * W4 + k] * nxy + (size_t)id[0];
                for (int j = 0; j < W4; j++) {
                    const size_t c = cz + (size_t)id[W4 + j] * nx;
                    const __m256d wv = _mm256_mul_pd(_mm256_set1_pd(w[2 * W4 + k] * w[W4 + j]), wx);
                    for (int m = 0; m < ncomp; m++)
                        va[m] = _mm256_fmadd_pd(wv, _mm256_loadu_pd(f[m] + c), va[m]);
                }
            }
            for (int m = 0; m < ncomp; m++) {
                _mm256_storeu_pd(acc[m], va[m]);
                o[m][b] = (acc[m][0] + acc[m][1]) + (acc[m][2] + acc[m][3]);
            }
            return;
        }
#endif
        for (int k = 0; k < S; k++) {
            const size_t cz = (size_t)id[2 * W4 + k] * nxy;
            for (int j = 0; j < S; j++) {
                const size_t cyz = cz + (size_t)id[W4 + j] * nx;
                const double wyz = w[2 * W4 + k] * w[W4 + j];
                double wv[W4];
                for (int i = 0; i < W4; i++) wv[i] = wyz * w[i];
                for (int m = 0; m < ncomp; m++) {
                    const cp_real *restrict fm = f[m];
                    for (int i = 0; i < S; i++)
                        acc[m][i] = madd(wv[i], (double)fm[cyz + id[i]], acc[m][i]);
                }
            }
        }
        for (int m = 0; m < ncomp; m++)
            o[m][b] = (acc[m][0] + acc[m][1]) + (acc[m][2] + acc[m][3]);
    }
}

/* every bound bead (sel == NULL, in tile order: neighbours in space read the
 * same cache lines) or the nsel beads sel[] */
static inline __attribute__((always_inline)) void
interp_range(const cp_ib *ib, const cp_real *const *f, double *const *o,
             const int ncomp, const int S, const int team, long nsel,
             const long *sel)
{
    const long *list = sel ? sel : ib->order;
    const long n = sel ? nsel : ib->nb;
    if (team) {
#pragma omp for schedule(static)
        for (long q = 0; q < n; q++) interp_one(ib, list[q], f, o, ncomp, S);
    } else {
        for (long q = 0; q < n; q++) interp_one(ib, list[q], f, o, ncomp, S);
    }
}

/* spread the beads of one tile, in increasing bead index. slab = 1: only
 * the additions into cells whose index along axis ax lies in [lo, hi) (the
 * few-beads team spread below); slab = 0 adds everything. */
static inline __attribute__((always_inline)) void
spread_tile(const cp_ib *ib, int tile, const double *const *v, cp_real *const *f,
            const int ncomp, const int S, const int slab, const int ax,
            const int lo, const int hi)
{
    const size_t nx = (size_t)ib->n[0], nxy = nx * (size_t)ib->n[1];
    for (int q = ib->tile_start[tile]; q < ib->tile_start[tile + 1]; q++) {
        const long b = ib->order[q];
        const int32_t *id = ib->idx + b * SPB;
        const double *w = ib->w + b * SPB;
        double vb[3];
        int any = 0;
        for (int m = 0; m < ncomp; m++) {
            vb[m] = v[m][b];
            any |= vb[m] != 0.0;
        }
        if (!any) continue; /* adds nothing (e.g. the rate of an uncoated bead) */
        /* the x weights times the bead's value, once per bead; a row adds
         * them times its (y, z) weight */
        double wv[3][W4];
        for (int m = 0; m < ncomp; m++)
            for (int i = 0; i < W4; i++) wv[m][i] = w[i] * vb[m];
#if CP_IB_V4
        if (x_run(id, S)) {
            /* the four x cells as one vector, as straight-line code: the
             * rows' offsets from per-axis tables, each row one broadcast and
             * one fused multiply-add per component (the additions of the
             * general form below, in the same order) */
            size_t oz[W4], oy[W4];
            for (int k = 0; k < W4; k++) oz[k] = (size_t)id[2 * W4 + k] * nxy + (size_t)id[0];
            for (int j = 0; j < W4; j++) oy[j] = (size_t)id[W4 + j] * nx;
            __m256d wq[3];
            for (int m = 0; m < ncomp; m++) wq[m] = _mm256_loadu_pd(wv[m]);
            for (int k = 0; k < W4; k++) {
                if (slab && ax == 2 && (id[2 * W4 + k] < lo || id[2 * W4 + k] >= hi)) continue;
                for (int j = 0; j < W4; j++) {
                    if (slab && ax == 1 && (id[W4 + j] < lo || id[W4 + j] >= hi)) continue;
                    const __m256d wb = _mm256_set1_pd(w[2 * W4 + k] * w[W4 + j]);
                    const size_t c = oz[k] + oy[j];
                    for (int m = 0; m < ncomp; m++) {
                        cp_real *restrict p = f[m] + c;
                        _mm256_storeu_pd(p, _mm256_fmadd_pd(wq[m], wb, _mm256_loadu_pd(p)));
                    }
                }
            }
            continue;
        }
#endif
        for (int k = 0; k < S; k++) {
            if (slab && ax == 2 && (id[2 * W4 + k] < lo || id[2 * W4 + k] >= hi)) continue;
            const size_t cz = (size_t)id[2 * W4 + k] * nxy;
            for (int j = 0; j < S; j++) {
                if (slab && ax == 1 && (id[W4 + j] < lo || id[W4 + j] >= hi)) continue;
                const size_t cyz = cz + (size_t)id[W4 + j] * nx;
                const double wyz = w[2 * W4 + k] * w[W4 + j];
                for (int m = 0; m < ncomp; m++) {
                    cp_real *restrict fm = f[m];
                    for (int i = 0; i < S; i++) {
                        const size_t c = cyz + (size_t)id[i];
                        fm[c] = (cp_real)madd(wv[m][i], wyz, (double)fm[c]);
                    }
                }
            }
        }
    }
}

/* spread ncomp bead values, tile by tile, colour by colour. Below
 * slab_below beads the team spreads by slabs instead (one barrier instead
 * of one per colour), and a lone caller (team = 0) does it all: either way
 * the additions into every cell come in the same order (colours in order,
 * then beads in index order), so the result is the same bit for bit. */
static inline __attribute__((always_inline)) void
spread_tiles(const cp_ib *ib, const double *const *v, cp_real *const *f,
             const int ncomp, const int S, const int team)
{
    if (!team) {
        for (int t = 0; t < ib->ne_start[ib->ncolours]; t++)
            spread_tile(ib, ib->nonempty[t], v, f, ncomp, S, 0, 0, 0, 0);
        return;
    }
    if (ib->nb < ib->slab_below) {
        /* few beads: every thread walks all beads in the one-thread order
         * but adds only into its own slab of planes across slab_axis, so
         * each cell gets the same additions in the same order as from one
         * thread, and the team ends with one barrier, not one per colour */
        size_t s0, s1;
        cp_team_rows((size_t)ib->n[ib->slab_axis], &s0, &s1);
        if (s1 > s0) {
            for (int t = 0; t < ib->ne_start[ib->ncolours]; t++)
                spread_tile(ib, ib->nonempty[t], v, f, ncomp, S, 1, ib->slab_axis,
                            (int)s0, (int)s1);
        }
        cp_team_barrier();
        return;
    }
    for (int col = 0; col < ib->ncolours; col++) {
        /* every thread sees the same lists, so skipping an empty colour is
         * uniform across the team and saves its barrier (sparse beads) */
        if (ib->ne_start[col] == ib->ne_start[col + 1]) continue;
        /* tiles of one colour have disjoint footprints: any thread may take
         * any tile; the order inside a tile is fixed */
#pragma omp for schedule(dynamic, 1)
        for (int t = ib->ne_start[col]; t < ib->ne_start[col + 1]; t++)
            spread_tile(ib, ib->nonempty[t], v, f, ncomp, S, 0, 0, 0, 0);
    }
}

#define CP_IB_INSTANCE(NAME, PHI, S)                                           \
    static void interp1_##NAME(const cp_ib *ib, const cp_real *restrict f,     \
                               double *restrict o, int team, long nsel,        \
                               const long *sel)                                \
    {                                                                          \
        const cp_real *ff[1] = {f};                                            \
        double *oo[1] = {o};                                                   \
        interp_range(ib, ff, oo, 1, S, team, nsel, sel);                       \
    }                                                                          \
    static void interp3_##NAME(const cp_ib *ib, const cp_real *restrict fx,    \
                               const cp_real *restrict fy,                     \
                               const cp_real *restrict fz,                     \
                               double *restrict ox, double *restrict oy,       \
                               double *restrict oz)                            \
    {                                                                          \
        const cp_real *ff[3] = {fx, fy, fz};                                   \
        double *oo[3] = {ox, oy, oz};                                          \
        interp_range(ib, ff, oo, 3, S, 1, 0, NULL);                            \
    }                                                                          \
    static void spread1_##NAME(const cp_ib *ib, const double *restrict v,      \
                               cp_real *restrict f, int team)                  \
    {                                                                          \
        const double *vv[1] = {v};                                             \
        cp_real *ff[1] = {f};                                                  \
        spread_tiles(ib, vv, ff, 1, S, team);                                  \
    }                                                                          \
    static void spread3_##NAME(const cp_ib *ib, const double *restrict vx,     \
                               const double *restrict vy,                      \
                               const double *restrict vz,                      \
                               cp_real *restrict fx, cp_real *restrict fy,     \
                               cp_real *restrict fz, int team)                 \
    {                                                                          \
        const double *vv[3] = {vx, vy, vz};                                    \
        cp_real *ff[3] = {fx, fy, fz};                                         \
        spread_tiles(ib, vv, ff, 3, S, team);                                  \
    }                                                                          \
    static void interp3span_##NAME(const cp_ib *ib, long b0, long b1,          \
                                   const cp_real *restrict fx,                 \
                                   const cp_real *restrict fy,                 \
                                   const cp_real *restrict fz,                 \
                                   double *restrict ox, double *restrict oy,   \
                                   double *restrict oz)                        \
    {                                                                          \
        const cp_real *ff[3] = {fx, fy, fz};                                   \
        double *oo[3] = {ox, oy, oz};                                          \
        for (long b = b0; b < b1; b++) interp_one(ib, b, ff, oo, 3, S);        \
    }                                                                          \
    static void stencilspan_##NAME(cp_ib *ib, long b0, long b1,                \
                                   const double *restrict x,                   \
                                   const double *restrict y,                   \
                                   const double *restrict z)                   \
    {                                                                          \
        const double *pos[3] = {x, y, z};                                      \
        stencil_range(ib, b0, b1, pos, PHI, S);                                \
    }

CP_IB_INSTANCE(peskin4, cp_delta_peskin4, 4)
CP_IB_INSTANCE(roma3, cp_delta_roma3, 3)
CP_IB_INSTANCE(linear2, cp_delta_linear2, 2)

#define CP_IB_OPS(NAME)                                                        \
    {interp1_##NAME, interp3_##NAME, spread1_##NAME, spread3_##NAME,           \
     interp3span_##NAME, stencilspan_##NAME}
static const cp_ib_ops cp_ib_ops_table[3] = {
    CP_IB_OPS(peskin4), CP_IB_OPS(roma3), CP_IB_OPS(linear2)};
static const char *const cp_ib_names[3] = {"peskin4", "roma3", "linear2"};
static const int cp_ib_widths[3] = {4, 3, 2};

/* ---- setup --------------------------------------------------------------- */

cp_status cp_ib_kernel_from_name(const char *name, cp_ib_kernel *k, cp_msg *msg)
{
    if (!name || !*name) { *k = CP_IB_PESKIN4; return CP_OK; }
    for (int i = 0; i < 3; i++)
        if (strcmp(name, cp_ib_names[i]) == 0) { *k = (cp_ib_kernel)i; return CP_OK; }
    return cp_fail(msg, CP_ERR_PARAM,
                   "unknown IB delta kernel '%s'; use peskin4, roma3 or linear2",
                   name);
}

const char *cp_ib_kernel_name(cp_ib_kernel k)
{
    return (unsigned)k < 3 ? cp_ib_names[k] : "unknown";
}

int cp_ib_kernel_width(cp_ib_kernel k) { return (unsigned)k < 3 ? cp_ib_widths[k] : 0; }

void cp_ib_params_default(cp_ib_params *p)
{
    memset(p, 0, sizeof *p);
    p->nx = p->ny = p->nz = 1;
    p->periodic[0] = p->periodic[1] = p->periodic[2] = 1;
    p->kernel = CP_IB_PESKIN4;
    p->max_beads = 1;
    p->tile = 0;
    p->slab_below = -1;
}

void cp_ib_destroy(cp_ib **ibp)
{
    if (!ibp || !*ibp) return;
    cp_ib *ib = *ibp;
    for (int a = 0; a < 3; a++) cp_free(ib->tile_of_cell[a]);
    cp_free(ib->tile_colour);
    cp_free(ib->tile_start);
    cp_free(ib->nonempty);
    cp_free(ib->order);
    cp_free(ib->bead_tile);
    cp_free(ib->idx);
    cp_free(ib->fp_idx);
    cp_free(ib->w);
    cp_free(ib);
    *ibp = NULL;
}

cp_status cp_ib_create(cp_ib **out, const cp_ib_params *p, cp_msg *msg)
{
    *out = NULL;
    const int n[3] = {p->nx, p->ny, p->nz};
    const char *ax = "xyz";
    if ((unsigned)p->kernel > 2)
        return cp_fail(msg, CP_ERR_PARAM, "unknown IB delta kernel %d",
                       (int)p->kernel);
    const int S = cp_ib_widths[p->kernel];
    for (int a = 0; a < 3; a++) {
        if (n[a] < 1 || n[a] > (1 << 20))
            return cp_fail(msg, CP_ERR_PARAM,
                           "IB grid size n%c = %d is outside [1, 2^20]", ax[a], n[a]);
        if (p->periodic[a] != 0 && p->periodic[a] != 1)
            return cp_fail(msg, CP_ERR_PARAM, "periodic[%c] = %d must be 0 or 1",
                           ax[a], p->periodic[a]);
    }
    if (p->max_beads < 0 || p->max_beads > (1L << 30))
        return cp_fail(msg, CP_ERR_PARAM,
                       "IB capacity max_beads = %ld is outside [0, 2^30]",
                       p->max_beads);
    if ((double)n[0] * n[1] * n[2] > (double)INT32_MAX)
        return cp_fail(msg, CP_ERR_PARAM,
                       "IB grid of %.3g cells exceeds the 32-bit index limit",
                       (double)n[0] * n[1] * n[2]);
    int T = p->tile > 0 ? p->tile : 8;
    if (T < S) T = S; /* same-colour tiles must be a full support apart */

    cp_ib *ib = cp_alloc(sizeof *ib);
    if (!ib) return cp_fail(msg, CP_ERR_NOMEM, "cannot allocate the IB object");
    ib->kernel = p->kernel;
    ib->width = S;
    ib->ops = cp_ib_ops_table[p->kernel];
    ib->cap = p->max_beads;
    ib->slab_below = p->slab_below >= 0 ? p->slab_below : 256;
    ib->slab_axis = p->nz > p->ny ? 2 : 1;
    int ok = 1;
    for (int a = 0; a < 3; a++) {
        ib->n[a] = n[a];
        ib->periodic[a] = p->periodic[a];
        /* tiles of at least T cells; on a periodic axis an even count (or
         * one tile), so that alternating colours also differ across the
         * wrap */
        int nt = n[a] / T;
        if (nt < 1) nt = 1;
        if (p->periodic[a] && nt > 1 && nt % 2) nt--;
        ib->ntiles[a] = nt;
        ib->ncol[a] = nt > 1 ? 2 : 1;
        ib->tile_of_cell[a] = cp_alloc((size_t)n[a] * sizeof(int));
        ok = ok && ib->tile_of_cell[a];
        if (ok) /* tile t covers cells [t*n/nt, (t+1)*n/nt): widths >= T */
            for (int t = 0; t < nt; t++)
                for (long c = (long)t * n[a] / nt; c < (long)(t + 1) * n[a] / nt; c++)
                    ib->tile_of_cell[a][c] = t;
    }
    ib->ntile_total = ib->ntiles[0] * ib->ntiles[1] * ib->ntiles[2];
    ib->ncolours = ib->ncol[0] * ib->ncol[1] * ib->ncol[2];
    const size_t nt = (size_t)ib->ntile_total;
    const size_t cap = (size_t)(ib->cap > 0 ? ib->cap : 1);
    ib->tile_colour = cp_alloc(nt * sizeof(int));
    ib->tile_start = cp_alloc((nt + 1) * sizeof(int));
    ib->nonempty = cp_alloc(nt * sizeof(int));
    ib->order = cp_alloc(cap * sizeof(long));
    ib->bead_tile = cp_alloc(cap * sizeof(int));
    ib->idx = cp_alloc(cap * SPB * sizeof(int32_t));
    ib->w = cp_alloc(cap * SPB * sizeof(double));
    ib->fp_idx = cp_alloc(cap * SPB * sizeof(int32_t));
    ok = ok && ib->tile_colour && ib->tile_start && ib->nonempty && ib->order &&
         ib->bead_tile && ib->idx && ib->w && ib->fp_idx;
    if (!ok) {
        cp_ib_destroy(&ib);
        return cp_fail(msg, CP_ERR_NOMEM,
                       "cannot allocate IB buffers for %ld beads (%.3g MB)",
                       p->max_beads,
                       (double)cap * (SPB * 12 + 12) / 1e6);
    }
    for (int tz = 0; tz < ib->ntiles[2]; tz++)
        for (int ty = 0; ty < ib->ntiles[1]; ty++)
            for (int tx = 0; tx < ib->ntiles[0]; tx++) {
                int t = tx + ib->ntiles[0] * (ty + ib->ntiles[1] * tz);
                ib->tile_colour[t] = (tx % ib->ncol[0]) +
                                     ib->ncol[0] * ((ty % ib->ncol[1]) +
                                                    ib->ncol[1] * (tz % ib->ncol[2]));
            }
    ib->status = CP_OK;
    *out = ib;
    return CP_OK;
}

/* ---- per step ------------------------------------------------------------ */

/* Stable counting sort of beads by tile and the per-colour lists of
 * non-empty tiles. Serial: O(nb + ntiles), a few percent of a spread.
 * order[] holds the binned beads tile by tile and then the beads with a
 * non-finite position (zero weights), so that a loop over order[] visits
 * every bead once, in an order that keeps neighbouring beads together. */
static void bin_beads(cp_ib *ib, long nb)
{
    const int nt = ib->ntile_total;
    int *start = ib->tile_start;
    memset(start, 0, (size_t)(nt + 1) * sizeof(int));
    int bad = 0;
    for (long b = 0; b < nb; b++) {
        int t = ib->bead_tile[b];
        if (t < 0) { bad++; continue; }
        start[t + 1]++;
    }
    for (int t = 0; t < nt; t++) start[t + 1] += start[t];
    /* scatter from the back: start[t+1] counts down to the begin of tile t,
     * beads stay in increasing index order; then shift back */
    long tail = nb;
    for (long b = nb - 1; b >= 0; b--) {
        int t = ib->bead_tile[b];
        if (t >= 0) ib->order[--start[t + 1]] = b;
        else ib->order[--tail] = b;
    }
    for (int t = 0; t < nt; t++) start[t] = start[t + 1];
    start[nt] = (int)(nb - bad);
    /* non-empty tiles grouped by colour, ascending within a colour */
    int cnt[9] = {0};
    for (int t = 0; t < nt; t++)
        if (start[t + 1] > start[t]) cnt[ib->tile_colour[t] + 1]++;
    for (int c = 0; c < ib->ncolours; c++) cnt[c + 1] += cnt[c];
    for (int c = 0; c <= ib->ncolours; c++) ib->ne_start[c] = cnt[c];
    for (int t = 0; t < nt; t++)
        if (start[t + 1] > start[t]) ib->nonempty[cnt[ib->tile_colour[t]]++] = t;
    ib->nb = nb;
    ib->status = bad ? CP_ERR_UNSTABLE : CP_OK;
}

cp_status cp_ib_set_positions(cp_ib *ib, long nb, const double *restrict x,
                              const double *restrict y,
                              const double *restrict z)
{
    if (nb < 0 || nb > ib->cap) return CP_ERR_PARAM;
    /* each thread its share of the beads (each bead's stencil depends on
     * that bead only), then one thread bins them */
    size_t b0, b1;
    cp_team_rows((size_t)nb, &b0, &b1);
    ib->ops.stencil_span(ib, (long)b0, (long)b1, x, y, z);
    cp_team_barrier();
#pragma omp single
    bin_beads(ib, nb);
    return ib->status;
}

void cp_ib_interp_vec_span(const cp_ib *ib, long b0, long b1, const cp_real *restrict fx,
                           const cp_real *restrict fy, const cp_real *restrict fz,
                           double *restrict ox, double *restrict oy, double *restrict oz)
{
    ib->ops.interp3_span(ib, b0, b1, fx, fy, fz, ox, oy, oz);
}

void cp_ib_stencil_span(cp_ib *ib, long b0, long b1, const double *restrict x,
                        const double *restrict y, const double *restrict z)
{
    ib->ops.stencil_span(ib, b0, b1, x, y, z);
}

cp_status cp_ib_bin(cp_ib *ib, long nb)
{
    if (nb < 0 || nb > ib->cap) return CP_ERR_PARAM;
    bin_beads(ib, nb);
    return ib->status;
}

long cp_ib_nbeads(const cp_ib *ib) { return ib->nb; }

void cp_ib_footprint_save(cp_ib *ib)
{
    memcpy(ib->fp_idx, ib->idx, (size_t)ib->nb * SPB * sizeof(int32_t));
    ib->fp_nb = ib->nb;
}

void cp_ib_footprint_fill(const cp_ib *ib, cp_real *restrict f, cp_real value)
{
    const int S = ib->width;
    const size_t nx = (size_t)ib->n[0], nxy = nx * (size_t)ib->n[1];
    for (long b = 0; b < ib->fp_nb; b++) {
        const int32_t *id = ib->fp_idx + b * SPB;
        for (int k = 0; k < S; k++)
            for (int j = 0; j < S; j++) {
                const size_t cyz = (size_t)id[2 * W4 + k] * nxy + (size_t)id[W4 + j] * nx;
                for (int i = 0; i < S; i++) f[cyz + (size_t)id[i]] = value;
            }
    }
}

void cp_ib_interp_scalar(const cp_ib *ib, const cp_real *restrict field,
                         double *restrict out)
{
    ib->ops.interp1(ib, field, out, 1, 0, NULL);
}

void cp_ib_interp_scalar_some(const cp_ib *ib, const cp_real *restrict field, long n,
                              const long *beads, double *restrict out)
{
    ib->ops.interp1(ib, field, out, 1, n, beads);
}

void cp_ib_interp_scalar_some_alone(const cp_ib *ib, const cp_real *restrict field,
                                    long n, const long *beads, double *restrict out)
{
    ib->ops.interp1(ib, field, out, 0, n, beads);
}

void cp_ib_interp_vec(const cp_ib *ib, const cp_real *restrict fx,
                      const cp_real *restrict fy, const cp_real *restrict fz,
                      double *restrict ox, double *restrict oy,
                      double *restrict oz)
{
    ib->ops.interp3(ib, fx, fy, fz, ox, oy, oz);
}

void cp_ib_spread_scalar(const cp_ib *ib, const double *restrict val,
                         cp_real *restrict field)
{
    ib->ops.spread1(ib, val, field, 1);
}

void cp_ib_spread_scalar_alone(const cp_ib *ib, const double *restrict val,
                               cp_real *restrict field)
{
    ib->ops.spread1(ib, val, field, 0);
}

void cp_ib_spread_vec(const cp_ib *ib, const double *restrict vx,
                      const double *restrict vy, const double *restrict vz,
                      cp_real *restrict fx, cp_real *restrict fy,
                      cp_real *restrict fz)
{
    ib->ops.spread3(ib, vx, vy, vz, fx, fy, fz, 1);
}

void cp_ib_spread_vec_alone(const cp_ib *ib, const double *restrict vx,
                            const double *restrict vy, const double *restrict vz,
                            cp_real *restrict fx, cp_real *restrict fy,
                            cp_real *restrict fz)
{
    ib->ops.spread3(ib, vx, vy, vz, fx, fy, fz, 0);
}

void cp_ib_tiling(const cp_ib *ib, int ntiles[3], int *ncolours)
{
    for (int a = 0; a < 3; a++) ntiles[a] = ib->ntiles[a];
    *ncolours = ib->ncolours;
}

double cp_ib_bytes_per_bead(const cp_ib *ib, int spread)
{
    const double S = ib->width;
    const double cells = S * S * S * 3.0 * sizeof(cp_real) * (spread ? 2.0 : 1.0);
    return cells + SPB * (sizeof(int32_t) + sizeof(double)) + 3.0 * sizeof(double);
}
