// Stops on request: SIGINT, SIGTERM and --max-wall-seconds end a run with their documented exit
// codes (130, 143, 75) after writing a checkpoint from which --restart continues; the same
// signals end set-up and `check` at once. An output interval below dt is refused at load instead
// of hanging the run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli_support.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/run.hpp"

namespace fs = std::filesystem;
using cli_test::Result;

namespace {

/// Sends `sig` to the child once it is stepping (its first log line names the effects).
auto signal_when_stepping(int sig) {
    return [sig](pid_t pid, const fs::path& out, const fs::path&) {
        if (cli_test::wait_for_text(pid, out, "effects:", 60)) ::kill(pid, sig);
    };
}

bool has_checkpoint(const fs::path& run_dir) {
    if (!fs::is_directory(run_dir / "checkpoints")) return false;
    for (const auto& e : fs::directory_iterator(run_dir / "checkpoints"))
        if (e.path().extension() == ".ckpt") return true;
    return false;
}

void stop_and_restart(int sig, int expected_code, const std::string& name) {
    const auto dir = cli_test::scratch(name);
    std::ofstream(dir / "bed.toml") << cli_test::small_case();
    const Result r = cli_test::run({"screwdem", "run", "bed.toml", "--out", "out", "--quiet"}, dir, 60,
                                   signal_when_stepping(sig));
    ASSERT_FALSE(r.timed_out) << "the run did not stop on signal " << sig << "\n" << r.err;
    EXPECT_EQ(r.signal, 0);
    EXPECT_EQ(r.exit_code, expected_code) << r.err;
    EXPECT_TRUE(has_checkpoint(dir / "out")) << "no checkpoint written on the stop";
    const std::string summary = cli_test::slurp(dir / "out" / "summary.json");
    EXPECT_NE(summary.find(sig == SIGINT ? "interrupted (SIGINT)" : "terminated (SIGTERM)"), std::string::npos)
        << summary;
    EXPECT_NE(r.err.find("--restart"), std::string::npos) << r.err;
    // The checkpoint continues: a restart to a slightly later time finishes normally.
    const Result c = cli_test::run({"screwdem", "run", "bed.toml", "--restart", "out", "--quiet", "--set",
                                    "time.end_time=0.02"},
                                   dir, 120);
    EXPECT_FALSE(c.timed_out);
    // The stop may come after t = 0.02 s on a fast machine: then there is nothing left to run (2).
    EXPECT_TRUE(c.exit_code == 0 || (c.exit_code == 2 && c.err.find("nothing left to run") != std::string::npos))
        << c.exit_code << "\n"
        << c.err;
    fs::remove_all(dir);
}

}  // namespace

TEST(Stop, SigintStopsTheRunWithCode130AndACheckpoint) { stop_and_restart(SIGINT, 130, "sigint"); }

TEST(Stop, SigtermStopsTheRunWithCode143AndACheckpoint) { stop_and_restart(SIGTERM, 143, "sigterm"); }

TEST(Stop, MaxWallSecondsStopsWithCode75AndACheckpoint) {
    const auto dir = cli_test::scratch("wall");
    std::ofstream(dir / "bed.toml") << cli_test::small_case();
    const Result r = cli_test::run({"screwdem", "run", "bed.toml", "--out", "out", "--quiet", "--max-wall-seconds", "1.5"},
                                   dir, 60);
    ASSERT_FALSE(r.timed_out) << r.err;
    EXPECT_EQ(r.exit_code, 75) << r.err;
    EXPECT_TRUE(has_checkpoint(dir / "out"));
    const std::string summary = cli_test::slurp(dir / "out" / "summary.json");
    EXPECT_NE(summary.find("stopped (max wall time)"), std::string::npos) << summary;
    fs::remove_all(dir);
}

TEST(Stop, SigintEndsTheWallTimeEstimateOfCheck) {
    // `check` runs a trial of up to 60 s CPU for its estimate; Ctrl-C must end it at once.
    const auto dir = cli_test::scratch("check");
    std::ofstream(dir / "bed.toml") << cli_test::small_case(200);
    const Result r = cli_test::run({"screwdem", "check", "bed.toml"}, dir, 40,
                                   [](pid_t pid, const fs::path& out, const fs::path&) {
                                       if (cli_test::wait_for_text(pid, out, "check: OK", 40)) ::kill(pid, SIGINT);
                                   });
    ASSERT_FALSE(r.timed_out);
    EXPECT_EQ(r.exit_code, 130) << r.out << r.err;
    EXPECT_EQ(r.out.find("estimated"), std::string::npos) << "the estimate ran to its end:\n" << r.out;
    fs::remove_all(dir);
}

TEST(Stop, OutputIntervalBelowDtIsRefusedAtLoadNamingTheKeyAndLine) {
    const auto dir = cli_test::scratch("interval");
    // dt from rayleigh_fraction: known only once the particles are set up.
    std::ofstream(dir / "bed.toml") << cli_test::small_case(50, "snapshot_interval = 1e-20\n");
    Result r = cli_test::run({"screwdem", "run", "bed.toml", "--out", "out", "--quiet"}, dir, 60);
    ASSERT_FALSE(r.timed_out) << "run hangs on an interval below dt";
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("output.snapshot_interval"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("bed.toml:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("below the time step"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("fix:"), std::string::npos) << r.err;
    // Explicit dt: refused by the loader itself, before any set-up (check --no-estimate).
    std::string text = cli_test::small_case(50, "timeseries_interval = 1e-20\n");
    text.replace(text.find("rayleigh_fraction = 0.15"), 24, "dt = 1e-5");
    std::ofstream(dir / "dt.toml") << text;
    r = cli_test::run({"screwdem", "check", "dt.toml", "--no-estimate"}, dir, 60);
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("output.timeseries_interval"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("dt.toml:"), std::string::npos) << r.err;
    fs::remove_all(dir);
}

TEST(Stop, ScheduleCannotHangOnAnIntervalThatSlippedPastTheLoader) {
    // A Scene changed after loading (as a library user may) with an interval far below dt: the
    // output schedule must still advance in bounded time (it fires every step instead).
    const auto dir = cli_test::scratch("guard");
    std::string text = cli_test::small_case(50);
    text.replace(text.find("rayleigh_fraction = 0.15"), 24, "dt = 1e-5");
    text.replace(text.find("end_time = 1000.0"), 17, "end_time = 2e-4");
    const pid_t pid = ::fork();
    if (pid == 0) {
        try {
            screwdem::scene::Scene sc = screwdem::scene::load_case_from_string(text, (dir / "g.toml").string());
            sc.output.snapshot_interval = 1e-20;
            sc.output.timeseries_interval = 1e-300;
            screwdem::sim::RunOptions opt;
            opt.out_dir = (dir / "out").string();
            std::ostringstream out, err;
            _exit(screwdem::sim::run_case(sc, opt, out, err));
        } catch (...) {
            _exit(99);
        }
    }
    int status = 0;
    const auto t0 = std::chrono::steady_clock::now();
    while (::waitpid(pid, &status, WNOHANG) != pid) {
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > 60) {
            ::kill(pid, SIGKILL);
            ::waitpid(pid, &status, 0);
            FAIL() << "run_case hangs in the output schedule";
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    fs::remove_all(dir);
}
