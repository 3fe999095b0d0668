// Barrel, exit slot, inlet openings and hopper: orientation (normals into the particle space),
// volumes and areas against closed-form polygon values.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/geometry/barrel.hpp"
#include "screwdem/geometry/validation.hpp"

using namespace screwdem;
using namespace screwdem::geometry;

namespace {
Vec3 normal_of(const TriangleMesh& m, const std::array<std::uint32_t, 3>& t) {
    return cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]);
}
Vec3 centroid(const TriangleMesh& m, const std::array<std::uint32_t, 3>& t) {
    return (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
}
}  // namespace

TEST(Barrel, ClosedCanWithInwardNormalsHasPolygonPrismVolume) {
    BarrelParams b;
    const GeneratedMesh g = generate_barrel(b);
    const ValidationReport r = validate_mesh(g.mesh);
    EXPECT_TRUE(r.closed());
    EXPECT_EQ(r.inconsistent_edges, 0u);
    EXPECT_EQ(r.self_intersecting_pairs, 0u);
    // Inscribed n-gon prism: V = (n/2) R² sin(2π/n) L; inward normals make the signed volume negative.
    const double n = b.segments;
    EXPECT_NEAR(g.mesh_volume, -0.5 * n * b.radius * b.radius * std::sin(2.0 * pi / n) * b.length, 1e-15);
    // Every cylinder triangle's normal points towards the axis, every cap's normal into the can.
    for (const auto& t : g.mesh.triangles) {
        const Vec3 c = centroid(g.mesh, t), nn = normal_of(g.mesh, t);
        if (c.x > 1e-9 && c.x < b.length - 1e-9) {
            EXPECT_LT(nn.y * c.y + nn.z * c.z, 0.0);
        } else {
            EXPECT_GT(nn.x * (0.5 * b.length - c.x), 0.0);
        }
    }
    // Sagitta R (1 - cos(π/n)) is the deviation of chord midpoints from the exact cylinder.
    EXPECT_NEAR(g.max_deviation, b.radius * (1.0 - std::cos(pi / n)), 1e-15);
}

TEST(Barrel, VolumeConvergesQuadratically) {
    BarrelParams b;
    const double v = -pi * b.radius * b.radius * b.length;
    b.segments = 16;
    const double e1 = generate_barrel(b).mesh_volume - v;
    b.segments = 32;
    const double e2 = generate_barrel(b).mesh_volume - v;
    EXPECT_NEAR(e1 / e2, 4.0, 0.05);  // 1 - sin(2π/n) n/(2π) ≈ (2π²/3)/n²
}

TEST(Barrel, ExitSlotIsARectangularHoleOfTheRightSize) {
    BarrelParams b;
    b.slot = SlotSide::bottom;
    b.slot_length = 0.02;
    b.slot_angle = 0.5 * pi;  // spans 16 of the 64 segments exactly
    const double closed_area = surface_area(generate_barrel(BarrelParams{}).mesh);
    const GeneratedMesh g = generate_barrel(b);
    const ValidationReport r = validate_mesh(g.mesh);
    EXPECT_FALSE(r.closed());
    EXPECT_EQ(r.inconsistent_edges, 0u);
    // Hole of 16 chords of width 2R sin(π/64) by slot_length.
    EXPECT_NEAR(closed_area - surface_area(g.mesh), 16 * 2.0 * b.radius * std::sin(pi / 64) * b.slot_length, 1e-12);
    // Boundary: 2 axial sides of 4 cells (cells ≤ 5 mm) + 16 chords at each slot end = 40 edges.
    EXPECT_EQ(r.boundary_edges, 40u);
    // Every hole-boundary vertex is in the bottom half at the outlet end.
    for (const auto& t : g.mesh.triangles) {
        const Vec3 c = centroid(g.mesh, t);
        const double phi = std::atan2(c.z, c.y);
        EXPECT_FALSE(c.x > b.length - b.slot_length && c.x < b.length && std::abs(phi + 0.5 * pi) < 0.25 * pi &&
                     std::hypot(c.y, c.z) > 0.9 * b.radius)
            << "triangle inside the slot";
    }
}

