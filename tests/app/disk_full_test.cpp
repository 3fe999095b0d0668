// Disk full during a run, on a real full file system: a 1 MiB tmpfs mounted in a private mount
// namespace of a child process (needs root or unprivileged user namespaces; skipped otherwise).
// The run must end with exit code 1 and one error line naming the file and "no space left on
// device" (no HDF5 error stack, no signal at exit), summary.json must say "failed", run.h5 must
// stay readable, and once the file system is enlarged --restart must finish the run.
#include <gtest/gtest.h>

#include <sched.h>
#include <sys/mount.h>

#include <filesystem>
#include <fstream>

#include "../io/h5_read.hpp"
#include "cli_support.hpp"

namespace fs = std::filesystem;
using cli_test::Result;

namespace {

/// 800 beads with frequent snapshots and checkpoints, so 1 MiB fills within a few hundred steps.
std::string filling_case() {
    std::string c = cli_test::small_case(800,
                                         "timeseries_interval = 0.001\nsnapshot_interval = 0.002\n"
                                         "checkpoint_interval = 0.004\n");
    for (const char* from : {"hi = [0.03, 0.03, 0.04]"}) {
        for (std::size_t at; (at = c.find(from)) != std::string::npos;)
            c.replace(at, std::string(from).size(), "hi = [0.06, 0.06, 0.04]");
    }
    return c;
}

void save(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

/// What a readable run.h5 holds: committed time-series rows and snapshots (-1: unreadable).
struct H5Content {
    double rows = -1, snapshots = -1, last_time = -1;
};

H5Content inspect(const fs::path& h5) {
    H5Content c;
    const hid_t f = h5read::open(h5.string());
    if (f < 0) return c;
    const double rows = h5read::attr_double(f, "/timeseries", "rows");
    const auto t = h5read::dataset_rows(f, "/timeseries/time", static_cast<hsize_t>(std::max(0.0, rows)));
    if (t.ok && rows >= 0 && t.values.size() == static_cast<std::size_t>(rows)) {
        c.rows = rows;
        c.last_time = t.values.empty() ? 0.0 : t.values.back();
    }
    c.snapshots = h5read::attr_double(f, "/snapshots", "count");
    if (c.snapshots > 0) {
        char g[48];
        std::snprintf(g, sizeof g, "/snapshots/%06llu/position", static_cast<unsigned long long>(c.snapshots - 1));
        if (!h5read::dataset(f, g).ok) c.snapshots = -1;
    }
    H5Fclose(f);
    return c;
}

}  // namespace

TEST(DiskFull, OneLineErrorReadableRunFileAndRestartOnceSpaceIsFree) {
    const auto dir = cli_test::scratch("diskfull");
    const fs::path disk = dir / "disk", first = dir / "first", second = dir / "second";
    fs::create_directories(disk);
    fs::create_directories(first);
    fs::create_directories(second);
    save(dir / "bed.toml", filling_case());

    // The child owns the mount (private namespace: it disappears with the child); it copies what
    // the runs left on the small file system out to `dir` for the checks below.
    const pid_t pid = ::fork();
    if (pid == 0) {
        if (::unshare(CLONE_NEWNS) != 0 || ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
            ::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=1m") != 0)
            _exit(77);
        const std::string out = (disk / "out").string(), bed = (dir / "bed.toml").string();
        const Result a = cli_test::run({"screwdem", "run", bed, "--out", out, "--quiet"}, first, 300);
        save(first / "code.txt", std::to_string(a.timed_out ? -2 : a.exit_code) + " " + std::to_string(a.signal));
        fs::copy(disk / "out", first / "out", fs::copy_options::recursive);
        if (::mount(nullptr, disk.c_str(), nullptr, MS_REMOUNT, "size=256m") != 0) _exit(78);
        const Result b = cli_test::run({"screwdem", "run", bed, "--restart", out, "--quiet", "--set", "time.end_time=0.1"},
                                       second, 300);
        save(second / "code.txt", std::to_string(b.timed_out ? -2 : b.exit_code) + " " + std::to_string(b.signal));
        fs::copy(disk / "out", second / "out", fs::copy_options::recursive);
        _exit(0);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "cannot mount a tmpfs here (needs root or user namespaces)";
    ASSERT_EQ(WEXITSTATUS(status), 0);

    // The failed run: exit code 1, no signal, one line naming run.h5 (or the checkpoint or run.xmf
    // that hit the limit first) and the system error, no HDF5 error stack.
    EXPECT_EQ(cli_test::slurp(first / "code.txt"), "1 0");
    const std::string err = cli_test::slurp(first / "stderr.txt");
    EXPECT_EQ(cli_test::count_lines_with(err, "no space left on device"), 1) << err;
    EXPECT_NE(err.find("cannot write '" + (disk / "out").string()), std::string::npos) << err;
    EXPECT_EQ(err.find("HDF5-DIAG"), std::string::npos) << err.substr(0, 2000);
    const std::string summary = cli_test::slurp(first / "out" / "summary.json");
    EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
    EXPECT_NE(summary.find("no space left on device"), std::string::npos) << summary;
    const H5Content failed = inspect(first / "out" / "run.h5");
    EXPECT_GT(failed.rows, 0) << "run.h5 unreadable after the disk filled up";
    EXPECT_GT(failed.snapshots, 0);

    // The restart with space: finishes, and run.h5 holds the series up to the new end time.
    EXPECT_EQ(cli_test::slurp(second / "code.txt"), "0 0") << cli_test::slurp(second / "stderr.txt");
    const std::string summary2 = cli_test::slurp(second / "out" / "summary.json");
    EXPECT_NE(summary2.find("\"status\": \"finished\""), std::string::npos) << summary2;
    const H5Content done = inspect(second / "out" / "run.h5");
    EXPECT_GT(done.rows, failed.rows);
    EXPECT_NEAR(done.last_time, 0.1, 1e-3);
    fs::remove_all(dir);
}
