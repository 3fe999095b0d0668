"""tools/plot_feed on a hand-made sweep folder: the bars are the summary's 95 % intervals, absent
(not zero-width) where the interval is null or of zero width, the axes carry units, and the figure
is written as a 300-dpi PNG and a PDF."""
import csv
import importlib.machinery
import importlib.util
import json
import os

import numpy as np

from conftest import SOURCE_DIR


def load_tool(name):
    path = os.path.join(SOURCE_DIR, "tools", name)
    loader = importlib.machinery.SourceFileLoader(name + "_tool", path)
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader(name + "_tool", loader))
    loader.exec_module(module)
    return module


plot_feed = load_tool("plot_feed")

COLUMNS = ["name", "status", "screw.pitch", "feed_rate_mean_kg_per_s", "feed_rate_mean_ci95_low_kg_per_s",
           "feed_rate_mean_ci95_high_kg_per_s", "feed_rate_steady"]
ROWS = [["a", "ok", "0.02", "0.010", "0.009", "0.0115", "1"],
        ["b", "ok", "0.03", "0.012", "", "", "0"],          # interval undefined (null)
        ["c", "ok", "0.04", "0.014", "0.014", "0.014", "1"]]  # zero width


def make_sweep(tmp_path):
    with open(tmp_path / "sweep.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        w.writerows(ROWS)
    json.dump({"keys": ["screw.pitch"], "values": [["0.02", "0.03", "0.04"]], "units": {}},
              open(tmp_path / "sweep.json", "w"))


def test_bars_are_the_intervals_or_absent(tmp_path, capsys):
    make_sweep(tmp_path)
    prefix = str(tmp_path / "p")
    assert plot_feed.main([str(tmp_path), "--x", "screw.pitch", "--out", prefix]) == 0
    out = list(csv.DictReader(open(prefix + ".csv")))
    assert [r["interval_low"] for r in out] == ["0.009", "", "0.014"]
    points = [(None, None, None, float(r[3]), (float(r[4]), float(r[5])) if r[4] else None) for r in ROWS]
    bars = plot_feed.err_array(points)
    np.testing.assert_allclose(bars[:, 0], [0.001, 0.0015], rtol=1e-9)
    assert np.all(np.isnan(bars[:, 1])) and np.all(np.isnan(bars[:, 2]))
    assert plot_feed.err_array(points[1:]) is None  # no bar anywhere: none drawn at all
    import matplotlib.pyplot as plt

    assert plt.imread(prefix + ".png").shape[:2] == (4.4 * 300, 6.5 * 300)
    assert open(prefix + ".pdf", "rb").read(5) == b"%PDF-"


def test_axis_labels_carry_units():
    from screwdem.summary_keys import axis_label

    assert axis_label("feed_rate_mean_kg_per_s") == "mean feed rate [kg/s]"
    assert axis_label("feed_rate_cv_window_0.25tau") == "CV of the feed rate over windows of 0.25 τ [-]"
    assert axis_label("feed_rate_std_kg_per_s_window_1tau").endswith("[kg/s]")
    assert axis_label("mesh.1.parameters.slot_length") == "mesh.1.parameters.slot_length [m]"
    assert axis_label("mesh.0.rpm") == "mesh.0.rpm [1/min]"
    assert axis_label("some_count", {"some_count": "1"}) == "some_count [-]"  # the file's unit wins
