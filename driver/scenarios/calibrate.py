#!/usr/bin/python3
"""calibrate.py — set K_M, S r_m and beta of driver/scenarios/calibrate.ini from
the paper's observables for one central CAT post (CALIBRATION.md explains the
physics and the assumptions):

  mean |u| peaks at U_PEAK = 5 um/s after ~6 min, is U_4H = 3.5 um/s after 4 h;
  the mean concentration is C0/2 after T_HALF = 4 h.

Subcommands (run with /usr/bin/python3: it has numpy, h5py, matplotlib):

  analyse RUN.h5            the run's observables, the derived relations and
                            its own projection (exponents from it alone)
  propose RUN.h5 [RUN.h5..] the next K_M, r_m, beta from the last run, the
                            exponents from it and an earlier one; prints the
                            next command and "converged" (r_m and beta move
                            by less than TOL)
  check RUN.h5              a long (4 h) run: the observables read directly
  report RUN.h5 [--ref EARLIER.h5 ...] [--state STATE.h5] [--long RUN4H.h5]
         --png FIG.png --table TABLE.md
                            the figure (mean |u| and mean C vs time against
                            the targets) and the table of how close each
                            lands; --state: a run started at the projected
                            C(4 h), compared with the projection at its mean C

Runs are read from their HDF5 files (/timeseries, the scenario text and its
--set overrides in the root attributes), so any chemopost run of a one-
species, one-enzyme scene can be analysed.

The model behind "propose" (no 4 h runs needed):
  * consumption R(t) = -dN/dt from the run's total amount N(t) (closed box,
    conservative FTCS: the only sink is the reaction);
  * the bead concentration C_b(t) from Michaelis-Menten inverted:
    R = n r_m C_b / (K_M + C_b)  ->  C_b = K_M x / (1 - x), x = R / (n r_m);
  * the depletion "resistance" G(t) = (Cbar - C_b) / R (mM per mol/s): the
    depletion around the beads is linear in the sink strength for a given
    flow, so G is a property of the geometry and the flow, not of r_m, K_M;
  * Cbar(t) for any (K_M, r_m) by integrating dCbar/dt = -R/V with
    C_b = Cbar - G R (a quadratic for C_b), G(t) measured up to the end of
    the run and its last-10-min mean after that, scaled as (beta R)^-g with
    the flow (measured between two runs);
  * velocity: while R is nearly constant (it is over a run), beta and the
    kinetics enter the flow only through the buoyancy source beta R (the
    deficit field is linear in R for a given flow, the flow depends on beta
    times it). So u_peak ~ (beta R_peak)^p_peak, the plateau after the
    overshoot u_end ~ (beta R_end)^p_end and t_peak ~ (beta R)^-q, with the
    exponents measured by the secant between two runs of different beta R
    (Stokes flow with a frozen concentration field would give p = 1; the
    measured p < 1 because the flow also advects the deficit, Pe ~ 4);
    p_end from the run's own plateau slope. After the run,
    u(t) = u_end (R(t) / R_end)^p_end (quasi-steady plateau);
  * K_M from u(4 h) / u_peak = 3.5 / 5 when some K_M in [0.01, 100] C0 meets
    it, else K_LINEAR C0 (first-order kinetics, the closest), then S r_m from
    the half-life and beta from the peak.
"""
import argparse
import configparser
import json
import math
import os
import re
import sys

import numpy as np

U_PEAK = 5e-6       # m/s, paper Sec. III A
T_PEAK = 6 * 60.0   # s
U_4H = 3.5e-6       # m/s
T_HALF = 4 * 3600.0 # s
TOL = 0.01          # a proposal that moves r_m and beta by less than this: stop
PLATEAU = 600.0     # s: after the overshoot, the quasi-steady plateau
K_LINEAR = 10.0     # K_M / C0 taken when only first-order kinetics comes close

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "calibrate.ini")

# --------------------------------------------------------------------------
# reading a run file


