/* sweep_internal.h — what the sweep's files share (not part of the driver's API;
 * that is sweep.h).
 *
 * A sweep file names a base scenario and what to vary; every case is the base
 * with a list of overrides, run as a child process `chemopost run BASE --set
 * ... --output DIR/cases/NAME` of this same program. Separate processes
 * because (1) cases in parallel need them anyway (the run loop, its signal
 * flag and OpenMP's thread pool are per process), (2) a case that crashes or
 * runs out of memory cannot take the sweep down, (3) each case's stdout and
 * stderr go to its own log with no interleaving, and (4) the run's own
 * SIGINT/SIGTERM checkpointing is reused unchanged.
 *
 * The files: sweep_file.c (reading the sweep file, building the cases),
 * sweep_summary.c (the output folder's markers, each case's results, the
 * summary table), sweep_run.c (the command, the lock, the loop that runs the
 * cases), sweep_mpi.c (the same loop over MPI ranks, CP_MPI builds only),
 * sweep_util.c (string and file helpers).
 */
#ifndef CP_SWEEP_INTERNAL_H
#define CP_SWEEP_INTERNAL_H

#include "sweep.h"

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "scenario.h"
#include "scenario_ini.h"

#ifndef CP_VERSION_STRING
#define CP_VERSION_STRING "unknown"
#endif

enum { EXIT_BAD_INPUT = 1, EXIT_USAGE = 2, EXIT_CASES = 3, EXIT_IO = 4 };

#define PYTHON "/usr/bin/python3"
/* how long a new sweep waits for the runs of a killed one to checkpoint and exit */
#define LOCK_WAIT_S 60.0
#define NELEM(a) ((int)(sizeof(a) / sizeof((a)[0])))

/* ---- helpers (sweep_util.c) ---------------------------------------------------- */
/* growing string */
typedef struct {
    char *s;
    size_t n, cap;
} sbuf;

/* list of strings */
typedef struct {
    char **v;
    int n, cap;
} strv;

