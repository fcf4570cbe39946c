/* cmd_common.c — what the commands of chemopost share: the options of info,
 * run and rft, loading the scenario, the scenario text as run, the plot
 * script, and the end-of-run analysis (run and rft). See commands.h.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "analysis.h"
#include "commands.h"

/* ---- command line ---------------------------------------------------------- */
static int parse_opts_into(int argc, char **argv, int allow_run, cli_opts *o)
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

int cli_parse_opts(int argc, char **argv, int allow_run, cli_opts *o)
{
    memset(o, 0, sizeof *o);
    int rc = parse_opts_into(argc, argv, allow_run, o);
    if (rc) {
        free(o->sets);
        o->sets = NULL;
    }
    return rc;
}

/* ---- the scenario ---------------------------------------------------------- */
char *cli_read_text(const char *path)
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

char *cli_with_overrides(const char *text, const cli_opts *o, char **overrides)
{
    size_t tl = strlen(text) + 64;
    for (int i = 0; i < o->nsets; i++) tl += strlen(o->sets[i]) + 8;
    char *h = malloc(tl), *ov = malloc(tl);
    if (!h || !ov) {
        free(h);
        free(ov);
        errno = ENOMEM;
        return NULL;
    }
    strcpy(h, text);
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

int cli_load(const cli_opts *o, cp_scenario **sc, cp_derived_list *dl)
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

/* ---- the plot script ------------------------------------------------------- */
int cli_run_plot(int nargs, char **args)
{
    char **av = calloc((size_t)nargs + 3, sizeof *av);
    if (!av) return -1;
    av[0] = PYTHON;
    av[1] = PLOT_SCRIPT;
    for (int i = 0; i < nargs; i++) av[2 + i] = args[i];
    /* the child inherits unflushed buffers: flush so nothing is written twice */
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

int cli_have_matplotlib(void)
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

/* ---- the analysis at the end of run and rft -------------------------------- */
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

/* Print post q's class and store it with its metrics as attributes of grp
 * (/analysis/NAME; the keys are listed in driver/CLASSIFY.md). peak_amp is
 * the spectrum's peak amplitude, or NAN without a spectrum. */
static void store_class(const cp_scenario *sc, cp_output *out, const char *grp, const cp_post *q,
                        const cp_post_class *pc, double peak_amp)
{
    const cp_post_metrics *mm = &pc->m;
    double f = mm->has_peak ? mm->f_peak : NAN;
    printf("  post %s: %s (rule %s), f = %.4g mHz (resolution %.3g mHz), peak share %.3g"
           " (from %.0f s after the transient)\n    %s\n", q->name,
           cp_mode_name(pc->mode), pc->rule, f * 1e3, mm->resolution * 1e3,
           mm->peak_share, mm->t_onset, pc->reason);
    struct { const char *k; double v; } a[] = {
        {"f_mHz", f * 1e3}, {"resolution_mHz", mm->resolution * 1e3},
        {"peak_share", mm->peak_share},
        {"peak_amp_m", peak_amp},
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
    cp_output_attr_str(out, grp, "label", cp_mode_name(pc->mode), NULL);
    cp_output_attr_str(out, grp, "rule", pc->rule, NULL);
    cp_output_attr_str(out, grp, "reason", pc->reason, NULL);
    for (size_t i = 0; i < sizeof a / sizeof a[0]; i++)
        cp_output_attr_f64(out, grp, a[i].k, a[i].v, NULL);
}

/* The spectrum and class of post p from the time t (n rows) and its tip
 * columns, read back from out. */
static void analyse_post(const cp_scenario *sc, cp_output *out, const char *h5path, int p,
                         const double *t, long n)
{
    const cp_post *q = &sc->posts[p];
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
            store_class(sc, out, grp, q, &pc, s1 == CP_OK ? spec.peak_amp : NAN);
        }
        cp_spectrum_release(&spec);
    }
    for (int a = 0; a < 3; a++) free(xyz[a]);
}

/* Every post, coated or passive: the paper's Figs. 5-6 class the UR post by
 * kappa_b, and Fig. 1's CAT post should stay upright. */
void cli_analyse(const cp_scenario *sc, cp_output *out, const char *h5path, int only)
{
    long n = cp_output_rows(out);
    int any = 0;
    for (int p = 0; p < sc->n_posts; p++) any |= only < 0 || p == only;
    if (!any) return;
    double *t = read_column(out, "time", n);
    printf("analysis (transient %g s, %ld samples every %g s):\n", sc->transient, n,
           sc->output_interval);
    for (int p = 0; p < sc->n_posts; p++)
        if (only < 0 || p == only) analyse_post(sc, out, h5path, p, t, n);
    free(t);
    cp_output_flush(out, NULL);
}
