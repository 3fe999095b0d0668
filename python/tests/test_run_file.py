"""run.h5 readers on a real run (free fall written by run_case) and on a written table."""
import numpy as np
import pytest

import screwdem
from conftest import G


@pytest.fixture(scope="module")
def free_fall_run(tmp_path_factory):
    import os

    from conftest import SOURCE_DIR

    out = str(tmp_path_factory.mktemp("free_fall"))
    path = os.path.join(SOURCE_DIR, "examples", "free_fall.toml")
    with open(path) as f:
        text = f.read()
    # A coarse-grained density over the box; the kernel (3 w = 12 mm) never reaches a wall.
    text += """
[[cg]]
name = "box"
width = 0.004
x = [0.0, 0.1, 5]
y = [0.0, 0.1, 1]
z = [0.0, 0.2, 10]
every = 50
"""
    scene = screwdem.load_case_from_string(text, path, ["output.timeseries_interval=0.01",
                                                        "output.snapshot_interval=0.05"])
    screwdem.run_case(scene, out, threads=1)
    return screwdem.RunFile(out)


def test_timeseries_follow_free_fall(free_fall_run):
    ts = free_fall_run.timeseries()
    assert ts.units["kinetic_energy"] == "J" and ts.units["time"] == "s"
    t = ts["time"]
    assert ts.rows == len(t) >= 10
    assert t[-1] == pytest.approx(0.1, abs=1e-4)
    m = 4 / 3 * np.pi * 0.002**3 * 2500.0
    assert ts["kinetic_energy"] == pytest.approx(3 * 0.5 * m * (G * t) ** 2, rel=1e-9, abs=1e-18)
    assert np.all(ts["contact_count"] == 0)


def test_snapshots_follow_free_fall(free_fall_run):
    assert free_fall_run.snapshot_count() >= 3
    times = free_fall_run.snapshot_times()
    assert np.all(np.diff(times) >= 0)  # the last step may be written twice (scheduled, then final)
    z_start = {1: 0.15, 2: 0.12, 3: 0.11}  # examples/free_fall.csv, at rest at t = 0
    for k in (0, -1):
        s = free_fall_run.snapshot(k)
        assert s.time == pytest.approx(times[k])
        expected = [z_start[i] - 0.5 * G * s.time**2 for i in s["id"].tolist()]
        assert s["position"][:, 2] == pytest.approx(expected, rel=1e-9)
        assert s["velocity"][:, 2] == pytest.approx(np.full(3, -G * s.time), rel=1e-9, abs=1e-15)
    assert free_fall_run.snapshot(-1).time == pytest.approx(0.1, abs=1e-4)


def test_cg_fields_conserve_mass(free_fall_run):
    assert free_fall_run.cg_names() == ["box"]
    cg = free_fall_run.cg_field("box")
    assert cg.axis_names == ["x", "y", "z"]
    (nx, x), (ny, y), (nz, z) = cg.coordinates()
    assert x == pytest.approx(0.01 + 0.02 * np.arange(5)) and len(z) == 10
    assert cg.units["density"] == "kg/m^3"
    assert cg["density"].shape == (5, 1, 10)
    # The normalised kernel spreads each particle's mass without loss: sum(rho dV) = 3 m.
    m = 4 / 3 * np.pi * 0.002**3 * 2500.0
    assert (cg["density"] * cg["cell_volume"]).sum() == pytest.approx(3 * m, rel=1e-6)
    assert cg.attrs["samples"] > 10


def test_feed_rate_series_of_a_uniform_discharge(tmp_path):
    # A table written as screwdem does (/outlet/removed, committed rows in attribute "rows"):
    # 1 g removed every 10 ms from t = 5 ms: the rate in 0.1 s bins is 0.1 kg/s. Also one particle
    # lost through an open box face (outlet -1, not fed) and, after the committed rows, the row of
    # a killed writer (1 kg at t = 1.0 s) that readers must not see.
    import h5py

    n = 200
    rows = np.zeros((n + 2, 11))
    rows[:n, 0] = 0.005 + 0.01 * np.arange(n)
    rows[:n, 2] = 1e-3
    rows[n] = [0.5, n, 1e-3, 0, 0, 0, 0, 0, 0, 0, -1]   # lost through a box face
    rows[n + 1] = [1.0, n + 1, 1.0, 0, 0, 0, 0, 0, 0, 0, 0]  # uncommitted
    rows[:, 1] = np.arange(n + 2)
    with h5py.File(tmp_path / "run.h5", "w") as f:
        f.create_group("timeseries").attrs["rows"] = 0
        d = f.create_dataset("outlet/removed", data=rows)
        d.attrs["columns"] = "time,id,mass,radius,x,y,z,vx,vy,vz,outlet"
        d.attrs["units"] = "s,1,kg,m,m,m,m,m/s,m/s,m/s,1"
        d.attrs["rows"] = n + 1
    run = screwdem.RunFile(str(tmp_path))
    assert len(run.table()["time"]) == n + 1
    removed = run.removed()
    assert len(removed["time"]) == n and removed.units["mass"] == "kg"
    t, q = run.feed_rate_series(0.1, start_time=0.0, end_time=2.0)
    assert len(t) == 20
    assert t[0] == pytest.approx(0.05)
    assert q == pytest.approx(np.full(20, 0.1), rel=1e-12)


def test_missing_datasets_are_named(free_fall_run):
    with pytest.raises(KeyError, match="fields"):
        free_fall_run.cg_field("nope")
    with pytest.raises(KeyError, match="wall"):
        free_fall_run.wall_series("screw")
    with pytest.raises(FileNotFoundError, match="run.h5"):
        screwdem.RunFile("/nonexistent/run")