char *sw_strdup(const char *s);
char *sw_printf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void sb_add(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
int sv_push(strv *l, char *s); /* takes s; -1 (and frees s) when out of memory */
void sv_free(strv *l);
char *sw_read_text(const char *path);  /* whole file, NUL-terminated, or NULL */
char *sw_trim(char *s);                /* strip blanks at both ends, in place */
int sw_mkdir_p(const char *path);
int sw_write_atomic(const char *path, const char *text); /* path.tmp, fsync, rename */
int sw_file_exists(const char *path);

/* ---- the sweep --------------------------------------------------------------- */
typedef struct {
    char *target; /* "post passive.kappa_b", "post *.kappa_b", "run.duration" */
    char *value;
    int line;
} sw_entry;

typedef struct {
    char *name, *title;
    sw_entry *e;
    int ne, line;
} sw_panel;

typedef struct {
    char *target;
    char **v;
    int nv, line;
} sw_vary;

typedef struct {
    char name[CP_NAME_MAX];
    double x, y;            /* anchor, m */
    char enzyme[CP_NAME_MAX]; /* "" = passive */
} sw_post;

/* the analysis of one passive post of a finished case */
typedef struct {
    int post; /* index into the case's posts */
    char label[32], rule[64];
    double f_mHz, df_mHz, peak_share, n_extrema, decay_ratio, amp_max, h_end, wall_gap_end;
    double tail[8]; /* the TAIL_KEYS attributes, in order */
} sw_result;


typedef enum { CASE_NEW = 0, CASE_PARTIAL, CASE_RUNNING, CASE_DONE, CASE_FAILED, CASE_STOPPED } sw_state;

typedef struct {
    char name[200];
    char panel[400];
    int ipanel, n1, n2; /* n1 = n2 = INT_MIN-ish if no sites: has_site */
    int has_site;
    strv ovr; /* the overrides of this case, in order */
    uint64_t hash;
    sw_post *posts;
    int nposts;
    double size[3];
    long steps;
    double cells;
    /* state */
    sw_state state;
    int attempts, restarted;
    pid_t pid; /* a local run's process (rank 0) */
    int rank;  /* where it runs: 0 this process's child, q >= 1 MPI rank q's */
    double t_start, wall_s;
    char reason[640];
    sw_result *res;
    int nres;
} sw_case;

struct cp_sweep {
    char *path, *text, *base, *base_text, *post, *title, *output;
    cp_ini *ini, *base_ini;
    int has_sites, nsites, (*sites)[2];
    int site_line;
    int divisions;
    double spacing; /* m; 0 = Lx / divisions */
    char *origin;   /* NULL = centre */
    sw_entry *fixed;
    int nfixed;
    sw_panel *panels;
    int npanels;
    sw_vary *vary;
    int nvary;
    strv cli;
    sw_case *cases;
    int ncases;
    uint64_t hash;
};


/* ---- the output folder ------------------------------------------------------- */
typedef struct {
    cp_sweep *s;
    char *dir, *cases_dir, *exe;
    int jobs, threads, no_plot, dry_run, allow_changed, retry_failed;
    int rank, nranks; /* this MPI rank, and how many (1 without MPI) */
    int *rank_busy;   /* rank 0: rank_busy[q] = rank q runs a case */
} sw_run;

/* ---- the output folder (sweep_summary.c) ------------------------------------------ */
/* DIR/cases/NAME + ext (malloc'ed) */
char *case_path(const sw_run *r, const sw_case *k, const char *ext);
/* first line "hash HEX" of a marker file, or 0; its "reason" line */
uint64_t marker_hash(const char *path);
void marker_reason(const char *path, char *buf, size_t n);
/* k's /analysis results from its run file; 0, or -1 with why */
int read_results(const sw_run *r, sw_case *k, char *why, size_t nwhy);
/* rewrite DIR/summary.csv and DIR/summary.h5 from the cases' states */
int write_summary(const sw_run *r);

/* ---- running (sweep_run.c) ---------------------------------------------------------- */
/* start k as a child `chemopost run ... --output DIR/cases/NAME` (--restart from its
 * checkpoint if restart), its output appended to DIR/cases/NAME.log; its pid or -1 */
pid_t start_case(sw_run *r, sw_case *k, int restart);
/* ranks >= 1: take ranks.lock shared (see lock_dir); the fd, or < 0 */
int sw_lock_rank(const sw_run *r);
/* the stop flag the signal handlers set (SIGINT, SIGTERM, SIGHUP), 0 if none */
int sw_stop_signal(void);
void sw_catch_signals(void);
void sw_set_stop(int sig); /* as if sig had arrived (a rank was signalled) */

/* ---- over MPI ranks (sweep_mpi.c; without CP_MPI: one rank, these do nothing) ----------
 * Rank 0 runs the sweep as without MPI, with one more slot per other rank; a rank q >= 1
 * runs the cases rank 0 sends it, one at a time, as children of its own, and reports each
 * one's wait status. */
/* initialise MPI if this process was started by mpirun (else one rank): r->rank, r->nranks */
int sw_mpi_init(sw_run *r);
/* how many ranks share this node (for the default thread count) */
int sw_mpi_local_ranks(void);
/* every rank, after reading the sweep: the worst rc of all ranks, or EXIT_BAD_INPUT if
 * they read different sweeps (hash) */
int sw_mpi_agree(int rc, uint64_t hash);
/* rank 0: prepare()'s exit status, for the other ranks to go on (0) or to stop */
void sw_mpi_ready(int rc);
/* rank 0: run case idx on rank q; pass signal sig to the case running on rank q */
void sw_mpi_start(int q, int idx, int restart);
void sw_mpi_signal(int q, int sig);
/* rank 0: 1 if a rank's case ended: *q, *idx, its wait *status; 0 if none yet */
int sw_mpi_poll(int *q, int *idx, int *status);
/* rank 0: no more cases; the ranks may stop */
void sw_mpi_quit_all(int nranks);
/* ranks >= 1: the whole life of a worker rank; its exit status */
int sw_mpi_worker(sw_run *r);
/* every rank, last: wait for the others without spinning, then MPI_Finalize */
void sw_mpi_finalize(const sw_run *r);

#endif /* CP_SWEEP_INTERNAL_H */
