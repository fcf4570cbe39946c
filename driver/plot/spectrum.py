"""spectrum.py — the tip-height spectrum, computed as driver/analysis.c does.

The steps follow driver/CLASSIFY.md ("Spectrum of h"), so the figure shows the
number the C analysis reports:

1. the analysis window is every sample at t >= t[0] + transient;
2. the least-squares line over the window is removed;
3. periodic Hann window (divisor n);
4. zero padding to pad * n (default 4: finer sampling of the spectrum, not
   better resolution; the resolution stays 1/T, T = n dt);
5. one-sided power, normalised so that the bins sum to the Hann-weighted mean
   square of the detrended signal (a sine of amplitude A gives A^2/2);
6. dominant frequency = highest local maximum at f >= fmin_cycles / T,
   refined by a parabola through ln P at the peak bin and its neighbours.
"""
import numpy as np

__all__ = ["Spectrum", "tip_spectrum"]


class Spectrum:
    """Result of `tip_spectrum`: f [Hz], P [signal unit^2], f_peak [Hz] (nan if
    no peak), resolution = 1/T [Hz], t_window = T [s], i0 (first sample of
    the window), n (samples in it), peak_share, f_min [Hz]."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


def tip_spectrum(t, h, transient=0.0, pad=4, fmin_cycles=2.0, share_bins=2.0):
    """Spectrum of h(t) after the transient. t must be uniform (relative 1e-6).

    Raises ValueError with a message when the signal is too short (< 8
    samples in the window), not uniform or not finite."""
    t = np.asarray(t, float)
    h = np.asarray(h, float)
    if len(t) < 8 or len(h) != len(t):
        raise ValueError("%d samples: at least 8 are needed" % len(t))
    if not np.all(np.isfinite(h)):
        raise ValueError("the tip height has non-finite samples")
    dts = np.diff(t)
    dt = float(np.median(dts))
    if not dt > 0 or np.max(np.abs(dts - dt)) > 1e-6 * dt + 1e-12:
        raise ValueError("samples are not uniform in time (dt from %g to %g s)"
                         % (dts.min(), dts.max()))
    i0 = int(np.ceil(max(transient, 0.0) / dt - 1e-9))
    n = len(h) - i0
    if n < 8:
        raise ValueError("%d samples remain after the transient of %g s (signal is %g s "
                         "long); at least 8 are needed: shorten the transient"
                         % (max(n, 0), transient, len(h) * dt))
    x = h[i0:]
    k = np.arange(n, dtype=float)
    kc = 0.5 * (n - 1)
    b, a = np.polyfit(k - kc, x, 1)
    w = 0.5 * (1.0 - np.cos(2.0 * np.pi * k / n))
    r = w * (x - a - b * (k - kc))
    nfft = n * pad
    X = np.fft.rfft(r, nfft)
    P = (np.abs(X) ** 2) / (nfft * np.sum(w * w))
    c = np.full(P.shape, 2.0)
    c[0] = 1.0
    if nfft % 2 == 0:
        c[-1] = 1.0
    P *= c
    df = 1.0 / (nfft * dt)
    f = np.arange(len(P)) * df
    T = n * dt
    total = float(P[1:].sum())
    ilo = max(1, int(np.ceil(fmin_cycles * pad - 1e-9)))
    ip = 0
    for i in range(ilo, len(P) - 1):
        if P[i] > 0 and P[i] >= P[i - 1] and P[i] >= P[i + 1] and (ip == 0 or P[i] > P[ip]):
            ip = i
    fp = float("nan")
    share = 0.0
    if ip:
        d = 0.0
        if P[ip - 1] > 0 and P[ip + 1] > 0:
            l0, l1, l2 = np.log(P[ip - 1]), np.log(P[ip]), np.log(P[ip + 1])
            den = l0 - 2 * l1 + l2
            if den < 0:
                d = float(np.clip(0.5 * (l0 - l2) / den, -0.5, 0.5))
        fp = (ip + d) * df
        sel = (np.arange(len(P)) >= ilo) & (np.abs(f - fp) <= share_bins / T)
        share = float(P[sel].sum() / total) if total > 0 else 0.0
    return Spectrum(f=f, P=P, f_peak=fp, resolution=1.0 / T, t_window=T, i0=i0, n=n,
                    dt=dt, peak_share=share, f_min=fmin_cycles / T, mean=a, slope=b / dt)
