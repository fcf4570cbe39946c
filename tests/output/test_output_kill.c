/* test_output_kill.c — crash consistency of the run file, measured.
 *
 * A forked child writes a run file: per output interval one H5MD frame and
 * one time-series row, every 4th row a field snapshot (its own file
 * PREFIX.fields/NNNNNN.h5, tmp + fsync + rename, and an external link
 * /fields/NNNNNN in the run file). The run file lives in memory and is
 * published whole (PREFIX.h5.tmp, fsync, rename: driver/README.md, crash
 * consistency); cp_output_append_row publishes when that costs at most 2 % of
 * the wall time, a snapshot always. After each append or snapshot the child
 * reports the published row count (cp_output_published_rows) and the snapshot
 * count through a pipe. The parent SIGKILLs it at a random moment of its
 * progress (kill_after: inside creation, or after 1..24 reports), then
 * opens the file with the C API (and, every few rounds, with h5py) and checks
 * that the file opens, holds at least the published rows with the right
 * values (all columns and the trajectory alike: an image is whole), and that
 * every reported snapshot reads back from its file, through its link and with
 * chemopost's reader cp_flowfield_read (all asserted).
 * History: with the file updated in place, a kill inside a flush tore its
 * metadata: links in ~1 of 400 kills (2026-12-13), the whole file ("truncated
 * file", "incorrect metadata checksum") in ~1 of 300 kills of restarted runs
 * (issue 19). CP_KILL_ROUNDS=N sets the rounds (default 40; no new round after
 * 90 s once 8 are done, 30 s for the latest format), CP_KILL_SEED the
 * seed of the kill delays (default 19).
 *
 * Asserted for the format the driver uses (HDF5 1.8 objects, "v18") and for
 * the "latest" format (superblock v3): its status flag, which made a file
 * updated in place unopenable after a kill without h5clear -s, is cleared in
 * a published image. argv[1]: scratch folder. */
#include "cp_test.h"
#include "flowfield.h"
#include "output.h"

#include <fcntl.h>
#include <hdf5.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define NCOL 10
#define N3 12

static void make_dirs(const char *dir)
{
    char p[1024];
    snprintf(p, sizeof p, "%s", dir);
    for (char *c = p + 1; *c; c++)
        if (*c == '/') { *c = 0; mkdir(p, 0755); *c = '/'; }
    mkdir(p, 0755);
}

static void writer(const char *path, int latest, int fd)
{
    int beads[2] = {5, 5};
    double radius[10] = {0};
    cp_output_info in = {0};
    in.scenario_text = "[run]\n";
    in.n[0] = in.n[1] = in.n[2] = N3;
    in.dx = 1e-4;
    in.n_posts = 2;
    in.beads = beads;
    in.bead_radius = radius;
    in.libver_latest = latest;
    cp_output *o;
    cp_msg m;
    if (cp_output_create(&o, path, &in, &m) != CP_OK) _exit(2);
    cp_output_column cols[NCOL];
    char names[NCOL][16];
    for (int i = 0; i < NCOL; i++) {
        snprintf(names[i], sizeof names[i], i ? "c%d" : "time", i);
        cols[i].name = names[i];
        cols[i].unit = "1";
        cols[i].description = NULL;
    }
    if (cp_output_define_timeseries(o, cols, NCOL, &m) != CP_OK) _exit(2);
    static double field[N3 * N3 * N3];
    double pos[10][3] = {{0}};
    for (long k = 0;; k++) {
        for (int b = 0; b < 10; b++) pos[b][0] = (double)k;
        if (cp_output_write_beads(o, k, (double)k, &pos[0][0], &m) != CP_OK) _exit(3);
        double row[NCOL];
        for (int i = 0; i < NCOL; i++) row[i] = (double)k + 1000.0 * i;
        if (cp_output_append_row(o, row, &m) != CP_OK) _exit(3);
        long done[2] = {cp_output_published_rows(o), cp_output_snapshots(o)};
        if (write(fd, done, sizeof done) != (ssize_t)sizeof done) _exit(4);
        if (k % 4 == 3) {
            for (int c = 0; c < N3 * N3 * N3; c++) field[c] = (double)k;
            cp_output_field f[2] = {{"rho", "kg/m^3", 1, CP_OUT_F64, {field}},
                                    {"u", "m/s", 3, CP_OUT_F64, {field, field, field}}};
            if (cp_output_snapshot(o, k, (double)k, f, 2, &pos[0][0], &m) != CP_OK) _exit(3);
            done[0] = cp_output_published_rows(o); /* a snapshot publishes every row */
            done[1] = cp_output_snapshots(o);
            if (write(fd, done, sizeof done) != (ssize_t)sizeof done) _exit(4);
        }
    }
}

