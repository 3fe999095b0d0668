// summary.json and the terminal report (docs/output.md, "summary.json" and "Terminal"):
//  - every number of the summary is a quantity {"value", "unit"} with a non-empty unit;
//  - undefined statistics of a short synthetic discharge (fewer than two windows or batches) and
//    of an empty measurement window are null, the defined ones equal the hand-computed values;
//  - program version = the CMake project version, commit a git hash or "unknown", dates ISO 8601;
//  - `check` and `run` warn when the feed-rate window is empty;
//  - the thermo line's kinetic energy, contacts and overlap equal the state summed here;
//  - the ETA is the particle-count model times the recently measured cost of a particle-step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "screwdem/core/constants.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/build_info.hpp"
#include "screwdem/sim/run.hpp"
#include "screwdem/sim/run_summary.hpp"
#include "screwdem/sim/simulation.hpp"
#include "screwdem/sim/terminal_report.hpp"
#include "test_scenes.hpp"

using namespace screwdem;

namespace {

const io::JsonObject* object_at(const io::JsonObject& o, const std::vector<std::string>& path) {
    const io::JsonObject* cur = &o;
    for (const auto& k : path) {
        const io::JsonValue* v = cur->find(k);
        if (!v) return nullptr;
        const auto* p = std::get_if<std::shared_ptr<io::JsonObject>>(&v->storage());
        if (!p) return nullptr;
        cur = p->get();
    }
    return cur;
}

/// The "value" of the quantity at `path`: NaN for null; throws when it is not a quantity.
double value_at(const io::JsonObject& o, const std::vector<std::string>& path) {
    const io::JsonObject* q = object_at(o, path);
    if (!q || !q->find("value") || !q->find("unit")) throw std::runtime_error("no quantity at " + path.back());
    const auto& v = q->find("value")->storage();
    if (std::holds_alternative<std::monostate>(v)) return std::nan("");
    if (const auto* d = std::get_if<double>(&v)) return *d;
    if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
    if (const auto* u = std::get_if<std::uint64_t>(&v)) return static_cast<double>(*u);
    throw std::runtime_error("value at " + path.back() + " is not a number");
}

std::string text_at(const io::JsonObject& o, const std::vector<std::string>& path) {
    std::vector<std::string> parent(path.begin(), path.end() - 1);
    const io::JsonObject* p = object_at(o, parent);
    const io::JsonValue* v = p ? p->find(path.back()) : nullptr;
    const auto* s = v ? std::get_if<std::string>(&v->storage()) : nullptr;
    return s ? *s : "<absent>";
}

/// Every numeric leaf (number or array of numbers) must be the "value" of an object whose only
/// other member is a non-empty "unit" string; returns the paths that break this.
void collect_unitless(const io::JsonObject& o, const std::string& where, std::vector<std::string>& bad, int& numbers) {
    const bool is_quantity = o.members().size() == 2 && o.find("value") && o.find("unit");
    for (const auto& [key, value] : o.members()) {
        const auto& v = value.storage();
        const bool numeric = std::holds_alternative<double>(v) || std::holds_alternative<std::int64_t>(v) ||
                             std::holds_alternative<std::uint64_t>(v) || std::holds_alternative<std::vector<double>>(v);
        if (numeric) {
            ++numbers;
            const auto* unit = is_quantity ? std::get_if<std::string>(&o.find("unit")->storage()) : nullptr;
            if (key != "value" || !unit || unit->empty()) bad.push_back(where + key);
        }
        if (const auto* p = std::get_if<std::shared_ptr<io::JsonObject>>(&v))
            collect_unitless(**p, where + key + ".", bad, numbers);
    }
}

/// A discharge of 12 particles of 1 g at t = 0.04, 0.09, ..., 0.59 s, τ = 0.5 s, measured over
/// (0, 0.6] s from a given start: windows of τ/8 (9 of them) have a standard deviation, τ has one
/// window (none), 2τ none at all; one batch of τ (no interval for the mean).
measure::FeedRateSummary short_series(double start, double end) {
    std::vector<double> t, m;
    for (int k = 1; k <= 12; ++k) {
        t.push_back(0.05 * k - 0.01);
        m.push_back(0.001);
    }
    measure::FeedRateOptions fo;
    fo.start_time = start;
    fo.end_time = end;
    fo.rotation_period = 0.5;
    return measure::summarize_feed_rate(t, m, fo);
}

sim::RunFacts some_run() {
    sim::RunFacts r;
    r.status = "finished";
    r.command_line = "screwdem run x.toml";
    r.start_date = sim::iso8601_utc_now();
    r.steps = 100;
    r.dt = 1e-5;
    r.walls.push_back({"screw", "rotate", {1, 2, 3}, {0.1, 0.2, 0.3}});
    r.box_walls = true;
    r.cg = true;
    r.cg_samples = 3;
    r.cg_seconds = 0.1;
    r.stages.pair_forces = 0.4;
    r.stages.walls = 0.3;
    r.stages.output = 0.1;
    r.loop_seconds = 1.0;
    r.particle_steps = 1e6;
    return r;
}

}  // namespace

