#!/usr/bin/python3
"""tests/sweep: chemopost sweep end to end (CTest, label unit).

usage: test_sweep.py --exe CHEMOPOST --src SOURCE_DIR --work DIR [--ref DIR] CASE
CASE: run          a 2 x 2 sweep of tests/run/small.ini: summary rows, files, markers, skip on
                   rerun, refusal of a changed sweep file (also the reference of the others)
      term | kill | orphan
                   the same sweep stopped mid-way (SIGTERM to the sweep; SIGKILL of the sweep
                   and its runs, like a machine death; SIGKILL of the sweep alone), then run
                   again: it must end with the summary of the uninterrupted one (--ref DIR)
      errors       sweep-file errors: exit 1 and a message naming file:line and the key

Each case prints one line per check and ends with "N passed, N failed".
"""
import argparse
import csv
import glob
import os
import signal
import subprocess
import sys
import time

import h5py

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "run"))
from runlib import check, finish, fresh, run, small  # noqa: E402

# The plot's required columns (driver/plot/README.md) and the ones the sweep adds.
PLOT_COLUMNS = ["case", "x", "y", "label", "frequency_mHz", "unit", "panel", "df_mHz", "rule",
                "post", "file"]
CLASSES = {"stable", "damped", "highly damped", "oscillatory", "unstable", "none"}
# small.ini: 12 x 12 x 8 cells of 0.1 mm, CAT post at (0.6, 0.6) mm, passive post moved to
# (0.3 + 0.6 n1, 0.3 + 0.6 n2) mm. 1000 steps per case, a checkpoint every 250: a case takes
# about half a second, and a stop after its first checkpoint lands mid-case.
SITES = [(0, 0), (0, 1), (1, 0), (1, 1)]


def sweep_text(src):
    return f"""; the 2 x 2 sweep of tests/sweep
[sweep]
base = {small(src)}
post = passive
title = tests/sweep

[sites]
; the four sites 0.42 mm from the CAT post at (0.6, 0.6) mm
n1 = 0..1
n2 = 0..1
; outside the 2 x 2: excludes nothing (the syntax is checked)
exclude = 2 2
where = all
origin = 0.3 mm, 0.3 mm
spacing = 0.6 mm

[set]
; 1000 steps, a checkpoint every 250, the transient as in small.ini
run.duration = 1.67 s
run.checkpoint_interval = 0.4175 s
"""


def write_sweep(w, src, text=None):
    p = os.path.join(w, "sweep.ini")
    with open(p, "w") as f:
        f.write(text if text is not None else sweep_text(src))
    return p


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def sweep_cmd(a, sw, out, *extra, jobs=2):
    return [a.exe, "sweep", sw, "--output", out, "--jobs", str(jobs), "--threads", "1", "--no-plot",
            *extra]


