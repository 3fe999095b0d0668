"""summary.json read through one accessor, whatever its layout.

    from screwdem.summary_keys import read_summary, summary_value
    s = read_summary("runs/feeder_demo")           # dict: flat key -> value
    q = s["feed_rate_mean_kg_per_s"]                # or summary_value(s, "feed_rate_mean_kg_per_s")

`flat_summary` turns a summary.json object into one dict keyed by the flat names the tools use
(feed_rate_mean_kg_per_s, feed_rate_cv_window_1tau, ...); undefined statistics (JSON null) stay
None. Two layouts are read:
- flat: one level of keys with the unit in the name (written by screwdem up to version 0.1);
- grouped: nested objects, every number a quantity {"value": v, "unit": u}, e.g.
  feed_rate.mean, feed_rate.mean_interval.low, feed_rate.windows.<label>.cv. Its entries appear
  under their dotted paths (labels such as "0.25tau" keep their dots) and also under the flat
  names (`_flat_aliases`), so a tool reads either layout through this module alone.
`summary_unit` gives the unit of a key when the file states one.
"""

import json
import os

# Flat name -> dotted path of the grouped layout: the run-wide entries.
FLAT_NAMES = {
    "steps": "run.steps", "simulated_time": "run.simulated_time", "dt": "run.dt", "end_time": "run.end_time",
    "rayleigh_time": "run.rayleigh_time", "contact_time": "run.contact_time", "threads": "run.threads",
    "neighbour_rebuilds": "run.neighbour_rebuilds", "particle_sorts": "run.particle_sorts",
    "wall_seconds": "timing.loop_wall_time",
    "particle_steps_per_second": "timing.particle_steps_per_second",
    "particles_present": "particles.present", "particles_inserted": "particles.inserted",
    "particles_removed": "particles.removed", "particles_lost": "particles.lost",
    "max_overlap_ratio": "particles.max_overlap_ratio", "final_kinetic_energy": "particles.kinetic_energy",
    "final_rotational_energy": "particles.rotational_energy", "rotation_period": "feed_rate.rotation_period",
    "contact_law": "case.contact_law", "effects": "case.effects",
}
# Flat suffix -> member of a feed-rate group (feed_rate, flow_planes.plane_<k>).
_RATE_MEMBERS = {
    "feed_rate_valid": "valid", "feed_rate_steady": "steady", "feed_rate_start_detected": "start_detected",
    "feed_rate_start_method": "start_method", "feed_rate_steady_note": "steady_note",
    "feed_rate_steady_start_rate_s": "steady_start_rate", "feed_rate_steady_start_holdup_s": "steady_start_holdup",
    "feed_rate_events": "events", "feed_rate_total_mass_kg": "total_mass", "feed_rate_start_time_s": "start_time",
    "feed_rate_end_time_s": "end_time", "feed_rate_mean_kg_per_s": "mean",
    "feed_rate_mean_ci95_low_kg_per_s": "mean_interval.low", "feed_rate_mean_ci95_high_kg_per_s": "mean_interval.high",
    "feed_rate_mean_ci95_half_width_kg_per_s": "mean_interval.half_width",
    "feed_rate_mean_batches": "mean_interval.batches", "feed_rate_batch_length_s": "mean_interval.batch_length",
    "feed_rate_bin_width_s": "bin_width", "dominant_frequency_hz": "spectrum.dominant_frequency",
    "dominant_frequency_per_rotation": "spectrum.dominant_frequency_per_rotation",
    "dominant_frequency_resolution_hz": "spectrum.resolution", "dominant_frequency_relative_power": "spectrum.relative_power",
    "feed_rate_steady_start_feeder_s": "steady_start_feeder", "feed_rate_trend_kg_per_s2": "trend.slope",
    "feed_rate_trend_ci95_low_kg_per_s2": "trend.low", "feed_rate_trend_ci95_high_kg_per_s2": "trend.high",
    "feed_rate_trend_ci95_half_width_kg_per_s2": "trend.half_width", "feed_rate_trend_batches": "trend.batches",
    "feed_rate_trend_change_fraction": "trend.change_fraction", "feed_rate_trend_agrees": "trend.agrees",
}
# Flat name (with the window label appended) -> member of feed_rate.windows.<label>.
_WINDOW_MEMBERS = {
    "feed_rate_windows_window_": "count", "feed_rate_std_kg_per_s_window_": "std", "feed_rate_cv_window_": "cv",
    "feed_rate_cv_ci95_low_window_": "cv_low", "feed_rate_cv_ci95_high_window_": "cv_high",
    "feed_rate_cv_blocks_window_": "cv_blocks", "feed_rate_mean_kg_per_s_window_": "mean",
}
# The outlet's mass balance (feed_rate.mass_balance.<member>).
_BALANCE_MEMBERS = {
    "holdup_mean_kg": "holdup_mean", "holdup_drift_kg_per_s": "holdup_drift",
    "holdup_drift_ci95_half_width_kg_per_s": "holdup_drift_half_width", "feed_inflow_kg_per_s": "inflow",
    "mass_balance_agrees": "agrees", "mass_balance_imbalance_fraction": "imbalance_fraction",
}
# The feeder's whole hold-up, hopper + barrel (feed_rate.feeder_balance.<member>).
_FEEDER_MEMBERS = {
    "feeder_holdup_mean_kg": "holdup_mean", "feeder_holdup_drift_kg_per_s": "holdup_drift",
    "feeder_holdup_drift_ci95_half_width_kg_per_s": "holdup_drift_half_width", "feeder_supply_kg_per_s": "supply",
    "feeder_balance_agrees": "agrees", "feeder_balance_imbalance_fraction": "imbalance_fraction",
}


def _flat_aliases(tree):
    """{flat name: dotted path} for the feed-rate groups present in a grouped summary object."""
    aliases = dict(FLAT_NAMES)
    groups = []
    if isinstance(tree.get("feed_rate"), dict):
        groups.append(("", "feed_rate", tree["feed_rate"]))
    for name, g in (tree.get("flow_planes") or {}).items():
        if isinstance(g, dict):
            groups.append((f"{name}_", f"flow_planes.{name}", g))
    for flat_prefix, path, g in groups:
        for flat, member in _RATE_MEMBERS.items():
            aliases[flat_prefix + flat] = f"{path}.{member}"
        for label in (g.get("windows") or {}):
            for flat, member in _WINDOW_MEMBERS.items():
                aliases[f"{flat_prefix}{flat}{label}"] = f"{path}.windows.{label}.{member}"
        if flat_prefix == "":
            for flat, member in _BALANCE_MEMBERS.items():
                aliases[flat] = f"{path}.mass_balance.{member}"
            for flat, member in _FEEDER_MEMBERS.items():
                aliases[flat] = f"{path}.feeder_balance.{member}"
    return aliases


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
    grouped = any(isinstance(v, dict) for v in summary.values())
    for flat, dotted in (_flat_aliases(summary) if grouped else {}).items():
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
    "feeder_holdup_mean_kg": ("mean hold-up of the feeder (hopper + barrel)", "kg"),
    "feeder_holdup_drift_kg_per_s": ("feeder hold-up drift dM/dt", "kg/s"),
    "feeder_supply_kg_per_s": ("supply into the feeder (discharge + dM/dt)", "kg/s"),
    "feed_rate_trend_kg_per_s2": ("trend of the per-batch feed rate dQ/dt", "kg/s²"),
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
