/* rft.c — clamped-free elastic filament with resistive-force drag.
 * Equations and the derivation of the tension equation: RFT.md. */
#include "rft.h"
#include "band.h"

#include <math.h>
#include <string.h>

/* Interleaved xyz unknowns of points 1..n-1 couple to points i-2..i+2 (ghosts
 * folded in), so |row - column| <= 3*2 + 2. */
#define RFT_KL 8
#define RFT_KU 8
/* a length error this large means the step blew up (100x the 1e-4 the
 * scheme holds in large deflections, RFT.md) */
#define RFT_LENGTH_FAIL 1e-2

struct cp_rft {
    int n;
    double L, B, M0, zeta, alpha, dt, ds;
    double anchor[3];
    cp_rft_flow_fn flow;
    void *flow_ctx;
    double t;
    long step;
    int have_prev; /* 1: xprev holds the previous step (BDF2 possible)   */
    int failed;    /* 1: a step blew up; the state is frozen            */
    int corrector; /* corrector passes per step                           */
    double *x, *xprev, *xs;   /* 3n: current, previous, extrapolated     */
    double *ext;              /* 3(n+3): xs with ghosts at -1, n, n+1    */
    double *u;                /* 3n: flow at xs                          */
    double *tn, *th;          /* n: nodal tension, T at i + 1/2          */
    double *lam;              /* 9n: M0 [I + (zeta-1) t t] per point     */
    double *v0, *seg;         /* 3n: tension-free velocity, segments     */
    double *ab, *b;           /* band matrix / rhs of the position solve */
    double *abt, *bt;         /* tridiagonal tension system              */
    int *piv, *pivt;
};

void cp_rft_params_default(cp_rft_params *p)
{
    memset(p, 0, sizeof *p);
    /* 41 points: the first-mode rate is within 0.1 % and the
     * Euler-Bernoulli tip within 0.1 % (tests/rft), and the cost is
     * negligible next to one LBM step. */
    p->n = 41;
    p->length = 1.0;
    p->bending = 1.0;
    p->mobility = 1.0;
    p->zeta = 2.0;
    p->alpha = 1e4;
    p->dt = 0.0;
}

double cp_rft_mobility(double eta, double eps)
{
    return log(M_E / (eps * eps)) / (8.0 * M_PI * eta);
}

static int pos_finite(double v) { return isfinite(v) && v > 0.0; }

cp_status cp_rft_params_si(cp_rft_params *p, double L, double B, double eta,
                           double eps, cp_msg *msg)
{
    if (!pos_finite(L)) return cp_fail(msg, CP_ERR_PARAM, "rft: length L = %g m must be positive and finite", L);
    if (!pos_finite(B)) return cp_fail(msg, CP_ERR_PARAM, "rft: bending stiffness B = %g N m^2 must be positive and finite", B);
    if (!pos_finite(eta)) return cp_fail(msg, CP_ERR_PARAM, "rft: viscosity eta = %g Pa s must be positive and finite", eta);
    if (!(eps > 0.0 && eps < 1.0))
        return cp_fail(msg, CP_ERR_PARAM, "rft: aspect ratio eps = a/L = %g must lie in (0, 1) (slender body)", eps);
    p->length = L;
    p->bending = B;
    p->mobility = cp_rft_mobility(eta, eps);
    return CP_OK;
}

cp_status cp_rft_params_dimensionless(cp_rft_params *p, double eta_tilde, cp_msg *msg)
{
    if (!pos_finite(eta_tilde))
        return cp_fail(msg, CP_ERR_PARAM, "rft: eta~ = gamma_dot L^4/(M0 B) = %g must be positive and finite", eta_tilde);
    p->length = 1.0;
    p->bending = 1.0;
    p->mobility = 1.0 / eta_tilde;
    return CP_OK;
}

double cp_rft_elastic_time(const cp_rft_params *p)
{
    double L2 = p->length * p->length;
    return L2 * L2 / (p->mobility * p->bending);
}

double cp_rft_dt_max(const cp_rft_params *p)
{
    /* Linearised, the length error e = |X_s|^2 - 1 obeys de/dt = -2 a e with
     * a = alpha M0 B / L^4 evaluated at the extrapolated state; BDF2 with
     * that extrapolation is stable for 2 a dt < 4/3 (RFT.md). */
    if (p->alpha <= 0.0) return INFINITY;
    return 2.0 / (3.0 * p->alpha / cp_rft_elastic_time(p));
}

