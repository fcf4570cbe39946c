/* step.c — the coupled time step; the order of operations is in step.h. */
#include "step.h"

#include <math.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

void cp_coupled_params_default(cp_coupled_params *p)
{
    p->k_chem = 1;
    p->k_ib = 1;
    p->freeze_posts = 0;
    p->timing = 0;
    p->alone_below = -1;
}

static double wtime(void)
{
#ifdef _OPENMP
    return omp_get_wtime();
#else
    return 0;
#endif
}

static int team_size(void)
{
#ifdef _OPENMP
    return omp_get_num_threads();
#else
    return 1;
#endif
}

/* Add t - *t0 to phase k (thread 0 only) and restart the clock at t: a phase
 * that ended at time t (which another thread may have taken). */
static void tick_at(cp_coupled *s, int k, double t, double *t0)
{
    if (!s->timing) return;
#ifdef _OPENMP
    if (omp_get_thread_num() != 0) return;
#endif
    if (t < *t0) t = *t0; /* the other thread's clock ran ahead of ours */
    s->t_phase[k] += t - *t0;
    *t0 = t;
}

/* The same for a phase that ends now. */
static void tick(cp_coupled *s, int k, double *t0)
{
    if (s->timing) tick_at(s, k, wtime(), t0);
}

cp_status cp_coupled_create(cp_coupled **out, const cp_coupled_params *p,
                            cp_lbm *lbm, cp_posts *posts, cp_ib *ib,
                            cp_ard *ard, int nenz, const cp_enzyme *enz,
                            cp_msg *msg)
{
    *out = NULL;
    if (!lbm) return cp_fail(msg, CP_ERR_PARAM, "coupled step needs a lattice");
    if (p->k_chem < 1 || p->k_ib < 1)
        return cp_fail(msg, CP_ERR_PARAM,
                       "sub-cycling intervals must be >= 1 (chemistry %d, IB %d)",
                       p->k_chem, p->k_ib);
    if ((posts == NULL) != (ib == NULL))
        return cp_fail(msg, CP_ERR_PARAM,
                       "posts and the immersed boundary come together");
    if (nenz < 0 || nenz > CP_MAX_ENZYMES)
        return cp_fail(msg, CP_ERR_PARAM, "%d enzymes: at most %d", nenz,
                       CP_MAX_ENZYMES);
    if (nenz > 0 && (!ard || !posts))
        return cp_fail(msg, CP_ERR_PARAM,
                       "enzymes need species and posts to sit on");
    if (ard) {
        if (ard->nx != lbm->nx || ard->ny != lbm->ny || ard->nz != lbm->nz)
            return cp_fail(msg, CP_ERR_PARAM,
                           "species grid %dx%dx%d differs from the lattice %dx%dx%d",
                           ard->nx, ard->ny, ard->nz, lbm->nx, lbm->ny, lbm->nz);
        for (int a = 0; a < 3; a++)
            if (ard->periodic[a] != lbm->periodic[a])
                return cp_fail(msg, CP_ERR_PARAM,
                               "species and lattice disagree on periodic axis %d", a);
        if (fabs(ard->dt - p->k_chem) > 1e-12)
            return cp_fail(msg, CP_ERR_PARAM,
                           "chemistry time step %.6g must equal its sub-cycling "
                           "interval %d (steps)",
                           ard->dt, p->k_chem);
    }
    if (posts) {
        if (fabs(posts->par.dt - p->k_ib) > 1e-12)
            return cp_fail(msg, CP_ERR_PARAM,
                           "bead time step %.6g must equal the IB sub-cycling "
                           "interval %d (steps)",
                           posts->par.dt, p->k_ib);
        if (posts->par.nx != lbm->nx || posts->par.ny != lbm->ny ||
            posts->par.nz != lbm->nz)
            return cp_fail(msg, CP_ERR_PARAM, "posts' chamber differs from the lattice");
    }
    for (int e = 0; e < nenz; e++) {
        const cp_enzyme *z = &enz[e];
        if (z->reactant < 0 || z->reactant >= ard->nspecies)
            return cp_fail(msg, CP_ERR_PARAM,
                           "enzyme %d: reactant species %d does not exist (%d species)",
                           e, z->reactant, ard->nspecies);
        if (z->product >= ard->nspecies || z->product == z->reactant)
            return cp_fail(msg, CP_ERR_PARAM,
                           "enzyme %d: product species %d is not a valid other species",
                           e, z->product);
        if (!(z->rate >= 0) || !isfinite(z->rate) || !(z->K_M > 0) ||
            !isfinite(z->K_M))
            return cp_fail(msg, CP_ERR_PARAM,
                           "enzyme %d: rate %.6g must be >= 0 and K_M %.6g > 0", e,
                           z->rate, z->K_M);
        if (!ard->src[z->reactant] || (z->product >= 0 && !ard->src[z->product]))
            return cp_fail(msg, CP_ERR_PARAM,
                           "enzyme %d: its species need a source field "
                           "(cp_ard_species.use_source = 1)", e);
        /* worst case C -> 0: the rate is r_m C / K_M, a first-order decay */
        CP_TRY(cp_ard_check_reaction(ard->name[z->reactant], z->rate, z->K_M,
                                     ard->dt, msg));
    }

    cp_coupled *s = cp_alloc(sizeof *s);
    if (!s) return cp_fail(msg, CP_ERR_NOMEM, "cannot allocate the coupled step");
    s->lbm = lbm;
    s->posts = posts;
    s->ib = ib;
    s->ard = ard;
    s->nenz = nenz;
    for (int e = 0; e < nenz; e++) {
        s->enz[e] = enz[e];
        if (enz[e].product >= 0) s->has_product[enz[e].product] = 1;
    }
    s->k_chem = p->k_chem;
    s->k_ib = p->k_ib;
    s->freeze_posts = p->freeze_posts;
    s->timing = p->timing;
    {
        long below = p->alone_below >= 0 ? p->alone_below : CP_COUPLED_ALONE_BELOW;
        s->alone = posts && posts->nbeads < below;
    }
    lbm->use_force_field = 1;
    if (posts) {
        long nb = posts->nbeads;
        s->cbead = cp_alloc((size_t)(nb > 0 ? nb : 1) * sizeof(double));
        s->rbead = cp_alloc((size_t)(nb > 0 ? nb : 1) * sizeof(double));
        s->enz_of_bead = cp_alloc((size_t)(nb > 0 ? nb : 1) * sizeof(int));
        s->prev = cp_alloc((size_t)(nb > 0 ? 3 * nb : 3) * sizeof(double));
        s->coated = cp_alloc((size_t)(nb > 0 ? nb : 1) * sizeof(long));
        if (!s->cbead || !s->rbead || !s->enz_of_bead || !s->prev || !s->coated) {
            cp_coupled_destroy(&s);
            return cp_fail(msg, CP_ERR_NOMEM, "cannot allocate bead scratch");
        }
        for (long b = 0; b < nb; b++) {
            int coat = posts->spec[posts->post_of[b]].coating;
            s->enz_of_bead[b] = -1;
            for (int e = 0; e < nenz; e++)
                if (enz[e].coating == coat && coat != CP_COAT_NONE) {
                    s->enz_of_bead[b] = e;
                    break;
                }
            if (s->enz_of_bead[b] >= 0) s->coated[s->ncoated++] = b;
        }
        cp_status st = cp_ib_set_positions(ib, nb, posts->x, posts->y, posts->z);
        if (st != CP_OK) {
            cp_coupled_destroy(&s);
            return cp_fail(msg, st, "posts do not fit the immersed boundary "
                                    "(capacity or non-finite position)");
        }
    }
    s->status = CP_OK;
    *out = s;
    return CP_OK;
}