TEST(RunSummary, QuantityIsValueAndUnitAndUndefinedIsNull) {
    const io::JsonObject q = sim::quantity(2.5, "kg/s");
    EXPECT_EQ(io::to_json(q, 0), "{\"value\":2.5,\"unit\":\"kg/s\"}\n");
    EXPECT_EQ(io::to_json(sim::quantity(std::nan(""), "1"), 0), "{\"value\":null,\"unit\":\"1\"}\n");
    EXPECT_EQ(io::to_json(sim::count(7), 0), "{\"value\":7,\"unit\":\"1\"}\n");
    // Written on one line inside an indented file.
    io::JsonObject o;
    o.set("dt", sim::quantity(1e-5, "s"));
    EXPECT_EQ(io::to_json(o), "{\n  \"dt\": {\"value\": 1.0000000000000001e-05, \"unit\": \"s\"}\n}\n");
}

TEST(RunSummary, ShortSeriesHasNullForEveryUndefinedStatistic) {
    const io::JsonObject f = sim::feed_rate_json(short_series(0.0, 0.6), 0.5);
    // Defined: the mean 12 g / 0.6 s, and the τ/8 windows (0.0625 s: 9 windows, each holding one
    // or two particles).
    EXPECT_NEAR(value_at(f, {"mean"}), 0.012 / 0.6, 1e-15);
    EXPECT_EQ(value_at(f, {"events"}), 12);
    EXPECT_EQ(value_at(f, {"windows", "0.125tau", "count"}), 9);
    EXPECT_GT(value_at(f, {"windows", "0.125tau", "std"}), 0.0);
    // One τ window: no standard deviation, no CV; no 2τ window at all: not even a mean.
    EXPECT_EQ(value_at(f, {"windows", "1tau", "count"}), 1);
    EXPECT_NEAR(value_at(f, {"windows", "1tau", "mean"}), 0.010 / 0.5, 1e-15);  // 10 removals in (0, 0.5]
    EXPECT_TRUE(std::isnan(value_at(f, {"windows", "1tau", "std"})));
    EXPECT_TRUE(std::isnan(value_at(f, {"windows", "1tau", "cv"})));
    EXPECT_EQ(value_at(f, {"windows", "2tau", "count"}), 0);
    EXPECT_TRUE(std::isnan(value_at(f, {"windows", "2tau", "mean"})));
    EXPECT_TRUE(std::isnan(value_at(f, {"windows", "2tau", "cv_low"})));
    // One batch of τ: the mean has no interval.
    EXPECT_EQ(value_at(f, {"mean_interval", "batches"}), 1);
    for (const char* k : {"low", "high", "half_width"}) EXPECT_TRUE(std::isnan(value_at(f, {"mean_interval", k}))) << k;
    std::vector<std::string> bad;
    int numbers = 0;
    collect_unitless(f, "", bad, numbers);
    EXPECT_TRUE(bad.empty()) << bad.front();
    EXPECT_GT(numbers, 30);
}

