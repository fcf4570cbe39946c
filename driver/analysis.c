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
        "measure: envelope segments at the start and end of the window are segment periods long"},
    [CP_TH_END_FRAC] = {"end_frac", 0.1,
        "measure: the final stretch (floor/wall contact, bend) is the last end_frac of the window"},
    [CP_TH_FLOOR] = {"floor", 0.25,
        "rule: unstable if the tip stays below floor*L over the final stretch (collapsed onto the floor)"},
    [CP_TH_WALL] = {"wall", 0.2,
        "rule: unstable if the tip stays within wall*L of a side wall over the final stretch"},
    [CP_TH_STILL_AMP] = {"still_amp", 0.01,
        "rule: no swing with half peak-to-peak above still_amp*L means no sustained motion"},
    [CP_TH_DRIFT] = {"drift", 0.02,
        "rule: a still tip is stable if it moves less than drift*L over the last quarter, else unstable"},
    [CP_TH_GROW] = {"grow", 2,
        "rule: unstable if the decay ratio exceeds grow (the motion grows)"},
    [CP_TH_OSC_RATIO] = {"osc_ratio", 0.7,
        "rule: a decay ratio >= osc_ratio is sustained motion"},
    [CP_TH_OSC_CYCLES] = {"osc_cycles", 3,
        "rule: sustained motion with >= osc_cycles cycles in the window can be oscillatory (fewer: damped)"},
    [CP_TH_OSC_SHARE] = {"osc_share", 0.5,
        "rule: sustained motion is oscillatory if its peak share >= osc_share, else unstable (irregular)"},
    [CP_TH_DAMPED_RATIO] = {"damped_ratio", 0.2,
        "rule: decaying motion is damped if its decay ratio >= damped_ratio, else highly damped"},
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
    for (int k = 0; k <= CP_TH_END_FRAC; k++)
        if (!(th[k] > 0) || !isfinite(th[k]))
            return cp_fail(msg, CP_ERR_PARAM, "classify: threshold %s = %g must be positive",
                           thresholds[k].name, th[k]);
    if (th[CP_TH_END_FRAC] > 1)
        return cp_fail(msg, CP_ERR_PARAM, "classify: threshold end_frac = %g must be <= 1",
                       th[CP_TH_END_FRAC]);

    const double L = s->length, dt = (s->t[s->n - 1] - s->t[0]) / (double)(s->n - 1);
    double first = ceil(s->transient_s / dt - 1e-9);
    size_t i0 = first >= (double)s->n ? s->n : (size_t)first, nw = s->n - i0;
    if (nw < 8)
        return cp_fail(msg, CP_ERR_PARAM,
                       "classify: %zu samples remain after the transient of %g "
                       "(series spans %g); at least 8 are needed: shorten the transient",
                       nw, s->transient_s, s->t[s->n - 1] - s->t[0]);
    const double *t = s->t + i0, *x = s->x + i0, *y = s->y + i0, *h = s->z + i0;
    cp_post_metrics *m = &out->m;
    m->n_window = nw;
    m->dt = dt;
    m->t_window = (double)nw * dt;
    const double T = m->t_window;

    /* spectrum of h over the window */
    cp_spectrum_opts so = cp_spectrum_defaults();
    so.fmin_cycles = th[CP_TH_FMIN_CYCLES];
    so.share_bins = th[CP_TH_SHARE_BINS];
    cp_spectrum sp;
    CP_TRY(cp_spectrum_compute(h, nw, dt, &so, &sp, msg));
    m->has_peak = sp.has_peak;
    m->f_peak = sp.f_peak;
    m->resolution = sp.resolution;
    m->peak_share = sp.peak_share;
    cp_spectrum_release(&sp);

    /* extrema and swings */
    size_t *ext = malloc(sizeof(size_t) * nw);
    if (!ext) return cp_fail(msg, CP_ERR_NOMEM, "classify: no memory for %zu extrema", nw);
    size_t ne = find_extrema(h, nw, th[CP_TH_HYST] * L, ext);
    m->n_extrema = ne;
    m->n_swings = ne > 1 ? ne - 1 : 0;
    m->n_cycles = 0.5 * (double)m->n_swings;
    m->decay_fit = NAN;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t k = 0; k + 1 < ne; k++) {
        double pp = fabs(h[ext[k + 1]] - h[ext[k]]);
        double amp = 0.5 * pp / L;
        if (amp > m->amp_max) m->amp_max = amp;
        if (k == 0) m->amp_first = amp;
        m->amp_last = amp;
        double tk = 0.5 * (t[ext[k]] + t[ext[k + 1]]) - t[0], lk = log(pp);
        sx += tk; sy += lk; sxx += tk * tk; sxy += tk * lk;
    }
    if (m->n_swings >= 2) {
        double ns = (double)m->n_swings, den = ns * sxx - sx * sx;
        if (den > 0) m->decay_fit = exp((ns * sxy - sx * sy) / den * T);
    }

    /* envelope: peak-to-peak of the detrended h over one segment at each end */
    if (m->has_peak) m->period = 1.0 / m->f_peak;
    else if (m->n_swings >= 2)
        m->period = 2.0 * (t[ext[ne - 1]] - t[ext[0]]) / (double)m->n_swings;
    else m->period = 0.25 * T;
    free(ext);
    size_t nseg = (size_t)lround(th[CP_TH_SEGMENT] * m->period / dt);
    if (nseg < 4) nseg = 4;
    if (nseg > nw / 2) nseg = nw / 2;
    m->segment = (double)nseg * dt;
    {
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

    /* final stretch: highest tip height, largest side-wall gap, mean bend.
     * The lid is not a contact: an upright post of L = 0.875 mm (Fig. 2A(iii))
     * has its tip 0.14 L below a 1 mm lid and is stable. */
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

    /* drift over the last quarter: fitted displacement, robust to noise */
    size_t nq = nw / 4 < 2 ? 2 : nw / 4;
    double a, bx, by, bz;
    fit_line(x + nw - nq, nq, &a, &bx);
    fit_line(y + nw - nq, nq, &a, &by);
    fit_line(h + nw - nq, nq, &a, &bz);
    m->drift_end = sqrt(bx * bx + by * by + bz * bz) * (double)(nq - 1) / L;
    m->lateral_amp = fmax(detrended_half_range(x, nw), detrended_half_range(y, nw)) / L;

    cp_classify_metrics(m, th, out);
    return CP_OK;
}

