// Steady-state detection (MSER-5) and the feed-rate statistics built on it, on synthetic records
// whose transient is known: a step, an exponential approach, a ramp that never levels off, and a
// feeder-like discharge that starts late while its hold-up fills.
#include "screwdem/measure/feed_rate.hpp"
#include "screwdem/measure/feed_rate_steady.hpp"

#include "screwdem/core/constants.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace screwdem::measure {
namespace {

double mean_from(const std::vector<double>& x, std::size_t d) {
    double s = 0.0;
    for (std::size_t i = d; i < x.size(); ++i) s += x[i];
    return s / static_cast<double>(x.size() - d);
}

TEST(FeedRateSteady, MserCutsAStepAtTheStep) {
    std::mt19937_64 rng(31);
    std::normal_distribution<double> e(1.0, 0.2);
    std::vector<double> x(1000, 0.0);
    for (std::size_t i = 100; i < x.size(); ++i) x[i] = e(rng);
    const MserResult r = mser_truncation(x, 5);
    EXPECT_TRUE(r.steady);
    // No zero may stay (they are 20 whole batches); noise may move the cut a few batches later.
    EXPECT_GE(r.truncation, 100u);
    EXPECT_LE(r.truncation, 150u);
}

// x_i = 1 + 2 exp(−i/50) + noise (σ = 0.1): the full-record mean is biased by ≈ 100/2000 = 0.05,
// 20 standard errors; after the MSER truncation the bias must be below 3 standard errors.
TEST(FeedRateSteady, MserRemovesTheBiasOfAnExponentialTransient) {
    std::mt19937_64 rng(32);
    std::normal_distribution<double> e(0.0, 0.1);
    std::vector<double> x(2000);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = 1.0 + 2.0 * std::exp(-static_cast<double>(i) / 50.0) + e(rng);
    const MserResult r = mser_truncation(x, 5);
    RecordProperty("truncation", static_cast<int>(r.truncation));
    ASSERT_TRUE(r.steady);
    const double se = 0.1 / std::sqrt(static_cast<double>(x.size() - r.truncation));
    EXPECT_GT(std::abs(mean_from(x, 0) - 1.0), 10 * se);
    EXPECT_LT(std::abs(mean_from(x, r.truncation) - 1.0), 3 * se);
    EXPECT_GT(r.truncation, 150u);  // 2 e^{−i/50} > σ = 0.1 up to i = 50 ln 20 = 150
}

TEST(FeedRateSteady, MserSaysARampNeverBecomesSteady) {
    std::mt19937_64 rng(33);
    std::normal_distribution<double> e(0.0, 0.1);
    std::vector<double> x(1000);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.002 * static_cast<double>(i) + e(rng);
    EXPECT_FALSE(mser_truncation(x, 5).steady);
    // Stationary noise is steady from the start (or nearly).
    for (double& v : x) v = 1.0 + e(rng);
    EXPECT_TRUE(mser_truncation(x, 5).steady);
    // Fewer than 10 batches: too short to tell.
    EXPECT_FALSE(mser_truncation(std::vector<double>(45, 1.0), 5).steady);
}

/// A feeder-like record: no discharge until t_on, then Q (1 + 0.3 sin(2π t/τ)) as Poisson removals
/// of mass m, and a barrel hold-up H∞ (1 − e^{−t/t_fill}) plus noise, sampled every 0.01 s.
struct LateFeeder {
    double q = 0.02, m = 2e-5, tau = 0.5, t_on = 1.3, h_inf = 0.01, t_fill = 0.3, noise = 1e-4;
    /// `drift` [1/s]: the rate grows as Q (1 + drift (t − t_on)), as when the hopper fills.
    void events(double end, std::uint64_t seed, std::vector<double>& t, std::vector<double>& mass,
                double drift = 0.0) const {
        // Thinning (Lewis & Shedler 1979) of a Poisson process at the peak rate.
        std::mt19937_64 rng(seed);
        const double peak = 1.3 * q / m * (1.0 + std::max(0.0, drift) * (end - t_on));
        std::exponential_distribution<double> gap(peak);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (double tk = t_on + gap(rng); tk <= end; tk += gap(rng))
            if (u(rng) * peak <= q / m * (1.0 + drift * (tk - t_on)) * (1.0 + 0.3 * std::sin(2 * pi * tk / tau))) {
                t.push_back(tk);
                mass.push_back(m);
            }
    }
    HoldUpSeries holdup(double end, std::uint64_t seed, double drift = 0.0) const {
        std::mt19937_64 rng(seed);
        std::normal_distribution<double> e(0.0, noise);
        HoldUpSeries h;
        for (int i = 1; 0.01 * i <= end + 1e-12; ++i) {
            const double t = 0.01 * i;
            h.times.push_back(t);
            h.mass.push_back(h_inf * (1.0 - std::exp(-t / t_fill)) + drift * t + e(rng));
        }
        return h;
    }
};

TEST(FeedRateSteady, DetectedStartFollowsTheLateDischarge) {
    const LateFeeder f;
    std::vector<double> t, m;
    f.events(20.0, 34, t, m);
    FeedRateOptions o;
    o.start_up = FeedRateOptions::StartUp::detect;
    o.end_time = 20.0;
    o.rotation_period = f.tau;
    o.holdup = f.holdup(20.0, 35);
    const FeedRateSummary s = summarize_feed_rate(t, m, o);
    RecordProperty("rate_start", std::to_string(s.detection.rate_start));
    RecordProperty("holdup_start", std::to_string(s.detection.holdup_start));
    EXPECT_TRUE(s.start_detected);
    EXPECT_TRUE(s.steady) << s.steady_note;
    // The discharge starts at 1.3 s; MSER cuts within two batches of 5 bins of τ/16 after it.
    EXPECT_GE(s.detection.rate_start, f.t_on - 1e-12);
    EXPECT_LE(s.detection.rate_start, f.t_on + 5 * f.tau / 8);
    // The hold-up transient 0.01 e^{−t/0.3} falls below the noise 1e-4 at t = 0.3 ln 100 = 1.4 s.
    EXPECT_GT(s.detection.holdup_start, 0.5);
    EXPECT_LT(s.detection.holdup_start, 3.0);
    EXPECT_DOUBLE_EQ(s.start_time, std::max(s.detection.rate_start, s.detection.holdup_start));
    // The mean of the sinusoid over whole periods is Q; the interval must hold it (seeded).
    EXPECT_LE(s.mean_interval.low, f.q);
    EXPECT_GE(s.mean_interval.high, f.q);
    // T ≈ 37 τ > 30 τ: batches of two revolutions, one per second of the steady interval.
    EXPECT_NEAR(s.batch_length, 2 * f.tau, 1e-12);
    EXPECT_EQ(s.mean_interval.samples, static_cast<int>(std::floor((20.0 - s.start_time) / s.batch_length)));
    EXPECT_TRUE(s.balance.agrees);
    // A fixed start at 2 τ = 1 s (the old default) takes in 0.3 s of zeros: mean biased low by 1.7 %,
    // which the detection does not miss.
    FeedRateOptions fixed = o;
    fixed.start_up = FeedRateOptions::StartUp::given;
    fixed.start_time = 1.0;
    const FeedRateSummary g = summarize_feed_rate(t, m, fixed);
    EXPECT_FALSE(g.steady);
    EXPECT_NE(g.steady_note.find("before the detected steady-state start"), std::string::npos) << g.steady_note;
}

TEST(FeedRateSteady, ShortRunIsMarkedNotSteadyAndHasNullIntervals) {
    const LateFeeder f;
    std::vector<double> t, m;
    f.events(2.4, 36, t, m);
    FeedRateOptions o;
    o.start_up = FeedRateOptions::StartUp::detect;
    o.end_time = 1.5;  // 24 bins of τ/16: 4 batches, fewer than MSER's 10
    o.rotation_period = f.tau;
    o.windows_in_periods = {0.25, 1.0, 2.0};
    const FeedRateSummary s = summarize_feed_rate(t, m, o);
    EXPECT_FALSE(s.detection.rate_steady);
    EXPECT_FALSE(s.steady);
    EXPECT_FALSE(s.steady_note.empty());
    o.end_time = 2.4;
    // With a given start of 1.5 s there are 0.9 s = 1 batch of τ and no window of 2 τ.
    o.start_up = FeedRateOptions::StartUp::given;
    o.start_time = 1.5;
    const FeedRateSummary g = summarize_feed_rate(t, m, o);
    EXPECT_EQ(g.mean_interval.samples, 1);
    EXPECT_TRUE(std::isnan(g.mean_interval.half_width));
    EXPECT_FALSE(g.steady);
    const auto& w2 = g.windows.back();
    EXPECT_EQ(w2.windows, 0);
    EXPECT_TRUE(std::isnan(w2.std_dev));
    EXPECT_TRUE(std::isnan(w2.cv));
    EXPECT_TRUE(std::isnan(w2.cv_interval.low));
    const auto& w1 = g.windows[1];  // one window of τ: a mean but no spread
    EXPECT_EQ(w1.windows, 1);
    EXPECT_TRUE(std::isnan(w1.cv));
    for (const auto& [k, v] : g.key_values())
        if (k == "feed_rate_cv_window_1tau" || k == "feed_rate_mean_ci95_half_width_kg_per_s") {
            EXPECT_TRUE(std::isnan(v)) << k;
        }
}

// The barrel keeps filling at 5 % of the discharge: inflow exceeds outflow and the statistics must
// say so, with the drift recovered inside its interval.
TEST(FeedRateSteady, HoldUpDriftBreaksTheMassBalance) {
    const LateFeeder f;
    std::vector<double> t, m;
    f.events(20.0, 37, t, m);
    FeedRateOptions o;
    o.start_up = FeedRateOptions::StartUp::given;
    o.start_time = 2.0;
    o.end_time = 20.0;
    o.rotation_period = f.tau;
    const double drift = 0.05 * f.q;
    o.holdup = f.holdup(20.0, 38, drift);
    const FeedRateSummary s = summarize_feed_rate(t, m, o);
    ASSERT_TRUE(s.balance.measured);
    EXPECT_FALSE(s.balance.agrees);
    EXPECT_FALSE(s.steady);
    EXPECT_LE(s.balance.drift.low, drift);
    EXPECT_GE(s.balance.drift.high, drift);
    EXPECT_NEAR(s.balance.inflow, s.mean_rate + s.balance.drift.value, 1e-15);
    // Without the drift the same record balances.
    o.holdup = f.holdup(20.0, 38, 0.0);
    EXPECT_TRUE(summarize_feed_rate(t, m, o).balance.agrees);
}

/// A drift that is significant but smaller than the mean feed rate's own half-width (0.2 % of Q
/// here, against a half-width of about 1.5 %) cannot move the mean by more than its uncertainty:
/// the balance agrees. The 5 % drift above does not.
TEST(FeedRateSteady, ASignificantButNegligibleDriftStillBalances) {
    const LateFeeder f;
    std::vector<double> t, m;
    f.events(20.0, 37, t, m);
    FeedRateOptions o;
    o.start_up = FeedRateOptions::StartUp::given;
    o.start_time = 2.0;
    o.end_time = 20.0;
    o.rotation_period = f.tau;
    o.holdup = f.holdup(20.0, 38, 0.002 * f.q);
    const FeedRateSummary s = summarize_feed_rate(t, m, o);
    ASSERT_TRUE(s.balance.measured);
    EXPECT_GT(s.balance.drift.low, 0.0) << "the drift must be significant for this test to mean anything";
    EXPECT_LT(s.balance.drift.high, s.mean_interval.half_width);
    EXPECT_TRUE(s.balance.agrees);
}

/// The feeder's whole hold-up: the barrel's (LateFeeder::holdup) plus a hopper that holds
/// h0 + fill (1 − e^{−t/t_fill}) + excess · t [kg] — excess = supply − discharge [kg/s] — with noise.
HoldUpSeries feeder_holdup(const HoldUpSeries& barrel, double h0, double fill, double t_fill, double excess,
                           std::uint64_t seed, double noise = 1e-4) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> e(0.0, noise);
    HoldUpSeries h = barrel;
    for (std::size_t i = 0; i < h.times.size(); ++i)
        h.mass[i] += h0 + fill * (1.0 - std::exp(-h.times[i] / t_fill)) + excess * h.times[i] + e(rng);
    return h;
}