static cp_status check_params(const cp_rft_params *p, double *dt, cp_msg *msg)
{
    if (p->n < CP_RFT_N_MIN || p->n > CP_RFT_N_MAX)
        return cp_fail(msg, CP_ERR_PARAM, "rft: n = %d points; need %d <= n <= %d", p->n, CP_RFT_N_MIN,
                       CP_RFT_N_MAX);
    if (!pos_finite(p->length)) return cp_fail(msg, CP_ERR_PARAM, "rft: length L = %g must be positive and finite", p->length);
    if (!pos_finite(p->bending)) return cp_fail(msg, CP_ERR_PARAM, "rft: bending stiffness B = %g must be positive and finite", p->bending);
    if (!pos_finite(p->mobility)) return cp_fail(msg, CP_ERR_PARAM, "rft: mobility M0 = %g must be positive and finite", p->mobility);
    if (!pos_finite(p->zeta)) return cp_fail(msg, CP_ERR_PARAM, "rft: mobility ratio zeta = %g must be positive and finite", p->zeta);
    if (!(isfinite(p->alpha) && p->alpha >= 0.0))
        return cp_fail(msg, CP_ERR_PARAM, "rft: length penalty alpha = %g must be >= 0 and finite", p->alpha);
    for (int c = 0; c < 3; ++c)
        if (!isfinite(p->anchor[c])) return cp_fail(msg, CP_ERR_PARAM, "rft: anchor[%d] = %g is not finite", c, p->anchor[c]);
    const double dtmax = cp_rft_dt_max(p);
    double d = p->dt;
    if (d == 0.0) {
        if (!isfinite(dtmax))
            return cp_fail(msg, CP_ERR_PARAM, "rft: dt = 0 (auto) needs alpha > 0; with alpha = 0 give dt explicitly");
        d = 0.5 * dtmax;
    }
    if (!pos_finite(d)) return cp_fail(msg, CP_ERR_PARAM, "rft: time step dt = %g must be positive and finite", d);
    if (d > dtmax)
        return cp_fail(msg, CP_ERR_UNSTABLE,
                       "rft: dt = %g exceeds the largest stable step %g of the explicit length penalty "
                       "(2/(3 alpha M0 B/L^4), alpha = %g, elastic time L^4/(M0 B) = %g); lower dt or alpha",
                       d, dtmax, p->alpha, cp_rft_elastic_time(p));
    *dt = d;
    return CP_OK;
}

void cp_rft_destroy(cp_rft **r)
{
    if (!r || !*r) return;
    cp_rft *f = *r;
    cp_free(f->x); cp_free(f->xprev); cp_free(f->xs); cp_free(f->ext);
    cp_free(f->u); cp_free(f->tn); cp_free(f->th);
    cp_free(f->lam); cp_free(f->v0); cp_free(f->seg);
    cp_free(f->ab); cp_free(f->b); cp_free(f->abt); cp_free(f->bt);
    cp_free(f->piv); cp_free(f->pivt);
    cp_free(f);
    *r = NULL;
}

