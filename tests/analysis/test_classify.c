/* test_classify.c — cp_classify_post on synthetic tip trajectories, one per
 * class and a few more; the end-state cases of issue 18 (a limit cycle grown
 * from rest, a shrinking loop after a still hour, slow and fast decays,
 * harmonics; the first three are the kinds real runs misclassified under
 * the old whole-window rules); monotone behaviour across the thresholds; the
 * thresholds table in driver/CLASSIFY.md is the one the code uses.
 *
 * Usage: test_analysis_classify CLASSIFY.md     run the tests
 *        test_analysis_classify --print-table   print the Markdown table
 *
 * The scene is the paper's: L = 0.8 mm, a 4 x 4 x 1 mm chamber, a passive post
 * near a corner, tip sampled every 10 s for 4 h, a 20 min transient skipped;
 * lengths in mm, times in s. Every signal starts upright (h = L) and bends
 * during the transient, as the posts in the paper do. */
#include "cp_test.h"
#include "analysis.h"
#include "synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define N 1440
#define DT 10.0
#define TR 1200.0 /* transient */
#define LEN 0.8
#define F0 1.2e-3

typedef struct {
    double t[N], x[N], y[N], z[N];
    cp_tip_series s;
} traj;

/* after the transient (TR, or tr if set): h = hb + A g(s) e^{-s/tau}
 * w(2 pi f s) - shift g(s) + trend s + noise, s = t - TR, w the waveform with
 * harmonics a2, a3, g the logistic growth from rest (grow_mid, grow_tau; 1
 * if grow_tau = 0); during the transient a smooth bend from L to hb. The
 * tip's lateral position follows its height (a bent post's tip moves on an
 * arc). */
typedef struct {
    double hb, amp, tau, f, trend, sigma;
    double relax, tau_r; /* + relax e^{-(t-TR)/tau_r}: a bend not yet settled */
    double tr;           /* transient, s (0: TR)                              */
    double grow_mid, grow_tau, shift; /* growth from rest; the mean moves by
                                         -shift as the swing grows           */
    double a2, a3;       /* harmonics                                         */
} shape;

static double shape_h(const shape *p, double s)
{
    double env = p->tau > 0 ? exp(-s / p->tau) : p->tau < 0 ? exp(s / -p->tau) : 1;
    double g = synth_logistic(s, p->grow_mid, p->grow_tau);
    double h = p->hb + p->amp * g * env * synth_cycle(2 * M_PI * p->f * s, p->a2, p->a3) -
               p->shift * g + p->trend * s;
    if (p->tau_r > 0) h += p->relax * exp(-s / p->tau_r);
    return h;
}

static void build(traj *q, shape p, uint64_t seed)
{
    synth_rng r = {seed};
    const double ax = 3.2, ay = 3.3; /* near the corner (4, 4) */
    const double tr = p.tr > 0 ? p.tr : TR;
    for (int i = 0; i < N; i++) {
        double t = i * DT, h;
        if (t < tr) {
            double u = t / tr;
            h = LEN + (p.hb - LEN) * u * u * (3 - 2 * u);
        } else {
            h = shape_h(&p, t - tr);
        }
        h += p.sigma * synth_gauss(&r);
        double lat = sqrt(fmax(LEN * LEN - h * h, 0.0));
        q->t[i] = t;
        q->x[i] = ax - 0.8 * lat; /* bent towards the centre */
        q->y[i] = ay - 0.6 * lat;
        q->z[i] = h;
    }
    q->s = (cp_tip_series){.t = q->t, .x = q->x, .y = q->y, .z = q->z, .n = N,
                           .length = LEN, .anchor = {ax, ay, 0.1},
                           .box = {4.0, 4.0, 1.0}, .transient_s = tr};
}

