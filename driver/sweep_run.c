/* sweep_run.c — `chemopost sweep`: the command line, the lock and identity of
 * the output folder, and the loop that starts each case as a child process
 * `chemopost run BASE --set ... --output DIR/cases/NAME`, collects it and
 * rewrites the summary (driver/README.md, "Sweeps"). */
#define _DEFAULT_SOURCE /* flock */
#include "sweep_internal.h"

#include "clock.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* ---- running the cases ---------------------------------------------------------- */
static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) { g_stop = sig; }

/* remove what a previous attempt of k left */
static void clear_case(const sw_run *r, const sw_case *k)
{
    static const char *const ext[] = {".h5", ".xmf", ".ckpt", ".done", ".failed", ".start"};
    for (int i = 0; i < NELEM(ext); i++) {
        char *p = case_path(r, k, ext[i]);
        unlink(p);
        free(p);
    }
    /* its snapshot files PREFIX.fields/NNNNNN.h5 (and .tmp), then the folder */
    char *d = case_path(r, k, ".fields");
    DIR *dir = opendir(d);
    if (dir) {
        for (struct dirent *e; (e = readdir(dir));) {
            size_t L = strlen(e->d_name);
            if (e->d_name[0] == '.' || !((L > 3 && strcmp(e->d_name + L - 3, ".h5") == 0) ||
                                         (L > 7 && strcmp(e->d_name + L - 7, ".h5.tmp") == 0)))
                continue;
            char *f = sw_printf("%s/%s", d, e->d_name);
            unlink(f);
            free(f);
        }
        closedir(dir);
        rmdir(d);
    }
    free(d);
}

static int mark(const sw_run *r, const sw_case *k, const char *ext, int code, const char *reason)
{
    char *p = case_path(r, k, ext);
    char *t = sw_printf("chemopost sweep case %s\nhash %016llx\nexit %d\nwall_s %.3f\nreason %s\n",
                      k->name, (unsigned long long)k->hash, code, k->wall_s, reason ? reason : "");
    int rc = p && t ? sw_write_atomic(p, t) : -1;
    free(p);
    free(t);
    return rc;
}

static pid_t start_case(sw_run *r, sw_case *k, int restart)
{
    strv av = {0};
    sv_push(&av, sw_strdup(r->exe));
    sv_push(&av, sw_strdup("run"));
    sv_push(&av, sw_strdup(r->s->base));
    for (int i = 0; i < k->ovr.n; i++) {
        sv_push(&av, sw_strdup("--set"));
        sv_push(&av, sw_strdup(k->ovr.v[i]));
    }
    sv_push(&av, sw_strdup("--output"));
    sv_push(&av, case_path(r, k, ""));
    sv_push(&av, sw_strdup("--threads"));
    sv_push(&av, sw_printf("%d", r->threads));
    sv_push(&av, sw_strdup("--no-plot"));
    if (restart) {
        sv_push(&av, sw_strdup("--restart"));
        sv_push(&av, case_path(r, k, ".ckpt"));
    }
    char **argvv = calloc((size_t)av.n + 1, sizeof *argvv);
    for (int i = 0; i < av.n; i++) argvv[i] = av.v[i];
    /* the log: a header with the command, then the run's output */
    char *logp = case_path(r, k, ".log");
    int fd = open(logp, O_WRONLY | O_CREAT | O_APPEND, 0666);
    free(logp);
    if (fd < 0) {
        free(argvv);
        sv_free(&av);
        return -1;
    }
    {
        time_t now = time(NULL);
        char ts[64];
        strftime(ts, sizeof ts, "%Y-%m-%d %H:%M:%S UTC", gmtime(&now));
        sbuf b = {0};
        sb_add(&b, "=== chemopost sweep: case %s, %s, %s\n===", k->name, ts,
               restart ? "continued from its checkpoint" : "fresh start");
        for (int i = 0; i < av.n; i++)
            sb_add(&b, strchr(av.v[i], ' ') ? " '%s'" : " %s", av.v[i]);
        sb_add(&b, "\n");
        if (write(fd, b.s, b.n) < 0) {}
        free(b.s);
    }
    fflush(stdout);
    fflush(stderr);
    const pid_t parent = getpid();
    pid_t pid = fork();
    if (pid == 0) {
        /* the run checkpoints and exits if the sweep dies (SIGKILL, crash) */
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() != parent) _exit(143);
        int nul = open("/dev/null", O_RDONLY);
        if (nul >= 0) dup2(nul, 0);
        dup2(fd, 1);
        dup2(fd, 2);
        char env[32];
        snprintf(env, sizeof env, "%d", r->threads);
        setenv("OMP_NUM_THREADS", env, 1);
        execv(r->exe, argvv);
        dprintf(2, "chemopost sweep: cannot run %s: %s\n", r->exe, strerror(errno));
        _exit(127);
    }
    close(fd);
    free(argvv);
    sv_free(&av);
    return pid;
}

