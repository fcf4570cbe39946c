/* bench_main.c — the benchmark harness: one binary, every registered case.
 *
 *   bench --list
 *   bench [--kernel A,B] [--size 40x40x10,256x128x128] [--threads 1,2]
 *         [--reps 7] [--items N] [--periodic] [--min-time 0.2] [--no-ftz]
 *
 * For each case x size x thread count: one warm-up repetition that also sizes
 * the iteration count so a repetition lasts about --min-time seconds, then
 * --reps timed repetitions (>= 5). Reported: median and min rate (the min is
 * the slowest repetition), effective GB/s by the case's own bytes per update,
 * and % of the bandwidth baseline measured in the same run, right before the
 * case, for the same number of cells and threads: an in-place update of 19
 * arrays ("stream19": each element read and written once per sweep, the
 * traffic of the AA pattern). A human-readable table goes to stdout, and one
 * JSON object per result on its own line beginning with '{'.
 */
#include "bench.h"
#include "cp_common.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifndef CP_BUILD_FLAGS
#define CP_BUILD_FLAGS "?"
#endif
#ifndef CP_COMPILER
#define CP_COMPILER "?"
#endif

static cp_bench_case *registry;

void cp_bench_register(cp_bench_case *c)
{
    /* keep registration order stable: append */
    c->next = NULL;
    cp_bench_case **p = &registry;
    while (*p) p = &(*p)->next;
    *p = c;
}

double cp_bench_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void machine_name(char *buf, size_t n)
{
    snprintf(buf, n, "unknown");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f) return;
    char line[512];
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "model name", 10) == 0) {
            char *p = strchr(line, ':');
            if (p) {
                p++;
                while (*p == ' ') p++;
                p[strcspn(p, "\n")] = 0;
                snprintf(buf, n, "%s, %d cores", p, omp_get_num_procs());
            }
            break;
        }
    }
    fclose(f);
}

/* ---- the in-run baseline: in-place update of 19 arrays -------------------- */

typedef struct {
    size_t n, stride;
    cp_real *buf;
} stream19;

static stream19 *stream19_create(size_t n)
{
    stream19 *s = calloc(1, sizeof *s);
    s->n = n;
    s->stride = ((n * sizeof(cp_real) + 4095) / 4096 * 4096 + 128) / sizeof(cp_real);
    s->buf = cp_alloc(19 * s->stride * sizeof(cp_real));
    if (!s->buf) {
        free(s);
        return NULL;
    }
#pragma omp parallel
    {
        int t = omp_get_thread_num(), nt = omp_get_num_threads();
        size_t c0 = s->n * t / nt, c1 = s->n * (t + 1) / nt;
        for (int i = 0; i < 19; i++)
            for (size_t c = c0; c < c1; c++) s->buf[i * s->stride + c] = (cp_real)(1e-3 * i);
    }
    return s;
}

static void stream19_run(stream19 *s, long iters)
{
#pragma omp parallel
    {
        int t = omp_get_thread_num(), nt = omp_get_num_threads();
        size_t c0 = s->n * t / nt, c1 = s->n * (t + 1) / nt;
        /* the factor alternates so values stay bounded and nothing is subnormal */
        for (long it = 0; it < iters; it++) {
            const cp_real a = (it & 1) ? (cp_real)1.0001 : (cp_real)(1 / 1.0001);
            for (int i = 0; i < 19; i++) {
                cp_real *restrict p = s->buf + i * s->stride;
#pragma omp simd
                for (size_t c = c0; c < c1; c++) p[c] = a * p[c];
            }
#pragma omp barrier
        }
    }
}

static void stream19_destroy(stream19 *s)
{
    cp_free(s->buf);
    free(s);
}

/* Time `reps` repetitions of fn(state, iters); iterations sized so that one
 * repetition takes about min_time. Returns seconds per iteration in t[]. */
typedef void (*run_fn)(void *, long);

