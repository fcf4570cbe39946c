#!/usr/bin/python3
"""sim_map_csv.py — the coupled model's classes as the oscillation map's --sim CSV.

    /usr/bin/python3 scripts/sim_map_csv.py OUT.csv [--run RUN.h5:KAPPA:N1:N2 ...]
                     [--sweep SUMMARY.csv:KAPPA ...] [--post NAME]

Writes OUT.csv with the columns scripts/oscillation_screen.py --sim reads
(kappa_b_pNmm2, n1, n2, class, f_mHz) plus rule and source, one row per case:
  --run    a chemopost run file of one passive post at Fig. 2A site (N1, N2) with
           kappa_b = KAPPA pN mm^2: its /analysis/NAME attributes label, rule, f_mHz
           (what `chemopost run` wrote; the class is not recomputed here);
  --sweep  a chemopost sweep's summary.csv whose cases are sites (n1, n2 columns) at
           kappa_b = KAPPA: the row of the moved post (the sweep's [sweep] post).
f_mHz is written only for the oscillatory class (NaN otherwise), as the map marks
frequencies of oscillating cases only. Debian's /usr/bin/python3 with h5py.
"""
import argparse
import csv
import math
import sys

import h5py


def from_run(spec, post):
    path, kappa, n1, n2 = spec.rsplit(":", 3)
    with h5py.File(path, "r") as f:
        if f"analysis/{post}" not in f:
            sys.exit(f"sim_map_csv: {path}: no /analysis/{post} (was the run finished?)")
        a = f[f"analysis/{post}"].attrs
        label = a["label"].decode() if isinstance(a["label"], bytes) else str(a["label"])
        rule = a.get("rule", b"")
        rule = rule.decode() if isinstance(rule, bytes) else str(rule)
        f_mhz = float(a.get("f_mHz", math.nan))
    return row(float(kappa), int(n1), int(n2), label, rule, f_mhz, path)


def from_sweep(spec):
    path, kappa = spec.rsplit(":", 1)
    out = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if not r.get("n1") or not r.get("n2"):  # the active posts' rows have no site
                continue
            fv = r.get("f_mHz", r.get("frequency_mHz"))
            f_mhz = float(fv) if fv not in (None, "", "nan") else math.nan
            out.append(row(float(kappa), int(float(r["n1"])), int(float(r["n2"])), r["label"],
                           r.get("rule", ""), f_mhz, f"{path}:{r.get('case', '')}"))
    return out


def row(kappa, n1, n2, label, rule, f_mhz, source):
    return {"kappa_b_pNmm2": f"{kappa:.6g}", "n1": n1, "n2": n2, "class": label,
            "f_mHz": f"{f_mhz:.4f}" if label == "oscillatory" and math.isfinite(f_mhz) else "nan",
            "rule": rule, "source": source}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--run", action="append", default=[])
    ap.add_argument("--sweep", action="append", default=[])
    ap.add_argument("--post", default="passive")
    a = ap.parse_args()
    rows = [from_run(s, a.post) for s in a.run]
    for s in a.sweep:
        rows += from_sweep(s)
    rows.sort(key=lambda r: (float(r["kappa_b_pNmm2"]), r["n1"], r["n2"]))
    with open(a.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else ["kappa_b_pNmm2"])
        w.writeheader()
        w.writerows(rows)
    print(f"sim_map_csv: {len(rows)} cases -> {a.out}")


if __name__ == "__main__":
    main()