static int count_state(const cp_sweep *s, sw_state st)
{
    int n = 0;
    for (int c = 0; c < s->ncases; c++) n += s->cases[c].state == st;
    return n;
}

static void result_text(const sw_case *k, char *buf, size_t n)
{
    sbuf b = {0};
    for (int i = 0; i < k->nres; i++) {
        const sw_result *x = &k->res[i];
        sb_add(&b, "%s%s %s", i ? "; " : "", k->posts[x->post].name, x->label);
        if (isfinite(x->f_mHz)) sb_add(&b, ", f = %.4g mHz", x->f_mHz);
    }
    snprintf(buf, n, "%s", b.s ? b.s : "no passive post");
    free(b.s);
}

/* initial state of each case from its files */
static void scan_cases(sw_run *r, int verbose)
{
    cp_sweep *s = r->s;
    for (int c = 0; c < s->ncases; c++) {
        sw_case *k = &s->cases[c];
        char *done = case_path(r, k, ".done"), *failed = case_path(r, k, ".failed"),
             *ck = case_path(r, k, ".ckpt"), *start = case_path(r, k, ".start");
        k->state = CASE_NEW;
        char why[512];
        if (sw_file_exists(done) && marker_hash(done) == k->hash) {
            if (read_results(r, k, why, sizeof why) == 0) {
                k->state = CASE_DONE;
            } else if (verbose) {
                printf("note: case %s was marked done but %s: running it again\n", k->name, why);
            }
        } else if (sw_file_exists(failed) && marker_hash(failed) == k->hash) {
            if (!r->retry_failed) { /* else: NEW, from the start */
                k->state = CASE_FAILED;
                marker_reason(failed, k->reason, sizeof k->reason);
            }
        } else if (sw_file_exists(ck) && marker_hash(start) == k->hash) {
            k->state = CASE_PARTIAL;
        }
        free(done);
        free(failed);
        free(ck);
        free(start);
    }
}

