#!/usr/bin/python3
"""check_layout.py RUN.h5 — open the run file written by test_output with h5py
and check the layout exactly as driver/README.md and H5MD 1.1 name it; then
check that every HDF5 reference in the .xmf next to it resolves to a dataset
of the shape the XDMF says. Prints PASS/FAIL lines; exit 1 on any failure."""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

failed = 0
passed = 0


def check(cond, what):
    global failed, passed
    print(("PASS  " if cond else "FAIL  ") + what)
    if cond:
        passed += 1
    else:
        failed += 1


path = sys.argv[1]
f = h5py.File(path, "r")

# root attributes
for a in ("chemopost_version", "precision", "threads", "created", "hdf5_version",
          "scenario", "scenario_source", "cells", "dx", "origin", "size"):
    check(a in f.attrs, "root attribute %s" % a)
check(f.attrs["scenario"].startswith("[domain]"), "scenario text stored verbatim")
check(f.attrs["precision"] in ("double", "float"), "precision attribute")
check(list(f.attrs["cells"]) == [6, 5, 4], "cells = nx ny nz")

# parameters
p = f["parameters"].attrs
check(p["tau"] == 1.0 and p["tau.unit"] == "1" and p["tau.description"] == "BGK relaxation time",
      "parameters: value, .unit, .description")
check(abs(p["D_lattice.H2O2"] - 0.0234) < 1e-15, "dotted parameter name")

# time series
ts = f["timeseries"]
cols = list(ts.attrs["columns"])
check(cols == ["time", "post.passive.tip_z", "u_mean", "C_mean.H2O2", "N_total.H2O2"],
      "columns attribute in declared order")
check(all(ts[c].shape == (6,) and ts[c].dtype == np.float64 for c in cols), "6 rows of float64 each")
check(ts["time"].maxshape == (None,) and ts["time"].chunks is not None, "extendible and chunked")
check(np.array_equal(ts["time"][:], 10.0 * np.arange(6)), "time values")
check(ts["u_mean"].attrs["unit"] == "m/s" and ts["C_mean.H2O2"].attrs["unit"] == "mM",
      "units as attributes")

# fields: /fields/NNNNNN are external links to the snapshot files run.fields/NNNNNN.h5
fl = f["fields"]
check(sorted(fl.keys()) == ["000000", "000001"], "two snapshot groups")
links = {k: fl.get(k, getlink=True) for k in fl}
check(all(isinstance(l, h5py.ExternalLink) and l.filename == "run.fields/%s.h5" % k
          and l.path == "/fields/%s" % k for k, l in links.items()),
      "/fields/NNNNNN: external links to run.fields/NNNNNN.h5:/fields/NNNNNN (relative)")
sdir = os.path.join(os.path.dirname(path), "run.fields")
check(sorted(os.listdir(sdir)) == ["000000.h5", "000001.h5"], "run.fields/ holds the two snapshot files only")
with h5py.File(os.path.join(sdir, "000001.h5"), "r") as sf:
    check(sf.attrs["run_file"] == "run.h5" and sf.attrs["snapshot"] == 1
          and list(sf["fields"].keys()) == ["000001"],
          "snapshot file: root attributes run_file, snapshot; the group /fields/000001")
    g = sf["fields/000001"]
    check(g.attrs["time"] == 30.0 and sorted(g.keys()) == ["C.H2O2", "bead_position", "rho", "u"],
          "snapshot file: its group holds time and the datasets")
s1 = fl["000001"]
check(s1.attrs["time"] == 30.0 and s1.attrs["step"] == 300, "snapshot time and step")
u = s1["u"]
check(u.shape == (4, 5, 6, 3) and u.dtype == np.float64, "u is [nz][ny][nx][3] float64")
z, y, x = np.meshgrid(np.arange(4), np.arange(5), np.arange(6), indexing="ij")
check(np.array_equal(u[..., 0], x + 0.1) and np.array_equal(u[..., 1], y)
      and np.array_equal(u[..., 2], z), "u components at [z][y][x], x fastest")
C = s1["C.H2O2"]
check(C.shape == (4, 5, 6) and C.dtype == np.float32, "C is [nz][ny][nx] float32 as given")
check(np.array_equal(C[...], (50 - x - 10 * y - 100 * z).astype(np.float32)), "C values")
check(s1["rho"].attrs["unit"] == "kg/m^3" and u.attrs["unit"] == "m/s", "field units")
check(s1["bead_position"].shape == (9, 3), "bead positions in the snapshot")

