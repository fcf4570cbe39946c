/* sim.c — scenario -> kernels (lattice units), setup checks, checkpoints. */
#include "sim.h"

#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "checkpoint.h"

/* Coating of enzyme k named name: catalase and urease have their own ids. */
static int coating_of(const char *name, int k)
{
    if (strcasecmp(name, "CAT") == 0 || strcasecmp(name, "catalase") == 0) return CP_COAT_CAT;
    if (strcasecmp(name, "UR") == 0 || strcasecmp(name, "urease") == 0) return CP_COAT_UR;
    return CP_COAT_USER + k;
}

/* Relative change of nu_lattice = (tau - 1/2)/3 when tau is set to 1. */
static double tau1_nu_change(double tau) { return 0.5 / (tau - 0.5) - 1.0; }

/* The fluid kernel of p: populations always work; moments need tau = 1
 * (after the adjustment of cp_sim_params_make). The message names the key
 * and the dt that gives tau = 1. */
static cp_status kernel_check(const cp_scenario *s, const cp_sim_params *p, cp_msg *msg)
{
    if (p->lbm_kernel != 1) return CP_OK;
    cp_msg m;
    if (cp_tau1_check(&p->lp, &m) == CP_OK) return CP_OK;
    if (p->lp.tau != 1.0)
        return cp_fail(msg, CP_ERR_PARAM,
                       "[numerics] lbm_kernel = moments needs tau = 1: tau = %.6g would change "
                       "nu by %+.3g %% (limit %.3g %%); give [fluid] dt = %.6g s (tau = 1) or "
                       "lbm_kernel = populations",
                       p->tau_scenario, 100 * tau1_nu_change(p->tau_scenario),
                       100 * CP_SIM_TAU1_NU_TOL, s->dt * 0.5 / (p->tau_scenario - 0.5));
    return cp_fail(msg, CP_ERR_PARAM, "[numerics] lbm_kernel = moments: %s; use collision = bgk",
                   m.text);
}

void cp_sim_params_free(cp_sim_params *p)
{
    free(p->specs);
    p->specs = NULL;
}