TEST(RunSummary, EmptyWindowHasNoMeanAndSaysWhy) {
    // end_time <= startup_time: no measurement interval.
    const io::JsonObject f = sim::feed_rate_json(short_series(1.0, 0.6), 0.5);
    EXPECT_TRUE(std::isnan(value_at(f, {"mean"})));
    EXPECT_EQ(value_at(f, {"events"}), 0);
    EXPECT_TRUE(std::isnan(value_at(f, {"bin_width"})));
    EXPECT_TRUE(std::isnan(value_at(f, {"mean_interval", "batch_length"})));
    for (const char* w : {"0.125tau", "1tau"}) {
        EXPECT_TRUE(std::isnan(value_at(f, {"windows", w, "mean"}))) << w;
        EXPECT_TRUE(std::isnan(value_at(f, {"windows", w, "cv_low"}))) << w;
    }
    EXPECT_NE(text_at(f, {"note"}).find("no measurement interval"), std::string::npos);
}

TEST(RunSummary, EveryNumberHasAUnitAndTheProgramIsNamed) {
    sim::FeedRateFacts ff;
    ff.outlets = true;
    ff.outlet = short_series(0.0, 0.6);
    ff.rotation_period = 0.5;
    ff.plane_positions = {0.01};
    ff.planes = {short_series(0.0, 0.6)};
    const io::JsonObject s = sim::run_summary_json(some_run(), ff);
    std::vector<std::string> bad;
    int numbers = 0;
    collect_unitless(s, "", bad, numbers);
    EXPECT_TRUE(bad.empty()) << "numbers without a unit, e.g. " << bad.front();
    EXPECT_GT(numbers, 100);
    for (const char* g : {"program", "case", "run", "particles", "feed_rate", "flow_planes", "walls", "cg", "timing"})
        EXPECT_NE(object_at(s, {g}), nullptr) << g;

    // The version is the CMake project's (read from CMakeLists.txt here).
    std::ifstream cm(std::string(SCREWDEM_SOURCE_DIR) + "/CMakeLists.txt");
    const std::string cmake((std::istreambuf_iterator<char>(cm)), std::istreambuf_iterator<char>());
    std::smatch m;
    ASSERT_TRUE(std::regex_search(cmake, m, std::regex(R"(project\(screwdem VERSION ([0-9.]+))")));
    EXPECT_EQ(text_at(s, {"program", "version"}), m[1].str());
    const std::string commit = text_at(s, {"program", "commit"});
    EXPECT_TRUE(commit == "unknown" || std::regex_match(commit, std::regex("[0-9a-f]{40}"))) << commit;
    EXPECT_EQ(text_at(s, {"program", "command_line"}), "screwdem run x.toml");
    // ISO 8601 UTC, and now (within a minute of this test's clock).
    const std::string date = text_at(s, {"program", "date"});
    ASSERT_TRUE(std::regex_match(date, std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)"))) << date;
    std::tm tm{};
    ASSERT_NE(strptime(date.c_str(), "%Y-%m-%dT%H:%M:%SZ", &tm), nullptr);
    EXPECT_LT(std::fabs(std::difftime(timegm(&tm), std::time(nullptr))), 60.0) << date;

    // Timing: each stage's fraction of the loop; "other" is the rest, so the fractions sum to 1.
    EXPECT_NEAR(value_at(s, {"timing", "stages", "pair_forces", "fraction"}), 0.4, 1e-15);
    EXPECT_NEAR(value_at(s, {"timing", "stages", "other", "time"}), 1.0 - 0.4 - 0.3 - 0.1, 1e-15);
    double sum = 0.0;
    for (const auto& [k, v] : object_at(s, {"timing", "stages"})->members())
        sum += value_at(s, {"timing", "stages", k, "fraction"});
    EXPECT_NEAR(sum, 1.0, 1e-14);
    EXPECT_NEAR(value_at(s, {"timing", "particle_steps_per_second"}), 1e6, 1e-6);
}

TEST(RunSummary, CheckAndRunWarnWhenTheFeedRateWindowIsEmpty) {
    const std::string text = test_scenes::feed_and_drain(0.01);
    const auto empty = scene::load_case_from_string(text, "drain.toml", {"output.startup_time=0.05"});
    const auto fine = scene::load_case_from_string(text, "drain.toml", {"output.startup_time=0.005"});
    const auto detect = scene::load_case_from_string(text, "drain.toml");
    EXPECT_EQ(sim::feed_rate_window_warnings(empty, 150).size(), 1u);
    EXPECT_TRUE(sim::feed_rate_window_warnings(fine, 150).empty());
    EXPECT_TRUE(sim::feed_rate_window_warnings(detect, 150).empty());
    {
        std::ostringstream out;
        sim::check_case(empty, out);
        EXPECT_NE(out.str().find("warning: the feed-rate statistics window is empty: time.end_time = 0.01 s is not after "
                                 "output.startup_time = 0.05 s"),
                  std::string::npos)
            << out.str();
        std::ostringstream quiet;
        sim::check_case(fine, quiet);
        EXPECT_EQ(quiet.str().find("warning: the feed-rate"), std::string::npos) << quiet.str();
    }
    // Nothing to discharge: outlets, but no particles and no rate insertion.
    scene::Scene nothing = detect;
    nothing.insertions.clear();
    const auto w = sim::feed_rate_window_warnings(nothing, 0);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("no discharge expected"), std::string::npos) << w[0];

    // The run says it at its start and again at its end (nothing was measured), and the summary
    // has a null mean.
    // A folder of this process's own: test suites of several checkouts may run at once.
    const auto dir = std::filesystem::temp_directory_path() /
                     ("screwdem_summary_empty_window." + std::to_string(getpid()));
    std::filesystem::remove_all(dir);
    sim::RunOptions opt;
    opt.out_dir = dir.string();
    opt.threads = 1;
    opt.quiet = true;
    std::ostringstream out, err;
    ASSERT_EQ(sim::run_case(empty, opt, out, err), 0) << err.str();
    EXPECT_NE(err.str().find("warning: the feed-rate statistics window is empty"), std::string::npos) << err.str();
    EXPECT_NE(err.str().find("holds no discharge"), std::string::npos) << err.str();
    EXPECT_EQ(out.str().find("KinEng"), std::string::npos) << "--quiet printed thermo lines:\n" << out.str();
    std::ifstream in(dir / "summary.json");
    const std::string js((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto fr = js.find("\"feed_rate\": {");
    ASSERT_NE(fr, std::string::npos) << js;
    EXPECT_NE(js.find("\"mean\": {\"value\": null, \"unit\": \"kg/s\"}", fr), std::string::npos) << js;
    std::filesystem::remove_all(dir);
}

TEST(Thermo, LineHoldsTheKineticEnergyContactsAndOverlapOfTheState) {
    const std::string text = R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.05, 0.05, 0.05]
boundary = "periodic"
gravity = [0.0, 0.0, 0.0]
)" + test_scenes::soft_glass +
                             R"([[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.5
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "uniform", min_radius = 0.002, max_radius = 0.003 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.05, 0.05, 0.05] }
count = 2
seed = 1
[time]
rayleigh_fraction = 0.2
end_time = 0.01
)";
    const auto sc = scene::load_case_from_string(text, "pair.toml");
    sim::Simulation sim(sc, 1);
    auto& p = sim.mutable_particles();
    ASSERT_EQ(p.size(), 2u);
    const double rmin = std::min(p.radius[0], p.radius[1]);
    // Two spheres overlapping by 2 % of the smaller radius, moving and spinning.
    p.position[0] = {0.02, 0.025, 0.025};
    p.position[1] = {0.02 + p.radius[0] + p.radius[1] - 0.02 * rmin, 0.025, 0.025};
    p.velocity[0] = {0.1, -0.05, 0.02};
    p.velocity[1] = {-0.03, 0.04, 0.0};
    p.angular_velocity[0] = {1.0, 2.0, -3.0};
    p.angular_velocity[1] = {0.0, -5.0, 1.5};
    sim.invalidate_neighbours();
    sim.step();
    const sim::ThermoRow row = sim::thermo_row(sim, 1234.5, 0.25, 7.0);

    // Σ ½ m v² + ½ I ω² with m = 4/3 π R³ ρ and I = 2/5 m R² of a solid sphere, ρ = 2500 kg/m³.
    const auto& q = sim.particles();
    double ke = 0.0;
    for (std::size_t i = 0; i < 2; ++i) {
        const double R = q.radius[i], m = 4.0 / 3.0 * pi * R * R * R * 2500.0, I = 0.4 * m * R * R;
        ke += 0.5 * m * norm2(q.velocity[i]) + 0.5 * I * norm2(q.angular_velocity[i]);
    }
    EXPECT_NEAR(row.kinetic_energy, ke, 1e-12 * ke);
    EXPECT_EQ(row.contacts, 1u);
    const double d = std::sqrt(norm2(q.position[1] - q.position[0]));
    EXPECT_NEAR(row.max_overlap_ratio, (q.radius[0] + q.radius[1] - d) / rmin, 1e-9);
    EXPECT_NEAR(row.max_overlap_ratio, 0.02, 0.005);  // set to 2 %, then one step of approach
    EXPECT_EQ(row.step, 1u);
    EXPECT_EQ(row.particles, 2u);
    EXPECT_DOUBLE_EQ(row.time, sim.dt());

    // The printed line carries these values under the header's columns.
    std::istringstream h(sim::thermo_header()), l(sim::thermo_line(row));
    std::vector<std::string> title, cell;
    for (std::string w; h >> w;) title.push_back(w);
    for (std::string w; l >> w;) cell.push_back(w);
    ASSERT_EQ(title.size(), cell.size()) << sim::thermo_header() << "\n" << sim::thermo_line(row);
    std::map<std::string, std::string> col;
    for (std::size_t k = 0; k < title.size(); ++k) col[title[k]] = cell[k];
    EXPECT_EQ(col["Step"], "1");
    EXPECT_EQ(col["Particles"], "2");
    EXPECT_EQ(col["Contacts"], "1");
    EXPECT_NEAR(std::stod(col["KinEng[J]"]), ke, 1e-5 * ke);
    EXPECT_NEAR(std::stod(col["MaxOvl/R[-]"]), row.max_overlap_ratio, 1e-4 * row.max_overlap_ratio);
    EXPECT_NEAR(std::stod(col["Time[s]"]), sim.dt(), 1e-5 * sim.dt());
    EXPECT_NEAR(std::stod(col["psps[1/s]"]), 1234.5, 1.0);
    EXPECT_EQ(col["Done%"], "25.0");
    EXPECT_EQ(col["ETA"], "7s");
}