void cp_coupled_destroy(cp_coupled **sp)
{
    if (!sp || !*sp) return;
    cp_coupled *s = *sp;
    cp_free(s->cbead);
    cp_free(s->rbead);
    cp_free(s->enz_of_bead);
    cp_free(s->prev);
    cp_free(s->coated);
    cp_free(s);
    *sp = NULL;
}

cp_status cp_coupled_use_moments(cp_coupled *s, cp_tau1 *t, cp_msg *msg)
{
    if (t && t->lbm != s->lbm)
        return cp_fail(msg, CP_ERR_PARAM, "the moment kernel is bound to another lattice");
    s->tau1 = t;
    return CP_OK;
}

/* Reset the force field to the lattice's constant body force (zero in most
 * scenes; each thread its own rows). The sweeps read only the field once the
 * coupled step owns it, so a constant body force has to live in it. */
static void zero_force(cp_lbm *l)
{
    size_t r0, r1;
    cp_team_rows((size_t)l->ny * l->nz, &r0, &r1);
    size_t c0 = r0 * l->nx, n = (r1 - r0) * l->nx;
    const double *b = l->body_force;
    if (b[0] == 0 && b[1] == 0 && b[2] == 0) {
        memset(l->fx + c0, 0, n * sizeof(cp_real));
        memset(l->fy + c0, 0, n * sizeof(cp_real));
        memset(l->fz + c0, 0, n * sizeof(cp_real));
    } else {
        for (size_t c = c0; c < c0 + n; c++) {
            l->fx[c] = (cp_real)b[0];
            l->fy[c] = (cp_real)b[1];
            l->fz[c] = (cp_real)b[2];
        }
    }
    cp_team_barrier();
}