cp_status cp_sim_params_make(const cp_scenario *s, cp_sim_params *p, cp_msg *msg)
{
    memset(p, 0, sizeof *p);
    const cp_lattice_units *u = &s->lu;
    const double dx = s->dx;
    if (s->n_species > CP_ARD_MAX_SPECIES)
        return cp_fail(msg, CP_ERR_PARAM, "%d species: the kernels hold at most %d",
                       s->n_species, CP_ARD_MAX_SPECIES);
    if (s->n_enzymes > CP_MAX_ENZYMES)
        return cp_fail(msg, CP_ERR_PARAM, "%d enzymes: the kernels hold at most %d",
                       s->n_enzymes, CP_MAX_ENZYMES);

    /* numerics */
    cp_coupled_params_default(&p->cp);
    p->cp.k_chem = s->chemistry_every > 0 ? s->chemistry_every : 1;
    p->cp.timing = 1; /* per-phase wall time, printed at the end (6 clock reads a step) */
    p->cp.k_ib = s->ib_every > 0 ? s->ib_every : 1;
    /* Stokes-limit scaling: every physical force is divided by s (the model
     * fluid has nu/s, dt is already s times longer, so lattice forces come
     * out s times larger and u = F/nu keeps its physical value) */
    const double fs = 1.0 / (s->stokes_scale >= 1 ? s->stokes_scale : 1.0);

    /* lattice */
    cp_lbm_params *lp = &p->lp;
    cp_lbm_params_default(lp);
    lp->nx = s->n[0];
    lp->ny = s->n[1];
    lp->nz = s->n[2];
    for (int a = 0; a < 3; a++) {
        lp->periodic[a] = s->periodic[a];
        lp->body_force[a] = cp_units_to_lattice(u, CP_Q_FORCE_DENSITY, fs * s->force_density[a]);
        p->u_init[a] = -0.5 * lp->body_force[a]; /* rho = 1 */
    }
    lp->tau = s->tau;
    lp->collision = s->collision;
    lp->magic = s->magic;
    p->lbm_kernel = s->lbm_kernel;
    p->tau_scenario = s->tau;
    if (s->lbm_kernel == 1 && fabs(tau1_nu_change(s->tau)) <= CP_SIM_TAU1_NU_TOL) lp->tau = 1.0;

    /* posts */
    cp_posts_params *pp = &p->pp;
    cp_posts_params_default(pp);
    pp->nx = s->n[0];
    pp->ny = s->n[1];
    pp->nz = s->n[2];
    for (int a = 0; a < 3; a++) pp->periodic[a] = s->periodic[a];
    pp->dt = p->cp.k_ib;
    pp->eta = (lp->tau - 0.5) / 3.0;
    if (s->n_posts > 0) {
        p->specs = calloc((size_t)s->n_posts, sizeof *p->specs);
        if (!p->specs) return cp_fail(msg, CP_ERR_NOMEM, "out of memory for %d posts", s->n_posts);
    }
    long nbeads = 0;
    for (int i = 0; i < s->n_posts; i++) {
        const cp_post *q = &s->posts[i];
        cp_post_spec *o = &p->specs[i];
        cp_post_spec_default(o);
        o->x0 = q->x / dx;
        o->y0 = q->y / dx;
        o->d = q->anchor_height / dx;
        o->nbeads = q->beads;
        o->l0 = q->bond / dx;
        o->a = q->radius / dx;
        o->kappa_b = cp_units_to_lattice(u, CP_Q_BENDING, fs * q->kappa_b);
        o->k_s = q->k_s > 0 ? cp_units_to_lattice(u, CP_Q_STIFFNESS, fs * q->k_s) : 0.0;
        o->coating = q->enzyme >= 0 ? coating_of(s->enzymes[q->enzyme].name, q->enzyme)
                                    : CP_COAT_NONE;
        o->tilt = q->tilt;
        o->tilt_azimuth = q->tilt_azimuth;
        nbeads += q->beads;
    }

    /* immersed boundary */
    cp_ib_params_default(&p->ip);
    p->ip.nx = s->n[0];
    p->ip.ny = s->n[1];
    p->ip.nz = s->n[2];
    for (int a = 0; a < 3; a++) p->ip.periodic[a] = s->periodic[a];
    p->ip.kernel = s->ib_kernel;
    p->ip.max_beads = nbeads;

    /* species */
    cp_ard_params *ap = &p->ap;
    cp_ard_params_default(ap);
    ap->nx = s->n[0];
    ap->ny = s->n[1];
    ap->nz = s->n[2];
    for (int a = 0; a < 3; a++) ap->periodic[a] = s->periodic[a];
    ap->dt = p->cp.k_chem;
    ap->nspecies = s->n_species;
    const double g_lat = cp_units_to_lattice(u, CP_Q_ACCELERATION, fs * s->g); /* buoyancy / s */
    for (int j = 0; j < s->n_species; j++) {
        const cp_species *sp = &s->species[j];
        cp_ard_species *o = &ap->sp[j];
        o->name = sp->name;
        o->D = cp_units_to_lattice(u, CP_Q_DIFFUSIVITY, sp->D);
        /* beta in m^3/mol times the lattice concentration unit 1 mol/m^3 */
        o->g_beta = g_lat * sp->beta * 1.0;
        o->c0 = cp_units_to_lattice(u, CP_Q_CONCENTRATION, sp->C0);
        o->init = NULL; /* gaussian fields are filled after create */
        for (int k = 0; k < s->n_enzymes; k++)
            if (s->enzymes[k].reactant == j || s->enzymes[k].product == j) o->use_source = 1;
    }

    /* enzymes */
    p->nenz = s->n_enzymes;
    for (int k = 0; k < s->n_enzymes; k++) {
        const cp_scenario_enzyme *e = &s->enzymes[k];
        cp_enzyme *o = &p->enz[k];
        o->coating = coating_of(e->name, k);
        o->reactant = e->reactant;
        o->product = e->product;
        o->rate = cp_units_to_lattice(u, CP_Q_RATE, e->r_m);
        o->K_M = cp_units_to_lattice(u, CP_Q_CONCENTRATION, e->K_M);
    }
    return CP_OK;
}

