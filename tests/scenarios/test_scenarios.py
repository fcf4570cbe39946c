#!/usr/bin/python3
"""tests/scenarios: the scenario files of driver/scenarios.

  info     every driver/scenarios/*.ini (globbed now, so new files are covered)
           passes `chemopost info` (exit 0, "all checks passed") and runs 1 s of
           physical time (600 steps, 300 at stokes_scale 2) to a finite, complete run
           file.
  upright  fig1.ini for 60 s (--duration; 20 s in the Asan build): the central
           CAT post stays upright (paper Sec. III A: "the active post remains
           upright") while the passive post near the corner is carried by the
           flow.
  sweeps   every driver/scenarios/sweeps/*.ini passes `chemopost sweep
           --dry-run` (exit 0): its base, sites, panels and [vary] values make
           only cases that pass every setup check; nothing is written.
  seed     the per-post 'tilt' key (issue 18): fig1.ini's passive post stands
           on the chamber's diagonal x = y, a mirror line of the scene.
           Without a tilt its tip stays on that line to round-off; with
           'tilt = 2 deg' toward 135 deg (off the line) it leaves it by the
           seed's size and the offset survives the first seconds of flow; the
           tilted run is bitwise the same with 1 and 2 threads.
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
        # 1.002 s and 0.501 s are whole numbers of steps at dt = 1.67e-3 s and at the
        # stokes_scale 2 of default.ini (600/300 and 300/150 steps): 3 rows either way
        rc, out, err = run(a.exe, "run", f, "--set", "run.duration=1.002s", "--set", "analysis.transient=0s",
                           "--set", "run.output_interval=0.501s", "--output", prefix, "--no-plot", "--quiet",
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


MIRROR_ROUNDOFF = 1e-6     # |tip_x - tip_y| / dx without a tilt: see case_seed
SEED_KEEP = 0.5            # with a tilt, the off-line offset keeps at least half its start


def off_diagonal(h5, post="passive"):
    """Distance of the post's tip from the line x = y over time, m."""
    with h5py.File(h5, "r") as h:
        ts = h["timeseries"]
        return (ts[f"post.{post}.tip_y"][:] - ts[f"post.{post}.tip_x"][:]) / math.sqrt(2.0)


def seeded_run(a, name, tilt, threads, duration):
    f = os.path.join(a.src, "driver", "scenarios", "fig1.ini")
    prefix = os.path.join(a.work, name)
    args = ["run", f, "--set", f"run.duration={duration}", "--set", "analysis.transient=0s",
            "--set", "run.output_interval=1s", "--set", "run.snapshot_interval=0s",
            "--set", "run.checkpoint_interval=0s", "--output", prefix, "--no-plot", "--quiet",
            "--threads", str(threads)]
    # fig1.ini carries the seed itself; the plain run takes it off
    args += ["--set", f"post passive.tilt={tilt or '0 deg'}", "--set", "post passive.tilt_azimuth=135 deg"]
    rc, out, err = run(a.exe, *args, timeout=280)
    check(rc == 0, f"{name}: fig1.ini {duration}, tilt {tilt or 'none'}, {threads} thread(s) (exit {rc}) "
                   f"{err.strip()[:300]}")
    return prefix + ".h5" if rc == 0 else None


def case_seed(a):
    """Bounds. Round-off: the lattice sums x and y neighbours in different
    orders, so an exactly mirrored scene drifts off its mirror line by
    round-off, ~1e-16 relative per step, amplified by the flow's growth: a
    bound of 1e-6 dx after 30 s (18 000 steps) is far above that and far below
    the seed (2 deg of the 4 bonds below the tip bead: 0.244 dx off the line at t = 0).
    The seed must stay visible: the flow of the first 30 s is too weak to
    undo a tilt (the post relaxes in ~4000 s at kappa_b = 0.057 pN mm^2, see
    case_upright), so at least half of the initial offset is left."""
    dx = 1e-4
    plain = seeded_run(a, "mirror_plain", None, 1, "30s")
    tilted = seeded_run(a, "mirror_tilt", "2 deg", 1, "30s")
    if not plain or not tilted:
        return
    d0, d1 = off_diagonal(plain), off_diagonal(tilted)
    start = 4 * 1.75 * dx * math.sin(math.radians(2.0))  # tip bead: 4 bonds up the chain
    print(f"off the diagonal after 30 s: no tilt {abs(d0[-1]) / dx:.3e} dx (largest {np.max(np.abs(d0)) / dx:.3e}); "
          f"tilt 2 deg: {d1[0] / dx:.4f} dx at t = 0 (expected {start / dx:.4f}), {d1[-1] / dx:.4f} dx at 30 s")
    check(np.max(np.abs(d0)) < MIRROR_ROUNDOFF * dx,
          f"no tilt: tip within {MIRROR_ROUNDOFF:g} dx of the mirror line x = y "
          f"(largest {np.max(np.abs(d0)) / dx:.3e} dx)")
    check(abs(d1[0] - start) < 1e-9 * dx,
          f"tilt: the tip starts {d1[0] / dx:.6f} dx off the line = 4 l0 sin(2 deg) = {start / dx:.6f} dx")
    check(d1[-1] > SEED_KEEP * start,
          f"tilt: the offset survives: {d1[-1] / dx:.4f} dx > {SEED_KEEP} x {start / dx:.4f} dx after 30 s")
    two = seeded_run(a, "mirror_tilt_2threads", "2 deg", 2, "5s")
    one = seeded_run(a, "mirror_tilt_1thread", "2 deg", 1, "5s")
    if two and one:
        with h5py.File(one, "r") as h1, h5py.File(two, "r") as h2:
            same = all(np.array_equal(h1["timeseries"][k][:], h2["timeseries"][k][:]) for k in h1["timeseries"])
            same = same and np.array_equal(h1["particles/posts/position/value"][:],
                                           h2["particles/posts/position/value"][:])
        check(same, "tilt: 1 and 2 threads give bitwise equal time series and bead trajectories (5 s)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--duration", default="60s", help="upright: physical time (shorter under Asan)")
    ap.add_argument("case", choices=["info", "upright", "sweeps", "seed"])
    a = ap.parse_args()
    fresh(a.work)
    {"info": case_info, "upright": case_upright, "sweeps": case_sweeps, "seed": case_seed}[a.case](a)
    finish()


if __name__ == "__main__":
    main()
