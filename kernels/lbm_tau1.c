/* lbm_tau1.c — BGK tau = 1 kept as moments; the contract is in lbm_tau1.h.
 *
 * The post-collision population of direction k at a cell is that of
 * lbm_collide.h at w+ = w- = 1 (there the pre-collision populations are
 * multiplied by (1 - w)/2 = 0), regrouped by pair P of k (its odd member,
 * c_P = +/- c_k; sg = +1 for the odd member, -1 for the even one):
 *     f*_k = W (E_P + sg D_P),    f*_0 = W0 base,
 *     base = (drho - rho 1.5 u.u) - 0.5 (3 u.F)
 *     E_P  = base + 4.5 (c_P.u)(c_P.V),  V = rho u + F
 *     D_P  = c_P.A,                      A = 3 rho u + 1.5 F
 * (W E_P is lbm_collide.h's even part sp, W D_P its odd part dm). Pass 1
 * stores per cell what the 18 links need, so that a link costs 2 or 3 loads:
 *     axis a:          E = B_a = base + 4.5 u_a V_a,       D = A_a
 *     diagonal a + s b: E = G^s_ab = B_a + B_b - base + s 4.5 (u_a V_b + u_b V_a),
 *                       D = A_a + s A_b
 * (13 fields; the first version recomputed E and D from rho, u, F and base
 * at every link: 96 loads a cell instead of 49, 1.5x slower, perf/RESULTS.md).
 */
#include "lbm_tau1.h"

#include <math.h>
#include <string.h>

typedef cp_real cp_r;

static void tau1_links(cp_tau1 *t);

cp_status cp_tau1_check(const cp_lbm_params *p, cp_msg *msg)
{
    const double magic = p->magic > 0 ? p->magic : 3.0 / 16.0;
    const int bgk = p->collision == CP_COLLIDE_BGK;
    const int trt_as_bgk = p->collision == CP_COLLIDE_TRT && magic == 0.25;
    if (p->tau != 1.0 || !(bgk || trt_as_bgk))
        return cp_fail(msg, CP_ERR_PARAM,
                       "the tau = 1 moment kernel needs BGK (or TRT with Lambda = 1/4) at "
                       "tau = 1 exactly; got %s, tau = %.17g",
                       bgk ? "BGK" : (p->collision == CP_COLLIDE_TRT ? "TRT" : "another collision"),
                       p->tau);
    return CP_OK;
}

static void thread_rows(const cp_lbm *l, size_t *r0, size_t *r1)
{
    cp_team_rows((size_t)l->ny * l->nz, r0, r1);
}

size_t cp_tau1_bytes(size_t ncells)
{
    return (8 + CP_TAU1_NAUX) * (ncells * sizeof(cp_real) + CP_ALIGN);
}

void cp_tau1_destroy(cp_tau1 **tp)
{
    if (!tp || !*tp) return;
    cp_tau1 *t = *tp;
    for (int b = 0; b < 2; b++)
        for (int k = 0; k < 4; k++) cp_free(t->state[b][k]);
    for (int f = 0; f < CP_TAU1_NAUX; f++) cp_free(t->aux[f]);
    cp_free(t);
    *tp = NULL;
}

cp_status cp_tau1_create(cp_tau1 **out, cp_lbm *l, cp_msg *msg)
{
    *out = NULL;
    if (!l) return cp_fail(msg, CP_ERR_PARAM, "the moment kernel needs a lattice");
    cp_lbm_params p;
    cp_lbm_params_default(&p);
    p.tau = l->tau;
    p.collision = l->collision;
    p.magic = l->magic;
    CP_TRY(cp_tau1_check(&p, msg));
    cp_tau1 *t = cp_alloc(sizeof *t);
    if (!t) return cp_fail(msg, CP_ERR_NOMEM, "cannot allocate the moment kernel");
    t->lbm = l;
    const size_t nb = l->ncells * sizeof(cp_real);
    int ok = 1;
    for (int b = 0; b < 2; b++)
        for (int k = 0; k < 4; k++) ok &= (t->state[b][k] = cp_alloc(nb)) != NULL;
    for (int f = 0; f < CP_TAU1_NAUX; f++) ok &= (t->aux[f] = cp_alloc(nb)) != NULL;
    if (!ok) {
        cp_tau1_destroy(&t);
        return cp_fail(msg, CP_ERR_NOMEM,
                       "cannot allocate %zu bytes of moment state for a %dx%dx%d lattice",
                       cp_tau1_bytes(l->ncells), l->nx, l->ny, l->nz);
    }
    /* first touch with the sweeps' row partition (see lbm.c) */
#pragma omp parallel
    {
        size_t r0, r1;
        thread_rows(l, &r0, &r1);
        size_t c0 = r0 * (size_t)l->nx, n = (r1 - r0) * (size_t)l->nx;
        for (int b = 0; b < 2; b++)
            for (int k = 0; k < 4; k++) memset(t->state[b][k] + c0, 0, n * sizeof(cp_real));
        for (int f = 0; f < CP_TAU1_NAUX; f++) memset(t->aux[f] + c0, 0, n * sizeof(cp_real));
    }
    tau1_links(t);
    cp_tau1_load(t);
    *out = t;
    return CP_OK;
}

