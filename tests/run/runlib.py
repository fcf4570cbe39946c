"""runlib.py — what the end-to-end test scripts (tests/run, tests/rftcmp, tests/rft) share:
PASS/FAIL bookkeeping with the closing "N passed, N failed" line, running the
chemopost program, fresh work folders, the small test scenario and a synthetic
shear flow on its chamber."""
import os
import re
import shutil
import subprocess
import sys

_count = {"passed": 0, "failed": 0}


def check(ok, what):
    """One checked property: prints "ok"/"FAIL" and counts it."""
    _count["passed" if ok else "failed"] += 1
    print(("ok   " if ok else "FAIL ") + what)
    sys.stdout.flush()


def skip(what):
    """A check that cannot run here (e.g. mounting needs root): counted as passed."""
    _count["passed"] += 1
    print("SKIP " + what)


def run(exe, *args, cwd=None, timeout=120):
    """Run the program; returns (exit code, stdout, stderr)."""
    p = subprocess.run([exe, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def fresh(d):
    """An empty work folder d (removed first if it exists)."""
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def small(src):
    """The 12 x 12 x 8-cell scenario of the end-to-end tests."""
    return os.path.join(src, "tests", "run", "small.ini")


SMALL_CELLS = (12, 12, 8)  # small()'s chamber
SMALL_DX = 100e-6


def write_shear_flow(path, times, rates, time_attr=True, ids=None):
    """A run-file-like flow on small()'s chamber: u_x = rate_k * z at cell centres for
    snapshot k (numbered ids[k], default k), which chemopost rft's trilinear
    interpolation reproduces exactly (wall at z = 0)."""
    import h5py
    import numpy as np
    nx, ny, nz = SMALL_CELLS
    z = (np.arange(nz) + 0.5) * SMALL_DX
    with h5py.File(path, "w") as f:
        f.attrs["cells"] = np.array(SMALL_CELLS, dtype=np.int32)
        f.attrs["dx"] = SMALL_DX
        f.attrs["origin"] = np.zeros(3)
        f.attrs["size"] = np.array(SMALL_CELLS, float) * SMALL_DX
        for k, (t, g) in enumerate(zip(times, rates)):
            grp = f.create_group("fields/%06d" % (ids[k] if ids else k))
            if time_attr:
                grp.attrs["time"] = float(t)
            grp.attrs["step"] = k
            u = np.zeros((nz, ny, nx, 3))
            u[:, :, :, 0] = g * z[:, None, None]
            grp.create_dataset("u", data=u)


def finish():
    """Print the summary line and exit 1 if anything failed."""
    print(f"{_count['passed']} passed, {_count['failed']} failed")
    sys.exit(1 if _count["failed"] else 0)


def h5_datasets(path, prefixes=None):
    """{name: value} of every dataset of run file path whose name starts with one of prefixes
    (None: all), the snapshots included: /fields/NNNNNN are external links to the snapshot files
    PREFIX.fields/NNNNNN.h5, which h5py's visititems does not follow, so they are read through
    the links here. A link that does not resolve gives {"fields/NNNNNN": "unreadable: why"}."""
    import h5py
    out = {}
    want = (lambda n: True) if prefixes is None else (lambda n: n.startswith(tuple(prefixes)))
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and want(name):
                out[name] = obj[()]
        f.visititems(visit)
        for k in (f["fields"] if "fields" in f else []):
            try:
                g = f["fields"][k]
                for d in g:
                    n = f"fields/{k}/{d}"
                    if n not in out and isinstance(g[d], h5py.Dataset) and want(n):
                        out[n] = g[d][()]
            except Exception as e:  # noqa: BLE001
                out[f"fields/{k}"] = f"unreadable: {e}"
    return out


def snapshot_files(prefix):
    """(whole, bad, tmp): the snapshot files PREFIX.fields/NNNNNN.h5 that open and read back
    whole with h5py (every dataset of /fields/NNNNNN), those that do not (name: why), and the
    .tmp files left in the folder."""
    import h5py
    d = prefix + ".fields"
    whole, bad, tmp = [], {}, []
    for n in sorted(os.listdir(d)) if os.path.isdir(d) else []:
        if n.endswith(".tmp"):
            tmp.append(n)
            continue
        m = re.fullmatch(r"(\d{6})\.h5", n)
        if not m:
            continue
        try:
            with h5py.File(os.path.join(d, n), "r") as f:
                g = f["fields/" + m.group(1)]
                float(g.attrs["time"])
                for k in g:
                    g[k][()]
            whole.append(m.group(1))
        except Exception as e:  # noqa: BLE001
            bad[n] = str(e)
    return whole, bad, tmp
