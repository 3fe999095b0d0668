// The accuracy section of `screwdem check`: what it prints for settings inside and outside the
// measured range of a synthetic table (errors 0.1 x setting, CPU 1/setting), the knob values it
// reads from a case, and that the table compiled into the program covers every knob it looks up.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "../app/cli_support.hpp"
#include "screwdem/measure/accuracy_table.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/accuracy_advice.hpp"

using namespace screwdem;

namespace {
measure::AccuracyTable synthetic() {
    return measure::parse_accuracy_table(
        "knob,setting,problem,observable,error,noise,cpu_seconds\n"
        "dt,0.05,a,x,0.005,0,20\ndt,0.1,a,x,0.01,0,10\ndt,0.2,a,x,0.02,0,5\ndt,0.4,a,x,0.04,0,2.5\n"
        "skin,0.05,a,x,0.004,0.006,4\nskin,0.3,a,x,0,0.006,3\n",
        "synthetic.csv");
}
}  // namespace

TEST(AccuracyAdvice, PrintsBandsCostAndTheCheapestSettingWithinTheTarget) {
    std::ostringstream out;
    sim::print_accuracy_advice(synthetic(), {{"dt", 0.15}, {"skin", 0.1}}, 0.025, out);
    const std::string s = out.str();
    EXPECT_NE(s.find("a x: 1.00 % .. 2.00 %"), std::string::npos) << s;              // bracketed by 0.1 and 0.2
    EXPECT_NE(s.find("CPU cost 0.333 x that of 0.05 t_R"), std::string::npos) << s;  // 20 -> 20/3 (1/setting)
    EXPECT_NE(s.find("cheapest measured 0.2 t_R (time.rayleigh_fraction = 0.2"), std::string::npos) << s;
    EXPECT_NE(s.find("CPU 0.75 x the case's setting"), std::string::npos) << s;  // (1/0.2)/(1/0.15)
    EXPECT_NE(s.find("within its run-to-run noise"), std::string::npos) << s;    // skin: 0.4 % .. 0 % <= 0.6 %
}

TEST(AccuracyAdvice, ASettingOutsideTheMeasuredRangeSaysSo) {
    std::ostringstream out;
    sim::print_accuracy_advice(synthetic(), {{"dt", 0.6}}, 0.001, out);
    const std::string s = out.str();
    EXPECT_NE(s.find("outside the measured range 0.05 t_R .. 0.4 t_R, no estimate"), std::string::npos) << s;
    EXPECT_NE(s.find("not predicted outside the measured range"), std::string::npos) << s;
    EXPECT_NE(s.find("no measured setting keeps every observable within it"), std::string::npos) << s;
}

TEST(AccuracyAdvice, TheCompiledTableCoversEveryKnobTheCheckReads) {
    const auto& t = sim::measured_accuracy_table();
    for (const char* knob : {"dt", "E", "skin", "cg"}) {
        EXPECT_GE(t.settings(knob).size(), 3u) << knob;
        EXPECT_FALSE(t.observables(knob).empty()) << knob;
    }
    for (const auto& r : t.rows) EXPECT_GT(r.cpu_seconds, 0.0) << "line " << r.line;
}

TEST(AccuracyAdvice, KnobValuesOfACase) {
    const auto dir = cli_test::scratch("accuracy_knobs");
    std::ofstream(dir / "bed.toml") << cli_test::small_case(50);
    const scene::Scene sc = scene::load_case((dir / "bed.toml").string(), {"neighbour.skin=0.0006"});
    const sim::Simulation simulation(sc, 1);
    const auto k = sim::case_knob_values(simulation, sc);
    auto value = [&](const std::string& name) {
        for (const auto& [n, v] : k)
            if (n == name) return v;
        return -1.0;
    };
    EXPECT_NEAR(value("dt"), simulation.dt() / simulation.time_scales().rayleigh_time, 1e-12);
    EXPECT_DOUBLE_EQ(value("E"), 5e6);
    EXPECT_NEAR(value("skin"), 0.0006 / (2.0 * simulation.mean_radius()), 1e-12);
    EXPECT_EQ(value("cg"), -1.0);  // no [[cg]] in the case
}

TEST(AccuracyAdvice, CheckRefusesABadTargetError) {
    const auto dir = cli_test::scratch("accuracy_target");
    std::ofstream(dir / "bed.toml") << cli_test::small_case(50);
    for (const char* bad : {"5x", "150%", "0"}) {
        const auto r = cli_test::run({"screwdem", "check", "bed.toml", "--no-estimate", "--target-error", bad}, dir);
        EXPECT_EQ(r.exit_code, 2) << bad;
        EXPECT_NE(r.err.find("--target-error"), std::string::npos) << r.err;
    }
    const auto ok = cli_test::run({"screwdem", "check", "bed.toml", "--no-estimate", "--target-error", "5%"}, dir);
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
    EXPECT_NE(ok.out.find("within 5.00 %"), std::string::npos) << ok.out;
}

TEST(AccuracyAdvice, NamesTheProblemMeasuredOnTheCaseItself) {
    const auto table = measure::parse_accuracy_table(
        "# comment\n# measured on: a = cases/x.toml\nknob,setting,problem,observable,error,noise,cpu_seconds\n"
        "dt,0.1,a,x,0.01,0,10\ndt,0.2,a,x,0.02,0,5\n",
        "with_case.csv");
    ASSERT_EQ(table.measured_on.size(), 1u);
    EXPECT_EQ(table.measured_on.at("a"), "cases/x.toml");
    EXPECT_TRUE(sim::is_measured_case("/home/u/screwdem/cases/x.toml", "cases/x.toml"));
    EXPECT_TRUE(sim::is_measured_case("./x.toml", "cases/x.toml"));  // run from inside cases/
    EXPECT_FALSE(sim::is_measured_case("other/x.toml", "cases/x.toml"));
    EXPECT_FALSE(sim::is_measured_case("cases/y.toml", "cases/x.toml"));
    std::ostringstream own, other;
    sim::print_accuracy_advice(table, {{"dt", 0.15}}, std::nullopt, own, "/repo/cases/x.toml");
    sim::print_accuracy_advice(table, {{"dt", 0.15}}, std::nullopt, other, "/repo/cases/y.toml");
    EXPECT_NE(own.str().find("problem a (cases/x.toml) measured on this case"), std::string::npos) << own.str();
    EXPECT_EQ(own.str().find("not measured on this case"), std::string::npos) << own.str();
    EXPECT_NE(other.str().find("of the reference problems a; not measured on this case"), std::string::npos)
        << other.str();
}

TEST(AccuracyAdvice, TheCompiledTableNamesTheCaseOfItsFeederRows) {
    // The feeder rows were measured on this case (docs/accuracy-cost.md §8.1); the file must exist.
    const auto& m = sim::measured_accuracy_table().measured_on;
    ASSERT_EQ(m.count("feeder"), 1u);
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(SCREWDEM_SOURCE_DIR) / m.at("feeder"))) << m.at("feeder");
}
