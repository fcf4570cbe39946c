/* cmd_rft.c — chemopost rft: the elasto-hydrodynamic theory (paper Sec. III
 * C) in a simulated flow. One post of the scenario becomes a resistive-force
 * theory filament (kernels/rft.h) clamped at the floor below its anchor, in
 * the frozen flow of one snapshot of a run file or, with --time-dependent, in
 * the flow of all its snapshots, linear in time between them. The output is a
 * run file of the same layout as chemopost run's (one post of n points), with
 * the same analysis and figures.
 *
 * The steps, in order (cmd_rft -> rft_body): the options, the scenario, the
 * post, the flow, the filament and its time step, the output file, the
 * integration, the analysis. Everything is held in one rft_res, freed by
 * rft_cleanup on every exit.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "flowfield.h"
#include "output.h"
#include "rft.h"

#define RFT_POINTS 41 /* default of --points */
enum { RFT_NCOL = 8 }; /* time, tip x y z, length, flow x y z */

/* the rft options; the rest (scenario, --set, --output, --no-plot, --quiet)
 * are parsed as for run into rft_res.o */
typedef struct {
    const char *flow, *post_name;
    long snapshot; /* -1: the last */
    int snapshot_given, td, npoints, map_kappa, factor_given;
    double bfactor; /* B = bfactor kappa_b */
} rft_args;

/* what cmd_rft holds, freed by rft_cleanup on every exit */
typedef struct {
    rft_args A;
    char **rest;
    cli_opts o;
    cp_scenario *sc;
    cp_derived_list dl;
    cp_flowfield ff;
    cp_flowseq seq;
    cp_rft *rf;
    cp_output *out;
    char *h5path, *overrides, *text;
    double *radius, *pos;
    /* the set-up, made in this order by rft_body's steps */
    int ip;                 /* the post */
    const cp_flowfield *F;  /* the flow's grid: ff, or seq's field */
    double u_max, duration; /* |u|max over the snapshots used; [run] duration, s */
    cp_rft_grid grid;       /* the frozen flow (p.flow_ctx without --time-dependent) */
    cp_rft_params p;
    double L, B, eta, eps, M0, t_el, out_int;
    long nsub, rows;        /* steps per output interval; rows written */
} rft_res;

static void rft_cleanup(rft_res *R)
{
    cp_output_close(&R->out, NULL);
    cp_rft_destroy(&R->rf);
    cp_flowfield_free(&R->ff);
    cp_flowseq_free(&R->seq);
    free(R->radius);
    free(R->pos);
    free(R->text);
    free(R->overrides);
    free(R->h5path);
    free(R->rest);
    free(R->o.sets);
    cp_derived_list_free(&R->dl);
    cp_scenario_destroy(&R->sc);
}

/* Advance the filament nsteps steps. With the time-dependent flow, the flow
 * of each step is set to the step's end time t^{n+1}: the solver evaluates the
 * explicit flow term on the extrapolated shape 2 X^n - X^{n-1} ~ X(t^{n+1})
 * (kernels/RFT.md), so U(X*, t^{n+1}) keeps the step second order. Times
 * past the last snapshot (at most one snapshot spacing, checked by the
 * caller) hold the last snapshot. */
static cp_status rft_advance(rft_res *R, int td, long nsteps, cp_msg *m)
{
    for (long i = 0; i < nsteps; i++) {
        if (td) {
            double t = cp_rft_time(R->rf) + cp_rft_dt(R->rf);
            const double t1 = R->seq.times[R->seq.n - 1];
            CP_TRY(cp_flowseq_set_time(&R->seq, t > t1 ? t1 : t, m));
        }
        CP_TRY(cp_rft_step(R->rf, m));
    }
    return CP_OK;
}

