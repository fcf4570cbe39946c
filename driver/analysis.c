/* analysis.c — spectra (FFTW) and mode classification of a post's tip.
 * See analysis.h for the contracts and CLASSIFY.md for the rules. */
#include "analysis.h"

#include <fftw3.h>

#include <limits.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- the thresholds table ------------------------------------------------
 * The paper gives no numbers for its classes; these are our choices, argued
 * in CLASSIFY.md. The order must follow cp_threshold_id. */
static const cp_threshold thresholds[CP_TH_COUNT_] = {
    [CP_TH_HYST] = {"hyst", 0.005,
        "measure: an extremum of h counts once h has reversed from it by more than hyst*L"},
    [CP_TH_FMIN_CYCLES] = {"fmin_cycles", 2,
        "measure: the spectral peak is searched at f >= fmin_cycles/T (the Hann main lobe of DC and residual trend lies below)"},
    [CP_TH_SHARE_BINS] = {"share_bins", 2,
        "measure: the peak share counts the power within +-share_bins/T of the peak (Hann main-lobe half-width)"},
    [CP_TH_SEGMENT] = {"segment", 1.25,
        "measure: decay_ratio (reported only) compares segments this many periods long at the start and end of the window"},
    [CP_TH_END_FRAC] = {"end_frac", 0.1,
        "measure: the final stretch (floor/wall contact, bend) is the last end_frac of the window"},
    [CP_TH_TAIL_FRAC] = {"tail_frac", 1.0 / 3.0,
        "measure: the tail, over which the end state's swings are measured, is the last tail_frac of the window ..."},
    [CP_TH_TAIL_CYCLES] = {"tail_cycles", 3,
        "measure: ... but at least tail_cycles periods (and at most the part after the onset)"},
    [CP_TH_FLOOR] = {"floor", 0.25,
        "rule: unstable if the tip stays below floor*L over the final stretch (collapsed onto the floor)"},
    [CP_TH_WALL] = {"wall", 0.2,
        "rule: unstable if the tip stays within wall*L of a side wall over the final stretch"},
    [CP_TH_STILL_AMP] = {"still_amp", 0.01,
        "rule: no swing with half peak-to-peak above still_amp*L means no motion; a tail envelope below it means the motion has stopped"},
    [CP_TH_DRIFT] = {"drift", 0.02,
        "rule: a still tip is stable if it moves less than drift*L over the last quarter, else unstable"},
    [CP_TH_GROW] = {"grow", 1.05,
        "rule: unstable (growing) if the swings still grow by more than a factor grow per cycle over the tail"},
    [CP_TH_SUSTAIN] = {"sustain", 0.7,
        "rule: motion is sustained if the tail's mean envelope is >= sustain times the largest envelope"},
    [CP_TH_OSC_CYCLES] = {"osc_cycles", 3,
        "rule: sustained motion with >= osc_cycles cycles after the onset can be oscillatory (fewer: damped)"},
    [CP_TH_OSC_SHARE] = {"osc_share", 0.5,
        "rule: sustained motion is oscillatory if its peak share (from the onset on) >= osc_share, else unstable (irregular)"},
    [CP_TH_DAMPED_SWINGS] = {"damped_swings", 6,
        "rule: motion that is not sustained is damped if it made >= damped_swings swings ..."},
    [CP_TH_DAMPED_DECAY] = {"damped_decay", 0.5,
        "rule: ... and lost at most this factor per cycle (decay_cycle >= damped_decay), else highly damped"},
};

const cp_threshold *cp_classify_thresholds(void) { return thresholds; }

void cp_classify_thresholds_default(double th[CP_TH_COUNT_])
{
    for (int k = 0; k < CP_TH_COUNT_; k++) th[k] = thresholds[k].value;
}

/* Append to a bounded buffer, counting what the whole text needs. */
static void md_add(char *buf, size_t cap, size_t *len, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void md_add(char *buf, size_t cap, size_t *len, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *dst = (buf && *len < cap) ? buf + *len : NULL;
    size_t room = dst ? cap - *len : 0;
    int k = vsnprintf(dst, room, fmt, ap);
    va_end(ap);
    if (k > 0) *len += (size_t)k;
}

size_t cp_classify_thresholds_markdown(char *buf, size_t cap)
{
    size_t len = 0;
    if (buf && cap > 0) buf[0] = '\0';
    md_add(buf, cap, &len, "| name | value | meaning |\n|---|---|---|\n");
    for (int k = 0; k < CP_TH_COUNT_; k++)
        md_add(buf, cap, &len, "| %s | %.6g | %s |\n", thresholds[k].name,
               thresholds[k].value, thresholds[k].meaning);
    return len;
}

const char *cp_mode_name(cp_mode m)
{
    switch (m) {
    case CP_MODE_STABLE: return "stable";
    case CP_MODE_DAMPED: return "damped";
    case CP_MODE_HIGHLY_DAMPED: return "highly damped";
    case CP_MODE_OSCILLATORY: return "oscillatory";
    case CP_MODE_UNSTABLE: return "unstable";
    case CP_MODE_COUNT_: break;
    }
    return "unknown mode";
}

/* ---- small helpers -------------------------------------------------------- */

/* The first sample that is not finite, or n. */
static size_t first_nonfinite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i])) return i;
    return n;
}

