"""screwdem.summary_keys: the flat and the grouped summary.json layouts read to the same flat keys,
and tools/feed_rate takes tau and the interval from a grouped file."""
import importlib.machinery
import importlib.util
import json
import os

import numpy as np
import pytest

from conftest import SOURCE_DIR
from screwdem.summary_keys import flat_summary, read_summary, summary_number, summary_unit


def q(v, unit):
    return {"value": v, "unit": unit}


GROUPED = {
    "status": "finished",
    "run": {"steps": q(18354, "1"), "simulated_time": q(3.0, "s")},
    "particles": {"kinetic_energy": q(1.4e-4, "J")},
    "timing": {"loop_wall_time": q(19.7, "s")},
    "feed_rate": {
        "rotation_period": q(0.5, "s"), "valid": True, "steady": False, "start_time": q(1.0, "s"),
        "end_time": q(3.0, "s"), "mean": q(0.0139, "kg/s"),
        "mean_interval": {"low": q(None, "kg/s"), "high": q(None, "kg/s"), "batches": q(0, "1")},
        "windows": {"0.25tau": {"count": q(8, "1"), "cv": q(0.51, "1"), "cv_low": q(0.4, "1"),
                                "cv_high": q(0.7, "1")}},
        "spectrum": {"dominant_frequency": q(2.1, "Hz"), "resolution": q(0.5, "Hz")},
        "mass_balance": {"holdup_drift": q(1e-4, "kg/s"), "agrees": None},
    },
    "flow_planes": {"plane_0": {"mean": q(0.02, "kg/s"), "windows": {"1tau": {"cv": q(0.3, "1")}}}},
}
FLAT = {
    "status": "finished", "steps": 18354, "simulated_time": 3.0, "final_kinetic_energy": 1.4e-4,
    "wall_seconds": 19.7, "rotation_period": 0.5, "feed_rate_valid": 1, "feed_rate_steady": 0,
    "feed_rate_start_time_s": 1.0, "feed_rate_end_time_s": 3.0, "feed_rate_mean_kg_per_s": 0.0139,
    "feed_rate_mean_ci95_low_kg_per_s": None, "feed_rate_mean_ci95_high_kg_per_s": None, "feed_rate_mean_batches": 0,
    "feed_rate_windows_window_0.25tau": 8, "feed_rate_cv_window_0.25tau": 0.51,
    "feed_rate_cv_ci95_low_window_0.25tau": 0.4, "feed_rate_cv_ci95_high_window_0.25tau": 0.7,
    "dominant_frequency_hz": 2.1, "dominant_frequency_resolution_hz": 0.5, "holdup_drift_kg_per_s": 1e-4,
    "mass_balance_agrees": None, "plane_0_feed_rate_mean_kg_per_s": 0.02, "plane_0_feed_rate_cv_window_1tau": 0.3,
}


def test_both_layouts_give_the_same_flat_keys():
    g, f = flat_summary(GROUPED), flat_summary(FLAT)
    for key, want in FLAT.items():
        assert key in g, key
        if want is None or isinstance(want, str):
            assert g[key] == want, key
        else:
            assert summary_number(g, key) == pytest.approx(summary_number(f, key)), key
    assert g["feed_rate.windows.0.25tau.cv"] == 0.51  # the dotted path too; labels keep their dots
    assert g["feed_rate_mean_ci95_low_kg_per_s"] is None  # null stays undefined, never 0
    assert summary_unit(g, "feed_rate_mean_kg_per_s") == "kg/s"
    assert summary_unit(f, "feed_rate_mean_kg_per_s") == ""  # the flat layout states units in the names only


def test_feed_rate_tool_reads_a_grouped_summary(tmp_path):
    import h5py

    loader = importlib.machinery.SourceFileLoader("feed_rate_tool", os.path.join(SOURCE_DIR, "tools", "feed_rate"))
    fr = importlib.util.module_from_spec(importlib.util.spec_from_loader("feed_rate_tool", loader))
    loader.exec_module(fr)
    t = np.linspace(0.01, 3.0, 300)  # 0.1 kg/s of 1 g particles over 3 s
    rows = np.zeros((len(t), 11))
    rows[:, 0], rows[:, 2] = t, 1e-3
    with h5py.File(tmp_path / "run.h5", "w") as h5:
        d = h5.create_dataset("outlet/removed", data=rows)
        d.attrs["columns"] = "time,id,mass,radius,x,y,z,vx,vy,vz,outlet"
        d.attrs["rows"] = len(rows)
    json.dump(GROUPED, open(tmp_path / "summary.json", "w"))
    assert fr.main([str(tmp_path), "--quiet", "--out", str(tmp_path / "fr")]) == 0
    stats = dict(line.strip().split(",") for line in list(open(tmp_path / "fr" / "stats.csv"))[1:])
    assert float(stats["feed_rate_start_time_s"]) == 1.0  # from feed_rate.start_time
    assert float(stats["feed_rate_end_time_s"]) == 3.0    # from run.simulated_time
    assert float(stats["feed_rate_mean_kg_per_s"]) == pytest.approx(0.1, rel=0.01)
    assert "feed_rate_cv_window_1tau" in stats            # tau = 0.5 s from feed_rate.rotation_period
    assert float(stats["feed_rate_steady"]) == 0.0        # the C++ flags carried over
