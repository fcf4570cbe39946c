#!/usr/bin/python3
"""test_plot.py SCRATCH_DIR — CTest test of driver/plot/chemopost_plot.py.
   test_plot.py --runfile RUN.h5 SCRATCH_DIR — plot a run file the C output
   layer wrote (tests/output's test_output_write) and check the PNGs.

1. writes a synthetic run file (make_synthetic_run.py: 4 posts, tip of post
   "passive" oscillating at 1.2 mHz, "side" at 0.8 mHz, 3 swirl snapshots,
   time series), a sweep CSV and a per-post summary CSV;
2. runs the plot script with /usr/bin/python3 and checks: exit 0; every
   expected PNG exists, has the PNG signature and a sane IHDR size, and is
   larger than 10 kB; the printed dominant frequency of each passive post
   matches the synthetic one within the printed resolution df = 1/T; the
   transient is the scenario's 10 min;
3. checks the graceful paths: --transient overrides; a run without /fields
   skips the diagonal plane with a note and exits 0; a non-chemopost HDF5
   file, a text file and a missing file exit 1 with a message; no arguments
   exit 2; --post of an unknown post is a skip, not a crash.
Prints one PASS/FAIL line per check and ends with "N passed, N failed".
"""
import os
import re
import shutil
import struct
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
PLOT = os.path.join(ROOT, "driver", "plot", "chemopost_plot.py")
MAKE = os.path.join(HERE, "make_synthetic_run.py")
PY = "/usr/bin/python3"

passed = 0
failed = 0


def check(cond, what):
    global passed, failed
    print(("PASS  " if cond else "FAIL  ") + what)
    if cond:
        passed += 1
    else:
        failed += 1
    return cond