static cp_post_class run(traj *q, const char *what)
{
    cp_post_class c;
    cp_msg m = {{0}};
    cp_status st = cp_classify_post(&q->s, NULL, &c, &m);
    if (st != CP_OK) cp_check_ok(st, &m, what);
    return c;
}

static void expect(traj *q, cp_mode want, const char *rule, const char *what)
{
    cp_post_class c = run(q, what);
    cp_check(c.mode == want && strcmp(c.rule, rule) == 0,
             "%s -> %s (%s); got %s (%s): %s", what, cp_mode_name(want), rule,
             cp_mode_name(c.mode), c.rule, c.reason);
}

/* The metrics the rules used, on one INFO line (for the log of a failure). */
static void show(const cp_post_class *c, const char *what)
{
    const cp_post_metrics *m = &c->m;
    printf("INFO  %s: %s (%s); onset %.0f s, %zu swings, amp_max %.3g, tail %.3g (sustain %.3g, "
           "%zu of %zu cycles), growth %.3g, decay/cycle %.3g, f %.4g mHz, share %.3g "
           "(window %.3g), decay_ratio %.3g\n", what, cp_mode_name(c->mode), c->rule, m->t_onset,
           m->n_swings, m->amp_max, m->amp_tail, m->sustain, m->n_tail, m->n_env, m->growth_tail,
           m->decay_cycle, m->f_peak * 1e3, m->peak_share, m->peak_share_window, m->decay_ratio);
}

static cp_post_class expect_show(traj *q, cp_mode want, const char *rule, const char *what)
{
    cp_post_class c = run(q, what);
    show(&c, what);
    cp_check(c.mode == want && strcmp(c.rule, rule) == 0, "%s -> %s (%s); got %s (%s): %s", what,
             cp_mode_name(want), rule, cp_mode_name(c.mode), c.rule, c.reason);
    return c;
}

/* ---- the end state decides (issue 18) ------------------------------------
 * Realistic runs: 10 s output for 4 h, a 10 or 20 min transient, L = 0.8 mm,
 * f ~ 1.1 mHz. The first three are the misclassified real runs. */
#define F1 1.1e-3

