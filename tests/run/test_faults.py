#!/usr/bin/python3
"""tests/run: faults of the whole chemopost program (CTest, label unit; issue 9 "Faults").

usage: test_faults.py --exe CHEMOPOST --src SOURCE_DIR --work DIR CASE
CASE: kills    | SIGKILL at 5 random moments (fixed seed; wait_for_kill: early, or after the
                 1st..4th checkpoint of the process) of a 1000-step small.ini run with output
                 every 2 steps, checkpoints every 30, snapshots every 50; after each kill the run file
                 opens and its time series is consistent (time strictly increasing; every column
                 of one length: the file on disk is always a whole image written by rename, issue
                 19; also after kills inside a restart's rebuild of the file), the checkpoint is
                 absent or complete (CRC) and accepted by
                 --restart; the run is continued after each kill and ends bitwise identical to an
                 uninterrupted run (checkpoint bytes, time series, trajectories, snapshots)
      diskfull | the run file on a 256 KiB tmpfs (root only, else SKIP): exit 4 naming the
                 file, the rows and snapshots written before are intact, the snapshot in flight
                 unlinked; the same for a
                 checkpoint that does not fit (no .tmp left)
      readonly | output into a read-only mount (root ignores permission bits; a chmod 555
                 folder when not root): refused before running, exit 4, nothing written, also
                 with --restart

Each check prints a PASS / FAIL / SKIP line (SKIP counts as passed); the case ends with
"N passed, N failed" and exits 1 if any check failed.
"""
import argparse
import os
import random
import shutil
import signal
import struct
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
import zlib

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from runlib import check, finish, fresh, h5_datasets, run, skip, small, snapshot_files  # noqa: E402













def datasets(path, prefixes=("timeseries/", "particles/posts/position", "fields/")):
    return h5_datasets(path, prefixes)


def series_state(path, torn_ok=False):
    """(ok, rows, why): the run file opens and its time series is consistent: every column the
    same length (torn_ok: lengths may differ by one, the row being flushed when SIGKILL came),
    time strictly increasing over the rows all columns hold."""
    try:
        with h5py.File(path, "r") as f:
            g = f["timeseries"]
            cols = [c.decode() if isinstance(c, bytes) else str(c) for c in g.attrs["columns"]]
            lens = {c: g[c].shape[0] for c in cols}
            t = g["time"][:]
    except Exception as e:  # noqa: BLE001
        return False, -1, f"does not open: {e}"
    lo, hi = min(lens.values()), max(lens.values())
    why = ""
    if hi != lo:
        why = f"columns of lengths {lo}..{hi}"
        if not (torn_ok and hi - lo == 1):
            return False, lo, why
        print(f"NOTE torn row: {sum(v == hi for v in lens.values())} of {len(lens)} columns hold row "
              f"{hi - 1}, the others end at {lo} rows (killed inside that row's flush)")
        why += " (one torn row)"
    t = t[:lo]
    if len(t) > 1 and not np.all(np.diff(t) > 0):
        i = int(np.argmin(np.diff(t) > 0))
        return False, lo, (f"time not strictly increasing: rows {i}, {i + 1} of {lo}: "
                           f"{t[i]:.9g}, {t[i + 1]:.9g} s")
    return True, lo, why


def ckpt_complete(path):
    """'' if PATH is a complete checkpoint (driver/checkpoint.h: header magic, trailer with the
    file size and the CRC-32 of every byte before it), else why not."""
    b = open(path, "rb").read()
    if len(b) < 96 or b[:8] != b"CPCHKPT\0":
        return f"no header ({len(b)} bytes)"
    t = b[-32:]
    if t[:8] != b"CPCKEND\0":
        return "no trailer"
    _, size, crc, tcrc = struct.unpack("<QQII", t[8:32])
    if size != len(b):
        return f"trailer says {size} bytes, file has {len(b)}"
    if zlib.crc32(b[:-32]) != crc or zlib.crc32(t[:28]) != tcrc:
        return "CRC-32 mismatch"
    return ""


# ---- kills: SIGKILL at random moments, restart after each, compare bitwise -------------------
# 1000 steps, a checkpoint every 30 (it was 2000 steps and every 10: with the run file
# published before each checkpoint, 2 fsyncs more each, and at nice 19 beside full-speed jobs,
# load 9-15 on the 2 cores, the uninterrupted run took 36-47 s and the case hit its 120 s
# timeout, 2026-12-22)
FAST = ["--set", "run.duration=1.67 s", "--set", "run.output_interval=0.00334 s",
        "--set", "run.checkpoint_interval=0.0501 s", "--set", "run.snapshot_interval=0.0835 s"]