double cp_sim_bytes(const cp_sim_params *p)
{
    double nc = (double)p->lp.nx * p->lp.ny * p->lp.nz;
    double b = (double)cp_lbm_bytes(&p->lp);
    if (p->lbm_kernel == 1) b += (double)cp_tau1_bytes((size_t)nc);
    for (int j = 0; j < p->ap.nspecies; j++)
        b += (2.0 + p->ap.sp[j].use_source) * nc * sizeof(cp_real);
    double nb = (double)p->ip.max_beads;
    b += nb * (12 * sizeof(double) + 3 * 4 * 3 * sizeof(double) + 64);
    return b;
}

cp_status cp_sim_check(const cp_scenario *s, const cp_sim_params *p, FILE *out, cp_msg *msg)
{
    cp_status first = CP_OK;
    cp_msg m;
#define NOTE(st, name, ...)                                                                \
    do {                                                                                   \
        cp_status st_ = (st);                                                              \
        if (out) {                                                                         \
            fprintf(out, "  check %-22s %s ", name, st_ == CP_OK ? "ok  " : "FAIL");      \
            fprintf(out, __VA_ARGS__);                                                     \
            fputc('\n', out);                                                              \
        }                                                                                  \
        if (st_ != CP_OK && first == CP_OK) {                                              \
            first = st_;                                                                   \
            if (msg) *msg = m;                                                             \
        }                                                                                  \
    } while (0)

    /* lattice: the checks of cp_lbm_create, without allocating */
    const cp_lbm_params *lp = &p->lp;
    {
        cp_status st = CP_OK;
        m.text[0] = 0;
        if (lp->nx < 1 || lp->ny < 1 || lp->nz < 1)
            st = cp_fail(&m, CP_ERR_PARAM, "lattice %d x %d x %d is empty", lp->nx, lp->ny, lp->nz);
        else if (!(lp->tau > CP_LBM_TAU_MIN) || !isfinite(lp->tau))
            st = cp_fail(&m, CP_ERR_PARAM,
                         "tau = %.6g is below the stability margin %.4g; raise the viscosity "
                         "[fluid] nu or the time step [fluid] dt", lp->tau, CP_LBM_TAU_MIN);
        NOTE(st, "lattice.tau", "tau = %.6g (margin: > %.4g, tau - 1/2 = %.4g)%s%s", lp->tau,
             CP_LBM_TAU_MIN, lp->tau - 0.5, st ? ": " : "", st ? m.text : "");
    }
    if (lp->collision == CP_COLLIDE_TRT) {
        double magic = lp->magic > 0 ? lp->magic : 3.0 / 16.0;
        cp_status st = (magic > 1e-6 && magic < 1e3)
                           ? CP_OK
                           : cp_fail(&m, CP_ERR_PARAM, "TRT magic parameter %.6g is outside "
                                     "(1e-6, 1e3)", magic);
        NOTE(st, "lattice.magic", "Lambda = %.6g", magic);
    }
    {
        m.text[0] = 0;
        cp_status st = kernel_check(s, p, &m);
        if (p->lbm_kernel != 1)
            NOTE(st, "lattice.kernel", "populations (19 per cell, AA pattern)");
        else if (st != CP_OK)
            NOTE(st, "lattice.kernel", "moments: %s", m.text);
        else
            NOTE(st, "lattice.kernel",
                 "moments (tau = 1 BGK kept as drho, j: kernels/lbm_tau1.h); tau %.6g run as 1: "
                 "nu changes by %+.3g %% (limit %.3g %%)",
                 p->tau_scenario, 100 * tau1_nu_change(p->tau_scenario), 100 * CP_SIM_TAU1_NU_TOL);
    }
    {
        double f = sqrt(lp->body_force[0] * lp->body_force[0] + lp->body_force[1] * lp->body_force[1] +
                        lp->body_force[2] * lp->body_force[2]);
        cp_status st = isfinite(f) ? CP_OK
                                   : cp_fail(&m, CP_ERR_PARAM, "[body_force] is not finite");
        NOTE(st, "lattice.body_force", "|F| = %.6g (lattice force density)", f);
    }

    /* posts: cp_posts_check, with the stable-dt margin of each spring */
    if (s->n_posts > 0) {
        cp_posts_stability stab;
        memset(&stab, 0, sizeof stab);
        m.text[0] = 0;
        cp_status st = cp_posts_check(&p->pp, s->n_posts, p->specs, &stab, &m);
        NOTE(st, "posts", "%d posts, %ld beads, bead dt = %g, mobility %.4g%s%s", s->n_posts,
             (long)p->ip.max_beads, p->pp.dt, stab.mobility, st ? ": " : "", st ? m.text : "");
        if (out && st == CP_OK) {
            const char *nm[6] = {"stretch", "bend", "anchor", "morse", "wall", "total"};
            double lam[6] = {stab.lambda_stretch, stab.lambda_bend, stab.lambda_anchor,
                             stab.lambda_morse, stab.lambda_wall, stab.lambda_total};
            double dtm[6] = {stab.dt_stretch, stab.dt_bend, stab.dt_anchor, stab.dt_morse,
                             stab.dt_wall, stab.dt_total};
            for (int i = 0; i < 6; i++)
                fprintf(out, "        spring %-8s lambda = %-10.4g dt_max = %-10.4g margin dt_max/dt = %.3g\n",
                        nm[i], lam[i], dtm[i], dtm[i] / p->pp.dt);
            fprintf(out, "        stability number %.3g (<= 1 passes; %s)\n", stab.number,
                    p->pp.no_fluid ? "lambda M dt <= 1"
                                   : "lambda M dt^2 <= 4 with the fluid, kernels/POSTS.md");
            fprintf(out, "        Morse overlap at f_design: bead-bead %.4g, bead-wall %.4g (lattice)\n",
                    stab.morse_overlap, stab.wall_overlap);
        }
    }

    /* species: diffusion number */
    for (int j = 0; j < p->ap.nspecies; j++) {
        const cp_ard_species *sp = &p->ap.sp[j];
        char name[80];
        snprintf(name, sizeof name, "diffusion.%s", sp->name);
        m.text[0] = 0;
        cp_status st = cp_ard_check_diffusion(sp->name, sp->D, p->ap.dt, &m);
        NOTE(st, name, "D dt/dx^2 = %.4g (limit %.4g)%s%s", sp->D * p->ap.dt, CP_ARD_DIFF_MAX,
             st ? ": " : "", st ? m.text : "");
        if (!(sp->c0 >= 0) && first == CP_OK) {
            first = cp_fail(msg, CP_ERR_PARAM, "species %s: C0 = %g must be >= 0", sp->name, sp->c0);
        }
    }
    /* enzymes: reaction fraction at the worst case C -> 0 */
    for (int k = 0; k < p->nenz; k++) {
        const cp_enzyme *e = &p->enz[k];
        char name[80];
        snprintf(name, sizeof name, "reaction.%s", s->enzymes[k].name);
        m.text[0] = 0;
        cp_status st = cp_ard_check_reaction(p->ap.sp[e->reactant].name, e->rate, e->K_M,
                                             p->ap.dt, &m);
        NOTE(st, name, "r_m dt/(K_M dx^3) = %.4g (limit %.4g)%s%s",
             cp_ard_reaction_fraction(e->rate, e->K_M, p->ap.dt, 1.0), CP_ARD_REACT_FRAC_MAX,
             st ? ": " : "", st ? m.text : "");
    }
    /* memory */
    {
        double b = cp_sim_bytes(p);
        double nc = (double)lp->nx * lp->ny * lp->nz;
        cp_status st = nc <= 1e11 ? CP_OK
                                  : cp_fail(&m, CP_ERR_NOMEM, "lattice of %.3g cells is too "
                                            "large (limit 1e11)", nc);
        NOTE(st, "memory", "%.4g MB (%s storage)", b / 1e6, CP_REAL_NAME);
    }
#undef NOTE
    return first;
}

