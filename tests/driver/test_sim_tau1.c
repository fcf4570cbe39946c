/* [numerics] lbm_kernel = moments through the driver (driver/sim.c): the
 * tests/run/small.ini scene (12 x 12 x 8 walls, a CAT post and a passive
 * post, H2O2 with buoyancy) run with both fluid kernels, its checkpoint
 * restart, 1 vs 2 threads, and the tau policy. argv[1]: small.ini, argv[2]: a scratch file.
 *
 * Time series tolerance. At tau = 1 both kernels compute the same fluid
 * step up to round-off (tests/lbm/test_lbm_tau1.c: |delta| <= 64 N eps U
 * over N steps, measured ~1e-14 U in double). The rest of the coupled step
 * (IB spread/interpolation, posts, FTCS) is the same code on those moments;
 * it is dissipative (Stokes flow, overdamped posts, diffusion), so it does
 * not amplify a difference either. The same bound is asserted on every
 * series, relative to its own scale: bead displacement from the start,
 * mean |u|, and total H2O2 relative to its change. */
#include "sim.h"
#include "cp_test.h"

#include <float.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(CP_REAL_FLOAT)
#define EPS FLT_EPSILON
#else
#define EPS DBL_EPSILON
#endif

#define NSTEP 400
#define EVERY 20
#define NS (NSTEP / EVERY)

static char *text_tau1; /* small.ini with 'tau = 1' in place of its dt */

static cp_scenario *scene(const char *kernel, const char *extra)
{
    char ov[64];
    snprintf(ov, sizeof ov, "numerics.lbm_kernel=%s", kernel);
    const char *ovs[2] = {ov, extra};
    cp_scenario *sc;
    cp_msg m;
    if (cp_scenario_load_string(text_tau1, "small_tau1.ini", ovs, extra ? 2 : 1, &sc, &m) != CP_OK) {
        printf("%s\n", m.text);
        exit(2);
    }
    return sc;
}

static void make(cp_sim *sim, const cp_scenario *sc)
{
    cp_msg m;
    if (cp_sim_create(sim, sc, &m) != CP_OK) {
        printf("%s\n", m.text);
        exit(2);
    }
}

typedef struct {
    double tip[NS][2][3]; /* top bead of each post */
    double umean[NS];
    double mass[NS];
} series;

static void record(const cp_sim *sim, series *s, int k)
{
    const cp_posts *ps = sim->posts;
    for (int p = 0; p < 2; p++) {
        long b = 0;
        for (long i = 0; i < ps->nbeads; i++)
            if (ps->post_of[i] == p) b = i; /* the last bead of post p: its tip */
        s->tip[k][p][0] = ps->x[b];
        s->tip[k][p][1] = ps->y[b];
        s->tip[k][p][2] = ps->z[b];
    }
    const cp_lbm *l = sim->lbm;
    double u = 0, c = 0;
    for (size_t i = 0; i < l->ncells; i++) {
        u += sqrt((double)l->ux[i] * l->ux[i] + (double)l->uy[i] * l->uy[i] +
                  (double)l->uz[i] * l->uz[i]);
        c += sim->ard->c[0][i];
    }
    s->umean[k] = u / (double)l->ncells;
    s->mass[k] = c;
}

static void run_series(const char *kernel, series *s, double tip0[2][3])
{
    cp_scenario *sc = scene(kernel, NULL);
    cp_sim sim;
    make(&sim, sc);
    for (int p = 0; p < 2; p++) {
        long b = 0;
        for (long i = 0; i < sim.posts->nbeads; i++)
            if (sim.posts->post_of[i] == p) b = i;
        tip0[p][0] = sim.posts->x[b];
        tip0[p][1] = sim.posts->y[b];
        tip0[p][2] = sim.posts->z[b];
    }
    for (int k = 0; k < NS; k++) {
        cp_coupled_run(sim.cpl, EVERY);
        record(&sim, s, k);
    }
    cp_sim_destroy(&sim);
    cp_scenario_destroy(&sc);
}

static void compare_kernels(void)
{
    static series a, b;
    double t0a[2][3], t0b[2][3];
    run_series("populations", &a, t0a);
    run_series("moments", &b, t0b);
    double dtip = 0, stip = 0, du = 0, su = 0, dm = 0, sm = 0;
    for (int k = 0; k < NS; k++) {
        for (int p = 0; p < 2; p++)
            for (int d = 0; d < 3; d++) {
                dtip = fmax(dtip, fabs(a.tip[k][p][d] - b.tip[k][p][d]));
                stip = fmax(stip, fabs(a.tip[k][p][d] - t0a[p][d]));
            }
        du = fmax(du, fabs(a.umean[k] - b.umean[k]));
        su = fmax(su, fabs(a.umean[k]));
        dm = fmax(dm, fabs(a.mass[k] - b.mass[k]));
        sm = fmax(sm, fabs(a.mass[k] - a.mass[0]));
    }
    const double tol = 64.0 * NSTEP * EPS;
    cp_check(dtip <= tol * stip,
             "tips, %d steps: max |delta| / max displacement = %.3e (displacement %.3e cells; tol "
             "64 N eps = %.2e)", NSTEP, dtip / stip, stip, tol);
    cp_check(du <= tol * su, "mean |u|: max |delta| / max = %.3e (max %.3e; tol %.2e)", du / su, su,
             tol);
    cp_check(dm <= tol * sm, "total H2O2: max |delta| / max change = %.3e (change %.3e; tol %.2e)",
             dm / sm, sm, tol);
    /* the coupled step with moments, 2 threads: bitwise the 1-thread run */
    static series c;
    omp_set_num_threads(2);
    run_series("moments", &c, t0b);
    omp_set_num_threads(1);
    cp_check(memcmp(&b, &c, sizeof b) == 0,
             "moments, 1 vs 2 threads: tips, mean |u| and H2O2 series bitwise identical");
}