def run(*args):
    p = subprocess.run([PY] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       universal_newlines=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def png_info(path):
    """(width, height) from the IHDR chunk, or None if not a PNG."""
    with open(path, "rb") as fh:
        head = fh.read(33)
    if len(head) < 33 or head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


def check_png(path, what):
    if not check(os.path.isfile(path), "%s: %s exists" % (what, os.path.basename(path))):
        return
    info = png_info(path)
    size = os.path.getsize(path)
    check(info is not None and 300 <= info[0] <= 4000 and 200 <= info[1] <= 4000 and size > 10000,
          "%s: valid PNG %s px, %d bytes (want 300..4000 x 200..4000 px, > 10 kB)"
          % (what, "%dx%d" % info if info else "?", size))


def main():
    scratch = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "plot_scratch")
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    h5 = os.path.join(scratch, "synthetic.h5")
    csv = os.path.join(scratch, "sweep.csv")
    summ = os.path.join(scratch, "classes.csv")
    rc, out, err = run(MAKE, h5, "--sweep", csv, "--summary", summ)
    if not check(rc == 0, "make_synthetic_run.py exit 0" + (": " + err if rc else "")):
        return
    truth = {m.group(1): float(m.group(2))
             for m in re.finditer(r"^synthetic post=(\S+) f_mHz=(\S+)", out, re.M)}
    check(set(truth) == {"passive", "side"}, "synthetic frequencies for passive, side")

    figs = os.path.join(scratch, "figs")
    rc, out, err = run(PLOT, h5, "--out", figs, "--summary", summ, "--sweep", csv)
    print(out, end="")
    if err:
        print(err, end="")
    check(rc == 0, "plot exit status 0 (got %d)" % rc)
    for kind in ("tip_passive", "traj_passive", "tip_side", "traj_side", "diagonal", "means",
                 "array"):
        check_png(os.path.join(figs, "synthetic_%s.png" % kind), kind)
    check_png(os.path.join(figs, "sweep_state.png"), "state")
    check("tip_active" not in out and "tip_ur" not in out, "coated posts get no tip figure by default")
    check(not re.search(r"^skip", out, re.M), "no figure skipped on a complete run")
    m = re.search(r'^note transient_s=(\S+) source="([^"]*)"', out, re.M)
    check(m is not None and abs(float(m.group(1)) - 600) < 1e-9 and "scenario" in m.group(2),
          "transient 600 s read from the scenario's [analysis] (%s)" % (m.group(0) if m else "none"))
    freq = {m.group(1): (float(m.group(2)), float(m.group(3)))
            for m in re.finditer(r"^frequency post=(\S+) f_mHz=(\S+) df_mHz=(\S+)", out, re.M)}
    for post, f0 in sorted(truth.items()):
        if check(post in freq, "frequency line for post %s" % post):
            f, df = freq[post]
            check(abs(f - f0) <= df, "post %s: f = %.4f mHz vs synthetic %.4f mHz, |diff| %.4f <= df %.4f"
                  % (post, f, f0, abs(f - f0), df))
            check(abs(df - 1e3 / (7200 - 600 + 10)) < 1e-6,
                  "post %s: df = 1/T = %.6f mHz for the 6610 s window" % (post, df))

    # --transient overrides the scenario; --post picks one; an unknown post is skipped
    figs2 = os.path.join(scratch, "figs2")
    rc, out, err = run(PLOT, h5, "--out", figs2, "--post", "passive", "--post", "nosuch",
                       "--transient", "30 min")
    check(rc == 0, "--post passive --post nosuch --transient '30 min': exit 0 (got %d)" % rc)
    check(re.search(r'^note transient_s=1800 source="--transient"', out, re.M) is not None,
          "--transient '30 min' = 1800 s wins over the scenario")
    check(re.search(r"^skip kind=tip post=nosuch", out, re.M) is not None, "unknown post: a skip line")
    check(os.path.isfile(os.path.join(figs2, "synthetic_tip_passive.png"))
          and not os.path.exists(os.path.join(figs2, "synthetic_tip_side.png")),
          "--post draws only the chosen post")
    m = re.search(r"^frequency post=passive f_mHz=(\S+) df_mHz=(\S+)", out, re.M)
    check(m is not None and abs(float(m.group(1)) - truth["passive"]) <= float(m.group(2))
          and abs(float(m.group(2)) - 1e3 / 5410) < 1e-6,
          "shorter window (t >= 1800 s: 5410 s): f within df = 1/T")

    # a run without snapshots: the diagonal plane is skipped with a note, exit 0
    nof = os.path.join(scratch, "nofields.h5")
    run(MAKE, nof, "--no-fields")
    rc, out, err = run(PLOT, nof, "--out", os.path.join(scratch, "figs3"))
    check(rc == 0, "run without /fields: exit 0 (got %d)" % rc)
    check(re.search(r"^skip kind=diagonal reason=\"no field snapshots", out, re.M) is not None,
          "run without /fields: the diagonal plane is skipped with a reason")
    check(os.path.isfile(os.path.join(scratch, "figs3", "nofields_tip_passive.png")),
          "run without /fields: the tip figure is still drawn")

    # not a run file
    import h5py
    other = os.path.join(scratch, "other.h5")
    with h5py.File(other, "w") as f:
        f["x"] = [1, 2, 3]
    rc, out, err = run(PLOT, other)
    check(rc == 1 and "not a chemopost run file" in err, "plain HDF5 file: exit 1, '%s'" % err.strip())
    txt = os.path.join(scratch, "text.h5")
    with open(txt, "w") as fh:
        fh.write("not hdf5\n")
    rc, out, err = run(PLOT, txt)
    check(rc == 1 and "not readable as HDF5" in err, "text file: exit 1, '%s'" % err.strip()[:80])
    rc, out, err = run(PLOT, os.path.join(scratch, "missing.h5"))
    check(rc == 1 and "no such file" in err, "missing file: exit 1, '%s'" % err.strip())
    rc, out, err = run(PLOT)
    check(rc == 2, "no arguments: exit 2 (usage)")
    bad = os.path.join(scratch, "bad.csv")
    with open(bad, "w") as fh:
        fh.write("case,x,label\na,1,stable\n")
    rc, out, err = run(PLOT, "--sweep", bad)
    check(rc == 1 and "missing columns y, frequency_mHz" in err,
          "sweep CSV without y, frequency_mHz: exit 1, '%s'" % err.strip())


def main_runfile(path, scratch):
    """--runfile: plot a run file written by the C output layer (test_output)
    and check that it is read and every figure it allows is drawn."""
    scratch = os.path.abspath(scratch)
    shutil.rmtree(scratch, ignore_errors=True)
    rc, out, err = run(PLOT, path, "--out", scratch)
    print(out, end="")
    if err:
        print(err, end="")
    check(rc == 0, "C-written run file %s: exit 0 (got %d)" % (path, rc))
    stem = os.path.splitext(os.path.basename(path))[0]
    for kind in ("diagonal", "means", "array"):
        check_png(os.path.join(scratch, "%s_%s.png" % (stem, kind)), kind)
    figs = re.findall(r"^figure kind=(tip|traj) path=(\S+)", out, re.M)
    check(len(figs) >= 2, "tip and trajectory figures drawn (%d)" % len(figs))
    for kind, p in figs:
        check_png(p, kind)


if __name__ == "__main__":
    try:
        if len(sys.argv) == 4 and sys.argv[1] == "--runfile":
            main_runfile(sys.argv[2], sys.argv[3])
        else:
            main()
    finally:
        print("%d passed, %d failed" % (passed, failed))
    sys.exit(1 if failed else 0)