def _value(text, unit, what):
    """'1.5e-11 mol/s' -> 1.5e-11 when the unit is the expected one."""
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*(.*?)\s*", text)
    if not m or m.group(2) != unit:
        raise SystemExit(f"calibrate.py: {what} = '{text}': expected a number in {unit}")
    return float(m.group(1))


def scenario_of(f):
    """The INI of a run file (its text with the --set overrides applied)."""
    text = f.attrs["scenario"]
    text = text.decode() if isinstance(text, bytes) else str(text)
    cp = configparser.ConfigParser(comment_prefixes=(";", "#"), inline_comment_prefixes=(" ;", " #"),
                                   strict=False, interpolation=None)
    cp.read_string(text)
    ov = f.attrs.get("overrides", "")
    ov = ov.decode() if isinstance(ov, bytes) else str(ov)
    for line in filter(None, ov.split("\n")):
        lhs, val = line.split("=", 1)
        sec, key = lhs.split(".", 1)
        if not cp.has_section(sec):
            cp.add_section(sec)
        cp.set(sec, key, val.strip())
    return cp


def load(path):
    """Time series and parameters of one calibration run (SI units, mM for C)."""
    import h5py
    with h5py.File(path, "r") as f:
        ts = f["timeseries"]
        n = min(ts[k].shape[0] for k in ts)  # a torn last row: use the shortest column
        cp = scenario_of(f)
        sp = [s for s in cp.sections() if s.startswith("species ")]
        ez = [s for s in cp.sections() if s.startswith("enzyme ")]
        if len(sp) != 1 or len(ez) != 1:
            raise SystemExit(f"calibrate.py: {path}: the calibration needs one species and one enzyme")
        name = sp[0].split(None, 1)[1]
        run = {
            "path": path,
            "t": ts["time"][:n],
            "u": ts["u_mean"][:n],
            "C": ts["C_mean." + name][:n],
            "N": ts["N_total." + name][:n],
            "species": name,
            "beta": _value(cp.get(sp[0], "beta"), "1/mM", "beta"),
            "C0": _value(cp.get(sp[0], "C0"), "mM", "C0"),
            "r_m": _value(cp.get(ez[0], "r_m"), "mol/s", "r_m"),
            "K_M": _value(cp.get(ez[0], "K_M"), "mM", "K_M"),
            "beads": int(f["parameters"].attrs["beads." + ez[0].split(None, 1)[1]]),
            "V": float(np.prod(f.attrs["size"])),
            "chemistry_every": int(cp.get("numerics", "chemistry_every", fallback="1").split()[0]),
        }
    return run


# --------------------------------------------------------------------------
# observables and derived relations


def smooth(y, w):
    """Centred running mean over w samples (edges: shorter windows)."""
    if w <= 1:
        return y.copy()
    k = np.ones(w)
    return np.convolve(y, k, "same") / np.convolve(np.ones_like(y), k, "same")


def peak(t, u):
    """Largest value and its time (parabola through the three top samples)."""
    i = int(np.argmax(u))
    if 0 < i < len(u) - 1:
        a, b, c = u[i - 1], u[i], u[i + 1]
        den = a - 2 * b + c
        d = 0.5 * (a - c) / den if den != 0 else 0.0
        return b - 0.25 * (a - c) * d, t[i] + d * (t[1] - t[0])
    return u[i], t[i]


