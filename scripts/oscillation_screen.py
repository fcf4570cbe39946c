#!/usr/bin/python3
"""oscillation_screen.py -- the cheap screen of issue 18 (item 4): where does the
resistive-force theory (chemopost rft) of one passive post oscillate in a frozen flow,
over bending stiffness kappa_b x site?

    /usr/bin/python3 scripts/oscillation_screen.py --flow FLOW.h5 [--out DIR] [--jobs N]
            [--dry-run] [--kappa-min 0.05] [--kappa-max 20] [--per-decade 12]
            [--sites all|"n1,n2 n1,n2 ..."] [--duration 4h] [--transient 20min]
            [--scenario driver/scenarios/fig1.ini] [--post passive] [--snapshot last]
            [--set SECTION.KEY=VALUE]... [--rft-arg ARG]... [--exe chemopost]
            [--allow-changed] [--retry-failed] [--no-keep-h5]
            [--figure PNG] [--csv-copy CSV] [--sim SIM.csv]
    /usr/bin/python3 scripts/oscillation_screen.py --plot-only THEORY.csv [--sim SIM.csv]
            --figure PNG

Each case is one `chemopost rft SCENARIO --flow FLOW --snapshot S --post POST
--set run.duration=D --set analysis.transient=T --set 'post POST.kappa_b=K pN mm^2'
--set 'post POST.x=X mm' --set 'post POST.y=Y mm' --points P --no-plot`; its class and metrics are
read from the rft output's /analysis/POST attributes (driver/CLASSIFY.md) and /rft.

Sites: the 24 first-quadrant sites of Fig. 2A (driver/scenarios/sweeps/fig2a.ini):
(x0 + n1 d, y0 + n2 d), (x0, y0) the chamber's centre (the CAT post), d = Lx/9
(= 40/9 dx on the paper's box), n1, n2 in 0..4, (n1, n2) != (0, 0). kappa_b: log-spaced,
both ends included, at least --per-decade points per decade.

Resumable like chemopost sweep: DIR/cases/NAME.json is written (tmp + fsync + rename)
after the case's run file DIR/cases/NAME.h5 has been read; a rerun skips every case
whose JSON exists with the same hash (scenario text, overrides, flow file contents, rft
options); a kill loses at most the cases in flight (their DIR/cases/NAME.part.h5 is
redone). DIR/screen.csv (and with --csv-copy a copy) is rewritten (tmp + rename) from
all JSONs after every finished case, rows in (kappa_b, site) order, so two runs that end
with the same cases write the same bytes. A case whose rft fails (exit != 0, or no
/analysis) is kept as class "none" (rule = the failure) unless --retry-failed.
A changed configuration (another flow, scenario text, --set ...) is refused unless
--allow-changed (then cases whose hash changed run again).

Order of the runs (so that a stopped screen has the most useful part): a case's cost
grows like kappa_b above ~1 pN mm^2 (4 h with 41 points at 20 pN mm^2: 3.9 M solver steps,
~60 s of CPU; at <= 1: ~0.2 M, ~3 s; --points 21, the default here, halves the first and
quarters the second). First the sites with n1 >= n2 (the scene is mirror-symmetric about
the diagonal x = y, so n1 < n2 repeat them as a check, last), kappa_b <= --cheap-below
before the stiffer values, and in each of these parts a coarse grid first (every 4th
value, then every 2nd, then the rest), soft first.

The figure (--figure, default DIR/oscillation_map.png): class (the markers of
driver/plot/style.py) over kappa_b (log) x site (sorted by distance from the CAT post,
labelled (n1,n2)), oscillatory cases coloured by their frequency; --sim CSV draws a
second panel with the coupled model's results on the same axes. That CSV needs the
columns kappa_b_pNmm2, n1, n2, class, f_mHz (this script's CSV has them too).

Exit status: 0 every case done (failed cases included), 1 bad input or changed
configuration, 2 usage, 3 some case failed, 4 I/O (output folder locked or not
writable), 130 / 143 stopped by SIGINT / SIGTERM (rerun the same command to continue).
"""
import argparse
import csv
import ctypes
import fcntl
import hashlib
import io
import json
import math
import os
import signal
import subprocess
import sys
import time

sys.dont_write_bytecode = True
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

FIRST_COLS = ["case", "kappa_b_pNmm2", "n1", "n2", "x_mm", "y_mm", "r_mm", "class", "rule",
              "f_mHz", "resolution_mHz", "peak_share", "n_cycles", "n_swings", "n_extrema",
              "decay_cycle", "sustain", "growth_tail", "amp_max", "amp_tail", "h_end",
              "wall_gap_end", "bend_end", "drift_end", "lateral_amp", "t_onset_s", "period_s"]
RFT_COLS = ["dt_s", "elastic_time_s", "u_max_m_per_s", "snapshot_time_s"]
TAIL_COLS = ["status", "wall_s", "reason"]


# ---- small helpers -----------------------------------------------------------------------

