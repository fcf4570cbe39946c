#!/usr/bin/python3
"""test_limits.py — where each method fails, and that chemopost says so rather
than writing garbage (issue 8). Each case runs the built chemopost on a tiny
box (seconds) and checks the exit status and the message:

  tau      LBM tau -> 1/2: BGK below its margin 0.51 and TRT below 0.5005 are
           refused at setup (exit 1, the key and the dt that passes)
  mach     LBM high Mach: a body-force channel whose steady Poiseuille speed
           F H^2 / (8 nu) is 1.8x the bound |u| <= 0.1 (lattice) is stopped by
           the watchdog: exit 3, message with step, time and cell, the last
           checkpoint kept and still restartable
  diffusion  FTCS D dt/dx^2 > 1/6: refused at setup, also when only
           chemistry_every k makes k D dt/dx^2 > 1/6
  peclet   FTCS cell Peclet U dx / D > 2: refused at setup for the declared
           velocity_scale; at run time (a faster flow than declared) one
           warning with step, time and cell (the update stays stable there)
  springs  posts stiffer than the explicit limit lambda M dt^2 <= 4: a given k_s
           and ib_every sub-cycling are refused at setup, naming the spring
  cellre   LBM cell Reynolds number u dx / nu > 10 (TRT near tau = 1/2: stable
           but tens of percent off, perf/RESULTS.md "Stability map"): stopped
           by the watchdog with exit 3, naming the cell; the same duct at a
           tenth of the force runs
  stokes   stokes_scale with Re = s U H / nu > 0.1: refused at setup; a flow
           faster than declared is stopped at run time (exit 3, Re, cell);
           the reaction-fraction limit seen with the scaled dt is refused

Usage: test_limits.py --exe build/double/chemopost --work DIR CASE
"""
import argparse
import os
import re
import shutil
import subprocess
import sys

_count = {"passed": 0, "failed": 0}


def check(ok, what):
    _count["passed" if ok else "failed"] += 1
    print(("ok   " if ok else "FAIL ") + what)
    sys.stdout.flush()


def run(exe, *args, timeout=60):
    p = subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout,
                       env=dict(os.environ, OMP_NUM_THREADS="1"))
    return p.returncode, p.stdout, p.stderr


BOX = """[domain]
size = {n} cells
dx = 100 um
boundary = {bc}
[fluid]
nu = 1e-6 m^2/s
rho0 = 1000 kg/m^3
g = 9.81 m/s^2
{fluid}
[run]
duration = {duration}
output_interval = {out}
checkpoint_interval = {ck}
[analysis]
transient = 0 s
{analysis}
{extra}
"""


def scene(work, name, n="8 x 8 x 8", bc="walls walls walls", fluid="dt = 1.67e-3 s",
          duration="0.5 s", out="0.0167 s", ck="0 s", analysis="", extra=""):
    path = os.path.join(work, name + ".ini")
    with open(path, "w") as f:
        f.write(BOX.format(n=n, bc=bc, fluid=fluid, duration=duration, out=out, ck=ck,
                           analysis=analysis, extra=extra))
    return path


def out(work, name):
    return ["--output", os.path.join(work, name), "--no-plot", "--quiet"]


SPECIES = """[species S]
D = {D}
beta = 2e-4 1/mM
C0 = {C0}
"""
BLOB = """initial = gaussian
centre = 0.4 mm, 0.4 mm, 0.4 mm
width = 0.15 mm
amplitude = {amp}
"""
POST = """[post p]
x = 0.4 mm
y = 0.4 mm
beads = 3
bond = 1.75 cells
radius = 1.3 cells
kappa_b = 0.057 pN mm^2
{extra}
"""


