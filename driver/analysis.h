/* analysis.h — oscillation spectra of a post's tip height and classification
 * of its motion into the paper's five classes (stable, damped, highly damped,
 * oscillatory, unstable). No I/O: results come back in structs; errors as a
 * cp_status with a sentence in the cp_msg.
 *
 * Coordinates as in scenario.h: the chamber spans [0, Lx] x [0, Ly] x [0, Lz],
 * the floor is z = 0, so the tip height h(t) is the tip's z. Any consistent
 * length and time units work (SI in the driver); every length metric is
 * returned relative to the post length L.
 *
 * Thread safety: cp_spectrum_compute creates an FFTW plan, and FFTW's planner
 * is not thread-safe; call it from one thread at a time.
 * The rules and their numbers are explained in driver/CLASSIFY.md.
 */
#ifndef CP_ANALYSIS_H
#define CP_ANALYSIS_H

#include "cp_common.h"

#include <stddef.h>

/* ---- spectra ------------------------------------------------------------ */

typedef struct {
    double skip_s;      /* transient skipped at the start of the signal [s]   */
    int pad;            /* zero padding: n_fft = pad * n_window (1 = none).
                           Padding interpolates the spectrum between the
                           1/T bins (smaller picket-fence and peak-fit bias);
                           it does not improve the resolution 1/T.           */
    double fmin_cycles; /* peaks are searched at f >= fmin_cycles / T only   */
    double share_bins;  /* peak share counts +-share_bins resolution bins    */
} cp_spectrum_opts;

/* Defaults: skip 0, pad 4, and fmin_cycles, share_bins from the thresholds
 * table (2 and 2, the half-width of the Hann main lobe in 1/T bins). */
cp_spectrum_opts cp_spectrum_defaults(void);

typedef struct {
    size_t i_first;     /* first sample analysed (after the transient)       */
    size_t n_window;    /* samples analysed                                  */
    size_t n_fft;       /* transform length (pad * n_window)                 */
    size_t n_bins;      /* one-sided bins, n_fft/2 + 1; bin i is f = i df_bin */
    double dt_s;        /* sample interval                                   */
    double t_window;    /* T = n_window dt                                   */
    double resolution;  /* 1/T: two peaks closer than this are not resolved  */
    double df_bin;      /* bin spacing 1/(n_fft dt) = resolution / pad       */
    double f_min;       /* lowest frequency searched for a peak              */
    double mean, slope; /* trend removed: h ~ mean + slope (t - t_mid)       */
    int has_peak;       /* 0: no local maximum at f >= f_min (e.g. pure drift) */
    size_t i_peak;      /* bin of the highest local maximum at f >= f_min    */
    double f_peak;      /* its frequency, refined by a log-power parabola    */
    double peak_share;  /* power within +-share_bins/T of f_peak (and at
                           f >= f_min) over the non-DC power total_power   */
    double peak_amp;    /* amplitude of the sine carrying that power         */
    double total_power; /* sum of power[1..n_bins-1] (non-DC)                */
    double *power;      /* n_bins values, owned; cp_spectrum_release frees.
                           Power per bin in signal units squared, normalised
                           so that all bins sum to the Hann-weighted mean
                           square of the detrended signal (Parseval): a sine
                           of amplitude A gives ~A^2/2 in total.             */
} cp_spectrum;

/* Spectrum of a uniformly sampled signal h[0..n) (interval dt_s), skipping
 * opt->skip_s seconds (opt NULL = defaults). Steps: remove the least-squares
 * line over the window, apply a periodic Hann window, zero-pad, FFTW r2c,
 * one-sided power. Dominant frequency: the highest local maximum of the power
 * at f >= fmin_cycles/T (below that lies the Hann main lobe of DC, where a
 * residual non-linear trend concentrates), refined by fitting a parabola to
 * ln(power) at the peak bin and its two neighbours.
 * Errors (CP_ERR_PARAM): h or out NULL, n < 8, dt_s <= 0 or not finite, a
 * non-finite sample, fewer than 8 samples after the transient, bad options;
 * CP_ERR_NOMEM. On error *out holds no memory. */
cp_status cp_spectrum_compute(const double *h, size_t n, double dt_s,
                              const cp_spectrum_opts *opt, cp_spectrum *out,
                              cp_msg *msg);

