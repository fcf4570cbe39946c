"""sweep.py — the state diagram of a parameter sweep (Figs. 2 and 7).

The sweep summary CSV (one header line, comma-separated, '#' lines ignored)
that the sweep writer must produce; column order is free, names are fixed:

    column         required  meaning
    case           yes       a name of the run (e.g. the run-file stem or "n1=3,n2=1")
    x, y           yes       the passive post's anchor, in `unit` (default m)
    label          yes       the class from driver/analysis: stable | damped |
                             highly damped | oscillatory | unstable
                             ("highly_damped", "highly-damped" are accepted);
                             or an enzyme name (CAT, UR, ...) for a row that
                             only marks an active post's position
    frequency_mHz  yes       dominant frequency of the tip height in mHz;
                             empty or nan when there is no spectral peak
    unit           no        m | mm | cells (per row; all rows must agree);
                             cells are plotted in units of dx
    panel          no        panel title; rows with different panels are
                             drawn side by side, in order of first appearance
                             (e.g. "kappa_b = 0.035 pN mm^2", "C0/2")
    df_mHz, rule, post, file   no    read and ignored by the plot (the
                             resolution, the rule that fired, ...)

Example:

    case,x,y,label,frequency_mHz,unit
    center,20,20,CAT,,cells
    n1=3_n2=3,33.33,33.33,oscillatory,1.21,cells
    n1=1_n2=0,24.44,20,stable,,cells

Markers per class: see style.py (the paper's grey boxes, green triangles, red
stars; our orange circle for damped, black cross for unstable).
"""
import csv
import math

import numpy as np
from matplotlib.lines import Line2D

import style
from style import plt

REQUIRED = ("case", "x", "y", "label", "frequency_mHz")

_UNIT = {"m": (1e3, "mm"), "mm": (1.0, "mm"), "cells": (1.0, "\u0394x")}


class SweepError(Exception):
    """The CSV is unreadable or lacks a required column."""