/* (The IB, posts and FTCS kernels called below end with a barrier of their
 * own, so no extra one follows them; their _alone twins have none.) */

/* Michaelis-Menten rate of bead b for reactant j (sink: negative). */
static inline void bead_rate(cp_coupled *s, int j, long b)
{
    int e = s->enz_of_bead[b];
    double r = 0;
    if (e >= 0 && s->enz[e].reactant == j) {
        double c = s->cbead[b] > 0 ? s->cbead[b] : 0;
        r = s->enz[e].rate * c / (s->enz[e].K_M + c);
    }
    s->rbead[b] = -r;
}

/* Step 2: Michaelis-Menten rates at coated beads, spread as sinks/sources
 * into the source fields (cleared by cp_ard_set_force this step). team = 1:
 * every thread calls it (work-shared); team = 0: one thread alone. */
static inline __attribute__((always_inline)) void enzymes(cp_coupled *s, const int team)
{
    cp_ard *a = s->ard;
    const long nb = s->posts->nbeads;
    for (int j = 0; j < a->nspecies; j++) {
        int used = 0;
        for (int e = 0; e < s->nenz; e++) used |= s->enz[e].reactant == j;
        if (!used) continue;
        /* concentration of species j at every bead, then the rates */
        /* only coated beads react: the others keep rate 0 (set at
         * creation, never written) and the spread skips them */
        const long nc = s->ncoated;
        const long *cb = s->coated;
        if (team) {
            /* each thread its share of the coated beads: C there, then the
             * rate (one barrier for both) */
            size_t k0, k1;
            cp_team_rows((size_t)nc, &k0, &k1);
            cp_ib_interp_scalar_some_alone(s->ib, a->c[j], (long)(k1 - k0), cb + k0, s->cbead);
            for (size_t k = k0; k < k1; k++) bead_rate(s, j, cb[k]);
            cp_team_barrier();
            cp_ib_spread_scalar(s->ib, s->rbead, a->src[j]);
        } else {
            cp_ib_interp_scalar_some_alone(s->ib, a->c[j], nc, cb, s->cbead);
            for (long k = 0; k < nc; k++) bead_rate(s, j, cb[k]);
            cp_ib_spread_scalar_alone(s->ib, s->rbead, a->src[j]);
        }
        /* the same amounts appear as the product species */
        for (int e = 0; e < s->nenz; e++) {
            int p = s->enz[e].product;
            if (s->enz[e].reactant != j || p < 0) continue;
            if (team) {
#pragma omp for schedule(static)
                for (long b = 0; b < nb; b++)
                    s->cbead[b] = s->enz_of_bead[b] == e ? -s->rbead[b] : 0.0;
                cp_ib_spread_scalar(s->ib, s->cbead, a->src[p]);
            } else {
                for (long b = 0; b < nb; b++)
                    s->cbead[b] = s->enz_of_bead[b] == e ? -s->rbead[b] : 0.0;
                cp_ib_spread_scalar_alone(s->ib, s->cbead, a->src[p]);
            }
        }
    }
}

/* After the FTCS step: where the positivity limit cut a reactant's sink,
 * take the same amount back from the product it would have made. Exact
 * when each product comes from one reactant (the scenes here); with the
 * reaction-step check met the limit does not fire at all. */