cp_status cp_rft_create(cp_rft **out, const cp_rft_params *p, cp_msg *msg)
{
    *out = NULL;
    double dt = 0.0;
    CP_TRY(check_params(p, &dt, msg));
    cp_rft *f = cp_alloc(sizeof *f);
    if (!f) return cp_fail(msg, CP_ERR_NOMEM, "rft: out of memory for the solver object");
    const int n = p->n;
    const size_t n3 = 3 * (size_t)n, m = 3 * (size_t)(n - 1);
    f->n = n;
    f->L = p->length; f->B = p->bending; f->M0 = p->mobility;
    f->zeta = p->zeta; f->alpha = p->alpha; f->dt = dt;
    f->ds = p->length / (n - 1);
    memcpy(f->anchor, p->anchor, sizeof f->anchor);
    f->flow = p->flow; f->flow_ctx = p->flow_ctx;
    f->corrector = p->corrector;
    f->x = cp_alloc(n3 * sizeof(double));
    f->xprev = cp_alloc(n3 * sizeof(double));
    f->xs = cp_alloc(n3 * sizeof(double));
    f->ext = cp_alloc(3 * ((size_t)n + 3) * sizeof(double));
    f->u = cp_alloc(n3 * sizeof(double));
    f->tn = cp_alloc((size_t)n * sizeof(double));
    f->th = cp_alloc((size_t)n * sizeof(double));
    f->lam = cp_alloc(9 * (size_t)n * sizeof(double));
    f->v0 = cp_alloc(n3 * sizeof(double));
    f->seg = cp_alloc(n3 * sizeof(double));
    f->ab = cp_alloc(m * (size_t)cp_band_ld(RFT_KL, RFT_KU) * sizeof(double));
    f->b = cp_alloc(m * sizeof(double));
    f->abt = cp_alloc((size_t)n * (size_t)cp_band_ld(1, 1) * sizeof(double));
    f->bt = cp_alloc((size_t)n * sizeof(double));
    f->piv = cp_alloc(m * sizeof(int));
    f->pivt = cp_alloc((size_t)n * sizeof(int));
    if (!f->x || !f->xprev || !f->xs || !f->ext || !f->u || !f->tn || !f->th || !f->lam || !f->v0 || !f->seg ||
        !f->ab || !f->b || !f->abt || !f->bt || !f->piv || !f->pivt) {
        cp_rft_destroy(&f);
        return cp_fail(msg, CP_ERR_NOMEM, "rft: out of memory for n = %d points", n);
    }
    for (int i = 0; i < n; ++i) {
        f->x[3 * i + 0] = f->anchor[0];
        f->x[3 * i + 1] = f->anchor[1];
        f->x[3 * i + 2] = f->anchor[2] + i * f->ds;
    }
    *out = f;
    return CP_OK;
}

double cp_rft_length(const cp_rft *r)
{
    double len = 0.0;
    for (int i = 0; i + 1 < r->n; ++i) {
        const double *a = r->x + 3 * i, *b = a + 3;
        len += sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                    (b[2] - a[2]) * (b[2] - a[2]));
    }
    return len;
}

cp_status cp_rft_set_shape(cp_rft *r, const double *x, cp_msg *msg)
{
    for (int k = 0; k < 3 * r->n; ++k)
        if (!isfinite(x[k])) return cp_fail(msg, CP_ERR_PARAM, "rft: shape value %d = %g is not finite", k, x[k]);
    for (int c = 0; c < 3; ++c)
        if (fabs(x[c] - r->anchor[c]) > 1e-12 * r->L)
            return cp_fail(msg, CP_ERR_PARAM, "rft: shape point 0 component %d = %.17g is not the anchor %.17g", c, x[c], r->anchor[c]);
    double *save = r->x;
    r->x = (double *)x; /* cp_rft_length only reads */
    double len = cp_rft_length(r);
    r->x = save;
    if (!(fabs(len / r->L - 1.0) <= 1e-2))
        return cp_fail(msg, CP_ERR_PARAM, "rft: shape length %.6g differs from L = %.6g by more than 1 %%", len, r->L);
    memcpy(r->x, x, 3 * (size_t)r->n * sizeof(double));
    r->have_prev = 0;
    r->failed = 0;
    return CP_OK;
}

void cp_rft_set_flow(cp_rft *r, cp_rft_flow_fn flow, void *ctx)
{
    r->flow = flow;
    r->flow_ctx = ctx;
}

static inline double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Lambda_i = M0 [I + (zeta - 1) t t] at every point, t the unit central
 * tangent of the extrapolated shape (ghosts in ext); point 0 unused. */
static void mobility_tensors(cp_rft *r)
{
    const double *e = r->ext + 3;
    const double zm1 = r->zeta - 1.0;
    for (int i = 1; i < r->n; ++i) {
        double t[3];
        for (int c = 0; c < 3; ++c) t[c] = e[3 * (i + 1) + c] - e[3 * (i - 1) + c];
        const double tt = sqrt(dot3(t, t));
        for (int c = 0; c < 3; ++c) t[c] /= tt;
        double *lam = r->lam + 9 * i;
        for (int c = 0; c < 3; ++c)
            for (int d = 0; d < 3; ++d) lam[3 * c + d] = r->M0 * ((c == d) + zm1 * t[c] * t[d]);
    }
}

static inline void matvec3(const double *restrict A, const double *restrict v, double *restrict out)
{
    for (int c = 0; c < 3; ++c) out[c] = A[3 * c] * v[0] + A[3 * c + 1] * v[1] + A[3 * c + 2] * v[2];
}