// The constant supply of the 9-s runs exceeded the discharge by 6 % (0.020 against 0.0188 kg/s):
// the barrel's hold-up is level, but the hopper fills at 0.06 Q. The feeder's hold-up must say so
// (MSER finds no stationary part of a ramp; its drift's interval holds 0.06 Q); with a supply that
// matches the discharge (a level-controlled hopper: a fill transient, then level) the record is
// steady and starts after the hopper's transient.
TEST(FeedRateSteady, AFillingHopperIsNotSteady) {
    const LateFeeder f;
    std::vector<double> t, m;
    f.events(20.0, 41, t, m);
    FeedRateOptions o;
    o.start_up = FeedRateOptions::StartUp::detect;
    o.end_time = 20.0;
    o.rotation_period = f.tau;
    o.holdup = f.holdup(20.0, 42);
    const double excess = 0.06 * f.q;
    o.feeder_holdup = feeder_holdup(o.holdup, 0.003, 0.0, 1.0, excess, 43);
    const FeedRateSummary s = summarize_feed_rate(t, m, o);
    EXPECT_TRUE(s.detection.holdup_steady);  // the barrel alone looks steady, as in the 9-s runs
    ASSERT_TRUE(s.feeder_balance.measured);
    EXPECT_FALSE(s.detection.feeder_steady);
    EXPECT_FALSE(s.steady);
    EXPECT_NE(s.steady_note.find("feeder's hold-up"), std::string::npos) << s.steady_note;
    // With a given start (3 s) the barrel balances, the feeder does not, and the drift's interval
    // holds the excess supply 0.06 Q.
    FeedRateOptions given = o;
    given.start_up = FeedRateOptions::StartUp::given;
    given.start_time = 3.0;
    const FeedRateSummary g = summarize_feed_rate(t, m, given);
    EXPECT_TRUE(g.balance.agrees);
    EXPECT_FALSE(g.feeder_balance.agrees);
    EXPECT_FALSE(g.steady);
    EXPECT_NE(g.steady_note.find("supply"), std::string::npos) << g.steady_note;
    EXPECT_LE(g.feeder_balance.drift.low, excess);
    EXPECT_GE(g.feeder_balance.drift.high, excess);
    // The supply by conservation: discharge + dM/dt.
    EXPECT_NEAR(g.feeder_balance.inflow, g.mean_rate + g.feeder_balance.drift.value, 1e-15);

    // Level-controlled: the hopper fills by 10 g with t_fill = 1 s, then holds. Its transient
    // 0.01 e^{−t} falls below the noise 1e-4 at t = ln 100 = 4.6 s.
    o.feeder_holdup = feeder_holdup(o.holdup, 0.003, 0.01, 1.0, 0.0, 43);
    const FeedRateSummary l = summarize_feed_rate(t, m, o);
    RecordProperty("feeder_start", std::to_string(l.detection.feeder_start));
    EXPECT_TRUE(l.steady) << l.steady_note;
    EXPECT_TRUE(l.feeder_balance.agrees);
    EXPECT_GT(l.detection.feeder_start, 2.3);  // not before the transient has halved 4 times
    EXPECT_LT(l.detection.feeder_start, 7.0);
    EXPECT_GE(l.start_time, l.detection.feeder_start);
}

