#!/usr/bin/python3
"""tip_cycles.py — the oscillation of one post in run files, and how runs differ.

    /usr/bin/python3 scripts/tip_cycles.py RUN.h5 [RUN2.h5 ...] [--post NAME]
                     [--from TIME] [--to TIME] [--hyst LENGTH]

For each run file (chemopost run or rft output): the tip-height maxima (times and
heights), the periods between them, and over the window [--from, --to] (default
10 min to the end): the spectral peak f of the tip height (least-squares line
removed, periodic Hann, zero padding x8, highest local maximum at f >= 2/T,
parabola through ln P: the method of driver/CLASSIFY.md, so it agrees with
`chemopost run`'s f to the padding's picket-fence), the mean frequency of the
complete cycles between maxima after --from + 10 min, and the mean peak-to-peak
(mean of the maxima minus mean of the minima there). The first file is the
reference: every later one is printed with its differences in percent (how the
fast paths were compared with the exact path, CALIBRATION.md).

Times accept s, min, h ("600", "10min", "2h"). Debian's /usr/bin/python3 with numpy
and h5py.
"""
import argparse
import math
import re
import sys

import h5py
import numpy as np


def seconds(text):
    m = re.fullmatch(r"\s*([0-9.eE+-]+)\s*(s|min|h)?\s*", text)
    if not m:
        raise argparse.ArgumentTypeError(f"not a time: '{text}' (write 600, 10min or 2h)")
    return float(m.group(1)) * {"s": 1, "min": 60, "h": 3600, None: 1}[m.group(2)]


def load(path, post):
    with h5py.File(path, "r") as f:
        ts = f["timeseries"]
        key = f"post.{post}.tip_z"
        if key not in ts:
            names = sorted(k[5:-6] for k in ts if k.startswith("post.") and k.endswith(".tip_z"))
            sys.exit(f"tip_cycles: {path}: no post '{post}' (posts: {', '.join(names)})")
        return ts["time"][:], ts[key][:]


def extrema(z, hyst, sign=+1):
    """Indices of maxima (sign +1) or minima (-1), each confirmed by a reversal > hyst."""
    v = sign * z
    out, best, ibest, low, rising = [], v[0], 0, v[0], True
    for i in range(1, len(v)):
        if rising:
            if v[i] > best:
                best, ibest = v[i], i
            elif v[i] < best - hyst:
                if ibest > 0:
                    out.append(ibest)
                rising, low = False, v[i]
        else:
            if v[i] < low:
                low = v[i]
            elif v[i] > low + hyst:
                rising, best, ibest = True, v[i], i
    return np.array(out, dtype=int)


def spectral_peak(t, z, pad=8):
    n = len(z)
    a = np.vstack([np.ones(n), t - t.mean()]).T
    r = z - a @ np.linalg.lstsq(a, z, rcond=None)[0]
    w = 0.5 - 0.5 * np.cos(2 * math.pi * np.arange(n) / n)
    p = np.abs(np.fft.rfft(r * w, pad * n)) ** 2
    df = 1.0 / (pad * n * (t[1] - t[0]))
    lo = 2 * pad
    cand = [i for i in range(lo, len(p) - 1) if p[i] >= p[i - 1] and p[i] >= p[i + 1]]
    if not cand:
        return math.nan
    i = max(cand, key=lambda k: p[k])
    l0, l1, l2 = np.log(p[i - 1:i + 2])
    den = l0 - 2 * l1 + l2
    d = 0.5 * (l0 - l2) / den if den < 0 else 0.0
    return (i + max(-0.5, min(0.5, d))) * df


def measure(path, post, t0, t1, hyst):
    t, z = load(path, post)
    t1 = t[-1] if t1 is None else t1
    mx, mn = extrema(z, hyst, +1), extrema(z, hyst, -1)
    w = (t >= t0) & (t <= t1)
    settled = t0 + 600.0
    tm = t[mx][(t[mx] >= settled) & (t[mx] <= t1)]
    zmx = z[mx][(t[mx] >= settled) & (t[mx] <= t1)]
    zmn = z[mn][(t[mn] >= settled) & (t[mn] <= t1)]
    return {
        "t_max": t[mx], "z_max": z[mx],
        "f_spec": spectral_peak(t[w], z[w]) if w.sum() >= 16 else math.nan,
        "f_cycles": (len(tm) - 1) / (tm[-1] - tm[0]) if len(tm) >= 3 else math.nan,
        "cycles": max(len(tm) - 1, 0),
        "pp": zmx.mean() - zmn.mean() if len(zmx) and len(zmn) else math.nan,
        "z_lo": z[w].min(), "z_hi": z[w].max(),
    }


def pct(a, b):
    return f"{100 * (a / b - 1):+.2f} %" if b and math.isfinite(a) and math.isfinite(b) else "—"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--post", default="passive")
    ap.add_argument("--from", dest="t0", type=seconds, default=600.0)
    ap.add_argument("--to", dest="t1", type=seconds, default=None)
    ap.add_argument("--hyst", type=float, default=4e-6, help="extremum hysteresis, m (0.005 L)")
    a = ap.parse_args()
    ref = None
    for path in a.runs:
        m = measure(path, a.post, a.t0, a.t1, a.hyst)
        ref = ref or m
        print(path)
        print("  tip maxima (min):", " ".join(f"{v / 60:.1f}" for v in m["t_max"]))
        print("  periods (min):   ", " ".join(f"{v / 60:.2f}" for v in np.diff(m["t_max"])))
        print(f"  f (spectrum) {m['f_spec'] * 1e3:.4f} mHz ({pct(m['f_spec'], ref['f_spec'])}), "
              f"f (cycles) {m['f_cycles'] * 1e3:.4f} mHz ({pct(m['f_cycles'], ref['f_cycles'])}) "
              f"over {m['cycles']} cycles; peak-to-peak {m['pp'] * 1e3:.4f} mm ({pct(m['pp'], ref['pp'])}); "
              f"tip height {m['z_lo'] * 1e3:.3f}-{m['z_hi'] * 1e3:.3f} mm")


if __name__ == "__main__":
    main()
