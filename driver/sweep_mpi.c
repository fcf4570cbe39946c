/* sweep_mpi.c — `mpirun -np N chemopost sweep SWEEP.ini`: the cases spread over ranks.
 *
 * Rank 0 is the sweep as without MPI (sweep_run.c: the lock, the markers, the summary,
 * the plot), with one slot more per other rank. A rank q >= 1 runs the case rank 0
 * sends it as a child process of its own, exactly the `chemopost run` the serial sweep
 * starts (same arguments, so the same case files), waits for it and sends back its wait
 * status; then it takes the next (dynamic: a rank gets a case when it is free). A case
 * that crashes is that case's failure; a rank that dies takes the job down (mpirun), and
 * the next sweep continues: every run checkpoints when its rank goes (PR_SET_PDEATHSIG)
 * and holds ranks.lock until it has (lock_dir in sweep_run.c).
 *
 * Messages (all from or to rank 0, a few ints each): START {case, restart}, SIGNAL {sig},
 * QUIT, and back DONE {case, wait status} and STOP {sig} (a rank was signalled: the
 * whole sweep stops, as the serial one does). Every wait polls (MPI_Iprobe / MPI_Test and
 * a sleep): an idle rank does not spin a core that a case could use.
 *
 * Built with CP_MPI only; without it the functions below are the one-rank stubs, and a
 * `chemopost sweep` that finds itself started by mpirun with several ranks says so.
 */
#include "sweep_internal.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* started by mpirun (Open MPI, PMIx or MPICH's PMI): the world size it says, else 0 */
static int launcher_size(void)
{
    static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"};
    for (int i = 0; i < NELEM(vars); i++) {
        const char *v = getenv(vars[i]);
        if (v && atoi(v) > 0) return atoi(v);
    }
    return 0;
}

#ifdef CP_MPI
#include <mpi.h>

static void nap_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

enum { TAG_START = 1, TAG_SIGNAL, TAG_QUIT, TAG_DONE, TAG_STOP };

static int g_mpi = 0;  /* MPI_Init was called */
static int g_rank = 0; /* this rank */

int sw_mpi_init(sw_run *r)
{
    r->rank = 0;
    r->nranks = 1;
    if (launcher_size() == 0) return 0; /* a plain `chemopost sweep`: no MPI at all */
    int provided;
    /* one thread calls MPI; the OpenMP threads are in the runs, other processes */
    if (MPI_Init_thread(NULL, NULL, MPI_THREAD_SINGLE, &provided) != MPI_SUCCESS) {
        fprintf(stderr, "chemopost sweep: MPI_Init failed\n");
        return EXIT_USAGE;
    }
    g_mpi = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &r->rank);
    g_rank = r->rank;
    MPI_Comm_size(MPI_COMM_WORLD, &r->nranks);
    return 0;
}

int sw_mpi_local_ranks(void)
{
    if (!g_mpi) return 1;
    MPI_Comm node;
    int n = 1;
    if (MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node) ==
        MPI_SUCCESS) {
        MPI_Comm_size(node, &n);
        MPI_Comm_free(&node);
    }
    return n;
}

/* wait for a request without spinning: an idle rank leaves its core to the runs */
static void wait_quietly(MPI_Request *req)
{
    for (int done = 0;;) {
        MPI_Test(req, &done, MPI_STATUS_IGNORE);
        if (done) return;
        nap_ms(20);
    }
}

int sw_mpi_agree(int rc, uint64_t hash)
{
    if (!g_mpi) return rc;
    /* every rank read the same sweep (same cases, same order): else stop them all */
    unsigned long long h[2] = {hash, ~hash}, all[2];
    int worst;
    MPI_Request q[2];
    MPI_Iallreduce(&rc, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD, &q[0]);
    wait_quietly(&q[0]);
    MPI_Iallreduce(h, all, 2, MPI_UNSIGNED_LONG_LONG, MPI_MIN, MPI_COMM_WORLD, &q[1]);
    wait_quietly(&q[1]);
    if (worst) return worst;
    if (all[0] != hash || ~all[1] != hash) {
        if (g_rank == 0)
            fprintf(stderr, "chemopost sweep: the ranks read different sweeps (the sweep file, "
                    "its base or --set differ between the nodes)\n");
        return EXIT_BAD_INPUT;
    }
    return 0;
}

void sw_mpi_ready(int rc)
{
    if (!g_mpi) return;
    MPI_Request q;
    MPI_Ibcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD, &q);
    wait_quietly(&q);
}

void sw_mpi_start(int q, int idx, int restart)
{
    int m[2] = {idx, restart};
    MPI_Send(m, 2, MPI_INT, q, TAG_START, MPI_COMM_WORLD);
}

void sw_mpi_signal(int q, int sig)
{
    MPI_Send(&sig, 1, MPI_INT, q, TAG_SIGNAL, MPI_COMM_WORLD);
}