/* Tension: eq (13) derived on the discrete system (RFT.md). Unknowns are the
 * segment tensions tau_k = T(s_k + ds/2), k = 0 .. n-2 (tau_{n-1} = -tau_{n-2}
 * puts T = 0 at s = L). With D_k = X_{k+1} - X_k and the point velocities
 *   V_i = U_i + Lambda_i [-B D4X_i + (tau_i D_i - tau_{i-1} D_{i-1}) / ds^2],
 *   V_0 = 0 (clamp),
 * every segment obeys the penalised inextensibility condition
 *   D_k . (V_{k+1} - V_k) = alpha_r (ds^2 - |D_k|^2),  alpha_r = alpha M0 B / L^4,
 * the discrete form of X_s . X_st = alpha_r (1 - |X_s|^2) behind eq (13).
 * Tridiagonal in tau; all geometry from the extrapolated shape. */
static cp_status solve_tension(cp_rft *r, cp_msg *msg)
{
    const int n = r->n, m = n - 1;
    const double ds = r->ds, ds2 = ds * ds, ds4 = ds2 * ds2;
    const double L2 = r->L * r->L, ar = r->alpha * r->M0 * r->B / (L2 * L2);
    const double *e = r->ext + 3; /* e + 3j: point j, j = -1 .. n+1 */
    const int kl = 1, ku = 1;
    double *v0 = r->v0, *seg = r->seg;
    /* tension-free velocity V0_i = U_i - Lambda_i B D4X_i */
    for (int c = 0; c < 3; ++c) v0[c] = 0.0;
    for (int i = 1; i < n; ++i) {
        double f[3];
        for (int c = 0; c < 3; ++c)
            f[c] = -r->B * (e[3 * (i + 2) + c] - 4.0 * e[3 * (i + 1) + c] + 6.0 * e[3 * i + c] -
                            4.0 * e[3 * (i - 1) + c] + e[3 * (i - 2) + c]) / ds4;
        matvec3(r->lam + 9 * i, f, v0 + 3 * i);
        for (int c = 0; c < 3; ++c) v0[3 * i + c] += r->u[3 * i + c];
    }
    for (int k = 0; k < n; ++k) /* D_k, k = 0 .. n-1 (D_{n-1} = D_{n-2}, ghost) */
        for (int c = 0; c < 3; ++c) seg[3 * k + c] = e[3 * (k + 1) + c] - e[3 * k + c];
    CP_ASSERT(m >= 4);
    memset(r->abt, 0, (size_t)(unsigned)m * (size_t)cp_band_ld(kl, ku) * sizeof(double));
    for (int k = 0; k < m; ++k) {
        const double *dk = seg + 3 * k;
        double w[3], diag = 0.0;
        /* + D_k . V_{k+1} */
        const double *lp = r->lam + 9 * (k + 1);
        if (k + 1 < n - 1) {
            matvec3(lp, seg + 3 * (k + 1), w);
            *cp_band_at(r->abt, kl, ku, k, k + 1) += dot3(dk, w) / ds2;
            matvec3(lp, dk, w);
            diag -= dot3(dk, w) / ds2;
        } else { /* free end: (tau_{n-1} D_{n-1} - tau_{n-2} D_{n-2}) = -2 tau_{n-2} D_{n-2} */
            matvec3(lp, dk, w);
            diag -= 2.0 * dot3(dk, w) / ds2;
        }
        /* - D_k . V_k (V_0 = 0 at the clamp) */
        if (k >= 1) {
            const double *lk = r->lam + 9 * k;
            matvec3(lk, dk, w);
            diag -= dot3(dk, w) / ds2;
            matvec3(lk, seg + 3 * (k - 1), w);
            *cp_band_at(r->abt, kl, ku, k, k - 1) += dot3(dk, w) / ds2;
        }
        *cp_band_at(r->abt, kl, ku, k, k) += diag;
        double dv[3];
        for (int c = 0; c < 3; ++c) dv[c] = v0[3 * (k + 1) + c] - v0[3 * k + c];
        r->bt[k] = ar * (ds2 - dot3(dk, dk)) - dot3(dk, dv);
    }
    CP_TRY(cp_band_factor(m, kl, ku, r->abt, r->pivt, msg));
    cp_band_solve(m, kl, ku, r->abt, r->pivt, r->bt);
    for (int k = 0; k < m; ++k) r->th[k] = r->bt[k];
    r->th[n - 1] = -r->th[n - 2];
    /* nodal tension for output: averages, T(0) extrapolated, T(L) = 0 */
    r->tn[0] = m > 1 ? 1.5 * r->th[0] - 0.5 * r->th[1] : r->th[0];
    for (int i = 1; i < n - 1; ++i) r->tn[i] = 0.5 * (r->th[i - 1] + r->th[i]);
    r->tn[n - 1] = 0.0;
    return CP_OK;
}

