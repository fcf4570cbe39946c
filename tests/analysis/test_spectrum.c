/* test_spectrum.c — cp_spectrum_compute on synthetic tip heights.
 *
 * The paper's case: f = 1.2 mHz sampled every 10 s for 4 h (n = 1440). The
 * resolution of a window of length T is 1/T; the brief's bound is
 * |f_est - f| <= 0.5/T (half a bin: the peak is at least in the right bin).
 * For clean signals we also assert the bias the estimator actually reaches
 * (Hann + parabola on ln P), with the measured value printed beside it. */
#include "cp_test.h"
#include "analysis.h"
#include "synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DT 10.0
#define N 1440 /* 4 h */

/* h(t) = h0 + trend t + A e^{-t/tau} sin(2 pi f t + phi) + sigma noise */
static void make(double *h, size_t n, double f, double amp, double tau, double phi,
                 double trend, double sigma, uint64_t seed)
{
    synth_rng r = {seed};
    for (size_t i = 0; i < n; i++) {
        double t = (double)i * DT;
        double env = tau > 0 ? exp(-t / tau) : 1.0;
        h[i] = 0.5 + trend * t + amp * env * sin(2.0 * M_PI * f * t + phi) +
               sigma * synth_gauss(&r);
    }
}

static double est_err_bins(const double *h, size_t n, double f, const cp_spectrum_opts *o,
                           double *share)
{
    cp_spectrum s;
    cp_msg m = {{0}};
    cp_status st = cp_spectrum_compute(h, n, DT, o, &s, &m);
    if (st != CP_OK || !s.has_peak) {
        cp_check_ok(st, &m, "spectrum");
        cp_spectrum_release(&s);
        return INFINITY;
    }
    double e = (s.f_peak - f) * s.t_window;
    if (share) *share = s.peak_share;
    cp_spectrum_release(&s);
    return e;
}

