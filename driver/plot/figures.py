"""figures.py — the figures drawn from one chemopost run file.

Each `fig_*` function takes an open `h5read.Run`, writes one PNG and returns
its path (fig_tip also returns the spectrum); it raises `Skip(reason)` when the
run lacks the data the figure needs, so the caller can note it and go on.

    fig_tip       tip height h(t) of one post + its spectrum    (Figs. 1e, 5c)
    fig_traj      tip trajectory, top and side views, by time   (Figs. 1d, 3, 5d)
    fig_diagonal  streamlines on the vertical diagonal plane    (Figs. 1b, 5b)
    fig_means     mean |u| and mean C against time              (ESI Fig. S9)
    fig_array     top view of all posts at the last frame       (Fig. 8)
    fig_compare   simulation vs theory (chemopost rft) tip       (Fig. 3)
"""
import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.lines import Line2D
from mpl_toolkits.axes_grid1 import make_axes_locatable

import style
from spectrum import tip_spectrum
from style import plt

MM = 1e3  # m -> mm


class Skip(Exception):
    """The run has not got what this figure needs; the message says what."""


def _tip_or_skip(run, post):
    tip = run.tip(post)
    if tip is None:
        raise Skip("no tip data for post '%s' (neither /timeseries/post.%s.tip_x/_y/_z "
                   "nor /particles/posts/position)" % (post, post))
    return tip


def _colored_line(ax, x, y, c, cmap, norm, lw=1.6):
    pts = np.column_stack([x, y]).reshape(-1, 1, 2)
    seg = np.concatenate([pts[:-1], pts[1:]], axis=1)
    lc = LineCollection(seg, cmap=cmap, norm=norm, linewidths=lw)
    lc.set_array(0.5 * (c[:-1] + c[1:]))
    ax.add_collection(lc)
    return lc


# ---- 1. tip height and spectrum ------------------------------------------------

def fig_tip(run, post, transient, path):
    """Tip height of `post` against time (left) and the spectrum of the
    detrended, Hann-windowed height after the transient (right), with the
    dominant frequency marked and written in mHz with the resolution 1/T.
    Returns (path, Spectrum, None); when no spectrum can be computed (fewer
    than 8 samples after the transient, non-uniform times) h(t) alone is
    drawn and (path, None, reason) returned."""
    t, xyz, src = _tip_or_skip(run, post)
    h = xyz[:, 2] - run.origin[2]
    why = None
    try:
        sp = tip_spectrum(t - t[0], h, transient or 0.0)
    except ValueError as e:
        sp, why = None, str(e)
    if sp is None:
        # no spectrum (too short, not uniform): draw h(t) and say why
        fs, tu = style.time_scale(t[-1])
        fig, a1 = plt.subplots(figsize=(8.5, 3.8))
        a1.plot(t * fs, h * MM, "-o" if len(t) < 50 else "-", color="tab:blue", ms=3)
        a1.set_xlabel("time t (%s)" % tu)
        a1.set_ylabel("tip height h (mm)")
        a1.set_title("post %s: tip height (no spectrum: %s)" % (post, why), fontsize=10)
        fig.tight_layout()
        return style.save(fig, path), None, why
    fs, tu = style.time_scale(t[-1])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11.5, 3.8),
                                 gridspec_kw={"width_ratios": [2.2, 1]})
    a1.plot(t * fs, h * MM, color="tab:blue", lw=1.3)
    t0 = t[0] + sp.i0 * sp.dt
    if sp.i0 > 0:
        a1.axvspan(t[0] * fs, t0 * fs, color="0.9", zorder=0)
        a1.text(0.5 * (t[0] + t0) * fs, 0.02, "transient", transform=a1.get_xaxis_transform(),
                ha="center", va="bottom", fontsize=9, color="0.35")
    a1.set_xlabel("time t (%s)" % tu)
    a1.set_ylabel("tip height h (mm)")
    a1.set_xlim(t[0] * fs, t[-1] * fs)
    coat = run.coating.get(post, "none")
    a1.set_title("post %s (%s): tip height" % (post, "passive" if run.is_passive(post) else coat))
    fm = sp.f * 1e3
    a2.plot(fm, sp.P * 1e12, color="k", lw=1.2)
    fmax = min(fm[-1], max(4 * sp.f_peak * 1e3, 16 * sp.resolution * 1e3)
               if np.isfinite(sp.f_peak) else fm[-1])
    a2.set_xlim(0, fmax)
    a2.axvspan(0, sp.f_min * 1e3, color="0.9", zorder=0)
    a2.text(0.5 * sp.f_min * 1e3, 0.5, "f < 2/T: not searched", rotation=90, ha="center",
            va="center", transform=a2.get_xaxis_transform(), fontsize=8, color="0.4")
    if np.isfinite(sp.f_peak):
        a2.axvline(sp.f_peak * 1e3, color="tab:red", lw=1, ls="--")
        a2.text(0.97, 0.95, "f = %.3f mHz\n\u0394f = 1/T = %.3f mHz\nperiod %.3g %s"
                % (sp.f_peak * 1e3, sp.resolution * 1e3, (1 / sp.f_peak) * fs, tu),
                transform=a2.transAxes, ha="right", va="top", fontsize=10,
                bbox=dict(boxstyle="round", fc="white", ec="0.7"))
    else:
        a2.text(0.97, 0.95, "no spectral peak\n\u0394f = %.2g mHz" % (sp.resolution * 1e3),
                transform=a2.transAxes, ha="right", va="top", fontsize=10)
    a2.set_xlabel("frequency f (mHz)")
    a2.set_ylabel("power of h (\u00b5m$^2$)")
    a2.set_ylim(bottom=0)
    a2.set_title("spectrum after %.3g %s" % ((sp.i0 * sp.dt) * fs, tu))
    fig.tight_layout()
    return style.save(fig, path), sp, None