/* ---- the options ------------------------------------------------------------ */
/* --bending-factor's value: a finite number > 0 (else a usage error) */
static int rft_bending_factor(const char *v, double *factor)
{
    char *end;
    errno = 0;
    double F = strtod(v, &end);
    if (!*v || *end || errno || !isfinite(F) || !(F > 0)) {
        fprintf(stderr, "chemopost rft: --bending-factor '%s' must be a number > 0 (the "
                "filament's B = F kappa_b; --map-kappa takes the measured F = %g)\n", v,
                CP_RFT_CHAIN_BENDING_FACTOR);
        return EXIT_USAGE;
    }
    *factor = F;
    return 0;
}

/* --points' value: a whole number within the solver's limits */
static int rft_points(const char *v, int *npoints)
{
    char *end;
    errno = 0;
    long n = strtol(v, &end, 10);
    if (!*v || *end || errno) {
        fprintf(stderr, "chemopost rft: --points '%s' must be a whole number of "
                "centreline points (%d to %d)\n", v, CP_RFT_N_MIN, CP_RFT_N_MAX);
        return EXIT_USAGE;
    }
    if (n < CP_RFT_N_MIN || n > CP_RFT_N_MAX) {
        fprintf(stderr, "chemopost rft: --points %ld is outside the RFT solver's limits "
                "%d to %d (kernels/rft.h)\n", n, CP_RFT_N_MIN, CP_RFT_N_MAX);
        return EXIT_USAGE;
    }
    *npoints = (int)n;
    return 0;
}

/* --snapshot's value: a snapshot number, or "last" (-1) */
static int rft_snapshot(const char *v, long *snapshot)
{
    if (strcmp(v, "last") == 0) {
        *snapshot = -1;
        return 0;
    }
    char *end;
    long s = strtol(v, &end, 10);
    if (!*v || *end || s < 0) {
        fprintf(stderr, "chemopost rft: --snapshot '%s' must be a snapshot number "
                "(0, 1, ...) or 'last'\n", v);
        return EXIT_USAGE;
    }
    *snapshot = s;
    return 0;
}

/* The rft options into R->A, every other argument into R->rest (parsed by
 * rft_parse_args as for run). Errors in the order of the arguments. */
static int rft_split_args(int argc, char **argv, rft_res *R, int *nrest)
{
    rft_args *A = &R->A;
    char **rest = R->rest = calloc((size_t)argc + 1, sizeof *rest);
    if (!rest) return EXIT_BAD_INPUT;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int is_flow = strcmp(a, "--flow") == 0, is_snap = strcmp(a, "--snapshot") == 0,
            is_post = strcmp(a, "--post") == 0, is_points = strcmp(a, "--points") == 0,
            is_bf = strcmp(a, "--bending-factor") == 0;
        int rc = 0;
        if (strcmp(a, "--time-dependent") == 0) {
            A->td = 1;
        } else if (strcmp(a, "--map-kappa") == 0) {
            A->map_kappa = 1;
        } else if (is_flow || is_snap || is_post || is_points || is_bf) {
            if (i + 1 >= argc) {
                fprintf(stderr, "chemopost rft: option %s needs a value (see chemopost --help)\n", a);
                return EXIT_USAGE;
            }
            const char *v = argv[++i];
            if (is_flow) A->flow = v;
            else if (is_post) A->post_name = v;
            else if (is_bf) {
                rc = rft_bending_factor(v, &A->bfactor);
                A->factor_given = 1;
            } else if (is_points) {
                rc = rft_points(v, &A->npoints);
            } else {
                A->snapshot_given = 1;
                rc = rft_snapshot(v, &A->snapshot);
            }
        } else if (strcmp(a, "--restart") == 0 || strcmp(a, "--threads") == 0) {
            fprintf(stderr, "chemopost rft: option %s is for chemopost run only\n", a);
            return EXIT_USAGE;
        } else {
            rest[(*nrest)++] = argv[i];
        }
        if (rc) return rc;
    }
    return 0;
}

/* All options: the rft ones, their exclusions, then the rest as for run;
 * --flow is required. */
