// Screw generator: one closed, outward-oriented solid whose volume and surface converge to the
// exact shaft ∪ helical flight at second order in the resolution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/geometry/screw.hpp"
#include "screwdem/geometry/validation.hpp"

using namespace screwdem;
using namespace screwdem::geometry;

namespace {

/// Exact volume derived independently: shaft cylinder π R_s² L plus, per start, the flight
/// ∫_0^{2πN} ∫_{R_s}^{R_f} ∫_{x_c - t/2}^{x_c + t/2} r dx dr dθ = 2πN t (R_f² - R_s²)/2, whatever x_c(θ).
double analytic_volume(const ScrewParams& p) {
    return pi * p.shaft_radius * p.shaft_radius * p.shaft_length +
           p.starts * p.turns * p.flight_thickness * pi *
               (p.flight_radius * p.flight_radius - p.shaft_radius * p.shaft_radius);
}

ScrewParams scaled(ScrewParams p, int k) {
    p.segments_per_turn *= k;
    p.shaft_segments *= k;
    p.radial_segments *= k;
    return p;
}

ScrewParams coarse() {
    ScrewParams p;  // LIGGGHTS reference screw (make_screw_stl.py defaults)
    p.segments_per_turn = 32;
    p.shaft_segments = 24;
    p.radial_segments = 2;
    p.shaft_axial_segments = 17;
    return p;
}

}  // namespace

TEST(Screw, IsOneClosedConsistentlyOrientedSolidWithoutSelfIntersections) {
    const GeneratedMesh g = generate_screw(ScrewParams{});
    const ValidationReport r = validate_mesh(g.mesh);
    EXPECT_TRUE(r.closed());
    EXPECT_EQ(r.components, 1u) << "shaft and flight must be united";
    EXPECT_EQ(r.inconsistent_edges, 0u);
    EXPECT_EQ(r.degenerate_faces, 0u);
    EXPECT_EQ(r.duplicate_faces, 0u);
    ASSERT_TRUE(r.self_intersection_checked);
    EXPECT_EQ(r.self_intersecting_pairs, 0u);
    EXPECT_TRUE(r.valid_solid());
    EXPECT_GT(r.signed_volume, 0.0) << "outward normals give a positive volume";
    EXPECT_TRUE(g.closed);
}

TEST(Screw, VolumeConvergesQuadraticallyToAnalytic) {
    const ScrewParams p = coarse();
    const double v = analytic_volume(p);
    double err[3];
    for (int i = 0; i < 3; ++i) err[i] = std::abs(generate_screw(scaled(p, 1 << i)).mesh_volume - v) / v;
    EXPECT_LT(err[2], 1e-3);
    // Chord errors scale as 1/n²: doubling the resolution divides the error by ~4.
    EXPECT_GT(err[0] / err[1], 3.0);
    EXPECT_GT(err[1] / err[2], 3.0);
    RecordProperty("rel_volume_errors",
                   std::to_string(err[0]) + " " + std::to_string(err[1]) + " " + std::to_string(err[2]));
}

TEST(Screw, DoubleStartVariablePitchVolume) {
    ScrewParams p;
    p.starts = 2;
    p.turns = 2.0;
    p.pitch = 0.06;
    p.pitch_end = 0.04;
    p.flight_thickness = 0.003;
    // Axial extent of a linearly varying pitch: N (p0 + p1)/2 = 0.1 m.
    EXPECT_NEAR(flight_centre_x(p, 2.0 * pi * p.turns) - flight_centre_x(p, 0.0), 0.1, 1e-15);
    const GeneratedMesh g = generate_screw(p);
    const ValidationReport r = validate_mesh(g.mesh);
    EXPECT_TRUE(r.valid_solid());
    EXPECT_EQ(r.components, 1u);
    // At the default resolution the chord error is -2.9e-3 on the shaft (48-gon); the flights are
    // 36 % of the volume, so a wrong starts or pitch law would show as an error of > 10 %.
    EXPECT_NEAR(g.mesh_volume / analytic_volume(p), 1.0, 3e-3);
    // The flight grid vertices (ρ > R_s) lie on the exact variable-pitch, two-start surface.
    double worst = 0.0;
    for (const Vec3& v : g.mesh.vertices)
        if (std::hypot(v.y, v.z) > 1.001 * p.shaft_radius)
            worst = std::max(worst, std::abs(screw_signed_distance(p, v)));
    EXPECT_LT(worst, 1e-10);
    // Mid-thickness points of the second start (ψ = θ + π) are inside; half a local pitch / 2 away are not.
    for (double th : {1.0, 5.0, 11.0}) {
        const double psi = th + pi, r = 0.016, x = flight_centre_x(p, th);
        EXPECT_TRUE(inside_screw(p, {x, r * std::cos(psi), r * std::sin(psi)}));
        const double gap = 0.25 * pitch_at(p, th / (2.0 * pi));
        EXPECT_FALSE(inside_screw(p, {x + gap, r * std::cos(psi), r * std::sin(psi)}));
    }
}

TEST(Screw, DeviationFromExactSurfaceDecreasesQuadratically) {
    const ScrewParams p = coarse();
    const double d1 = generate_screw(p).max_deviation;
    const double d2 = generate_screw(scaled(p, 2)).max_deviation;
    const double d4 = generate_screw(scaled(p, 4)).max_deviation;
    // The shaft's chord sagitta R_s (1 - cos(π/n)) is a lower bound (edge midpoints are sampled).
    EXPECT_GE(d1, 0.999 * p.shaft_radius * (1.0 - std::cos(pi / p.shaft_segments)));
    EXPECT_GT(d1 / d2, 3.0);
    EXPECT_GT(d2 / d4, 3.0);
    EXPECT_LT(d4, 2e-5);
}

TEST(Screw, VerticesLieOnTheExactSurface) {
    // Flight grid vertices (ρ > R_s) are placed on the exact helicoid faces and rims; shaft and cap
    // vertices on the exact cylinder and planes. Only the corefinement's intersection points (on
    // the shaft chords, ρ ≤ R_s) may sit off the exact surface, by at most the shaft's sagitta plus
    // the flight's chord error there.
    const ScrewParams p;
    const GeneratedMesh g = generate_screw(p);
    double worst_grid = 0.0;
    int n_grid = 0;
    for (const Vec3& v : g.mesh.vertices) {
        if (std::hypot(v.y, v.z) > 1.001 * p.shaft_radius) {
            worst_grid = std::max(worst_grid, std::abs(screw_signed_distance(p, v)));
            ++n_grid;
        }
    }
    EXPECT_GT(n_grid, 2 * 192 * 4);
    EXPECT_LT(worst_grid, 1e-10);
}

TEST(Screw, RejectsInvalidParameters) {
    ScrewParams p;
    p.flight_thickness = 0.06;  // thicker than the pitch: turns would overlap
    EXPECT_THROW(generate_screw(p), InputError);
    p = ScrewParams{};
    p.turns = 4.0;  // 4 turns of 0.05 m do not fit on the 0.168 m shaft from x = 0.009 m
    try {
        generate_screw(p);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "flight_start");
    }
    p = ScrewParams{};
    p.flight_radius = 0.5 * p.shaft_radius;
    EXPECT_THROW(generate_screw(p), InputError);
    p = ScrewParams{};
    p.starts = 3;
    EXPECT_THROW(generate_screw(p), InputError);
}
