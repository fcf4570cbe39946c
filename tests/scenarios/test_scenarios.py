#!/usr/bin/python3
"""tests/scenarios: the scenario files of driver/scenarios.

  info     every driver/scenarios/*.ini (globbed now, so new files are covered)
           passes `chemopost info` (exit 0, "all checks passed") and runs 1 s of
           physical time (600 steps) to a finite, complete run file.
  upright  fig1.ini for 60 s (--duration; 20 s in the Asan build): the central
           CAT post stays upright (paper Sec. III A: "the active post remains
           upright") while the passive post near the corner is carried by the
           flow.
  sweeps   every driver/scenarios/sweeps/*.ini passes `chemopost sweep
           --dry-run` (exit 0): its base, sites, panels and [vary] values make
           only cases that pass every setup check; nothing is written.
  Runs use --threads 1 (two OpenMP threads stall on a loaded machine).

The upright bound. The posts are soft against this flow: the first bending
mode of a clamped post relaxes in xi L^4 / (1.875^4 kappa_b) ~ 4000 s (xi =
4 pi eta / ln(L/a) = 6.9e-3 Pa s, L = 0.8 mm, kappa_b = 0.057 pN mm^2), so
over 60 s a tip simply moves with the fluid around it: in a one-sided flow
of speed u it goes ~u t. The CAT post stands on the chamber's symmetry axis,
where the inward flow cancels; its tip may move only through the asymmetry
the passive post brings. "Upright" is about the lateral (x, y) position of
the tip; its height is not tested (the rising plume stretches the CAT post's
bonds: its tip rose by ~14 um in this run with the first default k_s = 0.5,
a few um with k_s = 2; printed). Bound: the CAT tip
moves sideways less than 2 % of U t, U = the run's own mean fluid speed
(time-averaged |u| over the fluid cells): less than a fiftieth of what an
unbalanced flow of the mean speed would do. For contrast (so that the bound
is not met merely because nothing moves), the passive post near the corner,
away from the centre where the flow has a net direction, must move more
than ten times as far as the CAT tip. (Measured with the calibrated scene:
U t = 102 um, CAT sideways 0.008 um, passive 4.7 um: the corner flow is
still weak after 60 s.)"""
import argparse
import glob
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "run"))
from runlib import check, finish, fresh, run  # noqa: E402

import h5py  # noqa: E402
import numpy as np  # noqa: E402

UPRIGHT_FRACTION = 0.02   # CAT tip displacement / (U t): see the docstring
CONTRAST = 10.0           # passive tip displacement / CAT sideways displacement, at least


def case_info(a):
    files = sorted(glob.glob(os.path.join(a.src, "driver", "scenarios", "*.ini")))
    check(len(files) >= 1, f"{len(files)} scenario files in driver/scenarios")
    for f in files:
        name = os.path.basename(f)
        rc, out, err = run(a.exe, "info", f)
        check(rc == 0 and "all checks passed" in out, f"{name}: chemopost info (exit {rc}) {err.strip()[:200]}")
        prefix = os.path.join(a.work, name[:-4])
        rc, out, err = run(a.exe, "run", f, "--set", "run.duration=1s", "--set", "analysis.transient=0s",
                           "--set", "run.output_interval=0.5s", "--output", prefix, "--no-plot", "--quiet",
                           "--threads", "1", timeout=240)
        ok = rc == 0 and os.path.exists(prefix + ".h5")
        if ok:
            with h5py.File(prefix + ".h5", "r") as h:
                ts = h["timeseries"]
                rows = {k: ts[k].shape[0] for k in ts}
                ok = len(set(rows.values())) == 1 and rows["time"] == 3 and \
                    all(np.all(np.isfinite(ts[k][:])) for k in ts)
        check(ok, f"{name}: 1 s run (exit {rc}), 3 complete finite rows {err.strip()[:200]}")


def case_upright(a):
    f = os.path.join(a.src, "driver", "scenarios", "fig1.ini")
    prefix = os.path.join(a.work, "fig1_short")
    rc, out, err = run(a.exe, "run", f, "--set", f"run.duration={a.duration}", "--set", "analysis.transient=0s",
                       "--set", "run.snapshot_interval=0s", "--set", "run.checkpoint_interval=0s",
                       "--output", prefix, "--no-plot", "--quiet", "--threads", "1", timeout=280)
    check(rc == 0, f"fig1.ini {a.duration} run (exit {rc}) {err.strip()[:300]}")
    if rc != 0:
        return
    with h5py.File(prefix + ".h5", "r") as h:
        ts = h["timeseries"]
        t = ts["time"][:]
        U = float(np.mean(ts["u_mean"][1:]))  # the first row is the fluid at rest

        def disp(p, axes):
            return float(math.sqrt(sum((ts[f"post.{p}.tip_{c}"][-1] - ts[f"post.{p}.tip_{c}"][0]) ** 2
                                       for c in axes)))
        d_cat, d_pas = disp("active", "xy"), disp("passive", "xyz")
        z = ts["post.active.tip_z"][:]
        rise = float(np.max(z) - z[0])
    scale = U * (t[-1] - t[0])
    print(f"mean fluid speed U = {U * 1e6:.3f} um/s over {t[-1]:.0f} s: U t = {scale * 1e6:.2f} um; "
          f"CAT tip sideways {d_cat * 1e6:.4f} um ({d_cat / scale:.2e} U t), up by at most {rise * 1e6:.1f} um; "
          f"passive tip {d_pas * 1e6:.2f} um ({d_pas / scale:.2f} U t)")
    check(U > 0, "the flow has started (U > 0)")
    check(d_cat < UPRIGHT_FRACTION * scale,
          f"CAT post upright: tip moved sideways {d_cat * 1e6:.4f} um < {UPRIGHT_FRACTION} U t = "
          f"{UPRIGHT_FRACTION * scale * 1e6:.3f} um")
    check(d_pas > CONTRAST * d_cat,
          f"passive post carried by the flow: tip moved {d_pas * 1e6:.2f} um > {CONTRAST:g} x the CAT tip's "
          f"{d_cat * 1e6:.4f} um")


def case_sweeps(a):
    files = sorted(glob.glob(os.path.join(a.src, "driver", "scenarios", "sweeps", "*.ini")))
    check(len(files) >= 1, f"{len(files)} sweep files in driver/scenarios/sweeps")
    for f in files:
        name = os.path.basename(f)
        out_dir = os.path.join(a.work, name[:-4])
        rc, out, err = run(a.exe, "sweep", f, "--dry-run", "--output", out_dir, timeout=240)
        text = out + err
        head = next((l.strip() for l in text.splitlines() if " cases (" in l), "")
        check(rc == 0 and head and not os.path.exists(out_dir),
              f"{name}: sweep --dry-run (exit {rc}), every case passes setup, nothing written: "
              f"{(head if rc == 0 else err.strip())[:300]}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--duration", default="60s", help="upright: physical time (shorter under Asan)")
    ap.add_argument("case", choices=["info", "upright", "sweeps"])
    a = ap.parse_args()
    fresh(a.work)
    {"info": case_info, "upright": case_upright, "sweeps": case_sweeps}[a.case](a)
    finish()


if __name__ == "__main__":
    main()