// A feed rate that rises by 10 % over the record (the hopper's head grows) while both hold-ups are
// level: the per-revolution batch rates have a trend, and the slope's interval holds the true one,
// Q · 0.1 / 18.7 s. MSER alone does not see a drift this slow under this noise (asserted, so the
// test shows what the trend test adds).
TEST(FeedRateSteady, ADriftingFeedRateIsNotSteady) {
    const LateFeeder f;
    const double drift = 0.1 / (20.0 - f.t_on);  // [1/s]
    std::vector<double> t, m;
    f.events(20.0, 44, t, m, drift);
    FeedRateOptions o;
    o.start_up = FeedRateOptions::StartUp::detect;
    o.end_time = 20.0;
    o.rotation_period = f.tau;
    o.holdup = f.holdup(20.0, 45);
    o.feeder_holdup = feeder_holdup(o.holdup, 0.003, 0.0, 1.0, 0.0, 46);
    const FeedRateSummary s = summarize_feed_rate(t, m, o);
    RecordProperty("trend", std::to_string(s.trend.slope.value));
    RecordProperty("trend_half_width", std::to_string(s.trend.slope.half_width));
    EXPECT_TRUE(s.detection.rate_steady);
    EXPECT_TRUE(s.balance.agrees);
    EXPECT_TRUE(s.feeder_balance.agrees);
    ASSERT_TRUE(s.trend.tested);
    EXPECT_FALSE(s.trend.agrees);
    EXPECT_FALSE(s.steady);
    EXPECT_NE(s.steady_note.find("feed rate drifts"), std::string::npos) << s.steady_note;
    EXPECT_LE(s.trend.slope.low, f.q * drift);
    EXPECT_GE(s.trend.slope.high, f.q * drift);
    // Without the drift the same record is steady.
    std::vector<double> t0, m0;
    f.events(20.0, 44, t0, m0);
    const FeedRateSummary g = summarize_feed_rate(t0, m0, o);
    EXPECT_TRUE(g.trend.agrees);
    EXPECT_TRUE(g.steady) << g.steady_note;
}

