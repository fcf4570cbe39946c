/* test_output.c — write a small run file (two posts of 5 and 4 beads, a
 * float and a double field, a vector field, three time-series rows, two H5MD
 * frames, two snapshots) for check_layout.py to inspect with h5py; and the
 * refusals before a run starts: missing folder, read-only folder, bad input.
 * argv[1]: scratch folder; the run file is argv[1]/run.h5. */
#include "cp_test.h"
#include "output.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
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
    return cp_test_finish();
}
