#!/usr/bin/python3
"""summarise_runs.py RUN.h5 [RUN.h5 ...] > SUMMARY.csv

One CSV row per run file and analysed post: the class and the metrics that
`chemopost run` wrote as /analysis/NAME attributes (driver/CLASSIFY.md), so
that single runs (Figs. 4, 5, 6, 8) can be tabled like a sweep's summary.
A run file without /analysis is listed on stderr and skipped; a file that is
not readable HDF5 gives exit status 1.
"""
import os
import sys

import h5py

# the last seven are what the end-state rules read (issue 18): with them a
# table can be re-judged by tests/analysis/analysis_reclassify
KEYS = ["label", "rule", "f_mHz", "resolution_mHz", "peak_share", "n_extrema",
        "decay_ratio", "amp_max", "h_end", "wall_gap_end", "drift_end", "bend_end",
        "n_swings", "t_onset_s", "amp_tail", "sustain", "growth_tail", "decay_cycle",
        "peak_share_window"]


def fmt(v):
    if isinstance(v, bytes):
        return v.decode()
    if hasattr(v, "dtype") and v.dtype.kind == "f" or isinstance(v, float):
        return "%.6g" % float(v)
    return str(v)


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        sys.stderr.write(__doc__)
        return 2
    print("run,post," + ",".join(KEYS))
    for path in argv:
        try:
            h = h5py.File(path, "r")
        except OSError as e:
            sys.stderr.write("summarise_runs: %s: cannot read (%s)\n" % (path, e))
            return 1
        with h:
            if "analysis" not in h:
                sys.stderr.write("summarise_runs: %s: no /analysis (run not finished?)\n" % path)
                continue
            stem = os.path.splitext(os.path.basename(path))[0]
            for post in h["analysis"]:
                a = h["analysis"][post].attrs
                print(stem + "," + post + "," + ",".join(fmt(a[k]) if k in a else "" for k in KEYS))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