int main(void)
{
    double *h = malloc(sizeof(double) * N);
    cp_msg m = {{0}};
    cp_spectrum s;
    cp_spectrum_opts o = cp_spectrum_defaults();

    /* 1. the paper's case: damped sine (tau = 2 h), 0.3 % noise, a linear
     * trend of 0.5 amplitude per 4 h, a 10 min transient skipped */
    make(h, N, 1.2e-3, 0.1, 7200.0, 0.3, 0.05 / 14400.0, 0.002, 1);
    o.skip_s = 600.0;
    if (cp_check_ok(cp_spectrum_compute(h, N, DT, &o, &s, &m), &m, "damped sine 1.2 mHz")) {
        cp_check(s.n_window == N - 60 && s.i_first == 60,
                 "transient of 600 s skips 60 samples (n_window %zu, i_first %zu)", s.n_window,
                 s.i_first);
        cp_check_rel(s.resolution, 1.0 / ((N - 60) * DT), 1e-12, "resolution = 1/T");
        cp_check(s.n_fft == 4 * s.n_window, "default zero padding x4 (n_fft %zu)", s.n_fft);
        cp_check(s.has_peak, "a peak is found");
        cp_check_abs(s.f_peak, 1.2e-3, 0.5 * s.resolution, "f_peak within 0.5/T (brief's bound)");
        /* decay broadens the line symmetrically, so the bias stays small:
         * 0.1/T is 5x the clean-sine bias measured below */
        cp_check_abs(s.f_peak, 1.2e-3, 0.1 * s.resolution, "f_peak within 0.1/T");
        cp_check_rel(s.slope, 0.05 / 14400.0, 0.3, "fitted trend slope ~ the imposed one "
                     "(30 %: the decaying sine tilts the fit)");
        cp_check_range(s.peak_share, 0.6, 1.0, "damped sine: peak share (tau = 1.2 T)");
    }
    cp_spectrum_release(&s);

    /* 2. off-bin frequencies, pure and noisy, with and without padding. The
     * bias of a ln P parabola under Hann is bounded by its value halfway
     * between bins; measured below at pad 1 and pad 4. */
    const double fs[] = {0.83e-3, 1.0e-3, 1.2e-3, 1.337e-3, 1.61e-3, 2.26e-3, 4.9e-3};
    double worst1 = 0, worst4 = 0, worst_noisy = 0, min_share = 1;
    for (size_t k = 0; k < sizeof fs / sizeof fs[0]; k++) {
        cp_spectrum_opts o1 = cp_spectrum_defaults(), o4 = cp_spectrum_defaults();
        o1.pad = 1;
        make(h, N, fs[k], 0.1, 0, 1.0 + (double)k, 0, 0, 7);
        double sh = 0;
        worst1 = fmax(worst1, fabs(est_err_bins(h, N, fs[k], &o1, NULL)));
        worst4 = fmax(worst4, fabs(est_err_bins(h, N, fs[k], &o4, &sh)));
        min_share = fmin(min_share, sh);
        make(h, N, fs[k], 0.1, 0, 1.0 + (double)k, 1e-6, 0.01, 100 + k);
        worst_noisy = fmax(worst_noisy, fabs(est_err_bins(h, N, fs[k], &o4, NULL)));
    }
    /* sweep the offset within one bin for the worst case */
    for (int j = 0; j <= 10; j++) {
        double f = (17.0 + 0.1 * j) / (N * DT);
        cp_spectrum_opts o1 = cp_spectrum_defaults(), o4 = cp_spectrum_defaults();
        o1.pad = 1;
        make(h, N, f, 0.1, 0, 0.7, 0, 0, 7);
        worst1 = fmax(worst1, fabs(est_err_bins(h, N, f, &o1, NULL)));
        worst4 = fmax(worst4, fabs(est_err_bins(h, N, f, &o4, NULL)));
    }
    printf("INFO  worst |f_est - f| T: pure sine pad 1 %.4f, pad 4 %.4f; noisy (10 %%) pad 4 %.4f\n",
           worst1, worst4, worst_noisy);
    cp_check(worst1 <= 0.5, "pure sines, no padding: |err| %.4f/T <= 0.5/T", worst1);
    cp_check(worst4 <= 0.5, "pure sines, pad 4: |err| %.4f/T <= 0.5/T", worst4);
    cp_check(worst_noisy <= 0.5, "noisy sines, pad 4: |err| %.4f/T <= 0.5/T", worst_noisy);
    /* measured (gcc, x86-64): 0.016/T without padding, 0.0002/T with pad 4
     * (the lobe is sampled 4x finer, where it is closer to a parabola in
     * ln P); 0.007/T with 10 % noise. Bounds: about twice those. */
    cp_check(worst1 <= 0.03, "pure sines, no padding: bias %.4f/T <= 0.03/T", worst1);
    cp_check(worst4 <= 0.001, "pure sines, pad 4: bias %.4f/T <= 0.001/T", worst4);
    cp_check(worst_noisy <= 0.02, "noisy sines, pad 4: |err| %.4f/T <= 0.02/T", worst_noisy);
    cp_check(min_share > 0.9, "pure sines: peak share %.4f > 0.9", min_share);

    /* 3. normalisation (Parseval): a sine of amplitude A carries A^2/2; the
     * Hann-weighted mean square differs from A^2/2 by O(1/cycles) */
    make(h, N, 1.2e-3, 0.1, 0, 0.4, 0, 0, 1);
    if (cp_check_ok(cp_spectrum_compute(h, N, DT, NULL, &s, &m), &m, "pure sine, defaults")) {
        double sum = s.power[0] + s.total_power;
        cp_check_rel(sum, 0.5 * 0.1 * 0.1, 0.02, "sum of power = A^2/2 (2 %)");
        cp_check_rel(s.peak_amp, 0.1, 0.02, "peak amplitude = A (2 %)");
        /* the least-squares line of a sine with a fractional cycle count is
         * off by up to ~A/(pi cycles) = 0.002 here */
        cp_check_abs(s.mean, 0.5, 0.003, "removed mean");
        cp_check_rel(s.df_bin * 4, s.resolution, 1e-12, "bin spacing = resolution / pad");
    }
    cp_spectrum_release(&s);

    /* 4. a trend alone has no peak above fmin: a parabolic drift (what a
     * linear detrend leaves behind) falls monotonically from DC */
    for (size_t i = 0; i < N; i++) {
        double u = (double)i / N;
        h[i] = 0.5 + 0.1 * u * u;
    }
    if (cp_check_ok(cp_spectrum_compute(h, N, DT, NULL, &s, &m), &m, "parabolic drift")) {
        /* a side lobe may be a local maximum, but it carries little power */
        cp_check(!s.has_peak || s.peak_share < 0.05,
                 "drift: no dominant peak (has_peak %d, share %.3g < 0.05)", s.has_peak,
                 s.peak_share);
    }
    cp_spectrum_release(&s);

    /* 5. degenerate input: clear errors, nothing allocated */
    cp_check_error(cp_spectrum_compute(h, 7, DT, NULL, &s, &m), CP_ERR_PARAM, &m,
                   "at least 8", "n = 7 rejected");
    cp_check(s.power == NULL, "no memory held after an error");
    cp_check_error(cp_spectrum_compute(h, 0, DT, NULL, &s, &m), CP_ERR_PARAM, &m,
                   "at least 8", "n = 0 rejected");
    cp_check_error(cp_spectrum_compute(NULL, N, DT, NULL, &s, &m), CP_ERR_PARAM, &m,
                   "NULL", "NULL signal rejected");
    cp_check_error(cp_spectrum_compute(h, N, 0.0, NULL, &s, &m), CP_ERR_PARAM, &m,
                   "dt = 0", "dt = 0 rejected");
    cp_check_error(cp_spectrum_compute(h, N, NAN, NULL, &s, &m), CP_ERR_PARAM, &m,
                   "dt = nan", "dt = NaN rejected");
    h[100] = NAN;
    cp_check_error(cp_spectrum_compute(h, N, DT, NULL, &s, &m), CP_ERR_PARAM, &m,
                   "sample 100", "NaN sample rejected, index named");
    h[100] = INFINITY;
    cp_check_error(cp_spectrum_compute(h, N, DT, NULL, &s, &m), CP_ERR_PARAM, &m,
                   "not finite", "Inf sample rejected");
    h[100] = 0.5;
    o = cp_spectrum_defaults();
    o.skip_s = N * DT;
    cp_check_error(cp_spectrum_compute(h, N, DT, &o, &s, &m), CP_ERR_PARAM, &m,
                   "0 samples remain", "transient = whole signal: zero-length window");
    o.skip_s = (N - 5) * DT;
    cp_check_error(cp_spectrum_compute(h, N, DT, &o, &s, &m), CP_ERR_PARAM, &m,
                   "5 samples remain", "transient leaves 5 samples");
    o.skip_s = -1;
    cp_check_error(cp_spectrum_compute(h, N, DT, &o, &s, &m), CP_ERR_PARAM, &m,
                   "skip_s", "negative transient rejected");
    o = cp_spectrum_defaults();
    o.pad = 0;
    cp_check_error(cp_spectrum_compute(h, N, DT, &o, &s, &m), CP_ERR_PARAM, &m, "pad = 0",
                   "pad = 0 rejected");
    cp_check(cp_spectrum_compute(h, N, DT, NULL, NULL, &m) == CP_ERR_PARAM,
             "NULL output rejected");
    /* the smallest valid window works */
    o = cp_spectrum_defaults();
    make(h, 8, 0.02, 0.1, 0, 0, 0, 0, 1);
    cp_check_ok(cp_spectrum_compute(h, 8, DT, &o, &s, &m), &m, "n = 8 is accepted");
    cp_spectrum_release(&s);
    cp_spectrum_release(&s); /* twice is safe */

    free(h);
    return cp_test_finish();
}