static int rft_parse_args(int argc, char **argv, rft_res *R)
{
    rft_args *A = &R->A;
    A->snapshot = -1;
    A->npoints = RFT_POINTS;
    A->bfactor = 1.0;
    int nrest = 0;
    int rc = rft_split_args(argc, argv, R, &nrest);
    if (rc) return rc;
    if (A->td && A->snapshot_given) {
        fprintf(stderr, "chemopost rft: --snapshot (one frozen snapshot) and --time-dependent (all "
                "snapshots in time) exclude each other\n");
        return EXIT_USAGE;
    }
    if (A->map_kappa && A->factor_given) {
        fprintf(stderr, "chemopost rft: --map-kappa (F = %g, measured) and --bending-factor F "
                "exclude each other\n", CP_RFT_CHAIN_BENDING_FACTOR);
        return EXIT_USAGE;
    }
    if (A->map_kappa) A->bfactor = CP_RFT_CHAIN_BENDING_FACTOR;
    if ((rc = cli_parse_opts(nrest, R->rest, 1, &R->o))) return rc;
    if (!A->flow) {
        fprintf(stderr, "chemopost rft: no flow given: --flow RUN.h5 (a chemopost run file with "
                "snapshots)\n");
        return EXIT_USAGE;
    }
    return 0;
}

/* ---- the post and the flow -------------------------------------------------- */
/* The post named by --post, else the first uncoated one, into R->ip. */
static int rft_pick_post(rft_res *R)
{
    const cp_scenario *sc = R->sc;
    const char *post_name = R->A.post_name;
    int ip = -1;
    if (post_name) {
        ip = cp_scenario_find_post(sc, post_name);
        if (ip < 0) {
            fprintf(stderr, "chemopost rft: %s: no post '%s' (posts:", R->o.scenario, post_name);
            for (int p = 0; p < sc->n_posts; p++) fprintf(stderr, " %s", sc->posts[p].name);
            fprintf(stderr, "%s)\n", sc->n_posts ? "" : " none");
            return EXIT_BAD_INPUT;
        }
    } else {
        for (int p = 0; p < sc->n_posts && ip < 0; p++)
            if (sc->posts[p].enzyme < 0) ip = p;
        if (ip < 0) {
            fprintf(stderr, "chemopost rft: %s has no uncoated (passive) post: name one with "
                    "--post NAME\n", R->o.scenario);
            return EXIT_BAD_INPUT;
        }
    }
    const cp_post *q = &sc->posts[ip];
    if (q->enzyme >= 0)
        printf("note: post %s is coated (%s); the theory treats it as passive\n", q->name,
               sc->enzymes[q->enzyme].name);
    R->ip = ip;
    return 0;
}

/* The time-dependent flow (R->seq, opened): printed; it must start at t = 0
 * (the theory starts from the upright filament) and reach the end of the
 * duration within one snapshot spacing (held at the last snapshot there). */
static int rft_flow_in_time(rft_res *R)
{
    const cp_flowseq *S = &R->seq;
    const cp_flowfield *F = R->F = &S->a;
    const char *flow = R->A.flow;
    const double duration = R->duration;
    R->u_max = S->u_max;
    const double t0 = S->times[0], t1 = S->times[S->n - 1], gap = t1 - S->times[S->n - 2];
    printf("flow: %s, %ld snapshots from t = %g s to %g s, linear in time between them, "
           "%d x %d x %d cells of %g m, |u|max = %.4g m/s (at t = %g s)\n", flow, S->n, t0, t1,
           F->n[0], F->n[1], F->n[2], F->dx, R->u_max, S->u_max_time);
    if (t0 > 1e-9 * (t1 - t0)) {
        fprintf(stderr, "chemopost rft: flow file '%s' starts at t = %g s: the time-dependent "
                "flow must start at t = 0 s with the theory's upright filament (a frozen "
                "snapshot: --snapshot N)\n", flow, t0);
        return EXIT_BAD_INPUT;
    }
    if (duration > t1 + gap) {
        fprintf(stderr, "chemopost rft: the duration %g s ([run] duration of %s) runs past the "
                "flow's last snapshot at t = %g s by more than its snapshot spacing (%g s): "
                "shorten it, e.g. --set run.duration=%g s\n", duration, R->o.scenario, t1, gap,
                floor(t1));
        return EXIT_BAD_INPUT;
    }
    if (duration > t1)
        printf("note: the flow is held at the last snapshot (t = %g s) for the final %.3g s\n",
               t1, duration - t1);
    return 0;
}