/* Least-squares line v ~ a + b (k - kc) over k = 0..n-1, kc = (n-1)/2;
 * b per sample. */
static void fit_line(const double *v, size_t n, double *a, double *b)
{
    double kc = 0.5 * (double)(n - 1), s = 0, sk = 0, skk = 0;
    for (size_t k = 0; k < n; k++) {
        double d = (double)k - kc;
        s += v[k];
        sk += d * v[k];
        skk += d * d;
    }
    *a = s / (double)n;
    *b = skk > 0 ? sk / skk : 0.0;
}

/* ---- spectra -------------------------------------------------------------- */

cp_spectrum_opts cp_spectrum_defaults(void)
{
    cp_spectrum_opts o;
    o.skip_s = 0.0;
    o.pad = 4;
    o.fmin_cycles = thresholds[CP_TH_FMIN_CYCLES].value;
    o.share_bins = thresholds[CP_TH_SHARE_BINS].value;
    return o;
}

void cp_spectrum_release(cp_spectrum *s)
{
    if (!s) return;
    free(s->power);
    memset(s, 0, sizeof *s);
}

cp_status cp_spectrum_compute(const double *h, size_t n, double dt_s,
                              const cp_spectrum_opts *opt, cp_spectrum *out,
                              cp_msg *msg)
{
    if (!out) return cp_fail(msg, CP_ERR_PARAM, "spectrum: no output struct given");
    memset(out, 0, sizeof *out);
    if (!h) return cp_fail(msg, CP_ERR_PARAM, "spectrum: no signal given (h = NULL)");
    cp_spectrum_opts o = opt ? *opt : cp_spectrum_defaults();
    if (n < 8)
        return cp_fail(msg, CP_ERR_PARAM,
                       "spectrum: n = %zu samples is too short; at least 8 are needed", n);
    if (!(dt_s > 0) || !isfinite(dt_s))
        return cp_fail(msg, CP_ERR_PARAM,
                       "spectrum: sample interval dt = %g s must be positive and finite", dt_s);
    if (!(o.skip_s >= 0) || !isfinite(o.skip_s))
        return cp_fail(msg, CP_ERR_PARAM,
                       "spectrum: transient skip_s = %g s must be >= 0 and finite", o.skip_s);
    if (o.pad < 1 || o.pad > 64)
        return cp_fail(msg, CP_ERR_PARAM, "spectrum: pad = %d must be in 1..64", o.pad);
    if (!(o.fmin_cycles >= 1) || !(o.share_bins > 0) || !isfinite(o.fmin_cycles) ||
        !isfinite(o.share_bins))
        return cp_fail(msg, CP_ERR_PARAM,
                       "spectrum: fmin_cycles = %g must be >= 1 and share_bins = %g > 0",
                       o.fmin_cycles, o.share_bins);
    size_t bad = first_nonfinite(h, n);
    if (bad < n)
        return cp_fail(msg, CP_ERR_PARAM, "spectrum: sample %zu of %zu is %g (not finite)",
                       bad, n, h[bad]);

    /* samples at t >= skip_s; the tolerance keeps skip = k dt exact */
    double first = ceil(o.skip_s / dt_s - 1e-9);
    size_t i0 = first >= (double)n ? n : (size_t)first;
    size_t nw = n - i0;
    if (nw < 8)
        return cp_fail(msg, CP_ERR_PARAM,
                       "spectrum: %zu samples remain after the transient of %g s "
                       "(signal is %g s long); at least 8 are needed: shorten the transient",
                       nw, o.skip_s, (double)n * dt_s);
    if (nw > (size_t)INT_MAX / (size_t)o.pad)
        return cp_fail(msg, CP_ERR_PARAM, "spectrum: %zu x pad %d samples exceed FFTW's int size",
                       nw, o.pad);
    size_t nfft = nw * (size_t)o.pad, nb = nfft / 2 + 1;

    double *in = fftw_malloc(sizeof(double) * nfft);
    fftw_complex *X = fftw_malloc(sizeof(fftw_complex) * nb);
    double *P = malloc(sizeof(double) * nb);
    if (!in || !X || !P) {
        fftw_free(in);
        fftw_free(X);
        free(P);
        return cp_fail(msg, CP_ERR_NOMEM, "spectrum: no memory for %zu-point transform", nfft);
    }
    /* plan before filling: planning may use the arrays */
    fftw_plan plan = fftw_plan_dft_r2c_1d((int)nfft, in, X, FFTW_ESTIMATE);
    if (!plan) {
        fftw_free(in);
        fftw_free(X);
        free(P);
        return cp_fail(msg, CP_ERR_NOMEM, "spectrum: FFTW could not plan a %zu-point transform",
                       nfft);
    }

    double a, b;
    fit_line(h + i0, nw, &a, &b);
    /* periodic Hann (divisor nw): its transform is exactly three 1/T bins, so
     * the main lobe is +-2/T and the lobe shape is the textbook one */
    double w2 = 0.0, kc = 0.5 * (double)(nw - 1);
    for (size_t k = 0; k < nw; k++) {
        double w = 0.5 * (1.0 - cos(2.0 * M_PI * (double)k / (double)nw));
        in[k] = w * (h[i0 + k] - a - b * ((double)k - kc));
        w2 += w * w;
    }
    for (size_t k = nw; k < nfft; k++) in[k] = 0.0;
    fftw_execute(plan);
    fftw_destroy_plan(plan);

    /* one-sided, normalised so that sum(P) = sum((w r)^2) / sum(w^2) */
    double norm = 1.0 / ((double)nfft * w2), total = 0.0;
    for (size_t i = 0; i < nb; i++) {
        double c = (i == 0 || (nfft % 2 == 0 && i == nb - 1)) ? 1.0 : 2.0;
        P[i] = c * norm * (X[i][0] * X[i][0] + X[i][1] * X[i][1]);
        if (i > 0) total += P[i];
    }
    fftw_free(in);
    fftw_free(X);

    double T = (double)nw * dt_s;
    out->i_first = i0;
    out->n_window = nw;
    out->n_fft = nfft;
    out->n_bins = nb;
    out->dt_s = dt_s;
    out->t_window = T;
    out->resolution = 1.0 / T;
    out->df_bin = 1.0 / ((double)nfft * dt_s);
    out->f_min = o.fmin_cycles / T;
    out->mean = a;
    out->slope = b / dt_s;
    out->total_power = total;
    out->power = P;
    out->f_peak = NAN;

    /* highest local maximum at f >= f_min (not at the Nyquist edge, so both
     * neighbours exist); a maximum at the lower edge still falling from DC
     * is trend leakage, not a peak, hence "local" */
    size_t ilo = (size_t)ceil(o.fmin_cycles * (double)o.pad - 1e-9), ip = 0;
    if (ilo < 1) ilo = 1;
    for (size_t i = ilo; i + 1 < nb; i++)
        if (P[i] > 0 && P[i] >= P[i - 1] && P[i] >= P[i + 1] && (ip == 0 || P[i] > P[ip]))
            ip = i;
    if (ip == 0) return CP_OK;

    /* Parabola through ln P: the Hann main lobe is close to a Gaussian near
     * its top, and a Gaussian is exactly a parabola in ln P, so the bias is
     * far below that of a parabola in P (measured in the tests). */
    double d = 0.0;
    if (P[ip - 1] > 0 && P[ip + 1] > 0) {
        double l0 = log(P[ip - 1]), l1 = log(P[ip]), l2 = log(P[ip + 1]);
        double den = l0 - 2.0 * l1 + l2;
        if (den < 0) d = 0.5 * (l0 - l2) / den;
        if (d > 0.5) d = 0.5;
        if (d < -0.5) d = -0.5;
    }
    double fp = ((double)ip + d) * out->df_bin;
    /* the share window is clipped at f_min: below it lies trend leakage,
     * which must count against the share (in the total), never for it */
    double half = o.share_bins * out->resolution, peak = 0.0;
    for (size_t i = ilo; i < nb; i++) {
        double f = (double)i * out->df_bin;
        if (fabs(f - fp) <= half) peak += P[i];
    }
    out->has_peak = 1;
    out->i_peak = ip;
    out->f_peak = fp;
    out->peak_share = total > 0 ? peak / total : 0.0;
    out->peak_amp = sqrt(2.0 * peak);
    return CP_OK;
}