int sw_mpi_poll(int *q, int *idx, int *status)
{
    int flag;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, TAG_STOP, MPI_COMM_WORLD, &flag, &st);
    if (flag) { /* a rank was signalled: stop the sweep as if this rank had been */
        int sig;
        MPI_Recv(&sig, 1, MPI_INT, st.MPI_SOURCE, TAG_STOP, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        sw_set_stop(sig);
    }
    MPI_Iprobe(MPI_ANY_SOURCE, TAG_DONE, MPI_COMM_WORLD, &flag, &st);
    if (!flag) return 0;
    int m[2];
    MPI_Recv(m, 2, MPI_INT, st.MPI_SOURCE, TAG_DONE, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    *q = st.MPI_SOURCE;
    *idx = m[0];
    *status = m[1];
    return 1;
}

void sw_mpi_quit_all(int nranks)
{
    int z = 0;
    for (int q = 1; q < nranks; q++) MPI_Send(&z, 1, MPI_INT, q, TAG_QUIT, MPI_COMM_WORLD);
}

/* a rank's case: its process, or 0 */
typedef struct {
    pid_t pid;
    int idx, stop_told, killed;
} sw_job;

/* the message rank 0 sent, if any: 1 to go on, 0 on QUIT */
static int worker_message(sw_run *r, sw_job *j)
{
    int flag;
    MPI_Status st;
    MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) return 1;
    int m[2] = {0, 0};
    MPI_Recv(m, 2, MPI_INT, 0, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (st.MPI_TAG == TAG_QUIT) return 0;
    if (st.MPI_TAG == TAG_SIGNAL) {
        if (j->pid > 0) kill(j->pid, m[0]);
        return 1;
    }
    /* TAG_START */
    sw_case *k = &r->s->cases[m[0]];
    j->idx = m[0];
    j->killed = 0;
    j->pid = sw_stop_signal() ? -1 : start_case(r, k, m[1]);
    if (j->pid < 0) { /* could not start (or stopping): report it as a run that exited */
        int status = (sw_stop_signal() ? 143 : 127) << 8;
        int d[2] = {j->idx, status};
        MPI_Send(d, 2, MPI_INT, 0, TAG_DONE, MPI_COMM_WORLD);
        j->pid = 0;
    }
    return 1;
}

int sw_mpi_worker(sw_run *r)
{
    sw_catch_signals(); /* a signalled rank stops its run and tells rank 0 */
    int rc;
    MPI_Request q;
    MPI_Ibcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD, &q); /* rank 0's sw_mpi_ready */
    wait_quietly(&q);
    if (rc) return rc;
    if (sw_lock_rank(r) < 0) /* kept open (and inherited by the runs) until this rank ends */
        fprintf(stderr, "chemopost sweep: rank %d: cannot share %s/ranks.lock (%s): a sweep "
                "started after a kill may not wait for this rank's runs\n", r->rank, r->dir,
                strerror(errno));
    sw_job j = {0};
    for (;;) {
        int sig = sw_stop_signal();
        if (sig && !j.stop_told) { /* tell rank 0, and stop this rank's run */
            MPI_Send(&sig, 1, MPI_INT, 0, TAG_STOP, MPI_COMM_WORLD);
            j.stop_told = 1;
        }
        if (sig && j.pid > 0 && !j.killed) {
            kill(j.pid, sig == SIGINT ? SIGINT : SIGTERM);
            j.killed = 1;
        }
        int status;
        if (j.pid > 0 && waitpid(j.pid, &status, WNOHANG) == j.pid) {
            int d[2] = {j.idx, status};
            MPI_Send(d, 2, MPI_INT, 0, TAG_DONE, MPI_COMM_WORLD);
            j.pid = 0;
        }
        if (!worker_message(r, &j)) break;
        nap_ms(50);
    }
    return 0;
}

void sw_mpi_finalize(const sw_run *r)
{
    if (!g_mpi) return;
    MPI_Request q;
    MPI_Ibarrier(MPI_COMM_WORLD, &q);
    wait_quietly(&q);
    MPI_Finalize();
    g_mpi = 0;
}

#else /* no CP_MPI: one rank */

int sw_mpi_init(sw_run *r)
{
    r->rank = 0;
    r->nranks = 1;
    const char *rk = getenv("OMPI_COMM_WORLD_RANK");
    if (launcher_size() > 1) {
        if (!rk || atoi(rk) == 0)
            fprintf(stderr, "chemopost sweep: started by mpirun with %d ranks, but this chemopost "
                    "was built without MPI (CP_MPI=OFF): the ranks would run %d separate sweeps "
                    "of one folder. Rebuild with MPI (libopenmpi-dev installed, cmake "
                    "-DCP_MPI=ON), or run it without mpirun (--jobs N).\n", launcher_size(),
                    launcher_size());
        return EXIT_USAGE;
    }
    return 0;
}
int sw_mpi_local_ranks(void) { return 1; }
int sw_mpi_agree(int rc, uint64_t hash) { return rc; }
void sw_mpi_ready(int rc) {}
void sw_mpi_start(int q, int idx, int restart) { abort(); /* no other rank */ }
void sw_mpi_signal(int q, int sig) {}
int sw_mpi_poll(int *q, int *idx, int *status) { return 0; }
void sw_mpi_quit_all(int nranks) {}
int sw_mpi_worker(sw_run *r) { return 0; }
void sw_mpi_finalize(const sw_run *r) {}

#endif