/* Moments of 19 populations, summed as lbm_collide.h sums them: pair sums
 * and differences, then drho = g0 + sum s, j = sum c d. */
#define CP_TAU1_SUMS(g, drho, jx, jy, jz)                                      \
    cp_r drho = g[0], jx = 0, jy = 0, jz = 0;                                  \
    {                                                                          \
        cp_r s_[CP_Q], d_[CP_Q];                                               \
        CP_D3Q19_LIST(CP_TAU1_X_SD)                                            \
        CP_D3Q19_LIST(CP_TAU1_X_MOM)                                           \
    }
#define CP_TAU1_X_SD(i, o, cx, cy, cz, w)                                      \
    if ((i) & 1) {                                                             \
        s_[i] = g[i] + g[o];                                                   \
        d_[i] = g[i] - g[o];                                                   \
    }
#define CP_TAU1_X_MOM_(i, o, cx, cy, cz, w, drho, jx, jy, jz)                  \
    if ((i) & 1) {                                                             \
        drho += s_[i];                                                         \
        if (cx) jx += (cp_r)(cx) * d_[i];                                      \
        if (cy) jy += (cp_r)(cy) * d_[i];                                      \
        if (cz) jz += (cp_r)(cz) * d_[i];                                      \
    }

void cp_tau1_load(cp_tau1 *t)
{
    const cp_lbm *l = t->lbm;
    cp_real *const *m = t->state[l->step & 1];
#pragma omp parallel
    {
        size_t r0, r1;
        thread_rows(l, &r0, &r1);
        for (size_t c = r0 * (size_t)l->nx; c < r1 * (size_t)l->nx; c++) {
            double gd[CP_Q];
            cp_lbm_get_cell(l, c, gd);
            cp_r g[CP_Q];
            for (int i = 0; i < CP_Q; i++) g[i] = (cp_r)gd[i];
#define CP_TAU1_X_MOM(i, o, cx, cy, cz, w) CP_TAU1_X_MOM_(i, o, cx, cy, cz, w, dr, jx, jy, jz)
            CP_TAU1_SUMS(g, dr, jx, jy, jz)
#undef CP_TAU1_X_MOM
            m[0][c] = dr;
            m[1][c] = jx;
            m[2][c] = jy;
            m[3][c] = jz;
        }
    }
}

/* ---- pass 1: rho, u with this step's force; the equilibrium scalar ----- */

