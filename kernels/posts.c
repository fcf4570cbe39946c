/* posts.c — bead-chain posts: validation, stable-dt check, forces, update.
 * The contract of every public function is in posts.h; the choice of the
 * constants is argued in POSTS.md. */
#include "posts.h"

#include <math.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

void cp_posts_params_default(cp_posts_params *p)
{
    memset(p, 0, sizeof *p);
    p->nx = 40;
    p->ny = 40;
    p->nz = 10;
    p->dt = 1.0;
    p->eta = 1.0 / 6.0; /* tau = 1, rho0 = 1 */
}

void cp_post_spec_default(cp_post_spec *s)
{
    memset(s, 0, sizeof *s);
    s->d = 1.0;
    s->nbeads = 5;
    s->l0 = 1.75;
    s->a = 1.3;
    s->kappa_b = 1.59e-4; /* 0.057 pN mm^2 in lattice units (POSTS.md) */
    s->k_s = CP_POSTS_K_STRETCH;
    s->coating = CP_COAT_NONE;
}

/* resolved constants: defaults for zeros */
static double or_default(double v, double d) { return v > 0 ? v : d; }

static void resolve(const cp_posts_params *in, cp_posts_params *out)
{
    *out = *in;
    out->k_anchor = or_default(in->k_anchor, CP_POSTS_K_ANCHOR);
    out->morse_eps = or_default(in->morse_eps, CP_POSTS_MORSE_EPS);
    out->morse_alpha = or_default(in->morse_alpha, CP_POSTS_MORSE_ALPHA);
    out->wall_eps = or_default(in->wall_eps, CP_POSTS_MORSE_EPS);
    out->wall_alpha = or_default(in->wall_alpha, CP_POSTS_MORSE_ALPHA);
    out->f_design = or_default(in->f_design, CP_POSTS_F_DESIGN);
    out->skin = in->skin < 0 ? 0.0 : or_default(in->skin, CP_POSTS_SKIN);
}

/* Morse repulsion of the shifted branch U = eps (s - 1)^2, s = e^{alpha (r0
 * - r)}, r < r0: force magnitude -dU/dr (positive = repulsive). */
static inline double morse_force(double r, double r0, double eps, double alpha)
{
    if (r >= r0) return 0.0;
    const double s = exp(alpha * (r0 - r));
    return 2.0 * eps * alpha * s * (s - 1.0);
}

static inline double morse_energy(double r, double r0, double eps, double alpha)
{
    if (r >= r0) return 0.0;
    const double s = exp(alpha * (r0 - r));
    return eps * (s - 1.0) * (s - 1.0);
}

/* Stiffness -dF/dr of the Morse branch where its force equals F, and the
 * overlap r0 - r there: s solves 2 eps alpha s (s - 1) = F. */
static void morse_at_force(double F, double eps, double alpha, double *k,
                           double *overlap)
{
    const double s = 0.5 * (1.0 + sqrt(1.0 + 2.0 * F / (eps * alpha)));
    *k = 2.0 * eps * alpha * alpha * (2.0 * s * s - s);
    *overlap = log(s) / alpha;
}

static int bad_nonneg(double v) { return !isfinite(v) || v < 0; }
static int bad_pos(double v) { return !isfinite(v) || !(v > 0); }

/* The stability criterion of the explicit bead update (POSTS.md, "Setup
 * checks"). Fluid-coupled beads: lambda M dt^2 <= CP_POSTS_STAB_LIMIT_FLUID
 * (the fluid's response to a bead force builds up over the dt lattice steps
 * between bead updates, so the fast modes see ~dt^2; the constant is
 * measured). Overdamped beads without fluid, and the optional mobility term:
 * lambda M dt <= CP_POSTS_STAB_LIMIT (theory: < 2). */
typedef struct {
    double M;      /* Stokes mobility 1/(6 pi eta a_min)                    */
    int fluid;     /* beads move with the fluid                              */
    int mobility;  /* + dt M F                                               */
} stab_rule;

/* The criterion that binds for stiffness lam at bead step dt: its left side
 * in *num and its limit in *lim; 1 if it is the fluid-coupled one. With the
 * mobility term both apply and the tighter one binds. */
static int stab_binding(const stab_rule *r, double lam, double dt, double *num, double *lim)
{
    const double nf = lam * r->M * dt * dt, nm = lam * r->M * dt;
    const int fluid = r->fluid && !(r->mobility && nm / CP_POSTS_STAB_LIMIT >
                                                      nf / CP_POSTS_STAB_LIMIT_FLUID);
    *num = fluid ? nf : nm;
    *lim = fluid ? CP_POSTS_STAB_LIMIT_FLUID : CP_POSTS_STAB_LIMIT;
    return fluid;
}

static double stab_number(const stab_rule *r, double lam, double dt)
{
    double num, lim;
    stab_binding(r, lam, dt, &num, &lim);
    return num / lim;
}

static double stab_dtmax(const stab_rule *r, double lam)
{
    if (!(lam > 0)) return INFINITY;
    double d = r->fluid ? sqrt(CP_POSTS_STAB_LIMIT_FLUID / (lam * r->M)) : INFINITY;
    if (!r->fluid || r->mobility) d = fmin(d, CP_POSTS_STAB_LIMIT / (lam * r->M));
    return d;
}

