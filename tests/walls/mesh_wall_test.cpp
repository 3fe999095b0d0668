// MeshWall: welding, adjacency and edge classes, smooth patches, prescribed motion and the wall
// velocity (checked against a central finite difference of the pose), displacement bound.
#include <gtest/gtest.h>

#include <cmath>

#include "screwdem/walls/mesh_wall.hpp"
#include "test_meshes.hpp"

namespace screwdem::walls {
namespace {

using testing::box;
using testing::corner;

TEST(MeshWall, BoxHasConvexCubeEdgesFlatDiagonalsAndSixPatches) {
    const MeshWall w(box({0, 0, 0}, {1, 2, 3}), 0);
    ASSERT_EQ(w.triangle_count(), 12u);
    EXPECT_EQ(w.patch_count(), 6u);
    EXPECT_EQ(w.inconsistent_edges(), 0u);
    int convex = 0, flat = 0;
    for (std::size_t t = 0; t < 12; ++t)
        for (int k = 0; k < 3; ++k) {
            ASSERT_GE(w.edge_neighbour(t, k), 0);
            convex += w.edge_kind(t, k) == EdgeKind::convex;
            flat += w.edge_kind(t, k) == EdgeKind::flat;
        }
    EXPECT_EQ(convex, 24);  // 12 cube edges seen from both sides
    EXPECT_EQ(flat, 12);    // 6 face diagonals seen from both sides
    // Each corner of a box split this way touches 4 or 5 triangles: 3 faces, some twice.
    for (std::uint32_t v = 0; v < w.vertices().size(); ++v) {
        const auto tris = w.vertex_triangles(v);
        EXPECT_GE(tris.size(), 3u);
        EXPECT_LE(tris.size(), 6u);
    }
}

TEST(MeshWall, TriangleSoupIsWeldedToTheSameTopology) {
    TriangleMesh m = box({0, 0, 0}, {1, 1, 1});
    TriangleMesh soup;
    for (const auto& t : m.triangles) {
        const auto b = static_cast<std::uint32_t>(soup.vertices.size());
        for (int k = 0; k < 3; ++k) soup.vertices.push_back(m.vertices[t[k]]);
        soup.triangles.push_back({b, b + 1, b + 2});
    }
    const MeshWall w(soup, 0);
    EXPECT_EQ(w.vertices().size(), 8u);
    EXPECT_EQ(w.patch_count(), 6u);
}

TEST(MeshWall, ConcaveCornerEdgeIsConcave) {
    const MeshWall w(corner(1.0, 2), 0);
    EXPECT_EQ(w.patch_count(), 2u);
    int concave = 0;
    for (std::size_t t = 0; t < w.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) concave += w.edge_kind(t, k) == EdgeKind::concave;
    EXPECT_EQ(concave, 2 * 2);  // 2 grid edges along the crease, seen from both sides
}

TEST(MeshWall, RotationPoseAndVelocityAreRigidBodyMotion) {
    WallMotion m;
    m.axis_point = {0.1, -0.2, 0.0};
    m.axis_direction = {0, 0, 2};
    m.angular_velocity = 3.0;
    m.velocity = {0.0, 0.0, 0.5};
    m.start_time = 0.1;
    MeshWall w(box({0, 0, 0}, {1, 1, 1}), 0, m);
    const Vec3 xb{1.0, 1.0, 1.0};
    w.move_to(0.05);  // before the start: at rest
    EXPECT_EQ(norm(w.pose().to_world(xb) - xb), 0.0);
    EXPECT_EQ(norm(w.velocity_at(xb)), 0.0);

    const double t = 0.6, h = 1e-5;
    w.move_to(t);
    // Analytic pose: rotation by θ = ω (t - t0) about z through the axis point, plus v (t - t0).
    const double th = 3.0 * (t - 0.1);
    const Vec3 r = xb - m.axis_point;
    const Vec3 expected = m.axis_point +
                          Vec3{r.x * std::cos(th) - r.y * std::sin(th), r.x * std::sin(th) + r.y * std::cos(th), r.z} +
                          m.velocity * (t - 0.1);
    const Vec3 x = w.pose().to_world(xb);
    EXPECT_LT(norm(x - expected), 1e-14);
    EXPECT_LT(norm(w.pose().to_body(x) - xb), 1e-14);
    // Wall velocity ω × (x - p(t)) + v against d/dt of the body point's world position.
    const Vec3 v = w.velocity_at(x);
    w.move_to(t + h);
    const Vec3 xp = w.pose().to_world(xb);
    w.move_to(t - h);
    const Vec3 xm = w.pose().to_world(xb);
    const Vec3 fd = (xp - xm) / (2 * h);
    EXPECT_LT(norm(v - fd), 1e-8 * norm(v));
    const Vec3 omega_cross_r = cross(Vec3{0, 0, 3.0}, x - (m.axis_point + m.velocity * (t - 0.1)));
    EXPECT_LT(norm(v - (omega_cross_r + m.velocity)), 1e-14);
}

TEST(MeshWall, TimeDependentAngularVelocityIntegratesExactlyForLinearRamp) {
    WallMotion m;
    m.angular_velocity_of_time = [](double t) { return 2.0 * t; };  // θ = t^2
    MeshWall w(box({0, 0, 0}, {1, 1, 1}), 0, m);
    for (int s = 1; s <= 100; ++s) w.move_to(0.013 * s);
    EXPECT_NEAR(w.angle(), 1.3 * 1.3, 1e-13);
    EXPECT_NEAR(norm(w.angular_velocity()), 2.6, 1e-15);
}

TEST(MeshWall, SpinUpRampsOmegaLinearlyAndTheAngleIsItsIntegral) {
    // ω(τ) = Ω τ / T for τ = t - t0 < T, then Ω: θ = Ω τ² / (2T), then Ω (τ - T/2).
    WallMotion m;
    m.axis_direction = {0, 0, 1};
    m.angular_velocity = 4.0;
    m.start_time = 0.2;
    m.spin_up_time = 0.5;
    MeshWall stepped(box({0, 0, 0}, {1, 1, 1}), 0, m), jumped(box({0, 0, 0}, {1, 1, 1}), 0, m);
    auto theta = [](double t) {
        const double tau = std::max(0.0, t - 0.2);
        return tau < 0.5 ? 4.0 * tau * tau / 1.0 : 4.0 * (tau - 0.25);
    };
    for (int s = 1; s <= 1000; ++s) {
        const double t = 1e-3 * s;
        stepped.move_to(t);
        ASSERT_NEAR(stepped.angle(), theta(t), 1e-14) << "t = " << t;
        ASSERT_NEAR(norm(stepped.angular_velocity()), t < 0.2 ? 0.0 : 4.0 * std::min(1.0, (t - 0.2) / 0.5), 1e-14);
    }
    // The pose depends on the time only, not on the steps taken (a restart jumps straight there).
    jumped.move_to(1.0);
    EXPECT_EQ(jumped.angle(), stepped.angle());
    // Mid-ramp, the wall velocity is ω(t) × r: centred difference of a body point's world position.
    const Vec3 xb{1.0, 0.5, 0.0};
    const double t = 0.45, h = 1e-6;
    stepped.move_to(t + h);
    const Vec3 xp = stepped.pose().to_world(xb);
    stepped.move_to(t - h);
    const Vec3 xm = stepped.pose().to_world(xb);
    stepped.move_to(t);
    const Vec3 v = stepped.velocity_at(stepped.pose().to_world(xb));
    EXPECT_LT(norm(v - (xp - xm) / (2 * h)), 1e-7 * norm(v));
}

TEST(MeshWall, DisplacementBoundEqualsLargestVertexChordForRotation) {
    WallMotion m;
    m.axis_point = {0.5, 0.5, 0.0};
    m.angular_velocity = 1.0;
    MeshWall w(box({0, 0, 0}, {1, 2, 1}), 0, m);
    w.move_to(0.3);
    w.mark_build();
    std::vector<Vec3> at_build;
    for (const Vec3& v : w.vertices()) at_build.push_back(w.pose().to_world(v));
    w.move_to(0.47);
    double brute = 0.0;
    for (std::size_t k = 0; k < at_build.size(); ++k)
        brute = std::max(brute, norm(w.pose().to_world(w.vertices()[k]) - at_build[k]));
    EXPECT_NEAR(w.max_displacement_since_build(), brute, 1e-14);
    // With a translation added the bound must still hold (chord + shift >= true displacement).
    m.velocity = {0.3, 0, 0.2};
    MeshWall w2(box({0, 0, 0}, {1, 2, 1}), 0, m);
    w2.move_to(0.3);
    w2.mark_build();
    at_build.clear();
    for (const Vec3& v : w2.vertices()) at_build.push_back(w2.pose().to_world(v));
    w2.move_to(0.9);
    brute = 0.0;
    for (std::size_t k = 0; k < at_build.size(); ++k)
        brute = std::max(brute, norm(w2.pose().to_world(w2.vertices()[k]) - at_build[k]));
    EXPECT_GE(w2.max_displacement_since_build(), brute);
    // ... and is tight to 2 |Δshift| (triangle inequality: brute >= chord - shift).
    EXPECT_LE(w2.max_displacement_since_build(), brute + 2.0 * norm(m.velocity) * 0.6 + 1e-12);
}

TEST(MeshWall, DegenerateTrianglesAreDropped) {
    TriangleMesh m = box({0, 0, 0}, {1, 1, 1});
    m.triangles.push_back({0, 0, 1});
    m.vertices.push_back({0.5, 0, 0});
    m.triangles.push_back({0, 1, static_cast<std::uint32_t>(m.vertices.size() - 1)});  // collinear
    const MeshWall w(m, 0);
    EXPECT_EQ(w.triangle_count(), 12u);
    EXPECT_EQ(w.dropped_triangles(), 2u);
}

}  // namespace
}  // namespace screwdem::walls
