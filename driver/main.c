/* main.c — the chemopost program: info, run, plot.
 *
 * Exit codes: 0 ok, 1 bad input or scenario, 2 usage, 3 instability during
 * a run, 4 I/O, 130 / 143 stopped by SIGINT / SIGTERM (after a checkpoint).
 * See driver/README.md ("The program").
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "analysis.h"
#include "clock.h"
#include "checkpoint.h"
#include "flowfield.h"
#include "output.h"
#include "rft.h"
#include "scenario.h"
#include "sim.h"
#include "sweep.h"

#ifndef CP_SOURCE_DIR
#define CP_SOURCE_DIR "."
#endif
#ifndef CP_VERSION_STRING
#define CP_VERSION_STRING "unknown"
#endif

enum { EXIT_BAD_INPUT = 1, EXIT_USAGE = 2, EXIT_UNSTABLE = 3, EXIT_IO = 4 };

#define PYTHON "/usr/bin/python3"
#define PLOT_SCRIPT CP_SOURCE_DIR "/driver/plot/chemopost_plot.py"
/* Watchdog and signal check at least every this many steps. */
#define CHECK_EVERY 100
#define RHO_MIN 0.9
#define RHO_MAX 1.1

static void usage(FILE *f)
{
    fprintf(f,
        "chemopost " CP_VERSION_STRING " (" CP_REAL_NAME ") - flexible posts in a reactive solution\n"
        "\n"
        "usage:\n"
        "  chemopost help | --help\n"
        "      this text\n"
        "  chemopost info SCENARIO.ini [--set SECTION.KEY=VALUE]...\n"
        "      load and validate the scenario, print the derived lattice numbers and\n"
        "      every setup check (tau margin, posts' stable dt and spring margins,\n"
        "      diffusion number, reaction fraction, memory); runs nothing\n"
        "  chemopost run SCENARIO.ini [--set SECTION.KEY=VALUE]... [--restart CKPT]\n"
        "                [--output PREFIX] [--threads N] [--no-plot] [--quiet]\n"
        "      run the scenario: PREFIX.h5 (+ PREFIX.xmf) run file, PREFIX.ckpt checkpoints,\n"
        "      spectrum and mode class of each passive post, then the figures\n"
        "  chemopost rft SCENARIO.ini --flow RUN.h5 [--snapshot N|last | --time-dependent]\n"
        "                [--post NAME] [--points N] [--map-kappa | --bending-factor F]\n"
        "                [--set SECTION.KEY=VALUE]... [--output PREFIX] [--no-plot]\n"
        "      elasto-hydrodynamic theory (RFT filament, paper Sec. III C) of one passive post\n"
        "      in the frozen flow of snapshot N (default: the last) of RUN.h5, or with\n"
        "      --time-dependent in the flow of all its snapshots, linear in time between them,\n"
        "      for the scenario's duration; --points N centreline points (default 41, 5 to\n"
        "      100000): PREFIX.h5 (default [run] output + _rft) in the run-file layout, the\n"
        "      tip-height spectrum, the figures. The filament's B is the post's kappa_b unless\n"
        "      --bending-factor F (B = F kappa_b) or --map-kappa (F = %g: the RFT filament\n"
        "      that deflects like the paper's 5-bead chain of that kappa_b in the same flow,\n"
        "      measured; kernels/RFT.md \"The bead chain as an RFT filament\")\n"
        "  chemopost sweep SWEEP.ini [--jobs N] [--threads N] [--output DIR] [--dry-run]\n"
        "                  [--set SECTION.KEY=VALUE]... [--allow-changed] [--retry-failed] [--no-plot]\n"
        "      run every case of a sweep (one chemopost run each, --jobs at once): DIR/cases/,\n"
        "      DIR/summary.csv + .h5, the state diagram; rerun to resume (driver/README.md)\n"
        "  chemopost plot RUN.h5 [ARGS...]\n"
        "      draw the figures of a run file (" PYTHON " driver/plot/chemopost_plot.py)\n"
        "\n"
        "options:\n"
        "  --set SECTION.KEY=VALUE  override a scenario entry, e.g. --set run.duration=60s or\n"
        "                           --set 'post passive.kappa_b=0.035 pN mm^2' (repeatable)\n"
        "  --restart CKPT           continue from checkpoint CKPT (same scenario and overrides);\n"
        "                           the run file PREFIX.h5 is continued from the checkpoint's rows\n"
        "  --output PREFIX          output prefix (default: [run] output)\n"
        "  --threads N              OpenMP threads (default: [run] threads, else OpenMP's)\n"
        "  --no-plot                do not draw the figures at the end\n"
        "  --quiet                  no progress line\n"
        "\n"
        "exit status: 0 ok, 1 bad input or scenario, 2 usage, 3 instability during the run,\n"
        "             4 I/O error, 130 / 143 stopped by SIGINT / SIGTERM (checkpoint written)\n",
        CP_RFT_CHAIN_BENDING_FACTOR);
}

/* ---- command line ---------------------------------------------------------- */
typedef struct {
    const char *scenario;
    const char **sets;
    int nsets;
    const char *restart, *output;
    int threads, no_plot, quiet;
} opts;

static int parse_opts_into(int argc, char **argv, int allow_run, opts *o)
{
    o->sets = calloc((size_t)argc + 1, sizeof *o->sets);
    if (!o->sets) return EXIT_BAD_INPUT;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
#define NEED_VALUE()                                                                       \
    do {                                                                                   \
        if (i + 1 >= argc) {                                                               \
            fprintf(stderr, "chemopost: option %s needs a value (see chemopost --help)\n", a); \
            return EXIT_USAGE;                                                             \
        }                                                                                  \
    } while (0)
        if (strcmp(a, "--set") == 0) {
            NEED_VALUE();
            o->sets[o->nsets++] = argv[++i];
        } else if (strncmp(a, "--set=", 6) == 0) {
            o->sets[o->nsets++] = a + 6;
        } else if (allow_run && strcmp(a, "--restart") == 0) {
            NEED_VALUE();
            o->restart = argv[++i];
        } else if (allow_run && strcmp(a, "--output") == 0) {
            NEED_VALUE();
            o->output = argv[++i];
        } else if (allow_run && strcmp(a, "--threads") == 0) {
            NEED_VALUE();
            char *end;
            long t = strtol(argv[++i], &end, 10);
            if (*end || t < 1 || t > 4096) {
                fprintf(stderr, "chemopost: --threads '%s' must be a whole number >= 1\n", argv[i]);
                return EXIT_USAGE;
            }
            o->threads = (int)t;
        } else if (allow_run && strcmp(a, "--no-plot") == 0) {
            o->no_plot = 1;
        } else if (allow_run && strcmp(a, "--quiet") == 0) {
            o->quiet = 1;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "chemopost: unknown option '%s' (see chemopost --help)\n", a);
            return EXIT_USAGE;
        } else if (!o->scenario) {
            o->scenario = a;
        } else {
            fprintf(stderr, "chemopost: unexpected argument '%s': one scenario file only\n", a);
            return EXIT_USAGE;
        }
