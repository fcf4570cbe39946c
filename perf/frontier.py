#!/usr/bin/python3
"""perf/frontier — speed against accuracy for the fig1 scene (issue 8).

Runs the scenario (default: driver/scenarios/default.ini, one CAT post at the
centre, the passive post near a corner) for one physical time with each
combination of the fast paths, through the built chemopost and --set:

  precision      double (build/double/chemopost) | float (build/float/chemopost)
  stokes_scale   s: nu/s and forces/s, dt*s            [numerics] stokes_scale
  chemistry      k: enzymes + FTCS every k steps      [numerics] chemistry_every
  ib             k: IB forces + bead update every k   [numerics] ib_every
  kernel         populations | moments (the tau = 1 moment kernel, if the
                 build knows [numerics] lbm_kernel; skipped with a note if not)

Every combination is first given to `chemopost info`: one refused at setup
(a stability limit, Re, an unknown option) is listed with its message and not
run. The others run one at a time (OMP_NUM_THREADS=1 unless --threads), the
wall time is measured around the process, and each is compared with the exact
path (double, s = 1, k = 1, populations):

  freq   |f - f_exact| / f_exact of the passive post's dominant tip-height
         frequency (/analysis/<post> f_mHz of the run file: Hann-windowed
         spectrum after [analysis] transient, parabolic peak interpolation)
  tip    RMS over the window [transient, end] of the passive tip's distance
         to the exact path's tip (3-D), divided by the post length L
  speed  RMS of u_mean(t) - u_mean_exact(t) over the run, divided by the RMS
         of u_mean_exact (the mean-speed curve)

Time series are compared at the exact path's output times (linear
interpolation: a scaled run's output times are whole steps of its longer dt).

Output: perf/frontier.png (speed-up against the tip error and against the
frequency error, Pareto front marked), a section of perf/RESULTS.md between
'<!-- frontier:TAG:begin -->' and '<!-- frontier:TAG:end -->' (TAG = --tag or
the duration; machine, command, date, table), and WORK/frontier.json with every number. Run files go to WORK
(default build/frontier); an existing result for the same command line of a
combination is reused (--rerun forces it), so a long exact run is paid once.

  perf/frontier --quick                       # s in {1,4,8}, k in {1,4}, 10 min
  perf/frontier --duration 1h                 # the full grid
  perf/frontier --duration 4h --only 'double s=1 k=1 ib=1' --only 'float s=8 k=1 ib=1'
"""
import argparse
import datetime
import json
import math
import os
import platform
import re
import shlex
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(HERE)


def parse_time(s):
    """'10min', '1h', '600s', '600' -> seconds"""
    m = re.fullmatch(r"\s*([0-9.eE+-]+)\s*(s|min|h)?\s*", s)
    if not m:
        raise argparse.ArgumentTypeError(f"'{s}': expected e.g. 600s, 10min, 1h")
    v = float(m.group(1))
    return v * {"s": 1, "min": 60, "h": 3600, None: 1}[m.group(2)]


def ints(s):
    return [int(x) for x in s.split(",") if x]


def nums(s):
    return [float(x) for x in s.split(",") if x]


class Combo:
    def __init__(self, prec, s, kc, ki, kernel):
        self.prec, self.s, self.kc, self.ki, self.kernel = prec, s, kc, ki, kernel

    @property
    def label(self):
        k = "" if self.kernel == "populations" else " moments"
        return f"{self.prec} s={self.s:g} k={self.kc} ib={self.ki}{k}"

    @property
    def slug(self):
        return self.label.replace(" ", "_").replace("=", "")

    def sets(self):
        out = []
        if self.s != 1:
            out.append(f"numerics.stokes_scale={self.s:g}")
        if self.kc != 1:
            out.append(f"numerics.chemistry_every={self.kc}")
        if self.ki != 1:
            out.append(f"numerics.ib_every={self.ki}")
        if self.kernel != "populations":
            out.append(f"numerics.lbm_kernel={self.kernel}")
        return out

    def exact(self):
        return (self.prec, self.s, self.kc, self.ki, self.kernel) == ("double", 1, 1, 1, "populations")