static void balance_products(cp_coupled *s)
{
    cp_ard *a = s->ard;
    for (int e = 0; e < s->nenz; e++) {
        int r = s->enz[e].reactant, p = s->enz[e].product;
        if (p < 0) continue;
        size_t r0, r1;
        cp_team_rows(a->nrows, &r0, &r1);
        for (size_t c = r0 * a->nx; c < r1 * a->nx; c++) {
            /* src_p = requested production, src_r = applied (negative) sink */
            double excess = (double)a->src[p][c] + (double)a->src[r][c];
            if (excess > 0) {
                double v = (double)a->c[p][c] - a->dt * excess;
                a->c[p][c] = (cp_real)(v > 0 ? v : 0);
                a->src[p][c] = (cp_real)((double)a->src[p][c] - excess);
            }
        }
        cp_team_barrier();
    }
}

/* Beads moved to a non-finite position: record which (one thread). */
static void bead_blowup(cp_coupled *s, cp_status st, long n)
{
    const cp_posts *ps = s->posts;
    if (s->status != CP_OK) return;
    long b = 0;
    while (b < ps->nbeads - 1 && isfinite(ps->x[b]) && isfinite(ps->y[b]) &&
           isfinite(ps->z[b]))
        b++;
    s->status = st;
    cp_fail(&s->msg, st,
            "step %ld: bead %ld of post %d, last at cell (%d, %d, %d), moved "
            "to a non-finite position (the posts blew up); lower the time "
            "step or the forcing",
            n, b, ps->post_of[b], (int)floor(s->prev[3 * b]),
            (int)floor(s->prev[3 * b + 1]), (int)floor(s->prev[3 * b + 2]));
}

/* Step 5 for beads [b0, b1), fused per bead: u^n at r^n (the stencils of
 * the last binding), r^{n+k}, and the new stencil; no barrier. Each bead is
 * touched by one thread only, so any split gives the same bits. */
static void beads_span(cp_coupled *s, long b0, long b1)
{
    cp_posts *ps = s->posts;
    const cp_lbm *l = s->lbm;
    cp_ib_interp_vec_span(s->ib, b0, b1, l->ux, l->uy, l->uz, ps->ux, ps->uy, ps->uz);
    for (long b = b0; b < b1; b++) {
        s->prev[3 * b] = ps->x[b];
        s->prev[3 * b + 1] = ps->y[b];
        s->prev[3 * b + 2] = ps->z[b];
    }
    cp_posts_advance_span(ps, b0, b1);
    cp_ib_stencil_span(s->ib, b0, b1, ps->x, ps->y, ps->z);
}

/* The amounts the sources added this chemistry step, into the running
 * totals (one thread; fixed order). */
static void reaction_totals(cp_coupled *s)
{
    for (int j = 0; j < s->ard->nspecies; j++) {
        double q = cp_ard_source_total(s->ard, j);
        if (q < 0) s->consumed[j] -= q;
        else s->produced[j] += q;
    }
}

/* The end of step n (one thread). */
static void step_end(cp_coupled *s, long n)
{
    s->force_valid = 1;
    s->step = n + 1;
    s->lbm->step = n + 1;
}

/* The end of step 5 and of the step (one thread): tile bins, blow-up
 * report, counters. */
static void beads_finish(cp_coupled *s, long n)
{
    cp_status st = cp_ib_bin(s->ib, s->posts->nbeads);
    if (st != CP_OK) bead_blowup(s, st, n);
    step_end(s, n);
}

/* Step 5 and the step's end by one thread (few beads), with this step's
 * reaction totals, summed before anyone clears the sources. */
static void beads_alone(cp_coupled *s, long n, int do_enz)
{
    if (do_enz) reaction_totals(s);
    beads_span(s, 0, s->posts->nbeads);
    beads_finish(s, n);
}

/* Step n -> n + 1 (all threads, n from the caller: with few beads the step
 * ends in a "single nowait" that writes s->step while the other threads may
 * already be in the next step). */