# ---- 2. tip trajectory ---------------------------------------------------------

def fig_traj(run, post, path, transient=None):
    """Tip trajectory of `post`: top view (x-y) and side views (x-z, y-z),
    coloured by time from blue (start) to red (end) over the analysis window
    (the transient before it thin grey); the anchor and the post's shape at
    the last frame in grey."""
    t, xyz, src = _tip_or_skip(run, post)
    if not np.all(np.isfinite(xyz)) or len(t) < 2:
        raise Skip("post '%s': tip x, y not known at every sample (%s, no trajectory)" % (post, src))
    p = (xyz - run.origin) * MM
    fs, tu = style.time_scale(t[-1])
    cmap = plt.get_cmap("jet")
    i0 = 0
    if transient:
        i0 = int(np.searchsorted(t - t[0], transient - 1e-9))
        if i0 >= len(t) - 2:
            i0 = 0
    norm = plt.Normalize(t[i0] * fs, t[-1] * fs)
    shape = None
    tr = run.trajectories()
    if tr is not None and post in run.post_names:
        try:
            shape = (tr[1][-1, run.bead_slice(post), :] - run.origin) * MM
            anchor = (tr[1][0, run.bead_slice(post), :][0] - run.origin) * MM
        except Exception:
            shape = None
    fig, axs = plt.subplots(1, 3, figsize=(13, 4.2))
    views = [(0, 1, "top view", "x (mm)", "y (mm)"),
             (0, 2, "side view", "x (mm)", "z (mm)"),
             (1, 2, "side view", "y (mm)", "z (mm)")]
    for ax, (i, j, name, xl, yl) in zip(axs, views):
        if i0 > 0:
            ax.plot(p[:i0 + 1, i], p[:i0 + 1, j], "-", color="0.7", lw=0.9, label="transient")
        lc = _colored_line(ax, p[i0:, i], p[i0:, j], t[i0:] * fs, cmap, norm)
        ax.plot(p[i0, i], p[i0, j], "o", color="b", ms=5, label="start" if i0 == 0 else
                "start of window")
        ax.plot(p[-1, i], p[-1, j], "o", color="r", ms=5, label="end")
        if shape is not None:
            ax.plot(shape[:, i], shape[:, j], "-o", color="0.6", ms=3, lw=1, zorder=0,
                    label="post, last frame")
            ax.plot(anchor[i], anchor[j], "s", color="0.3", ms=5, zorder=0, label="anchor")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title("%s (%s\u2013%s)" % (name, xl[0], yl[0]))
        ax.autoscale_view()
        pad = 0.08 * max(np.ptp(p[:, i]), np.ptp(p[:, j]), 0.05)
        lo_i, hi_i = p[:, i].min(), p[:, i].max()
        lo_j, hi_j = p[:, j].min(), p[:, j].max()
        if shape is not None:
            lo_i, hi_i = min(lo_i, shape[:, i].min()), max(hi_i, shape[:, i].max())
            lo_j, hi_j = min(lo_j, shape[:, j].min()), max(hi_j, shape[:, j].max())
        ax.set_xlim(lo_i - pad, hi_i + pad)
        ax.set_ylim(lo_j - pad, hi_j + pad)
        ax.set_aspect("equal", adjustable="datalim")
    axs[0].legend(loc="best", fontsize=8.5, framealpha=0.8)
    cb = fig.colorbar(lc, ax=list(axs), fraction=0.025, pad=0.02)
    cb.set_label("time (%s)" % tu)
    fig.suptitle("post %s: tip trajectory" % post, y=1.04)
    return style.save(fig, path)


