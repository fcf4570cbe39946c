#!/usr/bin/python3
"""tests/run: the chemopost program end to end (CTest, label unit).

usage: test_run.py --exe CHEMOPOST --src SOURCE_DIR --work DIR CASE
CASE: errors | golden | threads | restart | layout
      (golden --write: write tests/run/golden_small.csv from a run instead)

Each case prints one line per check and ends with "N passed, N failed"; the exit
status is 1 if any check failed.
"""
import argparse
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from runlib import check, finish, fresh, h5_datasets, run, small  # noqa: E402











# ---- errors: exit codes and messages, nothing written ---------------------------------------
def case_errors(a):
    w = fresh(a.work)
    default = os.path.join(a.src, "driver", "scenarios", "default.ini")
    rc, out, err = run(a.exe, "info", default, cwd=w)
    check(rc == 0 and "tau" in out and "all checks passed" in out, "info default.ini: exit 0, prints tau")
    rc, out, err = run(a.exe, "--help", cwd=w)
    check(rc == 0 and all(c in out for c in ("info", "run", "plot", "--restart", "exit status")),
          "--help lists the commands, options and exit codes")
    rc, out, err = run(a.exe, cwd=w)
    check(rc == 2, "no command: exit 2 (usage)")
    rc, out, err = run(a.exe, "frobnicate", cwd=w)
    check(rc == 2 and "unknown command" in err, "unknown command: exit 2 with the message")
    rc, out, err = run(a.exe, "run", small(a.src), "--bogus", cwd=w)
    check(rc == 2 and "--bogus" in err, "unknown option: exit 2 naming it")
    cases = [
        ("unknown key", ["--set", "fluid.viscosity=1e-6 m^2/s"], "viscosity"),
        ("missing unit", ["--set", "fluid.nu=1e-6"], "unit"),
        ("tau <= 1/2", ["--set", "fluid.nu=1e-12 m^2/s"], "tau"),
    ]
    for name, sets, word in cases:
        for cmd in ("info", "run"):
            extra = ["--output", os.path.join(w, "x"), "--no-plot"] if cmd == "run" else []
            rc, out, err = run(a.exe, cmd, small(a.src), *sets, *extra, cwd=w)
            check(rc == 1 and word in err, f"{cmd} with {name}: exit 1, message mentions '{word}'"
                  + ("" if rc == 1 and word in err else f" (rc {rc}, stderr {err.strip()!r})"))
    rc, out, err = run(a.exe, "info", os.path.join(w, "missing.ini"), cwd=w)
    check(rc == 1 and "missing.ini" in err, "unreadable scenario: exit 1, names the file")
    for bad in ("/proc/chemopost_test/run", os.path.join(w, "no", "such", "dir", "run")):
        rc, out, err = run(a.exe, "run", small(a.src), "--output", bad, "--no-plot", cwd=w)
        check(rc == 4 and "output" in err, f"unwritable output '{bad}': exit 4 with the message"
              + ("" if rc == 4 else f" (rc {rc}, {err.strip()!r})"))
    check(os.listdir(w) == [], "nothing was written by the failing commands")
    # a body force far too strong for a closed box: the watchdog stops the run
    rc, out, err = run(a.exe, "run", small(a.src), "--set", "body_force.force_density=3000, 0, 0 N/m^3",
                       "--output", os.path.join(w, "unstable"), "--no-plot", "--quiet", cwd=w)
    check(rc == 3 and "unstable at step" in err and "cell (" in err,
          "instability: exit 3, message names the step, time and cell")
    try:
        with h5py.File(os.path.join(w, "unstable.h5"), "r") as f:
            ok = f["timeseries/time"].shape[0] >= 1
    except Exception:  # noqa: BLE001
        ok = False
    check(ok, "the unstable run's HDF5 was closed cleanly (opens, holds the first row)")


