/* bench_step.c — the whole coupled step (kernels/step.c) on the paper's
 * scenes, built from the shipped scenario files by the driver's own
 * conversion (driver/sim.h), so the numbers are those of `chemopost run`
 * without its output.
 *
 * Cases (unit: FLUP = one fluid cell advanced by one whole coupled step):
 *   step-fig1    driver/scenarios/default.ini: the paper's Fig. 1 scene, one
 *                CAT post and one passive post (10 beads), one species,
 *                40x40x10 cells with walls
 *   step-fig8a   driver/scenarios/fig8a.ini: 25 posts (125 beads), the
 *                paper's Fig. 8a array, same box
 * Each is paired with lbm-bgk-coupled (the LBM sweep alone as the step uses
 * it: force field read, rho/u written) on the same box and threads: the
 * harness alternates one repetition of each and prints the median ratio,
 * which is issue 4's "whole step against the LBM-only MLUPS". The report
 * line gives the share of each phase of the step (the step's own timers,
 * thread 0's clock; see kernels/step.h).
 *
 * The scene runs on from its state between repetitions (the flow of these
 * scenes stays slow for hours of physical time; a repetition is seconds of
 * it). Bytes per update: the LBM sweep's (19 populations read and written,
 * force field read, rho/u written) plus the FTCS's 48 B per species.
 */
#include "bench.h"
#include "scenario.h"
#include "sim.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef CP_SCENARIO_DIR
#define CP_SCENARIO_DIR "driver/scenarios"
#endif

typedef struct {
    cp_scenario *sc;
    cp_sim sim;
    double t_phase0[CP_NPHASES]; /* phase clocks at the last report */
    double t_run;                /* wall seconds in run() since then */
} step_state;

static void *setup_scene(const cp_bench_size *sz, char *err, const char *file)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", CP_SCENARIO_DIR, file);
    step_state *st = calloc(1, sizeof *st);
    if (!st) {
        snprintf(err, 256, "out of memory");
        return NULL;
    }
    cp_msg m;
    if (cp_scenario_load(path, NULL, 0, &st->sc, &m) != CP_OK) {
        snprintf(err, 256, "%.255s", m.text);
        free(st);
        return NULL;
    }
    if (cp_sim_create(&st->sim, st->sc, &m) != CP_OK) {
        snprintf(err, 256, "%.255s", m.text);
        cp_scenario_destroy(&st->sc);
        free(st);
        return NULL;
    }
    const cp_lbm *l = st->sim.lbm;
    if (sz->nx != l->nx || sz->ny != l->ny || sz->nz != l->nz || !sz->walls) {
        snprintf(err, 256,
                 "the scene %s is a %dx%dx%d box with walls; ask for --size %dx%dx%d "
                 "without --periodic",
                 file, l->nx, l->ny, l->nz, l->nx, l->ny, l->nz);
        cp_sim_destroy(&st->sim);
        cp_scenario_destroy(&st->sc);
        free(st);
        return NULL;
    }
    st->sim.cpl->timing = 1;
    return st;
}

static void *setup_fig1(const cp_bench_size *sz, char *err)
{
    return setup_scene(sz, err, "default.ini");
}

static void *setup_fig8a(const cp_bench_size *sz, char *err)
{
    return setup_scene(sz, err, "fig8a.ini");
}

static void run(void *p, long iters)
{
    step_state *st = p;
    double t0 = cp_bench_now();
    cp_coupled_run(st->sim.cpl, iters);
    st->t_run += cp_bench_now() - t0;
}

static double work(void *p)
{
    step_state *st = p;
    return (double)st->sim.lbm->ncells;
}

static double bytes(void *p)
{
    step_state *st = p;
    const cp_ard *a = st->sim.ard;
    return cp_lbm_bytes_per_update(st->sim.lbm, 1) + (a ? 48.0 * a->nspecies : 0);
}

/* Phase shares of the step since the last report (all of setup's warm-up
 * and timed repetitions the first time). */
static void report(void *p, char *buf, size_t n)
{
    step_state *st = p;
    static const char *name[CP_NPHASES] = {"IB+posts forces", "force field+buoyancy",
                                           "enzymes", "LBM", "FTCS", "bead update"};
    const cp_coupled *s = st->sim.cpl;
    size_t k = 0;
    double sum = 0;
    k += (size_t)snprintf(buf + k, n - k, "%ld beads, phases:", s->posts ? s->posts->nbeads : 0L);
    for (int i = 0; i < CP_NPHASES && k < n; i++) {
        double t = s->t_phase[i] - st->t_phase0[i];
        sum += t;
        k += (size_t)snprintf(buf + k, n - k, " %s %.1f %%", name[i],
                              st->t_run > 0 ? 100 * t / st->t_run : 0.0);
    }
    if (k < n)
        snprintf(buf + k, n - k, " (untimed %.1f %%)",
                 st->t_run > 0 ? 100 * (1 - sum / st->t_run) : 0.0);
    memcpy(st->t_phase0, s->t_phase, sizeof st->t_phase0);
    st->t_run = 0;
}

static void teardown(void *p)
{
    step_state *st = p;
    cp_sim_destroy(&st->sim);
    cp_scenario_destroy(&st->sc);
    free(st);
}

static cp_bench_case c_step_fig1 = {
    "step-fig1", "whole coupled step, paper Fig. 1 scene (default.ini: 2 posts, 1 species)",
    "FLUP", "40x40x10", setup_fig1, run, work, bytes, teardown, "lbm-bgk-coupled", report, NULL};
CP_BENCH_REGISTER(c_step_fig1)

static cp_bench_case c_step_fig8a = {
    "step-fig8a", "whole coupled step, paper Fig. 8a scene (fig8a.ini: 25 posts, 125 beads)",
    "FLUP", "40x40x10", setup_fig8a, run, work, bytes, teardown, "lbm-bgk-coupled", report, NULL};
CP_BENCH_REGISTER(c_step_fig8a)
