/* test_output.c — write a small run file (two posts of 5 and 4 beads, a
 * float and a double field, a vector field, three time-series rows, two H5MD
 * frames, two snapshots) for check_layout.py to inspect with h5py; and the
 * refusals before a run starts: missing folder, read-only folder, bad input;
 * and the snapshot files: one that cannot be written (file size limit) leaves
 * no file, a new run and a restart remove the snapshot files not theirs.
 * argv[1]: scratch folder; the run file is argv[1]/run.h5. */
#include "cp_test.h"
#include "output.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

static void make_dirs(const char *dir)
{
    char p[1024];
    snprintf(p, sizeof p, "%s", dir);
    for (char *c = p + 1; *c; c++)
        if (*c == '/') { *c = 0; mkdir(p, 0755); *c = '/'; }
    mkdir(p, 0755);
}

#define NX 6
#define NY 5
#define NZ 4
#define NC (NX * NY * NZ)

static int exists(const char *dir, const char *name)
{
    char p[1200];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return access(p, F_OK) == 0;
}

/* Snapshot files on a 32^3 lattice (one double field: 256 KiB per snapshot):
 * a file size limit of 128 KiB (RLIMIT_FSIZE, writes fail with EFBIG) makes
 * the snapshot file fail while the run file fits. */
static void snapshot_files(const char *dir)
{
    char path[1100], sd[1100];
    snprintf(path, sizeof path, "%s/big.h5", dir);
    snprintf(sd, sizeof sd, "%s/big.fields", dir);
    cp_msg m = {{0}};
    cp_output_info in = {0};
    in.scenario_text = "[run]\n";
    in.n[0] = in.n[1] = in.n[2] = 32;
    in.dx = 1e-4;
    cp_output_column cols[1] = {{"time", "s", NULL}};
    static double rho[32 * 32 * 32];
    cp_output_field f[1] = {{"rho", "kg/m^3", 1, CP_OUT_F64, {rho}}};
    cp_output *o = NULL;
    if (!cp_check_ok(cp_output_create(&o, path, &in, &m), &m, "big: create") ||
        !cp_check_ok(cp_output_define_timeseries(o, cols, 1, &m), &m, "big: columns"))
        return;
    cp_check(strcmp(cp_output_snapshot_dir(o), sd) == 0, "snapshot folder next to the run file: %s",
             cp_output_snapshot_dir(o));
    double t = 0;
    cp_check_ok(cp_output_append_row(o, &t, &m), &m, "big: a row");
    cp_check_ok(cp_output_snapshot(o, 0, 0.0, f, 1, NULL, &m), &m, "big: snapshot 0");
    cp_check(exists(sd, "000000.h5") && !exists(sd, "000000.h5.tmp"), "snapshot 0 is big.fields/000000.h5");

    struct rlimit old, lim;
    getrlimit(RLIMIT_FSIZE, &old);
    lim = old;
    lim.rlim_cur = 128 * 1024;
    signal(SIGXFSZ, SIG_IGN);
    if (setrlimit(RLIMIT_FSIZE, &lim) == 0) {
        cp_status st = cp_output_snapshot(o, 1, 1.0, f, 1, NULL, &m);
        setrlimit(RLIMIT_FSIZE, &old);
        cp_check_error(st, CP_ERR_IO, &m, "big.fields/000001.h5.tmp",
                       "a snapshot file that cannot be written: CP_ERR_IO naming it");
        cp_check(strstr(m.text, "big.h5") != NULL && strstr(m.text, "File too large") != NULL,
                 "  ... and the run file and the reason: %.200s", m.text);
        cp_check(!exists(sd, "000001.h5.tmp") && !exists(sd, "000001.h5") &&
                 cp_output_snapshots(o) == 1, "no partial snapshot file left, still 1 snapshot");
    } else {
        printf("SKIP file size limit: setrlimit failed\n");
    }
    cp_check_ok(cp_output_snapshot(o, 1, 1.0, f, 1, NULL, &m), &m, "big: snapshot 1 after the failure");
    cp_check_ok(cp_output_snapshot(o, 2, 2.0, f, 1, NULL, &m), &m, "big: snapshot 2");
    cp_check_ok(cp_output_append_row(o, &t, &m), &m, "big: a row");
    cp_check_ok(cp_output_close(&o, &m), &m, "big: close");
    cp_check(exists(sd, "000001.h5") && exists(sd, "000002.h5"), "3 snapshot files");

    /* a restart at a checkpoint of 2 rows and 2 snapshots: 000002.h5 is removed */
    cp_check_ok(cp_output_reopen(&o, path, &in, cols, 1, 2, 0, 2, &m), &m, "big: reopen at 2 snapshots");
    cp_check(o && cp_output_snapshots(o) == 2 && cp_output_lost_snapshots(o) == 0 &&
             exists(sd, "000001.h5") && !exists(sd, "000002.h5"),
             "reopen keeps the checkpoint's 2 snapshot files, removes the later one");
    cp_check_ok(cp_output_close(&o, &m), &m, "big: close");

    /* a restart whose snapshot file 000001 is gone: left out, counted */
    char p1[1200];
    snprintf(p1, sizeof p1, "%s/000001.h5", sd);
    unlink(p1);
    cp_check_ok(cp_output_reopen(&o, path, &in, cols, 1, 2, 0, 2, &m), &m, "big: reopen without 000001");
    cp_check(o && cp_output_snapshots(o) == 2 && cp_output_lost_snapshots(o) == 1,
             "a missing snapshot file of the checkpoint: left out and counted (%ld lost)",
             cp_output_lost_snapshots(o));
    cp_check_ok(cp_output_close(&o, &m), &m, "big: close");

    /* a new run of the same name: the old run's snapshot files go once its file replaced the old */
    if (cp_check_ok(cp_output_create(&o, path, &in, &m), &m, "big: create again") &&
        cp_check_ok(cp_output_define_timeseries(o, cols, 1, &m), &m, "big: columns")) {
        cp_check(exists(sd, "000000.h5"), "before its first flush the old snapshot files stay");
        cp_check_ok(cp_output_append_row(o, &t, &m), &m, "big: a row");
        cp_check(!exists(sd, "000000.h5"), "after it the old run's snapshot files are removed");
        cp_check_ok(cp_output_close(&o, &m), &m, "big: close");
    }

    /* PREFIX.fields taken by a file: refused with a clear message */
    char path2[1100], sd2[1100];
    snprintf(path2, sizeof path2, "%s/taken.h5", dir);
    snprintf(sd2, sizeof sd2, "%s/taken.fields", dir);
    FILE *fh = fopen(sd2, "w");
    if (fh) fclose(fh);
    if (cp_check_ok(cp_output_create(&o, path2, &in, &m), &m, "taken: create")) {
        cp_check_error(cp_output_snapshot(o, 0, 0.0, f, 1, NULL, &m), CP_ERR_IO, &m, "not a folder",
                       "PREFIX.fields that is a file: refused");
        cp_output_close(&o, NULL);
    }
    unlink(sd2);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : ".";
    make_dirs(dir);
    char path[1024];
    snprintf(path, sizeof path, "%s/run.h5", dir);
    cp_msg m = {{0}};

    /* refusals before the run */
    cp_check_error(cp_output_check_writable("/nonexistent-folder/out/run.h5", &m), CP_ERR_IO, &m,
                   "/nonexistent-folder/out", "missing folder refused, folder named");
    cp_check(strstr(m.text, "No such file") != NULL, "reason given: %s", m.text);
    cp_check_ok(cp_output_check_writable(path, &m), &m, "scratch folder is writable");
    {
        char ro[1100], cmd[1300], p2[1200];
        snprintf(ro, sizeof ro, "%s/readonly", dir);
        mkdir(ro, 0755);
        snprintf(cmd, sizeof cmd, "mount -t tmpfs -o ro,size=64k tmpfs '%s' 2>/dev/null", ro);
        int mounted = geteuid() == 0 && system(cmd) == 0;
        if (!mounted) chmod(ro, 0555);
        snprintf(p2, sizeof p2, "%s/run.h5", ro);
        if (mounted || access(ro, W_OK) != 0) {
            cp_output *o = NULL;
            cp_output_info in = {0};
            in.n[0] = in.n[1] = in.n[2] = 2;
            in.dx = 1e-4;
            cp_check_error(cp_output_create(&o, p2, &in, &m), CP_ERR_IO, &m, ro,
                           "read-only folder refused by cp_output_create, folder named");
            cp_check(o == NULL && (strstr(m.text, "Read-only") || strstr(m.text, "Permission")),
                     "reason given: %s", m.text);
        } else {
            printf("SKIP read-only folder: running as root and cannot mount\n");
        }
        if (mounted) {
            snprintf(cmd, sizeof cmd, "umount '%s'", ro);
            if (system(cmd) != 0) printf("  warning: could not unmount %s\n", ro);
        }
        rmdir(ro);
    }

    int beads[2] = {5, 4};
    const char *names[2] = {"passive", "CAT"};
    double radius[9];
    for (int i = 0; i < 9; i++) radius[i] = i < 5 ? 1.3e-4 : 1.1e-4;
    cp_derived params[2] = {{"tau", 1.0, "1", "BGK relaxation time"},
                            {"D_lattice.H2O2", 0.0234, "1", "D dt / dx^2"}};
    cp_output_info in = {0};
    in.scenario_text = "[domain]\nsize = 6 x 5 x 4 cells\ndx = 100 um\n";
    in.scenario_source = "test.ini";
    in.params = params;
    in.n_params = 2;
    in.threads = 2;
    in.n[0] = NX; in.n[1] = NY; in.n[2] = NZ;
    in.dx = 1e-4;
    in.n_posts = 2;
    in.beads = beads;
    in.post_names = names;
    in.bead_radius = radius;
    in.author = "test_output";

    cp_output *o = NULL;
    in.dx = -1;
    cp_check_error(cp_output_create(&o, path, &in, &m), CP_ERR_PARAM, &m, "dx",
                   "negative dx refused");
    in.dx = 1e-4;
    if (!cp_check_ok(cp_output_create(&o, path, &in, &m), &m, "create the run file"))
        return cp_test_finish();

    cp_output_column cols[5] = {{"time", "s", "simulated time"},
                                {"post.passive.tip_z", "m", "tip height"},
                                {"u_mean", "m/s", "mean |u|"},
                                {"C_mean.H2O2", "mM", "mean concentration"},
                                {"N_total.H2O2", "mol", "total solute"}};
    cp_output_column bad[2] = {{"a/b", "1", NULL}, {"x", "1", NULL}};
    cp_check_error(cp_output_define_timeseries(o, bad, 2, &m), CP_ERR_PARAM, &m, "a/b",
                   "column name with '/' refused");
    cp_check_ok(cp_output_define_timeseries(o, cols, 5, &m), &m, "declare 5 columns");
    cp_check_error(cp_output_define_timeseries(o, cols, 5, &m), CP_ERR_STATE, &m, "already",
                   "declaring twice refused");

    static float C[NC];
    static double ux[NC], uy[NC], uz[NC], rho[NC];
    double pos[9][3];
    for (int snap = 0; snap < 2; snap++) {
        for (int r = 0; r < 3; r++) {
            int k = 3 * snap + r;
            double t = 10.0 * k;
            for (int b = 0; b < 9; b++) {
                pos[b][0] = (b < 5 ? 2e-4 : 4e-4) + 1e-6 * k;
                pos[b][1] = 2.5e-4;
                pos[b][2] = 1e-4 + 1.75e-4 * (b < 5 ? b : b - 5);
            }
            cp_check_ok(cp_output_write_beads(o, 100L * k, t, &pos[0][0], &m), &m, "H5MD frame");
            double row[5] = {t, pos[4][2], 1e-6 * k, 50.0 - k, 1e-3 * k};
            cp_check_ok(cp_output_append_row(o, row, &m), &m, "append a row");
        }
        for (int c = 0; c < NC; c++) {
            int x = c % NX, y = (c / NX) % NY, z = c / (NX * NY);
            ux[c] = x + 0.1 * snap;
            uy[c] = y;
            uz[c] = z;
            rho[c] = 1000.0 + c;
            C[c] = (float)(50 - x - 10 * y - 100 * z);
        }
        cp_output_field f[3] = {
            {"u", "m/s", 3, CP_OUT_F64, {ux, uy, uz}},
            {"rho", "kg/m^3", 1, CP_OUT_F64, {rho}},
            {"C.H2O2", "mM", 1, CP_OUT_F32, {C}},
        };
        cp_check_ok(cp_output_snapshot(o, 300L * snap, 30.0 * snap, f, 3, &pos[0][0], &m), &m,
                    "snapshot");
    }
    cp_check(cp_output_rows(o) == 6 && cp_output_frames(o) == 6 && cp_output_snapshots(o) == 2,
             "6 rows, 6 frames, 2 snapshots counted");
    char xmf[1100];
    snprintf(xmf, sizeof xmf, "%s/run.xmf", dir);
    cp_check(strcmp(cp_output_xdmf_path(o), xmf) == 0, "XDMF next to it: %s",
             cp_output_xdmf_path(o));
    cp_check_ok(cp_output_close(&o, &m), &m, "close");
    cp_check(o == NULL, "close nulls the pointer");
    snapshot_files(dir);
    return cp_test_finish();
}
