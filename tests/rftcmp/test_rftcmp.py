#!/usr/bin/python3
"""tests/rftcmp: `chemopost rft` end to end (CTest, label unit).

usage: test_rftcmp.py --exe CHEMOPOST --src SOURCE_DIR --work DIR

1. chemopost run tests/run/small.ini (snapshots every 500 steps);
2. chemopost rft on it (last snapshot, and --snapshot 1): exit 0, the run-file
   layout (root attributes, /timeseries rows on the simulation's times,
   H5MD trajectory of the filament points, /rft and /analysis attributes),
   the printed frequency;
   the Fig. 3 overlay (chemopost_plot.py --compare) and the plain figures;
3. damaged flow files: truncated (several lengths), not HDF5, wrong u shape,
   root attributes disagreeing, a NaN in u, no such snapshot: exit 4 with a
   "flow file '...'" message; usage errors exit 2, an unknown post exits 1.

Prints one line per check and "N passed, N failed"; exit 1 if any failed.
"""
import argparse
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'run'))
from runlib import check, finish, run  # noqa: E402







def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    a.exe = os.path.abspath(a.exe)
    a.src = os.path.abspath(a.src)
    w = a.work
    shutil.rmtree(w, ignore_errors=True)
    os.makedirs(w)
    ini = os.path.join(a.src, "tests", "run", "small.ini")

    # 1. the simulation
    rc, out, err = run(a.exe, "run", ini, "--output", os.path.join(w, "sim"), "--no-plot",
                       "--quiet", "--threads", "2", cwd=w)
    check(rc == 0, "chemopost run small.ini: exit 0 (%d) %s" % (rc, err[-300:]))
    sim = os.path.join(w, "sim.h5")
    with h5py.File(sim, "r") as f:
        nsnap = len(f["fields"])
        t_sim = f["timeseries/time"][:]
    check(nsnap >= 2, "the run wrote %d snapshots" % nsnap)

    # 2. the theory
    rc, out, err = run(a.exe, "rft", ini, "--flow", sim, "--output", os.path.join(w, "rft"),
                       "--no-plot", cwd=w)
    check(rc == 0, "chemopost rft --flow sim.h5: exit 0 (%d) %s" % (rc, err[-300:]))
    check("snapshot %06d of %d" % (nsnap - 1, nsnap) in out, "default snapshot: the last")
    check("post passive:" in out and " f = " in out and "mHz" in out,
          "prints the dominant tip-height frequency of post passive")
    path = os.path.join(w, "rft.h5")
    check(os.path.exists(path), "rft.h5 written")
    with h5py.File(path, "r") as f, h5py.File(sim, "r") as s:
        for k in ("cells", "dx", "origin", "size", "scenario", "chemopost_version"):
            check(k in f.attrs, "root attribute %s" % k)
        check(list(f.attrs["cells"]) == list(s.attrs["cells"]) and f.attrs["dx"] == s.attrs["dx"],
              "cells and dx as in the simulation")
        check(str(f.attrs.get("model", "")) in ("rft", "b'rft'"), "root attribute model = rft")
        ts = f["timeseries"]
        for c in ("time", "post.passive.tip_x", "post.passive.tip_y", "post.passive.tip_z"):
            check(c in ts and ts[c].attrs.get("unit") is not None, "/timeseries/%s with a unit" % c)
        t = ts["time"][:]
        check(len(t) == len(t_sim) and np.allclose(t, t_sim, rtol=1e-12, atol=1e-12),
              "rows on the simulation's output times (%d vs %d)" % (len(t), len(t_sim)))
        h = ts["post.passive.tip_z"][:]
        L = f["rft"].attrs["L_m"]
        check(np.all(np.isfinite(h)) and abs(h[0] - L) < 1e-12 * L + 1e-15 and np.all(h <= L * (1 + 1e-6)),
              "tip height finite, starts at L = %g m and stays <= L" % L)
        tx = ts["post.passive.tip_x"][:]
        check(abs(tx[0] - 0.3e-3) < 1e-12, "tip starts above the anchor x = 0.3 mm")
        v = f["particles/posts/position/value"]
        n = int(f["rft"].attrs["points"])
        check(v.shape == (len(t), n, 3), "H5MD trajectory [%d][%d][3] (%s)" % (len(t), n, v.shape))
        check(np.allclose(v[:, -1, 2], h), "last H5MD point = tip_z")
        check(np.allclose(v[:, 0, :], [0.3e-3, 0.3e-3, 0.0]), "first point clamped at the anchor")
        pn = [x.decode() if isinstance(x, bytes) else str(x)
              for x in np.atleast_1d(f["particles/posts"].attrs["post_names"])]
        check(pn == ["passive"], "post_names = [passive]")
        r = f["rft"].attrs
        check(int(r["snapshot"]) == nsnap - 1 and r["dt_s"] > 0 and
              r["u_max_m_per_s"] * r["dt_s"] <= 0.1 * L / (n - 1) * (1 + 1e-9),
              "/rft attributes: snapshot, dt with U_max dt <= 0.1 ds")
        lerr = np.abs(ts["post.passive.length"][:] / L - 1).max()
        check(lerr < 1e-4, "length kept to %.2e" % lerr)
        check("analysis/passive" in f and "f_mHz" in f["analysis/passive"].attrs,
              "/analysis/passive f_mHz")
    rc, out, err = run(a.exe, "rft", ini, "--flow", sim, "--snapshot", "1", "--post", "passive",
                       "--set", "run.duration=1 s", "--output", os.path.join(w, "rft1"),
                       "--no-plot", cwd=w)
    check(rc == 0 and "snapshot 000001" in out, "--snapshot 1 --post passive --set: exit 0")

    # the Fig. 3 overlay (driver/plot --compare), if matplotlib is there
    plot = os.path.join(a.src, "driver", "plot", "chemopost_plot.py")
    if subprocess.run(["/usr/bin/python3", "-c", "import matplotlib"], capture_output=True).returncode == 0:
        rc, out, err = run("/usr/bin/python3", plot, sim, "--compare", path, "--out",
                           os.path.join(w, "fig"), cwd=w)
        check(rc == 0 and "figure kind=compare" in out and
              os.path.exists(os.path.join(w, "fig", "sim_compare_passive.png")),
              "chemopost_plot.py sim.h5 --compare rft.h5 draws sim_compare_passive.png")
        rc, out, err = run("/usr/bin/python3", plot, path, "--out", os.path.join(w, "fig"), cwd=w)
        check(rc == 0 and "figure kind=tip" in out and "figure kind=traj" in out,
              "chemopost_plot.py rft.h5 draws tip and trajectory unchanged")
    else:
        print("skip the figure checks: /usr/bin/python3 has no matplotlib")

    # 3. refused inputs
    data = open(sim, "rb").read()

    def refused(name, what, want="flow file", code=4, extra=(), cwd=w):
        rc, out, err = run(a.exe, "rft", ini, "--flow", name, "--output",
                           os.path.join(w, "bad"), "--no-plot", *extra, cwd=cwd)
        check(rc == code and want in err and "Traceback" not in err,
              "%s: exit %d (%d), '%s' in: %s" % (what, code, rc, want, err.strip()[:160]))

    for frac in (0.0, 0.001, 0.01, 0.3, 0.7, 0.99):
        cut = os.path.join(w, "cut.h5")
        with open(cut, "wb") as fh:
            fh.write(data[:int(len(data) * frac)])
        refused(cut, "truncated at %.1f %%" % (100 * frac))
    junk = os.path.join(w, "junk.h5")
    with open(junk, "wb") as fh:
        fh.write(b"not an HDF5 file\n" * 100)
    refused(junk, "not HDF5", "not an HDF5 file")
    refused(os.path.join(w, "missing.h5"), "missing file", "No such file")
    refused(sim, "no snapshot 99", "no snapshot 000099", extra=("--snapshot", "99"))

    def variant(name, edit):
        # a copy of the run file and of its snapshot folder (the links /fields/NNNNNN name
        # SIM.fields/NNNNNN.h5 relative to the run file: the pair is copied together, under the
        # same names, into a folder of its own, so the edits touch the copies only)
        d = os.path.join(w, os.path.splitext(name)[0])
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        p = os.path.join(d, os.path.basename(sim))
        shutil.copy(sim, p)
        sd = os.path.splitext(sim)[0] + ".fields"
        if os.path.isdir(sd):
            shutil.copytree(sd, os.path.join(d, os.path.basename(sd)))
        with h5py.File(p, "r+") as f:
            edit(f)
        return p

    def wrong_cells(f):
        f.attrs["cells"] = np.array([12, 12, 9], dtype=np.int32)
        f.attrs["size"] = np.array([12, 12, 9], float) * f.attrs["dx"]
    refused(variant("cells.h5", wrong_cells), "cells disagree with u's shape", "needs")

    def wrong_size(f):
        f.attrs["size"] = np.array([1.0, 1.0, 1.0])
    refused(variant("size.h5", wrong_size), "size disagrees with cells x dx", "disagree")

    def nan_u(f):
        last = sorted(f["fields"].keys())[-1]
        d = f["fields/%s/u" % last]
        d[1, 2, 3, 0] = np.nan
    refused(variant("nan.h5", nan_u), "NaN in u", "damaged file")

    def no_u(f):
        for k in f["fields"].keys():
            del f["fields/%s/u" % k]
    refused(variant("nou.h5", no_u), "snapshot without u", "no velocity dataset")

    def flat_u(f):
        last = sorted(f["fields"].keys())[-1]
        del f["fields/%s/u" % last]
        f["fields/%s" % last].create_dataset("u", data=np.zeros((8, 12, 36)))
    refused(variant("flat.h5", flat_u), "u of rank 3", "rank 3")

    def no_attrs(f):
        del f.attrs["cells"]
    refused(variant("noattr.h5", no_attrs), "no root attribute cells", "not a chemopost run file")

    # the run file's /fields links lost (a SIGKILL can tear them; the snapshot files are
    # whole): the readers take the snapshots from the files PREFIX.fields/NNNNNN.h5
    def no_links(f):
        del f["fields"]
    nl = variant("nolinks.h5", no_links)
    rc, out, err = run(a.exe, "rft", ini, "--flow", nl, "--snapshot", "1", "--set", "run.duration=1 s",
                       "--output", os.path.join(w, "rft_nolinks"), "--no-plot", cwd=w)
    check(rc == 0 and "snapshot 000001 of %d" % nsnap in out,
          "run file without /fields links: rft reads snapshot 1 from its file (rc %d) %s"
          % (rc, err.strip()[:160]))
    sys.path.insert(0, os.path.join(a.src, "driver", "plot"))
    import h5read  # noqa: E402
    r0, r1 = h5read.open_run(sim), h5read.open_run(nl)
    s0, s1 = r0.snapshots(), r1.snapshots()
    same = s0 == s1 and len(s0) == nsnap and all(
        np.array_equal(r0.field(k, "u"), r1.field(k, "u")) for k, _ in s0)
    r0.close()
    r1.close()
    check(same, "plot/h5read.py: the same %d snapshots and u through the links and from the files"
          % len(s0))
    # a run file copied without its snapshot folder: refused naming the missing file, from
    # its own folder and from w, whose sim.fields (the original's) HDF5's own link traversal
    # would pick up as a fallback relative to the current directory: chemopost's reader
    # opens a link's file relative to the run file's folder only
    lone = os.path.join(w, "lone")
    shutil.rmtree(lone, ignore_errors=True)
    os.makedirs(lone)
    shutil.copy(sim, os.path.join(lone, "sim.h5"))
    refused(os.path.join(lone, "sim.h5"), "run file without its snapshot folder",
            "sim.fields/%06d.h5" % (nsnap - 1), cwd=lone)
    refused(os.path.join(lone, "sim.h5"), "run file without its snapshot folder, read from the "
            "folder of the original", "sim.fields/%06d.h5" % (nsnap - 1))
    here = os.getcwd()
    os.chdir(w)  # what HDF5 itself does, from w
    try:
        with h5py.File(os.path.join(lone, "sim.h5"), "r") as f, h5py.File(sim, "r") as g:
            k = "fields/%06d/u" % (nsnap - 1)
            h5_fallback = np.array_equal(f[k][...], g[k][...])
    except KeyError:
        h5_fallback = False
    finally:
        os.chdir(here)
    check(h5_fallback, "(h5py from w follows the lone copy's link into w/sim.fields: documented)")
    rl = h5read.open_run(os.path.join(lone, "sim.h5"))
    check(rl.snapshots() == [], "plot/h5read.py: the lone copy has no snapshots (%d)" % len(rl.snapshots()))
    rl.close()

    refused(sim, "unknown post", "no post 'nosuch'", code=1, extra=("--post", "nosuch"))
    rc, out, err = run(a.exe, "rft", ini, cwd=w)
    check(rc == 2 and "--flow" in err, "no --flow: exit 2")
    rc, out, err = run(a.exe, "rft", ini, "--flow", sim, "--snapshot", "x", cwd=w)
    check(rc == 2 and "--snapshot" in err, "--snapshot x: exit 2")
    check(not os.path.exists(os.path.join(w, "bad.h5")), "no output written for refused inputs")

    finish()


if __name__ == "__main__":
    main()
