#!/usr/bin/python3
"""tests/rftcmp: the Fig. 3 comparison pipeline end to end on the tiny scene
(CTest rftcmp_fig3_pipeline, label validation; docs/FIG3.md).

usage: test_fig3_pipeline.py --exe CHEMOPOST --src SOURCE_DIR --work DIR

1. The flow scenario is tests/run/small.ini without its [post passive]
   section (made here, so it cannot drift from small.ini);
   fig3_compare.py check-ini accepts the pair and refuses it after one value
   (beta) of the flow scenario is changed (exit 1, naming the key).
2. driver/scenarios/fig3.sh on the pair: exit 0; the theory used every
   snapshot of the flow file (time-dependent) and the frozen one the last;
   summary.txt states both frequencies and their difference, equal to the
   /analysis f_mHz and resolution_mHz of sim.h5 and theory.h5 to the printed
   precision (5e-5 mHz: four decimals), difference = f_theory - f_sim to
   1e-4 mHz; the figure fig3_compare.png and flow_at_post.png are written
   (if matplotlib is there).
"""
import argparse
import os
import re
import subprocess
import sys

import h5py

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'run'))
from runlib import check, finish, fresh, run, small  # noqa: E402


def without_section(text, name):
    a = text.index("[%s]" % name)
    b = text.index("\n[", a + 1) + 1
    return text[:a] + text[b:]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    exe = os.path.abspath(a.exe)
    src = os.path.abspath(a.src)
    w = fresh(a.work)
    sim_ini = small(src)
    flow_ini = os.path.join(w, "small_flow.ini")
    text = open(sim_ini).read()
    with open(flow_ini, "w") as f:
        f.write(without_section(text, "post passive"))
    cmp = os.path.join(src, "driver", "scenarios", "fig3_compare.py")
    sh = os.path.join(src, "driver", "scenarios", "fig3.sh")

    # 1. check-ini
    rc, out, err = run("/usr/bin/python3", cmp, "check-ini", sim_ini, flow_ini, cwd=w)
    check(rc == 0 and "without post(s) passive" in out, "check-ini accepts small.ini minus "
          "[post passive] (%d) %s" % (rc, (out + err).strip()[-200:]))
    bad = os.path.join(w, "bad_flow.ini")
    with open(bad, "w") as f:
        f.write(open(flow_ini).read().replace("beta = 2.0e-4 1/mM", "beta = 1.5e-4 1/mM"))
    rc, out, err = run("/usr/bin/python3", cmp, "check-ini", sim_ini, bad, cwd=w)
    check(rc == 1 and "[species H2O2] beta" in out, "check-ini refuses a changed beta: exit 1 (%d), "
          "names [species H2O2] beta" % rc)

    # 2. the pipeline
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.run(["/bin/sh", sh, "-e", exe, "-s", sim_ini, "-f", flow_ini, "-o", w],
                       cwd=w, capture_output=True, text=True, timeout=300, env=env)
    check(p.returncode == 0, "fig3.sh: exit 0 (%d) %s" % (p.returncode, p.stderr.strip()[-300:]))
    with h5py.File(os.path.join(w, "flow.h5"), "r") as f:
        nsnap = len(f["fields"])
        check("post.passive.tip_z" not in f["timeseries"], "the flow run has no passive post")
    with h5py.File(os.path.join(w, "theory.h5"), "r") as f:
        r = f["rft"].attrs
        check(str(r["flow_mode"]).strip("b'") == "time-dependent" and r["snapshots_used"] == nsnap,
              "theory: time-dependent flow of all %d snapshots" % nsnap)
        fth, dth = f["analysis/passive"].attrs["f_mHz"], f["analysis/passive"].attrs["resolution_mHz"]
    with h5py.File(os.path.join(w, "theory_frozen.h5"), "r") as f:
        check(int(f["rft"].attrs["snapshot"]) == nsnap - 1, "frozen theory: the last snapshot")
    with h5py.File(os.path.join(w, "sim.h5"), "r") as f:
        fsim, dsim = f["analysis/passive"].attrs["f_mHz"], f["analysis/passive"].attrs["resolution_mHz"]
    summ = os.path.join(w, "summary.txt")
    txt = open(summ).read() if os.path.exists(summ) else ""
    got = {}
    for key, pat in (("sim", r"A simulation \(simulation\):\s+f = +([-\d.]+) mHz +\(resolution ([\d.e+-]+) mHz"),
                     ("th", r"B theory \(theory, time-dependent flow\):\s+f = +([-\d.]+) mHz +\(resolution ([\d.e+-]+) mHz"),
                     ("diff", r"difference B - simulation: ([-+\d.]+) mHz")):
        m = re.search(pat, txt)
        got[key] = [float(v) for v in m.groups()] if m else None
    check(got["sim"] is not None and abs(got["sim"][0] - fsim) <= 5e-5 and
          abs(got["sim"][1] - dsim) <= 1e-3 * dsim,
          "summary: simulation f = %s mHz (file: %.4f, resolution %.3g)" % (got["sim"], fsim, dsim))
    check(got["th"] is not None and abs(got["th"][0] - fth) <= 5e-5 and
          abs(got["th"][1] - dth) <= 1e-3 * dth,
          "summary: theory f = %s mHz (file: %.4f, resolution %.3g)" % (got["th"], fth, dth))
    check(got["diff"] is not None and abs(got["diff"][0] - (fth - fsim)) <= 1e-4,
          "summary: difference %s mHz = f_theory - f_sim = %.4f" % (got["diff"], fth - fsim))
    have_mpl = subprocess.run(["/usr/bin/python3", "-c", "import matplotlib"],
                              capture_output=True).returncode == 0
    if have_mpl:
        for png in ("fig3_compare.png", "flow_at_post.png"):
            q = os.path.join(w, png)
            check(os.path.exists(q) and os.path.getsize(q) > 10000, "%s written" % png)
    else:
        print("skip the figure checks: /usr/bin/python3 has no matplotlib")
    finish()


if __name__ == "__main__":
    main()