// The trend test's error rates on 100 records of 37 revolutions each: a stationary feed is called
// drifting in about 5 % of records (the interval's level; 1 … 12 allowed: binomial tails below
// 1 %), and the 10 % drift above (3.9 standard errors of the slope: 9e-4 kg/s per batch over 37
// batches, power ≈ 97 %) is found in ≥ 85.
TEST(FeedRateSteady, TrendTestFalseAlarmsAndPower) {
    const LateFeeder f;
    const int trials = 100;
    int false_alarms = 0, found = 0;
    for (int trial = 0; trial < trials; ++trial) {
        FeedRateOptions o;
        o.start_time = f.t_on;
        o.end_time = 20.0;
        o.rotation_period = f.tau;
        std::vector<double> t, m;
        f.events(20.0, 2000 + static_cast<std::uint64_t>(trial), t, m);
        if (!summarize_feed_rate(t, m, o).trend.agrees) ++false_alarms;
        t.clear();
        m.clear();
        f.events(20.0, 5000 + static_cast<std::uint64_t>(trial), t, m, 0.1 / (20.0 - f.t_on));
        if (!summarize_feed_rate(t, m, o).trend.agrees) ++found;
    }
    RecordProperty("false_alarms", false_alarms);
    RecordProperty("found", found);
    EXPECT_GE(false_alarms, 1);
    EXPECT_LE(false_alarms, 12);
    EXPECT_GE(found, 85);
}