/* The cells a bead in cell c searches for steric partners: c and its
 * neighbours at -1, 0, +1 per axis (dz outermost, then dy, dx), wrapped on
 * a periodic axis, left out past a wall; an axis of one cell contributes
 * only offset 0. Computed once, so the per-bead search is a table walk. */
static void cell_neighbours(cp_posts *ps, const int periodic[3])
{
    const int *nc = ps->ncell;
    int lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = nc[a] == 1 ? 0 : -1;
        hi[a] = nc[a] == 1 ? 0 : 1;
    }
    for (int cz = 0; cz < nc[2]; cz++)
        for (int cy = 0; cy < nc[1]; cy++)
            for (int cx = 0; cx < nc[0]; cx++) {
                const int c = cx + nc[0] * (cy + nc[1] * cz), cc[3] = {cx, cy, cz};
                int k = 0;
                for (int dz = lo[2]; dz <= hi[2]; dz++)
                    for (int dy = lo[1]; dy <= hi[1]; dy++)
                        for (int dx = lo[0]; dx <= hi[0]; dx++) {
                            int nb3[3] = {cc[0] + dx, cc[1] + dy, cc[2] + dz}, skip = 0;
                            for (int a = 0; a < 3; a++) {
                                if (nb3[a] >= 0 && nb3[a] < nc[a]) continue;
                                if (!periodic[a]) { skip = 1; break; }
                                nb3[a] = (nb3[a] + nc[a]) % nc[a];
                            }
                            if (!skip)
                                ps->cell_nbr[27 * (size_t)c + k++] =
                                    nb3[0] + nc[0] * (nb3[1] + nc[1] * nb3[2]);
                        }
                ps->cell_nnbr[c] = k;
            }
}

/* The message of a failed dt check: names the spring, its constant, the
 * criterion and the largest dt that passes. */
static cp_status unstable(cp_msg *msg, const stab_rule *r, const char *spring, int post,
                          const char *pname, double pval, double lam, double dt, double dtmax)
{
    double num, lim;
    const int fluid = stab_binding(r, lam, dt, &num, &lim);
    const char *what = fluid ? "lambda M dt^2" : "lambda M dt";
    const char *why = fluid ? "beads moving with the fluid"
                            : (r->fluid ? "the mobility term" : "overdamped beads without fluid");
#define CP_UNSTABLE_FMT                                                        \
    " (%s = %g) makes the explicit bead update unstable: %s = %.3g exceeds %g " \
    "(%s; lambda = %.4g, M = %.4g, dt = %g); the largest dt that passes is %.4g"
    if (post >= 0)
        return cp_fail(msg, CP_ERR_UNSTABLE, "posts: the %s of post %d" CP_UNSTABLE_FMT,
                       spring, post, pname, pval, what, num, lim, why, lam, r->M, dt, dtmax);
    return cp_fail(msg, CP_ERR_UNSTABLE, "posts: the %s" CP_UNSTABLE_FMT, spring, pname,
                   pval, what, num, lim, why, lam, r->M, dt, dtmax);
#undef CP_UNSTABLE_FMT
}