# ---- run: end to end --------------------------------------------------------------------------
def case_run(a):
    w = fresh(a.work)
    sw = write_sweep(w, a.src)
    out = os.path.join(w, "out")
    rc, so, se = run(a.exe, "sweep", sw, "--output", out, "--dry-run", cwd=w)
    check(rc == 0 and "4 cases" in so and all(f"n1={i}_n2={j}" in so for i, j in SITES),
          "--dry-run lists the 4 cases" + ("" if rc == 0 else f" (rc {rc}: {se.strip()})"))
    check(not os.path.exists(out), "--dry-run writes nothing")
    t0 = time.time()
    p = subprocess.run([a.exe, "sweep", sw, "--output", out, "--jobs", "2", "--threads", "1"],
                       cwd=w, capture_output=True, text=True, timeout=120)
    check(p.returncode == 0, "the sweep exits 0 (%.1f s)" % (time.time() - t0)
          + ("" if p.returncode == 0 else f": {p.stdout[-600:]} {p.stderr[-600:]}"))
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("[")]
    check(sum("started" in ln for ln in lines) == 4 and sum(": done in" in ln for ln in lines) == 4,
          "one progress line per case start and per case end")
    csvp = os.path.join(out, "summary.csv")
    r = rows(csvp)
    hdr = open(csvp).readline().strip().split(",")
    check(hdr[:len(PLOT_COLUMNS)] == PLOT_COLUMNS, "summary.csv has the plot's columns first: "
          + ",".join(hdr[:len(PLOT_COLUMNS)]))
    act = [x for x in r if x["status"] == "active"]
    pas = [x for x in r if x["status"] != "active"]
    check(len(act) == 1 and act[0]["label"] == "CAT" and abs(float(act[0]["x"]) - 0.6) < 1e-9
          and abs(float(act[0]["y"]) - 0.6) < 1e-9 and act[0]["unit"] == "mm",
          "one row marks the CAT post at (0.6, 0.6) mm with its enzyme as label")
    names = [x["case"] for x in pas]
    check(names == [f"n1={i}_n2={j}" for i, j in SITES], f"one row per case, in case order: {names}")
    ok = all(abs(float(x["x"]) - (0.3 + 0.6 * i)) < 1e-9 and abs(float(x["y"]) - (0.3 + 0.6 * j)) < 1e-9
             for x, (i, j) in zip(pas, SITES))
    check(ok, "each row's x, y is the site's anchor (0.3 mm + n 0.6 mm), in mm")
    check(all(x["label"] in CLASSES and x["status"] == "done" and x["post"] == "passive" for x in pas),
          "labels are classes: " + ", ".join(sorted({x["label"] for x in pas})))
    # the labels are those of each run file's /analysis
    same = True
    for x in pas:
        with h5py.File(os.path.join(out, x["file"]), "r") as f:
            g = f["analysis/passive"]
            lab = g.attrs["label"]
            lab = lab.decode() if isinstance(lab, bytes) else str(lab)
            fr = float(g.attrs["f_mHz"])
            same &= lab == x["label"] and (x["frequency_mHz"] == "" if fr != fr else
                                           abs(float(x["frequency_mHz"]) - fr) <= 1e-5 * abs(fr))
    check(same, "label and frequency_mHz equal each case file's /analysis/passive (to the CSV's 6 digits)")
    with h5py.File(os.path.join(out, "summary.h5"), "r") as f:
        g = f["summary"]
        cases = [c.decode() if isinstance(c, bytes) else c for c in g["case"][()]]
        check(cases == [x["case"] for x in r] and all(c in g for c in PLOT_COLUMNS)
              and g["x"].shape == (len(r),),
              "summary.h5 /summary holds the same table (one dataset per column)")
    for i, j in SITES:
        stem = os.path.join(out, "cases", f"n1={i}_n2={j}")
        have = all(os.path.exists(stem + e) for e in (".h5", ".log", ".done", ".ckpt"))
        check(have, f"case n1={i}_n2={j}: run file, log, done marker, checkpoint")
    png = os.path.join(out, "summary_state.png")
    check(os.path.exists(png) or "note:" in p.stdout, "the state diagram is drawn (or a note says why not)")
    # a rerun skips every finished case
    p2 = subprocess.run(sweep_cmd(a, sw, out), cwd=w, capture_output=True, text=True, timeout=60)
    check(p2.returncode == 0 and "started" not in p2.stdout and "4 done" in p2.stdout,
          "a rerun starts nothing: 4 done")
    check(rows(csvp) == r, "and rewrites the same summary")
    # the reference for term / kill / orphan
    with open(os.path.join(w, "reference.csv"), "w") as f:
        f.write(open(csvp).read())
    # a changed sweep file is refused, unless --allow-changed (then unchanged cases are kept)
    write_sweep(w, a.src, sweep_text(a.src) + "; a changed comment\n")
    p3 = subprocess.run(sweep_cmd(a, sw, out), cwd=w, capture_output=True, text=True, timeout=60)
    check(p3.returncode == 1 and "different sweep" in p3.stderr and "--allow-changed" in p3.stderr,
          "a changed sweep file is refused (exit 1, names --allow-changed)")
    p4 = subprocess.run(sweep_cmd(a, sw, out, "--allow-changed"), cwd=w, capture_output=True,
                        text=True, timeout=60)
    check(p4.returncode == 0 and "started" not in p4.stdout and rows(csvp) == r,
          "--allow-changed keeps the 4 cases whose scenario and overrides did not change")
    write_sweep(w, a.src, sweep_text(a.src).replace("0.4175 s", "0.835 s"))
    rc, so, se = run(a.exe, "sweep", sw, "--output", out, "--dry-run", cwd=w)
    states = [ln.split()[1] for ln in so.splitlines() if ln.startswith("  n1=")]
    check(rc == 0 and states == ["new"] * 4,
          f"a changed [set] makes every case new again (--dry-run states: {states})")


