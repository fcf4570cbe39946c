#!/usr/bin/python3
"""perf/stability_map.py — where the LBM and the FTCS update stop working, and
what chemopost does there (issue 8): a sweep of tiny-box runs, each classified
by chemopost's exit status:

  stable    exit 0: the run completed (LBM panels: and its steady duct speed is
            within 5 % of the Stokes duct solution)
  inaccurate  exit 0 but more than 5 % off that solution: a result chemopost
            does not flag (the steady flow of a periodic duct has no inertia;
            the deviation is the lattice's own error at high Ma and small tau)
  detected  exit 3: the run-time watchdog stopped it (non-finite value, |u|
            above the Mach bound 0.1, density out of [0.9, 1.1], ...)
  refused   exit 1: a setup check refused it before any step

Panels (lattice units, dx = 100 um, nu = 1e-6 m^2/s):
  (tau, F), BGK and TRT: a periodic duct along x, 4 x 6 x 6 cells, walls in y
      and z, driven by a body force F (lattice force density); run for
      max(2000, 2 H^2 / nu) steps (capped at 1e5), i.e. to near steady state.
      Drawn: the tau margins (BGK 0.51, TRT 0.5005) and the Mach bound of the
      steady duct flow, u_max = 0.0737 F H^2 / nu = 0.1 (square-duct centre
      speed, H = 6), the watchdog's |u| limit, and the steady cell Reynolds
      number u dx / nu = 10 beyond which the duct speed is more than ~5 % below
      the Stokes solution although every value stays finite and |u| < 0.1
      (measured near tau = 1/2: 4 % at u/nu = 8.7, 26 % at 26; not detected).
  (dt, D): a closed 6^3 box with a Gaussian solute blob (no flow forcing, tau
      from dt), 200 steps; drawn: the FTCS diffusion limit D dt / dx^2 = 1/6.

  perf/stability_map.py [--exe build/double/chemopost] [--out perf/stability_map.png]
                        [--work build/stability_map] [--quick]
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(HERE)
DX, NU, RHO = 1e-4, 1e-6, 1000.0
H = 6
DUCT_COEF = 0.0737  # square duct: u_centre = 0.0737 F H^2 / nu
CELL_RE = 10        # measured: the duct speed is ~5 % low at u dx / nu ~ 10 (4 % at 8.7, 26 % at 26)
ACC_TOL = 0.05      # a completed duct run farther than this from the Stokes duct speed: "inaccurate"


def duct(tau, F, collision):
    dt = (tau - 0.5) * DX * DX / (3 * NU)
    nu_l = (tau - 0.5) / 3
    steps = int(min(1e5, max(2000, 2 * H * H / nu_l)))
    f_si = F * RHO * DX / dt ** 2  # lattice force density -> N/m^3
    return f"""[domain]
size = 4 x {H} x {H} cells
dx = 100 um
boundary = periodic walls walls
[fluid]
nu = 1e-6 m^2/s
rho0 = 1000 kg/m^3
tau = {tau!r}
collision = {collision}
[body_force]
force_density = {f_si!r}, 0, 0 N/m^3
[run]
duration = {steps * dt!r} s
output_interval = {steps * dt / 4!r} s
[analysis]
transient = 0 s
"""


def blob(dt, D):
    return f"""[domain]
