#!/usr/bin/python3
"""tests/sweep: `mpirun -np 2 chemopost sweep` (CTest, label mpi; CP_MPI builds only).

usage: test_sweep_mpi.py --exe CHEMOPOST --src SOURCE_DIR --work DIR --ref DIR --mpirun MPIRUN CASE
CASE: same        the 2 x 2 sweep of test_sweep.py on 2 ranks: both ranks run cases, the
                  summary equals the serial sweep's (--ref: sweep_run's work folder) and every
                  case's run file is bitwise the serial one's (all datasets and attributes but
                  the creation time); a rerun on 2 ranks starts nothing
      kill        every process of the job (mpirun, both ranks, their runs) SIGKILLed mid-way,
                  like a node's death; then continued by a serial sweep: the reference summary
      rank        one rank (1) SIGKILLed mid-way: mpirun ends the job; its run checkpoints and
                  exits by itself; continued on 2 ranks: the reference summary
      term        SIGTERM to rank 1 alone (a batch system signals every process of a job; one
                  is enough): rank 0 stops the whole sweep as if signalled itself, every run
                  checkpoints, exit non-zero; continued on 2 ranks: the reference summary
      fail        one case cannot write its run file: that case FAILED (exit 3 of the sweep),
                  the other three done, on both ranks

Each case prints one line per check and ends with "N passed, N failed".
"""
import argparse
import glob
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
sys.path.insert(0, os.path.join(here, "..", "run"))
from runlib import check, finish, fresh  # noqa: E402
from test_sweep import rows, sweep_cmd, write_sweep  # noqa: E402

SITES = ["n1=0_n2=0", "n1=0_n2=1", "n1=1_n2=0", "n1=1_n2=1"]


def mpi_cmd(a, sw, out, *extra):
    launcher = [a.mpirun, "--oversubscribe", "-np", "2"]
    if os.geteuid() == 0:
        launcher.insert(1, "--allow-run-as-root")
    return launcher + [a.exe, "sweep", sw, "--output", out, "--threads", "1", "--no-plot", *extra]


def env():
    e = dict(os.environ, OMP_NUM_THREADS="1")
    # no help pages or network probing from Open MPI on a machine without interfaces
    e.setdefault("OMPI_MCA_btl", "self,vader,tcp")
    e.setdefault("OMPI_MCA_btl_base_warn_component_unused", "0")
    return e


def h5_content(path):
    """every dataset and attribute of a run file, but its creation time"""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out["D " + name] = obj[()]
            for k, v in obj.attrs.items():
                out[f"A {name}@{k}"] = v
        for k, v in f.attrs.items():
            if k != "created":
                out["A /@" + k] = v
        f.visititems(visit)
    return out


def same_value(x, y):
    x, y = np.asarray(x), np.asarray(y)
    if x.dtype.kind in "fc" and y.dtype.kind in "fc":
        return x.shape == y.shape and np.array_equal(x, y, equal_nan=True)
    return x.shape == y.shape and np.array_equal(x, y)


def differing(p, q):
    a, b = h5_content(p), h5_content(q)
    return sorted(k for k in set(a) | set(b) if k not in a or k not in b or not same_value(a[k], b[k]))


def session_pids(sid):
    pids = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                if os.getsid(int(d)) == sid and int(d) != os.getpid():
                    pids.append(int(d))
            except OSError:
                pass
    return pids


def rank_pid(sid, rank):
    """the `chemopost sweep` process of MPI rank `rank` in session sid"""
    for pid in session_pids(sid):
        try:
            with open(f"/proc/{pid}/environ", "rb") as f:
                envs = f.read().split(b"\0")
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
        except OSError:
            continue
        if b"sweep" in argv and f"OMPI_COMM_WORLD_RANK={rank}".encode() in envs:
            return pid
    return None


def runs_alive(cdir):
    """pids of `chemopost run` processes writing into cdir"""
    alive = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
            with open(f"/proc/{d}/stat") as f:
                state = f.read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if b"run" in argv and any(cdir.encode() in x for x in argv) and state != "Z":
            alive.append(int(d))
    return alive


def wait_gone(cdir, timeout=60):
    t0 = time.time()
    while runs_alive(cdir) and time.time() - t0 < timeout:
        time.sleep(0.05)
    return not runs_alive(cdir)


def start_and_wait_midway(a, sw, out):
    """the sweep on 2 ranks, returned once a case is done and another has a checkpoint"""
    p = subprocess.Popen(mpi_cmd(a, sw, out), cwd=os.path.dirname(sw), stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, start_new_session=True, env=env())
    cdir = os.path.join(out, "cases")
    t0 = time.time()
    while p.poll() is None and time.time() - t0 < 60:
        done = glob.glob(os.path.join(cdir, "*.done"))
        part = [c for c in glob.glob(os.path.join(cdir, "*.ckpt"))
                if not os.path.exists(c[:-5] + ".done")]
        if done and part:
            break
        time.sleep(0.005)
    return p, p.poll() is None


def check_resumed(a, out, cmd, what):
    ref = os.path.join(a.ref, "reference.csv")
    n_done = len(glob.glob(os.path.join(out, "cases", "*.done")))
    check(1 <= n_done < 4, f"{n_done} of 4 cases were done at the stop")
    p2 = subprocess.run(cmd, cwd=os.path.dirname(out), capture_output=True, text=True,
                        timeout=120, env=env())
    check(p2.returncode == 0, f"{what} exits 0" + ("" if p2.returncode == 0 else
                                                     f": {p2.stdout[-600:]} {p2.stderr[-600:]}"))
    check(f"resuming: {n_done} done" in p2.stdout, f"and keeps the {n_done} finished case(s)")
    got, want = open(os.path.join(out, "summary.csv")).read(), open(ref).read()
    check(got == want, "the summary equals the uninterrupted serial sweep's" +
          ("" if got == want else f"\n--- got\n{got}--- want\n{want}"))


