#!/usr/bin/python3
"""chemopost_plot.py — draw every figure a chemopost run file allows.

    /usr/bin/python3 driver/plot/chemopost_plot.py RUN.h5 [--out DIR] [--post NAME ...]
            [--transient TIME] [--snapshot NNNNNN] [--summary CLASSES.csv]
    /usr/bin/python3 driver/plot/chemopost_plot.py --sweep SWEEP.csv [--out DIR]
            [--active NAME:X,Y ...] [--chamber LX,LY] [--title TEXT]

(the C driver calls the first form as `chemopost plot RUN.h5`). PNGs are named
after the run-file stem: <stem>_tip_<post>.png, <stem>_traj_<post>.png,
<stem>_diagonal.png, <stem>_means.png, <stem>_array.png; the sweep gives
<csvstem>_state.png. Figures and what they need: driver/plot/README.md.

Output lines (stdout, machine-readable, one per event):
    figure kind=KIND path=PATH [post=NAME]
    frequency post=NAME f_mHz=F df_mHz=DF window_s=T transient_s=S peak_share=Q
    skip kind=KIND [post=NAME] reason="..."
    note ...
Exit status: 0 when the file was read (even if some figures were skipped),
1 when the run file or the CSV is missing, unreadable or not a chemopost
file, 2 on a usage error.
"""
import argparse
import os
import re
import sys

sys.dont_write_bytecode = True  # never write __pycache__ into the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import style  # noqa: E402  (sets the Agg backend first)
import figures  # noqa: E402
import h5read  # noqa: E402
import sweep  # noqa: E402


def _safe(name):
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", name)


def _fmt(v):
    return "nan" if v != v else "%.6g" % v


def _parse_time_arg(s):
    v = h5read.parse_time(s)
    if v is None:
        raise argparse.ArgumentTypeError("'%s' is not a time (e.g. 600, '600 s', '10 min', '1 h')" % s)
    return v


def _parse_active(s):
    m = re.fullmatch(r"\s*([^:]+):\s*([-+0-9.eE]+)\s*,\s*([-+0-9.eE]+)\s*", s)
    if not m:
        raise argparse.ArgumentTypeError("'%s': write NAME:X,Y, e.g. CAT:20,20" % s)
    return m.group(1), float(m.group(2)), float(m.group(3))


def _parse_pair(s):
    try:
        a, b = (float(v) for v in s.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError("'%s': write LX,LY, e.g. 40,40" % s)
    return a, b


def read_summary(path):
    """post -> label from a CSV with columns post (or case) and label."""
    import csv
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(ln for ln in fh if ln.strip() and not ln.startswith("#")))
    out = {}
    for r in rows:
        name = (r.get("post") or r.get("case") or "").strip()
        if name:
            out[name] = (r.get("label") or "").strip()
    return out


def plot_run(args):
    try:
        run = h5read.open_run(args.run)
    except h5read.RunFileError as e:
        print("error: %s" % e, file=sys.stderr)
        return 1
    out = args.out or os.path.dirname(os.path.abspath(args.run))
    os.makedirs(out, exist_ok=True)
    stem = _safe(run.stem)
    n_fig = 0

    def done(kind, path, post=None):
        nonlocal n_fig
        n_fig += 1
        print("figure kind=%s path=%s%s" % (kind, path, "" if post is None else " post=" + post))

    def skip(kind, reason, post=None):
        print('skip kind=%s%s reason="%s"' % (kind, "" if post is None else " post=" + post,
                                              str(reason).replace('"', "'")))

    # the analysis transient: the option wins, then the run's parameters/attributes
    transient, source = run.transient()
    if args.transient is not None:
        transient, source = args.transient, "--transient"
    if transient is None:
        transient, source = 0.0, ("none given (no /parameters transient, no [analysis] "
                                  "transient, no --transient): 0 s")
    print("note transient_s=%s source=\"%s\"" % (_fmt(transient), source))

    summary = None
    if args.summary:
        try:
            summary = read_summary(args.summary)
        except OSError as e:
            print("error: %s: %s" % (args.summary, e), file=sys.stderr)
            return 1

    # which posts: --post, else the passive ones, else all
    if args.post:
        posts = []
        for p in args.post:
            if p not in run.post_names:
                skip("tip", "no post '%s' in the run (posts: %s)" % (p, ", ".join(run.post_names) or "none"), p)
            else:
                posts.append(p)
    else:
        posts = [p for p in run.post_names if run.is_passive(p)] or list(run.post_names)
    if not run.post_names:
        skip("tip", "the run has no posts")

    for p in posts:
        try:
            path, sp, why = figures.fig_tip(run, p, transient,
                                            os.path.join(out, "%s_tip_%s.png" % (stem, _safe(p))))
            done("tip", path, p)
            if sp is None:
                print('frequency post=%s f_mHz=nan df_mHz=nan reason="%s"' % (p, why))
            else:
                print("frequency post=%s f_mHz=%s df_mHz=%s window_s=%s transient_s=%s peak_share=%s"
                      % (p, _fmt(sp.f_peak * 1e3), _fmt(sp.resolution * 1e3), _fmt(sp.t_window),
                         _fmt(sp.i0 * sp.dt), _fmt(sp.peak_share)))
        except figures.Skip as e:
            skip("tip", e, p)
        try:
            done("traj", figures.fig_traj(run, p, os.path.join(out, "%s_traj_%s.png" % (stem, _safe(p))),
                                               transient), p)
        except figures.Skip as e:
            skip("traj", e, p)

    if args.compare:
        try:
            theory = h5read.open_run(args.compare)
        except h5read.RunFileError as e:
            print("error: --compare: %s" % e, file=sys.stderr)
            return 1
        for p in posts:
            try:
                done("compare", figures.fig_compare(
                    run, theory, p, transient,
                    os.path.join(out, "%s_compare_%s.png" % (stem, _safe(p)))), p)
            except figures.Skip as e:
                skip("compare", e, p)
        theory.close()

    for kind, fn in (("diagonal", lambda path: figures.fig_diagonal(run, path, args.snapshot)),
                     ("means", lambda path: figures.fig_means(run, path)),
                     ("array", lambda path: figures.fig_array(run, path, summary, transient))):
        try:
            done(kind, fn(os.path.join(out, "%s_%s.png" % (stem, kind))))
        except figures.Skip as e:
            skip(kind, e)
    if args.sweep:
        rc = plot_sweep(args)
        if rc:
            return rc
    if n_fig == 0:
        print("note nothing to draw from %s" % args.run)
    run.close()
    return 0