/* checkpoint after 100 steps, 100 more; a fresh sim restored from it must
 * reach the same state bitwise */
static void restart(const char *path)
{
    cp_scenario *sc = scene("moments", NULL);
    const char *hash = "small_tau1 moments";
    cp_sim a, b;
    cp_msg m;
    make(&a, sc);
    cp_coupled_run(a.cpl, 101); /* odd: the state sits in buffer 1 */
    cp_sim_counts cnt = {3, 2, 1};
    cp_check_ok(cp_sim_save(&a, path, hash, &cnt, &m), &m, "save a moment-kernel checkpoint");
    cp_coupled_run(a.cpl, 100);
    make(&b, sc);
    cp_sim_counts got;
    cp_check_ok(cp_sim_restore(&b, path, hash, &got, &m), &m, "restore it into a fresh sim");
    cp_coupled_run(b.cpl, 100);
    const size_t n = a.lbm->ncells * sizeof(cp_real);
    int same = a.lbm->step == b.lbm->step;
    for (int k = 0; k < 4; k++)
        same &= memcmp(a.tau1->state[a.lbm->step & 1][k], b.tau1->state[b.lbm->step & 1][k], n) == 0;
    same &= memcmp(a.lbm->ux, b.lbm->ux, n) == 0 && memcmp(a.lbm->rho, b.lbm->rho, n) == 0 &&
            memcmp(a.ard->c[0], b.ard->c[0], n) == 0 &&
            memcmp(a.posts->x, b.posts->x, a.posts->nbeads * sizeof(double)) == 0 &&
            memcmp(a.posts->z, b.posts->z, a.posts->nbeads * sizeof(double)) == 0;
    cp_check(same, "restart at step 101 + 100 steps: moments, velocity, H2O2, beads bitwise equal "
                   "to the uninterrupted run");
    cp_sim_destroy(&a);
    cp_sim_destroy(&b);
    /* a population checkpoint does not restore into a moment run */
    cp_scenario *sp = scene("populations", NULL);
    make(&a, sp);
    cp_sim_save(&a, path, hash, &cnt, &m);
    make(&b, sc);
    cp_check_error(cp_sim_restore(&b, path, hash, &got, &m), CP_ERR_PARAM, &m, "tau1.drho",
                   "a population checkpoint is refused by a moment run");
    cp_sim_destroy(&a);
    cp_sim_destroy(&b);
    cp_scenario_destroy(&sp);
    cp_scenario_destroy(&sc);
}

/* tau policy: small.ini's own dt = 1.67 ms gives tau = 1.001, run at 1
 * (nu -0.2 %); dt = 2 ms (tau = 1.1, nu -16.7 %) is refused naming the key
 * and the dt of tau = 1; TRT is refused */
static void policy(const char *ini)
{
    cp_scenario *sc;
    cp_msg m;
    const char *ov[2] = {"numerics.lbm_kernel=moments", "fluid.dt=2e-3 s"};
    if (cp_scenario_load(ini, ov, 1, &sc, &m) != CP_OK) { printf("%s\n", m.text); exit(2); }
    cp_sim s;
    cp_check_ok(cp_sim_create(&s, sc, &m), &m, "small.ini (tau = 1.001) runs with moments");
    cp_check(s.par.lp.tau == 1.0 && fabs(s.par.pp.eta - 1.0 / 6.0) < 1e-15,
             "... at tau = 1 exactly, the posts' eta = 1/6 with it (tau %.17g)", s.par.lp.tau);
    cp_sim_destroy(&s);
    cp_scenario_destroy(&sc);
    if (cp_scenario_load(ini, ov, 2, &sc, &m) != CP_OK) { printf("%s\n", m.text); exit(2); }
    cp_check_error(cp_sim_create(&s, sc, &m), CP_ERR_PARAM, &m, "lbm_kernel = moments needs tau = 1",
                   "dt = 2 ms (tau = 1.1) is refused");
    cp_check(strstr(m.text, "dt = 0.00166667 s") != NULL, "... naming the dt of tau = 1: %s", m.text);
    cp_scenario_destroy(&sc);
    sc = scene("moments", "fluid.collision=trt");
    cp_check_error(cp_sim_create(&s, sc, &m), CP_ERR_PARAM, &m, "collision = bgk",
                   "TRT (Lambda = 3/16) is refused");
    cp_scenario_destroy(&sc);
}

int main(int argc, char **argv)
{
    if (argc < 3) { printf("usage: test_sim_tau1 small.ini scratch-file\n"); return 2; }
    FILE *f = fopen(argv[1], "rb");
    if (!f) { printf("cannot open %s\n", argv[1]); return 2; }
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    char *dt = strstr(buf, "dt = 1.67e-3 s");
    if (!dt) { printf("%s: no 'dt = 1.67e-3 s' line\n", argv[1]); return 2; }
    text_tau1 = malloc(n + 16);
    snprintf(text_tau1, n + 16, "%.*stau = 1%s", (int)(dt - buf), buf, dt + strlen("dt = 1.67e-3 s"));
    omp_set_num_threads(1);
    policy(argv[1]);
    compare_kernels();
    restart(argv[2]);
    free(text_tau1);
    return cp_test_finish();
}