static long size_iters(run_fn fn, void *st, double min_time)
{
    long iters = 2;
    for (;;) {
        double t0 = cp_bench_now();
        fn(st, iters);
        double dt = cp_bench_now() - t0;
        if (dt >= 0.5 * min_time || iters > (1L << 40)) {
            long want = (long)ceil(iters * min_time / fmax(dt, 1e-9));
            want += want & 1; /* even: an AA case returns to natural order */
            return want < 2 ? 2 : want;
        }
        iters *= 4;
    }
}

static void time_reps(run_fn fn, void *st, long iters, int reps, double *sec_per_iter)
{
    for (int r = 0; r < reps; r++) {
        double t0 = cp_bench_now();
        fn(st, iters);
        sec_per_iter[r] = (cp_bench_now() - t0) / iters;
    }
}

static void run_stream19(void *s, long iters) { stream19_run(s, iters); }

/* Median GB/s of the baseline for n cells with the current threads. */
static double baseline_gbs(size_t n, int reps, double min_time)
{
    stream19 *s = stream19_create(n);
    if (!s) return NAN;
    long iters = size_iters(run_stream19, s, min_time);
    double t[64];
    time_reps(run_stream19, s, iters, reps, t);
    qsort(t, reps, sizeof *t, cmp_double);
    double bytes = 2.0 * 19 * sizeof(cp_real) * (double)n;
    stream19_destroy(s);
    return bytes / t[reps / 2] / 1e9;
}

/* ---- a case against its baseline case, in pairs ------------------------------ */

static cp_bench_case *find_case(const char *name)
{
    for (cp_bench_case *c = registry; c; c = c->next)
        if (!strcmp(c->name, name)) return c;
    return NULL;
}

/* Alternate one repetition of case c (state st, iters per repetition) and
 * one of its baseline b on the same size and threads, reps times; print the
 * median of the per-pair rate ratios c / b. Both repetitions of a pair see
 * about the same machine, so the ratio is steadier than one of two medians
 * taken minutes apart. Returns 0, or 1 when the baseline cannot be set up. */
static int paired_ratio(cp_bench_case *c, void *st, long iters, cp_bench_case *b,
                        const cp_bench_size *sz, const char *tok, int nt, int reps,
                        double min_time)
{
    if (!b) {
        fprintf(stderr, "bench: %s: its baseline case '%s' does not exist\n", c->name,
                c->ratio_to);
        return 1;
    }
    char err[256] = "";
    void *bs = b->setup(sz, err);
    if (!bs) {
        fprintf(stderr, "bench: %s %s: setup failed: %s\n", b->name, tok, err);
        return 1;
    }
    long biters = size_iters(b->run, bs, min_time);
    double wc = c->work_per_iter(st), wb = b->work_per_iter(bs);
    double ratio[64], rc[64], rb[64];
    for (int r = 0; r < reps; r++) {
        double tc, tb;
        time_reps(c->run, st, iters, 1, &tc);
        time_reps(b->run, bs, biters, 1, &tb);
        rc[r] = wc / tc / 1e6;
        rb[r] = wb / tb / 1e6;
        ratio[r] = rc[r] / rb[r];
    }
    b->teardown(bs);
    qsort(ratio, reps, sizeof *ratio, cmp_double);
    qsort(rc, reps, sizeof *rc, cmp_double);
    qsort(rb, reps, sizeof *rb, cmp_double);
    const double med = ratio[reps / 2];
    printf("    %s / %s, %d pairs: %.1f / %.1f M/s (medians), median ratio %.3f "
           "(range %.3f-%.3f)\n",
           c->name, b->name, reps, rc[reps / 2], rb[reps / 2], med, ratio[0], ratio[reps - 1]);
    printf("{\"kernel\":\"%s\",\"baseline\":\"%s\",\"size\":\"%s\",\"threads\":%d,"
           "\"precision\":\"%s\",\"pairs\":%d,\"mlups_median\":%.3f,"
           "\"baseline_mlups_median\":%.3f,\"ratio_median\":%.4f,\"ratio_min\":%.4f,"
           "\"ratio_max\":%.4f}\n",
           c->name, b->name, tok, nt, CP_REAL_NAME, reps, rc[reps / 2], rb[reps / 2], med,
           ratio[0], ratio[reps - 1]);
    fflush(stdout);
    return 0;
}