# H5MD 1.1
h = f["h5md"]
check(list(h.attrs["version"]) == [1, 1], "h5md version = [1, 1]")
check(h["author"].attrs["name"] == "test_output", "h5md/author name")
check(h["creator"].attrs["name"] == "chemopost" and "version" in h["creator"].attrs,
      "h5md/creator name and version")
g = f["particles/posts"]
box = g["box"]
check(box.attrs["dimension"] == 3, "box dimension = 3")
check(list(box.attrs["boundary"]) == ["none", "none", "none"], "box boundary none x3")
check(np.allclose(box["edges"][:], [6e-4, 5e-4, 4e-4]), "box edges = chamber size")
pos = g["position"]
check(set(pos.keys()) == {"step", "time", "value"}, "position has step, time, value")
check(pos["value"].shape == (6, 9, 3) and pos["value"].maxshape == (None, 9, 3),
      "position/value [frames][N][3], extendible")
check(pos["step"].shape == (6,) and pos["step"].dtype.kind == "i"
      and pos["step"].maxshape == (None,), "position/step integer, extendible")
check(pos["time"].shape == (6,) and pos["time"].maxshape == (None,), "position/time extendible")
check(np.array_equal(pos["step"][:], 100 * np.arange(6)), "step values")
check(pos["value"].attrs["unit"] == "m" and pos["time"].attrs["unit"] == "s", "units")
check(np.allclose(pos["value"][5, :, 0], [2e-4 + 5e-6] * 5 + [4e-4 + 5e-6] * 4), "bead x values")
check(list(g["species"][:]) == [0] * 5 + [1] * 4, "species = post index")
check(list(g["id"][:]) == list(range(9)), "id = bead index")
check(g["radius"].shape == (9,), "radius per bead")
check(list(g.attrs["post_names"]) == ["passive", "CAT"], "post names")

# XDMF: well-formed, every HDF reference resolves with the stated shape
xmf = os.path.splitext(path)[0] + ".xmf"
root = ET.parse(xmf).getroot()
check(root.tag == "Xdmf", "XDMF parses")
tgrid = root.find("Domain/Grid")
check(tgrid.get("CollectionType") == "Temporal" and len(tgrid.findall("Grid")) == 2,
      "temporal collection of 2 snapshots")
times = [float(gr.find("Time").get("Value")) for gr in tgrid.findall("Grid")]
check(times == [0.0, 30.0], "snapshot times")
ok = True
n_refs = 0
for item in root.iter("DataItem"):
    if item.get("Format") != "HDF":
        continue
    n_refs += 1
    fname, dset = item.text.strip().split(":")
    dims = tuple(int(d) for d in item.get("Dimensions").split())
    h5 = h5py.File(os.path.join(os.path.dirname(xmf), fname), "r")
    if dset not in h5 or h5[dset].shape != dims:
        print("  bad reference", item.text, dims)
        ok = False
    elif item.get("Precision") and int(item.get("Precision")) != h5[dset].dtype.itemsize:
        print("  bad precision", item.text)
        ok = False
check(ok and n_refs > 0, "all %d HDF references resolve with matching shape and precision" % n_refs)
snap = tgrid.findall("Grid")[1]
fluid = snap.find("Grid[@Name='fluid']")
check(fluid.find("Topology").get("TopologyType") == "3DCoRectMesh"
      and fluid.find("Topology").get("Dimensions") == "4 5 6", "3DCoRectMesh nz ny nx")
origin = [float(v) for v in fluid.find("Geometry/DataItem").text.split()]
check(np.allclose(origin, [0.5e-4] * 3), "origin at the first cell centre (z y x)")
posts = [gr for gr in snap.findall("Grid") if gr.get("Name") != "fluid"]
check([gr.get("Name") for gr in posts] == ["passive", "CAT"], "one polyline grid per post")
check(all(gr.find("Topology").get("TopologyType") == "Polyline" for gr in posts), "Polyline topology")
check(posts[1].find("Topology").get("NodesPerElement") == "4", "second post has 4 nodes")
check(all(gr.find("Attribute[@Name='radius']") is not None for gr in posts), "radius per point")
hs = posts[1].find("Geometry/DataItem/DataItem").text.split()
check(hs == ["5", "0", "1", "1", "4", "3"], "hyperslab of the second post: start 5, count 4")

print("%d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