def plot_sweep(args):
    try:
        rows, unit = sweep.read_sweep(args.sweep)
    except sweep.SweepError as e:
        print("error: %s" % e, file=sys.stderr)
        return 1
    out = args.out or os.path.dirname(os.path.abspath(args.sweep))
    os.makedirs(out, exist_ok=True)
    stem = _safe(os.path.splitext(os.path.basename(args.sweep))[0])
    path, notes = sweep.fig_state(rows, unit, os.path.join(out, "%s_state.png" % stem),
                                  active=args.active or (), chamber=args.chamber,
                                  title=args.title or "state diagram: %s" % stem)
    for n in notes:
        print("note %s" % n)
    print("figure kind=state path=%s" % path)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="chemopost_plot.py",
        description="Draw the figures of a chemopost run file (HDF5) and/or the state "
                    "diagram of a sweep summary CSV. See driver/plot/README.md.")
    ap.add_argument("run", nargs="?", help="run file RUN.h5")
    ap.add_argument("--out", metavar="DIR", help="folder for the PNGs (default: next to the input)")
    ap.add_argument("--post", metavar="NAME", action="append",
                    help="draw tip and trajectory of this post only (repeatable; default: "
                         "every passive post, or every post if none is passive)")
    ap.add_argument("--transient", metavar="TIME", type=_parse_time_arg,
                    help="skip this long before the spectrum ('600', '10 min'); default: the "
                         "run's /parameters transient or the scenario's [analysis] transient")
    ap.add_argument("--snapshot", metavar="NNNNNN", help="snapshot for the diagonal-plane flow "
                    "(default: the last one with a velocity field)")
    ap.add_argument("--summary", metavar="CSV", help="per-post classes (columns post,label) to "
                    "colour the array top view")
    ap.add_argument("--compare", metavar="THEORY.h5", help="the run file of `chemopost rft` for "
                    "this run: also draw simulation vs theory tip height and trajectory (Fig. 3)")
    ap.add_argument("--sweep", metavar="CSV", help="sweep summary CSV: draw the state diagram")
    ap.add_argument("--active", metavar="NAME:X,Y", type=_parse_active, action="append",
                    help="state diagram: an active post to mark, in the CSV's unit (repeatable)")
    ap.add_argument("--chamber", metavar="LX,LY", type=_parse_pair,
                    help="state diagram: chamber size in the plot unit (mm, or dx for cells)")
    ap.add_argument("--title", help="state diagram title")
    args = ap.parse_args(argv)
    style.setup()
    if args.run is None and args.sweep is None:
        ap.print_usage(sys.stderr)
        print("error: give a run file RUN.h5 and/or --sweep SWEEP.csv", file=sys.stderr)
        return 2
    if args.run is None:
        return plot_sweep(args)
    return plot_run(args)


if __name__ == "__main__":
    sys.exit(main())
