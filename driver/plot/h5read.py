"""h5read.py — read a chemopost run file (HDF5) for the figure scripts.

The layout is the one driver/README.md documents ("The run file"):

    /                      attrs chemopost_version, scenario (INI text), cells [3],
                           dx [m], origin [3, m], size [3, m], ...
    /parameters            attrs NAME (float64), NAME.unit, NAME.description
    /timeseries/NAME       float64 [rows], attrs unit, description, column;
                           group attr columns (names in declared order);
                           e.g. time [s], post.P.tip_x/_y/_z [m], u_mean [m/s],
                           C_mean.S [mM]
    /fields/NNNNNN         external link to PREFIX.fields/NNNNNN.h5:/fields/NNNNNN
                           (the snapshot file; h5py follows it): attrs time [s],
                           step; datasets u [nz][ny][nx][3], rho, C.S
                           [nz][ny][nx], bead_position [beads][3]
    /particles/posts/      attrs post_names, beads_per_post; position/value
                           [frames][beads][3], position/time [frames]

Every reader here returns None (never raises) when a dataset is missing, so
that a figure can be skipped with a note; `open_run` raises `RunFileError`
with a clear message when the file is unreadable or not a chemopost run file.
Only numpy and h5py are used (Debian's python3-h5py, python3-numpy).
"""
import os
import re

import h5py
import numpy as np

__all__ = ["RunFileError", "Run", "open_run", "parse_ini", "parse_time"]


class RunFileError(Exception):
    """The file cannot be read or is not a chemopost run file."""


def _s(v):
    """An HDF5 string attribute (bytes, str or numpy scalar) as str."""
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray) and v.shape == ():
        return _s(v[()])
    return str(v)


def _strs(v):
    """An HDF5 string-array attribute as a list of str."""
    if v is None:
        return []
    if isinstance(v, (str, bytes)):
        return [_s(v)]
    return [_s(x) for x in np.atleast_1d(v)]


# ---- the scenario text ---------------------------------------------------------

def parse_ini(text):
    """Parse the scenario INI text stored in the root attribute `scenario`.

    Returns a list of (section, key, value) in file order; section is the
    header without brackets ("post passive", "analysis"). Comments (';' or
    '#' at the start of a line, ' ;' or ' #' after a value) are removed.
    """
    out = []
    sec = ""
    for raw in (text or "").splitlines():
        line = raw.strip()
        if not line or line[0] in ";#":
            continue
        if line.startswith("[") and "]" in line:
            sec = " ".join(line[1:line.index("]")].split())
            continue
        if "=" not in line:
            continue
        k, v = line.split("=", 1)
        v = re.split(r"\s[;#]", v, maxsplit=1)[0]
        out.append((sec, k.strip(), v.strip()))
    return out


_TIME_UNITS = {"s": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0}


def parse_time(text):
    """'10 min' -> 600.0 (s). Units s, ms, min, h; a bare number is seconds.
    Returns None if the text is not a time."""
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([a-z]*)\s*", text or "")
    if not m:
        return None
    try:
        v = float(m.group(1))
    except ValueError:
        return None
    unit = m.group(2) or "s"
    if unit not in _TIME_UNITS:
        return None
    return v * _TIME_UNITS[unit]


# ---- the run -------------------------------------------------------------------