def case_tau(exe, work):
    # BGK: tau = 1/2 + 3 nu dt / dx^2; dt = 1.67e-5 s gives tau = 0.505
    p = scene(work, "bgk", fluid="dt = 1.67e-5 s\ncollision = bgk")
    rc, so, se = run(exe, "run", p, *out(work, "bgk"))
    check(rc == 1 and "below the BGK stability margin 0.51" in se and "dt >= " in se,
          f"BGK tau = 0.505 refused at setup with the dt that passes (exit {rc}): {se.strip()[-160:]}")
    check(not os.path.exists(os.path.join(work, "bgk.h5")), "nothing written")
    p = scene(work, "trt", fluid="tau = 0.5004\ncollision = trt")
    rc, so, se = run(exe, "run", p, *out(work, "trt"))
    check(rc == 1 and "0.5005" in se, f"TRT tau = 0.5004 refused at setup (exit {rc}): {se.strip()[-160:]}")
    p = scene(work, "trt_ok", fluid="tau = 0.5006\ncollision = trt", duration="0.01 s")
    rc, so, se = run(exe, "info", p)
    check(rc == 0, f"TRT tau = 0.5006 accepted (exit {rc})")


def case_mach(exe, work):
    # periodic duct along x, walls in y and z (8 x 8 cells between the half-way
    # walls), tau = 1 (nu = 1/6): steady centre speed of a square duct
    # 0.0737 F H^2 / nu = 28 F (lattice); F = 0.00625 gives 0.18, 1.8x the bound. Lattice force density
    # F = f dt^2 / (rho0 dx) with dt = 1/600 s (tau = 1), dx = 1e-4 m:
    # f = 0.00625 * 1000 * 1e-4 / (1/600)^2 = 225 N/m^3
    p = scene(work, "mach", bc="periodic walls walls", fluid="tau = 1",
              duration="1 s", out="0.05 s", ck="0.0167 s",
              extra="[body_force]\nforce_density = 225, 0, 0 N/m^3\n")
    rc, so, se = run(exe, "run", p, *out(work, "mach"))
    msg = se.strip()
    check(rc == 3, f"high Mach stopped by the watchdog: exit {rc}")
    check("unstable at step" in msg and "(t = " in msg and "cell (" in msg,
          f"message names step, time and cell: {msg[:300]}")
    ck = os.path.join(work, "mach.ckpt")
    check(os.path.exists(ck) and "last good checkpoint" in msg, "the last checkpoint is kept")
    if os.path.exists(ck):
        rc2, so2, se2 = run(exe, "run", p, *out(work, "mach"), "--restart", ck)
        check("restart: " in so2 and rc2 == 3,
              f"the kept checkpoint restarts (then the same blow-up: exit {rc2})")
    # the same channel at a third of the force stays below the bound and runs
    p = scene(work, "mach_ok", bc="periodic walls walls", fluid="tau = 1", duration="1 s",
              out="0.05 s", extra="[body_force]\nforce_density = 75, 0, 0 N/m^3\n")
    rc, so, se = run(exe, "run", p, *out(work, "mach_ok"))
    check(rc == 0, f"the same duct at F/3 (steady centre speed 0.06 < 0.1) runs: exit {rc}")


def case_diffusion(exe, work):
    # D dt/dx^2 = D * 1.67e-3 / 1e-8 > 1/6  <=>  D > 9.98e-7 m^2/s
    p = scene(work, "diff", extra=SPECIES.format(D="1.2e-6 m^2/s", C0="10 mM"))
    rc, so, se = run(exe, "run", p, *out(work, "diff"))
    check(rc == 1 and "exceeds 1/6" in se and "[species S] D" in se,
          f"D dt/dx^2 = 0.2 refused at setup naming the key (exit {rc}): {se.strip()[-200:]}")
    # 0.12 passes alone, but chemistry every 2 steps makes the step 2 dt: 0.24
    p = scene(work, "diff_k", extra=SPECIES.format(D="7.2e-7 m^2/s", C0="10 mM") +
              "[numerics]\nchemistry_every = 2\n")
    rc, so, se = run(exe, "run", p, *out(work, "diff_k"))
    check(rc == 1 and ("1/6" in se or "0.1667" in se),
          f"k D dt/dx^2 = 0.24 with chemistry_every = 2 refused (exit {rc}): {se.strip()[-200:]}")
    rc, so, se = run(exe, "info", p)
    check(rc == 1 and "check diffusion.S" in so and "FAIL" in so,
          "chemopost info prints the failed diffusion check")