static void step_n(cp_coupled *s, const long n)
{
    cp_lbm *l = s->lbm;
    const int do_ib = s->posts && n % s->k_ib == 0;
    const int do_chem = s->ard && n % s->k_chem == 0;
    const int do_enz = do_chem && s->nenz > 0;
    /* Few beads (the paper's scenes: 10-125): the IB, posts and enzyme work
     * is a few microseconds, less than the dozen team barriers its parallel
     * form costs, so one thread does each whole phase inside one "single"
     * (one barrier per phase, none after the bead update when it can be
     * spared). Same operations, same order: bitwise the same result as the
     * team path (tests/step/test_step_threads). */
    const int alone = s->alone;
    double t0 = s->timing ? wtime() : 0;

    /* 1-2. forces and reactions at time n */
    /* the FTCS and the bead update of the last step read the other
     * threads' boundary planes of u (and C): take those lines back for the
     * sweep (and the FTCS) that rewrite them */
    if (team_size() > 1) { /* a hint only: the same results either way */
        cp_lbm_claim_moments(l);
        if (s->ard && do_chem) cp_ard_claim_next(s->ard);
    }
    if (do_ib || do_chem || !s->force_valid) {
        /* the field = the constant body force + the buoyancy (one pass that
         * also resets it and clears the enzymes' source fields), then the IB
         * forces spread on top */
        /* with few beads fx, fy hold the body force except where the last
         * spread wrote: those cells are reset in the single below */
        const int keep = alone && s->ard && s->footprint_valid;
        if (s->ard)
            cp_ard_set_force(s->ard, l->body_force, keep ? NULL : l->fx, keep ? NULL : l->fy,
                             l->fz, do_enz);
        else zero_force(l);
        tick(s, CP_PHASE_BUOY, &t0);
        if (alone) {
#pragma omp single
            {
                if (do_ib || !s->force_valid) cp_posts_forces_alone(s->posts);
                if (keep) {
                    cp_ib_footprint_fill(s->ib, l->fx, (cp_real)l->body_force[0]);
                    cp_ib_footprint_fill(s->ib, l->fy, (cp_real)l->body_force[1]);
                }
                cp_ib_spread_vec_alone(s->ib, s->posts->fx, s->posts->fy, s->posts->fz,
                                       l->fx, l->fy, l->fz);
                if (s->ard) {
                    cp_ib_footprint_save(s->ib);
                    s->footprint_valid = 1;
                }
                s->t_split = s->timing ? wtime() : 0;
                if (do_enz) enzymes(s, 0);
                /* set here, before this single's barrier, so that no thread
                 * reads it while the nowait bead update below writes */
                s->force_valid = 1;
            }
            /* thread 0 splits the phase at the time the single recorded */
            tick_at(s, CP_PHASE_IB, s->t_split, &t0);
        } else {
            if (s->posts) {
                if (do_ib || !s->force_valid) cp_posts_forces(s->posts);
                cp_ib_spread_vec(s->ib, s->posts->fx, s->posts->fy, s->posts->fz,
                                 l->fx, l->fy, l->fz);
            }
            tick(s, CP_PHASE_IB, &t0);
            if (do_enz) enzymes(s, 1);
        }
        tick(s, CP_PHASE_ENZ, &t0);
    }
    /* 3. fluid */
    if (s->tau1) cp_tau1_sweep(s->tau1, (int)(n & 1));
    else cp_lbm_sweep(l, (int)(n & 1), 1);
    tick(s, CP_PHASE_LBM, &t0);
    /* 4. chemistry */
    if (do_chem) {
        cp_ard_step(s->ard, l->ux, l->uy, l->uz);
        if (s->nenz > 0) {
            balance_products(s);
            /* with few beads the bead update's single does it (below); else
             * nowait: the sources are final (balance_products ended with a
             * barrier) and are cleared again only in the next step's
             * cp_ard_set_force, behind the barrier that ends the team path's
             * step */
            if (!(alone && do_ib && !s->freeze_posts)) {
#pragma omp single nowait
                reaction_totals(s);
            }
        }
        tick(s, CP_PHASE_FTCS, &t0);
    }
    /* 5. beads, and the step's end in the same single */
    if (do_ib && !s->freeze_posts) {
        /* does the next step begin with the force-field pass? */
        const int next_forces = (n + 1) % s->k_ib == 0 || (s->ard && (n + 1) % s->k_chem == 0);
        if (alone && next_forces) {
            /* nowait: the other threads go on into the next step's force
             * field pass (it reads C and writes the force and source fields,
             * which the bead update does not touch); its first barrier waits
             * for this thread, so the next step's bead forces see the new
             * positions. (A next step without that pass would start with
             * the sweep, which rewrites the velocities read here: then the
             * barrier stays.) */
            /* (the next step clears the sources only after the first
             * barrier of its force pass, which waits for this thread) */
#pragma omp single nowait
            beads_alone(s, n, do_enz);
        } else if (alone) {
#pragma omp single
            beads_alone(s, n, do_enz);
        } else {
            size_t b0, b1;
            cp_team_rows((size_t)s->posts->nbeads, &b0, &b1);
            beads_span(s, (long)b0, (long)b1);
            cp_team_barrier();
#pragma omp single
            beads_finish(s, n);
        }
        tick(s, CP_PHASE_BEADS, &t0);
        return;
    }
#pragma omp single
    step_end(s, n);
}

