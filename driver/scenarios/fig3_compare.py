#!/usr/bin/python3
"""fig3_compare.py — the paper's Fig. 3 comparison, simulation vs
elasto-hydrodynamic theory (docs/FIG3.md; run by driver/scenarios/fig3.sh).

usage:
  fig3_compare.py check-ini SIM.ini FLOW.ini
      FLOW.ini must be SIM.ini without its uncoated (passive) posts: every
      other section and key equal (values compared as written, comments
      ignored) except [run] snapshot_interval, checkpoint_interval, output.
      Prints each difference; exit 1 if any (e.g. default.ini was calibrated
      and fig3.ini still has the old values).
  fig3_compare.py probe FLOW.h5 (--at X Y | --at-post THEORY.h5) [--z Z1,Z2,...]
                  [--png PATH]
      The background flow at the site (X, Y) [m] over all snapshots of FLOW.h5
      (trilinear between cell centres, u = 0 on the walls, as the theory
      samples it; --at-post: the anchor of a chemopost rft file), at heights
      Z [m] (default 0.2, 0.4, 0.8 of the chamber height): how much it changes in time, and whether
      it oscillates (spectrum of what is left after a quadratic trend).
  fig3_compare.py summary --sim SIM.h5 --theory THEORY.h5 [--frozen FROZEN.h5]
                  [--post NAME] [--png PATH] [--txt PATH]
      Both dominant tip-height frequencies (the /analysis/NAME attributes that
      chemopost run / rft wrote: f_mHz, resolution_mHz, class), their
      difference, and the figure like Fig. 3: (A) simulation, (B) theory: tip
      trajectory (top and side view) and tip height vs time.

Exit status 0 ok, 1 a check failed or bad input, 2 usage.
"""
import argparse
import configparser
import sys

MM = 1e3
# h5py, numpy (and matplotlib) are imported where they are used: check-ini
# needs none of them


# ---- check-ini -----------------------------------------------------------------

def _ini(path):
    cp = configparser.ConfigParser(comment_prefixes=(";", "#"), inline_comment_prefixes=(" ;",),
                                   interpolation=None, strict=True)
    cp.optionxform = str
    with open(path) as f:
        cp.read_file(f)
    return cp


def _norm(v):
    return " ".join(v.split())


def check_ini(sim_path, flow_path):
    s, f = _ini(sim_path), _ini(flow_path)
    diffs = []
    passive = [sec for sec in s.sections() if sec.startswith("post ")
               and _norm(s[sec].get("coating", "none")) == "none"]
    for sec in passive:
        if f.has_section(sec):
            diffs.append("[%s] (uncoated) is in %s too: the flow must be without it" % (sec, flow_path))
    skip_run = {"snapshot_interval", "checkpoint_interval", "output"}
    for sec in s.sections():
        if sec in passive:
            continue
        if not f.has_section(sec):
            diffs.append("[%s] missing in %s" % (sec, flow_path))
            continue
        keys = set(s[sec]) | set(f[sec])
        for k in sorted(keys):
            if sec == "run" and k in skip_run:
                continue
            a, b = s[sec].get(k), f[sec].get(k)
            if a is None or b is None or _norm(a) != _norm(b):
                diffs.append("[%s] %s: %s has %r, %s has %r" % (sec, k, sim_path, a, flow_path, b))
    for sec in f.sections():
        if not s.has_section(sec):
            diffs.append("[%s] is only in %s" % (sec, flow_path))
    for d in diffs:
        print("differs: " + d)
    if diffs:
        print("check-ini: %s is not %s without its passive post(s): %d difference(s); copy the "
              "values over" % (flow_path, sim_path, len(diffs)))
        return 1
    print("check-ini: %s = %s without post(s) %s (snapshot and checkpoint intervals aside)"
          % (flow_path, sim_path, ", ".join(p[5:] for p in passive) or "none"))
    return 0


# ---- probe ---------------------------------------------------------------------

def _sample(u, n, dx, origin, x):
    """Trilinear sample of u [nz][ny][nx][3] at point x, walls u = 0 (as
    cp_rft_grid_sample)."""
    import numpy as np
    idx, wts = [], []
    for a in range(3):
        xi = (x[a] - origin[a]) / dx - 0.5
        if not (-0.5 <= xi <= n[a] - 0.5):
            return np.zeros(3)
        if xi < 0:
            lo, hi, w = -1, 0, 2 * (xi + 0.5)
        elif xi > n[a] - 1:
            lo, hi, w = n[a] - 1, -1, 2 * (xi - (n[a] - 1))
        else:
            k = min(int(xi), n[a] - 2)
            lo, hi, w = k, k + 1, xi - k
        idx.append((lo, hi))
        wts.append(w)
    out = np.zeros(3)
    for c in range(8):
        ii, wt = [], 1.0
        for a in range(3):
            up = (c >> a) & 1
            ii.append(idx[a][up])
            wt *= wts[a] if up else 1 - wts[a]
        if min(ii) < 0 or wt == 0:
            continue
        out += wt * u[ii[2], ii[1], ii[0]]
    return out