def analyse(run):
    """Observables of a run and the relations the model needs."""
    t, u, C, N = run["t"], run["u"], run["C"], run["N"]
    n, r_m, K = run["beads"], run["r_m"], run["K_M"]
    # consumption rate: central difference of N, mol/s (the first row is t = 0)
    R = -np.gradient(N, t)
    R = smooth(R, 3)
    x = np.clip(R / (n * r_m), 1e-12, 1 - 1e-12)
    Cb = K * x / (1 - x)                  # mM at the beads (kernel-interpolated)
    G = (C - Cb) / np.maximum(R, 1e-300)  # mM per mol/s
    u_pk, t_pk = peak(t, u)
    i_pk = int(np.argmin(abs(t - t_pk)))
    late = t >= t[-1] - 600.0             # the last 10 min
    a = {
        "u_peak": float(u_pk), "t_peak": float(t_pk),
        "u_end": float(u[-1]), "t_end": float(t[-1]),
        "C_end": float(C[-1]), "R_peak": float(R[i_pk]), "R_end": float(np.mean(R[late])),
        "Cb_peak": float(Cb[i_pk]), "Cb_end": float(np.mean(Cb[late])),
        "G_peak": float(G[i_pk]), "G_end": float(np.mean(G[late])),
        "G_drift": float((np.mean(G[late]) - np.mean(G[(t >= t[-1] - 1800) & (t < t[-1] - 1200)]))
                         / np.mean(G[late])) if t[-1] > 1800 else float("nan"),
        "u_plateau": float(np.mean(u[late])),
    }
    # within the run: the plateau's d ln u / d ln R (R falls slowly as C does)
    pl = t >= PLATEAU
    if np.count_nonzero(pl) > 10 and np.ptp(np.log(R[pl])) > 1e-3:
        a["p_plateau"] = float(np.polyfit(np.log(R[pl]), np.log(u[pl]), 1)[0])
    if C[-1] <= 0.5 * run["C0"]:
        a["t_half_measured"] = float(np.interp(0.5 * run["C0"], C[::-1], t[::-1]))
    return a, {"R": R, "Cb": Cb, "G": G}


def project(run, derived, K, r_m, beta=None, g=0.0, t_end=2 * T_HALF, dt=20.0):
    """Cbar(t), C_b(t), R(t) for (K, r_m, beta) with the run's G(t) (beyond the
    run its last-10-min mean), scaled with the flow as G ~ (beta R)^-g (a
    weaker flow replenishes the beads less). Arrays on a dt grid, 0..t_end."""
    beta = run["beta"] if beta is None else beta
    t_run, G_run, R_run = run["t"], derived["G"], derived["R"]
    late = t_run >= t_run[-1] - 600.0
    G_late, R_late = float(np.mean(G_run[late])), float(np.mean(R_run[late]))
    n, V = run["beads"], run["V"]
    T = np.arange(0.0, t_end + 0.5 * dt, dt)
    inrun = T <= t_run[-1]
    # the first rows' G is the build-up of the depletion layer: 0 at t = 0
    G_t = np.where(inrun, np.interp(T, t_run, np.maximum(G_run, 0.0)), G_late)
    S_t = run["beta"] * np.where(inrun, np.interp(T, t_run, R_run), R_late)  # the run's beta R

    def cb(Cm, G):
        b = K + G * n * r_m - Cm
        return 0.5 * (-b + math.sqrt(b * b + 4 * Cm * K))

    def rate(Cm, i, R_prev):
        G = G_t[i] * (beta * R_prev / S_t[i]) ** -g if g else G_t[i]
        c = cb(Cm, G)
        return n * r_m * c / (K + c), c

    Cm = np.empty_like(T)
    Cb = np.empty_like(T)
    R = np.empty_like(T)
    Cm[0] = run["C0"]
    R[0], Cb[0] = rate(Cm[0], 0, S_t[0] / beta)
    # V in m^3, C in mM = mol/m^3: dC/dt = -R / V ; Heun's method
    for i in range(len(T) - 1):
        f1 = -R[i] / V
        r2, _ = rate(Cm[i] + dt * f1, i + 1, R[i])
        Cm[i + 1] = Cm[i] + 0.5 * dt * (f1 - r2 / V)
        R[i + 1], Cb[i + 1] = rate(Cm[i + 1], i + 1, R[i])
    return T, Cm, Cb, R