/* ---- command line ----------------------------------------------------------- */

/* NXxNYxNZ[:ITEMS] (ITEMS: beads, species, ... for cases that use it) */
static int parse_size(const char *s, cp_bench_size *sz, long items)
{
    long n = -1;
    int k = sscanf(s, "%dx%dx%d:%ld", &sz->nx, &sz->ny, &sz->nz, &n);
    sz->nitems = k == 4 ? n : items;
    return k >= 3 && sz->nx > 0 && sz->ny > 0 && sz->nz > 0;
}

static int in_list(const char *list, const char *name)
{
    if (!list) return 1;
    size_t n = strlen(name);
    const char *p = list;
    while (*p) {
        const char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len == n && strncmp(p, name, n) == 0) return 1;
        /* a trailing '*' in the list matches a prefix */
        if (len > 0 && p[len - 1] == '*' && strncmp(p, name, len - 1) == 0) return 1;
        if (!e) break;
        p = e + 1;
    }
    return 0;
}

static void usage(void)
{
    printf("usage: bench [--list] [--kernel A,B,pre*] [--size NXxNYxNZ,...] [--threads 1,2]\n"
           "             [--reps R (>=5)] [--items N] [--periodic] [--min-time S] [--no-ftz]\n"
           "Times each registered case (see --list) and prints a table plus one JSON line\n"
           "per result. Rates are medians over R repetitions; %%roof is against an in-place\n"
           "19-array update measured in the same run for the same cells and threads.\n");
}