static inline __attribute__((always_inline)) void
pass_local(cp_tau1 *t, int parity, size_t c0, size_t c1, const int ff)
{
    cp_lbm *l = t->lbm;
    const cp_real *restrict Da = t->state[parity & 1][0], *restrict Jxa = t->state[parity & 1][1],
                            *restrict Jya = t->state[parity & 1][2],
                            *restrict Jza = t->state[parity & 1][3];
    const cp_real *restrict fxa = l->fx, *restrict fya = l->fy, *restrict fza = l->fz;
    cp_real *restrict rhoa = l->rho, *restrict uxa = l->ux, *restrict uya = l->uy,
                      *restrict uza = l->uz;
    cp_real *restrict Bx = t->aux[0], *restrict By = t->aux[1], *restrict Bz = t->aux[2],
                      *restrict Ax = t->aux[3], *restrict Ay = t->aux[4], *restrict Az = t->aux[5],
                      *restrict Gxyp = t->aux[6], *restrict Gxym = t->aux[7],
                      *restrict Gxzp = t->aux[8], *restrict Gxzm = t->aux[9],
                      *restrict Gyzp = t->aux[10], *restrict Gyzm = t->aux[11],
                      *restrict Ba = t->aux[12];
    const cp_r bfx = (cp_r)l->body_force[0], bfy = (cp_r)l->body_force[1],
               bfz = (cp_r)l->body_force[2];
    const cp_r h = (cp_r)4.5;
#pragma GCC ivdep
    for (size_t c = c0; c < c1; c++) {
        const cp_r Fx = ff ? fxa[c] : bfx, Fy = ff ? fya[c] : bfy, Fz = ff ? fza[c] : bfz;
        const cp_r drho = Da[c];
        const cp_r rho = (cp_r)1 + drho;
        const cp_r inv = (cp_r)1 / rho;
        const cp_r ux = (Jxa[c] + (cp_r)0.5 * Fx) * inv;
        const cp_r uy = (Jya[c] + (cp_r)0.5 * Fy) * inv;
        const cp_r uz = (Jza[c] + (cp_r)0.5 * Fz) * inv;
        const cp_r usq15 = (cp_r)1.5 * (ux * ux + uy * uy + uz * uz);
        const cp_r uF3 = (cp_r)3 * (ux * Fx + uy * Fy + uz * Fz);
        rhoa[c] = rho;
        uxa[c] = ux;
        uya[c] = uy;
        uza[c] = uz;
        const cp_r base = (drho - rho * usq15) - (cp_r)0.5 * uF3;
        /* V = rho u + F, A = 3 rho u + 3/2 F */
        const cp_r Vx = rho * ux + Fx, Vy = rho * uy + Fy, Vz = rho * uz + Fz;
        const cp_r bx = base + h * ux * Vx, by = base + h * uy * Vy, bz = base + h * uz * Vz;
        const cp_r qxy = h * (ux * Vy + uy * Vx), qxz = h * (ux * Vz + uz * Vx),
                   qyz = h * (uy * Vz + uz * Vy);
        Ba[c] = base;
        Bx[c] = bx;
        By[c] = by;
        Bz[c] = bz;
        Ax[c] = (cp_r)3 * rho * ux + (cp_r)1.5 * Fx;
        Ay[c] = (cp_r)3 * rho * uy + (cp_r)1.5 * Fy;
        Az[c] = (cp_r)3 * rho * uz + (cp_r)1.5 * Fz;
        Gxyp[c] = (bx + by - base) + qxy;
        Gxym[c] = (bx + by - base) - qxy;
        Gxzp[c] = (bx + bz - base) + qxz;
        Gxzm[c] = (bx + bz - base) - qxz;
        Gyzp[c] = (by + bz - base) + qyz;
        Gyzm[c] = (by + bz - base) - qyz;
    }
}

/* ---- pass 2: gather the streamed populations, sum the new moments ------ */

/* The 19 populations arriving at cell c: direction k comes from cell
 * c + off[k] as W (E_P + sg[k] D_P) there, P the pair of k (sg = +1 for the
 * odd member, -1 for the even one; flipped with off = 0 for a link into a
 * wall). E_P, D_P come from pass 1's fields: axis a: E = B_a, D = A_a;
 * diagonal e_a + s e_b: E = G^s_ab, D = A_a + s A_b. */
