#!/usr/bin/python3
"""grid_check.py — the same scene on two grids: mean-speed curves and velocity profiles.

    /usr/bin/python3 scripts/grid_check.py COARSE.h5 FINE.h5 [--site X,Y] [--figure PNG]

COARSE and FINE are run files of one physical scene on two lattices (e.g. dx = 100 um
and 50 um; issue 18, item 8, CALIBRATION.md "Is it the grid?"), each with its field
snapshots (PREFIX.fields/) at the same times. Printed:
  - the mean fluid speed u_mean(t) of both, their peak (time, value) and the largest
    relative difference after the first snapshot;
  - at the site (default 3.3333, 3.3333 mm: the Fig. 1 passive post's anchor) and each
    common snapshot time, the profiles over height of the horizontal speed toward
    the chamber centre (u_r < 0 is outward) and of u_z, the fine profile averaged
    over each coarse cell (dx_coarse / dx_fine, a whole number, fine cells per coarse
    cell per axis), and the relative
    L2 difference of the coarse against the fine profile.
The figure (optional) draws u_mean(t) and the profiles at every common snapshot.
Debian's /usr/bin/python3 with numpy, h5py and matplotlib.
"""
import argparse
import glob
import os
import sys

import h5py
import numpy as np


def series(path):
    with h5py.File(path, "r") as f:
        g = f["timeseries"]
        return g["time"][:], g["u_mean"][:]


def grid_dx(path):
    """The lattice spacing (m) from the run file's parameters."""
    with h5py.File(path, "r") as f:
        return float(f["parameters"].attrs["dx"])


def snapshots(path):
    """[(time s, u array (nz, ny, nx, 3))] of the snapshot files beside a run file."""
    out = []
    for fn in sorted(glob.glob(path[:-3] + ".fields/*.h5")):
        with h5py.File(fn, "r") as f:
            g = f["fields/" + list(f["fields"].keys())[0]]
            out.append((float(g.attrs["time"]), g["u"][:]))
    if not out:
        sys.exit(f"grid_check: {path}: no field snapshots ({path[:-3]}.fields/)")
    return out