/* The flow: one frozen snapshot (R->ff) or all of them in time (R->seq);
 * the post's anchor must lie inside its chamber, and its grid R->grid must
 * be usable by the filament's sampler. */
static int rft_open_flow(rft_res *R)
{
    const cp_scenario *sc = R->sc;
    const cp_post *q = &sc->posts[R->ip];
    const char *flow = R->A.flow;
    const int td = R->A.td;
    cp_msg m;
    R->duration = (double)sc->steps * sc->dt;
    cp_status st = td ? cp_flowseq_open(flow, &R->seq, &m)
                      : cp_flowfield_read(flow, R->A.snapshot, &R->ff, &m);
    if (st != CP_OK) {
        fprintf(stderr, "chemopost rft: %s\n", m.text);
        return st == CP_ERR_IO ? EXIT_IO : EXIT_BAD_INPUT;
    }
    int rc;
    if (td) {
        if ((rc = rft_flow_in_time(R))) return rc;
    } else {
        const cp_flowfield *F = R->F = &R->ff;
        R->u_max = F->u_max;
        printf("flow: %s snapshot %06ld of %ld (t = %g s, step %ld), %d x %d x %d cells of %g m, "
               "|u|max = %.4g m/s\n", flow, F->snapshot, F->n_snapshots, F->time, F->step, F->n[0],
               F->n[1], F->n[2], F->dx, R->u_max);
    }
    const cp_flowfield *F = R->F;
    for (int a = 0; a < 3; a++)
        if (fabs(F->n[a] * F->dx - sc->size[a]) > 1e-9 * sc->size[a]) {
            printf("note: the flow's chamber (%g x %g x %g m) differs from the scenario's "
                   "(%g x %g x %g m)\n", F->n[0] * F->dx, F->n[1] * F->dx, F->n[2] * F->dx,
                   sc->size[0], sc->size[1], sc->size[2]);
            break;
        }
    double box_hi[3];
    for (int a = 0; a < 3; a++) box_hi[a] = F->origin[a] + F->n[a] * F->dx;
    if (!(q->x > F->origin[0] && q->x < box_hi[0] && q->y > F->origin[1] && q->y < box_hi[1])) {
        fprintf(stderr, "chemopost rft: post %s anchored at (%g, %g) m lies outside the flow's "
                "chamber [%g, %g] x [%g, %g] m\n", q->name, q->x, q->y, F->origin[0], box_hi[0],
                F->origin[1], box_hi[1]);
        return EXIT_BAD_INPUT;
    }
    R->grid = (cp_rft_grid){F->n[0], F->n[1], F->n[2], F->dx,
                            {F->origin[0], F->origin[1], F->origin[2]},
                            F->ux, F->uy, F->uz, NULL, NULL, NULL};
    if (cp_rft_grid_check(&R->grid, &m) != CP_OK) {
        fprintf(stderr, "chemopost rft: %s: %s\n", flow, m.text);
        return EXIT_IO;
    }
    return 0;
}

/* ---- the filament ------------------------------------------------------------ */
/* The filament, clamped at the floor below the post's anchor, and its time
 * step; printed. */
