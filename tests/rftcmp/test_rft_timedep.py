#!/usr/bin/python3
"""tests/rftcmp: `chemopost rft --time-dependent` and `--points N` (CTest, label unit).

usage: test_rft_timedep.py --exe CHEMOPOST --src SOURCE_DIR --work DIR

Synthetic flow files in the run-file layout (root attributes cells, dx,
origin, size; /fields/NNNNNN/u with a time attribute) on the chamber of
tests/run/small.ini hold a shear u = (g(t) z, 0, 0) whose rate g is linear in
time. Trilinear interpolation in space reproduces a field linear in z exactly
(wall at z = 0, kernels/RFT.md), and the time interpolation is linear, so:

1. the flow the filament sees at its tip (columns post.passive.flow_*) is
   g(t) z_tip at every row time, to round-off (tolerance 1e-12 relative:
   a few operations in double);
2. the same flow given by two snapshots (t = 0, T) or by three (0, T/2, T)
   gives the same filament to round-off (tolerance 1e-9 relative on the tip:
   round-off of the interpolation, 1e-16, carried through ~100 implicit
   steps);
   the same three snapshots numbered 0, 2, 3 (a gap, as a restart leaves
   when it drops a damaged snapshot) give bitwise the same filament;
3. two equal snapshots give bitwise the frozen-flow result (--snapshot 0);
4. refused: --snapshot with --time-dependent (exit 2), one snapshot, a
   snapshot without time, times that do not increase (exit 4), a flow that
   starts after t = 0 or ends before the duration (exit 1);
5. --points N: N = 5 (the minimum) and 21 run, the trajectory has N points
   and dt follows U_max dt <= 0.1 L/(N-1); 4, 100001 and 'x' exit 2 naming
   the limits 5 to 100000.
"""
import argparse
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'run'))
from runlib import check, finish, fresh, run, small, write_shear_flow as write_flow  # noqa: E402

T = 3.34                   # small.ini's duration
G0, G1 = 0.02, 0.2         # shear rate at t = 0 and t = T, 1/s


def rate(t):
    return G0 + (G1 - G0) * t / T


