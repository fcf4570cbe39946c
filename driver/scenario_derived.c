/* scenario_derived.c — the numbers a researcher checks before a run: lattice
 * parameters, dimensionless groups and margins to stability limits. */
#include "scenario.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static cp_status add(cp_derived_list *l, const char *name, double v, const char *unit,
                     const char *about)
{
    if (l->n == l->cap) {
        int cap = l->cap ? 2 * l->cap : 64;
        void *p = realloc(l->items, (size_t)cap * sizeof *l->items);
        if (!p) return CP_ERR_NOMEM;
        l->items = p;
        l->cap = cap;
    }
    cp_derived *d = &l->items[l->n++];
    snprintf(d->name, sizeof d->name, "%s", name);
    d->value = v;
    snprintf(d->unit, sizeof d->unit, "%s", unit);
    snprintf(d->about, sizeof d->about, "%s", about);
    return CP_OK;
}

static cp_status warn(cp_derived_list *l, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static cp_status warn(cp_derived_list *l, const char *fmt, ...)
{
    if (l->n_warnings == l->cap_warnings) {
        int cap = l->cap_warnings ? 2 * l->cap_warnings : 8;
        void *p = realloc(l->warnings, (size_t)cap * sizeof *l->warnings);
        if (!p) return CP_ERR_NOMEM;
        l->warnings = p;
        l->cap_warnings = cap;
    }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(l->warnings[l->n_warnings++], sizeof *l->warnings, fmt, ap);
    va_end(ap);
    return CP_OK;
}

/* name.suffix into buf */
static const char *nm(char *buf, size_t n, const char *name, const char *suffix)
{
    snprintf(buf, n, "%s.%s", name, suffix);
    return buf;
}

#define ADD(...) do { if (add(list, __VA_ARGS__) != CP_OK) goto nomem; } while (0)
#define WARN(...) do { if (warn(list, __VA_ARGS__) != CP_OK) goto nomem; } while (0)

cp_status cp_scenario_derive(const cp_scenario *s, cp_derived_list *list, cp_msg *msg)
{
    const cp_lattice_units *u = &s->lu;
    const double H = s->size[2], V = s->size[0] * s->size[1] * s->size[2];
    const double U = s->velocity_scale;
    char b[96];

    ADD("dx", s->dx, "m", "cell size");
    ADD("dt", s->dt, "s", "time step");
    ADD("cells", (double)s->n[0] * s->n[1] * s->n[2], "1", "fluid cells nx*ny*nz");
    ADD("steps", (double)s->steps, "1", "time steps: round(duration / dt)");
    ADD("output_every", (double)s->output_every, "1", "steps between outputs");
    const double sc = s->stokes_scale >= 1 ? s->stokes_scale : 1.0;
    const double nu_m = s->nu / sc; /* the model fluid's viscosity */
    ADD("stokes_scale", sc, "1", "Stokes-limit scaling s: nu/s and forces/s, dt = s dt_unscaled");
    if (sc > 1) {
        ADD("dt_unscaled", s->dt_unscaled, "s", "time step before stokes_scale");
        ADD("nu_model", nu_m, "m^2/s", "viscosity of the scaled model fluid nu / s");
    }
    ADD("t_momentum", H * H / nu_m, "s", "momentum diffusion time H^2 s / nu (flow response time)");
    ADD("tau", s->tau, "1", "relaxation time 1/2 + 3 (nu/s) dt/dx^2");
    ADD("nu_lattice", (s->tau - 0.5) / 3.0, "1", "kinematic viscosity in lattice units (tau - 1/2)/3");
    ADD("g_lattice", cp_units_to_lattice(u, CP_Q_ACCELERATION, s->g / sc), "1",
        "gravity (g/s) dt^2/dx (buoyancy scaled by 1/s)");
    ADD("species", s->n_species, "1", "number of species fields (0: no chemistry)");
    ADD("enzymes", s->n_enzymes, "1", "number of enzymes");
    ADD("posts", s->n_posts, "1", "number of posts (0: no IB)");
    int coated = 0;
    for (int i = 0; i < s->n_posts; i++) coated += s->posts[i].enzyme >= 0;
    ADD("posts_coated", coated, "1", "posts carrying an enzyme");

    if (s->tau < 0.51)
        WARN("tau = %.6g is close to 1/2: BGK is near its stability limit; raise nu or dt", s->tau);
    if (U > 0) {
        double ul = cp_units_to_lattice(u, CP_Q_VELOCITY, U);
        ADD("u_lattice", ul, "1", "velocity_scale in lattice units U dt/dx");
        ADD("Ma", ul * sqrt(3.0), "1", "Mach number U / c_s, c_s = dx/dt/sqrt(3)");
        ADD("Re", U * H / nu_m, "1",
            "Reynolds number s U H / nu (H = chamber height; the scaled flow's)");
        if (sc > 1) {
            ADD("Re_unscaled", U * H / s->nu, "1", "Reynolds number U H / nu of the physical flow");
            ADD("Re_max_stokes", CP_STOKES_RE_MAX, "1", "largest Re stokes_scale accepts");
        }
        if (ul * sqrt(3.0) > 0.1) WARN("Ma = %.3g exceeds 0.1: compressibility errors grow as Ma^2", ul * sqrt(3.0));
    }

    for (int j = 0; j < s->n_species; j++) {
        const cp_species *sp = &s->species[j];
        double fo = sp->D * s->dt / (s->dx * s->dx);
        ADD(nm(b, sizeof b, "D_lattice", sp->name), fo, "1",
            "diffusivity in lattice units = diffusion number D dt/dx^2 (limit 1/6)");
        ADD(nm(b, sizeof b, "dt_max_diffusion", sp->name), s->dx * s->dx / (6 * sp->D), "s",
            "largest dt with D dt/dx^2 <= 1/6");
        ADD(nm(b, sizeof b, "Sc", sp->name), s->nu / sp->D, "1", "Schmidt number nu / D");
        ADD(nm(b, sizeof b, "Gr", sp->name), (s->g / sc) * fabs(sp->beta) * sp->C0 * H * H * H / (nu_m * nu_m),
            "1", "Grashof number s g |beta| dC H^3 / nu^2 with dC = C0, H = chamber height");
        ADD(nm(b, sizeof b, "buoyancy_lattice", sp->name),
            cp_units_to_lattice(u, CP_Q_FORCE_DENSITY, s->g / sc * s->rho0 * fabs(sp->beta) * sp->C0), "1",
            "g rho0 |beta| C0 in lattice force density (upper bound of F_b)");
        if (U > 0) {
            ADD(nm(b, sizeof b, "Pe", sp->name), U * H / sp->D, "1", "Peclet number U H / D");
            ADD(nm(b, sizeof b, "Pe_cell", sp->name), U * s->dx / sp->D, "1",
                "cell Peclet number U dx / D (central advection wants <= 2)");
            if (U * s->dx / sp->D > 2)
                WARN("species %s: cell Peclet number %.3g exceeds 2: central advection may oscillate",
                     sp->name, U * s->dx / sp->D);
        }
        if (fo > 0.9 / 6.0) WARN("species %s: diffusion number %.4g is within 10%% of the limit 1/6", sp->name, fo);
    }

    for (int k = 0; k < s->n_enzymes; k++) {
        const cp_scenario_enzyme *ez = &s->enzymes[k];
        const cp_species *sp = &s->species[ez->reactant];
        double rl = cp_units_to_lattice(u, CP_Q_RATE, ez->r_m);
        int beads = 0;
        for (int i = 0; i < s->n_posts; i++)
            if (s->posts[i].enzyme == k) beads += s->posts[i].beads;
        ADD(nm(b, sizeof b, "r_m_lattice", ez->name), rl, "1",
            "S r_m dt / dx^3: mM per step one bead removes from one cell at most");
        ADD(nm(b, sizeof b, "reaction_fraction", ez->name), rl / ez->K_M, "1",
            "S r_m dt / (dx^3 K_M): largest fraction of local C one bead takes per step");
        ADD(nm(b, sizeof b, "beads", ez->name), beads, "1", "beads coated with this enzyme");
        if (beads > 0 && ez->r_m > 0) {
            /* well-mixed Michaelis-Menten depletion dC/dt = -n r_m C/(K_M + C)/V
             * integrates to t_half = V (K_M ln 2 + C0/2) / (n r_m) */
            double th = V * (ez->K_M * log(2.0) + 0.5 * sp->C0) / (beads * ez->r_m);
            ADD(nm(b, sizeof b, "t_half", ez->name), th, "s",
                "well-mixed estimate of the time for the reactant to halve");
        }
        if (rl / ez->K_M > 0.1)
            WARN("enzyme %s: one bead can take %.3g of the local reactant per step; lower dt or r_m",
                 ez->name, rl / ez->K_M);
    }
    for (int i = 0; i < s->n_posts; i++) {
        const cp_post *p = &s->posts[i];
        if (p->length + p->radius > s->size[2])
            WARN("post %s: tip bead (L + a = %.4g mm) reaches the lid at %.4g mm", p->name,
                 (p->length + p->radius) * 1e3, s->size[2] * 1e3);
        if (p->tilt > 0) {
            const double d2r = 0.017453292519943295;
            ADD(nm(b, sizeof b, "tilt_deg", p->name), p->tilt / d2r, "1",
                "initial tilt of the post from the vertical (the instability's seed), degrees");
            ADD(nm(b, sizeof b, "tilt_azimuth_deg", p->name), p->tilt_azimuth / d2r, "1",
                "its direction, degrees counter-clockwise from +x");
            ADD(nm(b, sizeof b, "tilt_tip_offset", p->name),
                (p->length - p->anchor_height) * sin(p->tilt), "m",
                "lateral offset of the tip bead that tilt gives at t = 0");
        }
    }
    return CP_OK;
nomem:
    return cp_fail(msg, CP_ERR_NOMEM, "out of memory collecting derived numbers");
}

double cp_derived_get(const cp_derived_list *list, const char *name)
{
    for (int i = 0; i < list->n; i++)
        if (strcmp(list->items[i].name, name) == 0) return list->items[i].value;
    return NAN;
}

void cp_derived_list_free(cp_derived_list *list)
{
    free(list->items);
    free(list->warnings);
    memset(list, 0, sizeof *list);
}

void cp_scenario_print(const cp_scenario *s, const cp_derived_list *list, FILE *out)
{
    fprintf(out, "scenario %s: %d x %d x %d cells (%g x %g x %g mm), dx = %g um, dt = %g s, "
            "tau = %.6g, %s\n", s->source, s->n[0], s->n[1], s->n[2], s->size[0] * 1e3,
            s->size[1] * 1e3, s->size[2] * 1e3, s->dx * 1e6, s->dt, s->tau,
            s->collision == CP_COLLIDE_TRT ? "TRT" : "BGK");
    {
        double re = list ? cp_derived_get(list, "Re") : NAN;
        fprintf(out, "  stokes_scale s = %g (dt = %g s x %g)", s->stokes_scale, s->dt_unscaled,
                s->stokes_scale);
        if (isfinite(re))
            fprintf(out, ", Re = %.4g (limit for s > 1: %g)", re, CP_STOKES_RE_MAX);
        else
            fprintf(out, ", Re not known (no [analysis] velocity_scale)");
        fprintf(out, "; chemistry every %d, IB every %d steps\n", s->chemistry_every, s->ib_every);
    }
    if (s->n_posts)
        fprintf(out, "  %d post%s", s->n_posts, s->n_posts == 1 ? "" : "s");
    else
        fprintf(out, "  no posts: no IB");
    if (s->n_species)
        fprintf(out, ", %d species, %d enzyme%s\n", s->n_species, s->n_enzymes,
                s->n_enzymes == 1 ? "" : "s");
    else
        fprintf(out, ", no species: no chemistry, no buoyancy\n");
    if (!list) return;
    for (int i = 0; i < list->n; i++)
        fprintf(out, "  %-28s %-12.6g %-4s %s\n", list->items[i].name, list->items[i].value,
                strcmp(list->items[i].unit, "1") ? list->items[i].unit : "", list->items[i].about);
    for (int i = 0; i < list->n_warnings; i++) fprintf(out, "  warning: %s\n", list->warnings[i]);
}
