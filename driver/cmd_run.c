/* cmd_run.c — chemopost run: build the scene, run it in blocks between
 * events (rows, snapshots, checkpoints, watchdog checks), write the run file
 * and the checkpoints, then the analysis and the figures.
 *
 * The steps of a run, in order (cmd_run -> run_body): load the scenario,
 * make its text as run (the checkpoint's hash), report threads and the
 * scenario, refuse an unusable output prefix, build the scene (restored from
 * --restart), open the run file (or continue it), run the time loop, report
 * the timings, analyse and plot. Everything is held in one run_ctx, freed by
 * run_cleanup on every exit: the error paths leak nothing (LeakSanitizer runs
 * them too). See driver/README.md ("The program").
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "clock.h"
#include "commands.h"
#include "output.h"
#include "sim.h"

/* Watchdog and signal check at least every this many steps. */
#define CHECK_EVERY 100
#define RHO_MIN 0.9
#define RHO_MAX 1.1

static volatile sig_atomic_t g_signal = 0;
static void on_signal(int sig) { g_signal = sig; }

/* what a run holds, freed by run_cleanup */
typedef struct {
    cli_opts o;
    cp_scenario *sc;
    cp_derived_list dl;
    /* the scenario as run: file text, with the overrides as comments, the overrides */
    char *text, *hash_text, *overrides;
    const char *prefix; /* --output, else [run] output */
    char *h5path, *ckpath;
    int threads;
    cp_sim_counts counts; /* rows, frames, snapshots the checkpoint kept (--restart) */
    cp_sim sim;
    cp_output *out;
    int ncols;
    cp_output_column *cols;
    char (*colnames)[CP_NAME_MAX + 32];
    double *row;
    double *beadpos;   /* 3 * nbeads, m */
    cp_real *buf[4];   /* snapshot scratch: ux, uy, uz, rho in SI */
    cp_real **cbuf;    /* per species, mM */
    /* the time loop's clock and progress line */
    double t_start, t_loop, t_prog;
    long step0;
    int tty, progress_shown, pe_warned;
} run_ctx;

static void run_cleanup(run_ctx *r)
{
    cp_output_close(&r->out, NULL); /* after an error: keep what was written */
    for (int k = 0; k < 4; k++) free(r->buf[k]);
    if (r->cbuf && r->sc)
        for (int j = 0; j < r->sc->n_species; j++) free(r->cbuf[j]);
    free(r->cbuf);
    free(r->beadpos);
    free(r->cols);
    free(r->colnames);
    free(r->row);
    cp_sim_destroy(&r->sim);
    cp_derived_list_free(&r->dl);
    cp_scenario_destroy(&r->sc);
    free(r->text);
    free(r->hash_text);
    free(r->overrides);
    free(r->h5path);
    free(r->ckpath);
    free(r->o.sets);
}

/* ---- the time series, snapshots and checkpoints ---------------------------- */
static void add_col(run_ctx *r, const char *name, const char *unit, const char *desc)
{
    snprintf(r->colnames[r->ncols], sizeof r->colnames[0], "%s", name);
    r->cols[r->ncols].name = r->colnames[r->ncols];
    r->cols[r->ncols].unit = unit;
    r->cols[r->ncols].description = desc;
    r->ncols++;
}

/* The columns of /timeseries, in the order write_row fills them. */
static int setup_columns(run_ctx *r)
{
    const cp_scenario *sc = r->sc;
    int n = 1 + 3 * sc->n_posts + 2 + 2 * sc->n_species;
    r->cols = calloc((size_t)n, sizeof *r->cols);
    r->colnames = calloc((size_t)n, sizeof *r->colnames);
    r->row = calloc((size_t)n, sizeof *r->row);
    if (!r->cols || !r->colnames || !r->row) return -1;
    add_col(r, "time", "s", "simulated time step * dt");
    char b[CP_NAME_MAX + 32];
    for (int p = 0; p < sc->n_posts; p++) {
        const char *ax[3] = {"tip_x", "tip_y", "tip_z"};
        for (int a = 0; a < 3; a++) {
            snprintf(b, sizeof b, "post.%s.%s", sc->posts[p].name, ax[a]);
            add_col(r, b, "m", "position of the post's last bead (chamber corner at 0)");
        }
    }
    add_col(r, "u_mean", "m/s", "mean |u| over the fluid cells (moments of the last sweep)");
    add_col(r, "u_max", "m/s", "largest |u| over the fluid cells (moments of the last sweep)");
    for (int j = 0; j < sc->n_species; j++) {
        snprintf(b, sizeof b, "C_mean.%s", sc->species[j].name);
        add_col(r, b, "mM", "volume mean concentration (mM = mol/m^3)");
        snprintf(b, sizeof b, "N_total.%s", sc->species[j].name);
        add_col(r, b, "mol", "total amount in the chamber");
    }
    return 0;
}