size = 6 x 6 x 6 cells
dx = 100 um
[fluid]
nu = 1e-6 m^2/s
rho0 = 1000 kg/m^3
dt = {dt!r} s
collision = trt
[species S]
D = {D!r} m^2/s
beta = 0 1/mM
C0 = 1 mM
initial = gaussian
centre = 0.3 mm, 0.3 mm, 0.3 mm
width = 0.1 mm
amplitude = 10 mM
[run]
duration = {200 * dt!r} s
output_interval = {50 * dt!r} s
[analysis]
transient = 0 s
"""


def duct_theory(F, nu_l):
    """steady square-duct (side H, walls half-way) speed at the cell centre next to the axis,
    (y, z) = (1/2, 1/2) from it: the series solution of nu lap u = -F"""
    a, y, z = float(H), 0.5, 0.5
    s = 0.0
    for n in range(1, 80, 2):
        s += ((-1) ** ((n - 1) // 2) / n ** 3 * (1 - np.cosh(n * np.pi * z / a) / np.cosh(n * np.pi / 2))
              * np.cos(n * np.pi * y / a))
    return 4 * F * a * a / (nu_l * np.pi ** 3) * s


def classify(exe, work, name, text, expect=None, dt=None):
    path = os.path.join(work, name + ".ini")
    with open(path, "w") as f:
        f.write(text)
    p = subprocess.run([exe, "run", path, "--output", os.path.join(work, name), "--no-plot",
                        "--quiet", "--threads", "1"], capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, OMP_NUM_THREADS="1"))
    kind = {0: "stable", 3: "detected", 1: "refused"}.get(p.returncode, f"exit {p.returncode}")
    msg = (p.stderr.strip().splitlines() or [""])[-1][:200]
    if kind == "stable" and expect is not None:
        import h5py
        with h5py.File(os.path.join(work, name + ".h5"), "r") as f:
            u = float(f["timeseries/u_max"][-1]) * dt / DX
        err = abs(u - expect) / expect
        msg = f"u_max = {u:.4g}, Stokes duct theory {expect:.4g}, error {err:.3g}"
        if err > ACC_TOL:
            kind = "inaccurate"
    for ext in (".h5", ".xmf", ".ckpt"):
        try:
            os.remove(os.path.join(work, name + ext))
        except OSError:
            pass
    return kind, msg


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--exe", default=os.path.join(SRC, "build/double/chemopost"))
    ap.add_argument("--out", default=os.path.join(HERE, "stability_map.png"))
    ap.add_argument("--work", default=os.path.join(SRC, "build/stability_map"))
    ap.add_argument("--quick", action="store_true", help="a coarser grid")
    ap.add_argument("--replot", action="store_true", help="draw WORK/stability_map.json again, run nothing")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    n = 5 if a.quick else 8
    taus = np.array([0.5003, 0.5008, 0.502, 0.505, 0.508, 0.515, 0.55, 0.7, 1.0, 1.6][: n + 2])
    Fs = np.logspace(-6, -1.5, n)
    dts = np.logspace(-3, 0.5, n)
    Ds = np.logspace(-9, -7, n)
    res = {"bgk": [], "trt": [], "ftcs": []}
    if a.replot:
        res = json.load(open(os.path.join(a.work, "stability_map.json")))
        taus = np.array(sorted({r[0] for r in res["bgk"]}))
        dts = np.array(sorted({r[0] for r in res["ftcs"]}))
        Ds = np.array(sorted({r[1] for r in res["ftcs"]}))
    for coll in (() if a.replot else ("bgk", "trt")):
        for tau in taus:
            for F in Fs:
                nu_l = (tau - 0.5) / 3
                k, m = classify(a.exe, a.work, f"{coll}_{tau:g}_{F:.3g}", duct(float(tau), float(F), coll),
                                expect=duct_theory(F, nu_l), dt=(tau - 0.5) * DX * DX / (3 * NU))
                res[coll].append((float(tau), float(F), k, m))
                print(f"{coll} tau={tau:<7g} F={F:<9.3g} {k:9s} {m[:110]}", flush=True)
    for dt in (() if a.replot else dts):
        for D in Ds:
            k, m = classify(a.exe, a.work, f"ftcs_{dt:.3g}_{D:.3g}", blob(float(dt), float(D)))
            res["ftcs"].append((float(dt), float(D), k, m))
            print(f"ftcs dt={dt:<9.3g} D={D:<9.3g} {k:9s} {m[:110]}", flush=True)
    if not a.replot:
        json.dump(res, open(os.path.join(a.work, "stability_map.json"), "w"), indent=1)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    style = {"stable": ("o", "tab:green"), "inaccurate": ("D", "tab:purple"),
             "detected": ("X", "tab:orange"), "refused": ("s", "tab:red")}
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    tline = np.linspace(0.5001, taus.max(), 300)
    for ax, coll, tmin in ((axes[0], "bgk", 0.51), (axes[1], "trt", 0.5005)):
        for kind, (mk, col) in style.items():
            pts = [(t - 0.5, F) for t, F, k, _ in res[coll] if k == kind]
            if pts:
                ax.scatter(*zip(*pts), marker=mk, c=col, s=40, label=kind, edgecolors="k", lw=0.4)
        other = [(t - 0.5, F) for t, F, k, _ in res[coll] if k not in style]
        if other:
            ax.scatter(*zip(*other), marker="*", c="k", s=50, label="other exit")
        ax.plot(tline - 0.5, 0.1 * ((tline - 0.5) / 3) / (DUCT_COEF * H * H), "k--", lw=1,
                label="steady |u| = 0.1 (watchdog Mach bound)")
        nl = (tline - 0.5) / 3
        ax.plot(tline - 0.5, CELL_RE * nl * nl / (DUCT_COEF * H * H), color="tab:purple", ls="-.",
                lw=1, label=f"steady cell Reynolds u dx / nu = {CELL_RE:g}")
        ax.axvline(tmin - 0.5, color="tab:red", ls=":", lw=1.2, label=f"tau margin {tmin}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("tau - 1/2")
        ax.set_ylabel("body force F (lattice force density)")
        ax.set_title(f"LBM {coll.upper()}: duct 4 x {H} x {H}, to near steady state", fontsize=9)
        ax.set_ylim(1e-10, 0.3)
        ax.legend(fontsize=6.5, loc="lower right", framealpha=0.8)
        ax.grid(True, which="both", alpha=0.25)
    ax = axes[2]
    for kind, (mk, col) in style.items():
        pts = [(dt, D) for dt, D, k, _ in res["ftcs"] if k == kind]
        if pts:
            ax.scatter(*zip(*pts), marker=mk, c=col, s=40, label=kind, edgecolors="k", lw=0.4)
    dl = np.logspace(np.log10(dts.min()), np.log10(dts.max()), 100)
    ax.plot(dl, DX * DX / (6 * dl), "k--", lw=1, label="D dt / dx^2 = 1/6")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(Ds.min() / 1.5, Ds.max() * 1.5)
    ax.set_xlabel("dt [s]")
    ax.set_ylabel("D [m^2/s]")
    ax.set_title("FTCS: closed 6^3 box, Gaussian blob, 200 steps", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    ax.grid(True, which="both", alpha=0.25)
    fig.suptitle("chemopost stability map: stable (exit 0; LBM: steady speed within 5 % of the Stokes "
                 "duct solution), inaccurate (exit 0 but > 5 % off: not detected), detected by the "
                 "watchdog (exit 3), refused at setup (exit 1)", fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"stability_map: wrote {a.out}")
    counts = {c: {k: sum(1 for r in res[c] if r[2] == k) for k in style}
              for c in res}
    print(json.dumps(counts))
    return 0


if __name__ == "__main__":
    sys.exit(main())