/* v rounded down to 3 significant digits (v > 0): a limit that, printed,
 * still passes (%.3g rounds to nearest: 3.996 would print as 4). */
static double floor_3_digits(double v)
{
    const double scale = pow(10.0, 2.0 - floor(log10(v)));
    return floor(v * scale) / scale;
}

cp_status cp_sim_check_reynolds(const cp_sim *sim, cp_msg *msg)
{
    const cp_scenario *s = sim->sc;
    if (!(s->stokes_scale > 1)) return CP_OK;
    const cp_lbm *l = sim->lbm;
    double sum = 0, vmax = -1;
    size_t cmax = 0;
    for (size_t c = 0; c < l->ncells; c++) {
        double ux = l->ux[c], uy = l->uy[c], uz = l->uz[c];
        double v = sqrt(ux * ux + uy * uy + uz * uz);
        sum += v;
        if (v > vmax) {
            vmax = v;
            cmax = c;
        }
    }
    const double mean = sum / (double)l->ncells, nu_l = (s->tau - 0.5) / 3.0;
    const double conv = s->dx / s->dt;
    const int x = (int)(cmax % (size_t)s->n[0]), y = (int)(cmax / (size_t)s->n[0] % (size_t)s->n[1]),
              z = (int)(cmax / ((size_t)s->n[0] * s->n[1]));
    const double re = mean * s->n[2] / nu_l;
    if (!(re > CP_STOKES_RE_MAX)) return CP_OK;
    /* Re grows as s at a fixed physical flow: the largest s that passes */
    const double s_ok = s->stokes_scale * CP_STOKES_RE_MAX / re;
    char fix[96];
    if (s_ok > 1) snprintf(fix, sizeof fix, "at most %.3g would pass", floor_3_digits(s_ok));
    else snprintf(fix, sizeof fix, "only stokes_scale = 1 (no scaling) would pass");
    return cp_fail(msg, CP_ERR_UNSTABLE,
                   "the scaled flow's Re = s <|u|> H / nu = %.4g exceeds %g "
                   "(mean |u| = %.4g m/s; fastest cell (%d, %d, %d) at %.4g m/s): [numerics] "
                   "stokes_scale = %g is too large for this flow, %s",
                   re, CP_STOKES_RE_MAX, mean * conv, x, y, z,
                   vmax * conv, s->stokes_scale, fix);
}