int main(int argc, char **argv)
{
    const char *kernels = NULL, *sizes = NULL, *threads = "1,2";
    int reps = 7, periodic = 0, ftz = 1, list = 0;
    long items = -1;
    double min_time = 0.2;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--list")) list = 1;
        else if (!strcmp(a, "--kernel") && v) kernels = argv[++i];
        else if (!strcmp(a, "--size") && v) sizes = argv[++i];
        else if (!strcmp(a, "--threads") && v) threads = argv[++i];
        else if (!strcmp(a, "--reps") && v) reps = atoi(argv[++i]);
        else if (!strcmp(a, "--items") && v) items = atol(argv[++i]);
        else if (!strcmp(a, "--min-time") && v) min_time = atof(argv[++i]);
        else if (!strcmp(a, "--periodic")) periodic = 1;
        else if (!strcmp(a, "--no-ftz")) ftz = 0;
        else if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(); return 0; }
        else {
            fprintf(stderr, "bench: unknown or incomplete option '%s' (see --help)\n", a);
            return 2;
        }
    }
    if (list) {
        for (cp_bench_case *c = registry; c; c = c->next)
            printf("%-24s %-6s %-30s %s\n", c->name, c->unit, c->sizes, c->what);
        return 0;
    }
    if (reps < 5 || reps > 64) {
        fprintf(stderr, "bench: --reps %d: use 5 to 64 repetitions\n", reps);
        return 2;
    }
    if (kernels) {
        int any = 0;
        for (cp_bench_case *c = registry; c; c = c->next) any |= in_list(kernels, c->name);
        if (!any) {
            fprintf(stderr, "bench: no case matches '%s' (see --list)\n", kernels);
            return 2;
        }
    }
    char machine[256];
    machine_name(machine, sizeof machine);
    printf("# chemopost bench: %s | %s | flags %s | precision %s | FTZ/DAZ %s\n", machine,
           CP_COMPILER, CP_BUILD_FLAGS, CP_REAL_NAME, ftz ? "on" : "off");
    printf("# %-22s %-13s %3s %5s %10s %10s %8s %8s %7s\n", "case", "size", "thr", "unit",
           "M/s med", "M/s min", "GB/s", "base GB/s", "%roof");

    for (cp_bench_case *c = registry; c; c = c->next) {
        if (!in_list(kernels, c->name)) continue;
        const char *szl = sizes ? sizes : c->sizes;
        char szbuf[512];
        snprintf(szbuf, sizeof szbuf, "%s", szl);
        /* strtok_r: a case's setup may use strtok itself (the scenario reader) */
        char *ssave = NULL;
        for (char *tok = strtok_r(szbuf, ",", &ssave); tok; tok = strtok_r(NULL, ",", &ssave)) {
            cp_bench_size sz = {0};
            if (!parse_size(tok, &sz, items)) {
                fprintf(stderr, "bench: bad size '%s' (want NXxNYxNZ[:ITEMS])\n", tok);
                return 2;
            }
            sz.walls = !periodic;
            char thbuf[128];
            snprintf(thbuf, sizeof thbuf, "%s", threads);
            char *save = NULL;
            for (char *tt = strtok_r(thbuf, ",", &save); tt; tt = strtok_r(NULL, ",", &save)) {
                int nt = atoi(tt);
                if (nt < 1) {
                    fprintf(stderr, "bench: bad thread count '%s'\n", tt);
                    return 2;
                }
                omp_set_num_threads(nt);
                if (ftz) cp_fp_flush_denormals_all();
                char err[256] = "";
                void *st = c->setup(&sz, err);
                if (!st) {
                    fprintf(stderr, "bench: %s %s: setup failed: %s\n", c->name, tok, err);
                    return 1;
                }
                double work = c->work_per_iter(st), bpw = c->bytes_per_work(st);
                long iters = size_iters(c->run, st, min_time);
                double t[64];
                time_reps(c->run, st, iters, reps, t);
                qsort(t, reps, sizeof *t, cmp_double);
                double med = work / t[reps / 2] / 1e6, mn = work / t[reps - 1] / 1e6,
                       mx = work / t[0] / 1e6;
                double gbs = med * 1e6 * bpw / 1e9;
                double cells = (double)sz.nx * sz.ny * sz.nz;
                double base = baseline_gbs((size_t)cells, reps, min_time);
                double pct = 100.0 * gbs / base;
                printf("  %-22s %-13s %3d %5s %10.1f %10.1f %8.1f %8.1f %7.1f\n", c->name, tok,
                       nt, c->unit, med, mn, gbs, base, pct);
                if (c->report) {
                    char rep[512] = "";
                    c->report(st, rep, sizeof rep);
                    printf("    %s: %s\n", c->name, rep);
                }
                printf("{\"kernel\":\"%s\",\"size\":\"%s\",\"items\":%ld,\"threads\":%d,"
                       "\"precision\":\"%s\",\"unit\":\"%s\",\"mlups_median\":%.3f,"
                       "\"mlups_min\":%.3f,\"mlups_max\":%.3f,\"reps\":%d,\"iters\":%ld,"
                       "\"bytes_per_update\":%.1f,\"gbs\":%.3f,\"baseline_gbs\":%.3f,"
                       "\"roofline_pct\":%.2f,\"ftz\":%d,\"machine\":\"%s\","
                       "\"compiler\":\"%s\",\"flags\":\"%s\"}\n",
                       c->name, tok, sz.nitems, nt, CP_REAL_NAME, c->unit, med, mn, mx, reps,
                       iters, bpw, gbs, base, pct, ftz, machine, CP_COMPILER, CP_BUILD_FLAGS);
                fflush(stdout);
                if (c->ratio_to) {
                    int rc = paired_ratio(c, st, iters, find_case(c->ratio_to), &sz, tok, nt,
                                          reps, min_time);
                    if (rc) {
                        c->teardown(st);
                        return rc;
                    }
                }
                c->teardown(st);
            }
        }
    }
    return 0;
}