def probe(path, xy, zs, png):
    import os
    import numpy as np
    # the snapshots through driver/plot/h5read.py: /fields/NNNNNN link to the snapshot files
    # PREFIX.fields/NNNNNN.h5, opened relative to the run file's folder
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plot"))
    import h5read
    r = h5read.open_run(path)
    try:
        f = r.f
        n = [int(v) for v in f.attrs["cells"]]
        dx = float(f.attrs["dx"])
        origin = np.array(f.attrs.get("origin", np.zeros(3)), float)
        snaps = r.snapshots()
        t = np.array([tk for _, tk in snaps])
        U = np.zeros((len(snaps), len(zs), 3))
        for i, (k, _) in enumerate(snaps):
            u = r.field(k, "u")
            for j, z in enumerate(zs):
                U[i, j] = _sample(u, n, dx, origin, (xy[0], xy[1], z))
    finally:
        r.close()
    print("probe: %s, %d snapshots from %g s to %g s, site (%.4g, %.4g) mm"
          % (path, len(t), t[0], t[-1], xy[0] * MM, xy[1] * MM))
    res = []
    for j, z in enumerate(zs):
        sp = np.linalg.norm(U[:, j], axis=1)
        i_pk = int(np.argmax(sp))
        line = ["z = %.3g mm: |u| peaks at %.3g um/s at t = %.0f s" % (z * MM, sp[i_pk] * 1e6, t[i_pk])]
        for tm in (120, 300, 600, 1200, 1800, 2400, 3000, 3600):
            if tm <= t[-1] + 1e-9:
                i = int(np.argmin(np.abs(t - tm)))
                line.append("t=%.0fs (%.3g, %.3g, %.3g) um/s" % (t[i], *(U[i, j] * 1e6)))
        print("  " + "\n    ".join(line))
        # after the start-up: trend and what oscillates about it
        sel = t >= min(600.0, t[-1] / 2)
        if sel.sum() >= 8:
            ts = t[sel]
            for c, cn in enumerate("xyz"):
                y = U[sel, j, c]
                fit = np.polyval(np.polyfit(ts, y, 2), ts)
                r = y - fit
                amp = np.sqrt(2) * np.std(r)
                F = np.abs(np.fft.rfft(r * np.hanning(len(r))))
                fr = np.fft.rfftfreq(len(r), ts[1] - ts[0])
                k = 1 + int(np.argmax(F[1:])) if len(F) > 1 else 0
                span = np.ptp(fit)
                res.append((z, cn, amp, span, fr[k]))
                print("    u_%s, t >= %.0f s: mean %.3g um/s, quadratic trend spans %.3g um/s, "
                      "residual amplitude %.2g um/s (%.2g of the mean |u|), its peak at %.3g mHz"
                      % (cn, ts[0], np.mean(y) * 1e6, span * 1e6, amp * 1e6,
                         amp / max(np.mean(sp[sel]), 1e-30), fr[k] * 1e3))
    if png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axs = plt.subplots(1, 3, figsize=(13, 3.6), sharex=True)
        for c, cn in enumerate("xyz"):
            for j, z in enumerate(zs):
                axs[c].plot(t / 60, U[:, j, c] * 1e6, lw=1.2, label="z = %.2g mm" % (z * MM))
            axs[c].set_title("u_%s at (%.3g, %.3g) mm, no passive post" % (cn, xy[0] * MM, xy[1] * MM),
                             fontsize=10)
            axs[c].set_xlabel("time (min)")
            axs[c].axhline(0, color="0.6", lw=0.6)
        axs[0].set_ylabel("velocity (um/s)")
        axs[0].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(png, dpi=110)
        print("figure: %s" % png)
    return 0


# ---- summary -------------------------------------------------------------------