TEST(Eta, ConstantCountIsCostTimesRemainingParticleSteps) {
    sim::ParticleCountModel model;
    model.initial = 100;
    sim::EtaEstimate eta(model, 1e-3, 1.0);
    EXPECT_TRUE(std::isnan(eta.remaining()));
    eta.record(
        {.wall = 0.0, .cpu = 0, .t = 0.0, .particles = 100, .inserted = 0, .removed = 0, .particle_steps = 0, .steps = 0});
    // 500 steps of 100 particles in 2 s: 4e-5 s per particle-step; 500 steps of 100 remain.
    eta.record({.wall = 2.0,
                .cpu = 0,
                .t = 0.5,
                .particles = 100,
                .inserted = 0,
                .removed = 0,
                .particle_steps = 100.0 * 500,
                .steps = 500});
    EXPECT_NEAR(eta.remaining(), 2.0, 1e-9);
}

TEST(Eta, RemovalAndInsertionShapeTheParticlesAhead) {
    // 100 particles at t = 0 draining at 100 per s (seen over the run so far), none inserted:
    // N(t) = 50 − 100 (t − 0.5) after t = 0.5 s, empty at t = 1 s: ∫ = 12.5 particle-seconds.
    sim::ParticleCountModel model;
    model.initial = 100;
    const double dt = 1e-3;
    sim::EtaEstimate eta(model, dt, 1.0);
    double done = 0.0;
    for (int k = 1; k <= 500; ++k) done += 100.0 - 100.0 * k * dt;
    eta.record(
        {.wall = 0.0, .cpu = 0, .t = 0.0, .particles = 100, .inserted = 0, .removed = 0, .particle_steps = 0, .steps = 0});
    eta.record(
        {.wall = 1.0, .cpu = 0, .t = 0.5, .particles = 50, .inserted = 0, .removed = 50, .particle_steps = done, .steps = 500});
    EXPECT_NEAR(eta.remaining(), 1.0 / done * 12.5 / dt, 1e-6);

    // A rate insertion of 200 particles per s from t = 0.25 s of which half got in (a full hopper:
    // 25 of the 50 due by t = 0.5 s), nothing removed: N = 100 + 100 (t − 0.5) ahead, mean 125.
    sim::ParticleCountModel feed;
    feed.initial = 75;
    feed.ramps.push_back({0.25, 1.0, 200.0});
    sim::EtaEstimate grow(feed, dt, 1.0);
    grow.record(
        {.wall = 0.0, .cpu = 0, .t = 0.0, .particles = 75, .inserted = 0, .removed = 0, .particle_steps = 0, .steps = 0});
    grow.record({.wall = 1.0,
                 .cpu = 0,
                 .t = 0.5,
                 .particles = 100,
                 .inserted = 25,
                 .removed = 0,
                 .particle_steps = 100.0 * 500,
                 .steps = 500});
    EXPECT_NEAR(grow.remaining(), 1.0 / (100.0 * 500) * 125.0 * 500, 1e-6);
}

