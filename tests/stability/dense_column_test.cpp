// Hard case 3 of issue 3: a dense column of stiff beads (E = 1e9 Pa) pressed into the closed end
// of the barrel by a screw at 1200 rpm, with dt AT the stability limit the engine reports
// (cases/stability/dense_column.toml). The kinetic energy stays bounded: no runaway.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "screwdem/geometry/barrel.hpp"
#include "screwdem/sim/simulation.hpp"
#include "stability_support.hpp"

using namespace screwdem;
using namespace screwdem::stability_test;

TEST(StabilityDenseColumn, StiffColumnUnderFastScrewAtStabilityLimitStaysBounded) {
    // dt = the reported stability limit (0.2 t_c at 6 m/s, or 0.5 t_Rayleigh, whichever is smaller).
    double limit;
    {
        const auto probe_scene = load_stability_case("dense_column.toml");  // the Simulation keeps a reference
        sim::Simulation probe(probe_scene, 1);
        limit = probe.time_scales().stability_limit;
    }
    char set_dt[64];
    std::snprintf(set_dt, sizeof set_dt, "time.dt=%.17g", limit);
    const auto sc = load_stability_case("dense_column.toml", {set_dt});
    sim::Simulation s(sc, 1);
    ASSERT_DOUBLE_EQ(s.dt(), limit);
    const std::size_t n0 = s.particles().size();
    ASSERT_EQ(n0, 230u);

    geometry::BarrelParams b;  // the case's barrel
    b.radius = 0.025;
    b.length = 0.06;
    const double omega = 1200.0 * 2 * pi / 60.0, flight_radius = 0.022;
    double mass = 0.0;
    for (double m : s.particles().mass) mass += m;
    // Energy ceiling: one bead hit by a rigid wall moving at u leaves at most at 2 u (the wall at
    // most reflects the relative velocity, e <= 1), rotation adds at most 2/5 (solid sphere,
    // |omega_p| R <= |v| when rolling), gravity at most M g 2 R_b; with u = omega R_f, the fastest
    // wall point. For a dense many-body packing this is a physical ceiling, not a theorem (contacts
    // dissipate, e < 1, and the screw does work slowly); a runaway of the explicit integrator at
    // the stability limit grows exponentially and crosses it within a few hundred steps.
    const double u = omega * flight_radius;
    const double e_bound = 1.4 * 0.5 * mass * (2 * u) * (2 * u) + mass * 9.81 * 2 * b.radius;

    const std::uint64_t n_steps = 4000;  // 0.6 revolution
    double max_energy = 0.0, max_overlap = 0.0, energy_last_quarter = 0.0, min_barrel = 1e300;
    for (std::uint64_t k = 1; k <= n_steps; ++k) {
        s.step();
        const auto d = s.diagnostics();
        ASSERT_TRUE(std::isfinite(d.kinetic_energy) && std::isfinite(d.rotational_energy)) << "step " << k;
        const double e = d.kinetic_energy + d.rotational_energy;
        max_energy = std::max(max_energy, e);
        max_overlap = std::max(max_overlap, d.max_overlap_ratio);
        if (k > 3 * n_steps / 4) energy_last_quarter = std::max(energy_last_quarter, e);
    }
    s.check_health(0.05);  // throws on NaN/Inf or an overlap above 5 % of R
    ASSERT_EQ(s.particles().size(), n0);
    for (const Vec3& x : s.particles().position)
        min_barrel = std::min(min_barrel, geometry::barrel_signed_distance(b, x));
    const double R = s.particles().radius[0];
    std::printf(
        "[dense column] %zu beads, %llu steps at dt = %.4g s (stability limit), %.2f rev: max KE+rot %.3e J "
        "(bound %.3e J), last quarter %.3e J, max overlap/R %.4f, min exact barrel distance/R %.4f\n",
        n0, static_cast<unsigned long long>(n_steps), s.dt(), omega * s.time() / (2 * pi), max_energy, e_bound,
        energy_last_quarter, max_overlap, min_barrel / R);
    EXPECT_LT(max_energy, e_bound);
    EXPECT_LT(max_overlap, 0.05);
    EXPECT_GT(min_barrel, 0.9 * R);  // stiff: overlaps tiny, every centre ~R inside the exact barrel
}