def series(path):
    with h5py.File(path, "r") as f:
        ts = f["timeseries"]
        d = {k: ts[k][:] for k in ts.keys()}
        d["attrs"] = dict(f["rft"].attrs)
        d["traj"] = f["particles/posts/position/value"].shape
    return d


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    exe = os.path.abspath(a.exe)
    w = fresh(a.work)
    ini = small(os.path.abspath(a.src))

    def rft(flow, out, *extra):
        return run(exe, "rft", ini, "--flow", flow, "--post", "passive", "--output",
                   os.path.join(w, out), "--no-plot", *extra, cwd=w)

    two = os.path.join(w, "two.h5")
    three = os.path.join(w, "three.h5")
    write_flow(two, [0, T], [G0, G1])
    write_flow(three, [0, T / 2, T], [G0, rate(T / 2), G1])

    # 1. the flow at the tip is g(t) z_tip
    rc, out, err = rft(two, "td2", "--time-dependent")
    check(rc == 0 and "2 snapshots from t = 0 s to 3.34 s" in out,
          "--time-dependent on two snapshots: exit 0 (%d) %s" % (rc, err.strip()[-200:]))
    s2 = series(os.path.join(w, "td2.h5"))
    t = s2["time"]
    ref = rate(t) * s2["post.passive.tip_z"]
    e1 = np.max(np.abs(s2["post.passive.flow_x"] - ref) / np.abs(ref))
    check(e1 < 1e-12, "flow at the tip = g(t) z_tip at every row: max rel. error %.2e "
          "(tolerance 1e-12)" % e1)
    check(np.all(s2["post.passive.flow_y"] == 0) and np.all(s2["post.passive.flow_z"] == 0),
          "flow_y = flow_z = 0")
    at = s2["attrs"]
    check(str(at["flow_mode"]).strip("b'") == "time-dependent" and at["snapshots_used"] == 2 and
          at["flow_t_first_s"] == 0 and at["flow_t_last_s"] == T,
          "/rft flow_mode, snapshots_used, flow_t_first_s, flow_t_last_s")
    bend = s2["post.passive.tip_x"][-1] - s2["post.passive.tip_x"][0]
    check(bend > 1e-6, "the filament bends downstream (+x) by %.3g m" % bend)

    # 2. two vs three snapshots of a linear-in-time flow
    rc, out, err = rft(three, "td3", "--time-dependent")
    s3 = series(os.path.join(w, "td3.h5"))
    d = max(np.max(np.abs(s3["post.passive.tip_" + c] - s2["post.passive.tip_" + c])) for c in "xyz")
    L = at["L_m"]
    check(rc == 0 and d < 1e-9 * L, "two vs three snapshots (linear in time): tips agree to "
          "%.2e L (tolerance 1e-9 L)" % (d / L))

    # 2b. a gap in the numbering (a restart that left a damaged snapshot out):
    # snapshots 000000, 000002, 000003 at the times of `three` give bitwise
    # the same filament
    gap = os.path.join(w, "gap.h5")
    write_flow(gap, [0, T / 2, T], [G0, rate(T / 2), G1], ids=[0, 2, 3])
    rc, out, err = rft(gap, "tdg", "--time-dependent")
    sg = series(os.path.join(w, "tdg.h5"))
    check(rc == 0 and sg["attrs"]["snapshots_used"] == 3 and
          all(np.array_equal(sg["post.passive.tip_" + c], s3["post.passive.tip_" + c]) for c in "xyz"),
          "snapshots 0, 2, 3 (a gap): exit %d, bitwise the result of 0, 1, 2 %s" % (rc, err.strip()[-200:]))

    # 3. equal snapshots = the frozen flow, bitwise
    same = os.path.join(w, "same.h5")
    write_flow(same, [0, T], [G1, G1])
    rc1, _, _ = rft(same, "tds", "--time-dependent")
    rc2, _, _ = rft(same, "frz", "--snapshot", "0")
    sa, sf = series(os.path.join(w, "tds.h5")), series(os.path.join(w, "frz.h5"))
    check(rc1 == 0 and rc2 == 0 and all(np.array_equal(sa["post.passive.tip_" + c],
                                                       sf["post.passive.tip_" + c]) for c in "xyz"),
          "two equal snapshots: bitwise the frozen --snapshot 0 result")
    check(str(sf["attrs"]["flow_mode"]).strip("b'") == "frozen" and sf["attrs"]["snapshots_used"] == 1,
          "frozen run: flow_mode = frozen, snapshots_used = 1")
    e3 = np.max(np.abs(sf["post.passive.flow_x"] - G1 * sf["post.passive.tip_z"]))
    check(e3 < 1e-12 * G1 * L, "frozen: flow at the tip = g z_tip")

    # 4. refused
    def refused(what, code, want, flow, *extra):
        rc, out, err = rft(flow, "bad", *extra)
        check(rc == code and want in err, "%s: exit %d (%d), '%s' in: %s"
              % (what, code, rc, want, err.strip()[:200]))

    refused("--snapshot with --time-dependent", 2, "exclude each other", two, "--time-dependent",
            "--snapshot", "1")
    one = os.path.join(w, "one.h5")
    write_flow(one, [0], [G0])
    refused("one snapshot", 4, "at least two", one, "--time-dependent")
    notime = os.path.join(w, "notime.h5")
    write_flow(notime, [0, T], [G0, G1], time_attr=False)
    refused("no time attribute", 4, "no time attribute", notime, "--time-dependent")
    back = os.path.join(w, "back.h5")
    write_flow(back, [0, T, T], [G0, G1, G1])
    refused("times not increasing", 4, "must increase", back, "--time-dependent")
    late = os.path.join(w, "late.h5")
    write_flow(late, [1.0, T], [G0, G1])
    refused("flow starting at t = 1 s", 1, "must start at t = 0", late, "--time-dependent")
    short = os.path.join(w, "short.h5")
    write_flow(short, [0, 1.0, 1.5], [G0, G0, G1])
    refused("flow ending 1.84 s before the duration", 1, "--set run.duration", short,
            "--time-dependent")
    rc, out, err = rft(short, "held", "--time-dependent", "--set", "run.duration=1.67 s")
    check(rc == 0 and "held at the last snapshot" in out,
          "duration past the last snapshot by less than its spacing: held, with a note")
    check(not os.path.exists(os.path.join(w, "bad.h5")), "no output for refused inputs")

    # 5. --points
    for n in (5, 21):
        rc, out, err = rft(two, "p%d" % n, "--time-dependent", "--points", str(n))
        sp = series(os.path.join(w, "p%d.h5" % n))
        ok = rc == 0 and sp["attrs"]["points"] == n and sp["traj"][1] == n
        ok = ok and sp["attrs"]["u_max_m_per_s"] * sp["attrs"]["dt_s"] <= 0.1 * L / (n - 1) * (1 + 1e-9)
        check(ok, "--points %d: exit 0 (%d), %d-point trajectory, U_max dt <= 0.1 ds" % (n, rc, n))
    for v in ("4", "100001", "x"):
        rc, out, err = rft(two, "bad", "--points", v)
        check(rc == 2 and "5" in err and "100000" in err,
              "--points %s: exit 2 naming the limits 5 to 100000 (%d): %s" % (v, rc, err.strip()[:150]))
    finish()


if __name__ == "__main__":
    main()