def case_same(a):
    w = fresh(a.work)
    sw = write_sweep(w, a.src)
    out = os.path.join(w, "out")
    t0 = time.time()
    p = subprocess.run(mpi_cmd(a, sw, out), cwd=w, capture_output=True, text=True, timeout=120,
                       env=env())
    check(p.returncode == 0, "mpirun -np 2 chemopost sweep exits 0 (%.1f s)" % (time.time() - t0)
          + ("" if p.returncode == 0 else f": {p.stdout[-800:]} {p.stderr[-800:]}"))
    check("2 jobs at once (one per MPI rank)" in p.stdout, "the plan says one job per rank")
    on = {r: sum(f"started on rank {r}" in ln for ln in p.stdout.splitlines()) for r in (0, 1)}
    check(on[0] + on[1] == 4 and on[0] >= 1 and on[1] >= 1,
          f"both ranks ran cases (rank 0: {on[0]}, rank 1: {on[1]})")
    want = open(os.path.join(a.ref, "reference.csv")).read()
    got = open(os.path.join(out, "summary.csv")).read()
    check(got == want, "summary.csv equals the serial sweep's" +
          ("" if got == want else f"\n--- got\n{got}--- want\n{want}"))
    for c in SITES:
        d = differing(os.path.join(out, "cases", c + ".h5"),
                      os.path.join(a.ref, "out", "cases", c + ".h5"))
        check(not d, f"case {c}: the run file is bitwise the serial one's" + (f" (differ: {d[:6]})" if d else ""))
    with h5py.File(os.path.join(out, "summary.h5"), "r") as f, \
            h5py.File(os.path.join(a.ref, "out", "summary.h5"), "r") as g:
        same = all(same_value(f["summary"][k][()], g["summary"][k][()]) for k in g["summary"])
    check(same, "summary.h5 equals the serial sweep's, column by column")
    p2 = subprocess.run(mpi_cmd(a, sw, out), cwd=w, capture_output=True, text=True, timeout=60,
                        env=env())
    check(p2.returncode == 0 and "started" not in p2.stdout and "4 done" in p2.stdout,
          "a rerun on 2 ranks starts nothing: 4 done")


def case_stop(a, mode):
    w = fresh(a.work)
    sw = write_sweep(w, a.src)
    out = os.path.join(w, "out")
    cdir = os.path.join(out, "cases")
    p, alive = start_and_wait_midway(a, sw, out)
    if mode == "kill":
        for pid in session_pids(p.pid):  # mpirun, both ranks and their runs
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    elif mode == "rank":
        pid = rank_pid(p.pid, 1)
        check(pid is not None, "found rank 1's process")
        if pid:
            os.kill(pid, signal.SIGKILL)
    else:
        pid = rank_pid(p.pid, 1)
        check(pid is not None, "found rank 1's process")
        if pid:
            os.kill(pid, signal.SIGTERM)
    so, _ = p.communicate(timeout=90)
    check(alive, f"the job was stopped ({mode}) with a case done and another one part-way")
    check(p.returncode != 0, f"mpirun exits non-zero ({p.returncode})")
    if mode == "term":
        check("rerun the same command" in so, "rank 0 says how to continue" +
              ("" if "rerun the same command" in so else f": {so[-600:]}"))
    check(wait_gone(cdir), "every run of the job has exited (checkpointed) by itself")
    cmd = sweep_cmd(a, sw, out) if mode == "kill" else mpi_cmd(a, sw, out)
    check_resumed(a, out, cmd, "continued by a serial sweep" if mode == "kill"
                  else "continued on 2 ranks")


def case_fail(a):
    w = fresh(a.work)
    sw = write_sweep(w, a.src)
    out = os.path.join(w, "out")
    # a folder where case n1=1_n2=0's run file goes: its run cannot create it (exit 4)
    os.makedirs(os.path.join(out, "cases", "n1=1_n2=0.h5"))
    p = subprocess.run(mpi_cmd(a, sw, out), cwd=w, capture_output=True, text=True, timeout=120,
                       env=env())
    check(p.returncode != 0 and "3 done, 1 failed" in p.stdout,
          "the job ends with 3 done, 1 failed (exit non-zero)" +
          ("" if "3 done, 1 failed" in p.stdout else f": {p.stdout[-800:]} {p.stderr[-400:]}"))
    r = {x["case"]: x for x in rows(os.path.join(out, "summary.csv")) if x["status"] != "active"}
    check(r.get("n1=1_n2=0", {}).get("status") == "failed" and
          all(r.get(c, {}).get("status") == "done" for c in SITES if c != "n1=1_n2=0"),
          "summary: that case failed, the others done: " +
          ", ".join(f"{c} {x['status']}" for c, x in sorted(r.items())))
    check(os.path.exists(os.path.join(out, "cases", "n1=1_n2=0.failed")),
          "the failed case has its .failed marker with the reason")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--ref", required=True, help="the work folder of sweep_run")
    ap.add_argument("--mpirun", required=True)
    ap.add_argument("case", choices=["same", "kill", "rank", "term", "fail"])
    a = ap.parse_args()
    a.exe = os.path.abspath(a.exe)
    if a.case == "same":
        case_same(a)
    elif a.case == "fail":
        case_fail(a)
    else:
        case_stop(a, a.case)
    finish()


if __name__ == "__main__":
    main()
