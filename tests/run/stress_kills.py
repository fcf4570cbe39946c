#!/usr/bin/python3
"""tests/run: the kill stress test of issue 19 (CTest label long: `ctest -L long -R stress`).

usage: stress_kills.py --exe CHEMOPOST --src SOURCE_DIR --work DIR [--kills N] [--streams S]
                       [--per-trial K] [--seed SEED] [--minutes M]

S streams (default 2: two runs at once, as when the in-place run file was torn) each repeat
trials until N kills (default 2000, or $CP_STRESS_KILLS) are reached in all (or, with
--minutes, no new trial starts after M minutes). A trial is the
small.ini run of test_faults.py `kills` (1000 steps, a row every 2 steps, a checkpoint every 30,
a snapshot every 50) under its own prefix: started, SIGKILLed at a random moment, continued with --restart
from its checkpoint, killed again, K times (default 8), then run to the end and compared bitwise
with an uninterrupted run (checkpoint bytes, time series, trajectories, snapshots). 30 % of the
kills fall in the first 150 ms of a process (inside a restart's rebuild of the run file and its
first publishes), the others 0..30 ms after its 1st..4th checkpoint (wait_for_kill: progress,
not wall time, so that load does not shift them).

A run file counts as lost when, after a kill, it is missing although a checkpoint exists, does
not open (h5py), holds columns of different lengths or a time column that does not increase, has
a link to a snapshot file that does not read back whole, or when --restart then fails or the
trial's end differs from the uninterrupted run. The last line is
"lost or unopenable run files: L in N kills"; exit 1 if L > 0. Run it under nice -n 19.
"""
import argparse
import os
import random
import subprocess
import sys
import threading
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from runlib import fresh, small, snapshot_files  # noqa: E402
from test_faults import (COMMON, FAST, ckpt_complete, datasets, series_state,  # noqa: E402
                         sigkill, wait_for_kill)

LOCK = threading.Lock()
T0 = time.time()
TOTAL = {"kills": 0, "restarts": 0, "lost": 0, "trials": 0}


def note(msg):
    with LOCK:
        print(msg)
        sys.stdout.flush()


def file_problem(prefix):
    """'' if the run file of prefix is whole after a kill, else why not."""
    h5, ck = prefix + ".h5", prefix + ".ckpt"
    if not os.path.exists(h5):
        return "run file missing beside a checkpoint" if os.path.exists(ck) else ""
    ok, rows, why = series_state(h5)
    if not ok:
        return f"time series: {why}"
    whole, bad, _ = snapshot_files(prefix)
    try:
        with h5py.File(h5, "r") as f:
            linked = sorted(f["fields"]) if "fields" in f else []
    except Exception as e:  # noqa: BLE001
        return f"/fields: {e}"
    dangling = [k for k in linked if k not in whole]
    if bad or dangling:
        return f"snapshot files bad {list(bad)[:2]}, links dangling {dangling[:3]}"
    if os.path.exists(ck) and ckpt_complete(ck):
        return f"checkpoint: {ckpt_complete(ck)}"
    return ""