/* 1 if group fields/NNNNNN/rho of loc (the run file: through the link; a
 * snapshot file: directly) holds snapshot i (written at row k = 4 i + 3) */
static int snapshot_ok(hid_t loc, long i)
{
    char nm[64];
    snprintf(nm, sizeof nm, "fields/%06ld/rho", i);
    hid_t d = H5Dopen2(loc, nm, H5P_DEFAULT);
    if (d < 0) return 0;
    static double buf[N3 * N3 * N3];
    int ok = H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0;
    for (int c = 0; ok && c < N3 * N3 * N3; c++) ok = buf[c] == (double)(4 * i + 3);
    H5Dclose(d);
    return ok;
}

/* 1 if the snapshot file PREFIX.fields/NNNNNN.h5 of run file path holds snapshot i */
static int snapshot_file_ok(const char *path, long i)
{
    char p[1100];
    snprintf(p, sizeof p, "%.*s.fields/%06ld.h5", (int)strlen(path) - 3, path, i);
    hid_t f = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) return 0;
    int ok = snapshot_ok(f, i);
    H5Fclose(f);
    return ok;
}

/* 1 if chemopost's reader (driver/flowfield.c, `chemopost rft --flow`) reads
 * snapshot i of run file path back: through the link, or from the snapshot
 * file when the link is lost */
static int snapshot_reader_ok(const char *path, long i)
{
    cp_flowfield ff;
    cp_msg m;
    if (cp_flowfield_read(path, i, &ff, &m) != CP_OK) {
        printf("  reader: %s\n", m.text);
        return 0;
    }
    int ok = ff.time == (double)(4 * i + 3) && ff.step == 4 * i + 3;
    for (long c = 0; ok && c < N3 * N3 * N3; c++)
        ok = ff.ux[c] == (double)(4 * i + 3) && ff.uz[c] == (double)(4 * i + 3);
    cp_flowfield_free(&ff);
    return ok;
}

/* rows (>= 0) readable and correct in the file, or -1 (cannot open) /
 * -2 (opened, but data missing or wrong). *file_lost / *link_lost /
 * *reader_lost: reported snapshots that do not read back from their files /
 * through the run file's links / with cp_flowfield_read. */