# ---- term / kill / orphan: stopped mid-way, resumed ------------------------------------------
def case_resume(a, mode):
    w = fresh(a.work)
    sw = write_sweep(w, a.src)
    out = os.path.join(w, "out")
    ref = os.path.join(a.ref, "reference.csv")
    check(os.path.exists(ref), "the reference summary of sweep_run exists")
    # one case at a time: the second starts when the first is done, so its first checkpoint
    # (at 1/4 of it) comes well before its end
    p = subprocess.Popen(sweep_cmd(a, sw, out, jobs=1), cwd=w, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, start_new_session=True)
    # stop once a case is done and another has a checkpoint but is not done
    t0 = time.time()
    cdir = os.path.join(out, "cases")
    while p.poll() is None and time.time() - t0 < 60:
        done = glob.glob(os.path.join(cdir, "*.done"))
        part = [c for c in glob.glob(os.path.join(cdir, "*.ckpt"))
                if not os.path.exists(c[:-5] + ".done")]
        if done and part:
            break
        time.sleep(0.005)
    alive = p.poll() is None
    if mode == "term":
        p.send_signal(signal.SIGTERM)
    elif mode == "kill":
        os.killpg(p.pid, signal.SIGKILL)  # the sweep and its runs, as a machine death
    else:
        p.send_signal(signal.SIGKILL)  # the sweep alone: its runs must stop by themselves
    so, _ = p.communicate(timeout=60)
    check(alive, f"the sweep was stopped ({mode}) with a case done and another one part-way")
    if mode == "term":
        check(p.returncode == 143 and "rerun the same command" in so,
              "SIGTERM: exit 143, stopped runs wrote their checkpoints, says how to continue"
              + ("" if p.returncode == 143 else f" (rc {p.returncode}: {so[-400:]})"))
    else:
        check(p.returncode == -signal.SIGKILL, "SIGKILL: the sweep died")
    n_done = len(glob.glob(os.path.join(cdir, "*.done")))
    check(1 <= n_done < 4, f"{n_done} of 4 cases were done at the stop")
    p2 = subprocess.run(sweep_cmd(a, sw, out), cwd=w, capture_output=True, text=True, timeout=120)
    check(p2.returncode == 0, "the rerun exits 0" + ("" if p2.returncode == 0 else
                                                      f": {p2.stdout[-600:]} {p2.stderr[-400:]}"))
    check(f"resuming: {n_done} done" in p2.stdout, f"the rerun keeps the {n_done} finished case(s)")
    check("continued from its checkpoint" in p2.stdout,
          "a case with a checkpoint and no done marker is continued with --restart")
    check(p2.stdout.count("started") == 4 - n_done, f"only the {4 - n_done} unfinished cases run")
    got, want = open(os.path.join(out, "summary.csv")).read(), open(ref).read()
    check(got == want, "the summary equals the uninterrupted sweep's" +
          ("" if got == want else f"\n--- got\n{got}--- want\n{want}"))