def exponents(runs):
    """p_peak, p_end, q: u_peak ~ (beta R_peak)^p_peak, u_end ~ (beta R_end)^p_end,
    t_peak ~ (beta R_peak)^-q, G ~ (beta R)^-g. p_end: the last run's own plateau slope
    d ln u / d ln R (the plateau is quasi-steady, so a slowly falling R traces
    the same law). p_peak and q: the secant between the last run and the last
    earlier one whose beta R differs by > 10 %. Without such a run p_peak =
    p_end and q = g = 0 (and 1, 1, 0 -- Stokes flow with a frozen concentration
    field -- when the run has no plateau either)."""
    run = runs[-1]
    a, _ = analyse(run)
    p_end = a.get("p_plateau", 1.0)
    ex = {"p_peak": p_end, "p_end": p_end, "q": 0.0, "g": 0.0, "from": [run["path"]]}
    for prev in reversed(runs[:-1]):
        ap, _ = analyse(prev)
        lb = math.log(run["beta"] * a["R_peak"] / (prev["beta"] * ap["R_peak"]))
        if abs(lb) > 0.1:
            le = math.log(run["beta"] * a["R_end"] / (prev["beta"] * ap["R_end"]))
            ex.update({"p_peak": math.log(a["u_peak"] / ap["u_peak"]) / lb,
                       "g": -math.log(a["G_end"] / ap["G_end"]) / le,
                       "p_end_secant": math.log(a["u_plateau"] / ap["u_plateau"]) / le,
                       "q": -math.log(a["t_peak"] / ap["t_peak"]) / lb, "from": [prev["path"], run["path"]]})
            break
    return ex


def predictions(run, derived, a, K, r_m, beta, ex):
    """Projected observables for (K, r_m, beta): t_half, u_peak, t_peak, u(4 h).
    The flow depends on beta and the consumption only through the buoyancy
    source beta R (R nearly constant over a run), with the measured exponents."""
    T, Cm, Cb, R = project(run, derived, K, r_m, beta, ex["g"])
    C0 = run["C0"]
    t_half = float(np.interp(0.5 * C0, Cm[::-1], T[::-1])) if Cm[-1] <= 0.5 * C0 else float("inf")
    R_pk = float(np.interp(a["t_peak"], T, R))
    s_pk = beta * R_pk / (run["beta"] * a["R_peak"])
    u_pk = a["u_peak"] * s_pk ** ex["p_peak"]
    t_pk = a["t_peak"] * s_pk ** -ex["q"]
    # after the overshoot u follows the buoyancy source: the plateau's law
    R_4h = float(np.interp(T_HALF, T, R))
    u_4h = a["u_plateau"] * (beta * R_4h / (run["beta"] * a["R_end"])) ** ex["p_end"]
    return {"t_half": t_half, "u_peak": u_pk, "t_peak": t_pk, "u_4h": u_4h,
            "C_4h": float(np.interp(T_HALF, T, Cm))}


def bisect(f, lo, hi, it=40):
    """Root of a monotone f in [lo, hi] (geometric bisection, lo, hi > 0)."""
    flo = f(lo)
    if flo * f(hi) > 0:
        return None
    for _ in range(it):
        mid = math.sqrt(lo * hi)
        fm = f(mid)
        if fm * flo > 0:
            lo, flo = mid, fm
        else:
            hi = mid
    return math.sqrt(lo * hi)