#undef NEED_VALUE
    }
    if (!o->scenario) {
        fprintf(stderr, "chemopost: no scenario file given (see chemopost --help)\n");
        return EXIT_USAGE;
    }
    return 0;
}

/* The options of info / run / rft; on an error (exit code returned) nothing
 * is left allocated. */
static int parse_opts(int argc, char **argv, int allow_run, opts *o)
{
    memset(o, 0, sizeof *o);
    int rc = parse_opts_into(argc, argv, allow_run, o);
    if (rc) {
        free(o->sets);
        o->sets = NULL;
    }
    return rc;
}

/* Whole file as a string (NULL + errno on failure). */
static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 4096, n = 0;
    char *s = malloc(cap);
    for (size_t k; s && (k = fread(s + n, 1, cap - n - 1, f)) > 0;) {
        n += k;
        if (cap - n - 1 == 0) {
            char *p = realloc(s, cap * 2);
            if (!p) { free(s); s = NULL; break; }
            s = p;
            cap *= 2;
        }
    }
    fclose(f);
    if (s) s[n] = 0;
    return s;
}

/* Load + validate; prints the error and returns the exit code, or 0. */
static int load(const opts *o, cp_scenario **sc, cp_derived_list *dl)
{
    cp_msg m;
    memset(dl, 0, sizeof *dl);
    cp_status st = cp_scenario_load(o->scenario, o->sets, o->nsets, sc, &m);
    if (st != CP_OK) {
        fprintf(stderr, "chemopost: %s\n", m.text);
        return EXIT_BAD_INPUT;
    }
    memset(dl, 0, sizeof *dl);
    if (cp_scenario_derive(*sc, dl, &m) != CP_OK) {
        fprintf(stderr, "chemopost: %s\n", m.text);
        return EXIT_BAD_INPUT;
    }
    return 0;
}

/* ---- info ------------------------------------------------------------------ */
static int cmd_info(int argc, char **argv)
{
    opts o;
    int rc = parse_opts(argc, argv, 0, &o);
    if (rc) return rc;
    cp_scenario *sc = NULL;
    cp_derived_list dl;
    if ((rc = load(&o, &sc, &dl))) {
        cp_derived_list_free(&dl);
        cp_scenario_destroy(&sc);
        free(o.sets);
        return rc;
    }
    cp_scenario_print(sc, &dl, stdout);
    cp_sim_params p;
    cp_msg m;
    cp_status st = cp_sim_params_make(sc, &p, &m);
    if (st == CP_OK) {
        printf("checks (lattice units):\n");
        st = cp_sim_check(sc, &p, stdout, &m);
        cp_sim_params_free(&p);
    }
    if (st != CP_OK) {
        fprintf(stderr, "chemopost: %s: %s\n", o.scenario, m.text);
        rc = EXIT_BAD_INPUT;
    } else {
        printf("all checks passed: %ld steps of %g s, %.4g M cell updates\n", sc->steps, sc->dt,
               (double)sc->steps * sc->n[0] * sc->n[1] * sc->n[2] / 1e6);
    }
    cp_derived_list_free(&dl);
    cp_scenario_destroy(&sc);
    free(o.sets);
    return rc;
}

/* ---- plot ------------------------------------------------------------------ */
/* Run the plot script with args; returns its exit status, or -1 if python
 * cannot be started. */
static int run_plot(int nargs, char **args)
{
    char **av = calloc((size_t)nargs + 3, sizeof *av);
    if (!av) return -1;
    av[0] = PYTHON;
    av[1] = PLOT_SCRIPT;
    for (int i = 0; i < nargs; i++) av[2 + i] = args[i];
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0) { free(av); return -1; }
    if (pid == 0) {
        execv(PYTHON, av);
        _exit(127);
    }
    free(av);
    int status;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (WIFEXITED(status)) return WEXITSTATUS(status) == 127 ? -1 : WEXITSTATUS(status);
    return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

static int have_matplotlib(void)
{
    if (access(PYTHON, X_OK) != 0) return 0;
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0) return 0;
    if (pid == 0) {
        execl(PYTHON, PYTHON, "-c", "import matplotlib, h5py, numpy", (char *)NULL);
        _exit(127);
    }
    int status;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

static int cmd_plot(int argc, char **argv)
{
    if (argc < 1) {
        fprintf(stderr, "chemopost plot: no run file given (chemopost plot RUN.h5 [ARGS...])\n");
        return EXIT_USAGE;
    }
    if (access(PYTHON, X_OK) != 0) {
        fprintf(stderr, "chemopost plot: %s not found: install python3-matplotlib python3-h5py\n",
                PYTHON);
        return EXIT_IO;
    }
    int rc = run_plot(argc, argv);
    if (rc < 0) {
        fprintf(stderr, "chemopost plot: cannot run %s %s\n", PYTHON, PLOT_SCRIPT);
        return EXIT_IO;
    }
    return rc;
}

/* ---- run ------------------------------------------------------------------- */
static volatile sig_atomic_t g_signal = 0;
static void on_signal(int sig) { g_signal = sig; }



typedef struct {
    const cp_scenario *sc;
    cp_sim sim;
    cp_output *out;
    int ncols;
    cp_output_column *cols;
    char (*colnames)[CP_NAME_MAX + 32];
    double *row;
    double *beadpos;   /* 3 * nbeads, m */
    cp_real *buf[4];   /* snapshot scratch: ux, uy, uz, rho in SI */
    cp_real **cbuf;    /* per species, mM */
} run_ctx;

static void add_col(run_ctx *r, const char *name, const char *unit, const char *desc)
{
    snprintf(r->colnames[r->ncols], sizeof r->colnames[0], "%s", name);
    r->cols[r->ncols].name = r->colnames[r->ncols];
    r->cols[r->ncols].unit = unit;
    r->cols[r->ncols].description = desc;
    r->ncols++;
}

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

static cp_status save_ckpt(run_ctx *r, const char *path, const char *hash_text, cp_msg *msg)
{
    /* the run file on disk first holds every row the checkpoint counts (a restart cuts to them) */
    CP_TRY(cp_output_flush(r->out, msg));
    cp_sim_counts cnt = {cp_output_rows(r->out), cp_output_frames(r->out),
                         cp_output_snapshots(r->out)};
    return cp_sim_save(&r->sim, path, hash_text, &cnt, msg);
}

/* Read a time-series column back from the run file (for the analysis). */
static double *read_column(cp_output *out, const char *name, long n)
{
    double *v = malloc((size_t)(n > 0 ? n : 1) * sizeof *v);
    if (v && cp_output_read_column(out, name, v, n, NULL) != CP_OK) {
        free(v);
        v = NULL;
    }
    return v;
}