cp_status cp_posts_check(const cp_posts_params *pin, int nposts,
                         const cp_post_spec *specs, cp_posts_stability *stab,
                         cp_msg *msg)
{
    cp_posts_params p;
    const int n[3] = {pin->nx, pin->ny, pin->nz};
    const char *ax = "xyz";
    for (int a = 0; a < 3; a++)
        if (n[a] < 1)
            return cp_fail(msg, CP_ERR_PARAM, "posts: chamber size n%c = %d must be >= 1",
                           ax[a], n[a]);
    if (nposts < 0)
        return cp_fail(msg, CP_ERR_PARAM, "posts: number of posts %d is negative", nposts);
    if (bad_pos(pin->dt))
        return cp_fail(msg, CP_ERR_PARAM, "posts: time step dt = %g must be positive", pin->dt);
    if (bad_pos(pin->eta))
        return cp_fail(msg, CP_ERR_PARAM, "posts: viscosity eta = %g must be positive",
                       pin->eta);
    const struct { const char *name; double v; } glob[] = {
        {"anchor stiffness k_anchor", pin->k_anchor},
        {"Morse depth morse_eps", pin->morse_eps},
        {"Morse steepness morse_alpha", pin->morse_alpha},
        {"wall Morse depth wall_eps", pin->wall_eps},
        {"wall Morse steepness wall_alpha", pin->wall_alpha},
        {"design force f_design", pin->f_design}};
    if (!isfinite(pin->skin))
        return cp_fail(msg, CP_ERR_PARAM,
                       "posts: neighbour-list skin = %g must be finite (0 selects the "
                       "default %g, < 0 no skin)",
                       pin->skin, CP_POSTS_SKIN);
    for (size_t i = 0; i < sizeof glob / sizeof glob[0]; i++)
        if (bad_nonneg(glob[i].v))
            return cp_fail(msg, CP_ERR_PARAM,
                           "posts: %s = %g must be finite and >= 0 (0 selects the default)",
                           glob[i].name, glob[i].v);
    resolve(pin, &p);

    double amin = INFINITY, lam_s = 0, lam_b = 0, lam_chain = 0;
    int ps_max = -1, pb_max = -1;
    for (int q = 0; q < nposts; q++) {
        const cp_post_spec *s = &specs[q];
        if (s->nbeads < 2)
            return cp_fail(msg, CP_ERR_PARAM,
                           "post %d has N = %d beads; a post needs N >= 2", q, s->nbeads);
        if (bad_pos(s->l0))
            return cp_fail(msg, CP_ERR_PARAM,
                           "post %d: bond length l0 = %g must be positive", q, s->l0);
        if (bad_pos(s->a))
            return cp_fail(msg, CP_ERR_PARAM,
                           "post %d: bead radius a = %g must be positive", q, s->a);
        if (bad_pos(s->d))
            return cp_fail(msg, CP_ERR_PARAM,
                           "post %d: anchor height d = %g must be positive", q, s->d);
        if (bad_nonneg(s->kappa_b))
            return cp_fail(msg, CP_ERR_PARAM,
                           "post %d: bending stiffness kappa_b = %g must be finite and >= 0",
                           q, s->kappa_b);
        if (bad_nonneg(s->k_s))
            return cp_fail(msg, CP_ERR_PARAM,
                           "post %d: stretching stiffness k_s = %g must be finite and >= 0 "
                           "(0 selects the default %g)",
                           q, s->k_s, CP_POSTS_K_STRETCH);
        if (!isfinite(s->x0) || !isfinite(s->y0))
            return cp_fail(msg, CP_ERR_PARAM, "post %d: anchor is not finite", q);
        if (!(s->tilt >= 0 && s->tilt <= CP_POSTS_TILT_MAX) || !isfinite(s->tilt_azimuth))
            return cp_fail(msg, CP_ERR_PARAM,
                           "post %d: initial tilt = %g rad (azimuth %g rad) must lie in "
                           "[0, %g] rad (45 deg) with a finite azimuth",
                           q, s->tilt, s->tilt_azimuth, CP_POSTS_TILT_MAX);
        const double xy[2] = {s->x0, s->y0};
        for (int a = 0; a < 2; a++) {
            if (pin->periodic[a]) continue;
            if (xy[a] < s->a || xy[a] > n[a] - s->a)
                return cp_fail(msg, CP_ERR_PARAM,
                               "post %d: anchor %c0 = %g is outside the chamber or closer "
                               "than its radius a = %g to a side wall (allowed [%g, %g])",
                               q, ax[a], xy[a], s->a, s->a, n[a] - s->a);
        }
        const double tip = s->d + (s->nbeads - 1) * s->l0;
        if (!pin->periodic[2] && tip > n[2] - 0.5 * s->a)
            return cp_fail(msg, CP_ERR_PARAM,
                           "post %d is taller than the chamber: tip height d + (N-1) l0 = %g "
                           "exceeds nz - a/2 = %g; shorten the post or raise the chamber",
                           q, tip, n[2] - 0.5 * s->a);
        if (pin->periodic[2] && tip + s->a >= n[2])
            return cp_fail(msg, CP_ERR_PARAM,
                           "post %d is taller than the periodic box: tip height %g + a "
                           "reaches nz = %d",
                           q, tip, n[2]);
        amin = fmin(amin, s->a);
        const double ks = or_default(s->k_s, CP_POSTS_K_STRETCH);
        const double lb = 16.0 * s->kappa_b / (s->l0 * s->l0 * s->l0);
        if (4.0 * ks > lam_s) { lam_s = 4.0 * ks; ps_max = q; }
        if (lb > lam_b) { lam_b = lb; pb_max = q; }
        /* Gershgorin on one chain: interior bead 4 k_s, bead 0 2 k_s + k_a */
        lam_chain = fmax(lam_chain, fmax(4.0 * ks, 2.0 * ks + p.k_anchor) + lb);
    }
    /* overlapping anchors: bead-0 spheres intersect (O(P^2), setup only) */
    for (int q = 0; q < nposts; q++)
        for (int r = q + 1; r < nposts; r++) {
            double dx = specs[r].x0 - specs[q].x0, dy = specs[r].y0 - specs[q].y0;
            if (pin->periodic[0]) dx -= n[0] * nearbyint(dx / n[0]);
            if (pin->periodic[1]) dy -= n[1] * nearbyint(dy / n[1]);
            const double dist = sqrt(dx * dx + dy * dy), amn = specs[q].a + specs[r].a;
            if (dist < amn)
                return cp_fail(msg, CP_ERR_PARAM,
                               "posts %d and %d have overlapping anchors: distance %g is "
                               "less than a_%d + a_%d = %g",
                               q, r, dist, q, r, amn);
        }

    /* Stability of the explicit bead update (POSTS.md, "Setup checks"). A
     * bead moves with the fluid; a force F on it, spread into the fluid, moves
     * the fluid at the bead by F / (6 pi eta a) only once the Stokes flow has
     * developed (a^2/nu ~ 10 steps). The instantaneous response is far smaller
     * (F sum phi^2 ~ 0.05 F per step for peskin4), so a stiff spring's fast
     * mode sees a response that grows with the dt steps between bead updates
     * (momentum F dt, then a displacement over dt). Measured in the calibrated
     * CAT scene (POSTS.md): blow-up at lambda M dt^2 between 10 and 20 (the
     * anchor, a single bead), 39 and 44 (the stretching mode, dt = 1), 20
     * and 39 (stretching, dt = 2). We require lambda M dt^2 <= 4, at least
     * 2.5 times below every measured blow-up. Without fluid (tests) the beads
     * are overdamped with mobility M: lambda M dt < 2 in theory, <= 1 here;
     * the optional mobility term adds the same overdamped condition. */
    cp_posts_stability st;
    memset(&st, 0, sizeof st);
    if (nposts == 0) amin = 1.0;
    const stab_rule rule = {1.0 / (6.0 * M_PI * p.eta * amin), !pin->no_fluid,
                            pin->use_mobility};
    st.mobility = rule.M;
    double km, kw;
    morse_at_force(p.f_design, p.morse_eps, p.morse_alpha, &km, &st.morse_overlap);
    morse_at_force(p.f_design, p.wall_eps, p.wall_alpha, &kw, &st.wall_overlap);
    st.lambda_stretch = lam_s;
    st.lambda_bend = lam_b;
    st.lambda_anchor = nposts ? p.k_anchor : 0.0;
    st.lambda_morse = nposts ? 2.0 * km : 0.0; /* pressed from two sides */
    st.lambda_wall = nposts ? kw : 0.0;
    st.lambda_total = lam_chain + st.lambda_morse + st.lambda_wall;
    st.dt_stretch = stab_dtmax(&rule, st.lambda_stretch);
    st.dt_bend = stab_dtmax(&rule, st.lambda_bend);
    st.dt_anchor = stab_dtmax(&rule, st.lambda_anchor);
    st.dt_morse = stab_dtmax(&rule, st.lambda_morse);
    st.dt_wall = stab_dtmax(&rule, st.lambda_wall);
    st.dt_total = stab_dtmax(&rule, st.lambda_total);
    st.number = stab_number(&rule, st.lambda_total, pin->dt);
    if (stab) *stab = st;
    const double dt = pin->dt;
    if (dt > st.dt_stretch)
        return unstable(msg, &rule, "stretching spring", ps_max, "k_s",
                        or_default(specs[ps_max].k_s, CP_POSTS_K_STRETCH),
                        st.lambda_stretch, dt, st.dt_stretch);
    if (dt > st.dt_bend)
        return unstable(msg, &rule, "bending stiffness", pb_max, "kappa_b",
                        specs[pb_max].kappa_b, st.lambda_bend, dt, st.dt_bend);
    if (dt > st.dt_anchor)
        return unstable(msg, &rule, "anchor spring", -1, "k_anchor", p.k_anchor,
                        st.lambda_anchor, dt, st.dt_anchor);
    if (dt > st.dt_morse)
        return unstable(msg, &rule, "bead-bead Morse spring at f_design", -1, "morse_eps",
                        p.morse_eps, st.lambda_morse, dt, st.dt_morse);
    if (dt > st.dt_wall)
        return unstable(msg, &rule, "bead-wall Morse spring at f_design", -1, "wall_eps",
                        p.wall_eps, st.lambda_wall, dt, st.dt_wall);
    if (dt > st.dt_total)
        return unstable(msg, &rule, "sum of all springs (stretching, anchor, bending, Morse)",
                        -1, "lambda_total", st.lambda_total, st.lambda_total, dt,
                        st.dt_total);
    return CP_OK;
}