# ---- golden: the time series of the small run ------------------------------------------------
def read_series(path):
    with h5py.File(path, "r") as f:
        g = f["timeseries"]
        cols = [c.decode() if isinstance(c, bytes) else str(c) for c in g.attrs["columns"]]
        return cols, {c: g[c][:] for c in cols}


def case_golden(a):
    w = fresh(a.work)
    prefix = os.path.join(w, "small")
    rc, out, err = run(a.exe, "run", small(a.src), "--output", prefix, "--no-plot", "--quiet",
                       "--threads", "1", cwd=w)
    check(rc == 0, "small run exits 0" + ("" if rc == 0 else ": " + err))
    if rc != 0:
        return
    cols, data = read_series(prefix + ".h5")
    ref = os.path.join(a.src, "tests", "run", "golden_small.csv")
    if a.write:
        with open(ref, "w") as f:
            f.write("# tests/run/golden_small.csv: time series of tests/run/small.ini, "
                    "double build, 1 thread (test_run.py golden --write)\n")
            f.write(",".join(cols) + "\n")
            for i in range(len(data["time"])):
                f.write(",".join("%.17g" % data[c][i] for c in cols) + "\n")
        print("wrote " + ref)
        return
    with open(ref) as f:
        lines = [l for l in f if not l.startswith("#")]
    rcols = lines[0].strip().split(",")
    rdat = np.array([[float(v) for v in l.strip().split(",")] for l in lines[1:]])
    check(rcols == cols, "columns match the reference")
    if rcols != cols:
        return
    check(rdat.shape[0] == len(data["time"]), f"{rdat.shape[0]} rows as the reference")
    # double: 1e-10 relative. The Release build that wrote the file gives the same bits;
    # other flags do not (the Asan build, -O1 and other FMA contraction: u_max, a maximum
    # over cells of the k_s = 2 scene, differed by 2.3e-12 in CI, 2026-12-13), and the
    # margin absorbs another -march. float: 1e-4 of the column's largest magnitude.
    flt = "(float)" in run(a.exe, "--version")[1]
    tol = 1e-4 if flt else 1e-10
    worst = 0.0
    for k, c in enumerate(cols):
        r = rdat[:, k]
        scale = max(np.max(np.abs(r)), 1e-300)
        e = np.max(np.abs(data[c] - r) / np.maximum(np.abs(r), scale if flt else 1e-300)) if len(r) else 0
        worst = max(worst, e)
        check(e <= tol, f"column {c}: largest relative difference {e:.3g} <= {tol:g}")
    print(f"worst relative difference {worst:.3g} ({'float' if flt else 'double'} build)")


# ---- threads: 1 and 2 threads give the same datasets bitwise -------------------------------
def datasets(path):
    return h5_datasets(path)


def case_threads(a):
    w = fresh(a.work)
    res = {}
    for t in ("1", "2"):
        p = os.path.join(w, "t" + t)
        rc, out, err = run(a.exe, "run", small(a.src), "--output", p, "--no-plot", "--quiet",
                           "--threads", t, cwd=w)
        check(rc == 0, f"{t} thread(s): exit 0")
        res[t] = datasets(p + ".h5")
    check(sorted(res["1"]) == sorted(res["2"]), f"same {len(res['1'])} datasets")
    diff = [k for k in res["1"] if k in res["2"] and
            not (np.array_equal(res["1"][k], res["2"][k]) and res["1"][k].dtype == res["2"][k].dtype)]
    check(not diff, "every dataset bitwise identical" + (f" (differ: {diff[:5]})" if diff else ""))
    c1 = open(os.path.join(w, "t1.ckpt"), "rb").read()
    c2 = open(os.path.join(w, "t2.ckpt"), "rb").read()
    check(c1 == c2, "final checkpoints (populations, fields, beads) bitwise identical")


# ---- restart: SIGKILL after a checkpoint, continue, compare with an uninterrupted run -----
# 10 000 steps (it was 30 000: three runs of it needed ~20 s of CPU, and at nice 19 beside
# three full-speed jobs on the 2 cores the case hit its 120 s timeout, 2026-12-22)
LONG = ["--set", "run.duration=16.7 s", "--set", "run.output_interval=0.334 s",
        "--set", "run.checkpoint_interval=1.67 s", "--set", "run.snapshot_interval=10.02 s"]