# ---- 2b. simulation vs theory (chemopost rft) --------------------------------

def fig_compare(run, theory, post, transient, path):
    """Fig. 3: the tip of `post` in the simulation `run` and in the theory
    run file `theory` (written by `chemopost rft`): tip height h(t) of both
    overlaid (dominant frequencies in the legend), and the tip trajectories in
    the top (x-y) and side (x-z) views. Raises Skip if either lacks the tip."""
    a = _tip_or_skip(run, post)
    b = theory.tip(post)
    if b is None:
        raise Skip("no tip data for post '%s' in %s" % (post, theory.path))
    fs, tu = style.time_scale(max(a[0][-1], b[0][-1]))
    fig, axs = plt.subplots(1, 3, figsize=(14, 4.0), gridspec_kw={"width_ratios": [2.0, 1, 1]})
    for (t, xyz, _), r, name, col in ((a, run, "simulation", "tab:blue"),
                                      (b, theory, "theory (RFT)", "tab:red")):
        h = xyz[:, 2] - r.origin[2]
        lab = name
        try:
            sp = tip_spectrum(t - t[0], h, transient or 0.0)
            lab += ", f = %.3g mHz" % (sp.f_peak * 1e3) if np.isfinite(sp.f_peak) else ""
        except (ValueError, AttributeError):
            pass
        axs[0].plot(t * fs, h * MM, color=col, lw=1.3, label=lab)
        p = (xyz - r.origin) * MM
        if np.all(np.isfinite(p)):
            axs[1].plot(p[:, 0], p[:, 1], "-", color=col, lw=1.2, label=name)
            axs[1].plot(p[-1, 0], p[-1, 1], "o", color=col, ms=4)
            axs[2].plot(p[:, 0], p[:, 2], "-", color=col, lw=1.2, label=name)
            axs[2].plot(p[-1, 0], p[-1, 2], "o", color=col, ms=4)
    if transient:
        axs[0].axvspan(a[0][0] * fs, (a[0][0] + transient) * fs, color="0.9", zorder=0)
    axs[0].set_xlabel("time t (%s)" % tu)
    axs[0].set_ylabel("tip height h (mm)")
    axs[0].set_title("tip height")
    axs[0].legend(loc="best", fontsize=8.5)
    for ax, (xl, yl, name) in zip(axs[1:], (("x (mm)", "y (mm)", "top view"),
                                             ("x (mm)", "z (mm)", "side view"))):
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title("tip trajectory, %s (end: dot)" % name, fontsize=10)
        ax.set_aspect("equal", adjustable="datalim")
    axs[1].legend(loc="best", fontsize=8.5)
    fig.suptitle("post %s: simulation vs elasto-hydrodynamic theory" % post, y=1.03)
    fig.tight_layout()
    return style.save(fig, path)


# ---- 3. flow on the diagonal plane ---------------------------------------------

def _axis_nodes(n, dx, origin, length):
    """Sample coordinates along one axis: the walls (velocity 0) and the cell
    centres between them."""
    c = origin + (np.arange(n) + 0.5) * dx
    return np.concatenate([[origin], c, [origin + length]])


def _interp3(u, nodes, pts):
    """Trilinear interpolation of u [nz][ny][nx][...] padded with zero wall
    values, at points pts [m][3] (x, y, z); nodes = (xn, yn, zn)."""
    up = np.pad(u, [(1, 1), (1, 1), (1, 1)] + [(0, 0)] * (u.ndim - 3))
    idx = []
    wts = []
    for d, nd in enumerate(nodes):
        q = np.clip(pts[:, d], nd[0], nd[-1])
        i = np.clip(np.searchsorted(nd, q) - 1, 0, len(nd) - 2)
        w = (q - nd[i]) / (nd[i + 1] - nd[i])
        idx.append(i)
        wts.append(w)
    ix, iy, iz = idx
    wx, wy, wz = wts
    out = 0.0
    for dz in (0, 1):
        for dy in (0, 1):
            for dxx in (0, 1):
                w = ((wx if dxx else 1 - wx) * (wy if dy else 1 - wy) * (wz if dz else 1 - wz))
                out = out + w[:, None] * up[iz + dz, iy + dy, ix + dxx].reshape(len(w), -1)
    return out