def case_peclet(exe, work):
    # U dx / D = 1e-4 m/s * 1e-4 m / 1.4e-9 = 7.1 > 2
    p = scene(work, "pe", analysis="velocity_scale = 100 um/s",
              extra=SPECIES.format(D="1.4e-9 m^2/s", C0="10 mM"))
    rc, so, se = run(exe, "run", p, *out(work, "pe"))
    check(rc == 1 and "cell Peclet number" in se and "exceeds 2" in se,
          f"declared cell Peclet 7.1 refused at setup (exit {rc}): {se.strip()[-220:]}")
    # a body-force channel faster than declared: u ~ 0.01 lattice = 0.6 mm/s, Pe ~ 40
    p = scene(work, "pe_run", bc="periodic walls walls", fluid="tau = 1", duration="0.3 s",
              out="0.05 s", extra=SPECIES.format(D="1.4e-9 m^2/s", C0="10 mM") +
              "[body_force]\nforce_density = 7.5, 0, 0 N/m^3\n")
    rc, so, se = run(exe, "run", p, *out(work, "pe_run"))
    check(rc == 0 and se.count("cell Peclet number") == 1 and "exceeds 2 at cell (" in se,
          f"run-time cell Peclet > 2: one warning with step and cell (exit {rc}): {se.strip()[:220]}")


def case_springs(exe, work):
    # k_s = 0.02 N/m = 55.8 lattice: lambda M dt^2 = 4 k_s M = 55 > 4; it does
    # blow up (kernels/POSTS.md measured the blow-up at k_s ~ 42-45 lattice)
    p = scene(work, "ks", extra=POST.format(extra="k_s = 0.02 N/m"))
    rc, so, se = run(exe, "run", p, *out(work, "ks"))
    check(rc == 1 and "stretching spring" in se,
          f"a stiff given k_s refused at setup (exit {rc}): {se.strip()[-220:]}")
    rc, so, se = run(exe, "info", p)
    check(rc == 1 and "spring" in so and "FAIL" in so, "chemopost info prints the failed post check")
    p = scene(work, "ib", extra=POST.format(extra="") + "[numerics]\nib_every = 4\n")
    rc, so, se = run(exe, "run", p, *out(work, "ib"))
    check(rc == 1 and "spring" in se and "dt" in se,
          f"ib_every = 4 (bead dt 4) refused by the explicit spring limit (exit {rc}): {se.strip()[-220:]}")
    p = scene(work, "ib1", extra=POST.format(extra="") + "[numerics]\nib_every = 1\n")
    rc, so, se = run(exe, "info", p)
    check(rc == 0, f"ib_every = 1 accepted (exit {rc})")


