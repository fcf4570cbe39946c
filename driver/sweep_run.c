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
int sw_stop_signal(void) { return g_stop; }
void sw_set_stop(int sig) { if (!g_stop) g_stop = sig; }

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

/* A run started by an MPI rank is not an MPI process of the sweep's job: without
 * mpirun's variables it stays a plain process (it does not try to join the job). */
static void unset_mpi_env(void)
{
    extern char **environ;
    for (int again = 1; again;) {
        again = 0;
        for (char **e = environ; *e; e++) {
            if (strncmp(*e, "OMPI_", 5) && strncmp(*e, "PMIX_", 5) && strncmp(*e, "PMI_", 4))
                continue;
            char name[256];
            size_t n = strcspn(*e, "=");
            if (n >= sizeof name) continue;
            memcpy(name, *e, n);
            name[n] = 0;
            unsetenv(name); /* environ changed: scan again */
            again = 1;
            break;
        }
    }
}

pid_t start_case(sw_run *r, sw_case *k, int restart)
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
        unset_mpi_env();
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

/* open DIR/NAME and flock it (how = LOCK_EX or LOCK_SH), waiting up to LOCK_WAIT_S:
 * the fd (not close-on-exec), -1 error (errno), -2 still held, -3 stopped by a signal */
static int flock_wait(const sw_run *r, const char *name, int how)
{
    char *p = sw_printf("%s/%s", r->dir, name);
    int fd = open(p, O_RDWR | O_CREAT, 0666);
    free(p);
    if (fd < 0) return -1;
    double t0 = cp_wall();
    int said = 0;
    while (flock(fd, how | LOCK_NB) != 0) {
        if (errno != EWOULDBLOCK && errno != EINTR) { close(fd); return -1; }
        if (cp_wall() - t0 > LOCK_WAIT_S) {
            close(fd);
            errno = EWOULDBLOCK;
            return -2;
        }
        if (!said && r->rank == 0) {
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

/* Two locks keep two sweeps, or a sweep and the runs of a killed one, out of one folder.
 * sweep.lock: held (exclusive) by the sweep (rank 0) and, inherited, by the runs it
 * starts, so that a new sweep waits for the runs of a killed one to checkpoint and exit.
 * ranks.lock: held (shared) by the other MPI ranks and their runs, for the same reason
 * (their runs are not children of rank 0); a new sweep waits until it can take it
 * exclusively, then lets it go for its own ranks. Both are flock(2) locks: on a cluster
 * the output folder must be on a file system that honours them across nodes (NFSv4,
 * Lustre with flock mounts, GPFS). */
static int lock_dir(const sw_run *r)
{
    int fd = flock_wait(r, "sweep.lock", LOCK_EX);
    if (fd < 0) return fd;
    int rk = flock_wait(r, "ranks.lock", LOCK_EX);
    if (rk < 0) {
        close(fd);
        return rk;
    }
    close(rk); /* free for this sweep's ranks */
    return fd;
}

/* an MPI rank other than 0: share ranks.lock (sweep_mpi.c) */
int sw_lock_rank(const sw_run *r)
{
    return flock_wait(r, "ranks.lock", LOCK_SH);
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
    const int jobs = r->nranks > 1 ? r->nranks : r->jobs;
    printf("  %.4g G cell updates in all; %d job%s at once%s, %d thread%s each; output %s\n",
           cu / 1e9, jobs, jobs == 1 ? "" : "s", r->nranks > 1 ? " (one per MPI rank)" : "",
           r->threads, r->threads == 1 ? "" : "s", r->dir);
}

/* ---- the loop ------------------------------------------------------------------------
 * Every case runs in a slot: one of the r->jobs local slots (a child process of this
 * sweep), or, under mpirun, one MPI rank (sweep_mpi.c: the rank forks the same child
 * there). Slot -1 is local; slot q >= 1 is rank q. A case's k->rank says where it runs. */
typedef struct {
    int running, local_running, next, finished_now, total_todo, forwarded;
    double t0, busy;
} sw_loop;

/* the slot for the next case: -1 local, q >= 1 a free rank, 0 none free */
static int free_slot(const sw_run *r, const sw_loop *L)
{
    if (L->local_running < r->jobs) return -1;
    for (int q = 1; q < r->nranks; q++)
        if (!r->rank_busy[q]) return q;
    return 0;
}

/* start the next case that needs running in slot q; 1 if one was started */
static int launch_next(sw_run *r, sw_loop *L, int q)
{
    cp_sweep *s = r->s;
    while (L->next < s->ncases) {
        sw_case *k = &s->cases[L->next++];
        if (k->state != CASE_NEW && k->state != CASE_PARTIAL) continue;
        int restart = k->state == CASE_PARTIAL;
        if (!restart) clear_case(r, k);
        k->wall_s = 0;
        mark(r, k, ".start", 0, "started");
        k->rank = q < 0 ? 0 : q;
        if (q < 0) {
            k->pid = start_case(r, k, restart);
            if (k->pid < 0) {
                fprintf(stderr, "chemopost sweep: cannot start case %s: %s\n", k->name, strerror(errno));
                k->state = CASE_STOPPED;
                continue;
            }
            L->local_running++;
        } else {
            sw_mpi_start(q, (int)(k - s->cases), restart);
            r->rank_busy[q] = 1;
        }
        k->restarted = restart;
        k->attempts++;
        k->state = CASE_RUNNING;
        k->t_start = cp_wall();
        L->running++;
        char where[32] = "";
        if (r->nranks > 1) snprintf(where, sizeof where, " on rank %d", k->rank);
        printf("[%*d/%d] %s: started%s%s (log %s/%s.log)\n", (int)log10(s->ncases) + 1, L->next,
               s->ncases, k->name, where, restart ? ", continued from its checkpoint" : "",
               r->cases_dir, k->name);
        fflush(stdout);
        return 1;
    }
    return 0;
}

/* pass SIGINT / SIGTERM on to every running case (a run checkpoints on INT / TERM only) */
static void forward_stop(sw_run *r, sw_loop *L)
{
    const int sig = g_stop == SIGINT ? SIGINT : SIGTERM;
    for (int c = 0; c < r->s->ncases; c++) {
        const sw_case *k = &r->s->cases[c];
        if (k->state != CASE_RUNNING) continue;
        if (k->rank == 0) kill(k->pid, sig);
        else sw_mpi_signal(k->rank, sig);
    }
    printf("chemopost sweep: %s: stopping %d running case%s (each writes its checkpoint)\n",
           g_stop == SIGINT ? "SIGINT" : g_stop == SIGHUP ? "SIGHUP" : "SIGTERM", L->running,
           L->running == 1 ? "" : "s");
    fflush(stdout);
    L->forwarded = 1;
}

/* a case that ended: *k, its wait status; NULL if nothing ended (yet) */
static sw_case *poll_finished(sw_run *r, sw_loop *L, int *status)
{
    cp_sweep *s = r->s;
    if (L->local_running > 0) {
        pid_t pid = waitpid(-1, status, WNOHANG);
        for (int c = 0; pid > 0 && c < s->ncases; c++) {
            sw_case *k = &s->cases[c];
            if (k->state == CASE_RUNNING && k->rank == 0 && k->pid == pid) {
                L->local_running--;
                return k;
            }
        }
    }
    int q, idx;
    if (r->nranks > 1 && sw_mpi_poll(&q, &idx, status)) {
        r->rank_busy[q] = 0;
        return &s->cases[idx];
    }
    return NULL;
}

/* judge a case that ended with wait status `status`: its state, marker and line; a
 * checkpoint that could not be continued makes it new again, and the loop's next
 * start goes back to it */
static void collect(sw_run *r, sw_loop *L, sw_case *k, int status)
{
    cp_sweep *s = r->s;
    L->running--;
    k->wall_s = cp_wall() - k->t_start;
    L->busy += k->wall_s;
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
        int idx = (int)(k - s->cases);
        if (idx < L->next) L->next = idx;
        return;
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
    L->finished_now += k->state == CASE_DONE || k->state == CASE_FAILED;
    int left = L->total_todo - L->finished_now;
    char eta[48] = "";
    if (L->finished_now && left > 0 && !g_stop) {
        char e[32];
        double per = (cp_wall() - L->t0) / L->finished_now;
        cp_fmt_duration(per * left, e, sizeof e);
        snprintf(eta, sizeof eta, ", ETA %s", e);
    }
    printf("[%*d/%d] %s: %s in %s: %s (%d running, %d left%s)\n", (int)log10(s->ncases) + 1,
           count_state(s, CASE_DONE) + count_state(s, CASE_FAILED), s->ncases, k->name, what,
           dur, res, L->running, left, eta);
    fflush(stdout);
    if (k->state == CASE_DONE || k->state == CASE_FAILED) write_summary(r);
}

/* the folder, the signals, the lock (*lock), the identity, the cases' states, the plan;
 * 0 or the exit status */
static int prepare(sw_run *r, int *lock)
{
    cp_sweep *s = r->s;
    if (sw_mkdir_p(r->cases_dir) != 0) {
        fprintf(stderr, "chemopost sweep: output folder '%s': %s\n", r->cases_dir, strerror(errno));
        return EXIT_IO;
    }
    *lock = lock_dir(r);
    if (*lock < 0) {
        if (*lock == -3) return g_stop == SIGINT ? 130 : 143;
        fprintf(stderr, "chemopost sweep: %s: %s\n", r->dir, *lock == -2 ?
                "another chemopost sweep is using this folder (sweep.lock is held)" : strerror(errno));
        return EXIT_IO;
    }
    int rc = check_identity(r);
    if (rc) return rc;
    scan_cases(r, 1);
    print_plan(r);
    int ndone = count_state(s, CASE_DONE), nfail = count_state(s, CASE_FAILED),
        npart = count_state(s, CASE_PARTIAL);
    if (ndone || nfail || npart)
        printf("  resuming: %d done, %d failed (kept%s), %d to continue from a checkpoint, %d new\n",
               ndone, nfail, nfail ? "; --retry-failed runs them again" : "", npart,
               s->ncases - ndone - nfail - npart);
    write_summary(r);
    return 0;
}

/* the closing summary line, the plot; the exit status */
static int finish(sw_run *r, const sw_loop *L)
{
    cp_sweep *s = r->s;
    write_summary(r);
    int ndone = count_state(s, CASE_DONE), nfail = count_state(s, CASE_FAILED);
    int nstop = s->ncases - ndone - nfail;
    char el[32];
    const double span = cp_wall() - L->t0;
    cp_fmt_duration(span, el, sizeof el);
    printf("summary: %s/summary.csv and %s/summary.h5: %d done, %d failed, %d not finished "
           "(this session: %d case%s in %s wall, %.1f cases per hour, %.2f cases busy on "
           "average)\n", r->dir, r->dir, ndone, nfail, nstop, L->finished_now,
           L->finished_now == 1 ? "" : "s", el, span > 0 ? L->finished_now * 3600.0 / span : 0.0,
           span > 0 ? L->busy / span : 0.0);
    if (g_stop) {
        printf("stopped by %s: rerun the same command to continue (finished cases are kept, "
               "stopped ones continue from their checkpoints)\n",
               g_stop == SIGINT ? "SIGINT" : g_stop == SIGHUP ? "SIGHUP" : "SIGTERM");
        return g_stop == SIGINT ? 130 : 143;
    }
    if (!r->no_plot && ndone) plot_summary(r);
    if (nfail || nstop) return EXIT_CASES;
    return 0;
}

void sw_catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

/* rank 0 (or the only process): run every case that needs running */
static int run_sweep(sw_run *r)
{
    sw_catch_signals();
    int lock = -1;
    int rc = prepare(r, &lock);
    sw_mpi_ready(rc); /* the other ranks wait for this */
    if (rc) {
        if (lock >= 0) close(lock);
        return rc;
    }
    cp_sweep *s = r->s;
    sw_loop L = {0};
    L.total_todo = s->ncases - count_state(s, CASE_DONE) - count_state(s, CASE_FAILED);
    L.t0 = cp_wall();
    while (1) {
        for (int q; !g_stop && (q = free_slot(r, &L)) != 0 && launch_next(r, &L, q);) {}
        if (L.running == 0) break;
        if (g_stop && !L.forwarded) forward_stop(r, &L);
        int status;
        sw_case *k = poll_finished(r, &L, &status);
        if (!k) {
            struct timespec ts = {0, 50000000};
            nanosleep(&ts, NULL);
            continue;
        }
        collect(r, &L, k, status);
    }
    sw_mpi_quit_all(r->nranks);
    rc = finish(r, &L);
    close(lock);
    return rc;
}

static void sweep_usage(FILE *f)
{
    fprintf(f,
            "usage: chemopost sweep SWEEP.ini [--jobs N] [--threads N] [--output DIR] [--dry-run]\n"
            "                       [--set SECTION.KEY=VALUE]... [--allow-changed] [--retry-failed]\n"
            "                       [--no-plot]\n"
            "       mpirun -np N chemopost sweep SWEEP.ini [--threads N] [...]   (MPI builds)\n");
}

/* the command line into r, *path, *outdir, *sets; -1 to go on, else the exit status */
static int parse_args(int argc, char **argv, sw_run *r, const char **path, const char **outdir,
                      strv *sets)
{
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int needs = !strcmp(a, "--jobs") || !strcmp(a, "--threads") || !strcmp(a, "--output") ||
                    !strcmp(a, "--set");
        if (needs && i + 1 >= argc) {
            fprintf(stderr, "chemopost sweep: option %s needs a value\n", a);
            sweep_usage(stderr);
            return EXIT_USAGE;
        }
        if (!strcmp(a, "--jobs") || !strcmp(a, "--threads")) {
            char *end;
            long v = strtol(argv[++i], &end, 10);
            if (*end || v < 1 || v > 4096) {
                fprintf(stderr, "chemopost sweep: %s '%s' must be a whole number >= 1\n", a, argv[i]);
                return EXIT_USAGE;
            }
            if (a[2] == 'j') r->jobs = (int)v;
            else r->threads = (int)v;
        } else if (!strcmp(a, "--output")) {
            *outdir = argv[++i];
        } else if (!strcmp(a, "--set")) {
            sv_push(sets, sw_strdup(argv[++i]));
        } else if (!strncmp(a, "--set=", 6)) {
            sv_push(sets, sw_strdup(a + 6));
        } else if (!strcmp(a, "--dry-run")) {
            r->dry_run = 1;
        } else if (!strcmp(a, "--no-plot")) {
            r->no_plot = 1;
        } else if (!strcmp(a, "--allow-changed")) {
            r->allow_changed = 1;
        } else if (!strcmp(a, "--retry-failed")) {
            r->retry_failed = 1;
        } else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            sweep_usage(stdout);
            return 0;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "chemopost sweep: unknown option '%s'\n", a);
            sweep_usage(stderr);
            return EXIT_USAGE;
        } else if (!*path) {
            *path = a;
        } else {
            fprintf(stderr, "chemopost sweep: unexpected argument '%s': one sweep file only\n", a);
            return EXIT_USAGE;
        }
    }
    if (!*path) {
        fprintf(stderr, "chemopost sweep: no sweep file given\n");
        sweep_usage(stderr);
        return EXIT_USAGE;
    }
    return -1;
}