static int rft_make_filament(rft_res *R)
{
    const cp_scenario *sc = R->sc;
    const cp_post *q = &sc->posts[R->ip];
    const cp_flowfield *F = R->F;
    const double bfactor = R->A.bfactor, u_max = R->u_max;
    cp_rft_params *p = &R->p;
    cp_msg m;
    /* B: the post's kappa_b, or mapped (--map-kappa, --bending-factor): only
     * M0 B enters the filament's shape (RFT.md), so one factor maps both the
     * chain's bending and its drag */
    const double L = R->L = q->length, B = R->B = bfactor * q->kappa_b,
                 eta = R->eta = sc->rho0 * sc->nu, eps = R->eps = q->radius / L;
    cp_rft_params_default(p);
    p->n = R->A.npoints;
    if (cp_rft_params_si(p, L, B, eta, eps, &m) != CP_OK) {
        fprintf(stderr, "chemopost rft: post %s: %s\n", q->name, m.text);
        return EXIT_BAD_INPUT;
    }
    p->anchor[0] = q->x;
    p->anchor[1] = q->y;
    p->anchor[2] = F->origin[2];
    if (R->A.td) {
        p->flow = cp_flowseq_sample;
        p->flow_ctx = &R->seq;
    } else {
        p->flow = cp_rft_flow_grid;
        p->flow_ctx = &R->grid;
    }
    /* dt: the solver's default (dt_max / 2), reduced to U_max dt <= 0.1 ds
     * (RFT.md: keeps the length to 1e-4; U_max over every snapshot used), then
     * to a whole fraction of the output interval so that rows fall on the
     * simulation's times */
    const double ds = L / (p->n - 1), out_int = R->out_int = (double)sc->output_every * sc->dt;
    double dt0 = cp_rft_dt_max(p) / 2;
    const char *dt_why = "dt_max / 2";
    if (u_max > 0 && 0.1 * ds / u_max < dt0) {
        dt0 = 0.1 * ds / u_max;
        dt_why = "U_max dt = 0.1 ds";
    }
    long nsub = (long)ceil(out_int / dt0 * (1 - 1e-12));
    if (nsub < 1) nsub = 1;
    R->nsub = nsub;
    p->dt = out_int / nsub;
    if (cp_rft_create(&R->rf, p, &m) != CP_OK) {
        fprintf(stderr, "chemopost rft: post %s: %s\n", q->name, m.text);
        return EXIT_BAD_INPUT;
    }
    const double M0 = R->M0 = p->mobility, t_el = R->t_el = cp_rft_elastic_time(p);
    R->rows = sc->steps / sc->output_every + 1;
    if (bfactor != 1.0)
        printf("bending: B = %g x kappa_b = %g x %g = %g N m^2 (%s)\n", bfactor, bfactor,
               q->kappa_b, B, R->A.map_kappa ? "--map-kappa: the measured 5-bead chain mapping, "
               "kernels/RFT.md" : "--bending-factor");
    printf("post %s: anchor (%g, %g, %g) m, L = %g m, a = %g m (eps = %.4g), B = %g N m^2, "
           "eta = %g Pa s\n  M0 = %.4g m/(N s), zeta = %g, elastic time L^4/(M0 B) = %.4g s, "
           "eta~ = L^3 U_max/(M0 B) = %.4g\n  %d points, dt = %.4g s (%ld per output interval of "
           "%g s; limit %.4g s from %s; dt_max = %.4g s), %ld rows over %g s\n",
           q->name, p->anchor[0], p->anchor[1], p->anchor[2], L, q->radius, eps, B, eta, M0, p->zeta,
           t_el, L * L * L * u_max / (M0 * B), p->n, p->dt, nsub, out_int, dt0, dt_why,
           cp_rft_dt_max(p), R->rows, R->duration);
    return 0;
}

/* ---- the output ---------------------------------------------------------------- */
/* The scenario text as run (file text, the overrides as comments) into
 * R->text, the overrides into R->overrides; errno says why on failure. */
static int rft_scenario_text(rft_res *R)
{
    char *raw = cli_read_text(R->o.scenario);
    R->text = raw ? cli_with_overrides(raw, &R->o, &R->overrides) : NULL;
    int e = errno;
    free(raw);
    errno = e;
    if (!R->text) {
        fprintf(stderr, "chemopost rft: cannot read '%s': %s\n", R->o.scenario, strerror(errno));
        return EXIT_BAD_INPUT;
    }
    return 0;
}

/* The /rft group's attributes: the flow used, the filament's parameters,
 * the mapping of B, so that a theory file says what it was made from. */