double cp_sim_peclet(const cp_sim *sim, size_t *cell)
{
    const cp_ard *a = sim->ard;
    *cell = 0;
    if (!a || a->nspecies < 1) return 0;
    double dmin = a->D[0];
    for (int j = 1; j < a->nspecies; j++)
        if (a->D[j] < dmin) dmin = a->D[j];
    const cp_lbm *l = sim->lbm;
    double umax = 0;
    for (size_t c = 0; c < l->ncells; c++) {
        double v = fmax(fabs((double)l->ux[c]), fmax(fabs((double)l->uy[c]), fabs((double)l->uz[c])));
        if (v > umax) {
            umax = v;
            *cell = c;
        }
    }
    return dmin > 0 ? umax / dmin : INFINITY;
}

void cp_sim_destroy(cp_sim *sim)
{
    cp_coupled_destroy(&sim->cpl);
    cp_tau1_destroy(&sim->tau1);
    cp_ard_destroy(&sim->ard);
    cp_ib_destroy(&sim->ib);
    cp_posts_destroy(&sim->posts);
    cp_lbm_destroy(&sim->lbm);
    cp_sim_params_free(&sim->par);
}

static cp_status prefixed(cp_msg *msg, cp_status st, const char *part, const cp_msg *m)
{
    return cp_fail(msg, st, "%s: %s", part, m->text);
}

