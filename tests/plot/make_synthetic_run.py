#!/usr/bin/python3
"""make_synthetic_run.py OUT.h5 [--sweep SWEEP.csv] [--summary SUMMARY.csv]
                          [--no-fields] [--f-mHz F]

Write a small synthetic chemopost run file in exactly the layout of
driver/README.md ("The run file"), with h5py, for the plot tests:

- chamber 4 x 4 x 1 mm, dx = 100 um (40 x 40 x 10 cells), origin 0;
- four posts of 5 beads: "active" (CAT, centre), "ur" (UR), "passive" (near
  a corner, tip height oscillating at F mHz, default 1.2, after a decaying
  transient, tip going round a closed ellipse), "side" (passive, near a side
  wall, oscillating at 0.8 mHz);
- 2 h of time series every 10 s: time, post.P.tip_x/_y/_z, u_mean,
  C_mean.H2O2, N_total.H2O2; the scenario text carries
  [analysis] transient = 10 min (not /parameters: the plot must read the text);
- 3 snapshots /fields/00000{0,1,2} with a swirl flow (two rolls on the
  diagonal plane meeting above the centre), rho, C.H2O2, bead_position;
- H5MD /h5md and /particles/posts (position/value, step, time, species, id,
  radius, box).
--sweep writes a state-diagram CSV of the Fig. 2 grid (24 sites, cells) in
the columns driver/plot/README.md defines; --summary a per-post class CSV.
Prints the true frequency as `synthetic post=passive f_mHz=F`.
"""
import argparse
import math

import h5py
import numpy as np

SCENARIO = """; synthetic scene for tests/plot
[domain]
size = 4 mm x 4 mm x 1 mm
dx = 100 um
boundary = walls walls walls

[species H2O2]
D = 1.4e-9 m^2/s
beta = 2.0e-4 1/mM
C0 = 50 mM

[enzyme CAT]
reactant = H2O2
r_m = 1e-10 mol/s
K_M = 37.5 mM

[enzyme UR]
reactant = H2O2
r_m = 1e-10 mol/s
K_M = 37.5 mM

[post active]
x = 2 mm
y = 2 mm
kappa_b = 0.057 pN mm^2
coating = CAT

[post ur]
x = 1 mm
y = 1 mm
kappa_b = 0.057 pN mm^2
coating = UR   ; urease

[post passive]
x = 3.3333 mm
y = 3.3333 mm
kappa_b = 0.057 pN mm^2
coating = none

[post side]
x = 3.7 mm
y = 2.0 mm
kappa_b = 0.057 pN mm^2

[run]
duration = 2 h
output_interval = 10 s
snapshot_interval = 40 min

[analysis]
transient = 10 min ; skip the start-up
"""

DX = 1e-4
CELLS = (40, 40, 10)
SIZE = tuple(c * DX for c in CELLS)
L = 8 * DX
NB = 5
POSTS = [("active", 2e-3, 2e-3), ("ur", 1e-3, 1e-3), ("passive", 3.3333e-3, 3.3333e-3),
         ("side", 3.7e-3, 2.0e-3)]


def vstr(v):
    """variable-length UTF-8 strings, as driver/output.c writes them"""
    return np.array(v, dtype=h5py.string_dtype("utf-8"))


def tips(t, f_pass):
    """tip positions [len(t)][3] per post"""
    out = {}
    tr = 600.0
    for name, x0, y0 in POSTS:
        if name in ("active", "ur"):
            b = np.full_like(t, 0.0)
            out[name] = np.column_stack([x0 + b, y0 + b, np.full_like(t, 0.9 * L)])
            continue
        f = f_pass * 1e-3 if name == "passive" else 0.8e-3
        ph = 2 * np.pi * f * t
        ramp = 1 - np.exp(-t / tr)
        # bent away from the centre, plus a closed elliptic swing (counterclockwise)
        d = np.array([x0 - 2e-3, y0 - 2e-3])
        d /= np.linalg.norm(d)
        n = np.array([-d[1], d[0]])
        bend = 0.35 * L * ramp
        ax, an = 0.12 * L * ramp, 0.06 * L * ramp
        lat = (bend + ax * np.cos(ph))[:, None] * d + (an * np.sin(ph))[:, None] * n
        h = 0.72 * L - 0.10 * L * ramp + 0.05 * L * ramp * np.sin(ph) \
            + 0.04 * L * np.exp(-t / 300.0) * np.cos(2 * np.pi * t / 250.0)
        out[name] = np.column_stack([x0 + lat[:, 0], y0 + lat[:, 1], h])
    return out