/* ---- classification --------------------------------------------------------- */

/* Half the peak-to-peak of v[0..n) after removing its least-squares line. */
static double detrended_half_range(const double *v, size_t n)
{
    double a, b, lo = INFINITY, hi = -INFINITY, kc = 0.5 * (double)(n - 1);
    fit_line(v, n, &a, &b);
    for (size_t k = 0; k < n; k++) {
        double r = v[k] - a - b * ((double)k - kc);
        if (r < lo) lo = r;
        if (r > hi) hi = r;
    }
    return 0.5 * (hi - lo);
}

/* Extrema of h[0..n) with hysteresis: a running maximum becomes an extremum
 * once h has fallen more than hyst below it (and a minimum likewise), so
 * wiggles smaller than hyst never count. The first sample is never an
 * extremum: a signal that merely starts falling there has not turned. Writes
 * up to n indices into idx, returns the count. */
static size_t find_extrema(const double *h, size_t n, double hyst, size_t *idx)
{
    size_t ne = 0, imx = 0, imn = 0;
    double mx = h[0], mn = h[0];
    int dir = 0; /* +1 rising (looking for a max), -1 falling, 0 unknown */
    for (size_t i = 1; i < n; i++) {
        if (h[i] > mx) { mx = h[i]; imx = i; }
        if (h[i] < mn) { mn = h[i]; imn = i; }
        if (dir >= 0 && h[i] < mx - hyst) {
            if (imx > 0) idx[ne++] = imx;
            dir = -1;
            mn = h[i];
            imn = i;
        } else if (dir <= 0 && h[i] > mn + hyst) {
            if (imn > 0) idx[ne++] = imn;
            dir = +1;
            mx = h[i];
            imx = i;
        }
    }
    return ne;
}