/* Scalar stencil of one row, on offsets -2..2 from point i, with the ghost
 * points folded in and the known parts (anchor, clamp tangent) in kc. */
typedef struct {
    double w[5];
    double kc[3];
} rft_row;

static void row_add(rft_row *row, const cp_rft *r, int i, int j, double w)
{
    const int n = r->n;
    if (j == 0) {
        for (int c = 0; c < 3; ++c) row->kc[c] += w * r->anchor[c];
    } else if (j == -1) {        /* X_-1 = X_1 - 2 ds z  (X_s(0) = z)       */
        row_add(row, r, i, 1, w);
        row->kc[2] -= 2.0 * r->ds * w;
    } else if (j == n) {         /* X_n = 2 X_{n-1} - X_{n-2}  (X_ss(L) = 0) */
        row_add(row, r, i, n - 1, 2.0 * w);
        row_add(row, r, i, n - 2, -w);
    } else if (j == n + 1) {     /* X_{n+1} = 4 X_{n-1} - 4 X_{n-2} + X_{n-3} (X_sss(L) = 0) */
        row_add(row, r, i, n - 1, 4.0 * w);
        row_add(row, r, i, n - 2, -4.0 * w);
        row_add(row, r, i, n - 3, w);
    } else {
        CP_ASSERT(j - i >= -2 && j - i <= 2);
        row->w[j - i + 2] += w;
    }
}

static void fill_ghosts(const cp_rft *r, const double *x, double *ext)
{
    const int n = r->n;
    double *e = ext + 3;
    memcpy(e, x, 3 * (size_t)n * sizeof(double));
    for (int c = 0; c < 3; ++c) {
        e[-3 + c] = x[3 + c] - (c == 2 ? 2.0 * r->ds : 0.0);
        e[3 * n + c] = 2.0 * x[3 * (n - 1) + c] - x[3 * (n - 2) + c];
        e[3 * (n + 1) + c] = 4.0 * x[3 * (n - 1) + c] - 4.0 * x[3 * (n - 2) + c] + x[3 * (n - 3) + c];
    }
}