static cp_status rft_write_attrs(rft_res *R, cp_msg *m)
{
    const cp_post *q = &R->sc->posts[R->ip];
    const cp_flowfield *F = R->F;
    const cp_rft_params *p = &R->p;
    const int td = R->A.td;
    const double t_first = td ? R->seq.times[0] : F->time;
    const double t_last = td ? R->seq.times[R->seq.n - 1] : F->time;
    struct { const char *k; double v; } a[] = {
        {"snapshot", td ? -1.0 : (double)F->snapshot}, {"snapshot_time_s", td ? NAN : F->time},
        {"snapshot_step", td ? -1.0 : (double)F->step},
        {"snapshots_used", td ? (double)R->seq.n : 1.0},
        {"flow_t_first_s", t_first}, {"flow_t_last_s", t_last},
        {"u_max_m_per_s", R->u_max},
        {"L_m", R->L}, {"a_m", q->radius}, {"eps", R->eps}, {"B_N_m2", R->B},
        {"kappa_b_N_m2", q->kappa_b}, {"bending_factor", R->A.bfactor}, {"eta_Pa_s", R->eta},
        {"M0_m_per_N_s", R->M0}, {"zeta", p->zeta}, {"alpha", p->alpha}, {"points", (double)p->n},
        {"dt_s", p->dt}, {"dt_max_s", cp_rft_dt_max(p)}, {"elastic_time_s", R->t_el},
        {"anchor_x_m", p->anchor[0]}, {"anchor_y_m", p->anchor[1]}, {"anchor_z_m", p->anchor[2]}};
    cp_status st = CP_OK;
    for (size_t i = 0; st == CP_OK && i < sizeof a / sizeof a[0]; i++)
        st = cp_output_attr_f64(R->out, "rft", a[i].k, a[i].v, m);
    if (st == CP_OK) st = cp_output_attr_str(R->out, "rft", "flow_file", R->A.flow, m);
    if (st == CP_OK)
        st = cp_output_attr_str(R->out, "rft", "flow_mode", td ? "time-dependent" : "frozen", m);
    if (st == CP_OK) st = cp_output_attr_str(R->out, "rft", "post", q->name, m);
    if (st == CP_OK)
        st = cp_output_attr_str(R->out, "rft", "bending_mapping", R->A.map_kappa ? "map-kappa" :
                                R->A.factor_given ? "bending-factor" : "none (B = kappa_b)", m);
    if (st == CP_OK)
        st = cp_output_attr_str(R->out, "rft", "about", td ?
                                "resistive-force theory filament (kernels/rft.h, paper eqs "
                                "9-13) clamped at the floor in the flow of all snapshots, "
                                "linear in time between them (trilinear, no-slip walls)" :
                                "resistive-force theory filament (kernels/rft.h, paper eqs "
                                "9-13) clamped at the floor in the frozen flow of the snapshot "
                                "(trilinear, no-slip walls)", m);
    return st;
}

/* The output file: PREFIX.h5 (--output), else [run] output + _rft.h5, in the
 * layout of a run (the flow's chamber, one post of n points, the columns of
 * the tip and of the flow it sees), plus /rft. Its folder is refused before
 * any step. */