/* Spectrum and class of every post, coated or passive (only >= 0: that post
 * only), from the time series of out; printed and stored as /analysis/NAME
 * attributes. The coated posts matter too: the paper's Figs. 5-6 class the UR
 * post by kappa_b, and Fig. 1's CAT post should stay upright. */
static void analyse(const cp_scenario *sc, cp_output *out, const char *h5path, int only)
{
    long n = cp_output_rows(out);
    int any = 0;
    for (int p = 0; p < sc->n_posts; p++) any |= only < 0 || p == only;
    if (!any) return;
    double *t = read_column(out, "time", n);
    printf("analysis (transient %g s, %ld samples every %g s):\n", sc->transient, n,
           sc->output_interval);
    for (int p = 0; p < sc->n_posts; p++) {
        const cp_post *q = &sc->posts[p];
        if (only >= 0 && p != only) continue;
        char b[3][CP_NAME_MAX + 32];
        double *xyz[3];
        const char *ax[3] = {"tip_x", "tip_y", "tip_z"};
        for (int a = 0; a < 3; a++) {
            snprintf(b[a], sizeof b[a], "post.%s.%s", q->name, ax[a]);
            xyz[a] = read_column(out, b[a], n);
        }
        char grp[CP_NAME_MAX + 16];
        snprintf(grp, sizeof grp, "analysis/%s", q->name);
        cp_msg m;
        if (!t || !xyz[0] || !xyz[1] || !xyz[2]) {
            printf("  post %s: cannot read its time series back from %s\n", q->name, h5path);
        } else {
            cp_tip_series ts = {t, xyz[0], xyz[1], xyz[2], (size_t)n, q->length,
                                {q->x, q->y, q->anchor_height},
                                {sc->size[0], sc->size[1], sc->size[2]}, sc->transient};
            cp_post_class pc;
            cp_status s2 = cp_classify_post(&ts, NULL, &pc, &m);
            /* the spectrum the rules used: from the motion's onset on (a still
             * stretch before it dilutes the peak, driver/CLASSIFY.md); this
             * call adds only the peak amplitude */
            cp_spectrum spec;
            memset(&spec, 0, sizeof spec);
            cp_spectrum_opts so = cp_spectrum_defaults();
            so.skip_s = sc->transient + (s2 == CP_OK ? pc.m.t_onset : 0.0);
            cp_msg m1;
            cp_status s1 = cp_spectrum_compute(xyz[2], (size_t)n, sc->output_interval, &so, &spec, &m1);
            if (s1 != CP_OK) printf("  post %s: no spectrum: %s\n", q->name, m1.text);
            if (s2 != CP_OK) {
                printf("  post %s: not classified: %s\n", q->name, m.text);
                cp_output_attr_str(out, grp, "label", "none", NULL);
                cp_output_attr_str(out, grp, "reason", m.text, NULL);
            } else {
                const cp_post_metrics *mm = &pc.m;
                double f = mm->has_peak ? mm->f_peak : NAN;
                printf("  post %s: %s (rule %s), f = %.4g mHz (resolution %.3g mHz), peak share %.3g"
                       " (from %.0f s after the transient)\n    %s\n", q->name,
                       cp_mode_name(pc.mode), pc.rule, f * 1e3, mm->resolution * 1e3,
                       mm->peak_share, mm->t_onset, pc.reason);
                struct { const char *k; double v; } a[] = {
                    {"f_mHz", f * 1e3}, {"resolution_mHz", mm->resolution * 1e3},
                    {"peak_share", mm->peak_share},
                    {"peak_amp_m", s1 == CP_OK ? spec.peak_amp : NAN},
                    {"peak_share_window", mm->peak_share_window},
                    {"n_window", (double)mm->n_window}, {"t_window_s", mm->t_window},
                    {"t_onset_s", mm->t_onset}, {"period_s", mm->period},
                    {"n_extrema", (double)mm->n_extrema}, {"n_swings", (double)mm->n_swings},
                    {"n_cycles", mm->n_cycles},
                    {"amp_max", mm->amp_max}, {"amp_first", mm->amp_first},
                    {"amp_last", mm->amp_last}, {"decay_cycle", mm->decay_cycle},
                    {"decay_fit", mm->decay_fit},
                    {"amp_env_max", mm->amp_env_max}, {"amp_tail", mm->amp_tail},
                    {"sustain", mm->sustain}, {"growth_tail", mm->growth_tail},
                    {"n_tail", (double)mm->n_tail},
                    {"decay_ratio", mm->decay_ratio}, {"h_end", mm->h_end},
                    {"wall_gap_end", mm->wall_gap_end}, {"drift_end", mm->drift_end},
                    {"bend_end", mm->bend_end}, {"lateral_amp", mm->lateral_amp},
                    {"transient_s", sc->transient}};
                cp_output_attr_str(out, grp, "label", cp_mode_name(pc.mode), NULL);
                cp_output_attr_str(out, grp, "rule", pc.rule, NULL);
                cp_output_attr_str(out, grp, "reason", pc.reason, NULL);
                for (size_t i = 0; i < sizeof a / sizeof a[0]; i++)
                    cp_output_attr_f64(out, grp, a[i].k, a[i].v, NULL);
            }
            cp_spectrum_release(&spec);
        }
        for (int a = 0; a < 3; a++) free(xyz[a]);
    }
    free(t);
    cp_output_flush(out, NULL);
}

static int io_fail(run_ctx *r, const cp_msg *m)
{
    fprintf(stderr, "chemopost: I/O error: %s\n", m->text);
    cp_output_close(&r->out, NULL);
    return EXIT_IO;
}