#define REASON(...) snprintf(out->reason, sizeof out->reason, __VA_ARGS__)

void cp_classify_metrics(const cp_post_metrics *m, const double *th_in, cp_post_class *out)
{
    double th[CP_TH_COUNT_];
    if (th_in) memcpy(th, th_in, sizeof th);
    else cp_classify_thresholds_default(th);
    if (&out->m != m) out->m = *m;

    /* The post has collapsed: contact is checked first because a post lying
     * on the floor can still twitch, and that is not an oscillation. */
    if (m->h_end < th[CP_TH_FLOOR]) {
        out->mode = CP_MODE_UNSTABLE;
        out->rule = "floor";
        REASON("tip stays below %.3g L over the final stretch (highest %.3g L): on the floor",
               th[CP_TH_FLOOR], m->h_end);
        return;
    }
    if (m->wall_gap_end < th[CP_TH_WALL]) {
        out->mode = CP_MODE_UNSTABLE;
        out->rule = "wall";
        REASON("tip stays within %.3g L of a wall over the final stretch (largest gap %.3g L)",
               th[CP_TH_WALL], m->wall_gap_end);
        return;
    }
    if (m->amp_max < th[CP_TH_STILL_AMP]) {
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
        return;
    }
    if (m->decay_ratio > th[CP_TH_GROW]) {
        out->mode = CP_MODE_UNSTABLE;
        out->rule = "growing";
        REASON("swings grow: decay ratio %.3g > %.3g", m->decay_ratio, th[CP_TH_GROW]);
        return;
    }
    if (m->decay_ratio >= th[CP_TH_OSC_RATIO]) {
        if (m->n_cycles < th[CP_TH_OSC_CYCLES]) {
            out->mode = CP_MODE_DAMPED;
            out->rule = "few-cycles";
            REASON("decay ratio %.3g >= %.3g but only %.3g cycles < %.3g in the window: "
                   "not enough to call sustained", m->decay_ratio, th[CP_TH_OSC_RATIO],
                   m->n_cycles, th[CP_TH_OSC_CYCLES]);
        } else if (m->peak_share >= th[CP_TH_OSC_SHARE]) {
            out->mode = CP_MODE_OSCILLATORY;
            out->rule = "sustained";
            REASON("%.3g cycles, decay ratio %.3g >= %.3g, peak share %.3g >= %.3g at %.4g "
                   "(resolution %.2g)", m->n_cycles, m->decay_ratio, th[CP_TH_OSC_RATIO],
                   m->peak_share, th[CP_TH_OSC_SHARE], m->f_peak, m->resolution);
        } else {
            out->mode = CP_MODE_UNSTABLE;
            out->rule = "irregular";
            REASON("sustained motion (decay ratio %.3g) without a dominant frequency: "
                   "peak share %.3g < %.3g", m->decay_ratio, m->peak_share, th[CP_TH_OSC_SHARE]);
        }
        return;
    }
    if (m->decay_ratio >= th[CP_TH_DAMPED_RATIO]) {
        out->mode = CP_MODE_DAMPED;
        out->rule = "decaying";
        REASON("swings decay: decay ratio %.3g in [%.3g, %.3g), largest swing %.3g L",
               m->decay_ratio, th[CP_TH_DAMPED_RATIO], th[CP_TH_OSC_RATIO], m->amp_max);
        return;
    }
    out->mode = CP_MODE_HIGHLY_DAMPED;
    out->rule = "fast-decay";
    REASON("swings die out: decay ratio %.3g < %.3g after a largest swing of %.3g L "
           "(%zu swings)", m->decay_ratio, th[CP_TH_DAMPED_RATIO], m->amp_max, m->n_swings);
}
