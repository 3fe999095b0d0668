// Confidence intervals for correlated series: Student-t quantiles against the published table,
// and the coverage of batch means, the block jackknife of a CV and the slope interval on series
// whose true value is known (coverage = the fraction of independent trials whose interval holds
// the truth; for 400 trials at 95 % its standard error is 1.1 %, so the bounds below are ≥ 3 of
// them away from 0.95).
#include "screwdem/measure/feed_rate_interval.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace screwdem::measure {
namespace {

TEST(FeedRateInterval, StudentQuantileMatchesTheTable) {
    // Two-sided 95 % points, e.g. NIST/SEMATECH e-Handbook of Statistical Methods, table 1.3.6.7.2.
    EXPECT_NEAR(student_t_quantile(0.95, 1), 12.7062, 1e-4);
    EXPECT_NEAR(student_t_quantile(0.95, 2), 4.3027, 1e-4);
    EXPECT_NEAR(student_t_quantile(0.95, 3), 3.1824, 1e-4);
    EXPECT_NEAR(student_t_quantile(0.95, 5), 2.5706, 1e-4);
    EXPECT_NEAR(student_t_quantile(0.95, 10), 2.2281, 1e-4);
    EXPECT_NEAR(student_t_quantile(0.95, 30), 2.0423, 1e-4);
    EXPECT_NEAR(student_t_quantile(0.95, 100), 1.9840, 1e-4);
    EXPECT_NEAR(student_t_quantile(0.90, 10), 1.8125, 1e-4);
    EXPECT_TRUE(std::isnan(student_t_quantile(0.95, 0)));
    EXPECT_TRUE(std::isnan(student_t_quantile(1.0, 5)));
}

// AR(1) x_i = φ x_{i−1} + e_i with φ = 0.9: the variance of the mean is (1 + φ)/(1 − φ) = 19 times
// that of independent samples, so an interval that ignored the correlation would cover far less.
TEST(FeedRateInterval, BatchMeansCoverTheMeanOfACorrelatedSeries) {
    std::mt19937_64 rng(21);
    std::normal_distribution<double> e(0.0, 1.0);
    const double phi = 0.9, mu = 3.0;
    int covered = 0, covered_naive = 0;
    const int trials = 400;
    for (int trial = 0; trial < trials; ++trial) {
        std::vector<double> x(2000);
        double v = e(rng) / std::sqrt(1 - phi * phi);  // start in the stationary distribution
        for (double& xi : x) {
            v = phi * v + e(rng);
            xi = mu + v;
        }
        const Interval r = batch_means_interval(x, 100);  // 20 batches of 10 correlation times
        EXPECT_EQ(r.samples, 20);
        if (r.low <= mu && mu <= r.high) ++covered;
        const Interval naive = batch_means_interval(x, 1);  // treats every sample as independent
        if (naive.low <= mu && mu <= naive.high) ++covered_naive;
    }
    RecordProperty("covered", covered);  // --gtest_output=xml shows the measured coverage
    RecordProperty("covered_naive", covered_naive);
    EXPECT_GT(covered, 0.915 * trials);
    EXPECT_LT(covered, 0.985 * trials);
    EXPECT_LT(covered_naive, 0.6 * trials);  // the test can tell: ignoring correlation fails
    // Fewer than two batches: no interval, never a zero width.
    const std::vector<double> few{1.0, 2.0, 3.0};
    const Interval r = batch_means_interval(few, 2);
    EXPECT_EQ(r.samples, 1);
    EXPECT_DOUBLE_EQ(r.value, 2.0);
    EXPECT_TRUE(std::isnan(r.half_width));
    EXPECT_TRUE(std::isnan(r.low));
}

TEST(FeedRateInterval, JackknifeCoversTheCvOfIndependentWindows) {
    std::mt19937_64 rng(22);
    std::normal_distribution<double> q(10.0, 1.0);  // CV = 0.1
    int covered = 0;
    const int trials = 400;
    for (int trial = 0; trial < trials; ++trial) {
        std::vector<double> x(60);
        for (double& xi : x) xi = q(rng);
        const Interval r = cv_jackknife_interval(x, 3);
        EXPECT_EQ(r.samples, 20);
        if (r.low <= 0.1 && 0.1 <= r.high) ++covered;
    }
    RecordProperty("covered", covered);
    // The jackknife of a ratio is approximate; 60 values keep it within a few per cent of 95 %.
    EXPECT_GT(covered, 0.88 * trials);
    EXPECT_LT(covered, 0.99 * trials);
    const std::vector<double> one{2.0};
    EXPECT_TRUE(std::isnan(cv_jackknife_interval(one, 1).value));
    const std::vector<double> three{1.0, 2.0, 3.0};
    const Interval r = cv_jackknife_interval(three, 2);  // one block: value, but no interval
    EXPECT_DOUBLE_EQ(r.value, 0.5);
    EXPECT_TRUE(std::isnan(r.half_width));
    const std::vector<double> zero_mean{-1.0, 1.0, -1.0, 1.0};
    EXPECT_TRUE(std::isnan(cv_jackknife_interval(zero_mean, 1).value));
}

TEST(FeedRateInterval, SlopeIntervalCoversTheTrueSlope) {
    std::mt19937_64 rng(23);
    std::normal_distribution<double> e(0.0, 0.5);
    int covered = 0;
    const int trials = 400;
    for (int trial = 0; trial < trials; ++trial) {
        std::vector<double> x, y;
        for (int i = 0; i < 12; ++i) {
            x.push_back(0.25 * i);
            y.push_back(1.0 - 0.3 * x.back() + e(rng));
        }
        const Interval r = slope_interval(x, y);
        if (r.low <= -0.3 && -0.3 <= r.high) ++covered;
    }
    RecordProperty("covered", covered);
    EXPECT_GT(covered, 0.915 * trials);
    EXPECT_LT(covered, 0.985 * trials);
    const std::vector<double> x2{0.0, 1.0}, y2{1.0, 3.0};
    const Interval two = slope_interval(x2, y2);
    EXPECT_DOUBLE_EQ(two.value, 2.0);
    EXPECT_TRUE(std::isnan(two.half_width));
}

}  // namespace
}  // namespace screwdem::measure