def beads_of(tipx, x0, y0):
    """NB beads from the anchor (x0, y0, dx) to the tip, on a quadratic bend"""
    s = np.linspace(0, 1, NB)
    a = np.array([x0, y0, DX])
    p = np.column_stack([a[0] + s * s * (tipx[0] - a[0]), a[1] + s * s * (tipx[1] - a[1]),
                         a[2] + s * (tipx[2] - a[2])])
    return p


def swirl(amp):
    """u [nz][ny][nx][3]: stream function psi = amp sin(2 pi s/D) sin(pi z/H)
    on each vertical plane through the diagonal direction (s = (x + y)/sqrt 2)"""
    nx, ny, nz = CELLS
    x = (np.arange(nx) + 0.5) * DX
    y = (np.arange(ny) + 0.5) * DX
    z = (np.arange(nz) + 0.5) * DX
    Z, Y, X = np.meshgrid(z, y, x, indexing="ij")
    D = math.hypot(SIZE[0], SIZE[1])
    H = SIZE[2]
    s = (X + Y) / math.sqrt(2)
    us = amp * (math.pi / H) * np.sin(2 * np.pi * s / D) * np.cos(np.pi * Z / H)
    uz = -amp * (2 * math.pi / D) * np.cos(2 * np.pi * s / D) * np.sin(np.pi * Z / H)
    # normalise so the largest in-plane speed is amp [m/s]
    k = 1.0 / max(np.abs(us).max(), np.abs(uz).max())
    u = np.stack([us / math.sqrt(2), us / math.sqrt(2), uz], axis=-1) * k * amp
    return u


def write(path, f_pass=1.2, fields=True):
    t = np.arange(0, 7200.0 + 1e-9, 10.0)
    tp = tips(t, f_pass)
    umean = 5e-6 * (t / 360.0) * np.exp(1 - t / 360.0) * 0.3 + 3.5e-6 * (1 - np.exp(-t / 360.0))
    cmean = 50.0 * np.exp(-t * math.log(2) / (4 * 3600.0))
    vol = SIZE[0] * SIZE[1] * SIZE[2]
    with h5py.File(path, "w") as f:
        a = f.attrs
        a["chemopost_version"] = vstr("0.0.0-synthetic")
        a["precision"] = vstr("double")
        a["threads"] = np.int64(1)
        a["created"] = vstr("2024-01-01T00:00:00Z")
        a["hdf5_version"] = vstr(".".join(str(v) for v in h5py.version.hdf5_version_tuple))
        a["scenario"] = vstr(SCENARIO)
        a["scenario_source"] = vstr("tests/plot/make_synthetic_run.py")
        a.create("cells", np.array(CELLS, np.int32))
        a["dx"] = np.float64(DX)
        a["origin"] = np.zeros(3)
        a["size"] = np.array(SIZE)
        p = f.create_group("parameters")
        for name, v, unit, about in (("tau", 1.001, "1", "BGK relaxation time"),
                                     ("dt", 1.67e-3, "s", "time step"),
                                     ("dx", DX, "m", "cell size"),
                                     ("posts", 4.0, "1", "number of posts (0: no IB)")):
            p.attrs[name] = np.float64(v)
            p.attrs[name + ".unit"] = vstr(unit)
            p.attrs[name + ".description"] = vstr(about)
        ts = f.create_group("timeseries")
        cols = [("time", t, "s", "time")]
        for name, _, _ in POSTS:
            for c, k in zip("xyz", range(3)):
                cols.append(("post.%s.tip_%s" % (name, c), tp[name][:, k], "m",
                             "tip %s of post %s" % (c, name)))
        cols += [("u_mean", umean, "m/s", "mean fluid speed"),
                 ("C_mean.H2O2", cmean, "mM", "mean concentration of H2O2"),
                 ("N_total.H2O2", cmean * vol, "mol", "total amount of H2O2")]
        ts.attrs["columns"] = vstr([c[0] for c in cols])
        for i, (name, v, unit, about) in enumerate(cols):
            d = ts.create_dataset(name, data=np.asarray(v, np.float64), maxshape=(None,), chunks=(512,))
            d.attrs["unit"] = vstr(unit)
            d.attrs["description"] = vstr(about)
            d.attrs["column"] = np.int64(i)
        nbt = NB * len(POSTS)

        def allbeads(k):
            return np.concatenate([beads_of(tp[n][k], x0, y0) for n, x0, y0 in POSTS])

        if fields:
            fl = f.create_group("fields")
            nx, ny, nz = CELLS
            for si, ti in enumerate((0.0, 2400.0, 4800.0)):
                g = fl.create_group("%06d" % si)
                g.attrs["time"] = np.float64(ti)
                g.attrs["time_unit"] = vstr("s")
                g.attrs["step"] = np.int64(round(ti / 1.67e-3))
                u = swirl(5e-6 * (0.2 + si))
                d = g.create_dataset("u", data=u.astype(np.float32))
                d.attrs["unit"] = vstr("m/s")
                d = g.create_dataset("rho", data=np.full((nz, ny, nx), 1000.0, np.float32))
                d.attrs["unit"] = vstr("kg/m^3")
                d = g.create_dataset("C.H2O2", data=np.full((nz, ny, nx), cmean[int(ti / 10)], np.float32))
                d.attrs["unit"] = vstr("mM")
                d = g.create_dataset("bead_position", data=allbeads(int(ti / 10)))
                d.attrs["unit"] = vstr("m")
        h = f.create_group("h5md")
        h.attrs.create("version", np.array([1, 1], np.int32))
        h.create_group("author").attrs["name"] = vstr("make_synthetic_run")
        c = h.create_group("creator")
        c.attrs["name"] = vstr("chemopost")
        c.attrs["version"] = vstr("0.0.0-synthetic")
        g = f.create_group("particles/posts")
        g.attrs["post_names"] = vstr([n for n, _, _ in POSTS])
        g.attrs.create("beads_per_post", np.array([NB] * len(POSTS), np.int32))
        b = g.create_group("box")
        b.attrs.create("dimension", np.int32(3))
        b.attrs["boundary"] = vstr(["none"] * 3)
        b.create_dataset("edges", data=np.array(SIZE))
        g.create_dataset("species", data=np.repeat(np.arange(len(POSTS), dtype=np.int32), NB))
        g.create_dataset("id", data=np.arange(nbt, dtype=np.int64))
        r = g.create_dataset("radius", data=np.full(nbt, 1.3 * DX))
        r.attrs["unit"] = vstr("m")
        pos = g.create_group("position")
        frames = np.arange(0, len(t), 3)  # every 30 s
        val = np.stack([allbeads(k) for k in frames])
        d = pos.create_dataset("value", data=val, maxshape=(None, nbt, 3), chunks=(16, nbt, 3))
        d.attrs["unit"] = vstr("m")
        pos.create_dataset("step", data=np.round(t[frames] / 1.67e-3).astype(np.int64),
                           maxshape=(None,), chunks=(512,))
        d = pos.create_dataset("time", data=t[frames], maxshape=(None,), chunks=(512,))
        d.attrs["unit"] = vstr("s")