/* jobs x threads, the output folder, the program; 0 or the exit status */
static int setup(sw_run *r, const char *path, const char *outdir, const char *exe)
{
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    if (cores < 1) cores = 1;
    if (r->nranks > 1) {
        /* one case per rank at a time; by default the node's cores shared by its ranks */
        if (r->jobs > 1) {
            fprintf(stderr, "chemopost sweep: --jobs %d: under mpirun each rank runs one case at "
                    "a time (start more ranks instead)\n", r->jobs);
            return EXIT_USAGE;
        }
        r->jobs = 1;
        int local = sw_mpi_local_ranks();
        if (!r->threads) r->threads = cores / local > 0 ? (int)(cores / local) : 1;
        r->rank_busy = calloc((size_t)r->nranks, sizeof *r->rank_busy);
    }
    /* jobs x threads: by default one single-thread case per core (measured) */
    if (!r->threads) r->threads = r->jobs ? (int)(cores / r->jobs > 0 ? cores / r->jobs : 1)
                                          : CP_SWEEP_DEFAULT_THREADS;
    if (!r->jobs) r->jobs = (int)(cores / r->threads > 0 ? cores / r->threads : 1);
    if (outdir) {
        r->dir = sw_strdup(outdir);
    } else if (r->s->output) {
        r->dir = sw_strdup(r->s->output);
    } else {
        const char *b = strrchr(path, '/');
        b = b ? b + 1 : path;
        const char *dot = strrchr(b, '.');
        r->dir = sw_printf("out/%.*s", dot ? (int)(dot - b) : (int)strlen(b), b);
    }
    size_t dl = strlen(r->dir);
    while (dl > 1 && r->dir[dl - 1] == '/') r->dir[--dl] = 0;
    r->cases_dir = sw_printf("%s/cases", r->dir);
    r->exe = sw_strdup(exe);
    return 0;
}