def read_sweep(path):
    """Rows of the sweep CSV as dicts with x, y (float, in the plot unit),
    label (normalised class or the enzyme name), cls (class or None), f_mHz
    (float, nan if none), panel (str), case. Returns (rows, axis_unit)."""
    try:
        with open(path, newline="") as fh:
            lines = [ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    except OSError as e:
        raise SweepError("%s: cannot read (%s)" % (path, e))
    rd = csv.DictReader(lines)
    if rd.fieldnames is None:
        raise SweepError("%s: empty" % path)
    names = [n.strip() for n in rd.fieldnames]
    missing = [c for c in REQUIRED if c not in names]
    if missing:
        raise SweepError("%s: missing column%s %s (has %s)"
                         % (path, "s" if len(missing) > 1 else "", ", ".join(missing), ", ".join(names)))
    rows = []
    units = set()
    for k, r in enumerate(rd, start=2):
        r = {(a or "").strip(): (b or "").strip() for a, b in r.items()}
        unit = r.get("unit") or "m"
        if unit not in _UNIT:
            raise SweepError("%s: row %d: unit '%s' (use m, mm or cells)" % (path, k, unit))
        units.add(unit)
        try:
            x = float(r["x"]) * _UNIT[unit][0]
            y = float(r["y"]) * _UNIT[unit][0]
        except ValueError:
            raise SweepError("%s: row %d: x, y must be numbers (got '%s', '%s')"
                             % (path, k, r["x"], r["y"]))
        try:
            f = float(r["frequency_mHz"]) if r["frequency_mHz"] else float("nan")
        except ValueError:
            f = float("nan")
        rows.append(dict(case=r["case"], x=x, y=y, label=r["label"],
                         cls=style.normalise_class(r["label"]), f_mHz=f,
                         panel=r.get("panel", "")))
    if not rows:
        raise SweepError("%s: no data rows" % path)
    if len(units) > 1 and ("cells" in units):
        raise SweepError("%s: rows mix the units %s (cells cannot mix with lengths)"
                         % (path, ", ".join(sorted(units))))
    return rows, _UNIT[units.pop()][1]


def fig_state(rows, axis_unit, path, active=(), chamber=None, title=None):
    """State diagram: one marker per swept position with the marker of its
    class, oscillatory points annotated with f in mHz; active (coated) posts
    as large discs labelled with their enzyme. `active` adds (name, x, y) in
    the plot unit; `chamber` = (Lx, Ly) in the plot unit draws the chamber
    outline and sets the limits. Unknown labels are listed in the notes
    returned with the path: (path, notes)."""
    notes = []
    panels = []
    for r in rows:
        if r["panel"] not in panels:
            panels.append(r["panel"])
    n = len(panels)
    fig, axs = plt.subplots(1, n, figsize=(5.2 * n + 0.5, 5.6), squeeze=False)
    axs = axs[0]
    seen = set()
    xs = np.array([r["x"] for r in rows] + [a[1] for a in active])
    ys = np.array([r["y"] for r in rows] + [a[2] for a in active])
    span = max(np.ptp(xs), np.ptp(ys), 1e-9)
    for ax, pn in zip(axs, panels):
        have_active = False
        for r in rows:
            if r["panel"] != pn:
                continue
            if r["cls"] is not None:
                st = style.CLASS_STYLE[r["cls"]]
                ax.plot(r["x"], r["y"], ls="", marker=st["marker"], color=st["color"], ms=st["ms"],
                        mec="k", mew=0.5, zorder=3)
                seen.add(r["cls"])
                if r["cls"] == "oscillatory" and math.isfinite(r["f_mHz"]):
                    ax.annotate("%.3g" % r["f_mHz"], (r["x"], r["y"]), xytext=(0, -14),
                                textcoords="offset points", ha="center", fontsize=8, color="tab:red")
            elif r["label"] and r["label"].lower() not in ("none", "passive"):
                _active(ax, r["label"], r["x"], r["y"])
                have_active = True
            else:
                notes.append("row %s: label '%s' is not a class" % (r["case"], r["label"]))
        for name, x, y in active:
            _active(ax, name, x, y)
            have_active = True
        if not have_active:
            notes.append("panel '%s': no active post in the CSV (rows labelled CAT/UR) or --active"
                         % pn)
        if chamber is not None:
            ax.add_patch(plt.Rectangle((0, 0), chamber[0], chamber[1], fill=False, ec="k", lw=1.2))
            m = 0.03 * max(chamber)
            ax.set_xlim(-m, chamber[0] + m)
            ax.set_ylim(-m, chamber[1] + m)
        else:
            m = 0.12 * span
            ax.set_xlim(xs.min() - m, xs.max() + m)
            ax.set_ylim(ys.min() - m, ys.max() + m)
        ax.set_aspect("equal")
        ax.set_xlabel("x (%s)" % axis_unit)
        ax.set_ylabel("y (%s)" % axis_unit)
        if pn:
            ax.set_title(pn)
    handles = [Line2D([], [], ls="", marker=style.CLASS_STYLE[c]["marker"],
                      color=style.CLASS_STYLE[c]["color"], ms=style.CLASS_STYLE[c]["ms"] * 0.85,
                      mec="k", mew=0.5, label=c) for c in style.CLASSES if c in seen]
    handles += [Line2D([], [], ls="", marker="o", color=style.coating_color("CAT"), ms=12,
                       label="CAT-coated post")]
    if any(r["label"].lower().startswith("ur") for r in rows) or \
            any(a[0].lower().startswith("ur") for a in active):
        handles.append(Line2D([], [], ls="", marker="o", color=style.coating_color("UR"), ms=12,
                              label="UR-coated post"))
    ttl = title or "state diagram"
    if any(r["cls"] == "oscillatory" and math.isfinite(r["f_mHz"]) for r in rows):
        ttl += "\n(numbers under the red stars: dominant frequency in mHz)"
    fig.suptitle(ttl, fontsize=12)
    fig.tight_layout(rect=(0, 0.1, 1, 0.97 - 0.04 * ttl.count("\n")))
    fig.legend(handles=handles, loc="lower center", ncol=3, frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    return style.save(fig, path), notes


def _active(ax, name, x, y):
    col = style.coating_color(name)
    ax.plot(x, y, "o", color=col, ms=14, mec="k", mew=0.8, zorder=4)
    ax.annotate(name, (x, y), xytext=(0, 10), textcoords="offset points", ha="center",
                va="bottom", fontsize=10, fontweight="bold", color=col, zorder=5)