static cp_status check_series(const cp_tip_series *s, cp_msg *msg)
{
    if (!s || !s->t || !s->x || !s->y || !s->z)
        return cp_fail(msg, CP_ERR_PARAM, "classify: tip series or one of t, x, y, z is NULL");
    if (s->n < 8)
        return cp_fail(msg, CP_ERR_PARAM,
                       "classify: n = %zu samples is too short; at least 8 are needed", s->n);
    if (!(s->length > 0) || !isfinite(s->length))
        return cp_fail(msg, CP_ERR_PARAM, "classify: post length L = %g must be positive",
                       s->length);
    for (int k = 0; k < 3; k++) {
        if (!(s->box[k] > 0) || !isfinite(s->box[k]))
            return cp_fail(msg, CP_ERR_PARAM, "classify: chamber size box[%d] = %g must be positive",
                           k, s->box[k]);
        if (!isfinite(s->anchor[k]))
            return cp_fail(msg, CP_ERR_PARAM, "classify: anchor[%d] = %g is not finite", k,
                           s->anchor[k]);
    }
    if (!(s->transient_s >= 0) || !isfinite(s->transient_s))
        return cp_fail(msg, CP_ERR_PARAM, "classify: transient = %g must be >= 0 and finite",
                       s->transient_s);
    const double *arr[4] = {s->t, s->x, s->y, s->z};
    const char *nm[4] = {"t", "x", "y", "z"};
    for (int a = 0; a < 4; a++) {
        size_t bad = first_nonfinite(arr[a], s->n);
        if (bad < s->n)
            return cp_fail(msg, CP_ERR_PARAM, "classify: sample %zu of %zu of %s is %g (not finite)",
                           bad, s->n, nm[a], arr[a][bad]);
    }
    double dt = (s->t[s->n - 1] - s->t[0]) / (double)(s->n - 1);
    if (!(dt > 0))
        return cp_fail(msg, CP_ERR_PARAM, "classify: times must increase (t[0] = %g, t[%zu] = %g)",
                       s->t[0], s->n - 1, s->t[s->n - 1]);
    for (size_t i = 1; i < s->n; i++) {
        double d = s->t[i] - s->t[i - 1];
        if (fabs(d - dt) > 1e-6 * dt)
            return cp_fail(msg, CP_ERR_PARAM,
                           "classify: samples must be uniform: t[%zu] - t[%zu] = %g, mean interval %g",
                           i, i - 1, d, dt);
    }
    return CP_OK;
}

/* Slope of the least-squares line through (k, v[k]), k = 0..n-1 (n >= 2). */
static double index_slope(const double *v, size_t n)
{
    double a, b;
    fit_line(v, n, &a, &b);
    return b;
}

/* Swings: sizes, the whole-window fit decay_fit, and decay_cycle, the factor
 * per cycle fitted against the swing number from the largest swing on. The
 * fit starts at the largest swing so that a motion that grew first and then
 * decayed is judged by its decay; against the swing number (not time) so that
 * no period estimate enters. lp: scratch of ne values. */
