// The particle-count side of the wall-time estimate (no timing here: timed tests are flaky on a
// shared machine). Expected values are closed-form sums and integrals, not earlier output.
#include <gtest/gtest.h>

#include <cmath>

#include "screwdem/core/constants.hpp"
#include "screwdem/sim/wall_time_estimate.hpp"

namespace screwdem::sim {
namespace {

TEST(ParticleCount, ConstantRateFromTheStartSumsExactly) {
    // N(t) = N0 + r t: Σ_{k=1}^{n} (N0 + r k dt) = n N0 + r dt n (n + 1) / 2.
    ParticleCountModel m;
    m.initial = 100.0;
    m.ramps.push_back({0.0, 1e300, 250.0});
    const double dt = 1e-4, T = 0.5;
    const double n = 5000.0;
    const double expected = n * m.initial + 250.0 * dt * n * (n + 1) / 2;
    EXPECT_NEAR(m.particle_steps(dt, T), expected, 1e-9 * expected);
    EXPECT_DOUBLE_EQ(m.count_at(T), 100.0 + 125.0);
    EXPECT_NEAR(m.integral(T), 100.0 * T + 0.5 * 250.0 * T * T, 1e-12);
}

TEST(ParticleCount, RampThatStartsAndStopsInsideTheRun) {
    // 400 particles/s from 0.2 s to 0.3 s, run to 1 s: +40 particles, constant after 0.3 s.
    ParticleCountModel m;
    m.initial = 10.0;
    m.ramps.push_back({0.2, 0.3, 400.0});
    EXPECT_DOUBLE_EQ(m.count_at(0.1), 10.0);
    EXPECT_NEAR(m.count_at(0.25), 30.0, 1e-12);
    EXPECT_NEAR(m.count_at(0.9), 50.0, 1e-12);
    // ∫_0^1 = 10·1 + 400·(½·0.1² + 0.1·0.7) = 10 + 2 + 28
    EXPECT_NEAR(m.integral(1.0), 40.0, 1e-12);
    // Discrete sum with the kinks on steps equals the trapezoid rule: compare with the loop.
    const double dt = 1e-3;
    double sum = 0.0;
    for (int k = 1; k <= 1000; ++k) sum += m.count_at(k * dt);
    EXPECT_NEAR(m.particle_steps(dt, 1.0), sum, 1e-9 * sum);
    // A run that ends before the ramp starts sees only the initial particles.
    EXPECT_NEAR(m.integral(0.15), 1.5, 1e-12);
}

TEST(ParticleCount, RateFromMassRateAndMeanParticleMass) {
    scene::Scene sc;
    scene::MaterialSpec glass;
    glass.name = "glass";
    glass.density = 2500.0;
    sc.materials.push_back(glass);
    scene::InsertionSpec ins;
    ins.kind = scene::InsertionSpec::Kind::rate;
    ins.material = "glass";
    ins.size.kind = scene::SizeDistribution::Kind::monodisperse;
    ins.size.radius = 0.001;
    ins.size.min_radius = ins.size.max_radius = 0.001;
    ins.mass_rate = 0.02;
    ins.start_time = 0.3;
    sc.insertions.push_back(ins);
    const ParticleCountModel m = particle_count_model(sc, 1300.0);
    ASSERT_EQ(m.ramps.size(), 1u);
    const double mass = 2500.0 * 4.0 / 3.0 * pi * 1e-9;
    EXPECT_NEAR(m.ramps[0].rate, 0.02 / mass, 1e-9 * 0.02 / mass);
    EXPECT_DOUBLE_EQ(m.ramps[0].start, 0.3);
    EXPECT_DOUBLE_EQ(m.initial, 1300.0);
}

}  // namespace
}  // namespace screwdem::sim