void cp_posts_destroy(cp_posts **psp)
{
    if (!psp || !*psp) return;
    cp_posts *ps = *psp;
    cp_free(ps->spec);
    cp_free(ps->first);
    double *arrs[9] = {ps->x, ps->y, ps->z, ps->fx, ps->fy, ps->fz, ps->ux, ps->uy, ps->uz};
    for (int i = 0; i < 9; i++) cp_free(arrs[i]);
    cp_free(ps->post_of);
    cp_free(ps->cell_start);
    cp_free(ps->cell_beads);
    cp_free(ps->bead_cell);
    cp_free(ps->cell_nbr);
    cp_free(ps->cell_nnbr);
    cp_free(ps->nl_start);
    cp_free(ps->nl_j);
    cp_free(ps->x_ref);
    cp_free(ps->y_ref);
    cp_free(ps->z_ref);
    cp_free(ps);
    *psp = NULL;
}

/* The beads of one post from b0 on: a straight chain from the anchor bead,
 * along the vertical or tilted by spec->tilt toward spec->tilt_azimuth. An
 * untilted post is placed with the exact vertical (no sin/cos round-off), so
 * scenes without a tilt keep their former positions bit for bit. */
static void place_chain(cp_posts *ps, const cp_post_spec *s, long b0)
{
    double ex = 0.0, ey = 0.0, ez = 1.0;
    if (s->tilt > 0) {
        ex = sin(s->tilt) * cos(s->tilt_azimuth);
        ey = sin(s->tilt) * sin(s->tilt_azimuth);
        ez = cos(s->tilt);
    }
    for (int i = 0; i < s->nbeads; i++) {
        ps->x[b0 + i] = s->x0 + i * s->l0 * ex;
        ps->y[b0 + i] = s->y0 + i * s->l0 * ey;
        ps->z[b0 + i] = s->d + i * s->l0 * ez;
    }
}

