/* bench_lbm.c — LBM sweep cases: the stream-only ceiling and the collision
 * kernels as the coupled step uses them. One iteration = one sweep over all
 * fluid cells; iterations come in even/odd pairs. */
#include "bench.h"
#include "lbm.h"
#include "lbm_tau1.h"

#include <stdio.h>
#include <stdlib.h>

typedef struct {
    cp_lbm *l;
    int mode; /* 0 stream only, 1 collide, 2 collide + moments, 3 + force field */
    cp_tau1 *t; /* the tau = 1 moment kernel on l (NULL: the population sweep) */
} lbm_case;

static void *setup_mode(const cp_bench_size *sz, char *err, cp_collision col, int mode,
                        int moments)
{
    cp_lbm_params p;
    cp_lbm_params_default(&p);
    p.nx = sz->nx;
    p.ny = sz->ny;
    p.nz = sz->nz;
    for (int a = 0; a < 3; a++) p.periodic[a] = !sz->walls;
    p.collision = col;
    p.tau = 1.0;
    p.body_force[0] = 1e-6;
    cp_msg m;
    lbm_case *c = calloc(1, sizeof *c);
    if (cp_lbm_create(&c->l, &p, &m) != CP_OK) {
        snprintf(err, 256, "%.255s", m.text);
        free(c);
        return NULL;
    }
    c->mode = mode;
    if (mode == 3) {
        c->l->use_force_field = 1;
        for (size_t i = 0; i < c->l->ncells; i++) c->l->fz[i] = (cp_real)(1e-6 * (i % 7));
    }
    if (moments && cp_tau1_create(&c->t, c->l, &m) != CP_OK) {
        snprintf(err, 256, "%.255s", m.text);
        cp_lbm_destroy(&c->l);
        free(c);
        return NULL;
    }
    return c;
}

static void run(void *s, long iters)
{
    lbm_case *c = s;
    cp_lbm *l = c->l;
    const int mode = c->mode;
#pragma omp parallel
    {
        for (long it = 0; it < iters; it++) {
            int parity = (int)((l->step + it) & 1);
            if (c->t) cp_tau1_sweep(c->t, parity);
            else if (mode == 0) cp_lbm_sweep_stream_only(l, parity);
            else cp_lbm_sweep(l, parity, mode >= 2);
        }
    }
    l->step += iters;
}

static double work(void *s) { return (double)((lbm_case *)s)->l->ncells; }

static double bytes(void *s)
{
    lbm_case *c = s;
    if (c->t) return cp_tau1_bytes_per_update(c->t);
    return cp_lbm_bytes_per_update(c->l, c->mode >= 2);
}

static void teardown(void *s)
{
    lbm_case *c = s;
    cp_tau1_destroy(&c->t);
    cp_lbm_destroy(&c->l);
    free(c);
}

#define LBM_CASE_K(var, NAME, WHAT, COL, MODE, MOMENTS)                        \
    static void *setup_##var(const cp_bench_size *sz, char *err)               \
    {                                                                          \
        return setup_mode(sz, err, COL, MODE, MOMENTS);                        \
    }                                                                          \
    static cp_bench_case var = {NAME,  WHAT,  "FLUP", "40x40x10,256x128x128",  \
                                setup_##var, run, work, bytes, teardown, NULL, NULL, NULL}; \
    CP_BENCH_REGISTER(var)
#define LBM_CASE(var, NAME, WHAT, COL, MODE) LBM_CASE_K(var, NAME, WHAT, COL, MODE, 0)

LBM_CASE(c_stream, "lbm-stream-only", "AA even/odd access pattern, no collision",
         CP_COLLIDE_BGK, 0)
LBM_CASE(c_bgk, "lbm-bgk", "AA BGK tau=1, constant body force, no moments out",
         CP_COLLIDE_BGK, 1)
LBM_CASE(c_trt, "lbm-trt", "AA TRT Lambda=3/16, constant body force, no moments out",
         CP_COLLIDE_TRT, 1)
LBM_CASE(c_bgk_mom, "lbm-bgk-moments", "AA BGK, rho/u written every sweep",
         CP_COLLIDE_BGK, 2)
LBM_CASE(c_bgk_coupled, "lbm-bgk-coupled",
         "AA BGK, force field read + rho/u written (the coupled step's sweep)",
         CP_COLLIDE_BGK, 3)
/* The tau = 1 moment kernel (kernels/lbm_tau1.h): rho/u are always written
 * (the coupled step reads them), so its baselines are lbm-bgk-moments and
 * lbm-bgk-coupled. */
LBM_CASE_K(c_tau1, "lbm-tau1", "BGK tau=1 kept as moments, constant body force, rho/u written",
           CP_COLLIDE_BGK, 2, 1)
LBM_CASE_K(c_tau1_coupled, "lbm-tau1-coupled",
           "BGK tau=1 kept as moments, force field read + rho/u written (coupled step's sweep)",
           CP_COLLIDE_BGK, 3, 1)
