"""Cases and simulations from Python: free fall against z0 - g t^2 / 2, views without copies,
input errors."""
import numpy as np
import pytest

import screwdem
from conftest import G


def test_free_fall_positions_and_energy(free_fall_case):
    scene = screwdem.load_case(free_fall_case)
    assert scene.gravity == [0.0, 0.0, -G]
    sim = screwdem.Simulation(scene, threads=1)
    assert sim.particle_count == 3
    ids0 = sim.id.copy()
    z0 = dict(zip(ids0.tolist(), sim.position[:, 2].copy()))
    assert np.all(sim.velocity == 0.0)
    sim.advance_to(0.08)
    t = sim.time
    assert t == pytest.approx(0.08, abs=sim.dt)
    # Velocity Verlet is exact for a constant force: z = z0 - g t^2 / 2, v = -g t.
    for i, pid in enumerate(sim.id.tolist()):
        assert sim.position[i, 2] == pytest.approx(z0[pid] - 0.5 * G * t * t, rel=1e-12)
    assert sim.velocity[:, 2] == pytest.approx(np.full(3, -G * t), rel=1e-12)
    # No horizontal motion: x, y as in examples/free_fall.csv.
    x_of_id = {1: 0.02, 2: 0.05, 3: 0.08}
    assert sim.position[:, 0] == pytest.approx([x_of_id[i] for i in sim.id.tolist()], abs=1e-15)
    assert sim.position[:, 1] == pytest.approx(np.full(3, 0.05), abs=1e-15)
    d = sim.diagnostics()
    assert d["contacts"] == 0
    assert d["kinetic_energy"] == pytest.approx(0.5 * sim.mass.sum() * (G * t) ** 2, rel=1e-12)
    # Masses of 2 mm glass beads: 4/3 pi R^3 rho.
    assert sim.mass == pytest.approx(np.full(3, 4 / 3 * np.pi * 0.002**3 * 2500.0), rel=1e-14)


def test_particle_arrays_are_read_only_views_of_the_store(free_fall_case):
    sim = screwdem.Simulation(screwdem.load_case(free_fall_case), threads=1)
    a = sim.position
    b = sim.position
    assert a.shape == (3, 3) and a.dtype == np.float64
    assert not a.flags.owndata and not a.flags.writeable
    assert np.shares_memory(a, b)  # the same storage, not two copies
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    # The view keeps the simulation alive after the last Python reference to it is gone.
    del sim
    assert a[:, 2].max() == pytest.approx(0.15)


def test_overrides_and_input_errors(free_fall_case):
    scene = screwdem.load_case(free_fall_case, ["time.end_time=0.05", "domain.gravity=[0.0, 0.0, -1.0]"])
    assert scene.end_time == 0.05
    sim = screwdem.Simulation(scene)
    sim.advance(100)
    assert sim.velocity[0, 2] == pytest.approx(-1.0 * sim.time, rel=1e-12)
    with pytest.raises(screwdem.InputError, match="restitutoin|did you mean"):
        screwdem.load_case(free_fall_case, ["interactions.0.restitutoin=0.5"])
    with pytest.raises(ValueError, match="end_time"):  # InputError is a ValueError naming the key
        screwdem.load_case(free_fall_case, ["time.end_time=-1"])
    with pytest.raises(screwdem.InputError, match="free_fall.toml"):  # and the file it read
        screwdem.load_case_from_string("[domain]\nlo = [0, 0]\n", free_fall_case)


def test_check_case_reports_the_rayleigh_time(free_fall_case):
    scene = screwdem.load_case(free_fall_case)
    text = screwdem.check_case(scene)
    sim = screwdem.Simulation(scene)
    t_r = screwdem.rayleigh_time(0.002, 5e6, 0.3, 2500.0)
    assert sim.time_scales["rayleigh_time"] == pytest.approx(t_r, rel=1e-12)
    assert sim.dt == pytest.approx(0.1 * t_r, rel=1e-12)  # rayleigh_fraction = 0.1 in the case
    assert "Rayleigh" in text or "rayleigh" in text