/* Free the power array and zero the struct (safe on a zeroed struct). */
void cp_spectrum_release(cp_spectrum *s);

/* ---- classification ----------------------------------------------------- */

typedef enum {
    CP_MODE_STABLE = 0,
    CP_MODE_DAMPED,
    CP_MODE_HIGHLY_DAMPED,
    CP_MODE_OSCILLATORY,
    CP_MODE_UNSTABLE,
    CP_MODE_COUNT_
} cp_mode;

/* "stable", "damped", "highly damped", "oscillatory", "unstable". */
const char *cp_mode_name(cp_mode m);

/* The thresholds, in the order of the table (index = id). "measure" entries
 * set how metrics are measured; "rule" entries are the decision thresholds. */
typedef enum {
    CP_TH_HYST = 0,     /* measure: extremum hysteresis / L                 */
    CP_TH_FMIN_CYCLES,  /* measure: lowest peak frequency, cycles per window */
    CP_TH_SHARE_BINS,   /* measure: peak share half-width, 1/T bins          */
    CP_TH_SEGMENT,      /* measure: decay_ratio segment length, periods      */
    CP_TH_END_FRAC,     /* measure: final stretch, fraction of the window    */
    CP_TH_TAIL_FRAC,    /* measure: tail (end-state envelope), window fraction */
    CP_TH_TAIL_CYCLES,  /* measure: ... but at least this many periods       */
    CP_TH_FLOOR,        /* rule: tip on the floor, h / L below               */
    CP_TH_WALL,         /* rule: tip at a wall, gap / L below                */
    CP_TH_STILL_AMP,    /* rule: no swing larger than this / L -> still      */
    CP_TH_DRIFT,        /* rule: still but drifting more than this / L       */
    CP_TH_GROW,         /* rule: tail envelope growth per cycle above -> growing */
    CP_TH_SUSTAIN,      /* rule: tail envelope / largest at least -> sustained */
    CP_TH_OSC_CYCLES,   /* rule: cycles at least -> may be oscillatory       */
    CP_TH_OSC_SHARE,    /* rule: peak share at least -> periodic             */
    CP_TH_DAMPED_SWINGS,/* rule: decaying with at least this many swings ... */
    CP_TH_DAMPED_DECAY, /* rule: ... and a decay per cycle at least -> damped */
    CP_TH_COUNT_
} cp_threshold_id;

/* The last "measure" entry: ids up to it set how metrics are measured. */
#define CP_TH_LAST_MEASURE CP_TH_TAIL_CYCLES

typedef struct {
    const char *name;    /* short key, as in CLASSIFY.md                     */
    double value;        /* the default                                      */
    const char *meaning; /* one line; starts with "measure:" or "rule:"      */
} cp_threshold;

/* The one table of default thresholds, CP_TH_COUNT_ entries, indexed by
 * cp_threshold_id. */
const cp_threshold *cp_classify_thresholds(void);

/* Copy the default values into th[CP_TH_COUNT_] (to edit and re-classify). */
void cp_classify_thresholds_default(double th[CP_TH_COUNT_]);

/* Write the table as Markdown ("| name | value | meaning |" + one row per
 * entry, '\n' line ends) into buf (cap bytes, always terminated if cap > 0).
 * Returns the length the full text needs, like snprintf. */
size_t cp_classify_thresholds_markdown(char *buf, size_t cap);

/* A tip trajectory: n samples at uniformly spaced times t (any origin). */
typedef struct {
    const double *t, *x, *y, *z; /* n values each; z is the tip height h    */
    size_t n;
    double length;      /* post length L (> 0)                               */
    double anchor[3];   /* position of the post's base (x0, y0, d)           */
    double box[3];      /* chamber size Lx, Ly, Lz; walls at 0 and box[k]    */
    double transient_s; /* skipped from t[0] on                              */
} cp_tip_series;

/* Metrics measured over the analysis window (after the transient). Lengths
 * are relative to L; times in the units of t, from the window's start.
 * The rules judge the END state: the tail metrics (amp_tail, sustain,
 * growth_tail) and the spectrum of the part where the tip moves decide;
 * decay_ratio and decay_fit compare the whole window and are reported only. */