static void measure_swings(const double *t, const double *h, const size_t *ext, size_t ne,
                           double L, cp_post_metrics *m, double *lp)
{
    m->n_extrema = ne;
    m->n_swings = ne > 1 ? ne - 1 : 0;
    m->n_cycles = 0.5 * (double)m->n_swings;
    m->decay_fit = m->decay_cycle = NAN;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    size_t kbig = 0;
    for (size_t k = 0; k < m->n_swings; k++) {
        double pp = fabs(h[ext[k + 1]] - h[ext[k]]), amp = 0.5 * pp / L;
        if (amp > m->amp_max) { m->amp_max = amp; kbig = k; }
        if (k == 0) m->amp_first = amp;
        m->amp_last = amp;
        lp[k] = log(pp);
        double tk = 0.5 * (t[ext[k]] + t[ext[k + 1]]) - t[0];
        sx += tk; sy += lp[k]; sxx += tk * tk; sxy += tk * lp[k];
    }
    if (m->n_swings >= 2) {
        double ns = (double)m->n_swings, den = ns * sxx - sx * sx;
        if (den > 0) m->decay_fit = exp((ns * sxy - sx * sy) / den * m->t_window);
    }
    if (m->n_swings - kbig >= 2)
        m->decay_cycle = exp(2.0 * index_slope(lp + kbig, m->n_swings - kbig));
}

/* Onset of the motion: the first sample more than hyst away from the
 * window's first sample (the hysteresis of the extrema, so noise that makes
 * no extremum makes no onset either); 0 if there is none. Not the first
 * extremum: a swing that hangs below a still state turns at the highest
 * noise sample of the still stretch, long before it moves. Kept at least 8
 * samples before the end so that the spectrum from there on exists. */
static size_t onset_index(const double *h, size_t nw, double hyst)
{
    size_t i = 0;
    while (i < nw && fabs(h[i] - h[0]) <= hyst) i++;
    if (i == nw) i = 0;
    return i + 8 > nw ? nw - 8 : i;
}

/* Spectrum of h[i_on..nw): a still stretch before the onset (and the step
 * of the mean when the motion starts) would dilute the peak share of a limit
 * cycle that grew inside the window, so the share is taken where the tip
 * moves. The whole window's share is kept for comparison. */
static cp_status measure_spectrum(const double *h, size_t nw, size_t i_on, double dt,
                                  const double *th, cp_post_metrics *m, cp_msg *msg)
{
    cp_spectrum_opts so = cp_spectrum_defaults();
    so.fmin_cycles = th[CP_TH_FMIN_CYCLES];
    so.share_bins = th[CP_TH_SHARE_BINS];
    cp_spectrum sp;
    CP_TRY(cp_spectrum_compute(h, nw, dt, &so, &sp, msg));
    m->peak_share_window = sp.peak_share;
    cp_spectrum_release(&sp);
    CP_TRY(cp_spectrum_compute(h + i_on, nw - i_on, dt, &so, &sp, msg));
    m->has_peak = sp.has_peak;
    m->f_peak = sp.f_peak;
    m->resolution = sp.resolution;
    m->peak_share = sp.peak_share;
    cp_spectrum_release(&sp);
    return CP_OK;
}

/* Envelope: half the range of h in consecutive windows of np samples, the
 * last one ending at the last sample (the end state matters, so the windows
 * align there; a partial window at the onset side is dropped). One period
 * of a periodic signal spans its full peak-to-peak whatever its harmonics,
 * which the swings between extrema do not. A slow change of the bend (the
 * mean stepping down as a motion starts) adds at most its change across the
 * window to the range, so that change, estimated from the window means
 * (central difference, one-sided at the ends), is taken off. Returns the
 * count (>= 1: a stretch shorter than np is one window). mu: scratch. */
static size_t cycle_envelope(const double *h, size_t n, size_t np, double *env, double *mu)
{
    size_t nc = n / np;
    if (nc == 0) { nc = 1; np = n; }
    for (size_t j = 0; j < nc; j++) {
        const double *w = h + n - (nc - j) * np;
        double lo = w[0], hi = w[0], sum = 0;
        for (size_t k = 0; k < np; k++) { lo = fmin(lo, w[k]); hi = fmax(hi, w[k]); sum += w[k]; }
        env[j] = hi - lo;
        mu[j] = sum / (double)np;
    }
    for (size_t j = 0; nc > 1 && j < nc; j++) {
        size_t a = j > 0 ? j - 1 : 0, b = j + 1 < nc ? j + 1 : nc - 1;
        double change = fabs(mu[b] - mu[a]) / (double)(b - a);
        env[j] = 0.5 * fmax(env[j] - change, 0.0);
    }
    if (nc == 1) env[0] *= 0.5;
    return nc;
}

/* End-state envelope from the onset on: its largest value, the mean over the
 * tail (the last tail_frac of the window, at least tail_cycles periods) and
 * the growth per cycle fitted over the tail. env, mu: scratch of n values. */
