#!/usr/bin/python3
"""tests/screen: scripts/oscillation_screen.py end to end (CTest, label unit).

usage: test_oscillation_screen.py --exe CHEMOPOST --src SOURCE_DIR --work DIR

A synthetic frozen flow on the paper's chamber (40 x 40 x 10 cells of 100 um, the
chamber of driver/scenarios/fig1.ini, which the screen uses for the passive post):
u = -A (x - x0, y - y0, 0) sin(2 pi z / H) (inward at the floor, outward above, like the
CAT post's plume; A (1 mm) = 5 um/s). The screen runs on 2 kappa_b (0.1, 1 pN mm^2) x 2
sites ((3,3), (4,1)) with 10 min of post time (transient 1 min), the screen's default
21 filament points:

1. the first run: exit 0, 4 cases, 4 JSON files, screen.csv with 4 rows in (kappa_b,
   distance) order with the documented first columns; each row's class, rule and f_mHz
   equal the case's rft file /analysis/passive attributes; x, y are the Fig. 2A sites
   (2 mm + n 4/9 mm); the --csv-copy is the same bytes; the figure exists;
2. a rerun does nothing ("new 0", no case started, no JSON or log touched) and writes
   the same CSV bytes;
3. resume: a screen stopped after 2 cases (--max-cases 2) and rerun runs the other 2 and
   ends with the same CSV as (1) except the wall_s column; a lost JSON (a killed case)
   is rerun alone;
4. a changed configuration (another transient) is refused with exit 1; --dry-run lists
   the 4 cases as done and writes nothing;
5. --plot-only with --sim: a coupled-model CSV in the documented format (kappa_b_pNmm2,
   n1, n2, class, f_mHz) gives a two-panel figure; a CSV without 'class' is refused.
"""
import argparse
import csv
import filecmp
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

FAILS = []


def check(cond, what):
    print("%s: %s" % ("ok  " if cond else "FAIL", what))
    if not cond:
        FAILS.append(what)


def write_flow(path):
    n = (40, 40, 10)
    dx = 100e-6
    with h5py.File(path, "w") as f:
        f.attrs["cells"] = np.array(n, dtype=np.int32)
        f.attrs["dx"] = dx
        f.attrs["origin"] = np.zeros(3)
        f.attrs["size"] = np.array(n, float) * dx
        x = (np.arange(n[0]) + 0.5) * dx - 2e-3
        y = (np.arange(n[1]) + 0.5) * dx - 2e-3
        z = (np.arange(n[2]) + 0.5) * dx
        Z, Y, X = np.meshgrid(z, y, x, indexing="ij")
        A = 5e-6 / 1e-3
        fz = np.sin(2 * np.pi * Z / 1e-3)
        u = np.stack([-A * X * fz, -A * Y * fz, np.zeros_like(X)], axis=-1)
        g = f.create_group("fields/000000")
        g.attrs["time"] = 600.0
        g.attrs["step"] = 1000
        g.create_dataset("u", data=u.astype(np.float64))