static inline __attribute__((always_inline)) void
gather_cell(const cp_real *const *restrict aux, size_t c, const ptrdiff_t *restrict off,
            const cp_r *restrict sg, cp_real *restrict Do, cp_real *restrict Jxo,
            cp_real *restrict Jyo, cp_real *restrict Jzo)
{
    const cp_r W1 = (cp_r)CP_W1, W2 = (cp_r)CP_W2;
    cp_r g[CP_Q];
    g[0] = (cp_r)CP_W0 * aux[12][c];
#define CP_X_GATHER(k, o, cx, cy, cz, w)                                       \
    if (k) {                                                                   \
        /* pair P: the odd member's velocity; its first nonzero component  \
         * is +1 (d3q19.h) */                                                  \
        const int px = (k) & 1 ? (cx) : -(cx), py = (k) & 1 ? (cy) : -(cy),    \
                  pz = (k) & 1 ? (cz) : -(cz);                                 \
        const int nnz = (px != 0) + (py != 0) + (pz != 0);                     \
        const int ia = px ? 0 : (py ? 1 : 2), ib = px ? (py ? 1 : 2) : 2;      \
        const int sb = ib == 1 ? py : pz;                                      \
        const size_t q = (size_t)((ptrdiff_t)c + off[k]);                      \
        if (nnz == 1) {                                                        \
            g[k] = W1 * (aux[ia][q] + sg[k] * aux[3 + ia][q]);                 \
        } else {                                                               \
            const int ig = 6 + 2 * (ia + ib - 1) + (sb < 0);                   \
            const cp_r D = sb > 0 ? aux[3 + ia][q] + aux[3 + ib][q]            \
                                  : aux[3 + ia][q] - aux[3 + ib][q];           \
            g[k] = W2 * (aux[ig][q] + sg[k] * D);                              \
        }                                                                      \
    }
    CP_D3Q19_LIST(CP_X_GATHER)
#undef CP_X_GATHER
#define CP_TAU1_X_MOM(i, o, cx, cy, cz, w) CP_TAU1_X_MOM_(i, o, cx, cy, cz, w, dr, jx, jy, jz)
    CP_TAU1_SUMS(g, dr, jx, jy, jz)
#undef CP_TAU1_X_MOM
    Do[c] = dr;
    Jxo[c] = jx;
    Jyo[c] = jy;
    Jzo[c] = jz;
}

static inline int wrap(int v, int n, int periodic)
{
    if (v >= 0 && v < n) return v;
    if (!periodic) return -1;
    return v < 0 ? v + n : v - n;
}

/* Where direction k at (x, y, z) comes from (offset from the cell) and with
 * which sign (see gather_cell). */
static void link_of(const cp_lbm *l, int x, int y, int z, ptrdiff_t off[CP_Q], cp_r sg[CP_Q])
{
    const ptrdiff_t c = (ptrdiff_t)x + (ptrdiff_t)l->nx * ((ptrdiff_t)y + (ptrdiff_t)l->ny * z);
    off[0] = 0;
    sg[0] = 1;
    for (int k = 1; k < CP_Q; k++) {
        const cp_r natural = (k & 1) ? (cp_r)1 : (cp_r)-1;
        int sx = wrap(x - cp_d3q19_cx[k], l->nx, l->periodic[0]);
        int sy = wrap(y - cp_d3q19_cy[k], l->ny, l->periodic[1]);
        int sz = wrap(z - cp_d3q19_cz[k], l->nz, l->periodic[2]);
        if (sx < 0 || sy < 0 || sz < 0) {
            off[k] = 0; /* bounce-back: this cell's opposite population */
            sg[k] = -natural;
        } else {
            off[k] = (ptrdiff_t)sx + (ptrdiff_t)l->nx * ((ptrdiff_t)sy + (ptrdiff_t)l->ny * sz) - c;
            sg[k] = natural;
        }
    }
}

/* Class of coordinate v on an axis of n cells: 0 first, 1 interior, 2 last
 * (a 1-cell axis is class 0, whose links wrap or bounce on both sides). */
static inline int axis_class(int v, int n) { return v == 0 ? 0 : (v == n - 1 ? 2 : 1); }

static void tau1_links(cp_tau1 *t)
{
    const cp_lbm *l = t->lbm;
    const int n[3] = {l->nx, l->ny, l->nz};
    for (int a = 0; a < 27; a++) {
        const int cls[3] = {a % 3, a / 3 % 3, a / 9};
        int v[3], ok = 1;
        for (int d = 0; d < 3; d++) {
            v[d] = cls[d] == 0 ? 0 : (cls[d] == 1 ? 1 : n[d] - 1);
            /* a class that no cell of this axis has */
            if ((cls[d] == 1 && n[d] < 3) || (cls[d] == 2 && n[d] < 2)) ok = 0;
        }
        if (ok) link_of(l, v[0], v[1], v[2], t->off[a], t->sg[a]);
    }
}