static void plot_summary(const sw_run *r)
{
    if (access(PYTHON, X_OK) != 0) {
        printf("note: %s not found: no state diagram (install python3-matplotlib python3-h5py; "
               "then chemopost plot --sweep %s/summary.csv)\n", PYTHON, r->dir);
        return;
    }
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        execl(PYTHON, PYTHON, "-c", "import matplotlib, h5py, numpy", (char *)NULL);
        _exit(127);
    }
    int status = 1;
    while (pid > 0 && waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (pid < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        printf("note: %s with matplotlib, h5py and numpy not found: no state diagram (draw it "
               "later with chemopost plot --sweep %s/summary.csv)\n", PYTHON, r->dir);
        return;
    }
    const sw_case *k = &r->s->cases[0];
    char *csv = sw_printf("%s/summary.csv", r->dir), *ch = sw_printf("%.6g,%.6g", k->size[0] * 1e3,
                                                                   k->size[1] * 1e3);
    const char *slash = strrchr(r->s->path, '/');
    char *title = r->s->title ? sw_strdup(r->s->title) : sw_printf("chemopost sweep %s",
                                                                slash ? slash + 1 : r->s->path);
    fflush(stdout);
    pid = fork();
    if (pid == 0) {
        execl(r->exe, r->exe, "plot", "--sweep", csv, "--out", r->dir, "--chamber", ch,
              "--title", title, (char *)NULL);
        _exit(127);
    }
    while (pid > 0 && waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (pid < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        printf("note: the state-diagram plot failed (status %d); the summary is complete\n",
               WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    free(csv);
    free(ch);
    free(title);
}

static int lock_dir(const sw_run *r)
{
    char *p = sw_printf("%s/sweep.lock", r->dir);
    /* not close-on-exec: the runs hold the lock too, so that a new sweep
     * waits for the runs of a killed one to checkpoint and exit */
    int fd = open(p, O_RDWR | O_CREAT, 0666);
    free(p);
    if (fd < 0) return -1;
    double t0 = cp_wall();
    int said = 0;
    while (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno != EWOULDBLOCK && errno != EINTR) { close(fd); return -1; }
        if (cp_wall() - t0 > LOCK_WAIT_S) {
            close(fd);
            errno = EWOULDBLOCK;
            return -2;
        }
        if (!said) {
            printf("waiting: another chemopost sweep, or the runs of a stopped one, still use %s "
                   "(up to %.0f s)\n", r->dir, LOCK_WAIT_S);
            fflush(stdout);
            said = 1;
        }
        struct timespec ts = {0, 200000000};
        nanosleep(&ts, NULL);
        if (g_stop) { close(fd); return -3; }
    }
    return fd;
}

/* the sweep's identity file: refuse to mix cases of a changed sweep */
static int check_identity(const sw_run *r)
{
    char *idp = sw_printf("%s/sweep.hash", r->dir), *cp = sw_printf("%s/sweep.ini", r->dir);
    uint64_t old = marker_hash(idp);
    int rc = 0;
    if (sw_file_exists(idp) && old != r->s->hash) {
        if (!r->allow_changed) {
            fprintf(stderr, "chemopost sweep: %s holds the cases of a different sweep (hash %016llx; "
                    "now %016llx: the sweep file %s, its base %s or the --set options changed; the "
                    "old sweep file is %s).\n  Use another --output, or --allow-changed to keep the "
                    "cases whose own scenario and overrides are unchanged and rerun the others.\n",
                    r->dir, (unsigned long long)old, (unsigned long long)r->s->hash, r->s->path,
                    r->s->base, cp);
            rc = EXIT_BAD_INPUT;
        } else {
            printf("note: the sweep changed (hash %016llx -> %016llx): cases whose scenario and "
                   "overrides are unchanged are kept, the others run again (--allow-changed)\n",
                   (unsigned long long)old, (unsigned long long)r->s->hash);
        }
    }
    if (rc == 0) {
        char *t = sw_printf("chemopost sweep %s\nhash %016llx\nbase %s\n", r->s->path,
                          (unsigned long long)r->s->hash, r->s->base);
        if (sw_write_atomic(idp, t) != 0 || sw_write_atomic(cp, r->s->text) != 0) {
            fprintf(stderr, "chemopost sweep: cannot write %s: %s\n", idp, strerror(errno));
            rc = EXIT_IO;
        }
        free(t);
    }
    free(idp);
    free(cp);
    return rc;
}

static void print_plan(const sw_run *r)
{
    const cp_sweep *s = r->s;
    double cu = 0;
    for (int c = 0; c < s->ncases; c++) cu += s->cases[c].cells * (double)s->cases[c].steps;
    int ncomb = 1;
    for (int v = 0; v < s->nvary; v++) ncomb *= s->vary[v].nv;
    printf("sweep %s: %d case%s (%d panel%s x %d combination%s of [vary] x %d site%s), base %s\n",
           s->path, s->ncases, s->ncases == 1 ? "" : "s", s->npanels ? s->npanels : 1,
           s->npanels > 1 ? "s" : "", ncomb, ncomb > 1 ? "s" : "", s->has_sites ? s->nsites : 1,
           s->has_sites && s->nsites > 1 ? "s" : "", s->base);
    printf("  %.4g G cell updates in all; %d job%s at once, %d thread%s each; output %s\n",
           cu / 1e9, r->jobs, r->jobs == 1 ? "" : "s", r->threads, r->threads == 1 ? "" : "s",
           r->dir);
}

static int run_sweep(sw_run *r)
{
    cp_sweep *s = r->s;
    if (sw_mkdir_p(r->cases_dir) != 0) {
        fprintf(stderr, "chemopost sweep: output folder '%s': %s\n", r->cases_dir, strerror(errno));
        return EXIT_IO;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    int lock = lock_dir(r);
    if (lock < 0) {
        if (lock == -3) return g_stop == SIGINT ? 130 : 143;
        fprintf(stderr, "chemopost sweep: %s: %s\n", r->dir, lock == -2 ?
                "another chemopost sweep is using this folder (sweep.lock is held)" : strerror(errno));
        return EXIT_IO;
    }
    int rc = check_identity(r);
    if (rc) { close(lock); return rc; }
    scan_cases(r, 1);
    print_plan(r);
    int ndone = count_state(s, CASE_DONE), nfail = count_state(s, CASE_FAILED),
        npart = count_state(s, CASE_PARTIAL);
    if (ndone || nfail || npart)
        printf("  resuming: %d done, %d failed (kept%s), %d to continue from a checkpoint, %d new\n",
               ndone, nfail, nfail ? "; --retry-failed runs them again" : "", npart,
               s->ncases - ndone - nfail - npart);
    write_summary(r);
    const int total_todo = s->ncases - ndone - nfail;
    int finished_now = 0, next = 0, running = 0, forwarded = 0;
    double t0 = cp_wall(), busy = 0;
    while (1) {
        while (!g_stop && running < r->jobs && next < s->ncases) {
            sw_case *k = &s->cases[next++];
            if (k->state != CASE_NEW && k->state != CASE_PARTIAL) continue;
            int restart = k->state == CASE_PARTIAL;
            if (!restart) clear_case(r, k);
            k->wall_s = 0;
            mark(r, k, ".start", 0, "started");
            k->pid = start_case(r, k, restart);
            if (k->pid < 0) {
                fprintf(stderr, "chemopost sweep: cannot start case %s: %s\n", k->name, strerror(errno));
                k->state = CASE_STOPPED;
                continue;
            }
            k->restarted = restart;
            k->attempts++;
            k->state = CASE_RUNNING;
            k->t_start = cp_wall();
            running++;
            printf("[%*d/%d] %s: started%s (log %s/%s.log)\n", (int)log10(s->ncases) + 1, next,
                   s->ncases, k->name, restart ? ", continued from its checkpoint" : "",
                   r->cases_dir, k->name);
            fflush(stdout);
        }
        if (running == 0) break;
        if (g_stop && !forwarded) {
            for (int c = 0; c < s->ncases; c++)
                if (s->cases[c].state == CASE_RUNNING) /* a run checkpoints on INT / TERM only */
                    kill(s->cases[c].pid, g_stop == SIGINT ? SIGINT : SIGTERM);
            printf("chemopost sweep: %s: stopping %d running case%s (each writes its checkpoint)\n",
                   g_stop == SIGINT ? "SIGINT" : g_stop == SIGHUP ? "SIGHUP" : "SIGTERM", running,
                   running == 1 ? "" : "s");
            fflush(stdout);
            forwarded = 1;
        }
        int status;
        pid_t pid = waitpid(-1, &status, WNOHANG);
        if (pid == 0 || (pid < 0 && errno == EINTR)) {
            struct timespec ts = {0, 50000000};
            nanosleep(&ts, NULL);
            continue;
        }
        if (pid < 0) break;
        sw_case *k = NULL;
        for (int c = 0; c < s->ncases && !k; c++)
            if (s->cases[c].state == CASE_RUNNING && s->cases[c].pid == pid) k = &s->cases[c];
        if (!k) continue;
        running--;
        k->wall_s = cp_wall() - k->t_start;
        busy += k->wall_s;
        int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        char dur[32], why[512], res[700];
        cp_fmt_duration(k->wall_s, dur, sizeof dur);
        const char *what = NULL;
        if (code == 0) {
            if (read_results(r, k, why, sizeof why) == 0) {
                k->state = CASE_DONE;
                mark(r, k, ".done", 0, "finished");
                result_text(k, res, sizeof res);
                what = "done";
            } else {
                k->state = CASE_FAILED;
                snprintf(k->reason, sizeof k->reason, "exit 0 but %s", why);
                mark(r, k, ".failed", code, k->reason);
                what = "FAILED";
            }
        } else if (code == 130 || code == 143 || g_stop) {
            /* stopped (by us, whatever its exit status: e.g. a sanitizer's report turns 143
             * into 1): the next sweep continues it from its checkpoint, or afresh */
            k->state = CASE_STOPPED;
            what = "stopped";
            snprintf(res, sizeof res, "exit %d; the next chemopost sweep continues it", code);
        } else if (k->restarted && code != 3 && k->attempts < 2 && !g_stop) {
            /* the checkpoint or the run file could not be continued: start afresh */
            printf("%*s  %s: could not be continued (exit %d, see its log): starting afresh\n",
                   (int)log10(s->ncases) + 1, "", k->name, code);
            k->state = CASE_NEW;
            clear_case(r, k);
            next = (int)(k - s->cases) < next ? (int)(k - s->cases) : next;
            continue;
        } else if (WIFSIGNALED(status)) {
            k->state = CASE_STOPPED;
            what = "killed";
            snprintf(res, sizeof res, "by signal %d; the next chemopost sweep continues it",
                     WTERMSIG(status));
        } else {
            k->state = CASE_FAILED;
            snprintf(k->reason, sizeof k->reason, "run exit %d (%s; see cases/%s.log)", code,
                     code == 3 ? "the run became unstable" : code == 1 ? "bad scenario" :
                     code == 4 ? "I/O error" : "error", k->name);
            mark(r, k, ".failed", code, k->reason);
            what = "FAILED";
        }
        if (k->state == CASE_FAILED) snprintf(res, sizeof res, "%s", k->reason);
        finished_now += k->state == CASE_DONE || k->state == CASE_FAILED;
        int left = total_todo - finished_now;
        char eta[48] = "";
        if (finished_now && left > 0 && !g_stop) {
            char e[32];
            double per = (cp_wall() - t0) / finished_now;
            cp_fmt_duration(per * left, e, sizeof e);
            snprintf(eta, sizeof eta, ", ETA %s", e);
        }
        printf("[%*d/%d] %s: %s in %s: %s (%d running, %d left%s)\n", (int)log10(s->ncases) + 1,
               count_state(s, CASE_DONE) + count_state(s, CASE_FAILED), s->ncases, k->name, what,
               dur, res, running, left, eta);
        fflush(stdout);
        if (k->state == CASE_DONE || k->state == CASE_FAILED) write_summary(r);
    }
    write_summary(r);
    ndone = count_state(s, CASE_DONE);
    nfail = count_state(s, CASE_FAILED);
    int nstop = s->ncases - ndone - nfail;
    char el[32];
    cp_fmt_duration(cp_wall() - t0, el, sizeof el);
    const double span = cp_wall() - t0;
    printf("summary: %s/summary.csv and %s/summary.h5: %d done, %d failed, %d not finished "
           "(this session: %d case%s in %s wall, %.1f cases per hour, %.2f cases busy on "
           "average)\n", r->dir, r->dir, ndone, nfail, nstop, finished_now,
           finished_now == 1 ? "" : "s", el, span > 0 ? finished_now * 3600.0 / span : 0.0,
           span > 0 ? busy / span : 0.0);
    if (g_stop) {
        printf("stopped by %s: rerun the same command to continue (finished cases are kept, "
               "stopped ones continue from their checkpoints)\n",
               g_stop == SIGINT ? "SIGINT" : g_stop == SIGHUP ? "SIGHUP" : "SIGTERM");
        close(lock);
        return g_stop == SIGINT ? 130 : 143;
    }
    if (!r->no_plot && ndone) plot_summary(r);
    close(lock);
    if (nfail || nstop) return EXIT_CASES;
    return 0;
}

static void sweep_usage(FILE *f)
{
    fprintf(f,
            "usage: chemopost sweep SWEEP.ini [--jobs N] [--threads N] [--output DIR] [--dry-run]\n"
            "                       [--set SECTION.KEY=VALUE]... [--allow-changed] [--retry-failed]\n"
            "                       [--no-plot]\n");
}

int cp_sweep_main(int argc, char **argv, const char *exe)
{
    sw_run r;
    memset(&r, 0, sizeof r);
    const char *path = NULL, *outdir = NULL;
    strv sets = {0};
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int needs = !strcmp(a, "--jobs") || !strcmp(a, "--threads") || !strcmp(a, "--output") ||
                    !strcmp(a, "--set");
        if (needs && i + 1 >= argc) {
            fprintf(stderr, "chemopost sweep: option %s needs a value\n", a);
            sweep_usage(stderr);
            sv_free(&sets);
            return EXIT_USAGE;
        }
        if (!strcmp(a, "--jobs") || !strcmp(a, "--threads")) {
            char *end;
            long v = strtol(argv[++i], &end, 10);
            if (*end || v < 1 || v > 4096) {
                fprintf(stderr, "chemopost sweep: %s '%s' must be a whole number >= 1\n", a, argv[i]);
                sv_free(&sets);
                return EXIT_USAGE;
            }
            if (a[2] == 'j') r.jobs = (int)v;
            else r.threads = (int)v;
        } else if (!strcmp(a, "--output")) {
            outdir = argv[++i];
        } else if (!strcmp(a, "--set")) {
            sv_push(&sets, sw_strdup(argv[++i]));
        } else if (!strncmp(a, "--set=", 6)) {
            sv_push(&sets, sw_strdup(a + 6));
        } else if (!strcmp(a, "--dry-run")) {
            r.dry_run = 1;
        } else if (!strcmp(a, "--no-plot")) {
            r.no_plot = 1;
        } else if (!strcmp(a, "--allow-changed")) {
            r.allow_changed = 1;
        } else if (!strcmp(a, "--retry-failed")) {
            r.retry_failed = 1;
        } else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            sweep_usage(stdout);
            sv_free(&sets);
            return 0;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "chemopost sweep: unknown option '%s'\n", a);
            sweep_usage(stderr);
            sv_free(&sets);
            return EXIT_USAGE;
        } else if (!path) {
            path = a;
        } else {
            fprintf(stderr, "chemopost sweep: unexpected argument '%s': one sweep file only\n", a);
            sv_free(&sets);
            return EXIT_USAGE;
        }
    }
    if (!path) {
        fprintf(stderr, "chemopost sweep: no sweep file given\n");
        sweep_usage(stderr);
        sv_free(&sets);
        return EXIT_USAGE;
    }
    cp_msg m;
    cp_status st = cp_sweep_load(path, (const char *const *)sets.v, sets.n, &r.s, &m);
    sv_free(&sets);
    if (st != CP_OK) {
        fprintf(stderr, "chemopost sweep: %s\n", m.text);
        return st == CP_ERR_IO ? EXIT_BAD_INPUT : EXIT_BAD_INPUT;
    }
    /* jobs x threads: by default one single-thread case per core (measured) */
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    if (cores < 1) cores = 1;
    if (!r.threads) r.threads = r.jobs ? (int)(cores / r.jobs > 0 ? cores / r.jobs : 1)
                                       : CP_SWEEP_DEFAULT_THREADS;
    if (!r.jobs) r.jobs = (int)(cores / r.threads > 0 ? cores / r.threads : 1);
    if (outdir) {
        r.dir = sw_strdup(outdir);
    } else if (r.s->output) {
        r.dir = sw_strdup(r.s->output);
    } else {
        const char *b = strrchr(path, '/');
        b = b ? b + 1 : path;
        const char *dot = strrchr(b, '.');
        r.dir = sw_printf("out/%.*s", dot ? (int)(dot - b) : (int)strlen(b), b);
    }
    size_t dl = strlen(r.dir);
    while (dl > 1 && r.dir[dl - 1] == '/') r.dir[--dl] = 0;
    r.cases_dir = sw_printf("%s/cases", r.dir);
    r.exe = sw_strdup(exe);
    int rc;
    if (r.dry_run) {
        print_plan(&r);
        scan_cases(&r, 0);
        static const char *const names[] = {"new", "partial", "running", "done", "failed", "stopped"};
        for (int c = 0; c < r.s->ncases; c++) {
            const sw_case *k = &r.s->cases[c];
            printf("  %-28s %-10s %ld steps  panel '%s'\n", k->name, names[k->state], k->steps,
                   k->panel);
            for (int i = 0; i < k->ovr.n; i++) printf("      --set '%s'\n", k->ovr.v[i]);
        }
        rc = 0;
    } else {
        rc = run_sweep(&r);
    }
    cp_sweep_destroy(&r.s);
    free(r.dir);
    free(r.cases_dir);
    free(r.exe);
    return rc;
}