static void dry_run(sw_run *r)
{
    print_plan(r);
    scan_cases(r, 0);
    static const char *const names[] = {"new", "partial", "running", "done", "failed", "stopped"};
    for (int c = 0; c < r->s->ncases; c++) {
        const sw_case *k = &r->s->cases[c];
        printf("  %-28s %-10s %ld steps  panel '%s'\n", k->name, names[k->state], k->steps,
               k->panel);
        for (int i = 0; i < k->ovr.n; i++) printf("      --set '%s'\n", k->ovr.v[i]);
    }
}

/* the ranks other than 0 say nothing on stdout, and on stderr only what is theirs
 * alone: the messages every rank would print the same are rank 0's */
static int g_saved_stderr = -1;
static void quiet_rank(const sw_run *r, int on)
{
    if (r->rank == 0) return;
    if (on) {
        fflush(stderr);
        g_saved_stderr = dup(2);
        int nul = open("/dev/null", O_WRONLY);
        if (nul >= 0) {
            dup2(nul, 1);
            dup2(nul, 2);
            close(nul);
        }
    } else if (g_saved_stderr >= 0) {
        fflush(stderr);
        dup2(g_saved_stderr, 2);
        close(g_saved_stderr);
        g_saved_stderr = -1;
    }
}

int cp_sweep_main(int argc, char **argv, const char *exe)
{
    sw_run r;
    memset(&r, 0, sizeof r);
    int rc = sw_mpi_init(&r);
    if (rc) return rc;
    quiet_rank(&r, 1);
    const char *path = NULL, *outdir = NULL;
    strv sets = {0};
    rc = parse_args(argc, argv, &r, &path, &outdir, &sets);
    const int go = rc < 0; /* else --help (0) or a usage error, the same on every rank */
    if (go) {
        cp_msg m;
        rc = 0;
        if (cp_sweep_load(path, (const char *const *)sets.v, sets.n, &r.s, &m) != CP_OK) {
            fprintf(stderr, "chemopost sweep: %s\n", m.text);
            rc = EXIT_BAD_INPUT;
        }
        if (rc == 0) rc = setup(&r, path, outdir, exe);
        rc = sw_mpi_agree(rc, r.s ? r.s->hash : 0);
    }
    sv_free(&sets);
    quiet_rank(&r, 0);
    if (go && rc == 0) {
        if (!r.dry_run) rc = r.rank == 0 ? run_sweep(&r) : sw_mpi_worker(&r);
        else if (r.rank == 0) dry_run(&r);
    }
    sw_mpi_finalize(&r);
    cp_sweep_destroy(&r.s);
    free(r.dir);
    free(r.cases_dir);
    free(r.exe);
    free(r.rank_busy);
    return rc;
}