cp_status cp_sim_create(cp_sim *sim, const cp_scenario *s, cp_msg *msg)
{
    memset(sim, 0, sizeof *sim);
    sim->sc = s;
    cp_msg m;
    cp_status st = cp_sim_params_make(s, &sim->par, msg);
    if (st != CP_OK) return st;
    cp_sim_params *p = &sim->par;
    if ((st = kernel_check(s, p, msg)) != CP_OK) {
        cp_sim_destroy(sim);
        return st;
    }
    if ((st = cp_lbm_create(&sim->lbm, &p->lp, &m)) != CP_OK) goto fail_lattice;
    {
        /* equilibrium with u = -F/(2 rho): the sweep adds F/2, so the first
         * moments give u = 0 and no checkerboard mode is excited */
        int nonzero = p->u_init[0] != 0 || p->u_init[1] != 0 || p->u_init[2] != 0;
        if (nonzero) {
            size_t nc = sim->lbm->ncells;
            cp_real *u3 = malloc(3 * nc * sizeof *u3);
            if (!u3) {
                cp_sim_destroy(sim);
                return cp_fail(msg, CP_ERR_NOMEM, "lattice: out of memory for the initial velocity");
            }
            for (int a = 0; a < 3; a++)
                for (size_t c = 0; c < nc; c++) u3[a * nc + c] = (cp_real)p->u_init[a];
            cp_lbm_init_equilibrium(sim->lbm, NULL, u3, u3 + nc, u3 + 2 * nc);
            free(u3);
        }
    }
    if (s->n_posts > 0) {
        if ((st = cp_posts_create(&sim->posts, &p->pp, s->n_posts, p->specs, &m)) != CP_OK) {
            cp_sim_destroy(sim);
            return prefixed(msg, st, "posts", &m);
        }
        if ((st = cp_ib_create(&sim->ib, &p->ip, &m)) != CP_OK) {
            cp_sim_destroy(sim);
            return prefixed(msg, st, "immersed boundary", &m);
        }
    }
    if (s->n_species > 0) {
        if ((st = cp_ard_create(&sim->ard, &p->ap, &m)) != CP_OK) {
            cp_sim_destroy(sim);
            return prefixed(msg, st, "species", &m);
        }
        for (int j = 0; j < s->n_species; j++) {
            const cp_species *sp = &s->species[j];
            if (sp->initial != CP_INITIAL_GAUSSIAN) continue;
            double r0[3] = {sp->centre[0] / s->dx, sp->centre[1] / s->dx, sp->centre[2] / s->dx};
            cp_ard_fill_gaussian(sim->ard->c[j], s->n[0], s->n[1], s->n[2], s->periodic, r0,
                                 sp->width / s->dx,
                                 cp_units_to_lattice(&s->lu, CP_Q_CONCENTRATION, sp->amplitude),
                                 cp_units_to_lattice(&s->lu, CP_Q_CONCENTRATION, sp->C0));
        }
    }
    if ((st = cp_coupled_create(&sim->cpl, &p->cp, sim->lbm, sim->posts, sim->ib, sim->ard,
                                p->nenz, p->enz, &m)) != CP_OK) {
        cp_sim_destroy(sim);
        return prefixed(msg, st, "coupled step", &m);
    }
    if (p->lbm_kernel == 1) {
        /* the moments of the equilibrium just set up */
        if ((st = cp_tau1_create(&sim->tau1, sim->lbm, &m)) != CP_OK ||
            (st = cp_coupled_use_moments(sim->cpl, sim->tau1, &m)) != CP_OK) {
            cp_sim_destroy(sim);
            return prefixed(msg, st, "moment kernel", &m);
        }
    }
    return CP_OK;
fail_lattice:
    cp_sim_destroy(sim);
    return prefixed(msg, st, "lattice", &m);
}

/* ---- checkpoints --------------------------------------------------------- */