def final_problem(a, ref, prefix):
    """Run prefix to its end (restart) and compare it with ref: '' if bitwise equal."""
    args = [a.exe, "run", small(a.src), *FAST, "--output", prefix, *COMMON]
    if os.path.exists(prefix + ".ckpt"):
        args += ["--restart", prefix + ".ckpt"]
    p = subprocess.run(args, cwd=a.work, capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        return f"final run exit {p.returncode}: {p.stderr.strip()[:200]}"
    if open(ref + ".ckpt", "rb").read() != open(prefix + ".ckpt", "rb").read():
        return "final checkpoint differs"
    da, db = datasets(ref + ".h5"), datasets(prefix + ".h5")
    bad = [k for k in da if k not in db or isinstance(db[k], str) or not np.array_equal(da[k], db[k])]
    extra = [k for k in db if k not in da]
    return f"datasets differ {bad[:3]} extra {extra[:3]}" if bad or extra else ""


def trial(a, ref, prefix, rng, t_ref):
    """One trial: up to per_trial kills, then the end; returns (kills, restarts, lost)."""
    for ext in (".h5", ".ckpt", ".xmf"):
        if os.path.exists(prefix + ext):
            os.unlink(prefix + ext)
    kills = restarts = lost = 0
    for _ in range(a.per_trial):
        resumed = os.path.exists(prefix + ".ckpt")
        args = [a.exe, "run", small(a.src), *FAST, "--output", prefix, *COMMON]
        if resumed:
            args += ["--restart", prefix + ".ckpt"]
        p = subprocess.Popen(args, cwd=a.work, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        delay = wait_for_kill(p, prefix + ".ckpt", rng)
        if p.poll() is not None:  # finished (or failed) before its kill
            err = p.stderr.read()
            p.stderr.close()
            if p.returncode != 0:
                lost += 1
                note(f"LOST {prefix}: a {'restart' if resumed else 'run'} exited {p.returncode} "
                     f"before its kill: {err.strip()[:200]}")
            break
        sigkill(p)
        kills += 1
        restarts += resumed
        why = file_problem(prefix)
        if why:
            lost += 1
            keep = f"{prefix}.lost{TOTAL['lost'] + lost}.h5"
            if os.path.exists(prefix + ".h5"):
                os.replace(prefix + ".h5", keep)
            note(f"LOST {prefix}: kill at {delay:.3f} s into a {'restart' if resumed else 'fresh run'}: "
                 f"{why} (kept as {keep})")
            return kills, restarts, lost
    why = final_problem(a, ref, prefix)
    if why:
        lost += 1
        note(f"LOST {prefix}: {why}")
    return kills, restarts, lost


def stream(a, ref, k, t_ref):
    rng = random.Random(a.seed * 1000 + k)
    prefix = os.path.join(a.work, f"s{k}")
    while True:
        with LOCK:
            if TOTAL["kills"] >= a.kills or (a.minutes and time.time() - T0 > 60 * a.minutes):
                return
        kills, restarts, lost = trial(a, ref, prefix, rng, t_ref)
        with LOCK:
            TOTAL["kills"] += kills
            TOTAL["restarts"] += restarts
            TOTAL["lost"] += lost
            TOTAL["trials"] += 1
            if TOTAL["trials"] % 10 == 0:
                print(f"{time.strftime('%H:%M:%S')} {TOTAL['trials']} trials, {TOTAL['kills']} kills "
                      f"({TOTAL['restarts']} into restarts), {TOTAL['lost']} lost")
                sys.stdout.flush()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--kills", type=int, default=int(os.environ.get("CP_STRESS_KILLS", "2000")))
    ap.add_argument("--streams", type=int, default=2)
    ap.add_argument("--per-trial", type=int, default=8)
    ap.add_argument("--seed", type=int, default=int(os.environ.get("CP_FAULT_SEED", "19")))
    ap.add_argument("--minutes", type=float, default=0, help="no new trial after this (0: none)")
    a = ap.parse_args()
    a.exe, a.src, a.work = map(os.path.abspath, (a.exe, a.src, a.work))
    fresh(a.work)
    ref = os.path.join(a.work, "ref")
    t0 = time.time()
    p = subprocess.run([a.exe, "run", small(a.src), *FAST, "--output", ref, *COMMON], cwd=a.work,
                       capture_output=True, text=True, timeout=300)
    t_ref = time.time() - t0
    if p.returncode != 0:
        print(f"uninterrupted run failed: {p.stderr.strip()[:300]}")
        sys.exit(1)
    print(f"uninterrupted run: {t_ref:.2f} s; {a.streams} streams, {a.per_trial} kills per trial, "
          f"seed {a.seed}, target {a.kills} kills")
    th = [threading.Thread(target=stream, args=(a, ref, k, t_ref)) for k in range(a.streams)]
    for t in th:
        t.start()
    for t in th:
        t.join()
    print(f"{TOTAL['trials']} trials, {TOTAL['kills']} kills ({TOTAL['restarts']} into restarts) in "
          f"{time.time() - t0:.0f} s")
    print(f"lost or unopenable run files: {TOTAL['lost']} in {TOTAL['kills']} kills")
    sys.exit(1 if TOTAL["lost"] else 0)


if __name__ == "__main__":
    main()