def propose(runs):
    """Next (K_M, r_m, beta) from the last run and the exponents of the last two."""
    run = runs[-1]
    a, d = analyse(run)
    ex = exponents(runs)

    def r_for(K):  # r_m giving t_half = 4 h at this K
        return bisect(lambda r: predictions(run, d, a, K, r, run["beta"], ex)["t_half"] - T_HALF,
                      1e-13, 1e-8)

    def beta_for(K, r):  # beta giving u_peak = 5 um/s
        pr = predictions(run, d, a, K, r, run["beta"], ex)
        return run["beta"] * (U_PEAK / pr["u_peak"]) ** (1.0 / ex["p_peak"])

    def ratio_err(K):
        r = r_for(K)
        pr = predictions(run, d, a, K, r, beta_for(K, r), ex)
        return pr["u_4h"] / pr["u_peak"] - U_4H / U_PEAK

    C0 = run["C0"]
    K = bisect(ratio_err, 0.01 * C0, 100 * C0)
    note = ""
    if K is None:
        lo, hi = ratio_err(0.01 * C0), ratio_err(100 * C0)
        if lo > 0 and hi > 0:
            # u(4h)/u_peak is above 0.7 for every K_M: the closest is first-order
            # kinetics (K_M >> C); K_LINEAR C0 is within ~1 % of that limit
            K = K_LINEAR * C0
            note = (f"u(4h)/u_peak - 0.7 is {lo:+.3f} at K_M = 0.01 C0 and {hi:+.3f} at 100 C0: "
                    f"out of reach; the closest is first-order kinetics, K_M = {K_LINEAR:g} C0 taken")
        else:
            K = run["K_M"]
            note = (f"u(4h)/u_peak - 0.7 is {lo:+.3f} at K_M = 0.01 C0 and {hi:+.3f} at 100 C0: "
                    f"out of reach below, K_M kept")
    r_m = r_for(K)
    beta = beta_for(K, r_m)
    pr = predictions(run, d, a, K, r_m, beta, ex)
    return {"K_M": K, "r_m": r_m, "beta": beta, "exponents": ex, "predicted": pr, "note": note}


def project_run(run):
    """This run's own projected observables (its K_M, r_m, beta)."""
    a, d = analyse(run)
    return a, predictions(run, d, a, run["K_M"], run["r_m"], run["beta"], exponents([run]))


def close(a, pr):
    """Relative errors of the projected observables against the targets."""
    return {"u_peak": a["u_peak"] / U_PEAK - 1, "t_half": pr["t_half"] / T_HALF - 1,
            "u_4h": pr["u_4h"] / U_4H - 1}


# --------------------------------------------------------------------------
# commands


def fmt_params(K, r_m, beta):
    return [f"enzyme CAT.K_M={K:.4g} mM", f"enzyme CAT.r_m={r_m:.4g} mol/s",
            f"species H2O2.beta={beta:.4g} 1/mM"]


def cmd_analyse(args):
    run = load(args.run)
    a, pr = project_run(run)
    print(json.dumps({"parameters": {k: run[k] for k in ("beta", "r_m", "K_M", "C0", "beads", "V")},
                      "observables": a, "projected": pr, "rel_error": close(a, pr)}, indent=1))


def cmd_propose(args):
    runs = [load(p) for p in args.runs]
    pr = propose(runs)
    last = runs[-1]
    pr["change"] = {k: pr[k] / last[k] - 1 for k in ("K_M", "r_m", "beta")}
    pr["converged"] = all(abs(v) < TOL for v in pr["change"].values())
    print(json.dumps(pr, indent=1))
    print("next run: chemopost run driver/scenarios/calibrate.ini " +
          " ".join(f"--set '{x}'" for x in fmt_params(pr["K_M"], pr["r_m"], pr["beta"])))


def cmd_check(args):
    run = load(args.run)
    a, _ = analyse(run)
    t, u, C = run["t"], run["u"], run["C"]
    out = {"u_peak": a["u_peak"], "t_peak": a["t_peak"], "t_end": float(t[-1]),
           "u_end": float(u[-1]), "C_end": float(C[-1]),
           "t_half_measured": a.get("t_half_measured")}
    print(json.dumps(out, indent=1))