static void end_state_cases(traj *q)
{
    const double P1 = 1.0 / F1;
    /* A limit cycle that grows from a still, nearly upright state: still for
     * the first hour (onset where 2 A g = hyst, s = grow_mid - 4.6 tau =
     * 3000 s into the window), then swings hanging from 0.78 mm down to
     * 0.38 mm at 1.1 mHz, saturated from s ~ 7400 s: ~12 cycles in the 4 h */
    build(q, (shape){.tr = 600, .hb = 0.78, .amp = 0.2, .shift = 0.2, .f = F1,
                     .grow_mid = 3000 + 4.6 * 480, .grow_tau = 480, .sigma = 3e-4 * LEN}, 31);
    cp_post_class c = expect_show(q, CP_MODE_OSCILLATORY, "sustained",
                                  "limit cycle grown from rest (0.38-0.78 mm, 1.1 mHz)");
    cp_check_abs(c.m.f_peak, F1, 0.5 * c.m.resolution, "grown limit cycle: f_peak within 0.5/T");
    cp_check_abs(c.m.t_onset, 3000, P1, "grown limit cycle: onset within a period of where the "
                                        "swing first exceeds the hysteresis");
    cp_check_rel(c.m.amp_tail, 0.25, 0.05, "grown limit cycle: tail envelope = A/L = 0.25 "
                                           "(5 %: noise and the 10 s sampling of the extremes)");
    cp_check(c.m.decay_ratio > 2, "grown limit cycle: the whole-window ratio %.3g > 2 (the old "
                                  "rule called it growing)", c.m.decay_ratio);

    /* A slowly shrinking loop with a clear line, 1.39 mHz, after a still
     * hour, its mean stepping down 0.1 L when it starts: e^{-s/10 h} loses
     * 24 % from the onset to the end, still sustained */
    build(q, (shape){.tr = 600, .hb = 0.7 * LEN, .amp = 0.08 * LEN, .shift = 0.3 * LEN,
                     .f = 1.39e-3, .tau = 36000, .grow_mid = 3000 + 4.6 * 240, .grow_tau = 240,
                     .sigma = 3e-4 * LEN}, 32);
    c = expect_show(q, CP_MODE_OSCILLATORY, "sustained",
                    "slowly shrinking loop after a still hour (1.39 mHz)");
    cp_check_abs(c.m.f_peak, 1.39e-3, 0.5 * c.m.resolution, "shrinking loop: f_peak within 0.5/T");
    cp_check(c.m.peak_share >= 0.5 && c.m.peak_share_window < 0.5,
             "shrinking loop: share from the onset on %.3g >= 0.5, over the whole window %.3g < 0.5 "
             "(the still hour and the step of the bend dilute it: the old rule's 'irregular')",
             c.m.peak_share, c.m.peak_share_window);
    cp_check_range(c.m.sustain, 0.7, 0.95, "shrinking loop: sustain (e^{-s/10 h} from the largest "
                                           "swing to the tail, ~0.8) in [0.7, 0.95]");

    /* ~13 small slowly decaying swings at 1.19 mHz (e-folding 3.5 periods:
     * 0.75 per cycle) until they fall below the hysteresis */
    build(q, (shape){.hb = 0.6 * LEN, .amp = 0.02 * LEN, .f = 1.19e-3, .tau = 3.5 / 1.19e-3,
                     .sigma = 3e-4 * LEN}, 33);
    c = expect_show(q, CP_MODE_DAMPED, "decaying", "13 slowly decaying swings at 1.19 mHz");
    cp_check_range((double)c.m.n_swings, 10, 18, "13 swings: counted 10..18 (2 f tau ln(2A/hyst) = 14.6)");
    cp_check_abs(c.m.decay_cycle, exp(-1 / 3.5), 0.05, "13 swings: decay per cycle e^{-1/3.5}");
    cp_check(c.m.decay_ratio < 0.2, "13 swings: the whole-window ratio %.3g < 0.2 (the old rule "
                                    "called it highly damped)", c.m.decay_ratio);

    /* slow decay, A = 0.1 L, e-folding 3 periods */
    build(q, (shape){.hb = 0.55 * LEN, .amp = 0.1 * LEN, .f = F1, .tau = 3 * P1,
                     .sigma = 3e-4 * LEN}, 34);
    c = expect_show(q, CP_MODE_DAMPED, "decaying", "slow decay, e-folding 3 periods");
    cp_check((double)c.m.n_swings >= 10, "slow decay: %zu swings >= 10", c.m.n_swings);
    cp_check_abs(c.m.decay_cycle, exp(-1 / 3.0), 0.05, "slow decay: decay per cycle e^{-1/3}");

    /* fast decay: e-folding 0.35 periods, 2-3 swings above the hysteresis */
    build(q, (shape){.tr = 600, .hb = 0.55 * LEN, .amp = 0.15 * LEN, .f = F1, .tau = 0.35 * P1,
                     .sigma = 3e-4 * LEN}, 35);
    c = expect_show(q, CP_MODE_HIGHLY_DAMPED, "fast-decay", "fast decay in 2-3 swings");
    cp_check_range((double)c.m.n_swings, 2, 3, "fast decay: 2..3 swings");

    /* limit cycles with harmonics: mild (no extra extrema) and strong
     * (a2 = 0.6: two extra extrema per cycle, so swings alternate in size) */
    for (int k = 0; k < 2; k++) {
        double a2 = k ? 0.6 : 0.3, a3 = k ? 0.3 : 0.1;
        build(q, (shape){.tr = 600, .hb = 0.5 * LEN, .amp = 0.15 * LEN, .f = F1, .a2 = a2,
                         .a3 = a3, .sigma = 3e-4 * LEN}, 36 + k);
        c = expect_show(q, CP_MODE_OSCILLATORY, "sustained",
                        k ? "limit cycle, strong harmonics" : "limit cycle, mild harmonics");
        cp_check_abs(c.m.f_peak, F1, 0.5 * c.m.resolution, "harmonics: f_peak at the fundamental");
        cp_check_range(c.m.growth_tail, 0.95, 1.05, "harmonics: tail growth per cycle 1 +- 0.05");
    }

    /* rest on the floor with a twitch, noise on a still post, slow drift */
    build(q, (shape){.tr = 600, .hb = 0.16 * LEN, .amp = 0.004 * LEN, .f = F1,
                     .sigma = 1e-3 * LEN}, 38);
    expect_show(q, CP_MODE_UNSTABLE, "floor", "tip resting on the floor, twitching");
    build(q, (shape){.tr = 600, .hb = 0.6 * LEN, .sigma = 5e-4 * LEN}, 39);
    expect_show(q, CP_MODE_STABLE, "still", "still post, noise 5e-4 L");
    build(q, (shape){.tr = 600, .hb = 0.6 * LEN, .trend = -0.12 * LEN / 13800, .sigma = 3e-4 * LEN},
          40);
    expect_show(q, CP_MODE_UNSTABLE, "drift", "slow drift, 0.12 L over the window");
}