cp_status cp_posts_create(cp_posts **out, const cp_posts_params *p, int nposts,
                          const cp_post_spec *specs, cp_msg *msg)
{
    *out = NULL;
    cp_posts_stability st;
    CP_TRY(cp_posts_check(p, nposts, specs, &st, msg));
    cp_posts *ps = cp_alloc(sizeof *ps);
    if (!ps) return cp_fail(msg, CP_ERR_NOMEM, "cannot allocate posts");
    resolve(p, &ps->par);
    ps->stab = st;
    ps->nposts = nposts;
    long nb = 0;
    double amax = 0;
    for (int q = 0; q < nposts; q++) {
        nb += specs[q].nbeads;
        amax = fmax(amax, specs[q].a);
    }
    ps->nbeads = nb;
    const size_t nbs = (size_t)(nb > 0 ? nb : 1);
    ps->spec = cp_alloc((size_t)(nposts > 0 ? nposts : 1) * sizeof(cp_post_spec));
    ps->first = cp_alloc((size_t)(nposts + 1) * sizeof(long));
    double **arrs[9] = {&ps->x, &ps->y, &ps->z, &ps->fx, &ps->fy, &ps->fz,
                        &ps->ux, &ps->uy, &ps->uz};
    int ok = ps->spec && ps->first;
    for (int i = 0; i < 9; i++) {
        *arrs[i] = cp_alloc(nbs * sizeof(double));
        ok = ok && *arrs[i];
    }
    ps->post_of = cp_alloc(nbs * sizeof(int));
    /* cell list: cells at least the largest listed range 2 a_max + skin
     * wide; an axis with fewer than 3 cells uses one (periodic neighbours
     * would repeat) */
    ps->rcut = 2.0 * amax + ps->par.skin;
    const int n[3] = {p->nx, p->ny, p->nz};
    size_t ncells = 1;
    for (int a = 0; a < 3; a++) {
        int nc = amax > 0 ? (int)floor(n[a] / ps->rcut) : 1;
        if (nc < 3) nc = 1;
        if (nc > 1024) nc = 1024;
        ps->ncell[a] = nc;
        ps->cell_w[a] = (double)n[a] / nc;
        ncells *= (size_t)nc;
    }
    ps->cell_start = cp_alloc((ncells + 1) * sizeof(int));
    ps->cell_beads = cp_alloc(nbs * sizeof(long));
    ps->bead_cell = cp_alloc(nbs * sizeof(int));
    ps->cell_nbr = cp_alloc(ncells * 27 * sizeof(int));
    ps->cell_nnbr = cp_alloc(ncells * sizeof(int));
    ps->nl_cap = (long)nbs * CP_POSTS_NL_PER_BEAD;
    ps->nl_start = cp_alloc((nbs + 1) * sizeof(long));
    ps->nl_j = cp_alloc((size_t)ps->nl_cap * sizeof(int));
    ps->x_ref = cp_alloc(nbs * sizeof(double));
    ps->y_ref = cp_alloc(nbs * sizeof(double));
    ps->z_ref = cp_alloc(nbs * sizeof(double));
    ok = ok && ps->post_of && ps->cell_start && ps->cell_beads && ps->bead_cell &&
         ps->cell_nbr && ps->cell_nnbr && ps->nl_start && ps->nl_j && ps->x_ref &&
         ps->y_ref && ps->z_ref;
    if (!ok) {
        cp_posts_destroy(&ps);
        return cp_fail(msg, CP_ERR_NOMEM, "cannot allocate %ld beads", nb);
    }
    cell_neighbours(ps, p->periodic);
    long b = 0;
    for (int q = 0; q < nposts; q++) {
        ps->spec[q] = specs[q];
        if (!(ps->spec[q].k_s > 0)) ps->spec[q].k_s = CP_POSTS_K_STRETCH;
        ps->first[q] = b;
        place_chain(ps, &specs[q], b);
        for (int i = 0; i < specs[q].nbeads; i++, b++) ps->post_of[b] = q;
    }
    ps->first[nposts] = b;
    *out = ps;
    return CP_OK;
}

/* ---- forces ----------------------------------------------------------------- */