def parse_time(s):
    """'4h', '20 min', '600 s', '600' -> seconds (float) or None."""
    t = s.strip().replace(" ", "")
    for suf, f in (("min", 60.0), ("h", 3600.0), ("s", 1.0), ("", 1.0)):
        if t.endswith(suf) and (suf or t):
            try:
                return float(t[:len(t) - len(suf)] if suf else t) * f
            except ValueError:
                continue
    return None


def kappa_grid(kmin, kmax, per_decade):
    """Log-spaced, both ends included, >= per_decade points per decade."""
    if kmax <= kmin:
        return [kmin]
    n = int(math.ceil(per_decade * math.log10(kmax / kmin) - 1e-9)) + 1
    return [kmin * (kmax / kmin) ** (i / (n - 1)) for i in range(n)]


def site_list(spec, nmax):
    if spec == "all":
        return [(a, b) for a in range(nmax + 1) for b in range(nmax + 1) if (a, b) != (0, 0)]
    out = []
    for tok in spec.replace(";", " ").split():
        a, b = tok.split(",")
        out.append((int(a), int(b)))
    return out


def kfmt(k):
    return "%.4g" % k


def write_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def file_sha(path, h):
    with open(path, "rb") as fh:
        for blk in iter(lambda: fh.read(1 << 20), b""):
            h.update(blk)


def flow_digest(flow):
    """sha256 of the flow run file and of its field snapshots (PREFIX.fields/*.h5)."""
    h = hashlib.sha256()
    file_sha(flow, h)
    fdir = flow[:-3] + ".fields" if flow.endswith(".h5") else flow + ".fields"
    if os.path.isdir(fdir):
        for name in sorted(os.listdir(fdir)):
            if name.endswith(".h5"):
                h.update(name.encode())
                file_sha(os.path.join(fdir, name), h)
    return h.hexdigest()