class Run:
    """A chemopost run file opened read-only. Use `open_run(path)`."""

    def __init__(self, path, f):
        self.path = path
        self.f = f
        self.stem = os.path.splitext(os.path.basename(path))[0]
        a = f.attrs
        self.scenario = _s(a["scenario"]) if "scenario" in a else ""
        self.ini = parse_ini(self.scenario)
        self.dx = float(a["dx"]) if "dx" in a else None
        self.cells = [int(c) for c in a["cells"]] if "cells" in a else None
        self.origin = np.array(a["origin"], float) if "origin" in a else np.zeros(3)
        if "size" in a:
            self.size = np.array(a["size"], float)
        elif self.cells is not None and self.dx is not None:
            self.size = np.array(self.cells, float) * self.dx
        else:
            self.size = None
        g = f.get("particles/posts")
        self.post_names = _strs(g.attrs.get("post_names")) if g is not None else []
        self.beads_per_post = ([int(b) for b in np.atleast_1d(g.attrs["beads_per_post"])]
                               if g is not None and "beads_per_post" in g.attrs else [])
        if not self.post_names:
            # no H5MD group: take the posts from the time-series names
            seen = []
            for c in self.timeseries_names():
                m = re.fullmatch(r"post\.(.+)\.tip_z", c)
                if m and m.group(1) not in seen:
                    seen.append(m.group(1))
            self.post_names = seen
        self.coating = self._coatings()

    def close(self):
        for sf in getattr(self, "_files", []):
            sf.close()
        self._files, self._groups = [], {}
        self.f.close()

    # -- scenario lookups
    def ini_get(self, section, key):
        """Last value of key in [section] of the scenario text, or None."""
        v = None
        for s, k, val in self.ini:
            if s == section and k == key:
                v = val
        return v

    def _coatings(self):
        """post name -> enzyme name or 'none', from (in order of preference) an
        attribute `post_coatings` on /particles/posts, or the scenario text:
        [post NAME] coating, [array NAME] coating and override.I.J.coating for
        the posts NAME.I.J. Unknown: 'none'."""
        g = self.f.get("particles/posts")
        if g is not None and "post_coatings" in g.attrs:
            c = _strs(g.attrs["post_coatings"])
            if len(c) == len(self.post_names):
                return dict(zip(self.post_names, c))
        out = {n: "none" for n in self.post_names}
        arrays = {}
        for s, k, v in self.ini:
            if s.startswith("post ") and k == "coating":
                out[s[5:].strip()] = v
            elif s.startswith("array "):
                name = s[6:].strip()
                arrays.setdefault(name, {"default": "none", "over": {}})
                if k == "coating":
                    arrays[name]["default"] = v
                m = re.fullmatch(r"override\.(\d+)\.(\d+)\.coating", k)
                if m:
                    arrays[name]["over"][(m.group(1), m.group(2))] = v
        for n in self.post_names:
            for name, a in arrays.items():
                m = re.fullmatch(re.escape(name) + r"\.(\d+)\.(\d+)", n)
                if m:
                    out[n] = a["over"].get((m.group(1), m.group(2)), a["default"])
        return {n: out.get(n, "none") for n in self.post_names}

    def is_passive(self, name):
        return self.coating.get(name, "none").lower() in ("none", "", "passive")

    # -- parameters and the analysis transient
    def parameter(self, name):
        g = self.f.get("parameters")
        if g is None or name not in g.attrs:
            return None
        return float(g.attrs[name])

    def transient(self):
        """(seconds, source) of the analysis transient: /parameters attribute
        `transient` (or `analysis.transient`), a root attribute `transient`,
        else [analysis] transient of the scenario text; (None, None) if none."""
        for n in ("transient", "analysis.transient", "transient_s"):
            v = self.parameter(n)
            if v is not None:
                return v, "/parameters/" + n
        if "transient" in self.f.attrs:
            return float(self.f.attrs["transient"]), "root attribute transient"
        v = self.ini_get("analysis", "transient") or self.ini_get("analysis", "skip")
        if v is not None and parse_time(v) is not None:
            return parse_time(v), "scenario [analysis] transient = " + v
        return None, None

    # -- time series
    def timeseries_names(self):
        g = self.f.get("timeseries")
        if g is None:
            return []
        cols = _strs(g.attrs.get("columns"))
        return cols if cols else sorted(g.keys())

    def series(self, name):
        """(values float64, unit) of /timeseries/NAME, or None."""
        d = self.f.get("timeseries/" + name)
        if not isinstance(d, h5py.Dataset):
            return None
        return np.asarray(d[:], float), _s(d.attrs.get("unit", "1"))

    def time(self):
        s = self.series("time")
        return None if s is None else s[0]

    def tip(self, post):
        """(t [s], xyz [n][3] m, source) of a post's tip: the time series
        post.P.tip_x/_y/_z, else the last bead of the post in the H5MD
        trajectory; None if neither exists."""
        t = self.time()
        cols = [self.series("post.%s.tip_%s" % (post, c)) for c in "xyz"]
        if t is not None and all(c is not None for c in cols):
            n = min(len(t), *(len(c[0]) for c in cols))
            xyz = np.stack([c[0][:n] for c in cols], axis=1)
            return t[:n], xyz, "/timeseries/post.%s.tip_*" % post
        tr = self.trajectories()
        last = None
        if tr is not None and post in self.post_names:
            tt, pos = tr
            sl = self.bead_slice(post)
            last = (tt, pos[:, sl.stop - 1, :])
        if t is not None and cols[2] is not None:
            # the height from the time series (what driver/analysis uses), x and
            # y from the trajectory, interpolated onto the series' times
            n = min(len(t), len(cols[2][0]))
            xyz = np.full((n, 3), np.nan)
            xyz[:, 2] = cols[2][0][:n]
            for k in (0, 1):
                if cols[k] is not None:
                    xyz[:, k] = cols[k][0][:n]
                elif last is not None and len(last[0]) > 1:
                    xyz[:, k] = np.interp(t[:n], last[0], last[1][:, k])
            return t[:n], xyz, "/timeseries/post.%s.tip_z" % post
        if last is not None:
            return last[0], last[1], "/particles/posts/position (last bead)"
        return None

    # -- posts
    def bead_slice(self, post):
        """slice of the beads of `post` in the bead arrays (posts one after another)."""
        i = self.post_names.index(post)
        if len(self.beads_per_post) == len(self.post_names):
            start = sum(self.beads_per_post[:i])
            return slice(start, start + self.beads_per_post[i])
        n = self.n_beads()
        if n and self.post_names and n % len(self.post_names) == 0:
            b = n // len(self.post_names)
            return slice(i * b, (i + 1) * b)
        raise RunFileError("cannot tell which beads belong to post '%s' "
                           "(no beads_per_post attribute)" % post)

    def n_beads(self):
        d = self.f.get("particles/posts/position/value")
        return d.shape[1] if isinstance(d, h5py.Dataset) else 0

    def trajectories(self):
        """(time [frames] s, value [frames][beads][3] m) or None."""
        v = self.f.get("particles/posts/position/value")
        t = self.f.get("particles/posts/position/time")
        if not isinstance(v, h5py.Dataset) or v.shape[0] == 0:
            return None
        val = np.asarray(v[...], float)
        if isinstance(t, h5py.Dataset) and t.shape[0] >= val.shape[0]:
            tt = np.asarray(t[:val.shape[0]], float)
        else:
            tt = np.arange(val.shape[0], dtype=float)
        return tt, val

    # -- field snapshots
    def snapshot_dir(self):
        """PREFIX.fields next to PREFIX.h5: the snapshot files NNNNNN.h5."""
        base = re.sub(r"\.(h5|hdf5)$", "", self.path)
        return base + ".fields"

    def _snap_group(self, k):
        """/fields/K: a group of the run file (older or hand-made files); an external link's
        file opened relative to the run file's folder only (HDF5 itself would also try the
        current directory, which may hold another run's folder of that name); no link (a
        kill tore the run file's /fields; the snapshot files are written whole, tmp +
        rename): the snapshot file PREFIX.fields/K.h5. None if it does not open."""
        cache = self.__dict__.setdefault("_groups", {})
        if k not in cache:
            cache[k] = self._open_snap_group(k)
        return cache[k]

    def _open_snap_group(self, k):
        target, obj = os.path.join(self.snapshot_dir(), k + ".h5"), "fields/" + k
        if os.path.isdir(self.snapshot_dir()):
            # the snapshot folder exists: its files are read and the run file's /fields is
            # not touched (a kill can tear it, and HDF5 1.10 may crash, not fail, on it)
            return self._open_file_group(target, obj)
        try:
            g = self.f.get("fields")
            link = g.get(k, getlink=True) if isinstance(g, h5py.Group) else None
        except (KeyError, OSError):
            link = None
        if isinstance(link, h5py.ExternalLink):
            fn = link.filename
            target = fn if os.path.isabs(fn) else os.path.join(os.path.dirname(self.path), fn)
            obj = link.path
        elif link is not None:
            try:
                g = self.f.get("fields/" + k)
                return g if isinstance(g, h5py.Group) else None
            except (KeyError, OSError):
                return None
        return self._open_file_group(target, obj)

    def _open_file_group(self, target, obj):
        if not os.path.isfile(target):
            return None
        try:
            sf = h5py.File(target, "r")
        except OSError:
            return None
        self._files = getattr(self, "_files", []) + [sf]
        g = sf.get(obj)
        return g if isinstance(g, h5py.Group) else None

    def snapshots(self):
        """[(name, time s)] of the snapshots NNNNNN in order: the snapshot files
        PREFIX.fields/NNNNNN.h5, or without that folder the members of /fields; one that
        does not open is left out."""
        names = set()
        d = self.snapshot_dir()
        if os.path.isdir(d):
            # the folder's files are the list; /fields is listed only without a folder
            # (older and hand-made files): a torn /fields can crash HDF5
            names.update(n[:6] for n in os.listdir(d) if re.fullmatch(r"\d{6}\.h5", n))
        else:
            try:
                g = self.f.get("fields")
                if isinstance(g, h5py.Group):
                    names.update(k for k in g.keys() if re.fullmatch(r"\d{6}", k))
            except (KeyError, OSError):
                pass
        out = []
        for k in sorted(names):
            grp = self._snap_group(k)
            if grp is not None:
                out.append((k, float(grp.attrs.get("time", float("nan")))))
        return out

    def field(self, snap, name):
        """numpy array of /fields/SNAP/NAME (u: [nz][ny][nx][3]) or None."""
        g = self._snap_group(snap)
        d = g.get(name) if g is not None else None
        if not isinstance(d, h5py.Dataset):
            return None
        return np.asarray(d[...], float)

    def species(self):
        """species names S from the time series C_mean.S, else the fields C.S."""
        sp = [c[len("C_mean."):] for c in self.timeseries_names() if c.startswith("C_mean.")]
        if sp:
            return sp
        snaps = self.snapshots()
        if snaps:
            g = self._snap_group(snaps[-1][0])
            return sorted(k[2:] for k in g.keys() if k.startswith("C.")) if g is not None else []
        return []


def open_run(path):
    """Open PATH read-only and check that it is a chemopost run file.

    Raises RunFileError (with the path and the reason) if the file does not
    exist, is not HDF5, or has none of the chemopost markers (root attribute
    chemopost_version or scenario, or a /timeseries or /particles/posts group).
    """
    if not os.path.exists(path):
        raise RunFileError("%s: no such file" % path)
    try:
        f = h5py.File(path, "r")
    except (OSError, IOError) as e:
        raise RunFileError("%s: not readable as HDF5 (%s)" % (path, e))
    a = f.attrs
    if not ("chemopost_version" in a or "scenario" in a):
        f.close()
        raise RunFileError("%s: not a chemopost run file (no root attribute "
                           "'chemopost_version' or 'scenario')" % path)
    if "timeseries" not in f and "particles" not in f and "fields" not in f:
        f.close()
        raise RunFileError("%s: a chemopost file without /timeseries, /fields or "
                           "/particles (a checkpoint? an empty run?)" % path)
    return Run(path, f)