static long check_file(const char *path, int latest_fmt, long reported, long snaps, int *file_lost,
                       int *link_lost, int *reader_lost)
{
    *file_lost = *link_lost = *reader_lost = 0;
    for (long i = 0; i < snaps; i++) {
        if (!snapshot_file_ok(path, i)) {
            (*file_lost)++;
            printf("  lost: snapshot file %ld of %ld reported\n", i, snaps);
        }
        if (!latest_fmt && !snapshot_reader_ok(path, i)) { /* latest: the file does not open */
            (*reader_lost)++;
            printf("  lost: snapshot %ld of %ld reported, for cp_flowfield_read\n", i, snaps);
        }
    }
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) return -1;
    long result = -2;
    hid_t d = H5Dopen2(f, "timeseries/c9", H5P_DEFAULT);
    hid_t v = H5Dopen2(f, "particles/posts/position/value", H5P_DEFAULT);
    if (d >= 0 && v >= 0) {
        hid_t sp = H5Dget_space(d);
        hsize_t n = 0;
        H5Sget_simple_extent_dims(sp, &n, NULL);
        H5Sclose(sp);
        double *buf = malloc((n ? n : 1) * sizeof *buf);
        if (buf && (long)n >= reported &&
            H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0) {
            result = (long)n;
            for (hsize_t i = 0; i < n; i++)
                if (buf[i] != (double)i + 9000.0) result = -2;
        }
        free(buf);
        hsize_t vd[3] = {0};
        sp = H5Dget_space(v);
        H5Sget_simple_extent_dims(sp, vd, NULL);
        H5Sclose(sp);
        if ((long)vd[0] < reported) result = -2;
        /* The links through the run file's /fields, in a child process: HDF5 1.10 can crash
         * (segfault, not fail) traversing a /fields group torn by the kill (seen in
         * H5Lget_name_by_idx, 1 in ~6 runs of this test); a crash counts every link lost.
         * chemopost's readers do not touch /fields when the snapshot folder exists. */
        if (result >= 0 && snaps > 0) {
            fflush(stdout);
            pid_t pid = fork();
            if (pid == 0) {
                int lost = 0;
                for (long i = 0; i < snaps; i++)
                    if (!snapshot_ok(f, i)) {
                        lost++;
                        printf("  lost: link /fields/%06ld of %ld reported (rows %ld reported, "
                               "%ld in the file)\n", i, snaps, reported, (long)n);
                    }
                fflush(stdout);
                _exit(lost > 250 ? 250 : lost);
            }
            int wst = 0;
            if (pid < 0 || waitpid(pid, &wst, 0) != pid) {
                *link_lost += (int)snaps;
            } else if (WIFEXITED(wst)) {
                *link_lost += WEXITSTATUS(wst);
            } else {
                *link_lost += (int)snaps;
                printf("  lost: HDF5 crashed (signal %d) traversing the torn /fields links\n",
                       WIFSIGNALED(wst) ? WTERMSIG(wst) : -1);
            }
        }
    }
    if (d >= 0) H5Dclose(d);
    if (v >= 0) H5Dclose(v);
    H5Fclose(f);
    return result;
}

/* Wait for the moment of the kill, measured in the writer's progress, not in
 * wall time (a wall-clock delay on a loaded machine killed most writers before
 * their first row, and the test failed for want of kills): one round in 8
 * kills 0..20 ms after the fork (inside the creation of the file, with the
 * previous round's file still there), the others after 1..24 reports (rows
 * and snapshots plus 0..15 ms, somewhere inside the next append, publish or
 * snapshot. Keeps the last report in *reported, *snaps. */
static void kill_after(int fd, long *reported, long *snaps)
{
    const int target = rand() % 8 == 0 ? 0 : rand() % 24 + 1;
    long x[2];
    for (int k = 0; k < target && read(fd, x, sizeof x) == (ssize_t)sizeof x; k++) {
        *reported = x[0];
        *snaps = x[1];
    }
    struct timespec ts = {0, (long)(rand() % (target ? 16 : 21)) * 1000000L};
    nanosleep(&ts, NULL);
}

