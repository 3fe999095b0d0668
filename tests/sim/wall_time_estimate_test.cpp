// The particle-count side of the wall-time estimate (no timing here: timed tests are flaky on a
// shared machine). Expected values are closed-form sums and integrals, not earlier output.
#include <gtest/gtest.h>

#include <cmath>

#include "screwdem/core/constants.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/simulation.hpp"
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

/// A steady stream: beads rained in at the top of a tall periodic column fall freely into an outlet
/// 0.135 m below; after the fall time sqrt(2·0.135/g) = 0.17 s as many leave as enter, so N stays
/// at rate × fall time (≈ 0.17 × 1900 ≈ 320) instead of growing to 1900 by the end.
std::string stream_case() {
    return R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.03, 0.03, 0.2]
boundary = ["periodic", "periodic", "open"]
gravity = [0.0, 0.0, -9.81]
[[materials]]
name = "glass"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 2500.0
[[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
[[insertion]]
kind = "rate"
material = "glass"
size = { kind = "monodisperse", radius = 0.001 }
region = { kind = "box", lo = [0.0, 0.0, 0.18], hi = [0.03, 0.03, 0.19] }
mass_rate = 0.02
seed = 5
[[outlet]]
name = "bottom"
region = { kind = "box", lo = [-1.0, -1.0, -1.0], hi = [1.0, 1.0, 0.05] }
[time]
rayleigh_fraction = 0.3
end_time = 0.8
)";
}

TEST(WallTimeEstimate, ParticlesKeepLeavingAtTheRateTheTrialSaw) {
    const scene::Scene sc = scene::load_case_from_string(stream_case(), "stream.toml");
    EstimateOptions opt;
    opt.trial_seconds = 0.01;  // the trial stops once the stream has developed (1.5 fall times)
    opt.micro_seconds = 0.02;
    Simulation trial(sc, 1);
    const WallTimeEstimate e = estimate_wall_time(trial, sc, opt);
    ASSERT_GT(e.remaining_steps, 1000.0);
    // Steady: the trial saw as many leave as enter (rate insertion 0.02 kg/s of 1 mm glass beads).
    const double inflow = 0.02 / (2500.0 * 4.0 / 3.0 * pi * 1e-9);
    EXPECT_NEAR(e.removal_rate, inflow, 0.1 * inflow);

    // The truth: Σ N over the same steps of the same (deterministic) run.
    Simulation run(sc, 1);
    const auto skip = static_cast<std::uint64_t>(std::llround(static_cast<double>(e.trial_steps) + 1.0));
    run.advance(skip);
    double actual = 0.0;
    for (std::uint64_t k = 0; k < static_cast<std::uint64_t>(e.remaining_steps); ++k) {
        run.step();
        actual += static_cast<double>(run.particle_count());
    }
    EXPECT_NEAR(e.particle_steps, actual, 0.05 * actual);
    // Without removal the count would grow by the inflow: about 3 × the actual particle-steps.
    EXPECT_GT(run.remover().removed_count(), 1000u);
}

}  // namespace
}  // namespace screwdem::sim