def fig_diagonal(run, path, snapshot=None):
    """Streamlines of the last (or the given) snapshot's velocity on the
    vertical plane through the chamber diagonal from (0, 0) to (Lx, Ly):
    the velocity is interpolated (trilinear, zero at the walls) onto a
    regular (s, z) grid, projected onto the in-plane directions e_s and e_z,
    and drawn with streamplot coloured by the in-plane speed. Beads of every
    post at that snapshot are projected onto the plane (faint when farther
    than 3 dx from it)."""
    snaps = run.snapshots()
    if not snaps:
        raise Skip("no field snapshots (/fields/NNNNNN)")
    if snapshot is not None:
        names = [s for s in snaps if s[0] == snapshot]
        if not names:
            raise Skip("no snapshot /fields/%s (have %s)" % (snapshot, ", ".join(s for s, _ in snaps)))
        snap, ts = names[0]
    else:
        # the last snapshot that has a velocity field
        have = [s for s in snaps if run.field(s[0], "u") is not None]
        if not have:
            raise Skip("no snapshot has a velocity field u")
        snap, ts = have[-1]
    u = run.field(snap, "u")
    if u is None or u.ndim != 4 or u.shape[3] != 3:
        raise Skip("/fields/%s/u missing or not [nz][ny][nx][3]" % snap)
    nz, ny, nx, _ = u.shape
    if run.dx is None:
        raise Skip("no root attribute dx: cannot place the cells")
    dx = run.dx
    o = run.origin
    size = run.size if run.size is not None else np.array([nx, ny, nz], float) * dx
    nodes = [_axis_nodes(n, dx, o[d], size[d]) for d, n in enumerate((nx, ny, nz))]
    D = float(np.hypot(size[0], size[1]))
    es = np.array([size[0], size[1], 0.0]) / D
    ns = int(np.ceil(D / dx * 3)) + 1
    nzz = int(np.ceil(size[2] / dx * 3)) + 1
    s = np.linspace(0, D, ns)
    z = np.linspace(0, size[2], nzz)
    S, Z = np.meshgrid(s, z)
    pts = np.column_stack([o[0] + S.ravel() * es[0], o[1] + S.ravel() * es[1], o[2] + Z.ravel()])
    U = _interp3(u, nodes, pts)
    us = (U @ es).reshape(S.shape)
    uz = U[:, 2].reshape(S.shape)
    sp = np.hypot(us, uz)
    top = float(np.nanmax(sp)) if sp.size else 0.0
    vscale, vunit = ((1e6, "\u00b5m/s") if top < 1e-3 else (1e3, "mm/s") if top < 1.0 else (1.0, "m/s"))
    sp = sp * vscale
    fig_w = 12.0
    fig_h = max(2.6, fig_w * size[2] / D * 1.25 + 1.2)
    fig, ax = plt.subplots(figsize=(fig_w, fig_h))
    if np.nanmax(sp) > 0:
        strm = ax.streamplot(s * MM, z * MM, us, uz, color=sp, cmap="viridis", density=(3.0, 1.2),
                             linewidth=1.0, arrowsize=0.9)
        cax = make_axes_locatable(ax).append_axes("right", size="1.5%", pad=0.12)
        cb = fig.colorbar(strm.lines, cax=cax)
        cb.set_label("in-plane speed (%s)" % vunit)
    else:
        ax.text(0.5, 0.5, "u = 0 everywhere", transform=ax.transAxes, ha="center")
    bp = run.field(snap, "bead_position")
    handles = []
    if bp is not None and run.post_names:
        for name in run.post_names:
            try:
                sl = run.bead_slice(name)
            except Exception:
                continue
            r = bp[sl] - o
            if len(r) == 0:
                continue
            ps = r[:, 0] * es[0] + r[:, 1] * es[1]
            dist = np.abs(r[:, 0] * es[1] - r[:, 1] * es[0])
            near = dist.min() <= 3 * dx
            col = style.coating_color(run.coating.get(name, "none"))
            ax.plot(ps * MM, r[:, 2] * MM, "-o", color=col, ms=6 if near else 4, lw=2.5 if near else 1,
                    alpha=1.0 if near else 0.35, zorder=5, mec="k" if near else col, mew=0.6)
            if near:
                tipc = style.TIP_COLOR if run.is_passive(name) else col
                ax.plot(ps[-1] * MM, r[-1, 2] * MM, "o", color=tipc, ms=7, mec="k", mew=0.6, zorder=6)
                ax.annotate(name, (ps[-1] * MM, r[-1, 2] * MM), xytext=(5, 4),
                            textcoords="offset points", fontsize=9, zorder=7,
                            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.75))
        kinds = sorted(set(run.coating.values()))
        for k in kinds:
            handles.append(Line2D([], [], color=style.coating_color(k), marker="o", lw=2,
                                  label="passive post" if k.lower() == "none" else "%s post" % k))
        handles.append(Line2D([], [], color="0.6", marker="o", lw=1, alpha=0.4,
                              label="post > 3 \u0394x from the plane"))
    ax.set_xlim(0, D * MM)
    ax.set_ylim(0, size[2] * MM)
    ax.set_aspect("equal")
    ax.set_xlabel("distance along the diagonal s (mm), from (0, 0) to (L$_x$, L$_y$)")
    ax.set_ylabel("height z (mm)")
    fs, tu = style.time_scale(ts if np.isfinite(ts) else 0)
    ax.set_title("flow on the diagonal plane x/L$_x$ = y/L$_y$, snapshot %s, t = %.4g %s"
                 % (snap, ts * fs, tu))
    if handles:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.32 if fig_h < 4 else -0.2),
                  ncol=len(handles), fontsize=9, frameon=False)
    return style.save(fig, path)


