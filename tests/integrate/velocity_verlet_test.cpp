// Velocity Verlet with rotation (integrate/velocity_verlet.hpp): the fused passes equal the
// separate kicks and drift bit for bit, clear_forces zeroes exactly what was used, and under a
// constant force the scheme is exact (x = x0 + v0 t + a t^2 / 2, v = v0 + a t to rounding),
// with and without gravity, for translation and rotation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "screwdem/integrate/velocity_verlet.hpp"

namespace screwdem::integrate {
namespace {

particles::ParticleStore random_store(std::size_t n, unsigned seed) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    particles::ParticleStore s;
    for (std::size_t k = 0; k < n; ++k) {
        s.add(k, {U(g), U(g), U(g)}, {U(g), U(g), U(g)}, {10 * U(g), 10 * U(g), 10 * U(g)}, 1e-3 * (1.5 + U(g)), 2500, 0);
        s.force[k] = {1e-3 * U(g), 1e-3 * U(g), 1e-3 * U(g)};
        s.torque[k] = {1e-7 * U(g), 1e-7 * U(g), 1e-7 * U(g)};
    }
    return s;
}

// 9000 particles: above the threshold of the parallel loops, so the OpenMP path is the one tested.
TEST(VelocityVerlet, FusedPassesEqualSeparateKicksAndDriftBitForBit) {
    const Vec3 g{0, 0, -9.81};
    const double dt = 1e-5;
    for (const bool gravity : {false, true})
        for (const bool rotation : {false, true})
            for (const bool clear : {false, true}) {
                particles::ParticleStore fused = random_store(9000, 3), separate = fused;
                const double vmax = kick_drift(fused, 0.5 * dt, dt, g, gravity, rotation, clear);
                if (gravity) kick_translation(separate, 0.5 * dt, g);
                else kick_translation(separate, 0.5 * dt);
                if (rotation) kick_rotation(separate, 0.5 * dt);
                drift(separate, dt);
                double expect_vmax = 0.0;
                for (std::size_t i = 0; i < fused.size(); ++i) {
                    ASSERT_EQ(fused.position[i], separate.position[i]);
                    ASSERT_EQ(fused.velocity[i], separate.velocity[i]);
                    ASSERT_EQ(fused.angular_velocity[i], separate.angular_velocity[i]);
                    expect_vmax = std::max(expect_vmax, norm(separate.velocity[i]));
                    // clear_forces: the forces used are zero afterwards, torques too when used.
                    EXPECT_EQ(fused.force[i], clear ? Vec3{} : separate.force[i]);
                    EXPECT_EQ(fused.torque[i], clear && rotation ? Vec3{} : separate.torque[i]);
                }
                EXPECT_NEAR(vmax, expect_vmax, 1e-15 * expect_vmax);

                particles::ParticleStore k1 = random_store(9000, 4), k2 = k1;
                kick(k1, 0.5 * dt, g, gravity, rotation);
                if (gravity) kick_translation(k2, 0.5 * dt, g);
                else kick_translation(k2, 0.5 * dt);
                if (rotation) kick_rotation(k2, 0.5 * dt);
                for (std::size_t i = 0; i < k1.size(); ++i) {
                    ASSERT_EQ(k1.velocity[i], k2.velocity[i]);
                    ASSERT_EQ(k1.angular_velocity[i], k2.angular_velocity[i]);
                }
            }
}

TEST(VelocityVerlet, NonFiniteVelocityIsReportedAsInfiniteSpeed) {
    particles::ParticleStore s = random_store(10, 5);
    s.velocity[7].y = std::nan("");
    EXPECT_TRUE(std::isinf(kick_drift(s, 5e-6, 1e-5, {}, false, false)));
}

// Constant force F and torque T (re-applied every step, as a force evaluation would) plus gravity:
// velocity Verlet integrates a constant acceleration exactly.
TEST(VelocityVerlet, ConstantForceAndTorqueAreIntegratedExactly) {
    particles::ParticleStore s;
    s.add(1, {0.1, -0.2, 0.3}, {0.5, 0.0, -0.25}, {1.0, 2.0, -3.0}, 2e-3, 2500, 0);
    const Vec3 F{2e-4, -1e-4, 3e-4}, T{1e-8, 0.0, -2e-8}, g{0.0, 0.0, -9.81};
    const Vec3 x0 = s.position[0], v0 = s.velocity[0], w0 = s.angular_velocity[0];
    const Vec3 a = F * s.inverse_mass[0] + g, alpha = T * s.inverse_inertia[0];
    const double dt = 1e-4;
    const int steps = 2000;
    s.force[0] = F;
    s.torque[0] = T;
    for (int n = 0; n < steps; ++n) {
        kick_drift(s, 0.5 * dt, dt, g, true, true, /*clear_forces=*/true);
        ASSERT_EQ(s.force[0], Vec3{});
        s.force[0] = F;  // the "force evaluation"
        s.torque[0] = T;
        kick(s, 0.5 * dt, g, true, true);
    }
    const double t = steps * dt;
    const Vec3 x = x0 + v0 * t + a * (0.5 * t * t);
    EXPECT_LT(norm(s.position[0] - x), 1e-12 * norm(x));
    EXPECT_LT(norm(s.velocity[0] - (v0 + a * t)), 1e-12 * norm(v0 + a * t));
    EXPECT_LT(norm(s.angular_velocity[0] - (w0 + alpha * t)), 1e-12 * norm(w0 + alpha * t));
}

}  // namespace
}  // namespace screwdem::integrate