def machine():
    cpu = "?"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{platform.node()}, {cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def loadavg():
    try:
        return os.getloadavg()[0]
    except OSError:
        return float("nan")


def run_info(exe, scenario, sets):
    cmd = [exe, "info", scenario] + sum((["--set", x] for x in sets), [])
    p = subprocess.run(cmd, capture_output=True, text=True)
    msg = (p.stderr.strip().splitlines() or [""])[-1]
    if p.returncode != 0:
        fail = [ln.strip() for ln in p.stdout.splitlines() if " FAIL " in ln]
        if fail:
            msg = fail[0]
    return p.returncode, " ".join(msg.replace("chemopost: ", "").split())


def read_run(path, post):
    import h5py
    import numpy as np
    with h5py.File(path, "r") as f:
        ts = f["timeseries"]
        n = min(len(ts[k]) for k in ts)  # a torn last row: shortest column
        d = {"t": ts["time"][:n], "u": ts["u_mean"][:n]}
        for a in "xyz":
            d[a] = ts[f"post.{post}.tip_{a}"][:n]
        an = f[f"analysis/{post}"].attrs if f"analysis/{post}" in f else {}
        d["f_mHz"] = float(an.get("f_mHz", np.nan))
        d["res_mHz"] = float(an.get("resolution_mHz", np.nan))
        d["label"] = str(an.get("label", "?"))
        if isinstance(an.get("label", None), bytes):
            d["label"] = an["label"].decode()
    return d


def errors(run, ref, transient, L):
    import numpy as np
    t = ref["t"]
    ok = t <= run["t"][-1] + 1e-9
    t = t[ok]
    out = {}
    out["freq"] = abs(run["f_mHz"] - ref["f_mHz"]) / ref["f_mHz"] if ref["f_mHz"] > 0 else float("nan")
    w = t >= transient
    dist2 = sum((np.interp(t, run["t"], run[a]) - ref[a][ok]) ** 2 for a in "xyz")
    out["tip"] = float(np.sqrt(np.mean(dist2[w])) / L) if w.any() else float("nan")
    du = np.interp(t, run["t"], run["u"]) - ref["u"][ok]
    out["speed"] = float(np.sqrt(np.mean(du ** 2)) / np.sqrt(np.mean(ref["u"][ok] ** 2)))
    return out


def pareto(points):
    """indices of points (err, speedup) not dominated: no other has <= err and >= speedup"""
    idx = []
    for i, (e, s) in enumerate(points):
        if not (math.isfinite(e) and math.isfinite(s)):
            continue
        dom = any((e2 <= e and s2 >= s and (e2 < e or s2 > s))
                  for j, (e2, s2) in enumerate(points) if j != i and math.isfinite(e2))
        if not dom:
            idx.append(i)
    return sorted(idx, key=lambda i: points[i][0])


def plot(results, png, title, notes):
    import textwrap
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    ran = [r for r in results if r["status"] == "ok" and not r["exact"]]
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.8))
    marker = {"double": "o", "float": "s"}
    smax = max([r["s"] for r in ran] + [2])
    for ax, key, name in ((axes[0], "tip", "tip-trajectory error (RMS distance / L)"),
                          (axes[1], "freq", "frequency error |f - f_exact| / f_exact")):
        pts = [(max(r["err"][key], 1e-7), r["speedup"]) for r in ran]
        front = pareto(pts)
        for i, (r, (e, s)) in enumerate(zip(ran, pts)):
            sc = ax.scatter([e], [s], marker=marker.get(r["prec"], "^"), c=[math.log2(r["s"])],
                            cmap="viridis", vmin=0, vmax=math.log2(smax),
                            edgecolors="crimson" if i in front else "k",
                            linewidths=1.8 if i in front else 0.6, s=60, zorder=3)
            ax.annotate(r["label"].replace("double ", "d ").replace("float ", "f ").replace(" ib=1", ""),
                        (e, s), fontsize=7, xytext=(4, -3), textcoords="offset points")
        if front:
            ax.step([pts[i][0] for i in front], [pts[i][1] for i in front], where="post",
                    color="crimson", lw=1.3, zorder=2)
        if key == "freq":
            ax.axvline(0.02, color="gray", ls="--", lw=1)
            lo = min([e for e, _ in pts] + [0.02])
            ax.set_xlim(lo / 2, max([e for e, _ in pts] + [0.02]) * 2)
        ax.axhline(1, color="gray", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(name)
        ax.set_ylabel("speed-up: exact path's wall time / this path's")
        ax.grid(True, which="both", alpha=0.3)
        handles = [Line2D([], [], marker="o", ls="", mfc="w", mec="k", label="double"),
                   Line2D([], [], marker="s", ls="", mfc="w", mec="k", label="float"),
                   Line2D([], [], color="crimson", lw=1.3, label="Pareto front (red edge)")]
        if key == "freq":
            handles.append(Line2D([], [], color="gray", ls="--", label="2 % target"))
        ax.legend(handles=handles, fontsize=8, loc="lower right")
    fig.subplots_adjust(left=0.06, right=0.88, top=0.88, bottom=0.2, wspace=0.22)
    cb = fig.colorbar(sc, cax=fig.add_axes([0.9, 0.2, 0.015, 0.68]))
    cb.set_label("log2 stokes_scale s")
    fig.suptitle("\n".join(textwrap.wrap(title, 150)), fontsize=9)
    if notes:
        fig.text(0.01, 0.01, "\n".join(textwrap.wrap(notes, 190)), fontsize=7, va="bottom")
    fig.savefig(png, dpi=130)
    plt.close(fig)


def fmt(v, p=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:.{p}g}"


def table(results):
    lines = ["| path | status | wall s | speed-up | f mHz | freq err | tip err (RMS/L) | u_mean err | note |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        e = r.get("err", {})
        lines.append("| {} | {} | {} | {} | {} | {} | {} | {} | {} |".format(
            r["label"] + (" (exact)" if r["exact"] else ""), r["status"], fmt(r.get("wall"), 4),
            fmt(r.get("speedup")), fmt(r.get("f_mHz"), 4), fmt(e.get("freq")), fmt(e.get("tip")),
            fmt(e.get("speed")), r.get("note", "").replace("|", "/")[:220]))
    return "\n".join(lines)


def write_results(md, section, tag):
    text = open(md).read() if os.path.exists(md) else "# perf/RESULTS.md\n"
    b, e = f"<!-- frontier:{tag}:begin -->", f"<!-- frontier:{tag}:end -->"
    block = f"{b}\n{section.rstrip()}\n{e}"
    if b in text and e in text:
        text = text[:text.index(b)] + block + text[text.index(e) + len(e):]
    else:
        text = text.rstrip() + "\n\n" + block + "\n"
    with open(md, "w") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--exe", default=os.path.join(SRC, "build/double/chemopost"))
    ap.add_argument("--exe-float", default=os.path.join(SRC, "build/float/chemopost"))
    ap.add_argument("--scenario", default=os.path.join(SRC, "driver/scenarios/default.ini"))
    ap.add_argument("--post", default="passive", help="the post whose tip is compared")
    ap.add_argument("--duration", type=parse_time, default=3600.0, help="physical time (default 1h)")
    ap.add_argument("--transient", type=parse_time, default=None,
                    help="skipped before spectra and the tip error (default: the scenario's, "
                         "or duration/6 if that does not fit)")
    ap.add_argument("--s", type=nums, default=[1, 2, 4, 8, 16], help="stokes_scale values")
    ap.add_argument("--k", type=ints, default=[1, 4, 16], help="chemistry_every values")
    ap.add_argument("--ib", type=ints, default=[1, 4], help="ib_every values")
    ap.add_argument("--precisions", default="double,float")
    ap.add_argument("--kernels", default="populations,moments")
    ap.add_argument("--quick", action="store_true",
                    help="10 min, s in {1,4,8}, k in {1,4}, ib 1 (unless given)")
    ap.add_argument("--only", action="append", default=[],
                    help="run only this label (repeatable), e.g. 'float s=8 k=1 ib=1'; the exact "
                         "path is always included")
    ap.add_argument("--set", action="append", default=[], help="extra --set for every run")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--work", default=os.path.join(SRC, "build/frontier"))
    ap.add_argument("--png", default=os.path.join(HERE, "frontier.png"))
    ap.add_argument("--results", default=os.path.join(HERE, "RESULTS.md"),
                    help="RESULTS.md to update ('' = do not write)")
    ap.add_argument("--tag", default="", help="RESULTS.md section tag (default: the duration); "
                    "a later run with the same tag replaces the section")
    ap.add_argument("--skip-exact", action="store_true", help="do not run the exact path (wall "
                    "times only, no errors: e.g. the fastest paths over 4 h)")
    ap.add_argument("--rerun", action="store_true", help="do not reuse earlier results")
    ap.add_argument("--plan", action="store_true", help="print the combinations and the setup "
                    "verdicts, run nothing")
    a = ap.parse_args()
    argv = sys.argv[1:]
    if a.quick:
        if "--duration" not in argv:
            a.duration = 600.0
        if "--s" not in argv:
            a.s = [1, 4, 8]
        if "--k" not in argv:
            a.k = [1, 4]
        if "--ib" not in argv:
            a.ib = [1]
    os.makedirs(a.work, exist_ok=True)

    # transient: the scenario's must fit in the duration
    transient = a.transient
    if transient is None:
        rc, _ = run_info(a.exe, a.scenario, [f"run.duration={a.duration:g}s"] + a.set)
        transient = None if rc == 0 else a.duration / 6
    common = [f"run.duration={a.duration:g}s"] + a.set
    if transient is not None:
        common.append(f"analysis.transient={transient:g}s")

    combos = []
    for prec in a.precisions.split(","):
        for kernel in a.kernels.split(","):
            for s in a.s:
                for kc in a.k:
                    for ki in a.ib:
                        combos.append(Combo(prec, s, kc, ki, kernel))
    exact = Combo("double", 1, 1, 1, "populations")
    combos = [c for c in combos if not c.exact()]
    if a.only:
        want = {" ".join(x.split()) for x in a.only}
        combos = [c for c in combos if c.label in want]
    combos.insert(0, exact)

    # the moment kernel: probe once; an unknown option is one note, not a row per combination
    results = []
    if any(c.kernel != "populations" for c in combos):
        rc, msg = run_info(a.exe, a.scenario, common + ["numerics.lbm_kernel=moments"])
        if rc != 0 and "lbm_kernel" in msg:
            combos = [c for c in combos if c.kernel == "populations"]
            results.append({"label": "moments kernel (all combinations)", "prec": "-", "s": 1,
                            "kc": 1, "ki": 1, "kernel": "moments", "exact": False, "sets": [],
                            "status": "skipped", "note": "this build has no [numerics] lbm_kernel: " + msg})
    known = {}
    dbfile = os.path.join(a.work, "runs.json")
    if os.path.exists(dbfile) and not a.rerun:
        known = json.load(open(dbfile))
    for c in combos:
        exe = a.exe if c.prec == "double" else a.exe_float
        r = {"label": c.label, "prec": c.prec, "s": c.s, "kc": c.kc, "ki": c.ki,
             "kernel": c.kernel, "exact": c.exact(), "sets": c.sets()}
        if not os.access(exe, os.X_OK):
            r.update(status="skipped", note=f"no {c.prec} build at {exe}")
            results.append(r)
            continue
        if c.exact() and a.skip_exact:
            r.update(status="not run", note="--skip-exact: no errors computed in this table")
            results.append(r)
            continue
        rc, msg = run_info(exe, a.scenario, common + c.sets())
        if rc != 0:
            if c.kernel != "populations" and ("lbm_kernel" in msg):
                r.update(status="skipped", note="this build has no [numerics] lbm_kernel: " + msg)
            else:
                r.update(status="refused", note="setup: " + msg)
            results.append(r)
            continue
        r["status"] = "planned"
        results.append(r)
    print(f"frontier: {a.duration:g} s physical, transient {transient if transient is not None else 'scenario'}; "
          f"{sum(r['status'] == 'planned' for r in results)} runs planned")
    for r in results:
        print(f"  {r['label']:32s} {r['status']:8s} {r.get('note', '')[:150]}")
    if a.plan:
        return 0

    for r in results:
        if r["status"] != "planned":
            continue
        exe = a.exe if r["prec"] == "double" else a.exe_float
        out = os.path.join(a.work, f"{r['label'].replace(' ', '_').replace('=', '')}_{a.duration:g}s")
        cmd = [exe, "run", a.scenario] + sum((["--set", x] for x in common + r["sets"]), []) + \
              ["--output", out, "--no-plot", "--quiet", "--threads", str(a.threads)]
        key = " ".join(cmd)
        r["command"] = " ".join(shlex.quote(x) for x in cmd)
        if key in known and os.path.exists(out + ".h5") and known[key].get("rc") in (0, 3):
            k = known[key]
            r.update(wall=k["wall"], rc=k["rc"], note=k.get("note", ""), load=k.get("load"), reused=True,
                     date=k.get("date", ""))
            print(f"  reuse {r['label']}: {r['wall']:.1f} s")
        else:
            env = dict(os.environ, OMP_NUM_THREADS=str(a.threads))
            l0 = loadavg()
            t0 = time.monotonic()
            p = subprocess.run(cmd, capture_output=True, text=True, env=env)
            wall = time.monotonic() - t0
            note = ""
            if p.returncode == 3:
                lines = p.stderr.strip().splitlines() or [""]
                bad = [x for x in lines if "became unstable" in x] or lines[-1:]
                note = "run time: " + bad[0].replace("chemopost: ", "")
            elif p.returncode != 0:
                note = f"exit {p.returncode}: " + p.stderr.strip()[-300:]
            r.update(wall=wall, rc=p.returncode, note=note, load=[l0, loadavg()])
            r["date"] = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
            known[key] = {"wall": wall, "rc": p.returncode, "note": note, "load": r["load"],
                          "date": r["date"]}
            with open(dbfile, "w") as f:
                json.dump(known, f, indent=1)
            print(f"  ran {r['label']}: {wall:.1f} s wall, exit {p.returncode} {note[:120]}", flush=True)
        r["status"] = "ok" if r["rc"] == 0 else ("detected" if r["rc"] == 3 else "failed")
        r["h5"] = out + ".h5"

    ref = next(r for r in results if r["exact"])
    if ref["status"] != "ok" and not a.skip_exact:
        print("frontier: the exact path did not complete: " + ref.get("note", ref["status"]))
        return 1
    tr = transient if transient is not None else 0.0
    rd_ref = None
    if ref["status"] == "ok":
        import h5py
        with h5py.File(ref["h5"], "r") as f:
            tr = float(f["parameters"].attrs.get("transient", tr))
        rd_ref = read_run(ref["h5"], a.post)
        L = rd_ref["z"][0]  # the tip starts at the post length (vertical post, anchor on the floor)
    for r in results:
        if r["status"] != "ok":
            continue
        d = read_run(r["h5"], a.post)
        r["f_mHz"] = d["f_mHz"]
        r["class"] = d["label"]
        if rd_ref is not None:
            r["err"] = errors(d, rd_ref, tr, L)
            r["speedup"] = ref["wall"] / r["wall"]
        r["note"] = (r.get("note", "") + f" class '{d['label']}'").strip()
    if rd_ref is not None:
        ref["note"] = (ref.get("note", "") + f", spectral resolution {rd_ref['res_mHz']:.3g} mHz").strip()
    else:
        a.png = ""
        import h5py
        for r in results:
            if r["status"] == "ok":
                with h5py.File(r["h5"], "r") as f:
                    tr = float(f["parameters"].attrs.get("transient", tr))
                break

    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    cmdline = "perf/frontier " + " ".join(shlex.quote(x) for x in argv)
    title = (f"perf/frontier: fig1 scene (driver/scenarios/default.ini), {a.duration / 60:g} min "
             f"physical, {a.threads} thread(s) per run on a shared 2-core machine, {when}; exact "
             f"path (double, s = 1, k = 1) {ref.get('wall', float('nan')):.0f} s wall")
    notes = "Not on the chart: " + "; ".join(
        f"{r['label']}: {r['status']}" + (f" ({r['note'][:90]})" if r.get("note") else "")
        for r in results if r["status"] not in ("ok",)) if any(
        r["status"] != "ok" for r in results) else ""
    json.dump({"command": cmdline, "date": when, "machine": machine(), "duration": a.duration,
               "transient": tr, "results": results}, open(os.path.join(a.work, "frontier.json"), "w"),
              indent=1)
    if a.png:
        plot(results, a.png, title, notes)
        print(f"frontier: wrote {a.png}")
    print(table(results))
    if a.results:
        sec = [f"## Speed against accuracy, {a.duration / 3600:g} h (issue 8) — {when}", "",
               f"Command: `{cmdline}` (chart: `{os.path.relpath(a.png, SRC) if a.png else '-'}`). "
               f"Runs finished between {min(x['date'] for x in results if x.get('date'))} and "
               f"{max(x['date'] for x in results if x.get('date'))}. "
               f"Machine: {machine()}; {a.threads} OpenMP thread(s) per run, one run at a time; "
               f"load average during the runs {min(min(x['load']) for x in results if x.get('load')):.1f}"
               f"–{max(max(x['load']) for x in results if x.get('load')):.1f} (1-min averages at the "
               "start and end of each run; shared machine: "
               "wall times are single measurements under load). Errors against the exact path "
               "(double, s = 1, k = 1, ib = 1): freq = relative error of the passive post's "
               "dominant tip-height frequency (/analysis f_mHz), tip = RMS 3-D tip distance over "
               f"[{tr:g} s, end] / L, u_mean = RMS error of the mean-speed curve / its RMS.", "",
               table(results), ""]
        write_results(a.results, "\n".join(sec), a.tag or f"{a.duration:g}s")
        print(f"frontier: updated {a.results}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