static inline __attribute__((always_inline)) void
pass_gather(cp_tau1 *t, int parity, size_t r0, size_t r1, const int ff)
{
    const cp_lbm *l = t->lbm;
    const int nx = l->nx, ny = l->ny, nz = l->nz;
    cp_real *const *o = t->state[(parity + 1) & 1];
    cp_real *restrict Do = o[0], *restrict Jxo = o[1], *restrict Jyo = o[2],
                      *restrict Jzo = o[3];
    const cp_real *const *restrict aux = (const cp_real *const *)t->aux;
#define CP_ROW_CLASS(r)                                                        \
    (3 * axis_class((int)((r) % (size_t)ny), ny) + 9 * axis_class((int)((r) / (size_t)ny), nz))
    for (size_t r = r0; r < r1;) {
        /* a run [r, e) of consecutive rows of one (y, z) class */
        const int yz = CP_ROW_CLASS(r);
        size_t e = r + 1;
        while (e < r1 && CP_ROW_CLASS(e) == yz) e++;
        if (nx >= 3) {
            /* interior cells x in [1, nx - 1) of every row of the run share
             * one table of links. One loop covers them all, and also the
             * row ends between two rows of the run, with the wrong links
             * (their neighbours across x are in the adjacent row, which the
             * run holds, so every read stays inside the arrays); those ends
             * are recomputed below with their own links. */
            const ptrdiff_t *restrict off = t->off[yz + 1];
            const cp_r *restrict sg = t->sg[yz + 1];
#pragma GCC ivdep
            for (size_t c = r * (size_t)nx + 1; c < e * (size_t)nx - 1; c++)
                gather_cell(aux, c, off, sg, Do, Jxo, Jyo, Jzo);
        }
        /* the row ends: wrap or wall in x */
        for (; r < e; r++) {
            const size_t row = r * (size_t)nx;
            gather_cell(aux, row, t->off[yz], t->sg[yz], Do, Jxo, Jyo, Jzo);
            if (nx >= 2)
                gather_cell(aux, row + (size_t)nx - 1, t->off[yz + 2], t->sg[yz + 2], Do, Jxo,
                            Jyo, Jzo);
        }
    }
#undef CP_ROW_CLASS
}

static void local_0(cp_tau1 *t, int p, size_t a, size_t b) { pass_local(t, p, a, b, 0); }
static void local_1(cp_tau1 *t, int p, size_t a, size_t b) { pass_local(t, p, a, b, 1); }
static void gather_all(cp_tau1 *t, int p, size_t a, size_t b) { pass_gather(t, p, a, b, 1); }

void cp_tau1_sweep(cp_tau1 *t, int parity)
{
    const cp_lbm *l = t->lbm;
    size_t r0, r1;
    thread_rows(l, &r0, &r1);
    const int ff = l->use_force_field ? 1 : 0;
    (ff ? local_1 : local_0)(t, parity, r0 * (size_t)l->nx, r1 * (size_t)l->nx);
    cp_team_barrier(); /* pass 2 reads the neighbours' rows */
    gather_all(t, parity, r0, r1);
    cp_team_barrier();
}

void cp_tau1_run(cp_tau1 *t, long nsteps)
{
    cp_lbm *l = t->lbm;
    const long s0 = l->step;
#pragma omp parallel
    {
        for (long s = 0; s < nsteps; s++) cp_tau1_sweep(t, (int)((s0 + s) & 1));
    }
    l->step = s0 + nsteps;
}

void cp_tau1_get_cell(const cp_tau1 *t, size_t c, double m[4])
{
    cp_real *const *s = t->state[t->lbm->step & 1];
    for (int k = 0; k < 4; k++) m[k] = s[k][c];
}

double cp_tau1_mass(const cp_tau1 *t)
{
    const cp_lbm *l = t->lbm;
    const cp_real *d = t->state[l->step & 1][0];
    double total = 0;
    for (size_t r = 0; r < (size_t)l->ny * l->nz; r++) {
        double row = 0;
        for (size_t c = r * l->nx; c < (r + 1) * l->nx; c++) row += 1.0 + (double)d[c];
        total += row;
    }
    return total;
}

double cp_tau1_bytes_per_update(const cp_tau1 *t)
{
    /* pass 1: drho, j (+ F) in, rho, u and the combinations out; pass 2:
     * the combinations in, drho, j out */
    double v = 4 + 4 + CP_TAU1_NAUX + CP_TAU1_NAUX + 4;
    if (t->lbm->use_force_field) v += 3;
    return v * sizeof(cp_real);
}