def _pdeathsig():
    """Child: SIGTERM when the screen dies (also by SIGKILL), so no rft keeps running."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except Exception:
        pass


# ---- cases -------------------------------------------------------------------------------

class Case:
    def __init__(self, ik, kappa, n1, n2, x, y, r, name):
        self.ik, self.kappa, self.n1, self.n2 = ik, kappa, n1, n2
        self.x, self.y, self.r, self.name = x, y, r, name
        self.overrides = []
        self.hash = ""


def build_cases(a, size_mm):
    ks = kappa_grid(a.kappa_min, a.kappa_max, a.per_decade)
    x0, y0 = size_mm[0] / 2, size_mm[1] / 2
    dx_, dy_ = size_mm[0] / a.divisions, size_mm[1] / a.divisions
    cases = []
    for ik, k in enumerate(ks):
        for n1, n2 in site_list(a.sites, a.nmax):
            x, y = x0 + n1 * dx_, y0 + n2 * dy_
            r = math.hypot(x - x0, y - y0)
            # --seed-offset: the anchor moved off the site toward azimuth 135 deg (the
            # direction of the scenarios' tilt seed), off every mirror line of the scene
            x -= a.seed_offset * 1e-3 * math.sqrt(0.5)
            y += a.seed_offset * 1e-3 * math.sqrt(0.5)
            c = Case(ik, k, n1, n2, x, y, r, "kb=%s_n1=%d_n2=%d" % (kfmt(k), n1, n2))
            c.overrides = ["run.duration=%s" % a.duration,
                           "analysis.transient=%s" % a.transient] + list(a.set or []) + [
                "post %s.kappa_b=%s pN mm^2" % (a.post, repr(k)),
                "post %s.x=%.9g mm" % (a.post, x), "post %s.y=%.9g mm" % (a.post, y)]
            cases.append(c)
    return ks, cases


def run_order(cases, cheap_below):
    """The order of the runs. The cost of a case grows like kappa_b above ~1 pN mm^2 (the
    solver's penalty limit dt_max ~ 1/B, kernels/RFT.md), and the scene is mirror-symmetric
    about the diagonal x = y. So: the sites n1 >= n2 first, their mirrors n1 < n2 last
    (a check); within each, kappa_b <= cheap_below before the stiffer ones; within each
    of those a coarse grid first (every 4th value, then every 2nd, then the rest), soft
    first, sites by distance from the CAT post."""
    def level(c):
        return 0 if c.ik % 4 == 0 else (1 if c.ik % 2 == 0 else 2)
    return sorted(cases, key=lambda c: (c.n1 < c.n2, c.kappa > cheap_below * (1 + 1e-9),
                                        level(c), c.ik, c.r, c.n1, c.n2))


BORING = ("stable", "unstable")


def pick_next(queue, records, a):
    """--adaptive: take next the queued case whose nearest finished kappa_b neighbours at
    its site (below and above on the grid) differ in class, or are damped / highly damped /
    oscillatory / failed (a case with one finished neighbour: if that one is such; with
    none: always); then the run order of run_order(). Cases between two equal stable or
    unstable neighbours wait until nothing else is left."""
    done = {}
    for rec in records.values():
        lab = rec.get("analysis", {}).get("label", "none")
        done.setdefault((rec["n1"], rec["n2"]), []).append((rec["kappa_b_pNmm2"], lab))
    best, bkey = 0, None
    for i, c in enumerate(queue):
        nb = done.get((c.n1, c.n2), [])
        lo = max((x for x in nb if x[0] < c.kappa), default=None)
        hi = min((x for x in nb if x[0] > c.kappa), default=None)
        if lo is None and hi is None:
            hot = True
        elif lo is None or hi is None:
            hot = (lo or hi)[1] not in BORING
        else:
            hot = lo[1] != hi[1] or lo[1] not in BORING or hi[1] not in BORING
        key = (c.n1 < c.n2, not hot, i)
        if bkey is None or key < bkey:
            best, bkey = i, key
    return queue.pop(best)


def command(a, c, prefix):
    cmd = [a.exe, "rft", a.scenario, "--flow", a.flow, "--snapshot", a.snapshot,
           "--post", a.post]
    for o in c.overrides:
        cmd += ["--set", o]
    if a.points:
        cmd += ["--points", str(a.points)]
    cmd += list(a.rft_arg or [])
    cmd += ["--output", prefix, "--no-plot"]
    return cmd


def read_result(h5path, post):
    """(/analysis/POST attributes, /rft attributes) as plain dicts."""
    import h5py
    import numpy as np

    def plain(v):
        if isinstance(v, bytes):
            return v.decode("utf-8", "replace")
        if isinstance(v, np.ndarray):
            v = v.tolist()
            return v[0] if len(v) == 1 else v
        if isinstance(v, np.generic):
            return v.item()
        return v
    with h5py.File(h5path, "r") as f:
        g = f.get("analysis/" + post)
        an = {k: plain(g.attrs[k]) for k in sorted(g.attrs)} if g is not None else None
        r = f.get("rft")
        rf = {k: plain(r.attrs[k]) for k in sorted(r.attrs)} if r is not None else {}
    return an, rf


def finish_case(a, c, rc, wall, logtail):
    """After the rft exited: read its file, write cases/NAME.json atomically."""
    cdir = os.path.join(a.out, "cases")
    part = os.path.join(cdir, c.name + ".part.h5")
    final = os.path.join(cdir, c.name + ".h5")
    rec = dict(case=c.name, hash=c.hash, kappa_b_pNmm2=c.kappa, n1=c.n1, n2=c.n2,
               x_mm=c.x, y_mm=c.y, r_mm=c.r, exit=rc, wall_s=round(wall, 2),
               overrides=c.overrides)
    an, rf = None, {}
    if rc == 0 and os.path.exists(part):
        try:
            an, rf = read_result(part, a.post)
        except Exception as e:  # damaged file: a failure of this case
            logtail = "cannot read %s: %s" % (part, e)
    if rc == 0 and an is not None and "label" in an:
        rec["status"] = "done"
        rec["analysis"] = an
        rec["rft"] = {k: rf[k] for k in rf if not isinstance(rf[k], list)}
        if a.keep_h5:
            os.replace(part, final)
    else:
        rec["status"] = "failed"
        rec["analysis"] = {"label": "none", "rule": "exit %d" % rc if rc != 0 else "no analysis",
                           "reason": logtail.strip()[-300:]}
        rec["rft"] = rf
    for ext in (".part.h5", ".part.xmf"):
        p = os.path.join(cdir, c.name + ext)
        if os.path.exists(p):
            os.remove(p)
    write_atomic(os.path.join(cdir, c.name + ".json"), json.dumps(rec, indent=1, sort_keys=True) + "\n")
    return rec


def load_record(a, c):
    p = os.path.join(a.out, "cases", c.name + ".json")
    try:
        with open(p) as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


# ---- the table ---------------------------------------------------------------------------

def fmtv(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else repr(v)
    return str(v)


def write_csv(path, cases, records, extra_paths=()):
    """One row per finished case in (kappa_b, distance, n1, n2) order."""
    rows = []
    extra = set()
    for c in sorted(cases, key=lambda c: (c.ik, c.r, c.n1, c.n2)):
        rec = records.get(c.name)
        if rec is None:
            continue
        an = rec.get("analysis", {})
        row = dict(case=c.name, kappa_b_pNmm2=repr(c.kappa), n1=c.n1, n2=c.n2,
                   x_mm="%.6f" % c.x, y_mm="%.6f" % c.y, r_mm="%.6f" % c.r,
                   status=rec.get("status", ""), wall_s=fmtv(rec.get("wall_s")),
                   reason=an.get("reason", ""))
        row["class"] = an.get("label", "none")
        for k, v in an.items():
            if k in ("label", "reason"):
                continue
            row[k] = fmtv(v)
            if k not in FIRST_COLS:
                extra.add(k)
        for k in RFT_COLS:
            row[k] = fmtv(rec.get("rft", {}).get(k))
        rows.append(row)
    cols = FIRST_COLS + sorted(extra) + RFT_COLS + TAIL_COLS
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    for p in (path,) + tuple(extra_paths):
        write_atomic(p, buf.getvalue())
    return len(rows)


def read_map_csv(path):
    """Rows of a screen CSV or of the coupled model's CSV: dicts with kappa, n1, n2,
    cls (normalised class or None), label, f (nan if none)."""
    sys.path.insert(0, os.path.join(ROOT, "driver", "plot"))
    import style
    with open(path, newline="") as fh:
        lines = [ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    rd = csv.DictReader(lines)
    need = ("kappa_b_pNmm2", "n1", "n2", "class", "f_mHz")
    miss = [k for k in need if k not in (rd.fieldnames or [])]
    if miss:
        raise SystemExit("oscillation_screen: %s: missing column(s) %s (needs %s)"
                         % (path, ", ".join(miss), ", ".join(need)))
    out = []
    for r in rd:
        try:
            f = float(r["f_mHz"]) if r["f_mHz"].strip() else float("nan")
        except ValueError:
            f = float("nan")
        out.append(dict(kappa=float(r["kappa_b_pNmm2"]), n1=int(r["n1"]), n2=int(r["n2"]),
                        label=r["class"].strip(), cls=style.normalise_class(r["class"]), f=f))
    return out


# ---- the windows -------------------------------------------------------------------------

LETTER = {"stable": "S", "damped": "D", "highly damped": "h", "oscillatory": "O", "unstable": "U"}


def report(rows, kgrid=None, sites=None):
    """Text: per site (by distance), the class letter at each kappa_b of the grid (S stable,
    D damped, h highly damped, O oscillatory, U unstable, ? failed, . not run) and the
    kappa_b ranges (consecutive grid values) where it oscillates, with their f."""
    if kgrid is None:
        kgrid = sorted({r["kappa"] for r in rows})
    key = lambda k: round(math.log10(k), 6)  # noqa: E731
    kidx = {key(k): i for i, k in enumerate(kgrid)}
    if sites is None:
        sites = sorted({(r["n1"], r["n2"]) for r in rows},
                       key=lambda s: (math.hypot(*s), math.atan2(s[1], s[0])))
    by = {}
    for r in rows:
        if key(r["kappa"]) in kidx:
            by[(r["n1"], r["n2"], kidx[key(r["kappa"])])] = r
    lines = ["classes over kappa_b = %s ... %s pN mm^2 (%d values; S stable, D damped, h highly "
             "damped, O oscillatory, U unstable, ? failed, . not run)"
             % (kfmt(kgrid[0]), kfmt(kgrid[-1]), len(kgrid))]
    for s in sites:
        seq = ""
        for i in range(len(kgrid)):
            r = by.get((s[0], s[1], i))
            seq += "." if r is None else (LETTER.get(r["cls"], "?") if r["cls"] else "?")
        wins, i = [], 0
        while i < len(kgrid):
            if seq[i] == "O":
                j = i
                while j + 1 < len(kgrid) and seq[j + 1] == "O":
                    j += 1
                fs = [by[(s[0], s[1], k)]["f"] for k in range(i, j + 1)
                      if math.isfinite(by[(s[0], s[1], k)]["f"])]
                wins.append("kappa_b %s-%s (%d) f %s mHz" % (
                    kfmt(kgrid[i]), kfmt(kgrid[j]), j - i + 1,
                    ("%.3g-%.3g" % (min(fs), max(fs))) if fs else "?"))
                i = j + 1
            else:
                i += 1
        lines.append("  (%d,%d) %s  %s" % (s[0], s[1], seq, "; ".join(wins) if wins else "no oscillation"))
    return "\n".join(lines)


# ---- the figure --------------------------------------------------------------------------

def draw_map(theory_rows, sim_rows, path, kgrid=None, sites=None, title=None):
    sys.path.insert(0, os.path.join(ROOT, "driver", "plot"))
    import style
    from style import plt
    from matplotlib.lines import Line2D
    import matplotlib.colors as mcolors
    style.setup()
    panels = [("theory: RFT filament in the frozen flow", theory_rows)]
    if sim_rows is not None:
        panels.append(("coupled model (chemopost run)", sim_rows))
    allrows = [r for _, rows in panels for r in rows]
    if sites is None:
        sites = sorted({(r["n1"], r["n2"]) for r in allrows},
                       key=lambda s: (math.hypot(*s), math.atan2(s[1], s[0])))
    sidx = {s: i for i, s in enumerate(sites)}
    fs = [r["f"] for r in allrows if r["cls"] == "oscillatory" and math.isfinite(r["f"])]
    norm = mcolors.Normalize(vmin=min(fs) if fs else 0.5, vmax=max(fs) if fs else 2.0)
    if fs and norm.vmax - norm.vmin < 0.05:
        norm = mcolors.Normalize(vmin=norm.vmin - 0.05, vmax=norm.vmax + 0.05)
    cmap = plt.get_cmap("plasma")
    n = len(panels)
    fig, axs = plt.subplots(1, n, figsize=(7.2 * n + 1.0, 0.28 * len(sites) + 2.6), squeeze=False,
                            sharey=True)
    axs = axs[0]
    seen = set()
    sc = None
    for ax, (ttl, rows) in zip(axs, panels):
        done = set()
        for r in rows:
            s = (r["n1"], r["n2"])
            if s not in sidx:
                continue
            yv = sidx[s]
            done.add((round(math.log10(r["kappa"]), 6), s))
            if r["cls"] is None:
                ax.plot(r["kappa"], yv, ls="", marker="$?$", color="tab:purple", ms=8)
                seen.add("failed")
                continue
            st = style.CLASS_STYLE[r["cls"]]
            seen.add(r["cls"])
            if r["cls"] == "oscillatory" and math.isfinite(r["f"]):
                sc = ax.scatter([r["kappa"]], [yv], marker="*", s=st["ms"] ** 2 * 0.9,
                                c=[r["f"]], cmap=cmap, norm=norm, edgecolors="k", linewidths=0.5,
                                zorder=4)
            else:
                ax.plot(r["kappa"], yv, ls="", marker=st["marker"], color=st["color"],
                        ms=st["ms"] * 0.72, mec="k", mew=0.4, zorder=3)
        if kgrid is not None:  # cases of the grid not (yet) run
            for k in kgrid:
                for s in sites:
                    if (round(math.log10(k), 6), s) not in done:
                        ax.plot(k, sidx[s], ls="", marker=".", color="0.8", ms=3, zorder=1)
                        seen.add("not run")
        ax.set_xscale("log")
        ax.set_xlabel(r"$\kappa_b$ (pN mm$^2$)")
        ax.set_title(ttl + (" (no rows)" if not rows else ""))
        ax.grid(True, which="major", axis="x", color="0.9", lw=0.6)
        for k0, lab in ((0.057, "0.057"), (0.035, "0.035")):
            ax.axvline(k0, color="0.6", lw=0.7, ls=":", zorder=0)
        ax.set_ylim(-0.7, len(sites) - 0.3)
    axs[0].set_yticks(range(len(sites)))
    axs[0].set_yticklabels(["(%d,%d)" % s for s in sites], fontsize=8)
    axs[0].set_ylabel("site (n1, n2), by distance from the CAT post")
    handles = [Line2D([], [], ls="", marker=style.CLASS_STYLE[c]["marker"],
                      color=style.CLASS_STYLE[c]["color"] if c != "oscillatory" else cmap(0.6),
                      ms=style.CLASS_STYLE[c]["ms"] * 0.8, mec="k", mew=0.4,
                      label=c + (" (colour: f)" if c == "oscillatory" else ""))
               for c in style.CLASSES if c in seen]
    if "failed" in seen:
        handles.append(Line2D([], [], ls="", marker="$?$", color="tab:purple", ms=8,
                              label="failed (no class)"))
    if "not run" in seen:
        handles.append(Line2D([], [], ls="", marker=".", color="0.7", ms=6, label="not run yet"))
    fig.suptitle(title or "Where does one passive post oscillate? class over "
                 r"$\kappa_b$ x site (dotted: the paper's 0.035 and 0.057)", fontsize=11)
    fig.tight_layout(rect=(0, 0.07, 1, 0.95))
    if sc is not None:
        cb = fig.colorbar(sc, ax=list(axs), shrink=0.6, pad=0.01)
        cb.set_label("f (mHz), oscillatory cases")
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 7), frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    return style.save(fig, path)


# ---- main --------------------------------------------------------------------------------

class Stop(BaseException):
    """SIGINT / SIGTERM / SIGHUP; not an Exception, so no 'except Exception' swallows it."""


def main(argv=None):
    p = argparse.ArgumentParser(
        prog="oscillation_screen.py",
        description="Resumable screen of the RFT theory (chemopost rft) of one passive post "
                    "over kappa_b x site in a frozen flow (issue 18, item 4). See the module "
                    "docstring / driver/README.md, 'The oscillation screen'.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--flow", help="run file with the frozen flow (chemopost run with snapshots), "
                   "e.g. the CAT-only calibrate.ini run; required unless --plot-only")
    p.add_argument("--snapshot", default="last", help="snapshot of --flow (N or last)")
    p.add_argument("--scenario", default=os.path.join(ROOT, "driver", "scenarios", "fig1.ini"),
                   help="scenario holding the passive post (its L, radius, eta; x, y and kappa_b "
                   "are set per case)")
    p.add_argument("--post", default="passive", help="the post of --scenario that is moved")
    p.add_argument("--exe", default=os.path.join(ROOT, "build", "double", "chemopost"),
                   help="the chemopost binary")
    p.add_argument("--out", default=os.path.join(ROOT, "out", "oscillation_screen"),
                   help="output folder (cases/, screen.csv, oscillation_map.png)")
    p.add_argument("--kappa-min", type=float, default=0.05, help="smallest kappa_b, pN mm^2")
    p.add_argument("--kappa-max", type=float, default=20.0, help="largest kappa_b, pN mm^2")
    p.add_argument("--per-decade", type=float, default=12, help="at least this many kappa_b per decade")
    p.add_argument("--sites", default="all",
                   help="'all' (n1, n2 in 0..NMAX, not (0,0)) or a list 'n1,n2 n1,n2 ...'")
    p.add_argument("--nmax", type=int, default=4, help="largest n1, n2 with --sites all")
    p.add_argument("--divisions", type=float, default=9,
                   help="site spacing = chamber side / divisions (fig2a.ini)")
    p.add_argument("--duration", default="4h", help="post time per case (run.duration)")
    p.add_argument("--transient", default="20min", help="analysis.transient per case")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                   help="more scenario overrides for every case (repeatable)")
    p.add_argument("--seed-offset", type=float, default=0.0, metavar="UM",
                   help="move every anchor this many um toward azimuth 135 deg: a seed off the "
                   "scene's mirror lines (rft starts the filament straight up and ignores "
                   "[post] tilt; on a mirror line only round-off breaks the symmetry)")
    p.add_argument("--points", type=int, default=21,
                   help="centreline points of the RFT filament (chemopost rft --points; its own "
                   "default is 41, 0 = leave it to rft). 21 costs 2-4x less: tip and mode "
                   "errors 2.5e-3 and 4.2e-3 against 6e-4 and 1.1e-3 at 41 (kernels/RFT.md)")
    p.add_argument("--rft-arg", action="append", metavar="ARG",
                   help="an extra argument for chemopost rft, in order, e.g. --rft-arg=--points "
                   "--rft-arg=81, or --rft-arg=--map-kappa if the binary has it (repeatable)")
    p.add_argument("--jobs", type=int, default=1, help="cases at once (each one thread)")
    p.add_argument("--dry-run", action="store_true", help="list the cases and their state, run nothing")
    p.add_argument("--allow-changed", action="store_true",
                   help="accept a changed configuration: cases whose hash changed run again")
    p.add_argument("--retry-failed", action="store_true", help="run failed cases again")
    p.add_argument("--no-keep-h5", dest="keep_h5", action="store_false",
                   help="delete each case's rft file after reading it (about 1.6 MB each)")
    p.add_argument("--cheap-below", type=float, default=2.5,
                   help="kappa_b (pN mm^2) up to which cases run before the stiffer, costlier "
                   "ones (see the order above)")
    p.add_argument("--adaptive", action="store_true",
                   help="run first the queued cases next to a class change or a damped / "
                   "highly damped / oscillatory case at their site (see pick_next); the grid "
                   "and the result of each case are the same, only the order changes")
    p.add_argument("--max-cases", type=int, default=0,
                   help="stop after starting this many new cases (0: all)")
    p.add_argument("--figure", help="the figure (default OUT/oscillation_map.png)")
    p.add_argument("--no-figure", action="store_true", help="do not draw the figure")
    p.add_argument("--csv-copy", action="append", default=[],
                   help="also write the CSV here (e.g. docs/oscillation_map_theory.csv)")
    p.add_argument("--sim", help="coupled-model CSV (kappa_b_pNmm2, n1, n2, class, f_mHz): "
                   "a second panel")
    p.add_argument("--plot-only", metavar="THEORY.csv",
                   help="draw the figure from this CSV (and --sim) and run nothing")
    p.add_argument("--quiet", action="store_true", help="no per-case lines")
    a = p.parse_args(argv)

    if a.plot_only:
        th = read_map_csv(a.plot_only)
        sim = read_map_csv(a.sim) if a.sim else None
        fig = a.figure or os.path.splitext(a.plot_only)[0] + ".png"
        # the grid of --kappa-min/max/--per-decade if the CSV's values lie on it (then
        # cases not run show as such), else the CSV's own values
        kg = kappa_grid(a.kappa_min, a.kappa_max, a.per_decade)
        on = {round(math.log10(k), 6) for k in kg}
        if any(round(math.log10(r["kappa"]), 6) not in on for r in th):
            kg = None
        # likewise the sites of --sites / --nmax (all 24 by default, by distance)
        st = sorted(set(site_list(a.sites, a.nmax)),
                    key=lambda s: (math.hypot(*s), math.atan2(s[1], s[0])))
        if any((r["n1"], r["n2"]) not in st for r in th + (sim or [])):
            st = None
        print(report(th, kg, st))
        if sim:
            print("coupled model (--sim):")
            print(report(sim))
        if not a.no_figure:
            print("figure", draw_map(th, sim, fig, kgrid=kg, sites=st))
        return 0
    if not a.flow:
        p.error("--flow RUN.h5 is required (or --plot-only CSV)")
    if a.jobs < 1:
        p.error("--jobs must be >= 1")
    for what, v in (("--duration", a.duration), ("--transient", a.transient)):
        if parse_time(v) is None:
            p.error("%s '%s' is not a time (e.g. 4h, 20min, 600s)" % (what, v))
    a.flow = os.path.abspath(a.flow)
    a.scenario = os.path.abspath(a.scenario)
    a.out = os.path.abspath(a.out)
    a.exe = os.path.abspath(a.exe)
    for what, path in (("flow", a.flow), ("scenario", a.scenario)):
        if not os.path.isfile(path):
            print("oscillation_screen: %s '%s' not found" % (what, path), file=sys.stderr)
            return 1
    if not (os.path.isfile(a.exe) and os.access(a.exe, os.X_OK)):
        print("oscillation_screen: chemopost binary '%s' not found (--exe)" % a.exe, file=sys.stderr)
        return 1
    try:
        import h5py
        with h5py.File(a.flow, "r") as f:
            size_m = [float(v) for v in f.attrs["size"]]
    except Exception as e:
        print("oscillation_screen: flow file '%s': %s" % (a.flow, e), file=sys.stderr)
        return 1
    size_mm = [v * 1e3 for v in size_m]

    # the cases run on a copy of the scenario, DIR/scenario.ini, made at the first run:
    # others may edit the original while a screen runs (rft reads it at every case)
    with open(a.scenario, "rb") as fh:
        scen_text = fh.read()
    scen_copy = os.path.join(a.out, "scenario.ini")
    if os.path.isfile(scen_copy):
        with open(scen_copy, "rb") as fh:
            copy_text = fh.read()
        if copy_text != scen_text:
            print("note: %s differs from %s, the copy the screen's cases use; delete the copy "
                  "(then --allow-changed reruns every case) to use the new text"
                  % (a.scenario, scen_copy))
        scen_text = copy_text
    elif not a.dry_run:
        try:
            os.makedirs(a.out, exist_ok=True)
            write_atomic(scen_copy, scen_text.decode("utf-8", "replace"))
        except OSError as e:
            print("oscillation_screen: output folder '%s': %s" % (a.out, e), file=sys.stderr)
            return 4
    scenario_source = a.scenario
    a.scenario = scen_copy if os.path.isfile(scen_copy) else a.scenario
    fdig = flow_digest(a.flow)
    ks, cases = build_cases(a, size_mm)
    for c in cases:
        h = hashlib.sha256()
        h.update(scen_text)
        h.update(json.dumps([fdig, a.snapshot, a.post, c.overrides, a.points,
                             a.rft_arg or []]).encode())
        c.hash = h.hexdigest()[:16]
    config = dict(flow=a.flow, flow_sha256=fdig, snapshot=a.snapshot, scenario=scenario_source,
                  scenario_sha256=hashlib.sha256(scen_text).hexdigest(), post=a.post,
                  duration=a.duration, transient=a.transient, set=a.set or [],
                  points=a.points, rft_arg=a.rft_arg or [], kappa_grid_pNmm2=ks,
                  sites=[[c.n1, c.n2] for c in cases if c.ik == 0])

    # the state of every case
    records, state = {}, {}
    for c in cases:
        rec = load_record(a, c)
        if rec is None:
            state[c.name] = "new"
        elif rec.get("hash") != c.hash:
            state[c.name] = "changed"
        elif rec.get("status") == "done":
            state[c.name] = "done"
            records[c.name] = rec
        else:
            state[c.name] = "failed"
            records[c.name] = rec
    n_changed = sum(1 for v in state.values() if v == "changed")
    counts = {k: sum(1 for v in state.values() if v == k) for k in ("done", "failed", "new", "changed")}
    print("screen: %d kappa_b (%s ... %s pN mm^2) x %d sites = %d cases; done %d, failed %d, "
          "new %d, changed %d" % (len(ks), kfmt(ks[0]), kfmt(ks[-1]), len(cases) // len(ks),
                                  len(cases), counts["done"], counts["failed"], counts["new"],
                                  counts["changed"]))
    todo = [c for c in run_order(cases, a.cheap_below)
            if state[c.name] in ("new", "changed") or (state[c.name] == "failed" and a.retry_failed)]
    if a.dry_run:
        for c in run_order(cases, a.cheap_below):
            print("  %-26s kappa_b %-7s site (%d,%d) x %.4f y %.4f mm  %s" % (
                c.name, kfmt(c.kappa), c.n1, c.n2, c.x, c.y, state[c.name]))
        if todo:
            print("first command:", " ".join("'%s'" % w if " " in w else w
                                             for w in command(a, todo[0], "OUT/cases/NAME.part")))
        print("would run %d cases" % len(todo))
        return 0

    try:
        os.makedirs(os.path.join(a.out, "cases"), exist_ok=True)
        lockf = open(os.path.join(a.out, "screen.lock"), "w")
    except OSError as e:
        print("oscillation_screen: output folder '%s': %s" % (a.out, e), file=sys.stderr)
        return 4
    try:
        fcntl.flock(lockf, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        print("oscillation_screen: '%s' is used by another screen (screen.lock)" % a.out,
              file=sys.stderr)
        return 4
    cfg_path = os.path.join(a.out, "screen_config.json")
    cfg_text = json.dumps(config, indent=1, sort_keys=True) + "\n"
    if os.path.exists(cfg_path):
        with open(cfg_path) as fh:
            old = fh.read()
        if old != cfg_text and (n_changed or json.loads(old).get("flow_sha256") != fdig) \
                and not a.allow_changed:
            print("oscillation_screen: the configuration differs from %s (%d cases with another "
                  "hash): rerun with --allow-changed to redo them, or use another --out"
                  % (cfg_path, n_changed), file=sys.stderr)
            return 1
    if not os.path.exists(cfg_path) or open(cfg_path).read() != cfg_text:
        write_atomic(cfg_path, cfg_text)
    if a.max_cases > 0:
        todo = todo[:a.max_cases]

    csv_path = os.path.join(a.out, "screen.csv")
    fig_path = a.figure or os.path.join(a.out, "oscillation_map.png")
    sim_rows = read_map_csv(a.sim) if a.sim else None

    def refresh(final=False):
        nrow = write_csv(csv_path, cases, records, tuple(a.csv_copy))
        if final and not a.no_figure:
            try:
                draw_map(read_map_csv(csv_path), sim_rows, fig_path, kgrid=ks,
                         sites=sorted({(c.n1, c.n2) for c in cases},
                                      key=lambda s: (math.hypot(*s), math.atan2(s[1], s[0]))))
                print("figure %s" % fig_path)
            except Exception as e:  # the table is the result; the figure can be redrawn
                print("note: no figure: %s" % e)
        return nrow

    stop = {"sig": 0}

    def on_signal(signum, frame):
        stop["sig"] = signum
        raise Stop()
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGHUP, on_signal)

    env = dict(os.environ, OMP_NUM_THREADS="1")
    running = {}  # pid -> (case, Popen, t0, logfile)
    queue = list(todo)
    n_total, n_done, n_fail = len(todo), 0, 0
    t_start = time.time()
    walls = []
    print("running %d cases, %d at once (%s)" % (n_total, a.jobs, csv_path))
    sys.stdout.flush()
    try:
        while queue or running:
            while queue and len(running) < a.jobs:
                c = pick_next(queue, records, a) if a.adaptive else queue.pop(0)
                prefix = os.path.join(a.out, "cases", c.name + ".part")
                for ext in (".h5", ".xmf"):
                    if os.path.exists(prefix + ext):
                        os.remove(prefix + ext)
                log = open(os.path.join(a.out, "cases", c.name + ".log"), "w")
                cmd = command(a, c, prefix)
                log.write("# %s\n# %s\n" % (time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
                                           " ".join("'%s'" % w if " " in w else w for w in cmd)))
                log.flush()
                pr = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env,
                                      preexec_fn=_pdeathsig)
                running[pr.pid] = (c, pr, time.time(), log)
            pid, status = os.wait()
            if pid not in running:
                continue
            c, pr, t0, log = running.pop(pid)
            pr.returncode = os.waitstatus_to_exitcode(status)
            log.close()
            wall = time.time() - t0
            with open(os.path.join(a.out, "cases", c.name + ".log")) as fh:
                tail = fh.read()[-2000:]
            lines = [ln for ln in tail.splitlines() if ln.strip() and not ln.startswith("#")]
            rec = finish_case(a, c, pr.returncode, wall, lines[-1] if lines else "")
            records[c.name] = rec
            refresh()
            an = rec["analysis"]
            if rec["status"] == "done":
                n_done += 1
            else:
                n_fail += 1
            walls.append(wall)
            left = len(queue) + len(running)
            eta = (sum(walls) / len(walls)) * left / a.jobs
            if not a.quiet:
                f = an.get("f_mHz")
                print("[%4d/%d] %-24s %-13s (%s)%s  %.1f s  (%d running, %d left, ETA %.2g h)" % (
                    n_done + n_fail, n_total, c.name, an.get("label"), an.get("rule"),
                    ", f = %.3g mHz" % f if an.get("label") == "oscillatory" and isinstance(f, float)
                    else "", wall, len(running), len(queue), eta / 3600))
                sys.stdout.flush()
    except Stop:
        for c, pr, t0, log in running.values():
            try:
                pr.terminate()
            except OSError:
                pass
        for c, pr, t0, log in running.values():
            pr.wait()
            log.close()
            for ext in (".part.h5", ".part.xmf"):
                q = os.path.join(a.out, "cases", c.name + ext)
                if os.path.exists(q):
                    os.remove(q)
        nrow = refresh(final=True)
        print("stopped by signal %d: %d cases finished this time, %d rows in %s; rerun the same "
              "command to continue" % (stop["sig"], n_done + n_fail, nrow, csv_path))
        return 130 if stop["sig"] == signal.SIGINT else 143
    nrow = refresh(final=True)
    print(report(read_map_csv(csv_path), ks,
                 sorted({(c.n1, c.n2) for c in cases},
                        key=lambda s: (math.hypot(*s), math.atan2(s[1], s[0])))))
    el = time.time() - t_start
    print("finished: %d cases run (%d failed) in %.1f min, %d rows in %s"
          % (n_done + n_fail, n_fail, el / 60, nrow, csv_path))
    all_failed = sum(1 for r in records.values() if r.get("status") != "done")
    return 3 if all_failed else 0


if __name__ == "__main__":
    sys.exit(main())