/* Elastic and anchor forces of post q, written (not accumulated) into f. */
static void post_elastic(cp_posts *ps, int q)
{
    const cp_post_spec *s = &ps->spec[q];
    const long b0 = ps->first[q];
    const int N = s->nbeads;
    double *restrict fx = ps->fx + b0, *restrict fy = ps->fy + b0, *restrict fz = ps->fz + b0;
    const double *x = ps->x + b0, *y = ps->y + b0, *z = ps->z + b0;
    for (int i = 0; i < N; i++) fx[i] = fy[i] = fz[i] = 0.0;
    const double kb = s->kappa_b / s->l0, ks = s->k_s;
    /* previous bond's unit tangent and length; the clamp's is vertical */
    double tp[3] = {0.0, 0.0, 1.0};
    int have_prev = 0; /* the clamp term has no previous bond to push */
    double iLp = 1.0;
    for (int i = 0; i < N - 1; i++) {
        double d[3] = {x[i + 1] - x[i], y[i + 1] - y[i], z[i + 1] - z[i]};
        double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (!(L > 1e-300)) L = 1e-300; /* coincident beads: no direction */
        /* one division per bond: the tangent and the bending terms below
         * multiply by 1/L (and the previous bond's 1/Lp) */
        const double iL = 1.0 / L;
        double t[3] = {d[0] * iL, d[1] * iL, d[2] * iL};
        /* stretching */
        const double T = ks * (L - s->l0);
        fx[i] += T * t[0]; fy[i] += T * t[1]; fz[i] += T * t[2];
        fx[i + 1] -= T * t[0]; fy[i + 1] -= T * t[1]; fz[i + 1] -= T * t[2];
        /* bending between the previous tangent (or the clamp) and this one:
         * F_{i+1} += g, F_i -= g with g = (kb/L)(tp - c t) for this bond,
         * and the same for the previous bond with the roles swapped */
        if (kb != 0.0) {
            const double c = tp[0] * t[0] + tp[1] * t[1] + tp[2] * t[2];
            double g[3];
            for (int a = 0; a < 3; a++) g[a] = kb * iL * (tp[a] - c * t[a]);
            fx[i + 1] += g[0]; fy[i + 1] += g[1]; fz[i + 1] += g[2];
            fx[i] -= g[0]; fy[i] -= g[1]; fz[i] -= g[2];
            if (have_prev) {
                double h[3];
                for (int a = 0; a < 3; a++) h[a] = kb * iLp * (t[a] - c * tp[a]);
                fx[i] += h[0]; fy[i] += h[1]; fz[i] += h[2];
                fx[i - 1] -= h[0]; fy[i - 1] -= h[1]; fz[i - 1] -= h[2];
            }
        }
        for (int a = 0; a < 3; a++) tp[a] = t[a];
        iLp = iL;
        have_prev = 1;
    }
    /* anchor spring on bead 0 */
    const double ka = ps->par.k_anchor;
    fx[0] -= ka * (x[0] - s->x0);
    fy[0] -= ka * (y[0] - s->y0);
    fz[0] -= ka * (z[0] - s->d);
}

static inline int cell_coord(const cp_posts *ps, int a, double X, int n)
{
    const int nc = ps->ncell[a];
    if (nc == 1) return 0;
    if (ps->par.periodic[a]) X -= n * floor(X / n);
    int c = (int)floor(X / ps->cell_w[a]);
    return c < 0 ? 0 : (c >= nc ? nc - 1 : c);
}

static void build_cells(cp_posts *ps)
{
    const int n[3] = {ps->par.nx, ps->par.ny, ps->par.nz};
    const size_t nc = (size_t)ps->ncell[0] * ps->ncell[1] * ps->ncell[2];
    int *start = ps->cell_start;
    memset(start, 0, (nc + 1) * sizeof(int));
    for (long b = 0; b < ps->nbeads; b++) {
        int c = cell_coord(ps, 0, ps->x[b], n[0]) +
                ps->ncell[0] * (cell_coord(ps, 1, ps->y[b], n[1]) +
                                ps->ncell[1] * cell_coord(ps, 2, ps->z[b], n[2]));
        ps->bead_cell[b] = c;
        start[c + 1]++;
    }
    for (size_t c = 0; c < nc; c++) start[c + 1] += start[c];
    /* stable scatter from the back: start[c+1] (the end of cell c) counts
     * down to the beginning of cell c, so beads stay in increasing order */
    for (long b = ps->nbeads - 1; b >= 0; b--) {
        const int c = ps->bead_cell[b];
        ps->cell_beads[--start[c + 1]] = b;
    }
    /* now start[c+1] = begin of cell c: shift left to the usual offsets */
    for (size_t c = 0; c < nc; c++) start[c] = start[c + 1];
    start[nc] = (int)ps->nbeads;
}

/* Bead j is a steric partner of bead b (of post q, index ib in it): not b
 * itself and not a bonded neighbour. */
static inline int partner(const cp_posts *ps, long b, int q, long ib, long j)
{
    if (j == b) return 0;
    if (ps->post_of[j] == q) {
        const long dj = (j - ps->first[q]) - ib;
        if (dj == 1 || dj == -1) return 0; /* bonded neighbours */
    }
    return 1;
}