static void bead_positions(run_ctx *r)
{
    const cp_posts *ps = r->sim.posts;
    if (!ps) return;
    double dx = r->sc->dx;
    for (long b = 0; b < ps->nbeads; b++) {
        r->beadpos[3 * b + 0] = ps->x[b] * dx;
        r->beadpos[3 * b + 1] = ps->y[b] * dx;
        r->beadpos[3 * b + 2] = ps->z[b] * dx;
    }
}

/* One row of /timeseries and one H5MD frame of the bead positions. */
static cp_status write_row(run_ctx *r, cp_msg *msg)
{
    const cp_scenario *sc = r->sc;
    const cp_lattice_units *lu = &sc->lu;
    const cp_lbm *l = r->sim.lbm;
    const long step = r->sim.cpl->step;
    int k = 0;
    r->row[k++] = (double)step * sc->dt;
    const cp_posts *ps = r->sim.posts;
    for (int p = 0; p < sc->n_posts; p++) {
        long tip = ps->first[p + 1] - 1;
        r->row[k++] = ps->x[tip] * sc->dx;
        r->row[k++] = ps->y[tip] * sc->dx;
        r->row[k++] = ps->z[tip] * sc->dx;
    }
    double sum = 0, umax = 0;
    for (size_t c = 0; c < l->ncells; c++) {
        double u = sqrt((double)l->ux[c] * l->ux[c] + (double)l->uy[c] * l->uy[c] +
                        (double)l->uz[c] * l->uz[c]);
        sum += u;
        if (u > umax) umax = u;
    }
    r->row[k++] = cp_units_to_si(lu, CP_Q_VELOCITY, sum / (double)l->ncells);
    r->row[k++] = cp_units_to_si(lu, CP_Q_VELOCITY, umax);
    for (int j = 0; j < sc->n_species; j++) {
        double tot = cp_ard_total(r->sim.ard, j);
        r->row[k++] = cp_units_to_si(lu, CP_Q_CONCENTRATION, tot / (double)l->ncells);
        r->row[k++] = cp_units_to_si(lu, CP_Q_AMOUNT, tot);
    }
    if (ps) {
        bead_positions(r);
        CP_TRY(cp_output_write_beads(r->out, step, (double)step * sc->dt, r->beadpos, msg));
    }
    return cp_output_append_row(r->out, r->row, msg);
}

/* One snapshot: u, rho and every species' C in SI, and the bead positions. */
static cp_status write_snapshot(run_ctx *r, cp_msg *msg)
{
    const cp_scenario *sc = r->sc;
    const cp_lattice_units *lu = &sc->lu;
    const cp_lbm *l = r->sim.lbm;
    const size_t nc = l->ncells;
    const double us = cp_units_to_si(lu, CP_Q_VELOCITY, 1.0);
    const double rs = cp_units_to_si(lu, CP_Q_DENSITY, 1.0);
    for (size_t c = 0; c < nc; c++) {
        r->buf[0][c] = (cp_real)(l->ux[c] * us);
        r->buf[1][c] = (cp_real)(l->uy[c] * us);
        r->buf[2][c] = (cp_real)(l->uz[c] * us);
        r->buf[3][c] = (cp_real)(l->rho[c] * rs);
    }
    const cp_out_dtype dt = sizeof(cp_real) == 4 ? CP_OUT_F32 : CP_OUT_F64;
    cp_output_field f[2 + CP_ARD_MAX_SPECIES];
    char names[CP_ARD_MAX_SPECIES][CP_NAME_MAX + 4];
    int nf = 0;
    f[nf++] = (cp_output_field){"u", "m/s", 3, dt, {r->buf[0], r->buf[1], r->buf[2]}};
    f[nf++] = (cp_output_field){"rho", "kg/m^3", 1, dt, {r->buf[3], NULL, NULL}};
    const double cs = cp_units_to_si(lu, CP_Q_CONCENTRATION, 1.0);
    for (int j = 0; j < sc->n_species; j++) {
        const cp_real *src = r->sim.ard->c[j];
        for (size_t c = 0; c < nc; c++) r->cbuf[j][c] = (cp_real)(src[c] * cs);
        snprintf(names[j], sizeof names[j], "C.%s", sc->species[j].name);
        f[nf++] = (cp_output_field){names[j], "mM", 1, dt, {r->cbuf[j], NULL, NULL}};
    }
    bead_positions(r);
    long step = r->sim.cpl->step;
    return cp_output_snapshot(r->out, step, (double)step * sc->dt, f, nf,
                              r->sim.posts ? r->beadpos : NULL, msg);
}

