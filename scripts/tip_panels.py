#!/usr/bin/python3
"""tip_panels.py — one post's tip in several run files, side by side.

    /usr/bin/python3 scripts/tip_panels.py RUN.h5[:LABEL] [RUN2.h5[:LABEL] ...]
                     [--post NAME] [--out PNG] [--title TEXT]

One column per run file: the tip seen from above (x, y, coloured by time, + where it
starts) and the tip height against time, with the class and frequency that
`chemopost run` wrote into /analysis/NAME in the column's title. For a scan (one
post at several kappa_b, sites or fast paths) where a picture says more than the
class labels. Debian's /usr/bin/python3 with numpy, h5py and matplotlib.
"""
import argparse
import sys

import h5py
import numpy as np


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def load(path, post):
    with h5py.File(path, "r") as f:
        ts = f["timeseries"]
        key = f"post.{post}.tip_"
        if key + "z" not in ts:
            sys.exit(f"tip_panels: {path}: no post '{post}' in /timeseries")
        t = ts["time"][()]
        x, y, z = (ts[key + c][()] for c in "xyz")
        a = f[f"analysis/{post}"].attrs if f"analysis/{post}" in f else {}
        label = text(a.get("label", "not analysed"))
        f_mhz = float(a.get("f_mHz", np.nan))
    return t, x, y, z, label, f_mhz, (x[0], y[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    ap.add_argument("runs", nargs="+", help="RUN.h5 or RUN.h5:LABEL")
    ap.add_argument("--post", default="passive")
    ap.add_argument("--out", default="tip_panels.png")
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(a.runs)
    fig, ax = plt.subplots(2, n, figsize=(3.2 * n, 6.4), squeeze=False)
    for j, spec in enumerate(a.runs):
        path, sep, lab = spec.partition(".h5:")
        path = path + ".h5" if sep else spec
        t, x, y, z, label, f_mhz, anchor = load(path, a.post)
        tm = t / 60
        top = ax[0][j]
        sc = top.scatter(x * 1e3, y * 1e3, c=tm, s=3, cmap="viridis")
        top.plot(anchor[0] * 1e3, anchor[1] * 1e3, "k+", ms=9)
        top.set_aspect("equal", "datalim")
        top.set_xlabel("x (mm)")
        if j == 0:
            top.set_ylabel("y (mm)")
        head = lab or path.rsplit("/", 1)[-1]
        fr = f", {f_mhz:.3g} mHz" if label == "oscillatory" and np.isfinite(f_mhz) else ""
        top.set_title(f"{head}\n{label}{fr}", fontsize=9)
        side = ax[1][j]
        side.plot(tm, z * 1e3, lw=0.8)
        side.set_xlabel("time (min)")
        side.set_ylim(0, max(z.max() * 1e3 * 1.05, 0.1))
        if j == 0:
            side.set_ylabel("tip height (mm)")
    fig.colorbar(sc, ax=ax[0].tolist(), label="time (min)", shrink=0.8)
    if a.title:
        fig.suptitle(a.title, fontsize=10)
    fig.savefig(a.out, dpi=110, bbox_inches="tight")
    print("figure:", a.out)


if __name__ == "__main__":
    main()