/* Separation r_b - r_j (minimum image on periodic axes) and its square. */
static inline double separation(const cp_posts *ps, const double rb[3], long j, double d[3])
{
    const cp_posts_params *p = &ps->par;
    const int n[3] = {p->nx, p->ny, p->nz};
    d[0] = rb[0] - ps->x[j];
    d[1] = rb[1] - ps->y[j];
    d[2] = rb[2] - ps->z[j];
    for (int a = 0; a < 3; a++)
        if (p->periodic[a]) d[a] -= n[a] * nearbyint(d[a] / n[a]);
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

/* The Morse force of partner j on bead b (radius ab) added to F. */
static inline void pair_force(const cp_posts *ps, const double rb[3], double ab, long j,
                              double F[3])
{
    double d[3];
    const double r0 = ab + ps->spec[ps->post_of[j]].a;
    const double r2 = separation(ps, rb, j, d);
    if (r2 >= r0 * r0 || r2 < 1e-24) return;
    const double r = sqrt(r2);
    const double fm = morse_force(r, r0, ps->par.morse_eps, ps->par.morse_alpha) / r;
    F[0] += fm * d[0]; F[1] += fm * d[1]; F[2] += fm * d[2];
}

/* Wall forces on bead b (index ib in its post, radius ab) added to F:
 * r0 = a from each wall face; bead 0 is exempt from the floor. */
static inline void wall_force(const cp_posts *ps, const double rb[3], long ib, double ab,
                              double F[3])
{
    const cp_posts_params *p = &ps->par;
    const int n[3] = {p->nx, p->ny, p->nz};
    for (int a = 0; a < 3; a++) {
        if (p->periodic[a]) continue;
        if (!(a == 2 && ib == 0)) F[a] += morse_force(rb[a], ab, p->wall_eps, p->wall_alpha);
        F[a] -= morse_force(n[a] - rb[a], ab, p->wall_eps, p->wall_alpha);
    }
}

/* Rebuild the neighbour list at the current positions (one thread): the
 * cell list, then for every bead its partners closer than r0 + skin, sorted
 * by index. Returns 0 if they do not fit nl_cap (the list stays invalid). */
static int build_list(cp_posts *ps)
{
    const long nb = ps->nbeads;
    const double skin = ps->par.skin;
    build_cells(ps);
    ps->nl_builds++;
    ps->nl_nb = 0;
    long k = 0;
    for (long b = 0; b < nb; b++) {
        const int q = ps->post_of[b];
        const long ib = b - ps->first[q];
        const double ab = ps->spec[q].a;
        const double rb[3] = {ps->x[b], ps->y[b], ps->z[b]};
        const int c = ps->bead_cell[b];
        const int *nbr = ps->cell_nbr + 27 * (size_t)c;
        ps->nl_start[b] = k;
        for (int t = 0; t < ps->cell_nnbr[c]; t++) {
            const int cn = nbr[t];
            for (int m = ps->cell_start[cn]; m < ps->cell_start[cn + 1]; m++) {
                const long j = ps->cell_beads[m];
                if (!partner(ps, b, q, ib, j)) continue;
                double d[3];
                const double rl = ab + ps->spec[ps->post_of[j]].a + skin;
                if (!(separation(ps, rb, j, d) < rl * rl)) continue;
                if (k >= ps->nl_cap) return 0;
                /* insert in increasing index (a bead has a few partners) */
                long i = k++;
                while (i > ps->nl_start[b] && ps->nl_j[i - 1] > j) {
                    ps->nl_j[i] = ps->nl_j[i - 1];
                    i--;
                }
                ps->nl_j[i] = (int)j;
            }
        }
    }
    ps->nl_start[nb] = k;
    memcpy(ps->x_ref, ps->x, (size_t)nb * sizeof(double));
    memcpy(ps->y_ref, ps->y, (size_t)nb * sizeof(double));
    memcpy(ps->z_ref, ps->z, (size_t)nb * sizeof(double));
    ps->nl_nb = nb;
    return 1;
}

/* The list still holds every pair closer than r0: built for these beads and
 * no bead has moved skin/2 since (then no pair can have closed a gap of
 * skin). A non-finite position fails the test. */
static int list_valid(const cp_posts *ps)
{
    const long nb = ps->nbeads;
    if (ps->nl_nb != nb || nb == 0) return 0;
    const double h = 0.5 * ps->par.skin, lim = h * h;
    int ok = 1;
    for (long b = 0; b < nb; b++) {
        const double dx = ps->x[b] - ps->x_ref[b], dy = ps->y[b] - ps->y_ref[b],
                     dz = ps->z[b] - ps->z_ref[b];
        ok &= dx * dx + dy * dy + dz * dz <= lim;
    }
    return ok;
}

/* Bring the neighbour list up to date (one thread); sets nl_ok. */
static void update_list(cp_posts *ps)
{
    ps->nl_ok = list_valid(ps) || build_list(ps);
}

/* Steric forces on bead b (added to f[b]), and the walls: its listed
 * partners within their Morse range, in increasing index (from_list = 1),
 * or every partner in the 27 neighbouring cells of the cell list, in cell
 * order (a list that did not fit). */
static void bead_steric(cp_posts *ps, long b, int from_list)
{
    const int q = ps->post_of[b];
    const long ib = b - ps->first[q];
    const double ab = ps->spec[q].a;
    const double rb[3] = {ps->x[b], ps->y[b], ps->z[b]};
    double F[3] = {0.0, 0.0, 0.0};
    if (from_list) {
        for (long k = ps->nl_start[b]; k < ps->nl_start[b + 1]; k++)
            pair_force(ps, rb, ab, ps->nl_j[k], F);
    } else {
        const int c = ps->bead_cell[b];
        const int *nbr = ps->cell_nbr + 27 * (size_t)c;
        for (int t = 0; t < ps->cell_nnbr[c]; t++) {
            const int cn = nbr[t];
            for (int m = ps->cell_start[cn]; m < ps->cell_start[cn + 1]; m++) {
                const long j = ps->cell_beads[m];
                if (partner(ps, b, q, ib, j)) pair_force(ps, rb, ab, j, F);
            }
        }
    }
    wall_force(ps, rb, ib, ab, F);
    ps->fx[b] += F[0];
    ps->fy[b] += F[1];
    ps->fz[b] += F[2];
}

void cp_posts_forces(cp_posts *ps)
{
    const int np = ps->nposts;
    const long nb = ps->nbeads;
    /* nowait: the neighbour list reads only positions; the single's
     * barrier then also ends every thread's elastic share */
#pragma omp for schedule(static) nowait
    for (int q = 0; q < np; q++) post_elastic(ps, q);
#pragma omp single
    update_list(ps);
    const int from_list = ps->nl_ok; /* the single's barrier published it */
#pragma omp for schedule(static)
    for (long b = 0; b < nb; b++) bead_steric(ps, b, from_list);
}

/* One thread, no barrier: each bead gets the same sums in the same order as
 * above, so the forces are the same bit for bit. */
void cp_posts_forces_alone(cp_posts *ps)
{
    for (int q = 0; q < ps->nposts; q++) post_elastic(ps, q);
    update_list(ps);
    for (long b = 0; b < ps->nbeads; b++) bead_steric(ps, b, ps->nl_ok);
}

/* r += dt (u + M F) for bead b */
static inline __attribute__((always_inline)) void advance_bead(cp_posts *ps, long b)
{
    const double dt = ps->par.dt;
    const int fluid = !ps->par.no_fluid, mob = ps->par.use_mobility || ps->par.no_fluid;
    const double M = mob ? 1.0 / (6.0 * M_PI * ps->par.eta * ps->spec[ps->post_of[b]].a) : 0.0;
    double vx = M * ps->fx[b], vy = M * ps->fy[b], vz = M * ps->fz[b];
    if (fluid) { vx += ps->ux[b]; vy += ps->uy[b]; vz += ps->uz[b]; }
    ps->x[b] += dt * vx;
    ps->y[b] += dt * vy;
    ps->z[b] += dt * vz;
}

void cp_posts_advance(cp_posts *ps)
{
#pragma omp for schedule(static)
    for (long b = 0; b < ps->nbeads; b++) advance_bead(ps, b);
}

void cp_posts_advance_span(cp_posts *ps, long b0, long b1)
{
    for (long b = b0; b < b1; b++) advance_bead(ps, b);
}

/* ---- diagnostics ------------------------------------------------------------ */

double cp_posts_energy(const cp_posts *ps)
{
    const cp_posts_params *p = &ps->par;
    const int n[3] = {p->nx, p->ny, p->nz};
    double E = 0.0;
    for (int q = 0; q < ps->nposts; q++) {
        const cp_post_spec *s = &ps->spec[q];
        const long b0 = ps->first[q];
        const double kb = s->kappa_b / s->l0;
        double tp[3] = {0.0, 0.0, 1.0};
        for (int i = 0; i < s->nbeads - 1; i++) {
            const long b = b0 + i;
            double d[3] = {ps->x[b + 1] - ps->x[b], ps->y[b + 1] - ps->y[b],
                           ps->z[b + 1] - ps->z[b]};
            double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            E += 0.5 * s->k_s * (L - s->l0) * (L - s->l0);
            double c = (tp[0] * d[0] + tp[1] * d[1] + tp[2] * d[2]) / L;
            E += kb * (1.0 - c);
            for (int a = 0; a < 3; a++) tp[a] = d[a] / L;
        }
        const double ex = ps->x[b0] - s->x0, ey = ps->y[b0] - s->y0, ez = ps->z[b0] - s->d;
        E += 0.5 * p->k_anchor * (ex * ex + ey * ey + ez * ez);
    }
    /* steric pairs i < j: O(nbeads^2), a diagnostic for tests and small scenes */
    for (long i = 0; i < ps->nbeads; i++) {
        const int qi = ps->post_of[i];
        const double ai = ps->spec[qi].a;
        const double ri[3] = {ps->x[i], ps->y[i], ps->z[i]};
        for (long j = i + 1; j < ps->nbeads; j++) {
            const int qj = ps->post_of[j];
            if (qj == qi && j - i == 1) continue;
            double d[3] = {ri[0] - ps->x[j], ri[1] - ps->y[j], ri[2] - ps->z[j]};
            for (int a = 0; a < 3; a++)
                if (p->periodic[a]) d[a] -= n[a] * nearbyint(d[a] / n[a]);
            E += morse_energy(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]),
                              ai + ps->spec[qj].a, p->morse_eps, p->morse_alpha);
        }
        for (int a = 0; a < 3; a++) {
            if (p->periodic[a]) continue;
            if (!(a == 2 && i == ps->first[qi]))
                E += morse_energy(ri[a], ai, p->wall_eps, p->wall_alpha);
            E += morse_energy(n[a] - ri[a], ai, p->wall_eps, p->wall_alpha);
        }
    }
    return E;
}

void cp_posts_external_force(const cp_posts *ps, double ext[3])
{
    const cp_posts_params *p = &ps->par;
    const int n[3] = {p->nx, p->ny, p->nz};
    ext[0] = ext[1] = ext[2] = 0.0;
    for (int q = 0; q < ps->nposts; q++) {
        const cp_post_spec *s = &ps->spec[q];
        const long b0 = ps->first[q];
        ext[0] -= p->k_anchor * (ps->x[b0] - s->x0);
        ext[1] -= p->k_anchor * (ps->y[b0] - s->y0);
        ext[2] -= p->k_anchor * (ps->z[b0] - s->d);
        for (long b = b0; b < ps->first[q + 1]; b++) {
            const double r[3] = {ps->x[b], ps->y[b], ps->z[b]};
            for (int a = 0; a < 3; a++) {
                if (p->periodic[a]) continue;
                if (!(a == 2 && b == b0)) ext[a] += morse_force(r[a], s->a, p->wall_eps, p->wall_alpha);
                ext[a] -= morse_force(n[a] - r[a], s->a, p->wall_eps, p->wall_alpha);
            }
        }
    }
}