static void measure_tail(const double *h, size_t nw, size_t i_on, const double *th, double L,
                         cp_post_metrics *m, double *env, double *mu)
{
    size_t np = (size_t)lround(m->period / m->dt);
    if (np < 2) np = 2;
    size_t nc = cycle_envelope(h + i_on, nw - i_on, np, env, mu);
    long want = lround(th[CP_TH_TAIL_FRAC] * m->t_window / m->period);
    if (want < lround(th[CP_TH_TAIL_CYCLES])) want = lround(th[CP_TH_TAIL_CYCLES]);
    size_t nt = want < 1 ? 1 : (size_t)want;
    if (nt > nc) nt = nc;
    double emax = 0, sum = 0;
    int positive = 1;
    for (size_t j = 0; j < nc; j++) emax = fmax(emax, env[j]);
    for (size_t j = nc - nt; j < nc; j++) {
        sum += env[j];
        positive &= env[j] > 0;
        env[j] = positive ? log(env[j]) : 0; /* ln for the fit below */
    }
    m->n_env = nc;
    m->n_tail = nt;
    m->amp_env_max = emax / L;
    m->amp_tail = sum / (double)nt / L;
    m->sustain = emax > 0 ? m->amp_tail / m->amp_env_max : 0.0;
    m->growth_tail = nt >= 2 && positive ? exp(index_slope(env + nc - nt, nt)) : NAN;
}

/* decay_ratio (reported only): peak-to-peak of the detrended h over one
 * segment at each end of the window. */
static void measure_ratio(const double *h, size_t nw, const double *th, double L,
                          cp_post_metrics *m)
{
    size_t nseg = (size_t)lround(th[CP_TH_SEGMENT] * m->period / m->dt);
    if (nseg < 4) nseg = 4;
    if (nseg > nw / 2) nseg = nw / 2;
    m->segment = (double)nseg * m->dt;
    double a, b, kc = 0.5 * (double)(nw - 1);
    fit_line(h, nw, &a, &b);
    double lo1 = INFINITY, hi1 = -INFINITY, lo2 = INFINITY, hi2 = -INFINITY;
    for (size_t k = 0; k < nseg; k++) {
        double r1 = h[k] - a - b * ((double)k - kc);
        size_t j = nw - nseg + k;
        double r2 = h[j] - a - b * ((double)j - kc);
        lo1 = fmin(lo1, r1); hi1 = fmax(hi1, r1);
        lo2 = fmin(lo2, r2); hi2 = fmax(hi2, r2);
    }
    m->pp_first = (hi1 - lo1) / L;
    m->pp_last = (hi2 - lo2) / L;
    if (m->pp_first > 0) m->decay_ratio = m->pp_last / m->pp_first;
    else m->decay_ratio = m->pp_last > 0 ? INFINITY : 0.0;
}

/* Final stretch: highest tip height, largest side-wall gap, mean bend; drift
 * over the last quarter; lateral amplitude. The lid is not a contact: an
 * upright post of L = 0.875 mm (Fig. 2A(iii)) has its tip 0.14 L below a
 * 1 mm lid and is stable. */
static void measure_end(const cp_tip_series *s, size_t i0, size_t nw, const double *th,
                        cp_post_metrics *m)
{
    const double *x = s->x + i0, *y = s->y + i0, *h = s->z + i0, L = s->length;
    size_t nend = (size_t)ceil(th[CP_TH_END_FRAC] * (double)nw - 1e-9);
    if (nend < 1) nend = 1;
    if (nend > nw) nend = nw;
    double hmax = -INFINITY, gmax = -INFINITY, bend = 0;
    for (size_t k = nw - nend; k < nw; k++) {
        double g = fmin(fmin(x[k], s->box[0] - x[k]), fmin(y[k], s->box[1] - y[k]));
        hmax = fmax(hmax, h[k]);
        gmax = fmax(gmax, g);
        bend += hypot(x[k] - s->anchor[0], y[k] - s->anchor[1]);
    }
    m->h_end = hmax / L;
    m->wall_gap_end = gmax / L;
    m->bend_end = bend / (double)nend / L;
    /* fitted displacement, robust to noise */
    size_t nq = nw / 4 < 2 ? 2 : nw / 4;
    double a, bx, by, bz;
    fit_line(x + nw - nq, nq, &a, &bx);
    fit_line(y + nw - nq, nq, &a, &by);
    fit_line(h + nw - nq, nq, &a, &bz);
    m->drift_end = sqrt(bx * bx + by * by + bz * bz) * (double)(nq - 1) / L;
    m->lateral_amp = fmax(detrended_half_range(x, nw), detrended_half_range(y, nw)) / L;
}