def case_restart(a):
    w = fresh(a.work)
    ref, cut = os.path.join(w, "ref"), os.path.join(w, "cut")
    t0 = time.time()
    rc, out, err = run(a.exe, "run", small(a.src), *LONG, "--output", ref, "--no-plot", "--quiet",
                       "--threads", "1", cwd=w)
    check(rc == 0, "uninterrupted run exits 0 (%.1f s)" % (time.time() - t0))
    p = subprocess.Popen([a.exe, "run", small(a.src), *LONG, "--output", cut, "--no-plot", "--quiet",
                          "--threads", "1"], cwd=w, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # Kill at a moment of the run's progress, not of the clock: once its SECOND checkpoint
    # has replaced the first (a new inode: tmp + rename), then one output interval later,
    # so rows after the checkpoint exist and must be dropped. 8 of its 10 checkpoint
    # intervals are still ahead, so a fast machine cannot finish the run before the kill
    # (a fixed 0.3 s did, in float on a quiet machine: 10 000 steps take ~0.5 s there).
    t0 = time.time()
    first = None
    while p.poll() is None and time.time() - t0 < 60:
        try:
            ino = os.stat(cut + ".ckpt").st_ino
        except FileNotFoundError:
            ino = None
        if first is None:
            first = ino
        elif ino is not None and ino != first:
            break
        time.sleep(0.001)
    time.sleep(0.005)
    killed = p.poll() is None
    if killed:
        p.send_signal(signal.SIGKILL)
    p.wait()
    check(killed, "run killed with SIGKILL after its first checkpoint")
    try:
        with h5py.File(cut + ".h5", "r") as f:
            n = f["timeseries/time"].shape[0]
        check(n > 0, f"the killed run's HDF5 opens with h5py ({n} rows)")
    except Exception as e:  # noqa: BLE001
        check(False, f"the killed run's HDF5 opens with h5py: {e}")
    rc, out, err = run(a.exe, "run", small(a.src), *LONG, "--output", cut, "--restart", cut + ".ckpt",
                       "--no-plot", "--quiet", "--threads", "1", cwd=w)
    check(rc == 0 and "restart:" in out, "restart exits 0" + ("" if rc == 0 else ": " + err))
    a_ck = open(ref + ".ckpt", "rb").read()
    b_ck = open(cut + ".ckpt", "rb").read()
    check(a_ck == b_ck, "final state (populations, forces, C, beads, counters) bitwise identical")
    da, db = datasets(ref + ".h5"), datasets(cut + ".h5")
    ts = [k for k in da if k.startswith("timeseries/") or k.startswith("particles/posts/position")
          or k.startswith("fields/")]
    bad = [k for k in ts if k not in db or not np.array_equal(da[k], db[k])]
    check(not bad, f"{len(ts)} time-series/trajectory/snapshot datasets identical to the "
          "uninterrupted run" + (f" (differ: {bad[:4]})" if bad else ""))
    rc, out, err = run(a.exe, "run", small(a.src), "--set", "post passive.kappa_b=0.1 pN mm^2",
                       "--output", os.path.join(w, "other"), "--restart", cut + ".ckpt", "--no-plot",
                       cwd=w)
    check(rc == 1 and "scenario" in err, "a checkpoint of another scenario is refused (exit 1)")


# ---- layout: XDMF references resolve, H5MD groups, analysis -------------------------------
def case_layout(a):
    import re
    w = fresh(a.work)
    prefix = os.path.join(w, "small")
    rc, out, err = run(a.exe, "run", small(a.src), "--output", prefix, "--no-plot", "--quiet", cwd=w)
    check(rc == 0, "small run exits 0")
    with h5py.File(prefix + ".h5", "r") as f:
        for g in ("h5md", "h5md/author", "h5md/creator", "particles/posts/box",
                  "particles/posts/position/value", "particles/posts/position/step",
                  "particles/posts/position/time"):
            check(g in f, f"/{g} exists")
        check(tuple(f["h5md"].attrs["version"]) == (1, 1), "H5MD version 1.1")
        nfr = f["particles/posts/position/value"].shape[0]
        check(nfr == f["timeseries/time"].shape[0], f"one H5MD frame per output row ({nfr})")
        check("scenario" in f.attrs and "[post passive]" in str(f.attrs["scenario"]),
              "root attribute scenario holds the INI text")
        check("tau" in f["parameters"].attrs, "/parameters has tau")
        an = f["analysis/passive"].attrs if "analysis/passive" in f else {}
        check("label" in an and "f_mHz" in an and "resolution_mHz" in an,
              "/analysis/passive has label, f_mHz, resolution_mHz")
        act = f["analysis/active"].attrs if "analysis/active" in f else {}
        check("label" in act, "the coated post is classed too (/analysis/active)")
        labels = {p: f[f"analysis/{p}"].attrs["label"] for p in ("active", "passive")
                  if f"analysis/{p}" in f and "label" in f[f"analysis/{p}"].attrs}
    # the table of single runs (driver/plot/summarise_runs.py) lists both posts
    rc, out, err = run("/usr/bin/python3",
                       os.path.join(a.src, "driver", "plot", "summarise_runs.py"), prefix + ".h5", cwd=w)
    rows = [r.split(",") for r in out.strip().splitlines()]
    got = {r[1]: r[2] for r in rows[1:] if len(r) > 2}
    check(rc == 0 and rows and rows[0][:3] == ["run", "post", "label"] and got == labels,
          f"summarise_runs.py: one row per post with its label ({got} vs {labels}; rc {rc} {err.strip()[:80]})")
    with h5py.File(prefix + ".h5", "r") as f:
        check(len(f["fields"]) == 5, f"5 snapshots (steps 0, 500, ..., 2000): {len(f['fields'])}")
        xmf = open(prefix + ".xmf").read()
        refs = re.findall(r'Format="HDF">([^<]+)</DataItem>', xmf)
        check(len(refs) > 0, f"XDMF has {len(refs)} HDF references")
        bad, nfile = [], 0
        for r in refs:
            fn, path = r.split(":", 1)
            if fn == "small.h5":
                ok = path.lstrip("/") in f
            else:  # a snapshot file small.fields/NNNNNN.h5, the group /fields/NNNNNN inside
                m = re.fullmatch(r"small\.fields/(\d{6})\.h5", fn)
                ok = bool(m) and path.startswith("/fields/" + m.group(1) + "/")
                if ok:
                    nfile += 1
                    with h5py.File(os.path.join(w, fn), "r") as g:
                        ok = path.lstrip("/") in g
            if not ok:
                bad.append(r)
        check(not bad and nfile > 0, f"every XDMF reference resolves ({nfile} into the snapshot files)"
              + (f" (bad: {bad[:3]})" if bad else ""))
        links = [f["fields"].get(k, getlink=True) for k in f["fields"]]
        check(all(isinstance(l, h5py.ExternalLink) and l.filename == f"small.fields/{k}.h5"
                  and l.path == f"/fields/{k}" for k, l in zip(f["fields"], links)),
              "/fields/NNNNNN are external links to small.fields/NNNNNN.h5:/fields/NNNNNN (relative)")
    ck = prefix + ".ckpt"
    check(os.path.exists(ck) and not os.path.exists(ck + ".tmp"), "checkpoint written, no .tmp left")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--write", action="store_true")
    ap.add_argument("case", choices=["errors", "golden", "threads", "restart", "layout"])
    a = ap.parse_args()
    a.exe = os.path.abspath(a.exe)
    a.src = os.path.abspath(a.src)
    a.work = os.path.abspath(a.work)
    globals()["case_" + a.case](a)
    finish()


if __name__ == "__main__":
    main()