typedef struct {
    size_t n_window;    /* samples in the window                             */
    double t_window;    /* window length n_window dt                         */
    double dt;          /* sample interval                                   */
    size_t n_extrema;   /* extrema of h confirmed by a reversal > hyst L;
                           the window's first sample is never one            */
    size_t n_swings;    /* half-cycles between successive extrema            */
    double n_cycles;    /* n_swings / 2                                      */
    double amp_max;     /* largest swing, half its peak-to-peak, / L (0 if none) */
    double amp_first;   /* first swing, same measure (0 if none)             */
    double amp_last;    /* last swing, same measure (0 if none)              */
    double decay_fit;   /* exp(lambda T) from a least-squares fit of
                           ln(peak-to-peak) of the swings vs time; NAN if < 2 */
    double decay_cycle; /* amplitude factor per cycle (two swings) from a
                           least-squares fit of ln(peak-to-peak) against the
                           swing number, from the largest swing to the last;
                           NAN if fewer than 2 swings there                   */
    double t_onset;     /* motion onset: first time h is more than hyst L away
                           from its value at the window's start (0 if never) */
    double period;      /* 1/f_peak, else from the swings, else T/4          */
    size_t n_env;       /* one-period envelope windows from the onset on      */
    size_t n_tail;      /* of which in the tail (the last ones)              */
    double amp_env_max; /* largest half range of h in an envelope window / L */
    double amp_tail;    /* mean half range over the tail's windows / L       */
    double sustain;     /* amp_tail / amp_env_max (0 if no motion)           */
    double growth_tail; /* envelope factor per cycle over the tail (least-
                           squares fit of ln range); NAN if n_tail < 2        */
    double segment;     /* decay_ratio segment length (time)                 */
    double pp_first;    /* peak-to-peak of detrended h, first segment, / L   */
    double pp_last;     /* the same over the last segment, / L               */
    double decay_ratio; /* pp_last / pp_first (INF if pp_first = 0 < pp_last,
                           0 if both are 0); reported, not used by the rules */
    int has_peak;       /* spectrum from the onset on had a peak at f >= fmin */
    double f_peak;      /* dominant frequency of h from the onset on (NAN if none) */
    double resolution;  /* 1/(T - t_onset)                                   */
    double peak_share;  /* spectral peak share of h from the onset on (0 if no peak) */
    double peak_share_window; /* the same over the whole window (reported)   */
    double h_end;       /* highest tip height over the final stretch / L     */
    double wall_gap_end;/* over the final stretch, the largest distance of the
                           tip to its nearest side wall (not the lid), / L   */
    double drift_end;   /* |tip displacement| over the last quarter of the
                           window from a least-squares line per axis, / L    */
    double bend_end;    /* mean lateral tip offset from the anchor over the
                           final stretch / L                                 */
    double lateral_amp; /* half peak-to-peak of detrended x and y (larger) / L */
} cp_post_metrics;

typedef struct {
    cp_mode mode;
    const char *rule;   /* which rule fired: "floor", "wall", "still", "drift",
                           "growing", "sustained", "irregular", "few-cycles",
                           "decaying", "fast-decay"                           */
    char reason[256];   /* one sentence with the values and thresholds       */
    cp_post_metrics m;
} cp_post_class;

/* Measure the metrics of a tip trajectory and classify it. th: CP_TH_COUNT_
 * thresholds (NULL = the defaults). The analysis window is every sample with
 * t >= t[0] + transient_s.
 * Errors (CP_ERR_PARAM): NULL pointers, n < 8, non-finite samples, times not
 * increasing or not uniform (relative 1e-6), L <= 0, box <= 0, fewer than 8
 * samples after the transient, a non-positive measurement threshold;
 * CP_ERR_NOMEM. */
cp_status cp_classify_post(const cp_tip_series *s, const double *th,
                           cp_post_class *out, cp_msg *msg);

/* Classify from metrics alone (re-classification with other rule
 * thresholds; th NULL = defaults; the "measure" entries are not used).
 * Copies *m into out->m. */
void cp_classify_metrics(const cp_post_metrics *m, const double *th,
                         cp_post_class *out);

#endif /* CP_ANALYSIS_H */