#define CK(expr)                                                                           \
    do {                                                                                   \
        cp_status ck_s_ = (expr);                                                          \
        if (ck_s_ != CP_OK) {                                                              \
            cp_checkpoint_abort(&w);                                                       \
            return ck_s_;                                                                  \
        }                                                                                  \
    } while (0)

cp_status cp_sim_save(const cp_sim *sim, const char *path, const char *hash_text,
                      const cp_sim_counts *counts, cp_msg *msg)
{
    cp_ck_writer *w = NULL;
    CP_TRY(cp_checkpoint_begin(&w, path, hash_text, msg));
    const cp_lbm *l = sim->lbm;
    uint64_t nf = (uint64_t)CP_Q * l->stride, nc = l->ncells;
    if (sim->tau1) {
        /* the moment kernel's state of step l->step (its buffer l->step & 1) */
        static const char *const nm[4] = {"tau1.drho", "tau1.jx", "tau1.jy", "tau1.jz"};
        for (int k = 0; k < 4; k++)
            CK(cp_checkpoint_add_array(w, nm[k], CP_CK_REAL, 1, &nc, sim->tau1->state[l->step & 1][k],
                                       msg));
    } else {
        CK(cp_checkpoint_add_array(w, "lbm.f", CP_CK_REAL, 1, &nf, l->fbuf, msg));
    }
    CK(cp_checkpoint_add_i64(w, "lbm.step", l->step, msg));
    CK(cp_checkpoint_add_array(w, "lbm.fx", CP_CK_REAL, 1, &nc, l->fx, msg));
    CK(cp_checkpoint_add_array(w, "lbm.fy", CP_CK_REAL, 1, &nc, l->fy, msg));
    CK(cp_checkpoint_add_array(w, "lbm.fz", CP_CK_REAL, 1, &nc, l->fz, msg));
    if (sim->ard) {
        for (int j = 0; j < sim->ard->nspecies; j++) {
            char name[CP_CK_NAME_MAX];
            snprintf(name, sizeof name, "ard.c.%d", j);
            CK(cp_checkpoint_add_array(w, name, CP_CK_REAL, 1, &nc, sim->ard->c[j], msg));
        }
        CK(cp_checkpoint_add_i64(w, "ard.step", sim->ard->step, msg));
    }
    if (sim->posts) {
        uint64_t nb = (uint64_t)sim->posts->nbeads;
        CK(cp_checkpoint_add_array(w, "posts.x", CP_CK_F64, 1, &nb, sim->posts->x, msg));
        CK(cp_checkpoint_add_array(w, "posts.y", CP_CK_F64, 1, &nb, sim->posts->y, msg));
        CK(cp_checkpoint_add_array(w, "posts.z", CP_CK_F64, 1, &nb, sim->posts->z, msg));
    }
    const cp_coupled *c = sim->cpl;
    uint64_t ns = CP_ARD_MAX_SPECIES;
    CK(cp_checkpoint_add_i64(w, "coupled.step", c->step, msg));
    CK(cp_checkpoint_add_i64(w, "coupled.force_valid", c->force_valid, msg));
    CK(cp_checkpoint_add_array(w, "coupled.consumed", CP_CK_F64, 1, &ns, c->consumed, msg));
    CK(cp_checkpoint_add_array(w, "coupled.produced", CP_CK_F64, 1, &ns, c->produced, msg));
    CK(cp_checkpoint_add_i64(w, "output.rows", counts->rows, msg));
    CK(cp_checkpoint_add_i64(w, "output.frames", counts->frames, msg));
    CK(cp_checkpoint_add_i64(w, "output.snapshots", counts->snapshots, msg));
    return cp_checkpoint_commit(&w, msg);
}
#undef CK

#define RK(expr)                                                                           \
    do {                                                                                   \
        cp_status rk_s_ = (expr);                                                          \
        if (rk_s_ != CP_OK) {                                                              \
            cp_checkpoint_close(&r);                                                       \
            return rk_s_;                                                                  \
        }                                                                                  \
    } while (0)