FAST_ROWS = 501


def ckpt_id(path):
    """(inode, mtime) of the checkpoint: a new one each time the run replaces it."""
    try:
        st = os.stat(path)
        return (st.st_ino, st.st_mtime_ns)
    except OSError:
        return None


def sigkill(p):
    """SIGKILL the run p (a Popen with stderr piped) and reap it."""
    p.send_signal(signal.SIGKILL)
    p.wait()
    p.stderr.close()


def wait_for_kill(p, ckpt, rng):
    """Wait for the moment of a kill; returns the seconds since the start. Measured in the
    run's progress where it matters, so that a loaded machine does not move every kill into
    the start of the process (at load 15 every wall-clock delay of 0.05-0.5 s fell before the
    first row): 30 %: 0..150 ms after the start (a restart's rebuild of the run file, its first
    publishes); 70 %: after the run replaced its checkpoint 1..4 times (tmp + rename: a new
    inode each time), then 0..30 ms more (inside the next rows, publishes, snapshot or
    checkpoint)."""
    t0 = time.time()
    if rng.random() < 0.3:
        time.sleep(rng.uniform(0.0, 0.15))
        return time.time() - t0
    need, last = rng.randint(1, 4), ckpt_id(ckpt)
    while need > 0 and p.poll() is None:
        time.sleep(0.002)
        cur = ckpt_id(ckpt)
        if cur is not None and cur != last:
            need, last = need - 1, cur
    time.sleep(rng.uniform(0.0, 0.03))
    return time.time() - t0
COMMON = ["--no-plot", "--quiet", "--threads", "1"]


