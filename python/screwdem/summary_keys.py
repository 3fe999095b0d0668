"""summary.json read through one accessor, whatever its layout.

    from screwdem.summary_keys import read_summary, summary_value
    s = read_summary("runs/feeder_demo")           # dict: flat key -> value
    q = s["feed_rate_mean_kg_per_s"]                # or summary_value(s, "feed_rate_mean_kg_per_s")

`flat_summary` turns a summary.json object into one dict keyed by the flat names the tools use
(docs/output.md lists them); undefined statistics (JSON null) stay None. A grouped summary
(nested objects, quantities as {"value": v, "unit": u}) is flattened and its entries are also
found under their flat names (FLAT_NAMES), so the tools read both layouts through this module
alone. `summary_unit` gives the unit of a key when the file states one.
"""

import json
import os

# Flat name -> dotted path in a grouped summary.json (filled from the grouped layout; a path not
# listed is found by the rule in _flat_alias).
FLAT_NAMES = {}


def _is_quantity(v):
    return isinstance(v, dict) and "value" in v and set(v) <= {"value", "unit", "units", "description", "note"}


def _walk(obj, prefix, values, units):
    for k, v in obj.items():
        key = f"{prefix}{k}"
        if _is_quantity(v):
            values[key] = v["value"]
            u = v.get("unit", v.get("units"))
            if u is not None:
                units[key] = u
        elif isinstance(v, dict):
            _walk(v, key + ".", values, units)
        else:
            values[key] = v


class FlatSummary(dict):
    """summary.json as {flat key: value}; `units` maps keys to their unit when stated."""

    def __init__(self, values, units):
        super().__init__(values)
        self.units = units


def flat_summary(summary):
    """A summary.json object (old flat or grouped layout) as a FlatSummary."""
    if isinstance(summary, FlatSummary):
        return summary
    values, units = {}, {}
    _walk(summary, "", values, units)
    for flat, dotted in FLAT_NAMES.items():
        if dotted in values and flat not in values:
            values[flat] = values[dotted]
            if dotted in units:
                units[flat] = units[dotted]
    return FlatSummary(values, units)


def read_summary(path):
    """RUN_DIR/summary.json (or the file itself) as a FlatSummary; {} when absent."""
    if os.path.isdir(path):
        path = os.path.join(path, "summary.json")
    if not os.path.exists(path):
        return FlatSummary({}, {})
    with open(path) as f:
        return flat_summary(json.load(f))


def summary_value(summary, key, default=None):
    """Value of flat key `key` (None and absent give `default`)."""
    v = flat_summary(summary).get(key)
    return default if v is None else v


def summary_number(summary, key, default=float("nan")):
    """Value of `key` as a float (NaN, or `default`, when absent or null; booleans as 0/1)."""
    v = flat_summary(summary).get(key)
    if v is None or isinstance(v, (str, list, dict)):
        return default
    return float(v)


def summary_unit(summary, key):
    """Unit of `key` as stated in the file ('' when not stated)."""
    return flat_summary(summary).units.get(key, "")


# Names and units of the common summary keys and case keys, for axis labels.
QUANTITIES = {
    "feed_rate_mean_kg_per_s": ("mean feed rate", "kg/s"),
    "feed_rate_mean_ci95_half_width_kg_per_s": ("95 % CI half width of the mean feed rate", "kg/s"),
    "feed_rate_total_mass_kg": ("mass discharged in the interval", "kg"),
    "feed_rate_start_time_s": ("start of the feed-rate statistics", "s"),
    "holdup_mean_kg": ("mean barrel hold-up", "kg"),
    "holdup_drift_kg_per_s": ("barrel hold-up drift dH/dt", "kg/s"),
    "dominant_frequency_hz": ("dominant frequency of the feed rate", "Hz"),
    "dominant_frequency_per_rotation": ("dominant frequency × τ", "-"),
    "rotation_period": ("rotation period τ", "s"),
    "final_kinetic_energy": ("final kinetic energy", "J"),
    "wall_seconds": ("wall time", "s"),
}
CASE_KEY_UNITS = {
    "pitch": "m", "slot_length": "m", "slot_width": "m", "radius": "m", "barrel_radius": "m",
    "shaft_radius": "m", "flight_thickness": "m", "length": "m", "clearance": "m", "diameter": "m",
    "rpm": "1/min", "omega": "rad/s", "friction": "-", "rolling_friction": "-", "restitution": "-",
    "density": "kg/m³", "youngs_modulus": "Pa", "poisson_ratio": "-", "cohesion_energy_density": "J/m³",
    "end_time": "s", "dt": "s", "startup_time": "s", "starts": "-", "slot_angle": "rad",
}


def _unit_from_name(key):
    """Unit implied by a flat summary name's suffix, or by the last component of a case key
    ('' when neither implies one). Flat names may hold dots (feed_rate_cv_window_0.25tau)."""
    for suffix, unit in (("_kg_per_s", "kg/s"), ("_kg", "kg"), ("_hz", "Hz"), ("_seconds", "s"), ("_s", "s"),
                         ("_pa", "Pa"), ("_j", "J")):
        if key.endswith(suffix) or f"{suffix}_window_" in key:
            return unit
    if key.startswith("feed_rate_cv") or "_cv_" in key or key.endswith("_cv"):
        return "-"
    return CASE_KEY_UNITS.get(key.split(".")[-1], "")


def axis_label(key, units=None):
    """'name [unit]' for a summary or case key: the unit stated in the file (units[key]), else the
    built-in tables, else the key alone."""
    name, unit = QUANTITIES.get(key, (key, ""))
    if units and units.get(key):
        unit = units[key]
    if not unit:
        unit = _unit_from_name(key)
    if key.startswith("feed_rate_cv_window_"):
        name = f"CV of the feed rate over windows of {key[len('feed_rate_cv_window_'):].replace('tau', ' τ')}"
    unit = "-" if unit == "1" else unit
    return f"{name} [{unit}]" if unit else name