void cp_coupled_step(cp_coupled *s)
{
    const long n = s->step; /* every thread reads it before anyone writes */
    cp_team_barrier();
    step_n(s, n);
    cp_team_barrier(); /* the next call's read of s->step comes after the write */
}

void cp_coupled_run(cp_coupled *s, long nsteps)
{
    const long start = s->step;
#pragma omp parallel
    {
        /* each thread counts the steps itself: s->step is written by the
         * thread that ends a step, possibly while others are in the next */
        for (long n = start; n < start + nsteps; n++) step_n(s, n);
    }
}

cp_status cp_coupled_check(const cp_coupled *s, double rho_min, double rho_max,
                           cp_msg *msg)
{
    if (s->status != CP_OK) {
        if (msg) *msg = s->msg;
        return s->status;
    }
    const cp_lbm *l = s->lbm;
    double umax = 0;
    size_t cmax = 0;
    for (size_t c = 0; c < l->ncells; c++) {
        double r = l->rho[c];
        double u2 = (double)l->ux[c] * l->ux[c] + (double)l->uy[c] * l->uy[c] +
                    (double)l->uz[c] * l->uz[c];
        if (!(r >= rho_min && r <= rho_max) || !isfinite(u2)) {
            int x = (int)(c % (size_t)l->nx), y = (int)(c / (size_t)l->nx % (size_t)l->ny),
                z = (int)(c / ((size_t)l->nx * l->ny));
            return cp_fail(msg, CP_ERR_UNSTABLE,
                           "step %ld: cell (%d, %d, %d) has density %.6g "
                           "(bounds [%.4g, %.4g]) and |u|^2 = %.6g (lattice units)",
                           s->step, x, y, z, r, rho_min, rho_max, u2);
        }
        if (u2 > umax) {
            umax = u2;
            cmax = c;
        }
    }
    umax = sqrt(umax);
    if (umax > CP_LBM_UMAX) {
        int x = (int)(cmax % (size_t)l->nx), y = (int)(cmax / (size_t)l->nx % (size_t)l->ny),
            z = (int)(cmax / ((size_t)l->nx * l->ny));
        cp_msg m;
        cp_lbm_check_velocity(umax, &m);
        return cp_fail(msg, CP_ERR_UNSTABLE, "step %ld: cell (%d, %d, %d): %s",
                       s->step, x, y, z, m.text);
    }
    const double nu = (l->tau - 0.5) / 3.0;
    if (umax / nu > CP_LBM_CELL_RE_MAX) {
        int x = (int)(cmax % (size_t)l->nx), y = (int)(cmax / (size_t)l->nx % (size_t)l->ny),
            z = (int)(cmax / ((size_t)l->nx * l->ny));
        return cp_fail(msg, CP_ERR_UNSTABLE,
                       "step %ld: the cell Reynolds number |u| dx / nu = %.4g at cell (%d, %d, "
                       "%d) exceeds %g (|u| = %.4g, nu = %.4g, tau = %.6g, lattice units): the "
                       "lattice Boltzmann flow is no longer accurate there (near tau = 1/2 it "
                       "ends tens of percent off while staying finite); use a larger tau (a "
                       "larger dt or nu) or a weaker forcing",
                       s->step, umax / nu, x, y, z, CP_LBM_CELL_RE_MAX, umax, nu, l->tau);
    }
    if (s->ard) {
        const cp_ard *a = s->ard;
        for (int j = 0; j < a->nspecies; j++)
            for (size_t c = 0; c < a->ncells; c++) {
                double v = a->c[j][c];
                if (!(v >= 0) || !isfinite(v)) {
                    int x = (int)(c % (size_t)a->nx), y = (int)(c / (size_t)a->nx % (size_t)a->ny),
                        z = (int)(c / ((size_t)a->nx * a->ny));
                    return cp_fail(msg, CP_ERR_UNSTABLE,
                                   "step %ld: species %s at cell (%d, %d, %d) is %.6g",
                                   s->step, a->name[j], x, y, z, v);
                }
            }
    }
    return CP_OK;
}
