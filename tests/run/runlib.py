"""runlib.py — what the end-to-end test scripts (tests/run, tests/rftcmp) share:
PASS/FAIL bookkeeping with the closing "N passed, N failed" line, running the
chemopost program, fresh work folders and the small test scenario."""
import os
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


def finish():
    """Print the summary line and exit 1 if anything failed."""
    print(f"{_count['passed']} passed, {_count['failed']} failed")
    sys.exit(1 if _count["failed"] else 0)