# ---- errors ----------------------------------------------------------------------------------
def case_errors(a):
    w = fresh(a.work)
    rc, so, se = run(a.exe, "sweep", cwd=w)
    check(rc == 2 and "no sweep file" in se, "no sweep file: exit 2")
    rc, so, se = run(a.exe, "sweep", "x.ini", "--bogus", cwd=w)
    check(rc == 2 and "--bogus" in se, "unknown option: exit 2 naming it")
    rc, so, se = run(a.exe, "sweep", "x.ini", "--jobs", "0", cwd=w)
    check(rc == 2 and "--jobs" in se, "--jobs 0: exit 2")
    rc, so, se = run(a.exe, "sweep", os.path.join(w, "missing.ini"), cwd=w)
    check(rc == 1 and "missing.ini" in se, "unreadable sweep file: exit 1, names it")
    good = sweep_text(a.src)
    # (what, sweep text, a text on the line the message must name, a word it must hold)
    cases = [
        ("unknown section", good.replace("[sites]", "[site]"), "[site]", "did you mean [sites]"),
        ("unknown [sites] key", good.replace("spacing =", "spacng ="), "spacng", "did you mean 'spacing'"),
        ("unknown [sweep] key", good.replace("title =", "titel ="), "titel", "did you mean 'title'"),
        ("no base", good.replace(f"base = {small(a.src)}\n", ""), None, "base = SCENARIO.ini"),
        ("unreadable base", good.replace(small(a.src), "nothere.ini"), "nothere.ini", "nothere.ini"),
        ("post not in the base", good.replace("post = passive", "post = pasive"), "pasive",
         "did you mean 'passive'"),
        ("bad n1", good.replace("n1 = 0..1", "n1 = 0...x"), "0...x", "a range 'a..b'"),
        ("bad exclude", good.replace("exclude = 2 2", "exclude = 2"), "exclude = 2", "pairs 'n1 n2'"),
        ("bad where", good.replace("where = all", "where = n1 > n2"), "where", "n1>n2"),
        ("bad spacing", good.replace("0.6 mm\n", "0.6\n"), "spacing", "unit"),
        ("unknown scenario key in [set]", good + "fluid.viscosity = 1e-6 m^2/s\n", "viscosity",
         "nu"),
        ("bad value in [vary]", good + "[vary]\npost passive.kappa_b = 0.057 pN mm^2 | 0.035\n",
         "| 0.035", "value 2"),
        ("empty [vary] value", good + "[vary]\npost passive.kappa_b = 0.057 pN mm^2 |\n", "|",
         "empty"),
        ("'*' with no such section", good + "[panel a]\narray *.kappa_b = 1 pN mm^2\n", "array *",
         "no [array NAME] section"),
        ("bad value in a panel", good + "[panel a]\npost *.kappa_b = -1 pN mm^2\n", "post *",
         "kappa_b"),
        ("site outside the chamber", good.replace("spacing = 0.6 mm", "spacing = 1.2 mm"), "[sites]",
         "case n1=0_n2=1"),
        ("panel without a name", good + "[panel]\n", "[panel]", "needs a name"),
        ("bad panel name", good + "[panel a/b]\n", "[panel a/b]", "panel name"),
        ("bad target", good + "duration = 1 s\n", "duration = 1 s", "SECTION.KEY"),
    ]
    for name, text, on, word in cases:
        where = "sweep.ini"
        if on is not None:
            where = "sweep.ini:%d:" % next(i for i, ln in enumerate(text.splitlines(), 1) if on in ln)
        sw = write_sweep(w, a.src, text)
        rc, so, se = run(a.exe, "sweep", sw, "--output", os.path.join(w, "o"), "--dry-run", cwd=w)
        ok = rc == 1 and where in se and word in se
        check(ok, f"{name}: exit 1, message has '{where}' and '{word}'"
              + ("" if ok else f" (rc {rc}: {se.strip()!r})"))
    sw = write_sweep(w, a.src)
    rc, so, se = run(a.exe, "sweep", sw, "--output", os.path.join(w, "o"), "--dry-run",
                     "--set", "fluid.nu=1e-6", cwd=w)
    check(rc == 1 and "--set" in se and "unit" in se, "a bad --set: exit 1, names --set"
          + ("" if rc == 1 else f" (rc {rc}: {se.strip()!r})"))
    check(not os.path.exists(os.path.join(w, "o")), "nothing was written by the failing commands")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--ref", help="the work folder of the run case (its reference.csv)")
    ap.add_argument("case", choices=["run", "term", "kill", "orphan", "errors"])
    a = ap.parse_args()
    a.exe = os.path.abspath(a.exe)
    if a.case == "run":
        case_run(a)
    elif a.case == "errors":
        case_errors(a)
    else:
        case_resume(a, a.case)
    finish()


if __name__ == "__main__":
    main()