/* ---- the table in CLASSIFY.md ------------------------------------------- */

static char *read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    size_t got = buf ? fread(buf, 1, (size_t)n, f) : 0;
    fclose(f);
    if (!buf) return NULL;
    buf[got] = '\0';
    /* CRLF -> LF, so a checkout on another system compares equal */
    char *w = buf;
    for (char *p = buf; *p; p++)
        if (!(p[0] == '\r' && p[1] == '\n')) *w++ = *p;
    *w = '\0';
    return buf;
}

static void check_table(const char *path)
{
    static const char begin[] = "<!-- thresholds:begin -->\n", end[] = "<!-- thresholds:end -->";
    size_t need = cp_classify_thresholds_markdown(NULL, 0);
    char *code = malloc(need + 1);
    size_t got = cp_classify_thresholds_markdown(code, need + 1);
    cp_check(got == need && strlen(code) == need, "markdown length %zu as announced %zu", got,
             need);
    char small[16];
    cp_classify_thresholds_markdown(small, sizeof small);
    cp_check(strlen(small) == sizeof small - 1, "markdown truncates safely into a small buffer");

    char *doc = read_file(path);
    if (!cp_check(doc != NULL, "read %s", path)) {
        free(code);
        return;
    }
    char *b = strstr(doc, begin), *e = b ? strstr(b, end) : NULL;
    if (cp_check(b && e, "%s has the markers '%.25s' and '%s'", path, begin, end)) {
        b += strlen(begin);
        size_t n = (size_t)(e - b);
        int same = n == need && memcmp(b, code, n) == 0;
        cp_check(same, "the table in CLASSIFY.md is the one the code uses "
                       "(regenerate with: test_analysis_classify --print-table)");
        if (!same) printf("---- code's table:\n%s---- document's:\n%.*s----\n", code, (int)n, b);
    }
    /* the ids name the entries they index */
    const cp_threshold *t = cp_classify_thresholds();
    cp_check(strcmp(t[CP_TH_FLOOR].name, "floor") == 0 && strcmp(t[CP_TH_HYST].name, "hyst") == 0 &&
                 strcmp(t[CP_TH_DAMPED_DECAY].name, "damped_decay") == 0,
             "ids index their entries");
    int ok = 1;
    for (int k = 0; k < CP_TH_COUNT_; k++) {
        ok &= t[k].name != NULL && t[k].meaning != NULL;
        if (!ok) break;
        int measure = strncmp(t[k].meaning, "measure:", 8) == 0;
        ok &= measure == (k <= CP_TH_LAST_MEASURE) || strncmp(t[k].meaning, "rule:", 5) == 0;
        for (int j = 0; j < k; j++) ok &= strcmp(t[j].name, t[k].name) != 0;
    }
    cp_check(ok, "every entry has a unique name and a 'measure:'/'rule:' meaning");
    free(doc);
    free(code);
}