static cp_status check_thresholds(const double *th, cp_msg *msg)
{
    for (int k = 0; k <= CP_TH_LAST_MEASURE; k++)
        if (!(th[k] > 0) || !isfinite(th[k]))
            return cp_fail(msg, CP_ERR_PARAM, "classify: threshold %s = %g must be positive",
                           thresholds[k].name, th[k]);
    if (th[CP_TH_END_FRAC] > 1 || th[CP_TH_TAIL_FRAC] > 1)
        return cp_fail(msg, CP_ERR_PARAM,
                       "classify: thresholds end_frac = %g and tail_frac = %g must be <= 1",
                       th[CP_TH_END_FRAC], th[CP_TH_TAIL_FRAC]);
    return CP_OK;
}

/* Every metric of the window h[0..nw) (t, h: the window's samples). */
static cp_status measure_window(const cp_tip_series *s, size_t i0, size_t nw, const double *th,
                                cp_post_metrics *m, cp_msg *msg)
{
    const double *t = s->t + i0, *h = s->z + i0, L = s->length;
    size_t *ext = malloc(sizeof(size_t) * nw);
    double *tmp = malloc(sizeof(double) * 2 * nw);
    if (!ext || !tmp) {
        free(ext);
        free(tmp);
        return cp_fail(msg, CP_ERR_NOMEM, "classify: no memory for %zu samples", nw);
    }
    size_t ne = find_extrema(h, nw, th[CP_TH_HYST] * L, ext);
    measure_swings(t, h, ext, ne, L, m, tmp);
    size_t i_on = onset_index(h, nw, th[CP_TH_HYST] * L);
    m->t_onset = (double)i_on * m->dt;
    cp_status st = measure_spectrum(h, nw, i_on, m->dt, th, m, msg);
    if (st == CP_OK) {
        if (m->has_peak) m->period = 1.0 / m->f_peak;
        else if (m->n_swings >= 2)
            m->period = 2.0 * (t[ext[ne - 1]] - t[ext[0]]) / (double)m->n_swings;
        else m->period = 0.25 * m->t_window;
        measure_tail(h, nw, i_on, th, L, m, tmp, tmp + nw);
        measure_ratio(h, nw, th, L, m);
        measure_end(s, i0, nw, th, m);
    }
    free(ext);
    free(tmp);
    return st;
}

cp_status cp_classify_post(const cp_tip_series *s, const double *th_in,
                           cp_post_class *out, cp_msg *msg)
{
    if (!out) return cp_fail(msg, CP_ERR_PARAM, "classify: no output struct given");
    memset(out, 0, sizeof *out);
    out->mode = CP_MODE_UNSTABLE;
    out->rule = "error";
    CP_TRY(check_series(s, msg));
    double th[CP_TH_COUNT_];
    if (th_in) memcpy(th, th_in, sizeof th);
    else cp_classify_thresholds_default(th);
    CP_TRY(check_thresholds(th, msg));

    const double dt = (s->t[s->n - 1] - s->t[0]) / (double)(s->n - 1);
    double first = ceil(s->transient_s / dt - 1e-9);
    size_t i0 = first >= (double)s->n ? s->n : (size_t)first, nw = s->n - i0;
    if (nw < 8)
        return cp_fail(msg, CP_ERR_PARAM,
                       "classify: %zu samples remain after the transient of %g "
                       "(series spans %g); at least 8 are needed: shorten the transient",
                       nw, s->transient_s, s->t[s->n - 1] - s->t[0]);
    cp_post_metrics *m = &out->m;
    m->n_window = nw;
    m->dt = dt;
    m->t_window = (double)nw * dt;
    CP_TRY(measure_window(s, i0, nw, th, m, msg));
    cp_classify_metrics(m, th, out);
    return CP_OK;
}

#define REASON(...) snprintf(out->reason, sizeof out->reason, __VA_ARGS__)

