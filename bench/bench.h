/* bench.h — how a benchmark case plugs into the one bench binary.
 *
 * A case file (bench/bench_<area>.c) defines cp_bench_case structs and
 * registers each with CP_BENCH_REGISTER(var); bench_main.c finds them, does
 * warm-up and timed repetitions, measures the in-run bandwidth baseline and
 * prints the table and one JSON line per result. No case prints anything.
 *
 * Timing model: run(state, iters) performs `iters` iterations of the case's
 * work with the current OpenMP thread count (set by the harness); one
 * iteration does work_per_iter() units of work ("updates": fluid-cell
 * updates for LBM-like kernels, cell-species updates for FTCS, beads for IB)
 * and moves bytes_per_work() bytes per unit by the case's performance model.
 */
#ifndef CP_BENCH_H
#define CP_BENCH_H

#include <stddef.h>

typedef struct {
    int nx, ny, nz;   /* box size in cells                                  */
    long nitems;      /* second size parameter: beads, species, ... (or 0) */
    int walls;        /* 1: walls on all faces, 0: periodic                */
} cp_bench_size;

typedef struct cp_bench_case {
    const char *name;      /* --kernel NAME                                  */
    const char *what;      /* one line: what is timed                        */
    const char *unit;      /* unit of work, e.g. "FLUP" (fluid-cell update) */
    const char *sizes;     /* default sizes, e.g. "40x40x10,256x128x128"     */
    /* Build the state for a size; NULL on failure (message in err[256]). */
    void *(*setup)(const cp_bench_size *sz, char *err);
    void (*run)(void *state, long iters);
    double (*work_per_iter)(void *state);
    double (*bytes_per_work)(void *state);
    void (*teardown)(void *state);
    /* Optional (NULL if unused). ratio_to: the name of another case that is
     * this one's baseline: the harness then also times that case on the same
     * size and threads, alternating one repetition of each, and prints the
     * median of the per-pair rate ratios (this / baseline): a ratio that the
     * machine's noise hits in both halves of a pair alike. report: one line
     * of the case's own findings after the timing (e.g. phase shares),
     * written into buf (n bytes). */
    const char *ratio_to;
    void (*report)(void *state, char *buf, size_t n);
    struct cp_bench_case *next; /* filled by the registry */
} cp_bench_case;

void cp_bench_register(cp_bench_case *c);

/* The harness's clock: monotonic wall seconds. */
double cp_bench_now(void);

#define CP_BENCH_REGISTER(var)                                                 \
    __attribute__((constructor)) static void cp_bench_reg_##var(void)          \
    {                                                                          \
        cp_bench_register(&var);                                               \
    }

#endif