class Side:
    def __init__(self, path, post, name):
        import h5py
        import numpy as np
        self.path, self.name = path, name
        with h5py.File(path, "r") as f:
            ts = f["timeseries"]
            self.t = ts["time"][:]
            self.xyz = np.stack([ts["post.%s.tip_%s" % (post, c)][:] for c in "xyz"], axis=1)
            self.origin = np.array(f.attrs.get("origin", np.zeros(3)), float)
            self.centre = self.origin + 0.5 * np.array(f.attrs["size"], float)
            key = "analysis/%s" % post
            if key not in f:
                raise KeyError("%s has no /%s (run without analysis?)" % (path, key))
            an = f[key].attrs
            self.f = float(an["f_mHz"])
            self.df = float(an["resolution_mHz"])
            self.label = str(an.get("label", "?"))
            self.share = float(an.get("peak_share", np.nan))
            self.transient = float(an.get("transient_s", 0.0))
            self.mode = "simulation"
            if "rft" in f:
                self.mode = "theory, %s flow" % str(f["rft"].attrs.get("flow_mode", "frozen"))
            # the post's anchor: the first bead / point of the first frame
            p0 = f["particles/posts/position/value"][0]
            names = [x.decode() if isinstance(x, bytes) else str(x)
                     for x in np.atleast_1d(f["particles/posts"].attrs["post_names"])]
            per = np.atleast_1d(f["particles/posts"].attrs["beads_per_post"]).astype(int)
            i = names.index(post)
            self.base = p0[int(per[:i].sum())]

    def line(self):
        s = ("%-44s f = %8.4f mHz  (resolution %.3g mHz, peak share %.3f, class %s)"
             % (self.name + " (" + self.mode + "):", self.f, self.df, self.share, self.label))
        if self.label != "oscillatory":
            s += "\n      not oscillatory: f is the largest line of a spectrum without a dominant one"
        return s


