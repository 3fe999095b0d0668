"""summary.json of a real run through the command line (docs/output.md, "summary.json"): every
number with its unit, undefined statistics null, the program named (version from CMakeLists.txt,
commit, ISO 8601 dates, command line), the timing stages adding up; the thermo lines; the
warning on an empty feed-rate window."""
import datetime
import json
import os
import re
import subprocess

import pytest

import screwdem
from conftest import SOURCE_DIR

BINARY = os.environ.get("SCREWDEM_BINARY", os.path.join(SOURCE_DIR, "build", "screwdem"))

# Beads fed into a box whose floor drains through an outlet (tests/sim/test_scenes.hpp).
DRAIN = """
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.03, 0.03, 0.05]
boundary = "walls"
wall_material = "glass"
gravity = [0.0, 0.0, -9.81]
[[materials]]
name = "glass"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 2500.0
[[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.4
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "uniform", min_radius = 0.0015, max_radius = 0.002 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.03, 0.03, 0.03] }
count = 150
seed = 4
[[outlet]]
name = "corner"
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.012, 0.012, 0.005] }
[output]
flow_planes = [0.01]
flow_axis = "z"
[time]
rayleigh_fraction = 0.2
end_time = 0.02
"""


def numeric_leaves(obj, path=()):
    """(path, parent object) of every number or list of numbers in a JSON document."""
    for k, v in obj.items():
        if isinstance(v, dict):
            yield from numeric_leaves(v, path + (k,))
        elif (isinstance(v, (int, float)) and not isinstance(v, bool)) or (
                isinstance(v, list) and all(isinstance(x, (int, float)) for x in v)):
            yield path + (k,), obj


@pytest.fixture(scope="module")
def drain_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("summary")
    case = d / "drain.toml"
    case.write_text(DRAIN)
    cmd = [BINARY, "run", str(case), "--out", str(d / "out"), "--threads", "1", "--thermo", "200"]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=d)
    assert p.returncode == 0, p.stderr
    return d, cmd, p, json.load(open(d / "out" / "summary.json"))


def test_every_number_is_a_quantity_with_a_unit(drain_run):
    _, _, _, s = drain_run
    leaves = list(numeric_leaves(s))
    assert len(leaves) > 60
    for path, parent in leaves:
        assert path[-1] == "value", f"{'.'.join(path)}: a number outside a quantity"
        assert set(parent) == {"value", "unit"} and isinstance(parent["unit"], str) and parent["unit"], ".".join(path)
    for group in ("program", "case", "run", "particles", "feed_rate", "flow_planes", "walls", "timing"):
        assert group in s, group
    flat, units = screwdem.flatten_summary(s), screwdem.summary_units(s)
    assert units["feed_rate.mean"] == "kg/s" and units["run.dt"] == "s" and units["particles.present"] == "1"
    assert flat["run.steps"] == s["run"]["steps"]["value"]
    assert set(units) <= set(flat)


def test_undefined_statistics_are_null(drain_run):
    # 0.02 s of discharge without rotation: windows of 0.05 s and 0.1 s do not fit even once.
    _, _, _, s = drain_run
    w = s["feed_rate"]["windows"]
    for label in ("0.05s", "0.1s"):
        assert w[label]["count"]["value"] == 0
        for k in ("mean", "std", "cv", "cv_low", "cv_high"):
            assert w[label][k]["value"] is None, (label, k)
    assert s["feed_rate"]["rotation_period"]["value"] is None  # nothing rotates


def test_program_version_commit_dates_and_command_line(drain_run):
    d, cmd, _, s = drain_run
    p = s["program"]
    version = re.search(r"project\(screwdem VERSION ([0-9.]+)", open(os.path.join(SOURCE_DIR, "CMakeLists.txt")).read())
    assert p["version"] == version.group(1)
    assert p["commit"] == "unknown" or re.fullmatch(r"[0-9a-f]{40}", p["commit"]), p["commit"]
    assert p["command_line"] == " ".join(cmd)
    now = datetime.datetime.now(datetime.timezone.utc)
    for key in ("start_date", "date"):
        t = datetime.datetime.strptime(p[key], "%Y-%m-%dT%H:%M:%SZ").replace(tzinfo=datetime.timezone.utc)
        assert abs((now - t).total_seconds()) < 600, p[key]
    assert p["start_date"] <= p["date"]


def test_timing_stages_add_up_to_the_loop(drain_run):
    _, _, _, s = drain_run
    t = s["timing"]
    stages = t["stages"]
    assert set(stages) == {"pair_forces", "walls", "neighbour", "integration", "insertion_outlet", "output", "cg", "other"}
    total = sum(v["time"]["value"] for v in stages.values())
    assert total == pytest.approx(t["loop_wall_time"]["value"], rel=1e-9)
    assert sum(v["fraction"]["value"] for v in stages.values()) == pytest.approx(1.0, rel=1e-9)
    assert all(v["time"]["value"] >= 0 for v in stages.values())
    assert stages["pair_forces"]["time"]["value"] > 0


def test_terminal_thermo_lines_and_final_report(drain_run):
    _, _, p, s = drain_run
    lines = p.stdout.splitlines()
    header = [i for i, line in enumerate(lines) if line.split()[:3] == ["Step", "Time[s]", "Particles"]]
    assert len(header) == 1, p.stdout
    rows = [line.split() for line in lines[header[0] + 1:] if line.split() and line.split()[0].isdigit()]
    steps = [int(r[0]) for r in rows]
    steps_total = s["run"]["steps"]["value"]
    # --thermo 200: steps 0, 200, 400, ... and the last one.
    assert steps[:3] == [0, 200, 400] and steps[-1] == steps_total, steps
    assert "timing breakdown of the stepping loop:" in p.stdout
    assert re.search(r"^removed \d+ particles", p.stdout, re.M), p.stdout
    assert re.search(r"^feed rate ", p.stdout, re.M), p.stdout


def test_quiet_run_prints_no_thermo_lines_and_check_warns_on_an_empty_window(tmp_path):
    case = tmp_path / "drain.toml"
    case.write_text(DRAIN.replace("flow_axis = \"z\"", "flow_axis = \"z\"\nstartup_time = 0.05"))
    c = subprocess.run([BINARY, "check", str(case), "--no-estimate"], capture_output=True, text=True)
    assert c.returncode == 0, c.stderr
    assert "warning: the feed-rate and flow-plane statistics window is empty" in c.stdout, c.stdout
    r = subprocess.run([BINARY, "run", str(case), "--out", str(tmp_path / "out"), "--quiet", "--threads", "1"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "KinEng" not in r.stdout and "ETA" not in r.stdout, r.stdout
    assert "statistics window is empty" in r.stderr
    s = json.load(open(tmp_path / "out" / "summary.json"))
    assert s["feed_rate"]["mean"]["value"] is None
    assert s["feed_rate"]["valid"] is False