// Coverage of the mean's interval on the feeder-like discharge: 200 independent records, 95 %.
// Batches of whole revolutions make the flight pulsation cancel; bins of τ/4 treated as
// independent samples would not (their sd holds the pulsation).
TEST(FeedRateSteady, MeanIntervalCoversTheTrueRate) {
    const LateFeeder f;
    int covered = 0;
    const int trials = 200;
    for (int trial = 0; trial < trials; ++trial) {
        std::vector<double> t, m;
        f.events(11.3, 1000 + static_cast<std::uint64_t>(trial), t, m);
        FeedRateOptions o;
        o.start_time = f.t_on;
        o.end_time = 11.3;  // 20 revolutions
        o.rotation_period = f.tau;
        const FeedRateSummary s = summarize_feed_rate(t, m, o);
        if (s.mean_interval.low <= f.q && f.q <= s.mean_interval.high) ++covered;
    }
    RecordProperty("covered", covered);
    EXPECT_GT(covered, 0.90 * trials);
    EXPECT_LT(covered, 0.99 * trials);
}

/// A stationary hold-up that oscillates once per revolution and ends on a flat stretch (the flight
/// at rest relative to the slot for the last quarter of a revolution, as in a 9-s MCC feeder run):
/// the last five batches of 5 samples have almost no variance, so an unrestricted MSER puts its
/// minimum there and calls a stationary record unsteady. Two revolutions of tail keep it honest.
TEST(FeedRateSteady, AnOscillatingHoldUpEndingFlatIsSteadyFromItsFill) {
    const double tau = 0.5, dt = 0.01, end = 9.0, h_inf = 9.6e-3, a = 3e-4;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> e(0.0, 2e-5);
    HoldUpSeries h;
    for (int i = 1; dt * i <= end + 1e-12; ++i) {
        const double t = dt * i;
        const double osc = t < end - 0.25 ? a * std::sin(2 * pi * t / tau) : a * std::sin(2 * pi * (end - 0.25) / tau);
        h.times.push_back(t);
        h.mass.push_back(h_inf * (1.0 - std::exp(-t / 0.2)) + osc + (t < end - 0.25 ? e(rng) : 0.0));
    }
    // The contrast, on the series itself: searching to the last 5 batches puts d* at the end.
    EXPECT_FALSE(mser_truncation(h.mass, 5, 5).steady);
    EXPECT_TRUE(mser_truncation(h.mass, 5, 20).steady);  // 20 batches of 5 samples = 2 τ
    std::vector<double> t, m;
    for (double tk = 0.3; tk < end; tk += 0.001) {  // a steady discharge of 1 g/s
        t.push_back(tk);
        m.push_back(1e-6);
    }
    const SteadyStart s = detect_steady_start(t, m, h, 0.0, end, tau);
    EXPECT_TRUE(s.holdup_steady);
    EXPECT_LT(s.holdup_start, 2.0);  // the fill e^{-t/0.2} is below the noise after ~1.5 s
}

}  // namespace
}  // namespace screwdem::measure