def write_sweep(path):
    """The Fig. 2 grid: sites (20 + n1 d, 20 + n2 d) cells, d = 40/9, n in 0..4,
    (n1, n2) != (0, 0); classes by a made-up rule with the paper's pattern
    (stable on the symmetry lines and far on the diagonal, oscillatory near
    the side walls, highly damped nearer the centre)."""
    d = 40.0 / 9.0
    lines = ["# synthetic sweep for tests/plot", "case,x,y,label,frequency_mHz,unit",
             "centre,20,20,CAT,,cells"]
    for n1 in range(5):
        for n2 in range(5):
            if (n1, n2) == (0, 0):
                continue
            if n1 == 0 or n2 == 0 or (n1 == n2 and n1 >= 3):
                lab, fr = "stable", ""
            elif max(n1, n2) == 4:
                lab, fr = "oscillatory", "%.3f" % (1.1 + 0.03 * min(n1, n2))
            elif max(n1, n2) == 3:
                lab, fr = ("damped" if n1 != n2 else "stable"), ""
            elif n1 == n2 == 1:
                lab, fr = "unstable", ""
            else:
                lab, fr = "highly_damped", ""
            lines.append("n1=%d_n2=%d,%.4f,%.4f,%s,%s,cells" % (n1, n2, 20 + n1 * d, 20 + n2 * d, lab, fr))
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def write_summary(path):
    with open(path, "w") as fh:
        fh.write("post,label,frequency_mHz\npassive,oscillatory,1.2\nside,damped,0.8\n"
                 "active,stable,\nur,stable,\n")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--sweep")
    ap.add_argument("--summary")
    ap.add_argument("--no-fields", action="store_true")
    ap.add_argument("--f-mHz", type=float, default=1.2)
    a = ap.parse_args()
    write(a.out, a.f_mHz, not a.no_fields)
    if a.sweep:
        write_sweep(a.sweep)
    if a.summary:
        write_summary(a.summary)
    print("synthetic post=passive f_mHz=%.6g" % a.f_mHz)
    print("synthetic post=side f_mHz=0.8")
