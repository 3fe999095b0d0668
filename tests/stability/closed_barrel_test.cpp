// Hard case 5 of issue 3: mass conservation in closed geometry (cases/stability/closed_barrel.toml).
// A closed barrel with a screw at 300 rpm and 400 soft beads; after 3 revolutions no bead has
// left: all are still in the box, inside the EXACT barrel and outside the EXACT (rotated) screw.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "screwdem/geometry/barrel.hpp"
#include "screwdem/geometry/screw.hpp"
#include "screwdem/sim/simulation.hpp"
#include "stability_support.hpp"

using namespace screwdem;
using namespace screwdem::stability_test;

namespace {

/// The exact geometry of cases/stability/closed_barrel.toml (keep in sync with the file).
geometry::BarrelParams cb_barrel() {
    geometry::BarrelParams b;
    b.x0 = 0.0;
    b.radius = 0.025;
    b.length = 0.08;
    b.closed_start = b.closed_end = true;
    b.segments = 64;
    return b;
}

geometry::ScrewParams cb_screw() {
    geometry::ScrewParams p;
    p.x0 = 0.001;
    p.shaft_radius = 0.008;
    p.shaft_length = 0.078;
    p.flight_radius = 0.022;
    p.pitch = 0.03;
    p.flight_thickness = 0.002;
    p.turns = 2.0;
    p.flight_start = 0.01;
    p.segments_per_turn = 64;
    return p;
}

}  // namespace

TEST(StabilityClosedBarrel, NoBeadLeavesTheBarrelOrEntersTheScrewInThreeRevolutions) {
    const auto sc = load_stability_case("closed_barrel.toml");
    sim::Simulation s(sc, 1);
    const auto b = cb_barrel();
    const auto p = cb_screw();
    const double omega = 300.0 * 2 * pi / 60.0;  // rad/s, the case's rpm
    const std::size_t n0 = s.particles().size();
    ASSERT_EQ(n0, 400u);
    std::size_t screw = s.mesh_count();
    for (std::size_t k = 0; k < s.mesh_count(); ++k)
        if (s.mesh_name(k) == "screw") screw = k;
    ASSERT_LT(screw, s.mesh_count());

    // Bound, per sample: a centre lies at least R - δ_max - sagitta from each exact surface, δ_max
    // the deepest contact overlap of that step (diagnostics). A bead nearer the mesh than R is in
    // contact with it, so its mesh distance is R - δ >= R - δ_max; the exact barrel lies outside
    // its inscribed mesh, and the exact screw at most one chord sagitta r (1 - cos(pi/segments))
    // beyond its mesh (flight rim, shaft; the flight faces are meshed on the helicoid's rulings).
    // A bead that slipped through a wall, or sits inside it unseen by the contact search, breaks it.
    // (The exact screw distance is costly, ~1 ms a call: 4 samples.)
    const double R = s.particles().radius[0];
    const double sag = std::max({chord_sagitta(b.radius, b.segments), chord_sagitta(p.flight_radius, p.segments_per_turn),
                                 chord_sagitta(p.shaft_radius, p.shaft_segments)});

    double min_barrel = 1e300, min_screw = 1e300, max_overlap = 0.0, min_margin = 1e300, vertex_error = 0.0;
    std::size_t below = 0;
    const auto n_steps = static_cast<std::uint64_t>(sc.time.end_time / s.dt());
    for (std::uint64_t k = 1; k <= n_steps; ++k) {
        s.step();
        const bool sample = k % (n_steps / 4) == 0 || k == n_steps;
        if (k % 10 != 0 && !sample) continue;
        const auto d = s.diagnostics();
        max_overlap = std::max(max_overlap, d.max_overlap_ratio);  // every 10th step
        if (!sample) continue;
        const auto& ps = s.particles();
        ASSERT_EQ(ps.size(), n0) << "beads lost by step " << k;
        const double a = omega * s.time();
        const double bound = R * (1.0 - d.max_overlap_ratio) - sag;
        for (std::size_t i = 0; i < ps.size(); ++i) {
            const Vec3 x = ps.position[i];
            ASSERT_TRUE(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z)) << "step " << k;
            const double db = geometry::barrel_signed_distance(b, x);
            const double ds = geometry::screw_signed_distance(p, to_body_x(x, a));
            min_barrel = std::min(min_barrel, db / R);
            min_screw = std::min(min_screw, ds / R);
            min_margin = std::min(min_margin, (std::min(db, ds) - bound) / R);
            if (db < bound || ds < bound) ++below;
        }
        if (k == n_steps / 4) {
            // The body-frame map must be right, else the screw check means nothing: here (0.75
            // rev, far from a whole turn) the simulation's screw vertices, mapped back, lie on the
            // exact screw; a wrong sense would put them ~2 R_f sin(a) = cm off.
            const auto world = s.mesh_in_world(screw);
            for (std::size_t v = 0; v < world.vertices.size(); v += 37)
                vertex_error = std::max(vertex_error,
                                        std::abs(geometry::screw_signed_distance(p, to_body_x(world.vertices[v], a))));
        }
    }
    std::printf(
        "[closed barrel] %llu steps (%.3f s, %.2f rev), %zu beads kept of %zu, max overlap/R %.4f, "
        "min exact distance / R: barrel %.4f, screw %.4f, min margin over bound / R %.4f, below bound %zu, "
        "mapped vertex error %.2e m\n",
        static_cast<unsigned long long>(n_steps), s.time(), omega * s.time() / (2 * pi), s.particles().size(), n0,
        max_overlap, min_barrel, min_screw, min_margin, below, vertex_error);
    EXPECT_LT(vertex_error, 1e-4);        // mesh vertices on the exact surface within the generator's deviation
    EXPECT_EQ(s.particles().size(), n0);  // mass conservation: nothing removed
    EXPECT_EQ(s.remover().removed_count(), 0u);
    EXPECT_LT(max_overlap, 0.5);  // the engine's own runaway threshold (check_health)
    EXPECT_EQ(below, 0u);         // no bead deeper in a wall than its contact overlap
    EXPECT_GT(min_barrel, 0.5);   // every centre well inside the exact barrel ...
    EXPECT_GT(min_screw, 0.5);    // ... and well outside the exact screw
}