def profile(u, dx, site, coarsen):
    """u_r (toward the centre) and u_z over height at site (m), bilinear in x, y;
    with coarsen = c > 1, averaged first over c x c x c blocks."""
    if coarsen > 1:
        c = coarsen
        nz, ny, nx, _ = u.shape
        u = u.reshape(nz // c, c, ny // c, c, nx // c, c, 3).mean(axis=(1, 3, 5))
        dx = dx * c
    nz, ny, nx, _ = u.shape
    fx, fy = site[0] / dx - 0.5, site[1] / dx - 0.5
    i, j = int(np.floor(fx)), int(np.floor(fy))
    a, b = fx - i, fy - j
    col = ((1 - a) * (1 - b) * u[:, j, i] + a * (1 - b) * u[:, j, i + 1] +
           (1 - a) * b * u[:, j + 1, i] + a * b * u[:, j + 1, i + 1])
    cx, cy = nx * dx / 2, ny * dx / 2
    er = np.array([cx - site[0], cy - site[1]])
    er /= np.linalg.norm(er)
    ur = col[:, 0] * er[0] + col[:, 1] * er[1]
    z = (np.arange(nz) + 0.5) * dx
    return z, ur, col[:, 2]


def rel_l2(a, b):
    n = np.sqrt(np.sum(b * b))
    return np.sqrt(np.sum((a - b) ** 2)) / n if n > 0 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("coarse")
    ap.add_argument("fine")
    ap.add_argument("--site", default="3.3333,3.3333", help="x,y in mm")
    ap.add_argument("--figure")
    a = ap.parse_args()
    site = [float(v) * 1e-3 for v in a.site.split(",")]
    tc, uc = series(a.coarse)
    tf, uf = series(a.fine)
    for name, t, u in (("coarse", tc, uc), ("fine", tf, uf)):
        k = int(np.argmax(u))
        print(f"{name}: u_mean peak {u[k] * 1e6:.3f} um/s at {t[k] / 60:.2f} min; "
              f"at the end ({t[-1] / 60:.1f} min) {u[-1] * 1e6:.3f} um/s")
    common = tc[(tc > 0) & (tc <= tf[-1])]
    ufi = np.interp(common, tf, uf)
    uci = np.interp(common, tc, uc)
    d = np.abs(uci - ufi) / ufi
    k = int(np.argmax(d))
    print(f"u_mean: coarse/fine - 1 from {common[0]:.0f} s to {common[-1] / 60:.1f} min: "
          f"largest {100 * (uci[k] / ufi[k] - 1):+.2f} % at {common[k] / 60:.2f} min; "
          f"at the end {100 * (uci[-1] / ufi[-1] - 1):+.2f} %")
    dxc, dxf = grid_dx(a.coarse), grid_dx(a.fine)
    ratio = int(round(dxc / dxf))
    if ratio < 1 or abs(dxc / dxf - ratio) > 1e-6:
        sys.exit(f"grid_check: dx {dxc * 1e6:.4g} um over {dxf * 1e6:.4g} um is not a whole "
                 "number: the fine grid's cells cannot be averaged onto the coarse ones")
    sc, sf = snapshots(a.coarse), snapshots(a.fine)
    n = min(len(sc), len(sf))
    rows = []
    for s in range(1, n):
        t = sc[s][0]
        if abs(sf[s][0] - t) > 1.0:
            sys.exit(f"grid_check: snapshot {s} at {t:.1f} s (coarse) and {sf[s][0]:.1f} s (fine)")
        zc, urc, uzc = profile(sc[s][1], dxc, site, 1)
        _, urf, uzf = profile(sf[s][1], dxf, site, ratio)
        rows.append((t, zc, urc, uzc, urf, uzf))
        print(f"snapshot {s} (t = {t / 60:.1f} min): u_r coarse vs fine (coarse-cell means) "
              f"rel L2 {rel_l2(urc, urf):.3f}, max |u_r| {np.max(np.abs(urc)) * 1e6:.3f} vs "
              f"{np.max(np.abs(urf)) * 1e6:.3f} um/s; u_z rel L2 {rel_l2(uzc, uzf):.3f}, "
              f"max |u_z| {np.max(np.abs(uzc)) * 1e6:.3f} vs {np.max(np.abs(uzf)) * 1e6:.3f} um/s")
    if a.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 3, figsize=(13, 4))
        ax[0].plot(tc / 60, uc * 1e6, label=f"dx = {dxc * 1e6:.0f} um")
        ax[0].plot(tf / 60, uf * 1e6, "--", label=f"dx = {dxf * 1e6:.0f} um")
        ax[0].set_xlabel("t (min)")
        ax[0].set_ylabel("mean fluid speed (um/s)")
        ax[0].legend()
        cmap = plt.get_cmap("viridis")
        for k, (t, zc, urc, uzc, urf, uzf) in enumerate(rows):
            c = cmap(k / max(1, len(rows) - 1))
            ax[1].plot(urc * 1e6, zc * 1e3, "-", color=c, label=f"{t / 60:.0f} min")
            ax[1].plot(urf * 1e6, zc * 1e3, "o", color=c, ms=3)
            ax[2].plot(uzc * 1e6, zc * 1e3, "-", color=c)
            ax[2].plot(uzf * 1e6, zc * 1e3, "o", color=c, ms=3)
        ax[1].set_xlabel("u toward the centre (um/s)")
        ax[2].set_xlabel("u_z (um/s)")
        for x in ax[1:]:
            x.set_ylabel("z (mm)")
            x.axvline(0, color="0.7", lw=0.5)
        ax[1].legend(fontsize=7, title="line: coarse, dots: fine", title_fontsize=7)
        fig.suptitle(f"grid check at ({a.site}) mm: {os.path.basename(a.coarse)} vs "
                     f"{os.path.basename(a.fine)}")
        fig.tight_layout()
        fig.savefig(a.figure, dpi=110)
        print("figure " + a.figure)


if __name__ == "__main__":
    main()
