#!/usr/bin/python3
"""tests/rft: `chemopost rft --map-kappa` / `--bending-factor F` apply the
bead-chain mapping B = F kappa_b (issue 18, item 3c; CTest, label unit).

usage: test_rft_mapping.py --exe CHEMOPOST --src SOURCE_DIR --work DIR

A synthetic flow file (run-file layout) on the chamber of tests/run/small.ini
holds the shear u = (g z, 0, 0), which the solver's trilinear interpolation
reproduces exactly (wall at z = 0). The passive post is made stiff
(kappa_b = 500 pN mm^2: elastic time L^4/(M0 B) = 0.59 s, 1.3 s with
F = 0.45; the slowest mode decays at 12.4 over that) so that 3 s of frozen
flow reach the static shape to e^-28 (was 6 s, e^-57: twice the cost, 85 s of
CPU under Asan, for nothing the 1e-4 checks below can see), and
the tip deflection is 1e-3 L (linear: (delta/L)^2 = 1e-6). Checks:

1. no option: /rft B_N_m2 = kappa_b, bending_factor = 1;
2. --map-kappa: B_N_m2 = F kappa_b with the F that --help states, the
   printed "bending:" line, bending_mapping = map-kappa;
3. --bending-factor with that F gives bitwise the --map-kappa filament;
4. physics: the static tip deflection is 11 g L^5 / (120 M0 B) (Euler-
   Bernoulli for a load growing as z; tolerance 2e-3: n = 41 points give
   6e-4 for a uniform load, RFT.md), so it grows by 1/F under the mapping
   (ratio x F = 1 to 1e-4: both runs share the discretisation error);
   --bending-factor 2 halves it;
5. refused (exit 2): F = 0, -1, 'x', inf, no value, --map-kappa with
   --bending-factor.

Prints one ok/FAIL line per check (tests/run/runlib.py) and "N passed, N failed"; exit 1 if any failed.
"""
import argparse
import os
import re
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "run"))
from runlib import check, finish, fresh, run, small, write_shear_flow  # noqa: E402

G = 0.02             # shear rate, 1/s
KAPPA = 500e-18      # N m^2 (500 pN mm^2)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    exe = os.path.abspath(a.exe)
    w = fresh(a.work)
    ini = small(os.path.abspath(a.src))
    flow = os.path.join(w, "shear.h5")
    write_shear_flow(flow, [0.0], [G])

    def rft(out, *extra):
        rc, stdout, stderr = run(exe, "rft", ini, "--flow", flow, "--snapshot", "0", "--post",
                                 "passive", "--set", "post passive.kappa_b=500 pN mm^2",
                                 "--set", "run.duration=3 s", "--output", os.path.join(w, out),
                                 "--no-plot", *extra, cwd=w)
        res = None
        if rc == 0:
            with h5py.File(os.path.join(w, out + ".h5"), "r") as f:
                ts = f["timeseries"]
                res = {k: ts[k][:] for k in ts.keys()}
                res["attrs"] = dict(f["rft"].attrs)
        return rc, stdout, stderr, res

    m = re.search(r"--map-kappa \(F = ([0-9.eE+-]+)", run(exe, "--help")[1])
    check(m is not None, "--help names --map-kappa and its factor")
    F = float(m.group(1)) if m else float("nan")

    def s(v):
        return v.decode() if isinstance(v, bytes) else str(v)

    # 1. no option
    rc, out, err, r1 = rft("plain")
    check(rc == 0, "plain run: exit 0 (%d) %s" % (rc, err.strip()[-200:]))
    if rc != 0:
        return finish()
    at = r1["attrs"]
    check(abs(at["B_N_m2"] / KAPPA - 1) < 1e-12 and at["bending_factor"] == 1.0 and
          s(at["bending_mapping"]).startswith("none"),
          "no option: B = kappa_b = %.4g N m^2, bending_factor 1, mapping none" % at["B_N_m2"])

    # 2. --map-kappa
    rc, out, err, r2 = rft("mapped", "--map-kappa")
    check(rc == 0, "--map-kappa: exit 0 (%d) %s" % (rc, err.strip()[-200:]))
    if rc != 0:
        return finish()
    am = r2["attrs"]
    check(abs(am["B_N_m2"] / (F * KAPPA) - 1) < 1e-12 and am["bending_factor"] == F and
          abs(am["kappa_b_N_m2"] / KAPPA - 1) < 1e-12 and s(am["bending_mapping"]) == "map-kappa",
          "--map-kappa: B = %g x kappa_b (/rft B_N_m2 %.4g, kappa_b_N_m2, bending_factor, "
          "bending_mapping)" % (F, am["B_N_m2"]))
    check("bending: B = %g x kappa_b" % F in out, "--map-kappa prints the mapped B")

    # 3. --bending-factor F = --map-kappa
    rc, out, err, r3 = rft("factor", "--bending-factor", repr(F))
    check(rc == 0 and all(np.array_equal(r3["post.passive.tip_" + c], r2["post.passive.tip_" + c])
                          for c in "xyz") and s(r3["attrs"]["bending_mapping"]) == "bending-factor",
          "--bending-factor %g: bitwise the --map-kappa filament" % F)

    # 4. physics: the static deflection scales as 1/B
    L, M0 = at["L_m"], at["M0_m_per_N_s"]
    x0 = at["anchor_x_m"]
    d1 = r1["post.passive.tip_x"][-1] - x0
    d2 = r2["post.passive.tip_x"][-1] - x0
    eb = 11 * G * L ** 5 / (120 * M0 * KAPPA)
    check(abs(d1 / eb - 1) < 2e-3, "static tip deflection (B = kappa_b) %.5e m vs EB 11 g L^5/"
          "(120 M0 B) %.5e m: rel %.1e (tol 2e-3, n = 41)" % (d1, eb, d1 / eb - 1))
    check(abs(d2 / d1 * F - 1) < 1e-4, "mapped deflection / plain = %.6f = 1/F (%.6f; tol 1e-4)"
          % (d2 / d1, 1 / F))
    rc, out, err, r4 = rft("two", "--bending-factor", "2")
    d4 = r4["post.passive.tip_x"][-1] - x0 if rc == 0 else float("nan")
    check(rc == 0 and abs(d4 / d1 * 2 - 1) < 1e-4,
          "--bending-factor 2: deflection / plain = %.6f (0.5; tol 1e-4)" % (d4 / d1))

    # 5. refused
    for bad in ("0", "-1", "x", "inf"):
        rc, out, err, _ = rft("bad", "--bending-factor", bad)
        check(rc == 2 and "--bending-factor '%s' must be a number > 0" % bad in err,
              "--bending-factor %s: exit 2 (%d) naming the value" % (bad, rc))
    rc, out, err, _ = rft("bad", "--bending-factor")
    check(rc == 2 and "needs a value" in err, "--bending-factor without a value: exit 2 (%d)" % rc)
    rc, out, err, _ = rft("bad", "--map-kappa", "--bending-factor", "0.5")
    check(rc == 2 and "exclude each other" in err,
          "--map-kappa with --bending-factor: exit 2 (%d)" % rc)
    return finish()



if __name__ == "__main__":
    main()