def cmd_report(args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    run = load(args.run)
    a, d = analyse(run)
    args.ref_runs = [load(p) for p in args.ref]
    ex = exponents(args.ref_runs + [run])
    T, Cm, Cb, R = project(run, d, run["K_M"], run["r_m"], run["beta"], ex["g"])
    pr = predictions(run, d, a, run["K_M"], run["r_m"], run["beta"], ex)
    u_proj = a["u_plateau"] * (R / a["R_end"]) ** ex["p_end"]
    lg = load(args.long) if args.long else None
    st = load(args.state) if args.state else None
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.3))
    h = 1 / 3600.0
    # (a) the transient, in minutes
    m = 1 / 60.0
    ax[0].plot(run["t"] * m, run["u"] * 1e6, "C0", lw=1.5, label="run")
    for r0, c0 in [(x, f"C{i + 4}") for i, x in enumerate(args.ref_runs)]:
        ax[0].plot(r0["t"] * m, r0["u"] * 1e6, c0, lw=0.8,
                   label=f"earlier run: beta {r0['beta']:.3g} 1/mM, r_m {r0['r_m']:.3g} mol/s")
    ax[0].plot([T_PEAK * m], [U_PEAK * 1e6], "k*", ms=12, label="paper: peak 5 um/s at ~6 min")
    ax[0].axvline(a["t_peak"] * m, color="C0", ls=":", lw=1)
    ax[0].set_xlim(0, min(run["t"][-1] * m, 40))
    ax[0].set_xlabel("time (min)")
    ax[0].set_ylabel("mean |u| (um/s)")
    ax[0].set_ylim(bottom=0)
    ax[0].legend(fontsize=7)
    ax[0].set_title("the transient", fontsize=9)
    # (b) 4 h
    ax[1].plot(run["t"] * h, run["u"] * 1e6, "C0", lw=1.5, label=f"run ({run['t'][-1] / 60:.0f} min)")
    if lg:
        ax[1].plot(lg["t"] * h, lg["u"] * 1e6, "C1", lw=1, label=f"check run ({lg['t'][-1] / 3600:.1f} h)")
    sel = (T > run["t"][-1]) & (T <= 1.1 * T_HALF)
    ax[1].plot(T[sel] * h, u_proj[sel] * 1e6, "C0--", lw=1, label="projection: u ~ R^p_end")
    if st:
        ax[1].plot((T_HALF + st["t"]) * h, st["u"] * 1e6, "C3", lw=1,
                   label=f"state run: C0 = {st['C0']:g} mM, drawn from 4 h on")
    ax[1].plot([T_PEAK * h], [U_PEAK * 1e6], "k*", ms=12, label="paper: 5 um/s at 6 min")
    ax[1].plot([T_HALF * h], [U_4H * 1e6], "ks", ms=8, label="paper: 3.5 um/s at 4 h")
    ax[1].set_xlabel("time (h)")
    ax[1].set_ylabel("mean |u| (um/s)")
    ax[1].set_ylim(bottom=0)
    ax[1].legend(fontsize=7)
    ax[1].set_title("4 hours", fontsize=9)
    ax[2].plot(run["t"] * h, run["C"], "C0", lw=1.5, label="run: mean C")
    ax[2].plot(run["t"] * h, d["Cb"], "C2", lw=1, label="run: C at the beads (from the rate)")
    if lg:
        ax[2].plot(lg["t"] * h, lg["C"], "C1", lw=1, label="check run: mean C")
    ax[2].plot(T[sel] * h, Cm[sel], "C0--", lw=1, label="projection: Michaelis-Menten, C_b = C - G R")
    ax[2].plot(T[sel] * h, Cb[sel], "C2--", lw=1, label="projection: C at the beads")
    ax[2].plot([T_HALF * h], [0.5 * run["C0"]], "ks", ms=8, label="paper: C0/2 at 4 h")
    ax[2].set_xlabel("time (h)")
    ax[2].set_ylabel("concentration (mM)")
    ax[2].legend(fontsize=7)
    ax[2].set_title("fuel", fontsize=9)
    fig.suptitle(f"calibrate.ini: K_M = {run['K_M']:.4g} mM, S r_m = {run['r_m']:.3g} mol/s per bead, "
                 f"beta = {run['beta']:.3g} 1/mM", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.png, dpi=110)
    rows = [("mean-speed peak", "5 um/s", f"{a['u_peak'] * 1e6:.3f} um/s", f"{a['u_peak'] / U_PEAK - 1:+.1%}", "run"),
            ("time of the peak", "~6 min", f"{a['t_peak'] / 60:.2f} min", f"{a['t_peak'] / T_PEAK - 1:+.1%}", "run"),
            ("mean C halved", "~4 h", f"{pr['t_half'] / 3600:.3f} h", f"{pr['t_half'] / T_HALF - 1:+.1%}",
             "projection"),
            ("mean \\|u\\| after 4 h", "3.5 um/s", f"{pr['u_4h'] * 1e6:.3f} um/s", f"{pr['u_4h'] / U_4H - 1:+.1%}",
             "projection")]
    if lg:
        lt, lu, lC = lg["t"], lg["u"], lg["C"]
        u4 = float(np.interp(min(T_HALF, lt[-1]), lt, lu))
        C4 = float(np.interp(min(T_HALF, lt[-1]), lt, lC))
        at = f"at {min(T_HALF, lt[-1]) / 3600:.2f} h"
        rows.append(("mean C after 4 h", "25 mM", f"{C4:.3f} mM", f"{C4 / 25 - 1:+.1%}", f"check run {at}"))
        if lC[-1] <= 0.5 * lg["C0"]:
            th = float(np.interp(0.5 * lg["C0"], lC[::-1], lt[::-1]))
            rows.append(("mean C halved", "~4 h", f"{th / 3600:.3f} h", f"{th / T_HALF - 1:+.1%}", "check run"))
        rows.append(("mean \\|u\\| after 4 h", "3.5 um/s", f"{u4 * 1e6:.3f} um/s", f"{u4 / U_4H - 1:+.1%}",
                     f"check run {at}"))
    if st:
        # the state run consumes too: compare at its own mean C (last 10 min)
        sa, sd = analyse(st)
        late = st["t"] >= st["t"][-1] - 600.0
        Cs = float(np.mean(st["C"][late]))
        ts = float(np.interp(Cs, Cm[::-1], T[::-1]))  # when the projection has that mean C
        u_m, R_m = float(np.interp(ts, T, u_proj)), float(np.interp(ts, T, R))
        at = f"state run (C0 = {st['C0']:g} mM, last 10 of {st['t'][-1] / 60:.0f} min: mean C {Cs:.2f} mM)"
        rows.append(("mean \\|u\\| at that mean C", f"projection at {ts / 3600:.2f} h: {u_m * 1e6:.3f} um/s",
                     f"{sa['u_plateau'] * 1e6:.3f} um/s", f"{sa['u_plateau'] / u_m - 1:+.1%}", at))
        rows.append(("consumption at that mean C", f"projection: {R_m:.4g} mol/s", f"{sa['R_end']:.4g} mol/s",
                     f"{sa['R_end'] / R_m - 1:+.1%}", at))
    with open(args.table, "w") as fo:
        fo.write("| observable | paper | chemopost | difference | from |\n|---|---|---|---|---|\n")
        for r in rows:
            fo.write("| " + " | ".join(r) + " |\n")
    print(open(args.table).read())
    print(json.dumps({"observables": a, "exponents": ex, "projected": pr}, indent=1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("analyse"); s.add_argument("run"); s.set_defaults(f=cmd_analyse)
    s = sub.add_parser("propose"); s.add_argument("runs", nargs="+"); s.set_defaults(f=cmd_propose)
    s = sub.add_parser("check"); s.add_argument("run"); s.set_defaults(f=cmd_check)
    s = sub.add_parser("report")
    s.add_argument("run")
    s.add_argument("--long", help="a 4 h run of the calibrated scene")
    s.add_argument("--state", help="a run of the calibrated scene started at C0 = the projected C(4 h)")
    s.add_argument("--ref", nargs="*", default=[], help="earlier runs for the exponents")
    s.add_argument("--png", required=True)
    s.add_argument("--table", required=True)
    s.set_defaults(f=cmd_report)
    a = ap.parse_args()
    sys.exit(a.f(a) or 0)


if __name__ == "__main__":
    main()