def case_stokes(exe, work):
    blob = SPECIES.format(D="1.4e-9 m^2/s", C0="0 mM") + BLOB.format(amp="10 mM")
    p = scene(work, "st", analysis="velocity_scale = 5 um/s", out="1 s", extra=blob +
              "[numerics]\nstokes_scale = 40\n")
    rc, so, se = run(exe, "run", p, *out(work, "st"))
    check(rc == 1 and "Re = s U H / nu" in se and "stokes_scale <= " in se,
          f"s = 40, U = 5 um/s (Re = 0.16 in a 0.8 mm box) refused at setup (exit {rc}): {se.strip()[-220:]}")
    rc, so, se = run(exe, "info", p, "--set", "numerics.stokes_scale=4")
    check(rc == 0 and "Re = 0.016" in so, "s = 4: info prints Re = 0.016")
    # declared 0.5 um/s (setup Re = 40 * 0.5e-6 * 0.8e-3 / 1e-6 = 0.016) but the
    # blob drives a mean speed of several um/s: caught at run time
    p = scene(work, "st_run", analysis="velocity_scale = 0.5 um/s", duration="2 s", out="0.1 s",
              ck="0.2 s", extra=blob + "[numerics]\nstokes_scale = 40\n")
    rc, so, se = run(exe, "run", p, *out(work, "st_run"))
    check(rc == 3 and "the scaled flow's Re" in se and "cell (" in se and "unstable at step" in se,
          f"Re above 0.1 caught at run time (exit {rc}): {se.strip()[:300]}")
    # the s it suggests passes: rounded down, not to nearest (3.996 once printed as 4);
    # tolerance 1e-4: Re is printed to 4 digits
    m_re = re.search(r"Re = s <\|u\|> H / nu = ([0-9.eE+-]+)", se)
    m_s = re.search(r"at most ([0-9.eE+-]+) would pass", se)
    ok = bool(m_re and m_s) and float(m_s.group(1)) * float(m_re.group(1)) / 40 <= 0.1 * (1 + 1e-4)
    check(ok, "the suggested stokes_scale passes: " + (f"{m_s.group(1)} x Re {m_re.group(1)} / 40"
          if m_re and m_s else "no suggestion in: " + se.strip()[:200]))
    # the scaled dt makes an enzyme's reaction fraction too large
    enz = SPECIES.format(D="1.4e-9 m^2/s", C0="50 mM") + \
        "[enzyme CAT]\nreactant = S\nr_m = 1e-10 mol/s\nK_M = 37.5 mM\n" + \
        POST.format(extra="coating = CAT")
    p = scene(work, "st_rx", analysis="velocity_scale = 1 um/s", out="1 s", extra=enz +
              "[numerics]\nstokes_scale = 50\n")
    rc, so, se = run(exe, "run", p, *out(work, "st_rx"))
    check(rc == 1 and "reaction" in se,
          f"s = 50: reaction fraction 0.22 > 0.1 with the scaled dt refused (exit {rc}): {se.strip()[-220:]}")


def case_cellre(exe, work):
    # TRT at tau = 0.5008 (nu = 0.0008/3 = 2.67e-4 lattice; dt = 2.67e-6 s from
    # tau, nu and dx), periodic duct along x. Lattice force F = 1.13e-6: the
    # centre accelerates at ~F per step (viscous effects reach it only after
    # ~(H/2)^2/nu = 6e4 steps), so u dx/nu = u/nu passes 10 at ~2400 steps
    # (6.4 ms) while |u| ~ 0.003 is far below the Mach bound; its steady
    # state (~0.02, u dx/nu ~ 75) would be tens of percent off the Stokes duct.
    # f = F rho0 dx / dt^2 = 1.13e-6 * 1000 * 1e-4 / (2.667e-6)^2 = 1.59e4 N/m^3
    p = scene(work, "cellre", bc="periodic walls walls", fluid="tau = 0.5008\ncollision = trt",
              duration="0.03 s", out="0.001 s",
              extra="[body_force]\nforce_density = 1.59e4, 0, 0 N/m^3\n")
    rc, so, se = run(exe, "run", p, *out(work, "cellre"))
    msg = se.strip()
    check(rc == 3, f"cell Reynolds number > 10 stopped by the watchdog: exit {rc}: {msg[-300:]}")
    check("cell Reynolds number" in msg and "exceeds 10" in msg and "cell (" in msg
          and "unstable at step" in msg, f"message names the limit, step and cell: {msg[:400]}")
    # a tenth of the force: u dx/nu reaches ~3.4 by the end (0.03 s), and the run completes
    p = scene(work, "cellre_ok", bc="periodic walls walls", fluid="tau = 0.5008\ncollision = trt",
              duration="0.03 s", out="0.001 s",
              extra="[body_force]\nforce_density = 1.59e3, 0, 0 N/m^3\n")
    rc, so, se = run(exe, "run", p, *out(work, "cellre_ok"))
    check(rc == 0, f"the same duct at F/10 runs: exit {rc}: {se.strip()[-200:]}")


CASES = {k[5:]: v for k, v in globals().items() if k.startswith("case_")}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("case", choices=sorted(CASES))
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    CASES[a.case](a.exe, a.work)
    print(f"{_count['passed']} passed, {_count['failed']} failed")
    return 1 if _count["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