TEST(Eta, FollowsTheRecentSpeedNotTheAverage) {
    // 10 s of wall time at 1000 particle-steps/s, then 10 s at 4000: the remaining 1e5
    // particle-steps take 25 s at the recent speed (the average speed would say 40 s).
    // One particle, dt = 1 s: particle-steps = steps = simulated seconds.
    sim::ParticleCountModel model;
    model.initial = 1;
    sim::EtaEstimate last(model, 1.0, 50000.0 + 1e5);
    double u = 0.0;
    for (int s = 0; s <= 20; ++s) {
        last.record({.wall = static_cast<double>(s),
                     .cpu = 0,
                     .t = u,
                     .particles = 1,
                     .inserted = 0,
                     .removed = 0,
                     .particle_steps = u,
                     .steps = u});
        if (s < 20) u += s < 10 ? 1000.0 : 4000.0;
    }
    EXPECT_NEAR(last.remaining(), 1e5 / 4000.0, 1e-6);
}

TEST(Eta, CostInCpuTimeWallPerCpuOfTheWholeLoop) {
    // 1 CPU second per 1000 particle-steps throughout; the machine was idle for the first 10 s of
    // wall time (wall = CPU), then shared (15 s of wall for 5 CPU s). Recent cost: 1e-3 CPU s per
    // particle-step; wall/CPU over the loop: 25/15. The remaining 5000 particle-steps: 8.3 s of
    // wall (the wall-time cost of the recent window alone would say 15 s).
    sim::ParticleCountModel model;
    model.initial = 1;
    sim::EtaEstimate eta(model, 1.0, 2e4);
    eta.record({.wall = 0, .cpu = 0, .t = 0, .particles = 1, .particle_steps = 0, .steps = 0});
    eta.record({.wall = 5, .cpu = 5, .t = 5000, .particles = 1, .particle_steps = 5000, .steps = 5000});
    eta.record({.wall = 10, .cpu = 10, .t = 10000, .particles = 1, .particle_steps = 10000, .steps = 10000});
    eta.record({.wall = 25, .cpu = 15, .t = 15000, .particles = 1, .particle_steps = 15000, .steps = 15000});
    // At wall 25 the window starts at the last record at or before 12.5 s: wall 10, CPU 10.
    EXPECT_NEAR(eta.remaining(), 5000 * 1e-3 * 25.0 / 15.0, 1e-9);
}