def summary(sim, theory, frozen, post, png, txt):
    import numpy as np
    S = Side(sim, post, "A simulation")
    Tt = Side(theory, post, "B theory")
    Fz = Side(frozen, post, "B' theory") if frozen else None
    lines = ["Fig. 3 comparison, post %s" % post, S.line(), Tt.line()]
    if Fz:
        lines.append(Fz.line())
    for X in [Tt] + ([Fz] if Fz else []):
        d = X.f - S.f
        res = max(S.df, X.df)
        lines.append("difference %s - simulation: %+.4f mHz (%+.1f %% of the simulation's, %.2g "
                     "resolutions of %.3g mHz)" % (X.name.split()[0], d, 100 * d / S.f if S.f else
                                                   np.nan, abs(d) / res, res))
    for X in [S, Tt] + ([Fz] if Fz else []):
        h = X.xyz[:, 2] - X.origin[2]
        L = h[0]
        sel = X.t >= X.t[0] + X.transient
        # displacement of the tip away from the chamber's centre (outward > 0),
        # along the horizontal line centre -> anchor
        e = X.base[:2] - X.centre[:2]
        e = e / np.linalg.norm(e) if np.linalg.norm(e) > 0 else np.array([1.0, 0.0])
        out_d = (X.xyz[:, :2] - X.base[:2]) @ e
        i_o = int(np.argmax(out_d))
        low = np.nonzero(h < 0.25 * L)[0]
        lines.append("%s: tip height after the transient: mean %.3g mm, min %.3g, max %.3g mm "
                     "(swing %.3g mm); end tip (%.4g, %.4g, %.4g) mm"
                     % (X.name.split()[0], h[sel].mean() * MM, h[sel].min() * MM,
                        h[sel].max() * MM, np.ptp(h[sel]) * MM, *(X.xyz[-1] * MM)))
        lines.append("    largest outward excursion %.3g mm at t = %.0f s; first below 0.25 L at "
                     "t = %s; end: %.3g mm inward of the anchor, height %.3g L"
                     % (out_d[i_o] * MM, X.t[i_o], "%.0f s" % X.t[low[0]] if len(low) else "never",
                        -out_d[-1] * MM, h[-1] / L))
    text = "\n".join(lines)
    print(text)
    if txt:
        with open(txt, "w") as fh:
            fh.write(text + "\n")
    if png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axs = plt.subplots(2, 3, figsize=(15, 8.0), constrained_layout=True,
                                gridspec_kw={"width_ratios": [1, 1, 1.9]})
        tsc, tun = (1 / 60, "min") if max(S.t[-1], Tt.t[-1]) > 120 else (1.0, "s")
        def settle(X):
            steps = np.linalg.norm(np.diff(X.xyz, axis=0), axis=1)
            c = np.cumsum(steps)
            return X.t[1 + int(np.searchsorted(c, 0.99 * c[-1]))] if c[-1] > 0 else X.t[-1]
        tmax = max(settle(S), settle(Tt)) * tsc  # colours: until 99 % of the tip's path
        for r, (X, extra) in enumerate(((S, None), (Tt, Fz))):
            p = (X.xyz - X.origin) * MM
            b = (X.base - X.origin) * MM
            rad = np.hypot(p[:, 0] - b[0], p[:, 1] - b[1])
            axs[r, 0].plot(p[:, 0], p[:, 1], "-", color="0.7", lw=0.7, zorder=0)
            axs[r, 1].plot(rad, p[:, 2], "-", color="0.7", lw=0.7, zorder=0)
            sc = axs[r, 0].scatter(p[:, 0], p[:, 1], c=X.t * tsc, s=5, cmap="viridis",
                                   vmin=0, vmax=tmax)
            axs[r, 0].plot(b[0], b[1], "k+", ms=8)
            axs[r, 0].set_aspect("equal", adjustable="datalim")
            axs[r, 0].set_xlabel("x (mm)")
            axs[r, 0].set_ylabel("y (mm)")
            axs[r, 0].set_title("(%s) tip, top view (+: anchor)" % "AB"[r], fontsize=10)
            axs[r, 1].scatter(rad, p[:, 2], c=X.t * tsc, s=5, cmap="viridis", vmin=0, vmax=tmax)
            axs[r, 1].set_xlabel("distance from the anchor (mm)")
            axs[r, 1].set_ylabel("tip height (mm)")
            axs[r, 1].set_title("tip, side view", fontsize=10)
            fig.colorbar(sc, ax=axs[r, 1], shrink=0.9, extend="max",
                         label="time (%s; 99 %% of the path by the top)" % tun)
            axs[r, 2].plot(X.t * tsc, p[:, 2], color="tab:blue" if r == 0 else "tab:red", lw=1.3,
                           label="%s: f = %.3g mHz (res. %.2g), %s" % (X.mode, X.f, X.df, X.label))
            if extra is not None:
                pe = (extra.xyz - extra.origin) * MM
                axs[r, 2].plot(extra.t * tsc, pe[:, 2], "--", color="0.4", lw=1.1,
                               label="%s (last snapshot): f = %.3g mHz, %s"
                               % (extra.mode, extra.f, extra.label))
            axs[r, 2].axvspan(0, X.transient * tsc, color="0.92", zorder=0)
            axs[r, 2].set_xlabel("time (%s)" % tun)
            axs[r, 2].set_ylabel("tip height (mm)")
            axs[r, 2].set_title("tip height (grey: transient, not in the spectrum)", fontsize=10)
            axs[r, 2].legend(fontsize=8, loc="best")
            axs[r, 2].set_ylim(bottom=0)
        fig.suptitle("Fig. 3: post %s, (A) simulation vs (B) elasto-hydrodynamic theory in the "
                     "flow without the passive post" % post, fontsize=12)
        fig.savefig(png, dpi=110, bbox_inches="tight")
        print("figure: %s" % png)
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    sub = ap.add_subparsers(dest="cmd", required=True)
    a1 = sub.add_parser("check-ini")
    a1.add_argument("sim")
    a1.add_argument("flow")
    a2 = sub.add_parser("probe")
    a2.add_argument("flow")
    g = a2.add_mutually_exclusive_group(required=True)
    g.add_argument("--at", nargs=2, type=float, metavar=("X", "Y"))
    g.add_argument("--at-post", metavar="THEORY.h5", help="the anchor of the filament in a "
                   "chemopost rft file")
    a2.add_argument("--z", default=None, help="heights in m, comma separated")
    a2.add_argument("--png")
    a3 = sub.add_parser("summary")
    a3.add_argument("--sim", required=True)
    a3.add_argument("--theory", required=True)
    a3.add_argument("--frozen")
    a3.add_argument("--post", default="passive")
    a3.add_argument("--png")
    a3.add_argument("--txt")
    a = ap.parse_args()
    try:
        if a.cmd == "check-ini":
            return check_ini(a.sim, a.flow)
        if a.cmd == "probe":
            import h5py
            with h5py.File(a.flow, "r") as f:
                H = float(f.attrs["size"][2])
            if a.at_post:
                with h5py.File(a.at_post, "r") as f:
                    at = [float(f["rft"].attrs["anchor_x_m"]), float(f["rft"].attrs["anchor_y_m"])]
            else:
                at = a.at
            zs = [float(v) for v in a.z.split(",")] if a.z else [0.2 * H, 0.4 * H, 0.8 * H]
            return probe(a.flow, at, zs, a.png)
        return summary(a.sim, a.theory, a.frozen, a.post, a.png, a.txt)
    except (OSError, KeyError, ValueError, configparser.Error) as e:
        print("fig3_compare.py %s: %s" % (a.cmd, e), file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