cp_status cp_sim_restore(cp_sim *sim, const char *path, const char *hash_text,
                         cp_sim_counts *counts, cp_msg *msg)
{
    cp_ck_reader *r = NULL;
    CP_TRY(cp_checkpoint_open(&r, path, hash_text, msg));
    cp_lbm *l = sim->lbm;
    uint64_t nf = (uint64_t)CP_Q * l->stride, nc = l->ncells;
    int64_t v;
    RK(cp_checkpoint_read_i64(r, "lbm.step", &v, msg));
    l->step = (long)v;
    if (sim->tau1) {
        static const char *const nm[4] = {"tau1.drho", "tau1.jx", "tau1.jy", "tau1.jz"};
        for (int k = 0; k < 4; k++)
            RK(cp_checkpoint_read_array(r, nm[k], CP_CK_REAL, 1, &nc, sim->tau1->state[l->step & 1][k],
                                        msg));
    } else {
        RK(cp_checkpoint_read_array(r, "lbm.f", CP_CK_REAL, 1, &nf, l->fbuf, msg));
    }
    RK(cp_checkpoint_read_array(r, "lbm.fx", CP_CK_REAL, 1, &nc, l->fx, msg));
    RK(cp_checkpoint_read_array(r, "lbm.fy", CP_CK_REAL, 1, &nc, l->fy, msg));
    RK(cp_checkpoint_read_array(r, "lbm.fz", CP_CK_REAL, 1, &nc, l->fz, msg));
    if (sim->ard) {
        for (int j = 0; j < sim->ard->nspecies; j++) {
            char name[CP_CK_NAME_MAX];
            snprintf(name, sizeof name, "ard.c.%d", j);
            RK(cp_checkpoint_read_array(r, name, CP_CK_REAL, 1, &nc, sim->ard->c[j], msg));
        }
        RK(cp_checkpoint_read_i64(r, "ard.step", &v, msg));
        sim->ard->step = (long)v;
    }
    if (sim->posts) {
        uint64_t nb = (uint64_t)sim->posts->nbeads;
        cp_posts *ps = sim->posts;
        RK(cp_checkpoint_read_array(r, "posts.x", CP_CK_F64, 1, &nb, ps->x, msg));
        RK(cp_checkpoint_read_array(r, "posts.y", CP_CK_F64, 1, &nb, ps->y, msg));
        RK(cp_checkpoint_read_array(r, "posts.z", CP_CK_F64, 1, &nb, ps->z, msg));
        cp_status st = cp_ib_set_positions(sim->ib, ps->nbeads, ps->x, ps->y, ps->z);
        if (st != CP_OK) {
            cp_checkpoint_close(&r);
            return cp_fail(msg, st, "checkpoint '%s': bead positions are not valid", path);
        }
    }
    cp_coupled *c = sim->cpl;
    uint64_t ns = CP_ARD_MAX_SPECIES;
    RK(cp_checkpoint_read_i64(r, "coupled.step", &v, msg));
    c->step = (long)v;
    RK(cp_checkpoint_read_i64(r, "coupled.force_valid", &v, msg));
    c->force_valid = (int)v;
    RK(cp_checkpoint_read_array(r, "coupled.consumed", CP_CK_F64, 1, &ns, c->consumed, msg));
    RK(cp_checkpoint_read_array(r, "coupled.produced", CP_CK_F64, 1, &ns, c->produced, msg));
    RK(cp_checkpoint_read_i64(r, "output.rows", &v, msg));
    counts->rows = (long)v;
    RK(cp_checkpoint_read_i64(r, "output.frames", &v, msg));
    counts->frames = (long)v;
    RK(cp_checkpoint_read_i64(r, "output.snapshots", &v, msg));
    counts->snapshots = (long)v;
    cp_checkpoint_close(&r);
    if (c->step != l->step)
        return cp_fail(msg, CP_ERR_PARAM, "checkpoint '%s': lattice step %ld differs from the "
                       "coupled step %ld", path, l->step, c->step);
    return CP_OK;
}
#undef RK
