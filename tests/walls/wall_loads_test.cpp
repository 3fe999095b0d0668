// Loads on the mesh (Newton's third law and angular momentum balance about the axis point), the
// binned wall stress (areas from the facet geometry, stress = force / area), and the composed
// contact law through MeshContactLaw: Coulomb sliding with the tangential history carried from
// triangle to triangle.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "screwdem/contact/contact_law.hpp"
#include "screwdem/walls/mesh_contact_law.hpp"
#include "screwdem/walls/reference_law.hpp"
#include "screwdem/walls/triangle_grid.hpp"
#include "test_meshes.hpp"

namespace screwdem::walls {
namespace {

using namespace testing;
using Law = contact::GeneralHertzLaw;

contact::InteractionTable steel_glass(double friction) {
    contact::Material glass{"glass", 6e10, 0.25, 2500.0, {}};
    contact::Material steel{"steel", 2e11, 0.3, 7800.0, {}};
    contact::Interaction gg, gs, ss;
    gg.a = gg.b = "glass";
    ss.a = ss.b = "steel";
    gs.a = "glass";
    gs.b = "steel";
    gs.friction = friction;
    gs.restitution = 0.6;
    return contact::InteractionTable({glass, steel}, {gg, gs, ss});
}

TEST(WallLoads, ForceAndTorqueOnRotatingMeshBalanceTheParticles) {
    WallMotion motion;
    motion.axis_point = {0.01, -0.02, 0.0};
    motion.axis_direction = {0, 0, 1};
    motion.angular_velocity = 10.0;
    MeshWall wall(box({-0.05, -0.05, -0.05}, {0.05, 0.05, 0.05}), 1, motion);
    wall.move_to(0.1);
    particles::ParticleStore p;
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(-0.06, 0.06), uv(-1.0, 1.0);
    for (std::uint64_t i = 0; i < 400; ++i) {
        const Vec3 x{u(rng), u(rng), u(rng)};
        const Vec3 xb = wall.pose().to_body(x);
        const Vec3 c = clamp_to_box(xb, {-0.05, -0.05, -0.05}, {0.05, 0.05, 0.05});
        if (norm(xb - c) == 0.0 || norm(xb - c) > 0.004) continue;  // outside, in reach
        p.add(i, x, {uv(rng), uv(rng), uv(rng)}, {50 * uv(rng), 50 * uv(rng), 50 * uv(rng)}, 0.005, 2500.0, 0);
    }
    ASSERT_GT(p.size(), 20u);
    const auto table = steel_glass(0.4);
    MeshContactLaw<Law> law{&p, &table, {}};
    law.params.dt = 1e-6;
    TriangleGrid grid;
    grid.build(wall, 0.02);
    WallCandidates cand;
    cand.build(wall, grid, p.position, p.radius, 0.001);
    WallContactHistory<MeshContactHistory> history;
    p.clear_forces();
    wall.clear_loads();
    const auto stats = evaluate_wall_contacts(wall, cand, p, history, law, 0);
    ASSERT_GE(stats.contacts, p.size());
    Vec3 f_sum, t_sum;
    double f_scale = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        f_sum += p.force[i];
        t_sum += cross(p.position[i] - wall.axis_point(), p.force[i]) + p.torque[i];
        f_scale = std::max(f_scale, norm(p.force[i]));
    }
    EXPECT_LT(norm(f_sum + wall.loads().force), 1e-12 * f_scale * p.size());
    EXPECT_LT(norm(t_sum + wall.loads().torque), 1e-12 * f_scale * 0.1 * p.size());
    EXPECT_GT(norm(wall.loads().torque), 1e-3 * f_scale * 0.01);  // friction makes a real torque
}

TEST(WallLoads, TorqueOfOneNormalContactIsLeverArmTimesForce) {
    // Fixed axis z through (0.01, -0.02, 0); sphere pressing the face x = 0.05 at y0 = 0.03 with a
    // linear spring: force on the wall -k δ x̂ at (0.05, y0), torque_z = (y0 - p_y) k δ.
    WallMotion motion;
    motion.axis_point = {0.01, -0.02, 0.0};
    MeshWall wall(box({-0.05, -0.05, -0.05}, {0.05, 0.05, 0.05}), 1, motion);
    particles::ParticleStore p;
    const double R = 0.005, delta = 0.001, k = 2e4, y0 = 0.03;
    p.add(3, {0.05 + R - delta, y0, 0.01}, {}, {}, R, 2500.0, 0);
    TriangleGrid grid;
    grid.build(wall, 0.02);
    WallCandidates cand;
    cand.build(wall, grid, p.position, p.radius, 0.001);
    WallContactHistory<Vec3> history;
    LinearNormalWallLaw law{&p, k, 0.0};
    evaluate_wall_contacts(wall, cand, p, history, law, 0);
    EXPECT_NEAR(wall.loads().force.x, -k * delta, 1e-12 * k * delta);
    EXPECT_NEAR(wall.loads().torque.z, (y0 - motion.axis_point.y) * k * delta, 1e-12 * k * delta);
    EXPECT_NEAR(norm(p.torque[0]), 0.0, 1e-15);  // normal force through the centre
}

TEST(WallStress, BarrelBinAreasAndStressFromKnownForces) {
    const double Rb = 0.1, H = 0.2, R = 0.005, delta = 0.0005, k = 1e4;
    const int n = 48;
    MeshWall wall(barrel(Rb, H, n, 10), 1);
    StressBinning bins;
    bins.axial_min = 0.0;
    bins.axial_max = H;
    bins.axial_bins = 4;
    bins.angular_bins = 8;  // 6 facets each (facet edges at multiples of 7.5°)
    WallStressBins stress(wall, bins);
    const double chord = 2 * Rb * std::sin(pi / n);
    double total = 0.0;
    for (std::size_t b = 0; b < stress.size(); ++b) {
        EXPECT_NEAR(stress.area(b), 6 * chord * H / 4, 1e-12 * chord * H) << "bin " << b;
        total += stress.area(b);
    }
    EXPECT_NEAR(total, n * chord * H, 1e-12 * n * chord * H);

    // Two particles in bin (axial 1, angular 2): θ in (90°, 135°), s in (0.05, 0.1); pressing the
    // facet centred at θ = 101.25° with overlap δ; sample twice.
    particles::ParticleStore p;
    const double apothem = Rb * std::cos(pi / n), th = 2 * pi * 13.5 / n;
    for (std::uint64_t i = 0; i < 2; ++i) {
        const double rho = apothem - (R - delta);
        p.add(i, {rho * std::cos(th), rho * std::sin(th), 0.06 + 0.02 * i}, {}, {}, R, 2500.0, 0);
    }
    TriangleGrid grid;
    grid.build(wall, 0.02);
    WallCandidates cand;
    cand.build(wall, grid, p.position, p.radius, 0.001);
    WallContactHistory<Vec3> history;
    LinearNormalWallLaw law{&p, k, 0.0};
    for (std::uint64_t s = 0; s < 2; ++s) {
        evaluate_wall_contacts(wall, cand, p, history, law, s, &stress);
        stress.finish_sample();
    }
    const std::size_t target = 1 * 8 + 2;
    for (std::size_t b = 0; b < stress.size(); ++b) {
        const double expected = b == target ? 2 * k * delta / stress.area(b) : 0.0;
        EXPECT_NEAR(stress.normal_stress(b), expected, 1e-9 * k * delta / stress.area(b)) << "bin " << b;
        EXPECT_NEAR(stress.shear_stress(b), 0.0, 1e-9 * k * delta / stress.area(b));
    }
}

TEST(MeshContactLaw, CoulombSlidingForceIsCarriedAcrossTriangles) {
    // Sphere driven at constant velocity over an irregular steel plane at fixed overlap: once
    // sliding, F_t = -μ F_n v̂ exactly at every step. A history lost at a triangle change would
    // restart the spring at k_t v dt ≈ 0.2 μ F_n, far below the Coulomb force.
    const double R = 0.005, delta = 5e-5, mu = 0.4, dt = 1e-6;
    MeshWall wall(irregular_square(0.06, 0.0, 800, 21), 1);
    particles::ParticleStore p;
    const Vec3 v{1.5, 0.4, 0.0};
    p.add(9, {0.01, 0.01, R - delta}, v, {}, R, 2500.0, 0);
    const auto table = steel_glass(mu);
    MeshContactLaw<Law> law{&p, &table, {}};
    law.params.dt = dt;
    TriangleGrid grid;
    grid.build(wall, 0.012);
    WallCandidates cand;
    WallContactHistory<MeshContactHistory> history;
    std::uint32_t owners = 0, last = UINT32_MAX;
    int sliding_steps = 0;
    for (std::uint64_t s = 0; s < 20000; ++s) {
        p.position[0] = Vec3{0.01, 0.01, R - delta} + v * (dt * s);
        if (s % 100 == 0) cand.build(wall, grid, p.position, p.radius, 0.001);  // moves 0.15 mm per 100 steps
        p.clear_forces();
        ASSERT_EQ(evaluate_wall_contacts(wall, cand, p, history, law, s).contacts, 1u);
        const Vec3 f = p.force[0];
        const Vec3 ft{f.x, f.y, 0.0};
        if (s > 50) {
            ASSERT_NEAR(norm(ft), mu * f.z, 1e-9 * f.z) << "step " << s;
            ASSERT_LT(norm(ft / norm(ft) + normalized(v)), 1e-9);
            ++sliding_steps;
        }
        const auto e = history.entries(9);
        if (e[0].triangle != last) ++owners, last = e[0].triangle;
    }
    EXPECT_GT(owners, 15u);
    EXPECT_GT(sliding_steps, 19000);
}

TEST(MeshContactLaw, RollingWithoutSlipOverIrregularPlaneHasConstantNormalAndNoTangentialForce) {
    // Rolling without slip: ω = v / c with the lever c = R - δ/2 of the law, so the contact-point
    // velocity v + c (n × ω) vanishes. Then F_t = 0 and F_n = 4/3 Y* sqrt(R δ) δ (Hertz, no
    // normal velocity, Johnson 1985 eq. 4.23) at every step, whatever triangle is under the ball.
    const double R = 0.005, delta = 5e-5, dt = 1e-6;
    MeshWall wall(irregular_square(0.06, 0.0, 800, 23), 1);
    particles::ParticleStore p;
    const double vx = 2.0, lever = R - 0.5 * delta;
    p.add(4, {0.01, 0.02, R - delta}, {vx, 0, 0}, {0, vx / lever, 0}, R, 2500.0, 0);
    const auto table = steel_glass(0.4);
    MeshContactLaw<Law> law{&p, &table, {}};
    law.params.dt = dt;
    const double fn = 4.0 / 3.0 * table.pair(0, 1).youngs_eff * std::sqrt(R * delta) * delta;
    TriangleGrid grid;
    grid.build(wall, 0.012);
    WallCandidates cand;
    WallContactHistory<MeshContactHistory> history;
    std::uint32_t owners = 0, last = UINT32_MAX;
    for (std::uint64_t s = 0; s < 15000; ++s) {
        p.position[0] = Vec3{0.01, 0.02, R - delta} + p.velocity[0] * (dt * s);
        if (s % 100 == 0) cand.build(wall, grid, p.position, p.radius, 0.001);
        p.clear_forces();
        ASSERT_EQ(evaluate_wall_contacts(wall, cand, p, history, law, s).contacts, 1u);
        ASSERT_NEAR(p.force[0].z, fn, 1e-12 * fn) << "step " << s;
        ASSERT_LT(std::hypot(p.force[0].x, p.force[0].y), 1e-9 * fn) << "step " << s;
        const auto e = history.entries(4);
        if (e[0].triangle != last) ++owners, last = e[0].triangle;
    }
    EXPECT_GT(owners, 10u);
}

}  // namespace
}  // namespace screwdem::walls
