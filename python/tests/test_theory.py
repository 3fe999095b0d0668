"""Theory functions of the module against closed-form values computed here, independently."""
import math

import numpy as np
import pytest

import screwdem


def test_rayleigh_time_matches_li_xu_thornton_formula():
    # t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)) (Li, Xu & Thornton 2005, eq. 3)
    R, E, nu, rho = 0.002, 5e6, 0.3, 2500.0
    G = E / (2 * (1 + nu))
    expected = math.pi * R * math.sqrt(rho / G) / (0.1631 * nu + 0.8766)
    assert screwdem.rayleigh_time(R, E, nu, rho) == pytest.approx(expected, rel=1e-14)
    # Element-wise on arrays, linear in R.
    radii = np.array([0.001, 0.002, 0.004])
    t = screwdem.rayleigh_time(radii, E, nu, rho)
    assert t.shape == (3,)
    assert t / radii == pytest.approx(np.full(3, expected / R), rel=1e-14)


def test_plug_flow_ratios_at_the_optimum_helix_angle():
    # x = pi: v_z / (omega R_b) = pi^2 / (2 pi^2) = 1/2 and Omega_plug / omega = 1/2.
    assert screwdem.plug_axial_velocity_ratio(math.pi) == pytest.approx(0.5, rel=1e-15)
    assert screwdem.plug_angular_velocity_ratio(math.pi) == pytest.approx(0.5, rel=1e-15)
    x = np.linspace(0.1, 10, 50)
    v = screwdem.plug_axial_velocity_ratio(x)
    assert v == pytest.approx(math.pi * x / (math.pi**2 + x**2), rel=1e-14)
    assert x[np.argmax(v)] == pytest.approx(math.pi, abs=0.11)


def test_plug_flow_feed_rate_of_thin_flights():
    # Without flight blockage (e -> 0) the open area is the annulus and Q_m = rho phi v_z A.
    Rb, Rs, p, omega, phi, rho = 0.02, 0.006, 0.04, 2 * math.pi, 0.6, 2500.0
    r = screwdem.plug_flow(barrel_radius=Rb, shaft_radius=Rs, pitch=p, flight_thickness=0.0,
                           starts=1, omega=omega, phi=phi, rho_p=rho)
    x = p / (2 * Rb)
    vz = omega * Rb * math.pi * x / (math.pi**2 + x**2)
    area = math.pi * (Rb**2 - Rs**2)
    assert r["x"] == pytest.approx(x, rel=1e-15)
    assert r["axial_velocity"] == pytest.approx(vz, rel=1e-14)
    assert r["open_area"] == pytest.approx(area, rel=1e-14)
    assert r["mass_feed_rate"] == pytest.approx(rho * phi * vz * area, rel=1e-14)
    assert r["helix_angle"] == pytest.approx(math.atan(p / (2 * math.pi * Rb)), rel=1e-14)
    # Flights of thickness e block (2 pi e / p) int_Rs^Rb sqrt(r^2 + c^2) dr, c = p / (2 pi).
    e = 0.002
    c = p / (2 * math.pi)
    F = lambda s: 0.5 * (s * math.sqrt(s * s + c * c) + c * c * math.asinh(s / c))
    blocked = 2 * math.pi * e / p * (F(Rb) - F(Rs))
    thick = screwdem.plug_flow(barrel_radius=Rb, shaft_radius=Rs, pitch=p, flight_thickness=e)
    assert thick["open_area"] == pytest.approx(area - blocked, rel=1e-9)


def test_plug_flow_rejects_impossible_geometry():
    with pytest.raises(ValueError):
        screwdem.plug_flow(barrel_radius=0.01, shaft_radius=0.02)


def test_critical_pressure_is_the_seed_law_and_its_inverse():
    # Pi(phi) = alpha (phi - phi_min)^n1 / (phi_max - phi)^n2, 0 below phi_min (seed eq. 4.1).
    a, lo, hi = 30.0, 0.65, 0.82
    phi = np.array([0.60, 0.65, 0.70, 0.76, 0.80])
    expected = np.where(phi > lo, a * np.clip(phi - lo, 0, None) ** 2 / (hi - phi), 0.0)
    assert screwdem.critical_pressure(phi) == pytest.approx(expected, rel=1e-14, abs=0)
    assert screwdem.critical_pressure(0.76, alpha=60.0) == pytest.approx(2 * expected[3], rel=1e-14)
    # dPi/dphi by central differences.
    h = 1e-6
    d = (screwdem.critical_pressure(0.76 + h) - screwdem.critical_pressure(0.76 - h)) / (2 * h)
    assert screwdem.critical_pressure_d1(0.76) == pytest.approx(d, rel=1e-7)
    # The inverse returns the packing fraction.
    assert screwdem.critical_packing_fraction(expected[3]) == pytest.approx(0.76, rel=1e-12)


def test_couette_solution_meets_its_boundary_conditions():
    p = screwdem.CouetteParams()
    s = screwdem.solve_couette(p)
    assert s["newton_phi"]["converged"] and s["newton_u"]["converged"]
    assert s["phi"][0] == pytest.approx(p.phi_inner, abs=1e-12)
    assert s["phi"][-1] == pytest.approx(p.phi_outer, abs=1e-12)
    assert s["mean_phi"] == pytest.approx(p.phi_mean, abs=1e-10)
    assert s["r"][0] == pytest.approx(p.r_i) and s["r"][-1] == pytest.approx(p.r_o)
    assert abs(s["u"][-1]) < 1e-12  # no slip at the fixed outer cylinder (seed eq. 3.5)


def test_janssen_fit_recovers_an_exponential():
    zeta = np.linspace(0, 0.1, 12)
    sigma = 800.0 * np.exp(-25.0 * zeta)
    f = screwdem.fit_janssen(zeta, sigma)
    assert f["sigma0"] == pytest.approx(800.0, rel=1e-10)
    assert f["decay_rate"] == pytest.approx(25.0, rel=1e-10)