TEST(Barrel, ConicalInletHoleMatchesProjectedCircleArea) {
    BarrelParams b;
    b.inlet.shape = HopperShape::conical;
    b.inlet.barrel_radius = b.radius;
    b.segments = 128;
    b.inlet.segments = 96;
    BarrelParams closed = b;
    closed.inlet.shape = HopperShape::none;
    const GeneratedMesh g = generate_barrel(b);
    const ValidationReport r = validate_mesh(g.mesh);
    EXPECT_EQ(r.degenerate_faces, 0u);
    EXPECT_EQ(r.inconsistent_edges, 0u);
    EXPECT_EQ(r.non_manifold_edges, 0u);
    EXPECT_EQ(r.components, 1u);
    EXPECT_GT(r.boundary_edges, static_cast<std::size_t>(b.inlet.segments));
    // Area of the cylinder y² + z² = R² inside |(x - xc, y)| < r0, z > 0:
    // A = ∫_{-r0}^{r0} 2 sqrt(r0² - y²) R / sqrt(R² - y²) dy (midpoint rule, 20000 cells).
    const double R = b.radius, r0 = b.inlet.bottom_radius;
    double A = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        const double y = -r0 + (i + 0.5) * 2.0 * r0 / n;
        A += 2.0 * std::sqrt(r0 * r0 - y * y) * R / std::sqrt(R * R - y * y) * (2.0 * r0 / n);
    }
    const double hole = surface_area(generate_barrel(closed).mesh) - surface_area(g.mesh);
    EXPECT_NEAR(hole / A, 1.0, 2e-3);
}

TEST(Barrel, WedgeInletAndTopSlot) {
    BarrelParams b;
    b.slot = SlotSide::top;
    b.inlet.shape = HopperShape::wedge;
    b.inlet.barrel_radius = b.radius;
    const GeneratedMesh g = generate_barrel(b);
    const ValidationReport r = validate_mesh(g.mesh);
    EXPECT_EQ(r.inconsistent_edges, 0u);
    EXPECT_EQ(r.degenerate_faces, 0u);
    for (const auto& t : g.mesh.triangles) {
        const Vec3 c = centroid(g.mesh, t);
        const bool in_inlet = std::abs(c.x - b.inlet.x_center) < 0.5 * b.inlet.bottom_length &&
                              std::abs(c.y) < 0.5 * b.inlet.bottom_width - 1e-4 && c.z > 0.0;
        EXPECT_FALSE(in_inlet);
    }
}

TEST(Hopper, ConicalWallsFaceTheHopperAxisAndMeetTheBarrel) {
    HopperParams h;
    const GeneratedMesh g = generate_hopper(h);
    const ValidationReport r = validate_mesh(g.mesh);
    EXPECT_EQ(r.boundary_edges, 2u * h.segments);  // open at the top and at the barrel
    EXPECT_EQ(r.inconsistent_edges, 0u);
    EXPECT_EQ(r.degenerate_faces, 0u);
    const double top = h.bottom_radius + h.height * std::tan(h.wall_angle);
    for (const auto& t : g.mesh.triangles) {
        const Vec3 c = centroid(g.mesh, t), nn = normal_of(g.mesh, t);
        EXPECT_LT(nn.x * (c.x - h.x_center) + nn.y * c.y, 0.0) << "normal must point into the hopper";
    }
    int on_barrel = 0, on_top = 0;
    for (const Vec3& v : g.mesh.vertices) {
        if (std::abs(std::hypot(v.y, v.z) - h.barrel_radius) < 1e-15) ++on_barrel;
        if (std::abs(v.z - (h.barrel_radius + h.neck_height + h.height)) < 1e-15) {
            ++on_top;
            EXPECT_NEAR(std::hypot(v.x - h.x_center, v.y), top, 1e-15);
        }
    }
    EXPECT_EQ(on_barrel, h.segments);
    EXPECT_EQ(on_top, h.segments);
}