cp_status cp_rft_step(cp_rft *r, cp_msg *msg)
{
    if (r->failed)
        return cp_fail(msg, CP_ERR_STATE, "rft: a previous step at t = %g failed; set a new shape before stepping", r->t);
    const int n = r->n;
    const double ds = r->ds, ds2 = ds * ds, ds4 = ds2 * ds2;
    const double dt = r->dt, B = r->B;
    const int bdf2 = r->have_prev;

    const int m = 3 * (n - 1), kl = RFT_KL, ku = RFT_KU;
    const double a = bdf2 ? 1.5 : 1.0;
    /* explicit parts (tension, mobility tensor, flow) on the extrapolated
     * shape 2 X^n - X^{n-1}, second order like the BDF2 step */
    for (int pass = 0; pass <= r->corrector; ++pass) {
    if (pass == 0)
        for (int k = 0; k < 3 * n; ++k) r->xs[k] = bdf2 ? 2.0 * r->x[k] - r->xprev[k] : r->x[k];
    else /* corrector: the same step with the geometry of the prediction */
        memcpy(r->xs + 3, r->b, 3 * (size_t)(n - 1) * sizeof(double));
    for (int c = 0; c < 3; ++c) r->xs[c] = r->anchor[c];
    fill_ghosts(r, r->xs, r->ext);
    for (int i = 0; i < n; ++i) {
        if (r->flow) r->flow(r->flow_ctx, r->xs + 3 * i, r->u + 3 * i);
        else r->u[3 * i] = r->u[3 * i + 1] = r->u[3 * i + 2] = 0.0;
    }
    mobility_tensors(r);
    CP_TRY(solve_tension(r, msg));

    /* (a/dt) X^{n+1} + M0 Lambda* (B D4 - D_T*) X^{n+1} = history/dt + U* */
    memset(r->ab, 0, (size_t)m * (size_t)cp_band_ld(kl, ku) * sizeof(double));
    for (int i = 1; i < n; ++i) {
        rft_row row = {{0}, {0}};
        static const double d4w[5] = {1.0, -4.0, 6.0, -4.0, 1.0};
        for (int o = -2; o <= 2; ++o) row_add(&row, r, i, i + o, B * d4w[o + 2] / ds4);
        const double tl = r->th[i - 1], tr = r->th[i];
        row_add(&row, r, i, i - 1, -tl / ds2);
        row_add(&row, r, i, i, (tl + tr) / ds2);
        row_add(&row, r, i, i + 1, -tr / ds2);
        const double *lam = r->lam + 9 * i; /* the same Lambda* as the tension */
        for (int c = 0; c < 3; ++c) {
            const int k = 3 * (i - 1) + c;
            for (int o = -2; o <= 2; ++o) {
                const int j = i + o;
                if (j < 1 || j > n - 1 || row.w[o + 2] == 0.0) continue;
                for (int d = 0; d < 3; ++d)
                    *cp_band_at(r->ab, kl, ku, k, 3 * (j - 1) + d) += lam[3 * c + d] * row.w[o + 2];
            }
            *cp_band_at(r->ab, kl, ku, k, k) += a / dt;
            const double hist = bdf2 ? (2.0 * r->x[3 * i + c] - 0.5 * r->xprev[3 * i + c])
                                     : r->x[3 * i + c];
            r->b[k] = hist / dt + r->u[3 * i + c] - dot3(lam + 3 * c, row.kc);
        }
    }
    cp_status s = cp_band_factor(m, kl, ku, r->ab, r->piv, msg);
    if (s != CP_OK) {
        r->failed = 1;
        return cp_fail(msg, CP_ERR_UNSTABLE, "rft: step %ld (t = %g, dt = %g): the position system is singular or non-finite",
                       r->step + 1, r->t, dt);
    }
    cp_band_solve(m, kl, ku, r->ab, r->piv, r->b);
    }

    memcpy(r->xprev, r->x, 3 * (size_t)n * sizeof(double));
    memcpy(r->x + 3, r->b, (size_t)m * sizeof(double));
    r->have_prev = 1;
    r->t += dt;
    r->step++;

    for (int k = 0; k < 3 * n; ++k)
        if (!isfinite(r->x[k])) {
            r->failed = 1;
            return cp_fail(msg, CP_ERR_UNSTABLE, "rft: non-finite position after step %ld (t = %g, dt = %g); "
                           "the flow or its gradient is too strong for dt (explicit flow term), lower dt",
                           r->step, r->t, dt);
        }
    const double lerr = fabs(cp_rft_length(r) / r->L - 1.0);
    if (!(lerr <= RFT_LENGTH_FAIL)) {
        r->failed = 1;
        return cp_fail(msg, CP_ERR_UNSTABLE, "rft: length error %.3g after step %ld (t = %g) exceeds %g: the step "
                       "dt = %g is unstable for this flow (explicit flow term) or shape; lower dt",
                       lerr, r->step, r->t, RFT_LENGTH_FAIL, dt);
    }
    return CP_OK;
}

cp_status cp_rft_run(cp_rft *r, long nsteps, cp_msg *msg)
{
    for (long k = 0; k < nsteps; ++k) CP_TRY(cp_rft_step(r, msg));
    return CP_OK;
}

int cp_rft_n(const cp_rft *r) { return r->n; }
double cp_rft_dt(const cp_rft *r) { return r->dt; }
double cp_rft_time(const cp_rft *r) { return r->t; }
long cp_rft_steps(const cp_rft *r) { return r->step; }
const double *cp_rft_positions(const cp_rft *r) { return r->x; }
const double *cp_rft_tension(const cp_rft *r) { return r->tn; }
void cp_rft_tip(const cp_rft *r, double tip[3])
{
    memcpy(tip, r->x + 3 * (r->n - 1), 3 * sizeof(double));
}

/* ---- built-in flows ------------------------------------------------------ */