static double wall_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void run(const char *dir, int latest, int rounds, double budget_s, int assert_all)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/kill-%s.h5", dir, latest ? "latest" : "v18");
    int ok = 0, unopenable = 0, damaged = 0, py_ok = 0, py_tried = 0, early = 0;
    int lost_file = 0, lost_link = 0, lost_reader = 0, snaps_checked = 0;
    long max_snaps = 0;
    long min_extra = 1L << 30, max_rows = 0;
    /* at most `rounds` rounds, and no new one after budget_s once 8 are done: each
     * report of the writer costs fsyncs, which took ~0.1-0.4 s each on the shared
     * machine under load (a 40-round run then took 4.5 min and hit the 300 s
     * timeout); tests/run/stress_kills.py is the long measurement */
    const double t0 = wall_s();
    int done_rounds = 0;
    for (int r = 0; r < rounds && (r < 8 || wall_s() - t0 < budget_s); r++, done_rounds++) {
        int p[2];
        if (pipe(p) != 0) return;
        pid_t pid = fork();
        if (pid == 0) {
            close(p[0]);
            writer(path, latest, p[1]);
        }
        close(p[1]);
        long reported = 0, snaps = 0, x[2];
        kill_after(p[0], &reported, &snaps);
        kill(pid, SIGKILL);
        int st;
        waitpid(pid, &st, 0);
        while (read(p[0], x, sizeof x) == (ssize_t)sizeof x) {
            reported = x[0];
            snaps = x[1];
        }
        close(p[0]);
        if (snaps > max_snaps) max_snaps = snaps;
        int fl = 0, ll = 0, rl = 0;
        long rows = check_file(path, latest, reported, snaps, &fl, &ll, &rl);
        if (reported == 0) {
            early++; /* killed before its first flushed row: nothing promised */
            continue;
        }
        snaps_checked += (int)snaps;
        lost_file += fl > 0;
        lost_link += ll > 0;
        lost_reader += rl > 0;
        if (rows >= 0) {
            ok++;
            if (rows - reported < min_extra) min_extra = rows - reported;
            if (rows > max_rows) max_rows = rows;
        } else if (rows == -1) {
            unopenable++;
        } else {
            damaged++;
        }
        if (rows >= 0 && r % 10 == 0) {
            char cmd[1400];
            snprintf(cmd, sizeof cmd,
                     "/usr/bin/python3 -c \"import h5py,sys; f=h5py.File('%s','r'); "
                     "n=f['timeseries/time'].shape[0]; sys.exit(0 if n>=%ld and "
                     "list(f['timeseries/time'][:])==list(range(n)) else 1)\"",
                     path, reported);
            py_tried++;
            if (system(cmd) == 0) py_ok++;
        }
    }
    H5Eclear2(H5E_DEFAULT);
    printf("  %s format: %d rounds (%d killed before the first row): %d readable with every "
           "reported row (min %ld rows beyond the last report), %d cannot be opened, %d opened "
           "but short/wrong; %d reported snapshots checked: %d kills lost a snapshot file, %d "
           "one for chemopost's reader, %d a link in the run file; up to %ld rows and %ld "
           "snapshots; h5py read %d of %d\n",
           latest ? "latest" : "v18", done_rounds, early, ok, ok ? min_extra : 0L, unopenable,
           damaged, snaps_checked, lost_file, lost_reader, lost_link, max_rows, max_snaps, py_ok,
           py_tried);
    if (assert_all) {
        const char *fmt = latest ? "latest" : "v18";
        cp_check(ok == done_rounds - early && ok > done_rounds / 2,
                 "%s: after SIGKILL the file opens and holds every flushed row (%d/%d)", fmt, ok,
                 done_rounds - early);
        cp_check(lost_file == 0 && max_snaps > 0,
                 "%s: every reported snapshot reads back whole from its file (%d snapshots in %d "
                 "kills, %d kills lost one)", fmt, snaps_checked, done_rounds - early, lost_file);
        cp_check(lost_reader == 0,
                 "%s: every reported snapshot reads back with cp_flowfield_read (%d kills lost "
                 "one)", fmt, lost_reader);
        /* the links are metadata of the run file: whole in a published image */
        cp_check(lost_link == 0, "%s: every reported snapshot reads back through its link in the "
                 "run file (%d kills lost one)", fmt, lost_link);
        cp_check(py_ok == py_tried, "%s: h5py reads the killed file (%d/%d)", fmt, py_ok, py_tried);
    }
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : ".";
    make_dirs(dir);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    /* a fixed seed (CP_KILL_SEED varies it): the kill delays repeat; where they
     * land in the writer still varies with the machine's load */
    const char *seed = getenv("CP_KILL_SEED");
    srand(seed ? (unsigned)strtoul(seed, NULL, 10) : 19u);
    const char *env = getenv("CP_KILL_ROUNDS"); /* more rounds for a measurement */
    int rounds = env && atoi(env) > 0 ? atoi(env) : 40;
    run(dir, 0, rounds, 90.0, 1);
    run(dir, 1, 10, 30.0, 1);
    return cp_test_finish();
}