/* Rules 1-3: contact, then no motion at all. Returns 1 if one decided. */
static int classify_contact_or_still(const cp_post_metrics *m, const double *th,
                                     cp_post_class *out)
{
    /* The post has collapsed: contact is checked first because a post lying
     * on the floor can still twitch, and that is not an oscillation. */
    if (m->h_end < th[CP_TH_FLOOR]) {
        out->mode = CP_MODE_UNSTABLE;
        out->rule = "floor";
        REASON("tip stays below %.3g L over the final stretch (highest %.3g L): on the floor",
               th[CP_TH_FLOOR], m->h_end);
        return 1;
    }
    if (m->wall_gap_end < th[CP_TH_WALL]) {
        out->mode = CP_MODE_UNSTABLE;
        out->rule = "wall";
        REASON("tip stays within %.3g L of a wall over the final stretch (largest gap %.3g L)",
               th[CP_TH_WALL], m->wall_gap_end);
        return 1;
    }
    if (m->amp_max >= th[CP_TH_STILL_AMP]) return 0;
    if (m->drift_end <= th[CP_TH_DRIFT]) {
        out->mode = CP_MODE_STABLE;
        out->rule = "still";
        REASON("no swing above %.3g L (largest %.3g L, %zu extrema), drift %.3g L <= %.3g L: "
               "stationary", th[CP_TH_STILL_AMP], m->amp_max, m->n_extrema, m->drift_end,
               th[CP_TH_DRIFT]);
    } else {
        out->mode = CP_MODE_UNSTABLE;
        out->rule = "drift";
        REASON("no swing above %.3g L but the tip still drifts %.3g L > %.3g L over the "
               "last quarter: not settled", th[CP_TH_STILL_AMP], m->drift_end, th[CP_TH_DRIFT]);
    }
    return 1;
}

/* Rule 5: the swings last to the end of the window. */
static void classify_sustained(const cp_post_metrics *m, const double *th, cp_post_class *out)
{
    if (m->n_cycles < th[CP_TH_OSC_CYCLES]) {
        out->mode = CP_MODE_DAMPED;
        out->rule = "few-cycles";
        REASON("swings last to the end (tail %.3g L = %.3g of the largest, >= %.3g) but only "
               "%.3g cycles < %.3g: not enough to call sustained", m->amp_tail, m->sustain,
               th[CP_TH_SUSTAIN], m->n_cycles, th[CP_TH_OSC_CYCLES]);
    } else if (m->peak_share >= th[CP_TH_OSC_SHARE]) {
        out->mode = CP_MODE_OSCILLATORY;
        out->rule = "sustained";
        REASON("%.3g cycles from %.3g s on, tail %.3g L = %.3g of the largest (>= %.3g), "
               "growth %.3g/cycle, peak share %.3g >= %.3g at %.4g (resolution %.2g)",
               m->n_cycles, m->t_onset, m->amp_tail, m->sustain, th[CP_TH_SUSTAIN],
               m->growth_tail, m->peak_share, th[CP_TH_OSC_SHARE], m->f_peak, m->resolution);
    } else {
        out->mode = CP_MODE_UNSTABLE;
        out->rule = "irregular";
        REASON("swings last to the end (tail %.3g of the largest) without a dominant "
               "frequency: peak share %.3g < %.3g", m->sustain, m->peak_share,
               th[CP_TH_OSC_SHARE]);
    }
}

void cp_classify_metrics(const cp_post_metrics *m, const double *th_in, cp_post_class *out)
{
    double th[CP_TH_COUNT_];
    if (th_in) memcpy(th, th_in, sizeof th);
    else cp_classify_thresholds_default(th);
    if (&out->m != m) out->m = *m;
    if (classify_contact_or_still(m, th, out)) return;

    /* The end state decides: still swinging at the end (the tail envelope
     * above still_amp) and growing there, or lasting, or not. */
    int moving = m->amp_tail >= th[CP_TH_STILL_AMP];
    if (moving && m->growth_tail > th[CP_TH_GROW]) {
        out->mode = CP_MODE_UNSTABLE;
        out->rule = "growing";
        REASON("swings still grow at the end: %.3g per cycle > %.3g over the last %zu cycles "
               "(tail %.3g L)", m->growth_tail, th[CP_TH_GROW], m->n_tail, m->amp_tail);
        return;
    }
    if (moving && m->sustain >= th[CP_TH_SUSTAIN]) {
        classify_sustained(m, th, out);
        return;
    }
    if (m->n_swings >= th[CP_TH_DAMPED_SWINGS] && m->decay_cycle >= th[CP_TH_DAMPED_DECAY]) {
        out->mode = CP_MODE_DAMPED;
        out->rule = "decaying";
        REASON("swings decay: %zu swings >= %.3g, %.3g per cycle >= %.3g, tail %.3g of the "
               "largest %.3g L", m->n_swings, th[CP_TH_DAMPED_SWINGS], m->decay_cycle,
               th[CP_TH_DAMPED_DECAY], m->sustain, m->amp_max);
        return;
    }
    out->mode = CP_MODE_HIGHLY_DAMPED;
    out->rule = "fast-decay";
    REASON("swings die out: %zu swings (damped needs >= %.3g), %.3g per cycle (needs >= %.3g), "
           "largest %.3g L, tail %.3g of it", m->n_swings, th[CP_TH_DAMPED_SWINGS],
           m->decay_cycle, th[CP_TH_DAMPED_DECAY], m->amp_max, m->sustain);
}