def read_csv(path, drop=()):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return [{k: v for k, v in r.items() if k not in drop} for r in rows]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    flow = os.path.join(a.work, "flow.h5")
    write_flow(flow)
    script = os.path.join(a.src, "scripts", "oscillation_screen.py")
    base = [sys.executable, script, "--exe", a.exe, "--flow", flow, "--sites", "3,3 4,1",
            "--kappa-min", "0.1", "--kappa-max", "1", "--per-decade", "1",
            "--duration", "10min", "--transient", "1min", "--jobs", "2"]

    def screen(out, *extra):
        p = subprocess.run(base + ["--out", out] + list(extra), stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True,
                           env=dict(os.environ, OMP_NUM_THREADS="1"))
        print("  $ screen --out %s %s -> %d" % (os.path.basename(out), " ".join(extra), p.returncode))
        for ln in p.stdout.splitlines():
            print("    | " + ln)
        return p.returncode, p.stdout

    # 1. first run
    out1 = os.path.join(a.work, "one")
    copy = os.path.join(a.work, "copy.csv")
    rc, txt = screen(out1, "--csv-copy", copy)
    check(rc == 0, "first run exits 0")
    check("running 4 cases" in txt, "first run starts 4 cases")
    cdir = os.path.join(out1, "cases")
    jsons = sorted(f for f in os.listdir(cdir) if f.endswith(".json"))
    check(len(jsons) == 4, "4 case JSON files (%d)" % len(jsons))
    check(not [f for f in os.listdir(cdir) if ".part" in f or f.endswith(".tmp")],
          "no partial files left")
    csv1 = os.path.join(out1, "screen.csv")
    rows = read_csv(csv1)
    check(len(rows) == 4, "screen.csv has 4 rows (%d)" % len(rows))
    for col in ("kappa_b_pNmm2", "n1", "n2", "x_mm", "y_mm", "class", "rule", "f_mHz",
                "peak_share", "n_cycles", "status"):
        check(rows and col in rows[0], "column %s" % col)
    order = [(float(r["kappa_b_pNmm2"]), float(r["r_mm"])) for r in rows]
    check(order == sorted(order), "rows in (kappa_b, distance) order")
    for r in rows:
        n1, n2 = int(r["n1"]), int(r["n2"])
        check(abs(float(r["x_mm"]) - (2 + n1 * 4 / 9)) < 1e-6 and
              abs(float(r["y_mm"]) - (2 + n2 * 4 / 9)) < 1e-6, "%s: site position" % r["case"])
        with h5py.File(os.path.join(cdir, r["case"] + ".h5"), "r") as f:
            at = f["analysis/passive"].attrs
            lab = at["label"]
            lab = lab.decode() if isinstance(lab, bytes) else str(lab)
            rule = at["rule"]
            rule = rule.decode() if isinstance(rule, bytes) else str(rule)
            fm = float(at["f_mHz"])
            kb = float(f["rft"].attrs["kappa_b_N_m2"])
            dur = float(f["timeseries/time"][-1])
        check(r["class"] == lab and r["rule"] == rule, "%s: class %s (%s) = the rft file's"
              % (r["case"], r["class"], r["rule"]))
        check((not np.isfinite(fm) and r["f_mHz"] == "") or
              (r["f_mHz"] != "" and abs(float(r["f_mHz"]) - fm) <= 1e-12 * abs(fm)),
              "%s: f_mHz = the rft file's" % r["case"])
        check(abs(kb / 1e-18 - float(r["kappa_b_pNmm2"])) < 1e-9 * kb / 1e-18,
              "%s: B = kappa_b in the rft file" % r["case"])
        check(abs(dur - 600) < 0.1, "%s: 10 min of post time (%g s)" % (r["case"], dur))
    check(filecmp.cmp(csv1, copy, shallow=False), "--csv-copy has the same bytes")
    check(os.path.getsize(os.path.join(out1, "oscillation_map.png")) > 10000, "the figure")

    # 2. rerun: nothing to do, same bytes
    before = {f: os.stat(os.path.join(cdir, f)).st_mtime_ns for f in os.listdir(cdir)}
    saved = open(csv1, "rb").read()
    rc, txt = screen(out1, "--no-figure")
    check(rc == 0, "rerun exits 0")
    check("done 4, failed 0, new 0" in txt and "running 0 cases" in txt, "rerun starts nothing")
    after = {f: os.stat(os.path.join(cdir, f)).st_mtime_ns for f in os.listdir(cdir)}
    check(before == after, "rerun touches no case file")
    check(open(csv1, "rb").read() == saved, "rerun writes the same CSV bytes")

    # 3. resume
    out2 = os.path.join(a.work, "two")
    rc, txt = screen(out2, "--max-cases", "2", "--no-figure")
    check(rc == 0 and len(read_csv(os.path.join(out2, "screen.csv"))) == 2, "stopped after 2 cases")
    rc, txt = screen(out2, "--no-figure")
    check(rc == 0 and "done 2, failed 0, new 2" in txt and "running 2 cases" in txt,
          "the rerun runs the 2 others")
    check(read_csv(os.path.join(out2, "screen.csv"), ("wall_s",)) == read_csv(csv1, ("wall_s",)),
          "resumed screen = uninterrupted one (but wall_s)")
    lost = sorted(f for f in os.listdir(os.path.join(out2, "cases")) if f.endswith(".json"))[1]
    os.remove(os.path.join(out2, "cases", lost))
    rc, txt = screen(out2, "--no-figure")
    check(rc == 0 and "running 1 cases" in txt and lost[:-5] in txt, "a lost case is rerun alone")
    check(read_csv(os.path.join(out2, "screen.csv"), ("wall_s",)) == read_csv(csv1, ("wall_s",)),
          "and the table is the same again")

    # 4. changed configuration, dry run
    rc, txt = screen(out1, "--transient", "2min")
    check(rc == 1 and "allow-changed" in txt, "a changed transient is refused (exit 1)")
    check(open(csv1, "rb").read() == saved, "the refused run leaves the CSV alone")
    rc, txt = screen(out1, "--dry-run")
    check(rc == 0 and txt.count(" done") >= 4 and "would run 0 cases" in txt, "--dry-run")

    # 5. the coupled model's panel
    sim = os.path.join(a.work, "sim.csv")
    with open(sim, "w") as fh:
        fh.write("kappa_b_pNmm2,n1,n2,class,f_mHz\n0.1,3,3,oscillatory,1.2\n0.1,4,1,stable,\n"
                 "1,3,3,highly damped,\n1,4,1,unstable,\n")
    fig2 = os.path.join(a.work, "both.png")
    p = subprocess.run([sys.executable, script, "--plot-only", csv1, "--sim", sim, "--figure", fig2],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    check(p.returncode == 0 and os.path.getsize(fig2) > 10000, "two-panel figure with --sim")
    bad = os.path.join(a.work, "bad.csv")
    with open(bad, "w") as fh:
        fh.write("kappa_b_pNmm2,n1,n2,label,f_mHz\n0.1,3,3,stable,\n")
    p = subprocess.run([sys.executable, script, "--plot-only", csv1, "--sim", bad, "--figure", fig2],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    check(p.returncode != 0 and "class" in p.stdout, "a sim CSV without 'class' is refused")

    print("%d failure(s)" % len(FAILS))
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main())
