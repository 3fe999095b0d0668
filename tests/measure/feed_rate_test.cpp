// Feed-rate estimators against removal histories whose rate, fluctuation and spectrum are known in
// closed form: uniform discharge, a sinusoidally modulated discharge and Poisson (shot-noise)
// removals. Derivations of the expected numbers: docs/feed-rate.md.
#include "screwdem/measure/feed_rate.hpp"

#include "screwdem/core/constants.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

namespace screwdem::measure {
namespace {

std::map<std::string, double> as_map(const FeedRateSummary& s, const std::string& prefix = "") {
    std::map<std::string, double> m;
    for (const auto& [k, v] : s.key_values(prefix)) m[k] = v;
    return m;
}

// Events of mass m every 1/64 s (dyadic, so every time and sum below is exact in binary).
TEST(FeedRate, UniformDischargeGivesExactRateAndZeroCv) {
    const double m = 1.0 / 1024.0, dt = 1.0 / 64.0, q = m / dt;  // q = 0.0625 kg/s
    std::vector<double> t, mass;
    for (int k = 1; k <= 1000; ++k) {
        t.push_back(k * dt);
        mass.push_back(m);
    }
    FeedRateOptions o;
    o.start_time = 1.0;
    o.end_time = 11.0;
    o.rotation_period = 0.25;
    o.bin_width = 1.0 / 32.0;  // two events per bin
    const auto s = summarize_feed_rate(t, mass, o);
    ASSERT_TRUE(s.valid);
    EXPECT_EQ(s.events, 640);  // k = 65 .. 704; the event exactly at t0 = 1 s is start-up
    EXPECT_DOUBLE_EQ(s.mean_rate, q);
    ASSERT_EQ(s.windows.size(), 5u);
    for (const auto& w : s.windows) {
        EXPECT_DOUBLE_EQ(w.mean, q) << w.label;
        EXPECT_LT(w.cv, 1e-12) << w.label;
    }
    const auto kv = as_map(s);
    EXPECT_DOUBLE_EQ(kv.at("feed_rate_mean_kg_per_s"), q);
    EXPECT_EQ(kv.at("feed_rate_windows_window_0.125tau"), 320.0);  // 10 s / (0.25 s / 8)
    EXPECT_LT(kv.at("feed_rate_cv_window_1tau"), 1e-12);
    EXPECT_EQ(kv.count("feed_rate_std_kg_per_s_window_0.25tau"), 1u);
    EXPECT_EQ(s.series.rate.size(), 320u);
    for (double r : s.series.rate) EXPECT_DOUBLE_EQ(r, q);
    // Every batch of one revolution holds the same mass: the mean's interval has zero width, from
    // 40 batches (10 s / 0.25 s > 30 batches, so batches of 2 τ: 20 of them).
    EXPECT_EQ(s.batch_length, 0.5);
    EXPECT_EQ(s.mean_interval.samples, 20);
    EXPECT_EQ(s.mean_interval.half_width, 0.0);
    EXPECT_EQ(kv.at("feed_rate_mean_ci95_low_kg_per_s"), q);
    EXPECT_EQ(kv.at("feed_rate_cv_blocks_window_0.125tau"), 20.0);  // 16 windows per block
    EXPECT_LT(kv.at("feed_rate_cv_ci95_high_window_0.125tau"), 1e-12);
}

// Rate Q + A sin(2 pi f t): events of mass m where the cumulative mass
// M(t) = Q t + A (1 - cos 2 pi f t) / (2 pi f) reaches k m (Newton on the monotone M, A < Q).
struct Sinusoid {
    double q = 1.0, a = 0.3, f = 1.7, m = 1e-5, duration = 10.0;
    double cumulative(double t) const { return q * t + a * (1.0 - std::cos(2 * pi * f * t)) / (2 * pi * f); }
    double rate(double t) const { return q + a * std::sin(2 * pi * f * t); }
    void events(std::vector<double>& t, std::vector<double>& mass) const {
        double tk = 0.0;
        for (long k = 1;; ++k) {
            const double target = k * m;
            for (int it = 0; it < 30; ++it) {
                const double step = (cumulative(tk) - target) / rate(tk);
                tk -= step;
                if (std::abs(step) < 1e-15) break;
            }
            if (tk > duration) return;
            t.push_back(tk);
            mass.push_back(m);
        }
    }
};

TEST(FeedRate, SinusoidalDischargeMatchesSincAttenuationAndFrequency) {
    const Sinusoid s;
    std::vector<double> t, mass;
    s.events(t, mass);
    FeedRateOptions o;
    o.start_time = 0.0;
    o.end_time = s.duration;
    o.rotation_period = 0.5;  // so f tau = 0.85
    o.windows_in_seconds = {0.01};
    const auto r = summarize_feed_rate(t, mass, o);
    ASSERT_TRUE(r.valid);
    // Mean: exact mean of the sinusoid over (0, T], up to one event mass of quantisation.
    EXPECT_NEAR(r.mean_rate, s.cumulative(s.duration) / s.duration, s.m / s.duration);
    for (const auto& w : r.windows) {
        // The window-W average of the sinusoid centred at c is Q + A sinc(pi f W) sin(2 pi f c);
        // its sample standard deviation over the windows is computed here from that formula, not
        // from the events. Counting quantisation changes each window rate by less than m/W, which
        // bounds the change of the sample sd by (m/W) sqrt(n/(n-1)).
        const int n = w.windows;
        ASSERT_GE(n, 2) << w.label;
        const double x = pi * s.f * w.window, sinc = std::sin(x) / x;
        double mean = 0.0, ss = 0.0;
        std::vector<double> v;
        for (int j = 0; j < n; ++j) v.push_back(s.q + s.a * sinc * std::sin(2 * pi * s.f * (j + 0.5) * w.window));
        for (double y : v) mean += y / n;
        for (double y : v) ss += (y - mean) * (y - mean);
        const double sd = std::sqrt(ss / (n - 1));
        EXPECT_NEAR(w.std_dev, sd, 1.01 * s.m / w.window * std::sqrt(n / (n - 1.0))) << w.label;
        EXPECT_NEAR(w.cv, sd / mean, 2e-3 * w.cv + 1e-4) << w.label;
    }
    // W = 0.01 s << 1/f: CV -> A / (sqrt(2) Q); the sinc factor 0.9995 and finite sampling of the
    // phases keep it within 1 %.
    const auto kv = as_map(r);
    EXPECT_NEAR(kv.at("feed_rate_cv_window_0.01s"), s.a / std::sqrt(2.0) / s.q, 0.01 * s.a / std::sqrt(2.0));
    // Longer windows smooth more: |sinc| falls from 0.98 (tau/8) to 0.15 (2 tau) for f = 1.7 Hz.
    EXPECT_GT(kv.at("feed_rate_cv_window_0.125tau"), kv.at("feed_rate_cv_window_0.5tau"));
    EXPECT_GT(kv.at("feed_rate_cv_window_0.5tau"), kv.at("feed_rate_cv_window_2tau"));
    // Dominant frequency within one native bin 1/T = 0.1 Hz.
    EXPECT_NEAR(r.peak.resolution_hz, 1.0 / s.duration, 1e-12);
    EXPECT_NEAR(r.peak.frequency_hz, s.f, r.peak.resolution_hz);
    EXPECT_NEAR(r.peak.per_rotation, s.f * o.rotation_period, r.peak.resolution_hz * o.rotation_period);
    EXPECT_DOUBLE_EQ(kv.at("dominant_frequency_per_rotation"), r.peak.per_rotation);
    // A pure tone: peak / (total power per native bin) = 1 / ENBW of the Hann taper = 1/1.5
    // (Harris 1978, Table 1); 5 % for the tone falling between grid points.
    EXPECT_NEAR(r.peak.relative_power, 1.0 / 1.5, 0.05);
}

// Poisson removals at rate lambda = Q/m: the count in a window W is Poisson(lambda W), so the
// window rate m N / W has sd m sqrt(lambda W) / W and CV = 1 / sqrt(lambda W) = 1 / sqrt(Q W / m).
// The sample sd over n windows has relative standard error about 1/sqrt(2 n) (excess kurtosis
// 1/(lambda W) is small); tolerances are >= 4 such standard errors.
TEST(FeedRate, PoissonRemovalsGiveShotNoiseCv) {
    const double q = 0.5, m = 1e-3, duration = 1000.0;
    std::mt19937_64 rng(20261212);
    std::exponential_distribution<double> gap(q / m);
    std::vector<double> t, mass;
    for (double tk = gap(rng); tk <= duration; tk += gap(rng)) {
        t.push_back(tk);
        mass.push_back(m);
    }
    FeedRateOptions o;
    o.end_time = duration;
    o.windows_in_seconds = {0.02, 0.1, 1.0};
    const auto r = summarize_feed_rate(t, mass, o);
    ASSERT_TRUE(r.valid);
    // Mean: Poisson count sd sqrt(5e5) -> relative 1.4e-3; allow 4 sd.
    EXPECT_NEAR(r.mean_rate, q, 4 * q / std::sqrt(q / m * duration));
    ASSERT_EQ(r.windows.size(), 3u);
    for (const auto& w : r.windows) {
        const double expected = 1.0 / std::sqrt(q * w.window / m);
        const double rel_se = 1.0 / std::sqrt(2.0 * w.windows);
        EXPECT_NEAR(w.cv, expected, std::max(4.5 * rel_se, 0.03) * expected) << w.label;
    }
}

TEST(FeedRate, StartUpBurstIsExcluded) {
    std::vector<double> t, mass;
    for (int k = 0; k < 100; ++k) {  // a burst of heavy removals during start-up, incl. one at t0
        t.push_back(0.5 + 0.005 * k);
        mass.push_back(0.1);
    }
    t.push_back(2.0);
    mass.push_back(5.0);
    for (int k = 1; k <= 256; ++k) {  // 0.25 kg/s afterwards: 1/64 kg every 1/16 s
        t.push_back(2.0 + k / 16.0);
        mass.push_back(1.0 / 64.0);
    }
    FeedRateOptions o;
    o.start_time = 2.0;
    o.end_time = 18.0;
    const auto r = summarize_feed_rate(t, mass, o);
    EXPECT_EQ(r.events, 256);
    EXPECT_DOUBLE_EQ(r.mean_rate, 0.25);
}

// Nothing discharged in (t0, t1]: the mean is a measured 0 kg/s, but a CV (sd / 0) and a dominant
// frequency do not exist — they are NaN (null in summary.json), never 0.
TEST(FeedRate, EmptyHistoryGivesAFlagAndUndefinedStatistics) {
    FeedRateOptions o;
    o.start_time = 1.0;
    o.end_time = 5.0;
    o.rotation_period = 0.5;
    const auto r = summarize_feed_rate({}, {}, o);
    EXPECT_FALSE(r.valid);
    EXPECT_FALSE(r.steady);
    EXPECT_FALSE(r.note.empty());
    const auto kv = as_map(r);
    EXPECT_EQ(kv.at("feed_rate_valid"), 0.0);
    EXPECT_EQ(kv.at("feed_rate_mean_kg_per_s"), 0.0);
    EXPECT_EQ(kv.at("feed_rate_std_kg_per_s_window_1tau"), 0.0);  // 8 windows, all empty
    EXPECT_TRUE(std::isnan(kv.at("feed_rate_cv_window_1tau")));
    EXPECT_TRUE(std::isnan(kv.at("dominant_frequency_hz")));
    // Only start-up removals, and an end time before the start: both flagged.
    const std::vector<double> t{0.5}, m{1.0};
    EXPECT_FALSE(summarize_feed_rate(t, m, o).valid);
    o.end_time = 0.5;
    const auto bad = summarize_feed_rate(t, m, o);
    EXPECT_FALSE(bad.valid);
    EXPECT_TRUE(std::isnan(bad.mean_rate));
    EXPECT_THROW(summarize_feed_rate(t, std::vector<double>{}, o), std::invalid_argument);
}

// Two planes sampled every 1/128 s: +0.5 kg/s through plane 0, a net backflow of -0.125 kg/s
// through plane 1 alternating between -0.25 and 0 (a square wave of period 2 samples, f = 64 Hz).
TEST(FeedRate, PlaneCrossingsGiveSignedRatesPerPlane) {
    PlaneCrossingSeries p;
    p.plane_z = {0.0, 0.1};
    const double dt = 1.0 / 128.0;
    for (int i = 1; i <= 1024; ++i) {
        p.times.push_back(i * dt);
        p.net_mass.push_back(0.5 * dt);
        p.net_mass.push_back(i % 2 ? -0.25 * dt : 0.0);
    }
    FeedRateOptions o;
    o.bin_width = dt;
    o.windows_in_seconds = {2 * dt, 0.25};
    const auto s = summarize_plane_crossings(p, o);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_DOUBLE_EQ(s[0].mean_rate, 0.5);
    EXPECT_DOUBLE_EQ(s[1].mean_rate, -0.125);
    EXPECT_LT(s[0].windows[0].cv, 1e-12);
    EXPECT_LT(s[1].windows[0].cv, 1e-12);  // a window of two samples averages the square wave out
    EXPECT_NEAR(s[1].peak.frequency_hz, 64.0, s[1].peak.resolution_hz);  // Nyquist tone
    EXPECT_EQ(as_map(s[1], "plane_1_").count("plane_1_feed_rate_mean_kg_per_s"), 1u);
    p.net_mass.pop_back();
    EXPECT_THROW(summarize_plane_crossings(p, o), std::invalid_argument);
}

}  // namespace
}  // namespace screwdem::measure