def case_kills(a):
    w = fresh(a.work)
    ref, cut = os.path.join(w, "ref"), os.path.join(w, "cut")
    t0 = time.time()
    rc, out, err = run(a.exe, "run", small(a.src), *FAST, "--output", ref, *COMMON, cwd=w)
    t_ref = time.time() - t0
    check(rc == 0, "uninterrupted run exits 0 (%.1f s)" % t_ref + ("" if rc == 0 else ": " + err))
    if rc != 0:
        return
    rng = random.Random(int(os.environ.get("CP_FAULT_SEED", "20269")))  # vary to hunt
    kills, restarts, segments = 0, 0, 0
    while kills < 5 and segments < 30:
        segments += 1
        ck = cut + ".ckpt"
        args = ["run", small(a.src), *FAST, "--output", cut, *COMMON]
        resumed = os.path.exists(ck)
        if resumed:
            args += ["--restart", ck]
        p = subprocess.Popen([a.exe, *args], cwd=w, stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True)
        delay = wait_for_kill(p, ck, rng)
        if p.poll() is not None:
            err = p.stderr.read()
            p.stderr.close()
            if p.returncode != 0:
                check(False, f"segment {segments} ({'restart' if resumed else 'fresh'}) exited "
                      f"{p.returncode} before its kill at {delay:.2f} s: {err.strip()[:200]}")
                break
            # (a kill that waited for more checkpoints than the run had left): not a
            # failure; the kills go on with a fresh run of the same prefix
            print(f"NOTE segment {segments} finished before its kill at {delay:.2f} s: "
                  "starting the run afresh")
            for ext in (".h5", ".ckpt", ".xmf"):
                if os.path.exists(cut + ext):
                    os.unlink(cut + ext)
            continue
        sigkill(p)
        kills += 1
        restarts += resumed
        what = f"kill {kills} at {delay:.3f} s into a {'restarted' if resumed else 'fresh'} run"
        if os.path.exists(cut + ".h5"):
            ok, rows, why = series_state(cut + ".h5")
            if not ok and os.path.exists(cut + ".h5"):
                shutil.copy(cut + ".h5", cut + f".kill{kills}.h5")
            # the run file is only ever replaced whole (PREFIX.h5.tmp, fsync, rename), also by
            # a restart's rebuild: a kill leaves the old image or the new one, never a torn one
            check(ok, f"{what}: run file opens, time series consistent ({rows} rows)"
                  f"{' ' + why if why else ''}")
            # a snapshot file is renamed into place only when complete, and linked after that:
            # every file in the folder reads back whole and every link of the run file resolves
            whole, badf, tmps = snapshot_files(cut)
            try:
                with h5py.File(cut + ".h5", "r") as f:
                    linked = sorted(f["fields"]) if "fields" in f else []
            except Exception:  # noqa: BLE001
                linked = []
            dangling = [k for k in linked if k not in whole]
            check(not badf and not dangling,
                  f"{what}: {len(whole)} snapshot files read back whole, {len(linked)} links resolve"
                  f"{', ' + str(len(tmps)) + ' .tmp (killed while writing one)' if tmps else ''}"
                  + (f" (bad: {list(badf.items())[:2]}, dangling: {dangling[:4]})"
                     if badf or dangling else ""))
        else:
            check(not os.path.exists(ck), f"{what}: no run file yet and no checkpoint")
        if os.path.exists(ck):
            # complete = accepted by --restart (whole-file CRC checked before parsing); the
            # continuation itself is the next segment
            why = ckpt_complete(ck)
            check(not why, f"{what}: checkpoint complete ({os.path.getsize(ck)} bytes: magic, "
                  "size, whole-file CRC-32)" + (f": {why}" if why else "") + "; --restart next")
        else:
            check(True, f"{what}: no checkpoint yet (killed before the first)")
    check(kills == 5, f"5 SIGKILLs delivered ({kills}, {restarts} into restarted runs)")
    # finish: restart from the last checkpoint (or run afresh) to the end
    args = ["run", small(a.src), *FAST, "--output", cut, *COMMON]
    if os.path.exists(cut + ".ckpt"):
        args += ["--restart", cut + ".ckpt"]
    rc, out, err = run(a.exe, *args, cwd=w)
    check(rc == 0 and ("restart:" in out or "--restart" not in args),
          "final restart runs to the end, exit 0" + ("" if rc == 0 else f" (rc {rc}: {err.strip()[:300]})"))
    if rc != 0:
        return
    a_ck = open(ref + ".ckpt", "rb").read()
    b_ck = open(cut + ".ckpt", "rb").read()
    check(a_ck == b_ck, f"final checkpoint bitwise identical to the uninterrupted run ({len(a_ck)} bytes)")
    da, db = datasets(ref + ".h5"), datasets(cut + ".h5")
    # every snapshot is there: a kill cannot damage a snapshot file that was complete
    nsnap = len({k.split("/")[1] for k in da if k.startswith("fields/")})
    bad = [k for k in da if k not in db or isinstance(db[k], str) or da[k].dtype != db[k].dtype
           or not np.array_equal(da[k], db[k])]
    extra = [k for k in db if k not in da]
    check(not bad and not extra, f"{len(da)} time-series/trajectory/snapshot datasets ({nsnap} "
          "snapshots) bitwise identical" + (f" (differ: {bad[:4]}, extra: {extra[:4]})" if bad or extra else ""))
    whole, badf, tmps = snapshot_files(cut)
    with h5py.File(cut + ".h5", "r") as f:
        linked = sorted(f["fields"])
    check(whole == linked and not badf and not tmps,
          f"the snapshot folder holds exactly the {len(linked)} linked snapshot files, no .tmp"
          + ("" if whole == linked else f" (files {len(whole)}, links {len(linked)})"))
    ok, rows, why = series_state(cut + ".h5")
    check(ok and rows == FAST_ROWS, f"time series complete: {rows} rows ({FAST_ROWS} expected) {why}")
    xmf_ok = os.path.exists(cut + ".xmf") and not os.path.exists(cut + ".xmf.tmp")
    try:
        ET.parse(cut + ".xmf")
    except Exception:  # noqa: BLE001
        xmf_ok = False
    check(xmf_ok, "XDMF index parses, no .xmf.tmp left")
    # snapshots the checkpoint counts whose files are gone (000001 deleted) or unreadable
    # (000002 cut to half its length): the restart goes on without them
    os.unlink(cut + ".fields/000001.h5")
    p2 = cut + ".fields/000002.h5"
    with open(p2, "r+b") as fh:
        fh.truncate(os.path.getsize(p2) // 2)
    rc, out, err = run(a.exe, "run", small(a.src), *FAST, "--output", cut, *COMMON,
                       "--restart", cut + ".ckpt", cwd=w)
    with h5py.File(cut + ".h5", "r") as f:
        left = sorted(f["fields"])
    xml = open(cut + ".xmf").read()
    check(rc == 0 and "2 snapshot(s)" in err and "could not be read back" in err
          and "000001" not in left and "000002" not in left and "fields/000001/" not in xml
          and "fields/000002/" not in xml and "fields/000003/" in xml and len(left) == len(linked) - 2,
          f"a missing and an unreadable snapshot file: the restart warns and continues without them "
          f"(rc {rc}, {len(left)} of {len(linked)} snapshots kept): {err.strip()[:200]}")


# ---- diskfull: run file / checkpoint on a tiny tmpfs -------------------------------------
def try_mount(d, opts):
    if os.geteuid() != 0:
        return "not root"
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", d], capture_output=True, text=True)
    return None if p.returncode == 0 else (p.stderr.strip() or f"mount exit {p.returncode}")


def umount(d):
    subprocess.run(["umount", d], capture_output=True)


SNAPPY = ["--set", "run.output_interval=0.00334 s", "--set", "run.snapshot_interval=0.0334 s"]


def case_diskfull(a):
    w = fresh(a.work)
    ref = os.path.join(w, "ref")
    rc, out, err = run(a.exe, "run", small(a.src), *SNAPPY, "--set", "run.checkpoint_interval=0 s",
                       "--output", ref, *COMMON, cwd=w)
    check(rc == 0, "reference run (no checkpoints) on the normal disk exits 0")
    if rc != 0:
        return
    dref = datasets(ref + ".h5")
    mnt = os.path.join(w, "tiny")
    os.makedirs(mnt)
    # 512 KiB: the run file is rewritten whole through PREFIX.h5.tmp (issue 19), so it needs
    # room for two copies of itself (~150 KB at the first row of this run)
    why = try_mount(mnt, "size=512k")
    if why:
        skip(f"disk full: cannot mount a tmpfs ({why})")
        return
    try:
        # 1: the run file fills the disk (no checkpoints)
        p = os.path.join(mnt, "full")
        rc, out, err = run(a.exe, "run", small(a.src), *SNAPPY, "--set", "run.checkpoint_interval=0 s",
                           "--output", p, *COMMON, cwd=w)
        check(rc == 4, f"run file fills the disk: exit 4 (I/O), got {rc}")
        # which file hits the limit first depends on the snapshot size (float fills it while
        # rewriting the XDMF index): the message must name one of the run's files and the cause
        check((p + ".h5" in err or p + ".xmf" in err)
              and ("No space left" in err or "I/O error" in err or "Input/output error" in err),
              "message names the run file (or its XDMF index) and the cause: "
              + err.strip().splitlines()[0][:160]
              if err.strip() else "message names the run file (stderr empty)")
        ok, rows, why = series_state(p + ".h5")
        check(ok and rows >= 1, f"earlier output readable with h5py: {rows} rows, consistent {why}")
        if ok:
            # the snapshot being written when the disk filled is unlinked by cp_output_snapshot
            # (HDF5 cannot roll back its space, but the file holds whole snapshots only):
            # compare the rows, the trajectories and every snapshot in the file
            import re
            listed = sorted(set("fields/" + n for n in re.findall(
                r"full\.fields/(\d{6})\.h5:/?fields/\d{6}/", open(p + ".xmf").read())))
            bad = []
            with h5py.File(p + ".h5", "r") as f:
                names = ["timeseries/" + c for c in f["timeseries"]] + \
                        ["particles/posts/position/" + k for k in ("value", "step", "time")]
                # every snapshot in the file, listed or not: one whose XDMF rewrite hit the
                # full disk is whole in the HDF5 file and must equal the reference
                in_file = ["fields/" + g for g in f["fields"]] if "fields" in f else []
                for g in in_file:
                    names += [g + "/" + d for d in f[g]]
                nsnap_file = len(in_file)
                for k in names:
                    try:
                        v, r = f[k][()], dref[k]
                    except Exception as e:  # noqa: BLE001
                        bad.append(f"{k} ({e})")
                        continue
                    if k.startswith("fields/"):
                        ok_k = np.array_equal(v, r)
                    else:
                        ok_k = v.shape[0] <= r.shape[0] and np.array_equal(v, r[:v.shape[0]])
                    if not ok_k:
                        bad.append(k)
            check(listed and not bad, f"the {rows} rows and the {len(listed)} snapshots the XDMF lists "
                  "read back bitwise those of the reference run" + (f" (differ: {bad[:4]})" if bad else ""))
            check(nsnap_file - len(listed) in (0, 1) and not bad,
                  f"no half-written snapshot left in /fields: {nsnap_file} in the file, all whole, "
                  f"{len(listed)} listed by the XDMF index (one more when the disk filled on the "
                  "index rewrite)")
            whole, badf, tmps = snapshot_files(p)
            check(not badf and not tmps and len(whole) - nsnap_file in (0, 1),
                  f"no partial snapshot file: {len(whole)} files in full.fields/, all whole, no .tmp "
                  "(one more than the links when the disk filled on the link)"
                  + (f" (bad: {list(badf)[:3]}, tmp: {tmps})" if badf or tmps else ""))
        xmf = p + ".xmf"
        try:
            ET.parse(xmf)
            xok = True
        except Exception:  # noqa: BLE001
            xok = False
        check(xok and not os.path.exists(xmf + ".tmp"), "XDMF index still parses, no .xmf.tmp left")
        umount(mnt)
        # 2: a checkpoint that does not fit in 512 KiB beside the run file (~150 KB; its rewrite
        # before the checkpoint needs 2 x 150 KB, which fits): on a 24 x 24 x 8 lattice the
        # checkpoint is 4 x that of small.ini (~1.1 MB double, ~0.55 MB float; small.ini's own,
        # 140 KB in float, is smaller than the run file, which then fills the disk first).
        # Without snapshots: each snapshot file would fill the disk before the checkpoint
        why = try_mount(mnt, "size=512k")
        if why:
            skip(f"disk full (checkpoint): cannot mount a tmpfs ({why})")
            return
        p = os.path.join(mnt, "ck")
        rc, out, err = run(a.exe, "run", small(a.src), "--set", "run.snapshot_interval=0 s",
                           "--set", "domain.size=24 x 24 x 8 cells", "--output", p, *COMMON, cwd=w)
        check(rc == 4 and p + ".ckpt" in err,
              f"checkpoint does not fit: exit 4 naming the .ckpt (rc {rc}: {err.strip()[:160]})")
        check(not os.path.exists(p + ".ckpt.tmp") and not os.path.exists(p + ".ckpt"),
              "no .ckpt.tmp and no partial .ckpt left")
        ok, rows, why = series_state(p + ".h5")
        check(ok and rows >= 1, f"run file readable after the failed checkpoint ({rows} rows) {why}")
    finally:
        umount(mnt)


# ---- readonly: output folder on a read-only mount -----------------------------------------
def case_readonly(a):
    w = fresh(a.work)
    ro = os.path.join(w, "ro")
    os.makedirs(ro)
    mounted = False
    if os.geteuid() == 0:
        why = try_mount(ro, "ro,size=64k")
        mounted = why is None
        if not mounted:
            skip(f"read-only mount not permitted ({why}); testing a chmod 555 folder only")
    if not mounted:
        if os.geteuid() == 0:
            return  # root ignores permission bits: nothing meaningful left to test
        os.chmod(ro, 0o555)
    try:
        p = os.path.join(ro, "run")
        t0 = time.time()
        rc, out, err = run(a.exe, "run", small(a.src), "--output", p, *COMMON, cwd=w)
        dt = time.time() - t0
        kind = "read-only tmpfs" if mounted else "chmod 555 folder"
        check(rc == 4 and ro in err and ("Read-only" in err or "Permission" in err),
              f"{kind}: exit 4, message names the folder and the cause (rc {rc}: {err.strip()[:160]})")
        check(os.listdir(ro) == [], f"{kind}: nothing written (not even the probe)")
        check("step " not in err and dt < 10, f"{kind}: refused before running ({dt:.2f} s)")
        # a good checkpoint elsewhere, then --restart into the read-only folder
        good = os.path.join(w, "good")
        short = ["--set", "run.duration=0.0668 s", "--set", "run.checkpoint_interval=0.0334 s",
                 "--set", "analysis.transient=0 s"]
        rc0, _, _ = run(a.exe, "run", small(a.src), *short, "--output", good, *COMMON, cwd=w)
        rc, out, err = run(a.exe, "run", small(a.src), *short, "--output", p, "--restart",
                           good + ".ckpt", *COMMON, cwd=w)
        check(rc0 == 0 and rc == 4 and os.listdir(ro) == [],
              f"{kind}: --restart into it refused too, exit 4, nothing written (rc {rc})")
    finally:
        if mounted:
            umount(ro)
        else:
            os.chmod(ro, 0o755)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("case", choices=["kills", "diskfull", "readonly"])
    a = ap.parse_args()
    a.exe = os.path.abspath(a.exe)
    a.src = os.path.abspath(a.src)
    a.work = os.path.abspath(a.work)
    t0 = time.time()
    globals()["case_" + a.case](a)
    print(f"{a.case}: {time.time() - t0:.1f} s")
    finish()


if __name__ == "__main__":
    main()