static int rft_open_output(rft_res *R)
{
    const cp_scenario *sc = R->sc;
    const cp_post *q = &sc->posts[R->ip];
    const cp_flowfield *F = R->F;
    const cli_opts *o = &R->o;
    cp_msg m;
    const char *prefix0 = o->output ? o->output : sc->output;
    size_t pl = strlen(prefix0) + 16;
    R->h5path = malloc(pl);
    if (!R->h5path) {
        fprintf(stderr, "chemopost rft: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    snprintf(R->h5path, pl, o->output ? "%s.h5" : "%s_rft.h5", prefix0);
    if (cp_output_check_writable(R->h5path, &m) != CP_OK) {
        fprintf(stderr, "chemopost rft: output '%s': %s\n", R->h5path, m.text);
        return EXIT_IO;
    }
    int rc = rft_scenario_text(R);
    if (rc) return rc;
    const int np = R->p.n;
    R->radius = malloc((size_t)np * sizeof *R->radius);
    R->pos = malloc((size_t)(3 * np) * sizeof *R->pos);
    if (!R->radius || !R->pos) {
        fprintf(stderr, "chemopost rft: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    for (int i = 0; i < np; i++) R->radius[i] = q->radius;
    const char *pnames[1] = {q->name};
    cp_output_info info = {0};
    info.scenario_text = R->text;
    info.scenario_source = o->scenario;
    info.params = R->dl.items;
    info.n_params = R->dl.n;
    info.threads = 1;
    for (int a = 0; a < 3; a++) {
        info.n[a] = F->n[a];
        info.origin[a] = F->origin[a];
        info.periodic[a] = 0;
    }
    info.dx = F->dx;
    info.n_posts = 1;
    info.beads = &np;
    info.post_names = pnames;
    info.bead_radius = R->radius;
    char cn[RFT_NCOL - 1][CP_NAME_MAX + 32];
    static const char *const suffix[RFT_NCOL - 1] = {"tip_x", "tip_y", "tip_z", "length",
                                                     "flow_x", "flow_y", "flow_z"};
    for (int c = 0; c < RFT_NCOL - 1; c++)
        snprintf(cn[c], sizeof cn[c], "post.%s.%s", q->name, suffix[c]);
    const char *tipd = "tip X(L) of the RFT filament (chamber corner at 0)";
    const char *flowd = "background flow U at the filament's tip at this time (the flow the theory "
                        "sees there)";
    cp_output_column cols[RFT_NCOL] = {
        {"time", "s", R->A.td ? "time of the RFT integration (= the flow's time, linear between "
                                "snapshots)" : "time of the RFT integration (flow frozen)"},
        {cn[0], "m", tipd}, {cn[1], "m", tipd}, {cn[2], "m", tipd},
        {cn[3], "m", "polygon length of the filament (L held by the length penalty)"},
        {cn[4], "m/s", flowd}, {cn[5], "m/s", flowd}, {cn[6], "m/s", flowd}};
    cp_status st = cp_output_create(&R->out, R->h5path, &info, &m);
    if (st == CP_OK) st = cp_output_define_timeseries(R->out, cols, RFT_NCOL, &m);
    if (st == CP_OK) st = cp_output_attr_str(R->out, "/", "overrides", R->overrides, &m);
    if (st == CP_OK) st = cp_output_attr_str(R->out, "/", "model", "rft", &m);
    if (st == CP_OK) st = cp_output_attr_f64(R->out, "parameters", "transient", sc->transient, &m);
    if (st == CP_OK) st = cp_output_attr_str(R->out, "parameters", "transient.unit", "s", &m);
    if (st == CP_OK) st = rft_write_attrs(R, &m);
    if (st != CP_OK) {
        fprintf(stderr, "chemopost rft: I/O error: %s\n", m.text);
        cp_output_close(&R->out, NULL);
        return EXIT_IO;
    }
    printf("output: %s\n", R->h5path);
    return 0;
}

/* ---- the integration --------------------------------------------------------- */
/* Row k at t = k x output interval (the simulation's row times): the shape
 * as an H5MD frame, the tip, the length and the flow at the tip, sampled at
 * the row's time; then nsub steps to the next row, and the rest of the
 * duration after the last one. */
static int rft_integrate(rft_res *R)
{
    const cp_scenario *sc = R->sc;
    const int td = R->A.td, np = R->p.n;
    const double out_int = R->out_int;
    cp_msg m;
    cp_status st = CP_OK;
    double row[RFT_NCOL];
    for (long k = 0; k < R->rows; k++) {
        if (k > 0 && (st = rft_advance(R, td, R->nsub, &m)) != CP_OK) break;
        const double *x = cp_rft_positions(R->rf);
        memcpy(R->pos, x, (size_t)(3 * np) * sizeof *R->pos);
        double tip[3], u[3];
        cp_rft_tip(R->rf, tip);
        const double tk = (double)k * out_int;
        if (td) { /* the flow at the row's time */
            const double t1 = R->seq.times[R->seq.n - 1];
            if ((st = cp_flowseq_set_time(&R->seq, tk > t1 ? t1 : tk, &m)) != CP_OK) break;
        }
        R->p.flow(R->p.flow_ctx, tip, u);
        row[0] = tk;
        row[1] = tip[0];
        row[2] = tip[1];
        row[3] = tip[2];
        row[4] = cp_rft_length(R->rf);
        row[5] = u[0];
        row[6] = u[1];
        row[7] = u[2];
        st = cp_output_write_beads(R->out, k * sc->output_every, tk, R->pos, &m);
        if (st == CP_OK) st = cp_output_append_row(R->out, row, &m);
        if (st != CP_OK) {
            fprintf(stderr, "chemopost rft: I/O error: %s\n", m.text);
            cp_output_close(&R->out, NULL);
            return EXIT_IO;
        }
    }
    if (st == CP_OK) { /* the rest of the duration after the last row */
        long rem = lround((R->duration - (double)(R->rows - 1) * out_int) / R->p.dt);
        if (rem > 0) st = rft_advance(R, td, rem, &m);
    }
    if (st != CP_OK) {
        cp_output_close(&R->out, NULL);
        if (st == CP_ERR_UNSTABLE || st == CP_ERR_STATE) {
            fprintf(stderr, "chemopost rft: the filament became unstable at t = %.6g s: %s\n",
                    cp_rft_time(R->rf), m.text);
            return EXIT_UNSTABLE;
        }
        fprintf(stderr, "chemopost rft: at t = %.6g s: %s\n", cp_rft_time(R->rf), m.text);
        return st == CP_ERR_IO ? EXIT_IO : EXIT_BAD_INPUT;
    }
    return 0;
}

/* ---- after the integration ----------------------------------------------------- */
/* The end state, the analysis of chemopost run on the theory's tip height,
 * and the figures (unless --no-plot; without matplotlib a note). */
static int rft_finish(rft_res *R)
{
    double tip[3];
    cp_rft_tip(R->rf, tip);
    printf("done: %ld steps (t = %g s), tip (%.6g, %.6g, %.6g) m, length error %.2e\n",
           cp_rft_steps(R->rf), cp_rft_time(R->rf), tip[0], tip[1], tip[2],
           cp_rft_length(R->rf) / R->L - 1);
    R->sc->posts[R->ip].enzyme = -1; /* a coated post named by --post is analysed too */
    cli_analyse(R->sc, R->out, R->h5path, R->ip);
    cp_msg m;
    if (cp_output_close(&R->out, &m) != CP_OK) {
        fprintf(stderr, "chemopost rft: I/O error: %s\n", m.text);
        return EXIT_IO;
    }
    if (!R->o.no_plot) {
        if (!cli_have_matplotlib()) {
            printf("note: %s with matplotlib, h5py and numpy not found: no figures (draw them "
                   "later with chemopost plot %s)\n", PYTHON, R->h5path);
        } else {
            char *args[1] = {R->h5path};
            int prc = cli_run_plot(1, args);
            if (prc != 0) printf("note: the plot script exited with status %d\n", prc);
        }
    }
    return 0;
}

static int rft_body(int argc, char **argv, rft_res *R)
{
    int rc;
    if ((rc = rft_parse_args(argc, argv, R))) return rc;
    if ((rc = cli_load(&R->o, &R->sc, &R->dl))) return rc;
    if ((rc = rft_pick_post(R))) return rc;
    if ((rc = rft_open_flow(R))) return rc;
    if ((rc = rft_make_filament(R))) return rc;
    if ((rc = rft_open_output(R))) return rc;
    if ((rc = rft_integrate(R))) return rc;
    return rft_finish(R);
}

int cmd_rft(int argc, char **argv)
{
    rft_res R;
    memset(&R, 0, sizeof R);
    int rc = rft_body(argc, argv, &R);
    rft_cleanup(&R);
    return rc;
}