TEST(Hopper, WedgeHasInclinedLongWallsAndVerticalEnds) {
    HopperParams h;
    h.shape = HopperShape::wedge;
    const GeneratedMesh g = generate_hopper(h);
    const ValidationReport r = validate_mesh(g.mesh);
    EXPECT_EQ(r.inconsistent_edges, 0u);
    EXPECT_EQ(r.degenerate_faces, 0u);
    const double z_top = h.barrel_radius + h.neck_height + h.height;
    const double half_top = 0.5 * h.bottom_width + h.height * std::tan(h.wall_angle);
    for (const Vec3& v : g.mesh.vertices) {
        EXPECT_LE(std::abs(v.x - h.x_center), 0.5 * h.bottom_length + 1e-15);
        if (std::abs(v.z - z_top) < 1e-15) {
            EXPECT_LE(std::abs(v.y), half_top + 1e-15);
        }
    }
    for (const auto& t : g.mesh.triangles) {
        const Vec3 c = centroid(g.mesh, t), nn = normal_of(g.mesh, t);
        EXPECT_LT(nn.x * (c.x - h.x_center) + nn.y * c.y, 0.0) << "normal must point into the hopper";
    }
}

TEST(Barrel, RejectsBadParameters) {
    BarrelParams b;
    b.slot = SlotSide::top;
    b.slot_length = 1.0;
    EXPECT_THROW(generate_barrel(b), InputError);
    b = BarrelParams{};
    b.inlet.shape = HopperShape::conical;
    b.inlet.bottom_radius = 0.03;  // wider than the barrel
    EXPECT_THROW(generate_barrel(b), InputError);
    HopperParams h;
    h.wall_angle = 2.0;
    EXPECT_THROW(generate_hopper(h), InputError);
}

TEST(Hopper, BottomRimMeetsTheBarrelInletWithinTheChordSagitta) {
    // The hopper's bottom vertices sit on the exact cylinder; the barrel hole was cut by the same
    // vertical outline on the faceted cylinder, so each hopper vertex has a barrel hole vertex
    // straight below it, lower by at most the radial sagitta R (1 - cos(π/n)) divided by
    // sin φ = z/R (the wall's slope there): no gap a particle could pass.
    BarrelParams b;
    b.inlet.shape = HopperShape::conical;
    b.inlet.barrel_radius = b.radius;
    const GeneratedMesh barrel = generate_barrel(b);
    const GeneratedMesh hopper = generate_hopper(b.inlet);
    const double sagitta = b.radius * (1.0 - std::cos(pi / b.segments));
    int matched = 0;
    for (const Vec3& h : hopper.mesh.vertices) {
        if (std::abs(std::hypot(h.y, h.z) - b.radius) > 1e-12) continue;  // bottom ring only
        double best = 1e9;
        for (const Vec3& v : barrel.mesh.vertices) best = std::min(best, norm(v - h));
        EXPECT_LE(best, sagitta * b.radius / h.z * (1.0 + 1e-9)) << "at " << h.x << " " << h.y;
        ++matched;
    }
    EXPECT_EQ(matched, b.inlet.segments);
}

/// The barrel of the feeder cases (conical inlet, bottom slot: CGAL corefinement) comes out in the
/// same order however the heap is laid out: CGAL orders its output by the addresses of its
/// objects, and a differently ordered barrel gave a different trajectory (wall-contact order) when
/// screwdem was started from another path. Here the heap layout is changed between two generations
/// by blocks of growing sizes kept alive.
TEST(Barrel, GeneratedOrderDoesNotDependOnTheHeapLayout) {
    BarrelParams b;
    b.radius = 0.012;
    b.length = 0.06;
    b.closed_start = b.closed_end = true;
    b.slot = SlotSide::bottom;
    b.slot_length = 0.02;
    b.slot_angle = 0.5 * pi;
    b.segments = 48;
    b.max_axial_cell = 0.004;
    b.inlet.shape = HopperShape::conical;
    b.inlet.barrel_radius = b.radius;
    b.inlet.x_center = 0.015;
    b.inlet.bottom_radius = 0.008;
    const TriangleMesh first = generate_barrel(b).mesh;
    std::vector<std::vector<char>> ballast;
    for (int k = 0; k < 64; ++k) {
        ballast.emplace_back(static_cast<std::size_t>(24 + 40 * k), 'x');
        const TriangleMesh again = generate_barrel(b).mesh;
        ASSERT_EQ(again.vertices.size(), first.vertices.size());
        ASSERT_EQ(again.triangles, first.triangles) << "after " << k + 1 << " ballast blocks";
        for (std::size_t i = 0; i < first.vertices.size(); ++i)
            ASSERT_TRUE(again.vertices[i].x == first.vertices[i].x && again.vertices[i].y == first.vertices[i].y &&
                        again.vertices[i].z == first.vertices[i].z);
    }
}