/* ---- main ---------------------------------------------------------------- */

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--print-table") == 0) {
        size_t need = cp_classify_thresholds_markdown(NULL, 0);
        char *buf = malloc(need + 1);
        cp_classify_thresholds_markdown(buf, need + 1);
        fputs(buf, stdout);
        free(buf);
        return 0;
    }
    traj *q = malloc(sizeof *q);
    const double P = 1.0 / F0, Tw = N * DT - TR;

    /* 1. one signal per class */
    build(q, (shape){.hb = 0.6 * LEN, .sigma = 1e-5 * LEN}, 1);
    expect(q, CP_MODE_STABLE, "still", "bend, then constant (round-off noise)");
    /* white noise of sigma spans ~7 sigma over 1300 samples; hyst = 0.005 L
     * must lie above that, so 5e-4 L noise makes no extrema at all */
    build(q, (shape){.hb = 0.6 * LEN, .sigma = 5e-4 * LEN}, 21);
    expect(q, CP_MODE_STABLE, "still", "bend, then constant + noise sigma 5e-4 L");
    cp_check(run(q, "noise").m.n_extrema == 0, "noise below the hysteresis makes no extrema");
    build(q, (shape){.hb = 0.55 * LEN, .amp = 0.1 * LEN, .f = F0, .sigma = 3e-4 * LEN}, 2);
    expect(q, CP_MODE_OSCILLATORY, "sustained", "sustained sine 1.2 mHz, A = 0.1 L");
    {
        cp_post_class c = run(q, "sustained sine");
        cp_check_abs(c.m.f_peak, F0, 0.5 * c.m.resolution, "oscillatory: f_peak within 0.5/T");
        cp_check_range(c.m.decay_ratio, 0.85, 1.15, "oscillatory: decay ratio ~ 1");
        cp_check_range(c.m.decay_fit, 0.9, 1.1, "oscillatory: fitted decay ~ 1");
        cp_check_range(c.m.n_cycles, 14, 16, "oscillatory: cycles in 3.67 h at 13.9 min");
        cp_check_rel(c.m.amp_max, 0.1, 0.05, "oscillatory: swing amplitude = A/L");
    }
    /* a transient chosen too short: the bend still relaxes by 0.05 L (tau
     * 10 min) after it; the relaxation falls in the first segment only and
     * lowers the ratio to ~0.92, still sustained */
    build(q, (shape){.hb = 0.55 * LEN, .amp = 0.1 * LEN, .f = F0, .sigma = 3e-4 * LEN,
                     .relax = 0.05 * LEN, .tau_r = 600}, 15);
    expect(q, CP_MODE_OSCILLATORY, "sustained", "sustained sine on a relaxing bend");
    /* moderate decay: ratio e^{-(Tw - segment)/tau} ~ 0.45 */
    double tau_d = (Tw - 1.25 * P) / -log(0.45);
    build(q, (shape){.hb = 0.55 * LEN, .amp = 0.1 * LEN, .tau = tau_d, .f = F0,
                     .sigma = 3e-4 * LEN}, 3);
    expect(q, CP_MODE_DAMPED, "decaying", "moderately decaying sine (ratio ~ 0.45)");
    {
        cp_post_class c = run(q, "damped");
        cp_check_range(c.m.decay_ratio, 0.35, 0.55, "damped: decay ratio ~ 0.45");
        cp_check_range(c.m.decay_fit, 0.35, 0.6, "damped: fitted decay agrees");
    }
    build(q, (shape){.hb = 0.55 * LEN, .amp = 0.15 * LEN, .tau = 0.5 * P, .f = F0,
                     .sigma = 3e-4 * LEN}, 4);
    expect(q, CP_MODE_HIGHLY_DAMPED, "fast-decay", "a few strongly decaying swings");
    {
        cp_post_class c = run(q, "highly damped");
        cp_check(c.m.n_swings >= 2 && c.m.n_swings <= 8, "highly damped: %zu swings (2..8)",
                 c.m.n_swings);
    }
    /* collapse: the tip sinks to the floor, where a bead of radius a = 1.3 dx
     * rests at h = 0.13 mm = 0.16 L, with a swing on the way */
    build(q, (shape){.hb = 0.16 * LEN, .amp = 0.05 * LEN, .tau = 0.5 * P, .f = F0,
                     .sigma = 1e-4 * LEN}, 5);
    expect(q, CP_MODE_UNSTABLE, "floor", "tip collapses onto the floor");

    end_state_cases(q);

    /* 2. the other unstable paths and the few-cycles rule */
    build(q, (shape){.hb = 0.55 * LEN, .amp = 0.02 * LEN, .tau = -Tw / 2, .f = F0,
                     .sigma = 1e-4 * LEN}, 6);
    {
        cp_post_class c = expect_show(q, CP_MODE_UNSTABLE, "growing",
                                      "oscillation growing e^{2} over the window");
        /* e^{P/(Tw/2)} per cycle; 2 %: the fit over 5 cycles of noisy ranges */
        cp_check_rel(c.m.growth_tail, exp(P / (Tw / 2)), 0.02, "growing: tail growth per cycle");
    }
    build(q, (shape){.hb = 0.6 * LEN, .trend = -0.1 * LEN / Tw, .sigma = 1e-5 * LEN}, 7);
    expect(q, CP_MODE_UNSTABLE, "drift", "monotone drift of 0.1 L, not settled");
    build(q, (shape){.hb = 0.55 * LEN, .amp = 0.1 * LEN, .f = 1.0 / (Tw / 2.5),
                     .sigma = 3e-4 * LEN}, 8);
    expect(q, CP_MODE_DAMPED, "few-cycles", "sustained but only 2.5 cycles in the window");
    {
        /* irregular: red noise (AR(1), correlation time 5 min), 0.04 L */
        build(q, (shape){.hb = 0.55 * LEN}, 9);
        synth_rng r = {99};
        double v = 0, phi = exp(-DT / 300.0);
        for (int i = 0; i < N; i++) {
            v = phi * v + sqrt(1 - phi * phi) * 0.04 * LEN * synth_gauss(&r);
            if (q->t[i] >= TR) q->z[i] += v;
        }
        cp_post_class c = run(q, "irregular");
        cp_check(c.mode == CP_MODE_UNSTABLE || c.mode == CP_MODE_DAMPED,
                 "red noise is not oscillatory: %s (%s): %s", cp_mode_name(c.mode), c.rule,
                 c.reason);
        cp_check(c.m.peak_share < 0.5, "red noise: peak share %.3g < 0.5", c.m.peak_share);
    }
    /* wall: the tip rests against the side wall x = 4 mm */
    build(q, (shape){.hb = 0.5 * LEN, .sigma = 1e-5 * LEN}, 10);
    for (int i = 0; i < N; i++)
        if (q->t[i] >= TR) q->x[i] = 4.0 - 0.13;
    expect(q, CP_MODE_UNSTABLE, "wall", "tip pressed against a side wall");
    /* the lid is not a wall: Fig. 2A(iii)'s L = 0.875 mm post, upright, has
     * its tip 0.125 mm = 0.14 L below the 1 mm lid */
    build(q, (shape){.hb = LEN, .sigma = 1e-5 * LEN}, 14);
    for (int i = 0; i < N; i++) q->z[i] = 0.875; /* L includes the anchor height d */
    q->s.length = 0.875;
    expect(q, CP_MODE_STABLE, "still", "upright L = 0.875 mm post under a 1 mm lid");

    /* 3. monotone behaviour across thresholds */
    {
        /* decay time from 0.3 P to 20 T: the ratio rises, and the class
         * steps highly damped -> damped -> oscillatory, never back */
        static const int rank[CP_MODE_COUNT_] = {
            [CP_MODE_HIGHLY_DAMPED] = 0, [CP_MODE_DAMPED] = 1, [CP_MODE_OSCILLATORY] = 2,
            [CP_MODE_STABLE] = -1, [CP_MODE_UNSTABLE] = -1};
        int ok = 1, last = -1, seen[3] = {0};
        double lr = -1;
        for (int k = 0; k <= 40; k++) {
            double tau = 0.3 * P * pow(20 * Tw / (0.3 * P), k / 40.0);
            build(q, (shape){.hb = 0.55 * LEN, .amp = 0.1 * LEN, .tau = tau, .f = F0}, 11);
            cp_post_class c = run(q, "tau sweep");
            int rk = rank[c.mode];
            /* below ~0.05 the ratio measures the residual of the global
             * detrend line across the last segment, not the swings: it is
             * ~0 there but need not be monotone */
            int down = c.m.decay_ratio < lr - 1e-12 && c.m.decay_ratio > 0.05;
            if (rk < last || rk < 0 || down) {
                ok = 0;
                printf("INFO  tau %.4g s: %s, ratio %.4g (previous rank %d, ratio %.4g)\n", tau,
                       cp_mode_name(c.mode), c.m.decay_ratio, last, lr);
            }
            if (rk >= 0) seen[rk] = 1;
            last = rk;
            lr = c.m.decay_ratio;
        }
        cp_check(ok && seen[0] && seen[1] && seen[2],
                 "decay-time sweep: ratio non-decreasing (above 0.05), classes step highly damped -> damped -> "
                 "oscillatory once each");
    }
    {
        /* final height from 0.15 L to 0.35 L: 'floor' exactly below 0.25 L */
        int ok = 1;
        for (int k = 0; k <= 20; k++) {
            double hb = (0.15 + 0.01 * k) * LEN;
            build(q, (shape){.hb = hb, .sigma = 0}, 12);
            cp_post_class c = run(q, "height sweep");
            int floor = strcmp(c.rule, "floor") == 0;
            if (floor != (c.m.h_end < 0.25) || (!floor && c.mode != CP_MODE_STABLE)) {
                ok = 0;
                printf("INFO  h_end %.3f L: %s (%s)\n", c.m.h_end, cp_mode_name(c.mode), c.rule);
            }
        }
        cp_check(ok, "height sweep 0.15..0.35 L: unstable (floor) iff h_end < 0.25 L, else stable");
    }
    {
        /* amplitude from 0.001 L to 0.05 L: stable below still_amp, then
         * oscillatory, one switch */
        int ok = 1, switched = 0;
        for (int k = 0; k <= 30; k++) {
            double a = 0.001 * pow(50.0, k / 30.0);
            build(q, (shape){.hb = 0.55 * LEN, .amp = a * LEN, .f = F0}, 13);
            cp_post_class c = run(q, "amplitude sweep");
            int osc = c.mode == CP_MODE_OSCILLATORY;
            if ((!osc && c.mode != CP_MODE_STABLE) || (switched && !osc) ||
                osc != (c.m.amp_max >= 0.01)) {
                ok = 0;
                printf("INFO  A %.4f L: %s (%s) amp_max %.4f\n", a, cp_mode_name(c.mode), c.rule,
                       c.m.amp_max);
            }
            switched |= osc;
        }
        cp_check(ok && switched, "amplitude sweep: stable iff swings < 0.01 L, then oscillatory");
    }

    /* 4. re-classification from metrics with other thresholds */
    {
        build(q, (shape){.hb = 0.55 * LEN, .amp = 0.1 * LEN, .f = F0, .sigma = 3e-4 * LEN}, 2);
        cp_post_class c = run(q, "sustained"), c2;
        double th[CP_TH_COUNT_];
        cp_classify_thresholds_default(th);
        cp_classify_metrics(&c.m, th, &c2);
        cp_check(c2.mode == c.mode && strcmp(c2.reason, c.reason) == 0,
                 "re-classifying with the defaults reproduces the label and reason");
        th[CP_TH_SUSTAIN] = 1.5;
        th[CP_TH_GROW] = 3.0;
        cp_classify_metrics(&c.m, th, &c2);
        cp_check(c2.mode == CP_MODE_DAMPED, "sustain = 1.5 turns the sustained sine into %s",
                 cp_mode_name(c2.mode));
        cp_classify_metrics(&c.m, NULL, &c2);
        cp_check(c2.mode == CP_MODE_OSCILLATORY, "NULL thresholds = defaults");
    }

    /* 5. degenerate input: clear errors, no crash */
    {
        cp_post_class c;
        cp_msg m = {{0}};
        build(q, (shape){.hb = 0.6 * LEN}, 1);
        cp_tip_series s = q->s;
        s.n = 7;
        cp_check_error(cp_classify_post(&s, NULL, &c, &m), CP_ERR_PARAM, &m, "at least 8",
                       "n = 7 rejected");
        s = q->s;
        s.transient_s = N * DT;
        cp_check_error(cp_classify_post(&s, NULL, &c, &m), CP_ERR_PARAM, &m, "0 samples remain",
                       "transient longer than the series: zero-length window");
        s.transient_s = (N - 4) * DT;
        cp_check_error(cp_classify_post(&s, NULL, &c, &m), CP_ERR_PARAM, &m, "4 samples remain",
                       "transient leaves 4 samples");
        s = q->s;
        q->z[500] = NAN;
        cp_check_error(cp_classify_post(&s, NULL, &c, &m), CP_ERR_PARAM, &m, "sample 500",
                       "NaN in z rejected, index named");
        q->z[500] = 0.5;
        q->t[3] = NAN;
        cp_check_error(cp_classify_post(&s, NULL, &c, &m), CP_ERR_PARAM, &m, "of t is nan",
                       "NaN in t rejected");
        q->t[3] = 3 * DT + 1.0;
        cp_check_error(cp_classify_post(&s, NULL, &c, &m), CP_ERR_PARAM, &m, "uniform",
                       "non-uniform times rejected");
        q->t[3] = 3 * DT;
        s.length = 0;
        cp_check_error(cp_classify_post(&s, NULL, &c, &m), CP_ERR_PARAM, &m, "L = 0",
                       "L = 0 rejected");
        s = q->s;
        s.box[2] = -1;
        cp_check_error(cp_classify_post(&s, NULL, &c, &m), CP_ERR_PARAM, &m, "box[2]",
                       "negative chamber size rejected");
        s = q->s;
        s.y = NULL;
        cp_check_error(cp_classify_post(&s, NULL, &c, &m), CP_ERR_PARAM, &m, "NULL",
                       "missing y rejected");
        cp_check_error(cp_classify_post(NULL, NULL, &c, &m), CP_ERR_PARAM, &m, "NULL",
                       "NULL series rejected");
        double th[CP_TH_COUNT_];
        cp_classify_thresholds_default(th);
        th[CP_TH_HYST] = 0;
        cp_check_error(cp_classify_post(&q->s, th, &c, &m), CP_ERR_PARAM, &m, "hyst",
                       "hyst = 0 rejected");
        cp_check_ok(cp_classify_post(&q->s, NULL, &c, &m), &m, "the restored series is fine");
    }

    if (argc > 1) check_table(argv[1]);
    else cp_check(0, "no CLASSIFY.md path given (CTest passes it)");
    free(q);
    return cp_test_finish();
}