static int cmd_run(int argc, char **argv)
{
    opts o;
    int rc = parse_opts(argc, argv, 1, &o);
    if (rc) return rc;
    double t_start = cp_wall();
    /* everything the run holds, freed at out: on every exit (LeakSanitizer
     * runs the error paths too) */
    cp_scenario *sc = NULL;
    cp_derived_list dl;
    memset(&dl, 0, sizeof dl);
    char *text = NULL, *hash_text = NULL, *overrides = NULL, *h5path = NULL, *ckpath = NULL;
    int *beads = NULL;
    const char **pnames = NULL;
    double *radius = NULL;
    run_ctx r;
    memset(&r, 0, sizeof r);
    cp_msg m;
    cp_status st;
    if ((rc = load(&o, &sc, &dl))) goto out;

    /* the scenario as run: file text, then the overrides as comments */
    text = read_text(o.scenario);
    if (!text) {
        fprintf(stderr, "chemopost: cannot read '%s': %s\n", o.scenario, strerror(errno));
        rc = EXIT_BAD_INPUT;
        goto out;
    }
    size_t tl = strlen(text) + 64;
    for (int i = 0; i < o.nsets; i++) tl += strlen(o.sets[i]) + 8;
    hash_text = malloc(tl);
    overrides = malloc(tl);
    if (!hash_text || !overrides) {
        fprintf(stderr, "chemopost: out of memory\n");
        rc = EXIT_BAD_INPUT;
        goto out;
    }
    strcpy(hash_text, text);
    overrides[0] = 0;
    if (o.nsets) strcat(hash_text, "\n; command-line overrides (--set):\n");
    for (int i = 0; i < o.nsets; i++) {
        strcat(hash_text, "; ");
        strcat(hash_text, o.sets[i]);
        strcat(hash_text, "\n");
        strcat(overrides, o.sets[i]);
        if (i + 1 < o.nsets) strcat(overrides, "\n");
    }

    /* threads */
    int threads = o.threads > 0 ? o.threads : sc->threads;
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
    int ftz = cp_fp_flush_denormals_all();
    printf("denormals: %s\n", ftz ? "flushed to zero (FTZ/DAZ) in every thread" : "not supported here");
    cp_scenario_print(sc, &dl, stdout);

    /* output names, refused before anything runs */
    const char *prefix = o.output ? o.output : sc->output;
    size_t pl = strlen(prefix) + 16;
    h5path = malloc(pl);
    ckpath = malloc(pl);
    if (!h5path || !ckpath) {
        fprintf(stderr, "chemopost: out of memory\n");
        rc = EXIT_BAD_INPUT;
        goto out;
    }
    snprintf(h5path, pl, "%s.h5", prefix);
    snprintf(ckpath, pl, "%s.ckpt", prefix);
    if (cp_output_check_writable(h5path, &m) != CP_OK) {
        fprintf(stderr, "chemopost: output prefix '%s': %s\n", prefix, m.text);
        rc = EXIT_IO;
        goto out;
    }

    /* the scene */
    r.sc = sc;
    st = cp_sim_create(&r.sim, sc, &m);
    if (st != CP_OK) {
        fprintf(stderr, "chemopost: %s: %s\n", o.scenario, m.text);
        rc = EXIT_BAD_INPUT;
        goto out;
    }
    cp_sim_counts counts = {0, 0, 0};
    if (o.restart) {
        st = cp_sim_restore(&r.sim, o.restart, hash_text, &counts, &m);
        if (st != CP_OK) {
            fprintf(stderr, "chemopost: restart: %s\n", m.text);
            rc = st == CP_ERR_IO ? EXIT_IO : EXIT_BAD_INPUT;
            goto out;
        }
        printf("restart: %s at step %ld (t = %g s); %ld rows, %ld frames, %ld snapshots kept\n",
               o.restart, r.sim.cpl->step, r.sim.cpl->step * sc->dt, counts.rows, counts.frames,
               counts.snapshots);
    }
    const size_t nc = r.sim.lbm->ncells;
    for (int k = 0; k < 4; k++) r.buf[k] = malloc(nc * sizeof(cp_real));
    r.cbuf = calloc((size_t)sc->n_species + 1, sizeof *r.cbuf);
    for (int j = 0; j < sc->n_species; j++) r.cbuf[j] = malloc(nc * sizeof(cp_real));
    const long nbeads = r.sim.posts ? r.sim.posts->nbeads : 0;
    r.beadpos = malloc((size_t)(3 * nbeads + 3) * sizeof(double));
    if (setup_columns(&r) != 0 || !r.beadpos) {
        fprintf(stderr, "chemopost: out of memory\n");
        rc = EXIT_BAD_INPUT;
        goto out;
    }

    /* the run file */
    beads = calloc((size_t)sc->n_posts + 1, sizeof *beads);
    pnames = calloc((size_t)sc->n_posts + 1, sizeof *pnames);
    radius = calloc((size_t)nbeads + 1, sizeof *radius);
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
    info.scenario_text = hash_text;
    info.scenario_source = o.scenario;
    info.params = dl.items;
    info.n_params = dl.n;
    info.threads = threads;
    for (int a = 0; a < 3; a++) {
        info.n[a] = sc->n[a];
        info.periodic[a] = sc->periodic[a];
    }
    info.dx = sc->dx;
    info.n_posts = sc->n_posts;
    info.beads = beads;
    info.post_names = pnames;
    info.bead_radius = radius;
    if (o.restart) {
        st = cp_output_reopen(&r.out, h5path, &info, r.cols, r.ncols, counts.rows, counts.frames,
                              counts.snapshots, &m);
        if (st != CP_OK) {
            fprintf(stderr, "chemopost: restart: cannot continue the run file: %s\n", m.text);
            rc = EXIT_IO;
            goto out;
        }
        if (cp_output_lost_snapshots(r.out) > 0)
            fprintf(stderr, "chemopost: warning: %ld snapshot(s) of the checkpoint could not be "
                    "read back from '%s' (file missing or unreadable) and are left out of '%s'; "
                    "the run continues\n",
                    cp_output_lost_snapshots(r.out), cp_output_snapshot_dir(r.out), h5path);
    } else {
        st = cp_output_create(&r.out, h5path, &info, &m);
        if (st == CP_OK) st = cp_output_define_timeseries(r.out, r.cols, r.ncols, &m);
        if (st == CP_OK) st = cp_output_attr_str(r.out, "/", "overrides", overrides, &m);
        if (st == CP_OK) st = cp_output_attr_f64(r.out, "parameters", "transient", sc->transient, &m);
        if (st == CP_OK) st = cp_output_attr_str(r.out, "parameters", "transient.unit", "s", &m);
        if (st != CP_OK) { rc = io_fail(&r, &m); goto out; }
    }
    free(beads);
    free(pnames);
    free(radius);
    beads = NULL;
    pnames = NULL;
    radius = NULL;
    printf("output: %s (+ %s)\n", h5path, cp_output_xdmf_path(r.out));
    if (sc->checkpoint_every) printf("  checkpoints: %s every %ld steps\n", ckpath, sc->checkpoint_every);

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    cp_coupled *cpl = r.sim.cpl;
    const long steps = sc->steps, out_every = sc->output_every, snap_every = sc->snapshot_every,
               ck_every = sc->checkpoint_every;
    if (!o.restart) {
        if ((st = write_row(&r, &m)) != CP_OK) { rc = io_fail(&r, &m); goto out; }
        if (snap_every && (st = write_snapshot(&r, &m)) != CP_OK) { rc = io_fail(&r, &m); goto out; }
    }

    /* the time loop: blocks between events, one parallel region each */
    const long step0 = cpl->step;
    const double t_loop = cp_wall();
    const int tty = isatty(fileno(stderr));
    double t_prog = t_loop;
    int progress_shown = 0;
    const double cells = (double)nc;
    int pe_warned = 0;
    while (cpl->step < steps) {
        long n = cpl->step;
        long next = n + CHECK_EVERY - n % CHECK_EVERY;
        long e = n + out_every - n % out_every;
        if (e < next) next = e;
        if (snap_every && (e = n + snap_every - n % snap_every) < next) next = e;
        if (ck_every && (e = n + ck_every - n % ck_every) < next) next = e;
        if (next > steps) next = steps;
        cp_coupled_run(cpl, next - n);
        n = cpl->step;

        st = cp_coupled_check(cpl, RHO_MIN, RHO_MAX, &m);
        if (st == CP_OK) st = cp_sim_check_reynolds(&r.sim, &m); /* stokes_scale > 1 only */
        if (st != CP_OK) {
            if (!o.quiet && progress_shown && tty) fputc('\n', stderr);
            fprintf(stderr, "chemopost: the run became unstable at step %ld (t = %.6g s): %s\n", n,
                    n * sc->dt, m.text);
            if (ck_every && access(ckpath, F_OK) == 0)
                fprintf(stderr, "chemopost: the last good checkpoint '%s' is kept (not overwritten)\n",
                        ckpath);
            cp_output_close(&r.out, NULL);
            rc = EXIT_UNSTABLE;
            goto out;
        }
        if (!pe_warned) { /* FTCS positivity limit, once per run: a warning, it stays stable */
            size_t pc;
            double pe = cp_sim_peclet(&r.sim, &pc);
            if (pe > 2) {
                fprintf(stderr, "chemopost: warning: step %ld (t = %.6g s): cell Peclet number "
                        "|u_k| dx / D = %.3g exceeds 2 at cell (%d, %d, %d): the FTCS central "
                        "advection is no longer positive there (wiggles; negative values are "
                        "clipped)\n", n, n * sc->dt, pe, (int)(pc % (size_t)sc->n[0]),
                        (int)(pc / (size_t)sc->n[0] % (size_t)sc->n[1]),
                        (int)(pc / ((size_t)sc->n[0] * sc->n[1])));
                pe_warned = 1;
            }
        }
        if (n % out_every == 0 && (st = write_row(&r, &m)) != CP_OK) { rc = io_fail(&r, &m); goto out; }
        if (snap_every && n % snap_every == 0 && (st = write_snapshot(&r, &m)) != CP_OK)
            { rc = io_fail(&r, &m); goto out; }
        if (ck_every && (n % ck_every == 0 || n == steps) &&
            (st = save_ckpt(&r, ckpath, hash_text, &m)) != CP_OK)
            { rc = io_fail(&r, &m); goto out; }

        double now = cp_wall();
        if (!o.quiet && now - t_loop > 3.0 && (now - t_prog > (tty ? 0.5 : 10.0) || n == steps)) {
            double done = (double)(n - step0), el = now - t_loop;
            double mlups = done * cells / el / 1e6;
            double eta = done > 0 ? (double)(steps - n) * el / done : 0;
            char ts[32], es[32];
            cp_fmt_duration(n * sc->dt, ts, sizeof ts);
            cp_fmt_duration(eta, es, sizeof es);
            fprintf(stderr, "%sstep %ld/%ld  t = %s  %5.1f %%  %.1f MLUPS  ETA %s%s",
                    tty ? "\r" : "", n, steps, ts, 100.0 * n / steps, mlups, es,
                    tty ? "   " : "\n");
            fflush(stderr);
            t_prog = now;
            progress_shown = 1;
        }
        if (g_signal) {
            int sig = g_signal;
            if (progress_shown && tty) fputc('\n', stderr);
            st = save_ckpt(&r, ckpath, hash_text, &m);
            cp_msg m2;
            cp_status sc2 = cp_output_close(&r.out, &m2);
            if (st != CP_OK || sc2 != CP_OK) {
                fprintf(stderr, "chemopost: stopped by %s at step %ld, but: %s\n",
                        sig == SIGINT ? "SIGINT" : "SIGTERM", n, st != CP_OK ? m.text : m2.text);
                rc = EXIT_IO;
                goto out;
            }
            fprintf(stderr, "chemopost: stopped by %s at step %ld (t = %.6g s); checkpoint written to "
                    "'%s'.\n  continue with: chemopost run %s", sig == SIGINT ? "SIGINT" : "SIGTERM",
                    n, n * sc->dt, ckpath, o.scenario);
            for (int i = 0; i < o.nsets; i++) fprintf(stderr, " --set '%s'", o.sets[i]);
            fprintf(stderr, " --output %s --restart %s\n", prefix, ckpath);
            rc = sig == SIGINT ? 130 : 143;
            goto out;
        }
    }
    if (!o.quiet && progress_shown && tty) fputc('\n', stderr);
    double el = cp_wall() - t_loop;
    double done = (double)(cpl->step - step0);
    printf("done: %ld steps (t = %g s) in %.3f s wall (%.3f s total), %.1f MLUPS\n",
           (long)done, cpl->step * sc->dt, el, cp_wall() - t_start, el > 0 ? done * cells / el / 1e6 : 0.0);
    {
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

    analyse(sc, r.out, h5path, -1);
    if (cp_output_close(&r.out, &m) != CP_OK) {
        fprintf(stderr, "chemopost: I/O error: %s\n", m.text);
        rc = EXIT_IO;
        goto out;
    }
    rc = 0;
    if (!o.no_plot) {
        if (!have_matplotlib()) {
            printf("note: %s with matplotlib, h5py and numpy not found: no figures (install "
                   "python3-matplotlib python3-h5py; draw them later with chemopost plot %s)\n",
                   PYTHON, h5path);
        } else {
            char *args[1] = {h5path};
            int prc = run_plot(1, args);
            if (prc != 0)
                printf("note: the plot script exited with status %d; the run itself is complete\n", prc);
        }
    }
out:
    cp_output_close(&r.out, NULL); /* after an error: keep what was written */
    for (int k = 0; k < 4; k++) free(r.buf[k]);
    if (r.cbuf && sc)
        for (int j = 0; j < sc->n_species; j++) free(r.cbuf[j]);
    free(r.cbuf);
    free(r.beadpos);
    free(r.cols);
    free(r.colnames);
    free(r.row);
    cp_sim_destroy(&r.sim);
    free(beads);
    free(pnames);
    free(radius);
    cp_derived_list_free(&dl);
    cp_scenario_destroy(&sc);
    free(text);
    free(hash_text);
    free(overrides);
    free(h5path);
    free(ckpath);
    free(o.sets);
    return rc;
}

/* ---- rft: the elasto-hydrodynamic theory in a simulated flow (paper III C) --- */
/* The scenario text as run: the file, then the overrides as comment lines.
 * *overrides gets the overrides, one a line. NULL + errno if unreadable. */
static char *scenario_text(const opts *o, char **overrides)
{
    char *text = read_text(o->scenario);
    if (!text) return NULL;
    size_t tl = strlen(text) + 64;
    for (int i = 0; i < o->nsets; i++) tl += strlen(o->sets[i]) + 8;
    char *h = malloc(tl), *ov = malloc(tl);
    if (!h || !ov) {
        free(text);
        free(h);
        free(ov);
        errno = ENOMEM;
        return NULL;
    }
    strcpy(h, text);
    free(text);
    ov[0] = 0;
    if (o->nsets) strcat(h, "\n; command-line overrides (--set):\n");
    for (int i = 0; i < o->nsets; i++) {
        strcat(h, "; ");
        strcat(h, o->sets[i]);
        strcat(h, "\n");
        strcat(ov, o->sets[i]);
        if (i + 1 < o->nsets) strcat(ov, "\n");
    }
    *overrides = ov;
    return h;
}

#define RFT_POINTS 41 /* default of --points */

/* what cmd_rft holds, freed by rft_cleanup on every exit */
typedef struct {
    char **rest;
    opts o;
    cp_scenario *sc;
    cp_derived_list dl;
    cp_flowfield ff;
    cp_flowseq seq;
    cp_rft *rf;
    cp_output *out;
    char *h5path, *overrides, *text;
    double *radius, *pos;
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

static int rft_body(int argc, char **argv, rft_res *R)
{
    /* the rft options first; the rest (scenario, --set, --output, --no-plot,
     * --quiet) as for run */
    const char *flow = NULL, *post_name = NULL;
    long snapshot = -1;
    int snapshot_given = 0, td = 0, npoints = RFT_POINTS, map_kappa = 0, factor_given = 0;
    double bfactor = 1.0; /* B = bfactor kappa_b */
    char **rest = R->rest = calloc((size_t)argc + 1, sizeof *rest);
    int nrest = 0;
    if (!rest) return EXIT_BAD_INPUT;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int is_flow = strcmp(a, "--flow") == 0, is_snap = strcmp(a, "--snapshot") == 0,
            is_post = strcmp(a, "--post") == 0, is_points = strcmp(a, "--points") == 0,
            is_bf = strcmp(a, "--bending-factor") == 0;
        if (strcmp(a, "--time-dependent") == 0) {
            td = 1;
        } else if (strcmp(a, "--map-kappa") == 0) {
            map_kappa = 1;
        } else if (is_flow || is_snap || is_post || is_points || is_bf) {
            if (i + 1 >= argc) {
                fprintf(stderr, "chemopost rft: option %s needs a value (see chemopost --help)\n", a);
                return EXIT_USAGE;
            }
            const char *v = argv[++i];
            if (is_flow) flow = v;
            else if (is_post) post_name = v;
            else if (is_bf) {
                int brc = rft_bending_factor(v, &bfactor);
                if (brc) return brc;
                factor_given = 1;
            }
            else if (is_points) {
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
                npoints = (int)n;
            } else {
                snapshot_given = 1;
                if (strcmp(v, "last") == 0) snapshot = -1;
                else {
                    char *end;
                    long s = strtol(v, &end, 10);
                    if (!*v || *end || s < 0) {
                        fprintf(stderr, "chemopost rft: --snapshot '%s' must be a snapshot number "
                                "(0, 1, ...) or 'last'\n", v);
                        return EXIT_USAGE;
                    }
                    snapshot = s;
                }
            }
        } else if (strcmp(a, "--restart") == 0 || strcmp(a, "--threads") == 0) {
            fprintf(stderr, "chemopost rft: option %s is for chemopost run only\n", a);
            return EXIT_USAGE;
        } else {
            rest[nrest++] = argv[i];
        }
    }
    if (td && snapshot_given) {
        fprintf(stderr, "chemopost rft: --snapshot (one frozen snapshot) and --time-dependent (all "
                "snapshots in time) exclude each other\n");
        return EXIT_USAGE;
    }
    if (map_kappa && factor_given) {
        fprintf(stderr, "chemopost rft: --map-kappa (F = %g, measured) and --bending-factor F "
                "exclude each other\n", CP_RFT_CHAIN_BENDING_FACTOR);
        return EXIT_USAGE;
    }
    if (map_kappa) bfactor = CP_RFT_CHAIN_BENDING_FACTOR;
    int rc = parse_opts(nrest, rest, 1, &R->o);
    if (rc) return rc;
    const opts o = R->o;
    if (!flow) {
        fprintf(stderr, "chemopost rft: no flow given: --flow RUN.h5 (a chemopost run file with "
                "snapshots)\n");
        return EXIT_USAGE;
    }
    if ((rc = load(&o, &R->sc, &R->dl))) return rc;
    cp_scenario *sc = R->sc;
    cp_msg m;

    /* the post */
    int ip = -1;
    if (post_name) {
        ip = cp_scenario_find_post(sc, post_name);
        if (ip < 0) {
            fprintf(stderr, "chemopost rft: %s: no post '%s' (posts:", o.scenario, post_name);
            for (int p = 0; p < sc->n_posts; p++) fprintf(stderr, " %s", sc->posts[p].name);
            fprintf(stderr, "%s)\n", sc->n_posts ? "" : " none");
            return EXIT_BAD_INPUT;
        }
    } else {
        for (int p = 0; p < sc->n_posts && ip < 0; p++)
            if (sc->posts[p].enzyme < 0) ip = p;
        if (ip < 0) {
            fprintf(stderr, "chemopost rft: %s has no uncoated (passive) post: name one with "
                    "--post NAME\n", o.scenario);
            return EXIT_BAD_INPUT;
        }
    }
    const cp_post *q = &sc->posts[ip];
    if (q->enzyme >= 0)
        printf("note: post %s is coated (%s); the theory treats it as passive\n", q->name,
               sc->enzymes[q->enzyme].name);

    /* the flow: one frozen snapshot, or all of them in time */
    const cp_flowfield *F;
    double u_max;
    const double duration = (double)sc->steps * sc->dt;
    cp_status st = td ? cp_flowseq_open(flow, &R->seq, &m) : cp_flowfield_read(flow, snapshot, &R->ff, &m);
    if (st != CP_OK) {
        fprintf(stderr, "chemopost rft: %s\n", m.text);
        return st == CP_ERR_IO ? EXIT_IO : EXIT_BAD_INPUT;
    }
    if (td) {
        const cp_flowseq *S = &R->seq;
        F = &S->a;
        u_max = S->u_max;
        const double t0 = S->times[0], t1 = S->times[S->n - 1], gap = t1 - S->times[S->n - 2];
        printf("flow: %s, %ld snapshots from t = %g s to %g s, linear in time between them, "
               "%d x %d x %d cells of %g m, |u|max = %.4g m/s (at t = %g s)\n", flow, S->n, t0, t1,
               F->n[0], F->n[1], F->n[2], F->dx, u_max, S->u_max_time);
        if (t0 > 1e-9 * (t1 - t0)) {
            fprintf(stderr, "chemopost rft: flow file '%s' starts at t = %g s: the time-dependent "
                    "flow must start at t = 0 s with the theory's upright filament (a frozen "
                    "snapshot: --snapshot N)\n", flow, t0);
            return EXIT_BAD_INPUT;
        }
        if (duration > t1 + gap) {
            fprintf(stderr, "chemopost rft: the duration %g s ([run] duration of %s) runs past the "
                    "flow's last snapshot at t = %g s by more than its snapshot spacing (%g s): "
                    "shorten it, e.g. --set run.duration=%g s\n", duration, o.scenario, t1, gap,
                    floor(t1));
            return EXIT_BAD_INPUT;
        }
        if (duration > t1)
            printf("note: the flow is held at the last snapshot (t = %g s) for the final %.3g s\n",
                   t1, duration - t1);
    } else {
        F = &R->ff;
        u_max = F->u_max;
        printf("flow: %s snapshot %06ld of %ld (t = %g s, step %ld), %d x %d x %d cells of %g m, "
               "|u|max = %.4g m/s\n", flow, F->snapshot, F->n_snapshots, F->time, F->step, F->n[0],
               F->n[1], F->n[2], F->dx, u_max);
    }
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
    cp_rft_grid grid = {F->n[0], F->n[1], F->n[2], F->dx,
                        {F->origin[0], F->origin[1], F->origin[2]},
                        F->ux, F->uy, F->uz, NULL, NULL, NULL};
    if (cp_rft_grid_check(&grid, &m) != CP_OK) {
        fprintf(stderr, "chemopost rft: %s: %s\n", flow, m.text);
        return EXIT_IO;
    }

    /* the filament: clamped at the floor below the post's anchor */
    /* B: the post's kappa_b, or mapped (--map-kappa, --bending-factor): only
     * M0 B enters the filament's shape (RFT.md), so one factor maps both the
     * chain's bending and its drag */
    const double L = q->length, B = bfactor * q->kappa_b, eta = sc->rho0 * sc->nu,
                 eps = q->radius / L;
    cp_rft_params p;
    cp_rft_params_default(&p);
    p.n = npoints;
    if (cp_rft_params_si(&p, L, B, eta, eps, &m) != CP_OK) {
        fprintf(stderr, "chemopost rft: post %s: %s\n", q->name, m.text);
        return EXIT_BAD_INPUT;
    }
    p.anchor[0] = q->x;
    p.anchor[1] = q->y;
    p.anchor[2] = F->origin[2];
    if (td) {
        p.flow = cp_flowseq_sample;
        p.flow_ctx = &R->seq;
    } else {
        p.flow = cp_rft_flow_grid;
        p.flow_ctx = &grid;
    }
    /* dt: the solver's default (dt_max / 2), reduced to U_max dt <= 0.1 ds
     * (RFT.md: keeps the length to 1e-4; U_max over every snapshot used), then
     * to a whole fraction of the output interval so that rows fall on the
     * simulation's times */
    const double ds = L / (p.n - 1), out_int = (double)sc->output_every * sc->dt;
    double dt0 = cp_rft_dt_max(&p) / 2;
    const char *dt_why = "dt_max / 2";
    if (u_max > 0 && 0.1 * ds / u_max < dt0) {
        dt0 = 0.1 * ds / u_max;
        dt_why = "U_max dt = 0.1 ds";
    }
    long nsub = (long)ceil(out_int / dt0 * (1 - 1e-12));
    if (nsub < 1) nsub = 1;
    p.dt = out_int / nsub;
    if ((st = cp_rft_create(&R->rf, &p, &m)) != CP_OK) {
        fprintf(stderr, "chemopost rft: post %s: %s\n", q->name, m.text);
        return EXIT_BAD_INPUT;
    }
    const double M0 = p.mobility, t_el = cp_rft_elastic_time(&p);
    const long rows = sc->steps / sc->output_every + 1;
    if (bfactor != 1.0)
        printf("bending: B = %g x kappa_b = %g x %g = %g N m^2 (%s)\n", bfactor, bfactor,
               q->kappa_b, B, map_kappa ? "--map-kappa: the measured 5-bead chain mapping, "
               "kernels/RFT.md" : "--bending-factor");
    printf("post %s: anchor (%g, %g, %g) m, L = %g m, a = %g m (eps = %.4g), B = %g N m^2, "
           "eta = %g Pa s\n  M0 = %.4g m/(N s), zeta = %g, elastic time L^4/(M0 B) = %.4g s, "
           "eta~ = L^3 U_max/(M0 B) = %.4g\n  %d points, dt = %.4g s (%ld per output interval of "
           "%g s; limit %.4g s from %s; dt_max = %.4g s), %ld rows over %g s\n",
           q->name, p.anchor[0], p.anchor[1], p.anchor[2], L, q->radius, eps, B, eta, M0, p.zeta,
           t_el, L * L * L * u_max / (M0 * B), p.n, p.dt, nsub, out_int, dt0, dt_why,
           cp_rft_dt_max(&p), rows, duration);

    /* the output: same layout as a run, one post of n points */
    const char *prefix0 = o.output ? o.output : sc->output;
    size_t pl = strlen(prefix0) + 16;
    R->h5path = malloc(pl);
    if (!R->h5path) {
        fprintf(stderr, "chemopost rft: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    snprintf(R->h5path, pl, o.output ? "%s.h5" : "%s_rft.h5", prefix0);
    if (cp_output_check_writable(R->h5path, &m) != CP_OK) {
        fprintf(stderr, "chemopost rft: output '%s': %s\n", R->h5path, m.text);
        return EXIT_IO;
    }
    R->text = scenario_text(&o, &R->overrides);
    if (!R->text) {
        fprintf(stderr, "chemopost rft: cannot read '%s': %s\n", o.scenario, strerror(errno));
        return EXIT_BAD_INPUT;
    }
    const int np = p.n;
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
    info.scenario_source = o.scenario;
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
    enum { NCOL = 8 };
    char cn[NCOL - 1][CP_NAME_MAX + 32];
    static const char *const suffix[NCOL - 1] = {"tip_x", "tip_y", "tip_z", "length",
                                                 "flow_x", "flow_y", "flow_z"};
    for (int c = 0; c < NCOL - 1; c++)
        snprintf(cn[c], sizeof cn[c], "post.%s.%s", q->name, suffix[c]);
    const char *tipd = "tip X(L) of the RFT filament (chamber corner at 0)";
    const char *flowd = "background flow U at the filament's tip at this time (the flow the theory "
                        "sees there)";
    cp_output_column cols[NCOL] = {
        {"time", "s", td ? "time of the RFT integration (= the flow's time, linear between "
                           "snapshots)" : "time of the RFT integration (flow frozen)"},
        {cn[0], "m", tipd}, {cn[1], "m", tipd}, {cn[2], "m", tipd},
        {cn[3], "m", "polygon length of the filament (L held by the length penalty)"},
        {cn[4], "m/s", flowd}, {cn[5], "m/s", flowd}, {cn[6], "m/s", flowd}};
    st = cp_output_create(&R->out, R->h5path, &info, &m);
    if (st == CP_OK) st = cp_output_define_timeseries(R->out, cols, NCOL, &m);
    if (st == CP_OK) st = cp_output_attr_str(R->out, "/", "overrides", R->overrides, &m);
    if (st == CP_OK) st = cp_output_attr_str(R->out, "/", "model", "rft", &m);
    if (st == CP_OK) st = cp_output_attr_f64(R->out, "parameters", "transient", sc->transient, &m);
    if (st == CP_OK) st = cp_output_attr_str(R->out, "parameters", "transient.unit", "s", &m);
    {
        const double t_first = td ? R->seq.times[0] : F->time;
        const double t_last = td ? R->seq.times[R->seq.n - 1] : F->time;
        struct { const char *k; double v; } a[] = {
            {"snapshot", td ? -1.0 : (double)F->snapshot}, {"snapshot_time_s", td ? NAN : F->time},
            {"snapshot_step", td ? -1.0 : (double)F->step},
            {"snapshots_used", td ? (double)R->seq.n : 1.0},
            {"flow_t_first_s", t_first}, {"flow_t_last_s", t_last},
            {"u_max_m_per_s", u_max},
            {"L_m", L}, {"a_m", q->radius}, {"eps", eps}, {"B_N_m2", B},
            {"kappa_b_N_m2", q->kappa_b}, {"bending_factor", bfactor}, {"eta_Pa_s", eta},
            {"M0_m_per_N_s", M0}, {"zeta", p.zeta}, {"alpha", p.alpha}, {"points", (double)p.n},
            {"dt_s", p.dt}, {"dt_max_s", cp_rft_dt_max(&p)}, {"elastic_time_s", t_el},
            {"anchor_x_m", p.anchor[0]}, {"anchor_y_m", p.anchor[1]}, {"anchor_z_m", p.anchor[2]}};
        for (size_t i = 0; st == CP_OK && i < sizeof a / sizeof a[0]; i++)
            st = cp_output_attr_f64(R->out, "rft", a[i].k, a[i].v, &m);
        if (st == CP_OK) st = cp_output_attr_str(R->out, "rft", "flow_file", flow, &m);
        if (st == CP_OK)
            st = cp_output_attr_str(R->out, "rft", "flow_mode", td ? "time-dependent" : "frozen", &m);
        if (st == CP_OK) st = cp_output_attr_str(R->out, "rft", "post", q->name, &m);
        if (st == CP_OK)
            st = cp_output_attr_str(R->out, "rft", "bending_mapping", map_kappa ? "map-kappa" :
                                    factor_given ? "bending-factor" : "none (B = kappa_b)", &m);
        if (st == CP_OK)
            st = cp_output_attr_str(R->out, "rft", "about", td ?
                                    "resistive-force theory filament (kernels/rft.h, paper eqs "
                                    "9-13) clamped at the floor in the flow of all snapshots, "
                                    "linear in time between them (trilinear, no-slip walls)" :
                                    "resistive-force theory filament (kernels/rft.h, paper eqs "
                                    "9-13) clamped at the floor in the frozen flow of the snapshot "
                                    "(trilinear, no-slip walls)", &m);
    }
    if (st != CP_OK) {
        fprintf(stderr, "chemopost rft: I/O error: %s\n", m.text);
        cp_output_close(&R->out, NULL);
        return EXIT_IO;
    }
    printf("output: %s\n", R->h5path);

    /* integrate */
    double row[NCOL];
    for (long k = 0; k < rows; k++) {
        if (k > 0 && (st = rft_advance(R, td, nsub, &m)) != CP_OK) break;
        const double *x = cp_rft_positions(R->rf);
        memcpy(R->pos, x, (size_t)(3 * np) * sizeof *R->pos);
        double tip[3], u[3];
        cp_rft_tip(R->rf, tip);
        const double tk = (double)k * out_int;
        if (td) { /* the flow at the row's time */
            const double t1 = R->seq.times[R->seq.n - 1];
            if ((st = cp_flowseq_set_time(&R->seq, tk > t1 ? t1 : tk, &m)) != CP_OK) break;
        }
        p.flow(p.flow_ctx, tip, u);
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
        long rem = lround((duration - (double)(rows - 1) * out_int) / p.dt);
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
    double tip[3];
    cp_rft_tip(R->rf, tip);
    printf("done: %ld steps (t = %g s), tip (%.6g, %.6g, %.6g) m, length error %.2e\n",
           cp_rft_steps(R->rf), cp_rft_time(R->rf), tip[0], tip[1], tip[2],
           cp_rft_length(R->rf) / L - 1);
    /* the analysis of chemopost run, on the theory's tip height */
    sc->posts[ip].enzyme = -1; /* a coated post named by --post is analysed too */
    analyse(sc, R->out, R->h5path, ip);
    if (cp_output_close(&R->out, &m) != CP_OK) {
        fprintf(stderr, "chemopost rft: I/O error: %s\n", m.text);
        return EXIT_IO;
    }
    if (!o.no_plot) {
        if (!have_matplotlib()) {
            printf("note: %s with matplotlib, h5py and numpy not found: no figures (draw them "
                   "later with chemopost plot %s)\n", PYTHON, R->h5path);
        } else {
            char *args[1] = {R->h5path};
            int prc = run_plot(1, args);
            if (prc != 0) printf("note: the plot script exited with status %d\n", prc);
        }
    }
    return 0;
}

static int cmd_rft(int argc, char **argv)
{
    rft_res R;
    memset(&R, 0, sizeof R);
    int rc = rft_body(argc, argv, &R);
    rft_cleanup(&R);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "help") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0) {
        printf("chemopost %s (%s)\n", CP_VERSION_STRING, CP_REAL_NAME);
        return 0;
    }
    if (strcmp(cmd, "info") == 0) return cmd_info(argc - 2, argv + 2);
    if (strcmp(cmd, "run") == 0) return cmd_run(argc - 2, argv + 2);
    if (strcmp(cmd, "plot") == 0) return cmd_plot(argc - 2, argv + 2);
    if (strcmp(cmd, "rft") == 0) return cmd_rft(argc - 2, argv + 2);
    if (strcmp(cmd, "sweep") == 0) {
        /* the cases run this same program again */
        char self[4096];
        ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
        if (n > 0) self[n] = 0;
        else snprintf(self, sizeof self, "%s", argv[0]);
        return cp_sweep_main(argc - 2, argv + 2, self);
    }
    fprintf(stderr, "chemopost: unknown command '%s' (commands: help, info, run, rft, sweep, "
            "plot)\n", cmd);
    return EXIT_USAGE;
}
