// Lookups in the accuracy-cost table on a synthetic table whose answers follow from its construction:
// error = 0.1 x setting (so bands are known), CPU time = 1 / setting (a power law, which log-log
// interpolation reproduces exactly, so cost ratios are known in closed form).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "screwdem/core/error.hpp"
#include "screwdem/measure/accuracy_table.hpp"

using namespace screwdem;
using namespace screwdem::measure;

namespace {

std::string synthetic_table(double noise_a = 0.0) {
    std::string t = "# synthetic\nknob,setting,problem,observable,error,noise,cpu_seconds,extra\n";
    for (double s : {0.05, 0.1, 0.2, 0.4}) {
        char row[200];
        std::snprintf(row, sizeof row, "dt,%g,a,x,%g,%g,%g,ignored\n", s, 0.1 * s, noise_a, 1.0 / s);
        t += row;
        std::snprintf(row, sizeof row, "dt,%g,b,y,%g,0,%g,ignored\n", s, 0.05 * s, 2.0 / s);
        t += row;
    }
    return t;
}

std::string parse_error(const std::string& text) {
    try {
        parse_accuracy_table(text, "table.csv");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(AccuracyTable, ParsesRowsAndNamesTheLineOfABadOne) {
    const AccuracyTable t = parse_accuracy_table(synthetic_table(), "table.csv");
    EXPECT_EQ(t.rows.size(), 8u);
    EXPECT_EQ(t.settings("dt").size(), 4u);
    EXPECT_EQ(t.observables("dt").size(), 2u);
    EXPECT_TRUE(t.settings("E").empty());

    const std::string missing = parse_error("knob,setting,problem,observable,error,cpu_seconds\n");
    EXPECT_NE(missing.find("table.csv:1"), std::string::npos) << missing;
    EXPECT_NE(missing.find("'noise'"), std::string::npos) << missing;
    const std::string bad = parse_error(
        "knob,setting,problem,observable,error,noise,cpu_seconds\ndt,0.1,a,x,0.01,0,1\ndt,0.2,a,x,abc,0,1\n");
    EXPECT_NE(bad.find("table.csv:3"), std::string::npos) << bad;
    EXPECT_NE(bad.find("'abc'"), std::string::npos) << bad;
    EXPECT_NE(parse_error("knob,setting,problem,observable,error,noise,cpu_seconds\ndt,0,a,x,0.01,0,1\n").find("positive"),
              std::string::npos);
    EXPECT_NE(parse_error("").find("empty"), std::string::npos);
}

TEST(AccuracyTable, BandIsTheMeasuredErrorOrTheTwoThatBracketTheSetting) {
    const AccuracyTable t = parse_accuracy_table(synthetic_table(), "table.csv");
    const auto at = error_band(t, "dt", "a", "x", 0.2);
    ASSERT_TRUE(at && at->in_range);
    EXPECT_DOUBLE_EQ(at->low, 0.02);
    EXPECT_DOUBLE_EQ(at->high, 0.02);
    const auto between = error_band(t, "dt", "a", "x", 0.15);
    ASSERT_TRUE(between && between->in_range);
    EXPECT_DOUBLE_EQ(between->low, 0.01);
    EXPECT_DOUBLE_EQ(between->high, 0.02);
    // Outside the measured range: no estimate, and the range is reported.
    const auto outside = error_band(t, "dt", "a", "x", 0.5);
    ASSERT_TRUE(outside);
    EXPECT_FALSE(outside->in_range);
    EXPECT_DOUBLE_EQ(outside->range_lo, 0.05);
    EXPECT_DOUBLE_EQ(outside->range_hi, 0.4);
    EXPECT_FALSE(error_band(t, "dt", "a", "x", 0.01)->in_range);
    EXPECT_FALSE(error_band(t, "dt", "c", "x", 0.1).has_value());  // never measured
}

TEST(AccuracyTable, CostRatioInterpolatesAPowerLawExactly) {
    const AccuracyTable t = parse_accuracy_table(synthetic_table(), "table.csv");
    // CPU ∝ 1/setting for both problems: from 0.1 to 0.3 costs 1/3, from 0.05 to 0.4 costs 1/8.
    EXPECT_NEAR(*cost_ratio(t, "dt", 0.1, 0.3), 1.0 / 3.0, 1e-12);
    EXPECT_NEAR(*cost_ratio(t, "dt", 0.05, 0.4), 0.125, 1e-12);
    EXPECT_FALSE(cost_ratio(t, "dt", 0.1, 0.8).has_value());
    EXPECT_FALSE(cost_ratio(t, "E", 0.1, 0.2).has_value());
}

TEST(AccuracyTable, CheapestSettingWithinTheTargetCountsNoiseAsNoError) {
    const AccuracyTable t = parse_accuracy_table(synthetic_table(), "table.csv");
    // Errors of a: 0.005, 0.01, 0.02, 0.04; of b: half. Within 2.5 %: 0.2 is the cheapest.
    const auto s = cheapest_within(t, "dt", 0.025, 0.1);
    ASSERT_TRUE(s);
    EXPECT_DOUBLE_EQ(s->setting, 0.2);
    ASSERT_TRUE(s->cost_known);
    EXPECT_NEAR(s->cost_ratio, 0.5, 1e-12);
    EXPECT_DOUBLE_EQ(s->worst_error, 0.02);
    EXPECT_DOUBLE_EQ(cheapest_within(t, "dt", 0.05, 0.1)->setting, 0.4);
    EXPECT_FALSE(cheapest_within(t, "dt", 0.001, 0.1).has_value());  // nothing that good was measured
    // With a's noise at 5 %, its 4 % at 0.4 is noise: 0.4 qualifies, limited by b's 2 %.
    const AccuracyTable noisy = parse_accuracy_table(synthetic_table(0.05), "table.csv");
    EXPECT_DOUBLE_EQ(cheapest_within(noisy, "dt", 0.025, 0.1)->setting, 0.4);
    EXPECT_DOUBLE_EQ(cheapest_within(noisy, "dt", 0.025, 0.1)->worst_error, 0.02);
    EXPECT_DOUBLE_EQ(error_band(noisy, "dt", "a", "x", 0.4)->noise, 0.05);
}
