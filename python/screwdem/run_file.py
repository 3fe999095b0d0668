"""Readers of a run's outputs (layout: docs/output.md), on numpy and h5py only.

Every reader uses the commit counters (`rows`, `count`, `complete`), not the dataset lengths, so a
file of a killed run reads correctly (docs/output.md, "Flushing").
"""

import json
import os

import numpy as np


def _text(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.dtype.kind in "SO":
        return [_text(x) for x in v.tolist()]
    return v if not isinstance(v, np.generic) else v.item()


def is_quantity(v):
    """A summary.json quantity: {"value": number, list or None, "unit": str} (docs/output.md)."""
    return isinstance(v, dict) and set(v) == {"value", "unit"} and isinstance(v["unit"], str)


def flatten_summary(d, prefix=""):
    """summary.json as one level: nested objects joined with '.', each quantity {"value", "unit"}
    replaced by its value (None = undefined), e.g. {"feed_rate.mean": 0.0188, "run.dt": 1.6e-05};
    flags and texts as they are. The units are in summary_units(d)."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if is_quantity(v):
            out[key] = v["value"]
        elif isinstance(v, dict):
            out.update(flatten_summary(v, key + "."))
        else:
            out[key] = v
    return out


def summary_units(d, prefix=""):
    """Unit of every quantity of summary.json by its flattened key, e.g. {"feed_rate.mean": "kg/s"}."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if is_quantity(v):
            out[key] = v["unit"]
        elif isinstance(v, dict):
            out.update(summary_units(v, key + "."))
    return out


class TimeSeries(dict):
    """Committed rows of /timeseries: name -> 1-D array; `units[name]` is each column's unit."""

    def __init__(self, columns, units):
        super().__init__(columns)
        self.units = units

    @property
    def rows(self):
        return len(self["time"]) if "time" in self else 0


class Snapshot(dict):
    """One particle snapshot: id, position (N x 3) [m], velocity [m/s], angular_velocity [rad/s],
    radius [m], material, and force (N x 3) [N] and torque [N m] when the case wrote them
    (output.snapshot_fields); attributes `time` [s], `step` and `units` (name -> unit)."""

    def __init__(self, arrays, time, step, units=None):
        super().__init__(arrays)
        self.time = time
        self.step = step
        self.units = units or {}


class Contacts(dict):
    """The contact list of one snapshot (output.snapshot_contacts; docs/output.md): id_i, id_j
    (-1 for a wall), wall (index into `wall_names`, -1 for a pair), point (C x 3) [m], force on
    id_i (C x 3) [N], branch and branch_j (C x 3) [m] (lever arms from the centres of id_i and
    id_j: torque = branch x force, for pairs x_j - x_i = branch - branch_j), overlap (C) [m]; attributes
    `time` [s], `step`, `wall_names` and `units`."""

    def __init__(self, arrays, time, step, wall_names, units):
        super().__init__(arrays)
        self.time = time
        self.step = step
        self.wall_names = wall_names
        self.units = units

    @property
    def count(self):
        """Number of contacts C."""
        return len(self["overlap"]) if "overlap" in self else 0

    def wall_contacts(self):
        """Boolean mask of the particle-wall rows."""
        return self["id_j"] < 0

    def pair_contacts(self):
        """Boolean mask of the particle-particle rows."""
        return self["id_j"] >= 0

    def force_on_particles(self, ids):
        """Sum of the contact forces on each particle of `ids` (N x 3) [N]: + force where it is
        id_i, - force where it is id_j (Newton's third law). Equals the snapshot's `force`."""
        ids = np.asarray(ids)
        row = {int(i): k for k, i in enumerate(ids.tolist())}
        out = np.zeros((len(ids), 3))
        f = self["force"]
        for c in range(self.count):
            out[row[int(self["id_i"][c])]] += f[c]
            if self["id_j"][c] >= 0:
                out[row[int(self["id_j"][c])]] -= f[c]
        return out


class Table(dict):
    """Committed rows of a table such as /outlet/removed: column name -> 1-D array; `units`."""

    def __init__(self, columns, units):
        super().__init__(columns)
        self.units = units


AXES_OF_SYSTEM = {"cartesian": ["x", "y", "z"], "cylindrical": ["r", "theta", "z"], "helical": ["r", "zeta", "phi"]}


class CgField(dict):
    """A coarse-grained field block /fields/<name>: every dataset (cell centres per axis, `_edges`,
    cell_volume, nodes, volume_fraction, velocity, stresses, ...) by name; `units[name]`, and
    `attrs` (coordinate_system, axis_names, axis_units, kernel, width, samples, window_*, ...)
    taken from the field datasets."""

    def __init__(self, arrays, units, attrs):
        super().__init__(arrays)
        self.units = units
        self.attrs = attrs

    @property
    def axis_names(self):
        """Names of the three grid axes, e.g. ["r", "zeta", "phi"] (from coordinate_system)."""
        if "axis_names" in self.attrs:
            return list(self.attrs["axis_names"])
        return list(AXES_OF_SYSTEM.get(self.attrs.get("coordinate_system"), []))

    def coordinates(self):
        """Cell centres of the three axes, in axis order: [(name, array), ...]."""
        return [(n, self[n]) for n in self.axis_names if n in self]


class RunFile:
    """The outputs of one run: `RunFile("runs/x")` (the folder) or `RunFile("runs/x/run.h5")`.

    Opens run.h5 read-only on demand and closes it after each call, so the object may be kept while
    the run is still writing."""

    def __init__(self, path):
        if os.path.isdir(path) or not path.endswith(".h5"):
            self.directory = path
            self.h5_path = os.path.join(path, "run.h5")
        else:
            self.h5_path = path
            self.directory = os.path.dirname(os.path.abspath(path))
        if not os.path.exists(self.h5_path):
            raise FileNotFoundError(f"{self.h5_path} does not exist (expected the output of `screwdem run`)")

    def _open(self):
        import h5py

        return h5py.File(self.h5_path, "r")

    def attributes(self):
        """Root attributes (format, format_version, case_hash, ...)."""
        with self._open() as f:
            return {k: _text(v) for k, v in f.attrs.items()}

    def timeseries(self, names=None):
        """Committed rows of /timeseries (all columns, or those in `names`)."""
        with self._open() as f:
            ts = f["timeseries"]
            n = int(ts.attrs["rows"])
            keys = list(ts.keys()) if names is None else list(names)
            missing = [k for k in keys if k not in ts]
            if missing:
                raise KeyError(f"{self.h5_path}: no /timeseries/{missing[0]}; present: {', '.join(ts.keys())}")
            cols = {k: ts[k][:n] for k in keys}
            units = {k: _text(ts[k].attrs.get("units", "")) for k in keys}
        return TimeSeries(cols, units)

    def snapshot_count(self):
        """Number of committed particle snapshots."""
        with self._open() as f:
            return int(f["snapshots"].attrs["count"]) if "snapshots" in f else 0

    def snapshot(self, k=-1):
        """Snapshot k (negative: from the end)."""
        with self._open() as f:
            count = int(f["snapshots"].attrs["count"]) if "snapshots" in f else 0
            if k < 0:
                k += count
            if not 0 <= k < count:
                raise IndexError(f"{self.h5_path}: snapshot {k} not committed ({count} snapshots)")
            g = f["snapshots"]["%06d" % k]
            import h5py

            names = [n for n in g.keys() if isinstance(g[n], h5py.Dataset)]  # not the contacts group
            arrays = {n: g[n][:] for n in names}
            units = {n: _text(g[n].attrs.get("units", "")) for n in names}
            return Snapshot(arrays, float(g.attrs["time"]), int(g.attrs["step"]), units)

    def contacts(self, k=-1):
        """Contact list of snapshot k (negative: from the end); None when that snapshot has none
        (the case did not ask for contacts, or its step recorded none: docs/output.md)."""
        with self._open() as f:
            count = int(f["snapshots"].attrs["count"]) if "snapshots" in f else 0
            if k < 0:
                k += count
            if not 0 <= k < count:
                raise IndexError(f"{self.h5_path}: snapshot {k} not committed ({count} snapshots)")
            g = f["snapshots"]["%06d" % k]
            if "contacts" not in g:
                return None
            c = g["contacts"]
            arrays = {n: c[n][:] for n in c.keys()}
            units = {n: _text(c[n].attrs.get("units", "")) for n in c.keys()}
            names = str(_text(c.attrs.get("wall_names", "")))
            return Contacts(arrays, float(g.attrs["time"]), int(g.attrs["step"]), names.split(",") if names else [], units)

    def snapshot_steps(self):
        """Step numbers of the committed snapshots."""
        with self._open() as f:
            count = int(f["snapshots"].attrs["count"]) if "snapshots" in f else 0
            return np.array([int(f["snapshots"]["%06d" % k].attrs["step"]) for k in range(count)], dtype=np.int64)

    def snapshot_times(self):
        """Times [s] of the committed snapshots."""
        with self._open() as f:
            count = int(f["snapshots"].attrs["count"]) if "snapshots" in f else 0
            return np.array([float(f["snapshots"]["%06d" % k].attrs["time"]) for k in range(count)])

    def table(self, path="outlet/removed"):
        """Committed rows of a table (e.g. outlet/removed), by column."""
        with self._open() as f:
            if path not in f:
                raise KeyError(f"{self.h5_path}: no table /{path}")
            d = f[path]
            names = [c.strip() for c in str(_text(d.attrs["columns"])).split(",")]
            units = [c.strip() for c in str(_text(d.attrs.get("units", ""))).split(",")]
            rows = int(d.attrs["rows"]) if "rows" in d.attrs else d.shape[0]
            data = np.asarray(d[:rows], dtype=float).reshape(rows, len(names))
        return Table({n: data[:, i] for i, n in enumerate(names)},
                     {n: (units[i] if i < len(units) else "") for i, n in enumerate(names)})

    def removed(self, outlet=None):
        """/outlet/removed rows of particles that left through an outlet (outlet >= 0, or the
        given outlet index); an empty table when nothing was removed."""
        with self._open() as f:
            present = "outlet/removed" in f
        if not present:
            return Table({c: np.zeros(0) for c in ("time", "id", "mass", "outlet")}, {})
        t = self.table("outlet/removed")
        keep = t["outlet"] >= 0 if outlet is None else t["outlet"] == outlet
        return Table({k: v[keep] for k, v in t.items()}, t.units)

    def feed_rate_series(self, bin_width, start_time=0.0, end_time=None, outlet=None):
        """Mass feed rate [kg/s] binned at `bin_width` [s] over (start, end]: (bin centres [s], rate).
        A particle removed at t belongs to bin j with start + j w < t <= start + (j+1) w, as in
        screwdem::measure (docs/feed-rate.md). end_time defaults to the last removal."""
        r = self.removed(outlet)
        t, m = r["time"], r["mass"]
        if end_time is None:
            end_time = float(t.max()) if len(t) else start_time
        if not bin_width > 0:
            raise ValueError("bin_width must be > 0 [s]")
        n = int(np.floor((end_time - start_time) / bin_width * (1 + 1e-12)))
        if n < 1:
            return np.zeros(0), np.zeros(0)
        idx = np.ceil((t - start_time) / bin_width).astype(np.int64) - 1
        ok = (idx >= 0) & (idx < n)
        rate = np.bincount(idx[ok], weights=m[ok], minlength=n) / bin_width
        return start_time + (np.arange(n) + 0.5) * bin_width, rate

    def summary(self):
        """summary.json as written (nested objects kept)."""
        path = os.path.join(self.directory, "summary.json")
        with open(path) as f:
            return json.load(f)

    def feed_rate_statistics(self):
        """The outlets' feed-rate statistics of summary.json (group "feed_rate", flattened with
        flatten_summary: {"mean": ..., "mean_interval.half_width": ..., "windows.1tau.cv": ...});
        {} for a run without outlets."""
        return flatten_summary(self.summary().get("feed_rate", {}))

    def cg_names(self):
        """Names of the coarse-grained field blocks (/fields/<name>)."""
        with self._open() as f:
            return list(f["fields"].keys()) if "fields" in f else []

    def cg_field(self, name):
        """Coarse-grained fields of [[cg]] block `name`, with their cell centres, edges and nodes."""
        with self._open() as f:
            if "fields" not in f or name not in f["fields"]:
                raise KeyError(f"{self.h5_path}: no /fields/{name}; present: {', '.join(self.cg_names())}")
            g = f["fields"][name]
            arrays, units, attrs = {}, {}, {}
            for k in g.keys():
                d = g[k]
                if int(d.attrs.get("complete", 1)) != 1:
                    continue  # not committed (a killed run): docs/output.md, "Flushing"
                arrays[k] = d[()]
                units[k] = _text(d.attrs.get("units", ""))
                if "kernel" in d.attrs and not attrs:
                    attrs = {a: _text(v) for a, v in d.attrs.items() if a not in ("units", "components", "complete")}
            attrs.update({a: _text(v) for a, v in g.attrs.items()})
        return CgField(arrays, units, attrs)

    def wall_names(self):
        """Mesh walls with a load series in /timeseries (mesh_<name>_force_x present)."""
        with self._open() as f:
            keys = list(f["timeseries"].keys())
        return [k[len("mesh_"):-len("_force_x")] for k in keys if k.startswith("mesh_") and k.endswith("_force_x")]

    def wall_series(self, name):
        """Load on mesh wall `name` over time: dict time [s], force (rows x 3) [N], torque
        (rows x 3) [N m] about its axis point."""
        base = f"mesh_{name}_"
        cols = ["time"] + [f"{base}{q}_{c}" for q in ("force", "torque") for c in "xyz"]
        try:
            ts = self.timeseries(cols)
        except KeyError:
            raise KeyError(f"{self.h5_path}: no load series for wall '{name}'; walls: {', '.join(self.wall_names())}")
        return {"time": ts["time"],
                "force": np.column_stack([ts[f"{base}force_{c}"] for c in "xyz"]),
                "torque": np.column_stack([ts[f"{base}torque_{c}"] for c in "xyz"])}

    def wall_stress(self, name):
        """Time-averaged stress of mesh `name` (/walls/<name>): normal_stress, shear_stress [Pa],
        area [m^2] as (axial bins, angular bins over 0..2 pi) arrays, `samples`, and the axial range
        `axial_min`, `axial_max` [m] of the bins."""
        with self._open() as f:
            if "walls" not in f or name not in f["walls"]:
                raise KeyError(f"{self.h5_path}: no /walls/{name} (the case sets no stress_axial_bins)")
            g = f["walls"][name]
            out = {k: g[k][()] for k in g.keys()}
            if "normal_stress" in g:  # samples, axial_min, axial_max [m], layout
                out.update({a: _text(v) for a, v in g["normal_stress"].attrs.items() if a not in ("units", "complete")})
            out.update({a: _text(v) for a, v in g.attrs.items()})
        return out
