// Hard case 1 of issue 3: a bead pinched between the flight tip and the barrel while the screw
// turns (cases/stability/pinch.toml). Clearance c = R_b - R_f = 1.8 mm = 1.2 R < 2 R.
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

/// The exact geometry of cases/stability/pinch.toml (keep in sync with the file).
geometry::ScrewParams pinch_screw() {
    geometry::ScrewParams p;
    p.x0 = 0.001;
    p.shaft_radius = 0.008;
    p.shaft_length = 0.118;
    p.flight_radius = 0.0232;
    p.pitch = 0.05;
    p.flight_thickness = 0.002;
    p.turns = 2.0;
    p.flight_start = 0.01;
    p.segments_per_turn = 64;
    return p;
}

geometry::BarrelParams pinch_barrel() {
    geometry::BarrelParams b;
    b.x0 = 0.0;
    b.radius = 0.025;
    b.length = 0.12;
    b.segments = 64;
    return b;
}

/// Axial offset of body-frame point xb from the nearest flight mid-surface at its angle [m]
/// (> 0: on the +x side, ahead of the pushing face for this rotation sense).
double offset_from_flight(const geometry::ScrewParams& p, const Vec3& xb) {
    double theta = std::atan2(xb.z, xb.y) - p.phase;
    theta = std::fmod(theta, 2 * pi);
    if (theta < 0) theta += 2 * pi;
    double best = 1e300;
    for (int k = -1; k <= static_cast<int>(p.turns) + 1; ++k) {
        const double d = xb.x - geometry::flight_centre_x(p, theta + 2 * pi * k);
        if (std::abs(d) < std::abs(best)) best = d;
    }
    return best;
}

}  // namespace

TEST(StabilityPinch, BeadInTipClearanceIsCarriedOrSqueezedWithBoundedOverlap) {
    const auto sc = load_stability_case("pinch.toml");
    sim::Simulation s(sc, 1);
    ASSERT_EQ(s.particles().size(), 1u);
    ASSERT_EQ(s.mesh_count(), 2u);
    const auto p = pinch_screw();
    const auto b = pinch_barrel();
    const double omega = -120.0 * 2 * pi / 60.0;  // rad/s, as the case's rpm
    const double R = s.particles().radius[0];
    const double m = s.particles().mass[0];
    ASSERT_LT(b.radius - p.flight_radius, 2 * R) << "the case must pinch: clearance below the diameter";

    // Start exactly at the intended place, at rest: bottom of the barrel, 0.15 mm above it.
    auto& ps = s.mutable_particles();
    ps.position[0] = {0.0515, 0.0, -0.02335};
    ps.velocity[0] = {};
    ps.angular_velocity[0] = {};
    s.invalidate_neighbours();
    const double x_start = ps.position[0].x;
    const double s_start = offset_from_flight(p, ps.position[0]);
    ASSERT_GT(s_start, 0.0);

    // Energy bound: a rigid wall moving at speed u can at most reflect the relative velocity
    // (e <= 1), so the bead is never faster than 2 u_max with u_max = |omega| R_b (fastest wall
    // point that can touch it); rolling adds at most 2/5 of the translational energy (solid sphere,
    // I = 2/5 m R^2, |omega_p| R <= |v| when rolling); gravity can add at most m g 2 R_b.
    const double u_max = std::abs(omega) * b.radius;
    const double e_bound = 1.4 * 0.5 * m * (2 * u_max) * (2 * u_max) + m * 9.81 * 2 * b.radius;
    // Exact-surface bound: contact overlap < 0.05 R, and the mesh chords lie at most one sagitta
    // inside the exact convex surfaces (barrel wall inscribed polygon; flight rim / shaft chords).
    const double tol = 0.05 * R + std::max(chord_sagitta(b.radius, b.segments),
                                           chord_sagitta(p.flight_radius, p.segments_per_turn));

    double max_overlap = 0.0, max_energy = 0.0, min_barrel = 1e300, min_screw = 1e300;
    std::uint64_t steps_in_wall_contact = 0;
    const auto n_steps = static_cast<std::uint64_t>(0.25 / s.dt());  // half a revolution
    for (std::uint64_t k = 0; k < n_steps; ++k) {
        s.step();
        ASSERT_EQ(s.particles().size(), 1u) << "bead lost at step " << k;
        const Vec3 x = s.particles().position[0];
        ASSERT_TRUE(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z)) << "step " << k;
        const auto d = s.diagnostics();
        max_overlap = std::max(max_overlap, d.max_overlap_ratio);
        max_energy = std::max(max_energy, d.kinetic_energy + d.rotational_energy);
        if (d.wall_contacts >= 2) ++steps_in_wall_contact;
        min_barrel = std::min(min_barrel, geometry::barrel_signed_distance(b, x));
        min_screw = std::min(min_screw, geometry::screw_signed_distance(p, to_body_x(x, omega * s.time())));
    }
    const Vec3 x_end = s.particles().position[0];
    const double s_end = offset_from_flight(p, to_body_x(x_end, omega * s.time()));
    const double carried = x_end.x - x_start;
    RecordProperty("max_overlap_ratio", std::to_string(max_overlap));
    std::printf(
        "[pinch] steps %llu dt %.3e: max overlap/R %.4g, max energy %.3e J (bound %.3e), "
        "min exact distance/R barrel %.4f screw %.4f, steps touching both walls %llu, carried %.4f m, "
        "end offset from flight %.4f m\n",
        static_cast<unsigned long long>(n_steps), s.dt(), max_overlap, max_energy, e_bound, min_barrel / R,
        min_screw / R, static_cast<unsigned long long>(steps_in_wall_contact), carried, s_end);

    EXPECT_LT(max_overlap, 0.05);    // issue 3: overlap below 5 % of R at the case's dt
    EXPECT_LT(max_energy, e_bound);  // no energy created by the pinch
    EXPECT_GT(min_barrel, R - tol);  // never pushed into / through the barrel wall
    EXPECT_GT(min_screw, R - tol);   // nor into the screw
    EXPECT_GT(steps_in_wall_contact, 0u) << "the case must actually pinch the bead (flight and barrel at once)";
    // Carried: still ahead of the flight and moved along +x with it (the flight advances
    // pitch x |omega| / 2 pi x 0.25 s = 25 mm; require a fifth of that); or squeezed: now behind it.
    const bool carried_along = s_end > 0 && carried > 0.005;
    const bool squeezed_through = s_end < 0;
    EXPECT_TRUE(carried_along || squeezed_through) << "carried " << carried << " m, offset " << s_end << " m";
}