static cp_status save_ckpt(run_ctx *r, cp_msg *msg)
{
    /* the run file on disk first holds every row the checkpoint counts (a restart cuts to them) */
    CP_TRY(cp_output_flush(r->out, msg));
    cp_sim_counts cnt = {cp_output_rows(r->out), cp_output_frames(r->out),
                         cp_output_snapshots(r->out)};
    return cp_sim_save(&r->sim, r->ckpath, r->hash_text, &cnt, msg);
}

static int io_fail(run_ctx *r, const cp_msg *m)
{
    fprintf(stderr, "chemopost: I/O error: %s\n", m->text);
    cp_output_close(&r->out, NULL);
    return EXIT_IO;
}

/* ---- before the time loop ------------------------------------------------- */
/* The scenario as run: file text, then the overrides as comments. A restart
 * checks its checkpoint against this text's hash, and the run file keeps it. */
static int run_scenario_text(run_ctx *r)
{
    r->text = cli_read_text(r->o.scenario);
    if (!r->text) {
        fprintf(stderr, "chemopost: cannot read '%s': %s\n", r->o.scenario, strerror(errno));
        return EXIT_BAD_INPUT;
    }
    r->hash_text = cli_with_overrides(r->text, &r->o, &r->overrides);
    if (!r->hash_text) {
        fprintf(stderr, "chemopost: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    return 0;
}

/* Set and print the threads (--threads, else [run] threads, else OpenMP's)
 * with their binding and the environment that chose it: a run's speed
 * depends on these, so its log says them. Returns the thread count. */
static int run_threads(const cli_opts *o, const cp_scenario *sc)
{
    int threads = o->threads > 0 ? o->threads : sc->threads;
#ifdef _OPENMP
    if (threads > 0) omp_set_num_threads(threads);
    threads = omp_get_max_threads();
    const char *bind_names[] = {"false", "true", "master", "close", "spread"};
    int pb = (int)omp_get_proc_bind();
    const char *env_bind = getenv("OMP_PROC_BIND"), *env_places = getenv("OMP_PLACES");
    printf("threads: %d OpenMP thread%s, proc_bind %s (OMP_PROC_BIND=%s, OMP_PLACES=%s), %d cores "
           "available\n", threads, threads == 1 ? "" : "s", pb >= 0 && pb <= 4 ? bind_names[pb] : "?",
           env_bind ? env_bind : "unset", env_places ? env_places : "unset", omp_get_num_procs());
#else
    threads = 1;
    printf("threads: 1 (built without OpenMP)\n");
#endif
    return threads;
}

/* PREFIX.h5 and PREFIX.ckpt; an unusable output folder is refused here,
 * before anything runs (not after hours of it). */
static int run_output_names(run_ctx *r)
{
    r->prefix = r->o.output ? r->o.output : r->sc->output;
    size_t pl = strlen(r->prefix) + 16;
    r->h5path = malloc(pl);
    r->ckpath = malloc(pl);
    if (!r->h5path || !r->ckpath) {
        fprintf(stderr, "chemopost: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    snprintf(r->h5path, pl, "%s.h5", r->prefix);
    snprintf(r->ckpath, pl, "%s.ckpt", r->prefix);
    cp_msg m;
    if (cp_output_check_writable(r->h5path, &m) != CP_OK) {
        fprintf(stderr, "chemopost: output prefix '%s': %s\n", r->prefix, m.text);
        return EXIT_IO;
    }
    return 0;
}

/* The scene (with --restart, its state from the checkpoint, whose counts go
 * to r->counts), the snapshot scratch and the time-series columns. */
static int run_scene(run_ctx *r)
{
    const cp_scenario *sc = r->sc;
    cp_msg m;
    cp_status st = cp_sim_create(&r->sim, sc, &m);
    if (st != CP_OK) {
        fprintf(stderr, "chemopost: %s: %s\n", r->o.scenario, m.text);
        return EXIT_BAD_INPUT;
    }
    if (r->o.restart) {
        st = cp_sim_restore(&r->sim, r->o.restart, r->hash_text, &r->counts, &m);
        if (st != CP_OK) {
            fprintf(stderr, "chemopost: restart: %s\n", m.text);
            return st == CP_ERR_IO ? EXIT_IO : EXIT_BAD_INPUT;
        }
        printf("restart: %s at step %ld (t = %g s); %ld rows, %ld frames, %ld snapshots kept\n",
               r->o.restart, r->sim.cpl->step, r->sim.cpl->step * sc->dt, r->counts.rows,
               r->counts.frames, r->counts.snapshots);
    }
    const size_t nc = r->sim.lbm->ncells;
    for (int k = 0; k < 4; k++) r->buf[k] = malloc(nc * sizeof(cp_real));
    r->cbuf = calloc((size_t)sc->n_species + 1, sizeof *r->cbuf);
    for (int j = 0; j < sc->n_species; j++) r->cbuf[j] = malloc(nc * sizeof(cp_real));
    const long nbeads = r->sim.posts ? r->sim.posts->nbeads : 0;
    r->beadpos = malloc((size_t)(3 * nbeads + 3) * sizeof(double));
    if (setup_columns(r) != 0 || !r->beadpos) {
        fprintf(stderr, "chemopost: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    return 0;
}

/* Create the run file: its root, /parameters, H5MD posts and columns
 * (info's arrays are copied by cp_output_create, so they are freed here);
 * with --restart instead continue it, cut to the checkpoint's counts. */
static int run_open_output(run_ctx *r)
{
    const cp_scenario *sc = r->sc;
    const long nbeads = r->sim.posts ? r->sim.posts->nbeads : 0;
    int *beads = calloc((size_t)sc->n_posts + 1, sizeof *beads);
    const char **pnames = calloc((size_t)sc->n_posts + 1, sizeof *pnames);
    double *radius = calloc((size_t)nbeads + 1, sizeof *radius);
    int rc = 0;
    cp_msg m;
    cp_status st;
    if (!beads || !pnames || !radius) {
        fprintf(stderr, "chemopost: out of memory\n");
        rc = EXIT_BAD_INPUT;
        goto out;
    }
    for (int p = 0, b = 0; p < sc->n_posts; p++) {
        beads[p] = sc->posts[p].beads;
        pnames[p] = sc->posts[p].name;
        for (int i = 0; i < beads[p]; i++) radius[b++] = sc->posts[p].radius;
    }
    cp_output_info info = {0};
    info.scenario_text = r->hash_text;
    info.scenario_source = r->o.scenario;
    info.params = r->dl.items;
    info.n_params = r->dl.n;
    info.threads = r->threads;
    for (int a = 0; a < 3; a++) {
        info.n[a] = sc->n[a];
        info.periodic[a] = sc->periodic[a];
    }
    info.dx = sc->dx;
    info.n_posts = sc->n_posts;
    info.beads = beads;
    info.post_names = pnames;
    info.bead_radius = radius;
    if (r->o.restart) {
        st = cp_output_reopen(&r->out, r->h5path, &info, r->cols, r->ncols, r->counts.rows,
                              r->counts.frames, r->counts.snapshots, &m);
        if (st != CP_OK) {
            fprintf(stderr, "chemopost: restart: cannot continue the run file: %s\n", m.text);
            rc = EXIT_IO;
            goto out;
        }
        if (cp_output_lost_snapshots(r->out) > 0)
            fprintf(stderr, "chemopost: warning: %ld snapshot(s) of the checkpoint could not be "
                    "read back from '%s' (file missing or unreadable) and are left out of '%s'; "
                    "the run continues\n",
                    cp_output_lost_snapshots(r->out), cp_output_snapshot_dir(r->out), r->h5path);
    } else {
        st = cp_output_create(&r->out, r->h5path, &info, &m);
        if (st == CP_OK) st = cp_output_define_timeseries(r->out, r->cols, r->ncols, &m);
        if (st == CP_OK) st = cp_output_attr_str(r->out, "/", "overrides", r->overrides, &m);
        if (st == CP_OK) st = cp_output_attr_f64(r->out, "parameters", "transient", sc->transient, &m);
        if (st == CP_OK) st = cp_output_attr_str(r->out, "parameters", "transient.unit", "s", &m);
        if (st != CP_OK) { rc = io_fail(r, &m); goto out; }
    }
out:
    free(beads);
    free(pnames);
    free(radius);
    return rc;
}

/* SIGINT / SIGTERM only set a flag: the loop checks it after each block and
 * stops with a checkpoint (run_stop). */
static void install_signal_handlers(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

/* ---- the time loop ---------------------------------------------------------- */
/* The step the next block runs to: the next watchdog check (every
 * CHECK_EVERY steps), row, snapshot or checkpoint, at most the last step. */
static long next_event(const cp_scenario *sc, long n)
{
    const long out_every = sc->output_every, snap_every = sc->snapshot_every,
               ck_every = sc->checkpoint_every;
    long next = n + CHECK_EVERY - n % CHECK_EVERY;
    long e = n + out_every - n % out_every;
    if (e < next) next = e;
    if (snap_every && (e = n + snap_every - n % snap_every) < next) next = e;
    if (ck_every && (e = n + ck_every - n % ck_every) < next) next = e;
    if (next > sc->steps) next = sc->steps;
    return next;
}

/* The FTCS positivity limit, once per run: a warning, the update stays
 * stable (negative values are clipped) and the run goes on. */
static void warn_peclet(run_ctx *r, long n)
{
    const cp_scenario *sc = r->sc;
    size_t pc;
    double pe = cp_sim_peclet(&r->sim, &pc);
    if (pe > 2) {
        fprintf(stderr, "chemopost: warning: step %ld (t = %.6g s): cell Peclet number "
                "|u_k| dx / D = %.3g exceeds 2 at cell (%d, %d, %d): the FTCS central "
                "advection is no longer positive there (wiggles; negative values are "
                "clipped)\n", n, n * sc->dt, pe, (int)(pc % (size_t)sc->n[0]),
                (int)(pc / (size_t)sc->n[0] % (size_t)sc->n[1]),
                (int)(pc / ((size_t)sc->n[0] * sc->n[1])));
        r->pe_warned = 1;
    }
}

/* The watchdog after a block at step n: 0, or EXIT_UNSTABLE after saying why.
 * The checkpoint on disk is then the last good state and is not overwritten. */
static int run_check(run_ctx *r, long n)
{
    cp_msg m;
    cp_status st = cp_coupled_check(r->sim.cpl, RHO_MIN, RHO_MAX, &m);
    if (st == CP_OK) st = cp_sim_check_reynolds(&r->sim, &m); /* stokes_scale > 1 only */
    if (st != CP_OK) {
        if (!r->o.quiet && r->progress_shown && r->tty) fputc('\n', stderr);
        fprintf(stderr, "chemopost: the run became unstable at step %ld (t = %.6g s): %s\n", n,
                n * r->sc->dt, m.text);
        if (r->sc->checkpoint_every && access(r->ckpath, F_OK) == 0)
            fprintf(stderr, "chemopost: the last good checkpoint '%s' is kept (not overwritten)\n",
                    r->ckpath);
        cp_output_close(&r->out, NULL);
        return EXIT_UNSTABLE;
    }
    if (!r->pe_warned) warn_peclet(r, n);
    return 0;
}

/* What falls on step n: a row, a snapshot, a checkpoint (also at the last step). */
static int run_write_events(run_ctx *r, long n)
{
    const cp_scenario *sc = r->sc;
    const long snap_every = sc->snapshot_every, ck_every = sc->checkpoint_every;
    cp_msg m;
    if (n % sc->output_every == 0 && write_row(r, &m) != CP_OK) return io_fail(r, &m);
    if (snap_every && n % snap_every == 0 && write_snapshot(r, &m) != CP_OK) return io_fail(r, &m);
    if (ck_every && (n % ck_every == 0 || n == sc->steps) && save_ckpt(r, &m) != CP_OK)
        return io_fail(r, &m);
    return 0;
}

/* The progress line on stderr (not with --quiet): after the first 3 s, then
 * every 0.5 s on a terminal (rewritten in place) or every 10 s into a file
 * (a line each), and at the last step. */
static void run_progress(run_ctx *r, long n)
{
    const cp_scenario *sc = r->sc;
    const long steps = sc->steps;
    double now = cp_wall();
    if (!r->o.quiet && now - r->t_loop > 3.0 &&
        (now - r->t_prog > (r->tty ? 0.5 : 10.0) || n == steps)) {
        const double cells = (double)r->sim.lbm->ncells;
        double done = (double)(n - r->step0), el = now - r->t_loop;
        double mlups = done * cells / el / 1e6;
        double eta = done > 0 ? (double)(steps - n) * el / done : 0;
        char ts[32], es[32];
        cp_fmt_duration(n * sc->dt, ts, sizeof ts);
        cp_fmt_duration(eta, es, sizeof es);
        fprintf(stderr, "%sstep %ld/%ld  t = %s  %5.1f %%  %.1f MLUPS  ETA %s%s",
                r->tty ? "\r" : "", n, steps, ts, 100.0 * n / steps, mlups, es,
                r->tty ? "   " : "\n");
        fflush(stderr);
        r->t_prog = now;
        r->progress_shown = 1;
    }
}

/* Stopped by SIGINT / SIGTERM at step n: write the checkpoint, close the run
 * file and print the command that continues the run. Returns 130 / 143, or
 * EXIT_IO if the checkpoint or the run file could not be written. */
static int run_stop(run_ctx *r, long n)
{
    const int sig = g_signal;
    const char *signame = sig == SIGINT ? "SIGINT" : "SIGTERM";
    if (r->progress_shown && r->tty) fputc('\n', stderr);
    cp_msg m, m2;
    cp_status st = save_ckpt(r, &m);
    cp_status sc2 = cp_output_close(&r->out, &m2);
    if (st != CP_OK || sc2 != CP_OK) {
        fprintf(stderr, "chemopost: stopped by %s at step %ld, but: %s\n", signame, n,
                st != CP_OK ? m.text : m2.text);
        return EXIT_IO;
    }
    fprintf(stderr, "chemopost: stopped by %s at step %ld (t = %.6g s); checkpoint written to "
            "'%s'.\n  continue with: chemopost run %s", signame, n, n * r->sc->dt, r->ckpath,
            r->o.scenario);
    for (int i = 0; i < r->o.nsets; i++) fprintf(stderr, " --set '%s'", r->o.sets[i]);
    fprintf(stderr, " --output %s --restart %s\n", r->prefix, r->ckpath);
    return sig == SIGINT ? 130 : 143;
}

/* The first row and snapshot (a restart has them), then blocks between
 * events, one cp_coupled_run (one parallel region) each, each followed by
 * the watchdog, the outputs due, the progress line and the signal flag.
 * Returns 0 at the last step, else the exit code. */
static int run_loop(run_ctx *r)
{
    cp_coupled *cpl = r->sim.cpl;
    const long steps = r->sc->steps;
    int rc;
    if (!r->o.restart) {
        cp_msg m;
        if (write_row(r, &m) != CP_OK) return io_fail(r, &m);
        if (r->sc->snapshot_every && write_snapshot(r, &m) != CP_OK) return io_fail(r, &m);
    }
    r->step0 = cpl->step;
    r->t_loop = cp_wall();
    r->tty = isatty(fileno(stderr));
    r->t_prog = r->t_loop;
    while (cpl->step < steps) {
        long n = cpl->step;
        cp_coupled_run(cpl, next_event(r->sc, n) - n);
        n = cpl->step;
        if ((rc = run_check(r, n))) return rc;
        if ((rc = run_write_events(r, n))) return rc;
        run_progress(r, n);
        if (g_signal) return run_stop(r, n);
    }
    if (!r->o.quiet && r->progress_shown && r->tty) fputc('\n', stderr);
    return 0;
}

/* ---- after the time loop ---------------------------------------------------- */
/* The speed of the loop and the share of each phase of the coupled step
 * (perf/ compares these with the roofline). */
static void run_report(run_ctx *r)
{
    const cp_coupled *cpl = r->sim.cpl;
    const double cells = (double)r->sim.lbm->ncells;
    double el = cp_wall() - r->t_loop;
    double done = (double)(cpl->step - r->step0);
    printf("done: %ld steps (t = %g s) in %.3f s wall (%.3f s total), %.1f MLUPS\n",
           (long)done, cpl->step * r->sc->dt, el, cp_wall() - r->t_start,
           el > 0 ? done * cells / el / 1e6 : 0.0);
    static const char *const names[CP_NPHASES] = {"IB+posts forces", "force field + buoyancy", "enzymes",
                                                  "LBM sweep", "FTCS", "bead update"};
    double tot = 0;
    for (int k = 0; k < CP_NPHASES; k++) tot += cpl->t_phase[k];
    if (tot > 0) {
        printf("phases (share of the step loop's %.1f s):", el);
        for (int k = 0; k < CP_NPHASES; k++)
            printf("%s %s %.1f %%", k ? "," : "", names[k], 100.0 * cpl->t_phase[k] / el);
        printf(", rest (output, checks) %.1f %%\n", 100.0 * (el - tot) / el);
    }
}

/* The figures of the run file, unless --no-plot; a missing matplotlib or a
 * failing plot script is a note only: the run itself is complete. */
static void run_figures(const run_ctx *r)
{
    if (r->o.no_plot) return;
    if (!cli_have_matplotlib()) {
        printf("note: %s with matplotlib, h5py and numpy not found: no figures (install "
               "python3-matplotlib python3-h5py; draw them later with chemopost plot %s)\n",
               PYTHON, r->h5path);
    } else {
        char *args[1] = {r->h5path};
        int prc = cli_run_plot(1, args);
        if (prc != 0)
            printf("note: the plot script exited with status %d; the run itself is complete\n", prc);
    }
}

static int run_body(run_ctx *r)
{
    int rc;
    if ((rc = cli_load(&r->o, &r->sc, &r->dl))) return rc;
    if ((rc = run_scenario_text(r))) return rc;
    r->threads = run_threads(&r->o, r->sc);
    int ftz = cp_fp_flush_denormals_all();
    printf("denormals: %s\n", ftz ? "flushed to zero (FTZ/DAZ) in every thread" : "not supported here");
    cp_scenario_print(r->sc, &r->dl, stdout);
    if ((rc = run_output_names(r))) return rc;
    if ((rc = run_scene(r))) return rc;
    if ((rc = run_open_output(r))) return rc;
    printf("output: %s (+ %s)\n", r->h5path, cp_output_xdmf_path(r->out));
    if (r->sc->checkpoint_every)
        printf("  checkpoints: %s every %ld steps\n", r->ckpath, r->sc->checkpoint_every);
    install_signal_handlers();
    if ((rc = run_loop(r))) return rc;
    run_report(r);
    cli_analyse(r->sc, r->out, r->h5path, -1);
    cp_msg m;
    if (cp_output_close(&r->out, &m) != CP_OK) {
        fprintf(stderr, "chemopost: I/O error: %s\n", m.text);
        return EXIT_IO;
    }
    run_figures(r);
    return 0;
}

int cmd_run(int argc, char **argv)
{
    run_ctx r;
    memset(&r, 0, sizeof r);
    int rc = cli_parse_opts(argc, argv, 1, &r.o);
    if (rc) return rc;
    r.t_start = cp_wall();
    rc = run_body(&r);
    run_cleanup(&r);
    return rc;
}