# ---- 4. mean speed and mean concentration --------------------------------------

def fig_means(run, path):
    """Mean fluid speed <|u|> (um/s) and mean concentration <C> (mM) of every
    species against time, on two stacked axes (the observables of ESI Fig. S9)."""
    t = run.time()
    if t is None:
        raise Skip("no /timeseries/time")
    u = run.series("u_mean")
    sp = run.species()
    cs = [(s, run.series("C_mean." + s)) for s in sp]
    cs = [(s, c) for s, c in cs if c is not None]
    if u is None and not cs:
        raise Skip("neither /timeseries/u_mean nor /timeseries/C_mean.S")
    fs, tu = style.time_scale(t[-1])
    n = (u is not None) + bool(cs)
    fig, axs = plt.subplots(n, 1, figsize=(8, 2.9 * n + 0.4), sharex=True, squeeze=False)
    axs = axs[:, 0]
    k = 0
    if u is not None:
        v, unit = u
        scale, lab = (1e6, "\u00b5m/s") if unit in ("m/s", "m s^-1") else (1.0, unit)
        m = min(len(t), len(v))
        axs[k].plot(t[:m] * fs, v[:m] * scale, color="tab:blue")
        i = int(np.argmax(v[:m]))
        axs[k].plot(t[i] * fs, v[i] * scale, "v", color="tab:red", ms=7,
                    label="max %.3g %s at t = %.3g %s" % (v[i] * scale, lab, t[i] * fs, tu))
        axs[k].set_ylabel("mean speed <|u|> (%s)" % lab)
        axs[k].set_ylim(bottom=0)
        axs[k].legend(loc="lower right")
        k += 1
    if cs:
        for s, (v, unit) in cs:
            m = min(len(t), len(v))
            axs[k].plot(t[:m] * fs, v[:m], label="<C> %s" % s)
        axs[k].set_ylabel("mean concentration <C> (%s)" % cs[0][1][1])
        axs[k].set_ylim(bottom=0)
        axs[k].legend(loc="lower left")
    axs[-1].set_xlabel("time t (%s)" % tu)
    axs[-1].set_xlim(t[0] * fs, t[-1] * fs)
    axs[0].set_title("%s: chamber means" % run.stem)
    fig.tight_layout()
    return style.save(fig, path)


# ---- 6. the array, top view ----------------------------------------------------