void cp_rft_flow_uniform(void *ctx, const double x[3], double u[3])
{
    const cp_rft_uniform *f = ctx;
    (void)x;
    u[0] = f->u[0]; u[1] = f->u[1]; u[2] = f->u[2];
}

void cp_rft_flow_shear(void *ctx, const double x[3], double u[3])
{
    const cp_rft_shear *f = ctx;
    u[0] = f->rate * (x[2] - f->z0);
    u[1] = 0.0;
    u[2] = 0.0;
}

cp_status cp_rft_grid_check(const cp_rft_grid *g, cp_msg *msg)
{
    if (g->nx < 1 || g->ny < 1 || g->nz < 1)
        return cp_fail(msg, CP_ERR_PARAM, "rft grid: %d x %d x %d cells; need at least 1 per axis", g->nx, g->ny, g->nz);
    if (!pos_finite(g->dx)) return cp_fail(msg, CP_ERR_PARAM, "rft grid: dx = %g must be positive and finite", g->dx);
    for (int c = 0; c < 3; ++c)
        if (!isfinite(g->origin[c])) return cp_fail(msg, CP_ERR_PARAM, "rft grid: origin[%d] = %g is not finite", c, g->origin[c]);
    const int nd = (g->ux != NULL) + (g->uy != NULL) + (g->uz != NULL);
    const int nf = (g->uxf != NULL) + (g->uyf != NULL) + (g->uzf != NULL);
    if (!((nd == 3 && nf == 0) || (nd == 0 && nf == 3)))
        return cp_fail(msg, CP_ERR_PARAM, "rft grid: give all three double arrays or all three float arrays "
                       "(%d double and %d float given)", nd, nf);
    return CP_OK;
}

/* Along one axis: the two neighbours (index or -1 for a wall, u = 0) and the
 * weight of the upper one. Cell centres at xi = 0 .. n-1, walls at -1/2 and
 * n - 1/2. Returns 0 outside the box. */
static int axis_weights(double xi, int n, int *i0, int *i1, double *w1)
{
    if (!(xi >= -0.5 && xi <= n - 0.5)) return 0;
    if (xi < 0.0) {                 /* wall .. first centre */
        *i0 = -1; *i1 = 0; *w1 = 2.0 * (xi + 0.5);
    } else if (xi > n - 1) {        /* last centre .. wall  */
        *i0 = n - 1; *i1 = -1; *w1 = 2.0 * (xi - (n - 1));
    } else {
        int k = (int)xi;
        if (k > n - 2) k = n - 2;   /* xi = n - 1 exactly (or n = 1) */
        if (k < 0) k = 0;
        *i0 = k; *i1 = k + 1 < n ? k + 1 : k; *w1 = xi - k;
        if (n == 1) { *i1 = 0; *w1 = 0.0; }
    }
    return 1;
}

void cp_rft_grid_sample(const cp_rft_grid *g, const double x[3], double u[3])
{
    int lo[3], hi[3];
    double w[3];
    const int nn[3] = {g->nx, g->ny, g->nz};
    u[0] = u[1] = u[2] = 0.0;
    for (int c = 0; c < 3; ++c)
        if (!axis_weights((x[c] - g->origin[c]) / g->dx - 0.5, nn[c], &lo[c], &hi[c], &w[c])) return;
    for (int corner = 0; corner < 8; ++corner) {
        double wt = 1.0;
        int idx[3];
        for (int c = 0; c < 3; ++c) {
            const int up = (corner >> c) & 1;
            idx[c] = up ? hi[c] : lo[c];
            wt *= up ? w[c] : 1.0 - w[c];
        }
        if (idx[0] < 0 || idx[1] < 0 || idx[2] < 0 || wt == 0.0) continue; /* wall: u = 0 */
        const size_t cell = (size_t)idx[0] + (size_t)g->nx * ((size_t)idx[1] + (size_t)g->ny * (size_t)idx[2]);
        if (g->ux) {
            u[0] += wt * g->ux[cell]; u[1] += wt * g->uy[cell]; u[2] += wt * g->uz[cell];
        } else {
            u[0] += wt * (double)g->uxf[cell]; u[1] += wt * (double)g->uyf[cell]; u[2] += wt * (double)g->uzf[cell];
        }
    }
}

void cp_rft_flow_grid(void *ctx, const double x[3], double u[3])
{
    cp_rft_grid_sample((const cp_rft_grid *)ctx, x, u);
}