def fig_array(run, path, summary=None, transient=None):
    """Top view of the chamber: every post's shape at the last frame (anchor
    to tip), its tip as a marker, and its tip trajectory after the transient.
    Colours as in Fig. 8: passive green with magenta tips, CAT blue, UR red.
    With `summary` (post name -> class label) the passive tips are drawn with
    the state-diagram marker of their class."""
    tr = run.trajectories()
    if tr is None:
        raise Skip("no /particles/posts/position trajectories")
    if not run.post_names:
        raise Skip("no post names (/particles/posts attribute post_names)")
    tt, pos = tr
    o = run.origin
    size = run.size
    fig, ax = plt.subplots(figsize=(7.2, 7.2 * (size[1] / size[0] if size is not None else 1)))
    if size is not None:
        ax.add_patch(plt.Rectangle((0, 0), size[0] * MM, size[1] * MM, fill=False, ec="k", lw=1.5))
    i0 = 0
    if transient:
        i0 = int(np.searchsorted(tt - tt[0], transient))
        if i0 >= len(tt) - 1:
            i0 = 0
    classes_seen = set()
    coat_seen = set()
    for name in run.post_names:
        try:
            sl = run.bead_slice(name)
        except Exception:
            continue
        r = (pos[:, sl, :] - o) * MM
        coat = run.coating.get(name, "none")
        passive = run.is_passive(name)
        col = style.coating_color(coat)
        coat_seen.add("passive" if passive else coat)
        ax.plot(r[i0:, -1, 0], r[i0:, -1, 1], "-", color="0.45", lw=0.8, zorder=2)
        ax.plot(r[-1, :, 0], r[-1, :, 1], "-", color=col, lw=3, solid_capstyle="round", zorder=3)
        ax.plot(r[0, 0, 0], r[0, 0, 1], "o", color=col, ms=5 if passive else 15, mec="k",
                mew=0.5 if passive else 0.8, zorder=3 if passive else 4)
        cls = style.normalise_class(summary.get(name, "")) if summary else None
        if cls:
            st = style.CLASS_STYLE[cls]
            ax.plot(r[-1, -1, 0], r[-1, -1, 1], st["marker"], color=st["color"], ms=st["ms"],
                    mec="k", mew=0.5, zorder=5)
            classes_seen.add(cls)
        elif not passive:
            pass  # the coating-coloured disc at the anchor is the marker
        else:
            ax.plot(r[-1, -1, 0], r[-1, -1, 1], "o", color=style.TIP_COLOR if passive else col,
                    ms=6, mec="k", mew=0.5, zorder=5)
        if not passive:
            ax.annotate(coat, (r[0, 0, 0], r[0, 0, 1]), xytext=(0, -20), textcoords="offset points",
                        ha="center", fontsize=10, fontweight="bold", color=col, zorder=6)
        if len(run.post_names) <= 30:
            ax.annotate(name, (r[-1, -1, 0], r[-1, -1, 1]), xytext=(5, 4), textcoords="offset points",
                        fontsize=7.5, color="0.2", zorder=6)
    handles = []
    for k in sorted(coat_seen):
        if k == "passive":
            handles.append(Line2D([], [], color=style.PASSIVE_COLOR, lw=3, marker="o", ms=5,
                                  mec="k", mew=0.5, label="passive post (anchor to tip)"))
        else:
            handles.append(Line2D([], [], color=style.coating_color(k), ls="", marker="o", ms=11,
                                  mec="k", mew=0.8, label="%s-coated post" % k))
    if summary:
        for c in style.CLASSES:
            if c in classes_seen:
                st = style.CLASS_STYLE[c]
                handles.append(Line2D([], [], ls="", marker=st["marker"], color=st["color"],
                                      ms=st["ms"] * 0.8, mec="k", mew=0.5, label="tip: " + c))
    else:
        handles.append(Line2D([], [], ls="", marker="o", color=style.TIP_COLOR, mec="k", mew=0.5,
                              label="tip, last frame"))
    handles.append(Line2D([], [], color="0.45", lw=0.8, label="tip trajectory"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=3,
              fontsize=9, frameon=False)
    if size is not None:
        m = 0.03 * size[0] * MM
        ax.set_xlim(-m, size[0] * MM + m)
        ax.set_ylim(-m, size[1] * MM + m)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    fs, tu = style.time_scale(tt[-1])
    ax.set_title("%s: top view at t = %.4g %s" % (run.stem, tt[-1] * fs, tu))
    return style.save(fig, path)
