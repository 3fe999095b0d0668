// `screwdem run` killed with SIGKILL at 20 random moments and restarted each time from its newest
// checkpoint ends in the state of an uninterrupted run that wrote no checkpoint, snapshot or field,
// bit for bit; its run.h5 has every time-series row once, on the absolute output grid, and the
// coarse-grained fields of a window spanning the restarts equal those of an uninterrupted run.
// Case: test_scenes::feed_and_drain (insertions and removals change the slots), one thread.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "../io/h5_read.hpp"
#include "test_scenes.hpp"

namespace fs = std::filesystem;

namespace {

/// The drain scene with a coarse-graining window over the whole run and every output on.
std::string case_text() {
    return screwdem::test_scenes::feed_and_drain(0.2) + R"([[cg]]
name = "box"
grid = "cartesian"
width = 0.003
x = [0.0, 0.03, 3]
y = [0.0, 0.03, 0]
z = [0.0, 0.05, 5]
start = 0.0
every = 7
[output]
timeseries_interval = 0.002
snapshot_interval = 0.01
snapshot_times = [0.0153]
snapshot_fields = ["force", "torque"]
snapshot_contacts = true
checkpoint_interval = 0.0005
)";
}

/// The program under test: this build's, or SCREWDEM_TEST_BINARY (e.g. an older build, to see the
/// test fail on it).
std::string binary() {
    const char* other = std::getenv("SCREWDEM_TEST_BINARY");
    return other && *other ? std::string(other) : std::string(SCREWDEM_BINARY_DIR) + "/screwdem";
}

/// Starts `screwdem args...` with output to `log`; returns its pid.
pid_t start(const std::vector<std::string>& args, const fs::path& log) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
        if (fd >= 0) {
            ::dup2(fd, 1);
            ::dup2(fd, 2);
        }
        std::vector<char*> argv;
        std::string exe = binary();
        argv.push_back(exe.data());
        std::vector<std::string> copy = args;
        for (auto& a : copy) argv.push_back(a.data());
        argv.push_back(nullptr);
        ::execv(exe.c_str(), argv.data());
        ::_exit(127);
    }
    return pid;
}

int wait_for(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return status;
}

int run(const std::vector<std::string>& args, const fs::path& log) {
    const int status = wait_for(start(args, log));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

/// Newest checkpoint step in dir/checkpoints (0 when there is none).
std::uint64_t newest_checkpoint_step(const fs::path& dir) {
    std::uint64_t best = 0;
    if (!fs::exists(dir / "checkpoints")) return 0;
    for (const auto& e : fs::directory_iterator(dir / "checkpoints")) {
        const std::string n = e.path().filename().string();
        if (n.rfind("step", 0) == 0 && e.path().extension() == ".ckpt")
            best = std::max<std::uint64_t>(best, std::stoull(n.substr(4)));
    }
    return best;
}

/// Position and velocity by id of the last snapshot in run.h5 (/snapshots/<last>/...).
std::map<std::uint64_t, std::array<double, 6>> last_snapshot(const fs::path& h5) {
    std::map<std::uint64_t, std::array<double, 6>> m;
    const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) return m;
    std::int64_t count = 0;
    const hid_t snaps = H5Gopen2(f, "/snapshots", H5P_DEFAULT);
    const hid_t attr = H5Aopen(snaps, "count", H5P_DEFAULT);
    H5Aread(attr, H5T_NATIVE_INT64, &count);
    H5Aclose(attr);
    H5Gclose(snaps);
    if (count < 1) {
        H5Fclose(f);
        return m;
    }
    const std::size_t last = static_cast<std::size_t>(count) - 1;
    char g[64];
    std::snprintf(g, sizeof g, "/snapshots/%06zu/", last);
    const auto id = h5read::dataset(f, std::string(g) + "id").values;
    const auto x = h5read::dataset(f, std::string(g) + "position").values;
    const auto v = h5read::dataset(f, std::string(g) + "velocity").values;
    for (std::size_t i = 0; i < id.size(); ++i)
        m[static_cast<std::uint64_t>(id[i])] = {x[3 * i], x[3 * i + 1], x[3 * i + 2],
                                                v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    H5Fclose(f);
    return m;
}

/// Step numbers of the committed snapshots of an open run.h5.
std::vector<std::uint64_t> snapshot_steps(hid_t f) {
    std::vector<std::uint64_t> steps;
    const auto count = static_cast<std::size_t>(h5read::attr_double(f, "/snapshots", "count"));
    for (std::size_t k = 0; k < count; ++k) {
        char g[32];
        std::snprintf(g, sizeof g, "/snapshots/%06zu", k);
        steps.push_back(static_cast<std::uint64_t>(h5read::attr_double(f, g, "step")));
    }
    return steps;
}

}  // namespace

TEST(KillRestart, TwentySigkillsAndRestartsEndInTheUninterruptedState) {
    ASSERT_TRUE(fs::exists(binary())) << binary();
    const fs::path dir = fs::temp_directory_path() / ("screwdem_kill_restart_test_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path case_file = dir / "drain.toml";
    std::ofstream(case_file) << case_text();
    const std::string c = case_file.string();

    // Reference: no checkpoints, no snapshots, no fields, no forces or contacts (the final state
    // is still written).
    const fs::path ref = dir / "reference";
    ASSERT_EQ(run({"run", c, "--out", ref.string(), "--threads", "1", "--set", "output.checkpoint_interval=0", "--set",
                   "output.snapshot_interval=0", "--set", "output.snapshot_times=[]", "--set",
                   "output.snapshot_fields=[]", "--set", "output.snapshot_contacts=false", "--set", "cg.0.start=1.0"},
                  dir / "reference.log"),
              0)
        << slurp(dir / "reference.log");
    // With every output, uninterrupted: the fields to compare with.
    const fs::path full = dir / "full";
    ASSERT_EQ(run({"run", c, "--out", full.string(), "--threads", "1"}, dir / "full.log"), 0) << slurp(dir / "full.log");

    // Killed 20 times at random moments, restarted from the newest checkpoint each time.
    // A kill in the middle of an HDF5 write can leave run.h5 with an object that can be neither
    // opened nor removed; the restart then refuses to continue that file (exit 2) and names the way
    // out, a restart into a new folder (docs/output.md, "Faults and exit codes"), which is taken here.
    fs::path killed = dir / "killed";
    int folders = 1;
    auto restart_args = [&](const fs::path& from_dir, const fs::path& out) {
        return std::vector<std::string>{"run",       c,   "--out",     out.string(),
                                        "--threads", "1", "--restart", from_dir.string()};
    };
    auto refused_in_place = [&](int status) {
        return WIFEXITED(status) && WEXITSTATUS(status) == 2 &&
               slurp(dir / "killed.log").find("run.h5 cannot be continued") != std::string::npos;
    };
    std::mt19937 rng(2024);
    std::uniform_int_distribution<int> delay_ms(0, 40);
    std::vector<std::uint64_t> restart_steps;
    int kills = 0;
    bool finished = false;
    fs::path source = killed;  // folder of the newest checkpoint
    for (int attempt = 0; attempt < 80 && kills < 20 && !finished; ++attempt) {
        if (newest_checkpoint_step(killed) > 0) source = killed;
        const std::uint64_t from = newest_checkpoint_step(source);
        const fs::path out = killed;
        std::vector<std::string> args = {"run", c, "--out", killed.string(), "--threads", "1"};
        if (from > 0) {
            args = restart_args(source, killed);
            restart_steps.push_back(from);
        } else {
            fs::remove_all(killed);  // killed before its first checkpoint: start afresh
        }
        fs::remove(dir / "killed.log");
        pid_t pid = start(args, dir / "killed.log");
        // Kill at a random moment after the run has made progress (a newer checkpoint), so every
        // restart continues from another step, however loaded the machine is.
        int status = 0;
        const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
        bool exited = false;
        while (newest_checkpoint_step(out) <= from && std::chrono::steady_clock::now() < give_up)
            if (::waitpid(pid, &status, WNOHANG) == pid) {
                exited = true;
                break;
            } else std::this_thread::sleep_for(std::chrono::milliseconds(2));
        if (exited && refused_in_place(status)) {
            killed = dir / ("killed" + std::to_string(++folders));
            continue;  // the next attempt restarts from the old folder's checkpoint into the new one
        }
        if (!exited) {
            std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
            ::kill(pid, SIGKILL);
            status = wait_for(pid);
        }
        if (WIFSIGNALED(status)) ++kills;
        else if (WIFEXITED(status) && WEXITSTATUS(status) == 0) finished = true;  // it finished first
        else FAIL() << "run exited with status " << status << ":\n" << slurp(dir / "killed.log");
    }
    EXPECT_GE(kills, 20);
    // To the end from the newest checkpoint (unless the last attempt finished by itself).
    if (!finished) {
        if (newest_checkpoint_step(killed) > 0) source = killed;
        fs::remove(dir / "killed.log");
        const int code = run(restart_args(source, killed), dir / "killed.log");
        if (code == 2 && slurp(dir / "killed.log").find("run.h5 cannot be continued") != std::string::npos) {
            const fs::path next = dir / ("killed" + std::to_string(++folders));
            ASSERT_EQ(run(restart_args(killed, next), dir / "killed.log"), 0) << slurp(dir / "killed.log");
            killed = next;
        } else {
            ASSERT_EQ(code, 0) << slurp(dir / "killed.log");
        }
    }
    std::sort(restart_steps.begin(), restart_steps.end());
    restart_steps.erase(std::unique(restart_steps.begin(), restart_steps.end()), restart_steps.end());
    EXPECT_GE(restart_steps.size(), 10u) << "too few distinct restart steps: the kills did not spread";

    const auto a = last_snapshot(ref / "run.h5"), b = last_snapshot(killed / "run.h5");
    ASSERT_GT(a.size(), 100u);
    ASSERT_EQ(a.size(), b.size());
    std::size_t differing = 0;
    for (const auto& [id, s] : a) {
        auto it = b.find(id);
        if (it == b.end() || std::memcmp(s.data(), it->second.data(), sizeof s) != 0) ++differing;
    }
    EXPECT_EQ(differing, 0u) << "of " << a.size() << " particles";

    // run.h5 of the killed run: every time-series row once, at k × 0.002 s (plus the final time).
    const hid_t f = H5Fopen((killed / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t g = H5Fopen((full / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(g, 0);
    const auto t_killed = h5read::dataset(f, "/timeseries/time").values;
    const auto t_full = h5read::dataset(g, "/timeseries/time").values;
    // After a switch to a new folder its run.h5 starts at that restart: compare the rows it has.
    ASSERT_LE(t_killed.size(), t_full.size());
    if (folders == 1) {
        EXPECT_EQ(t_killed.size(), t_full.size());
    }
    const std::size_t skip = t_full.size() - t_killed.size();
    auto tail = [skip](std::vector<double> v) {
        return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(skip), v.end());
    };
    EXPECT_EQ(t_killed, tail(t_full));
    for (std::size_t k = 1; k < t_killed.size(); ++k) EXPECT_GT(t_killed[k], t_killed[k - 1]) << "row " << k;
    for (const char* q : {"/timeseries/kinetic_energy", "/timeseries/neighbour_rebuilds", "/timeseries/removed_count"})
        EXPECT_EQ(h5read::dataset(f, q).values, tail(h5read::dataset(g, q).values)) << q;
    RecordProperty("run_h5_folders", folders);
    // The window spans every restart: same samples, same fields.
    for (const char* q : {"/fields/box/volume_fraction", "/fields/box/velocity", "/fields/box/stress"}) {
        const auto u = h5read::dataset(f, q).values, w = h5read::dataset(g, q).values;
        ASSERT_EQ(u.size(), w.size()) << q;
        ASSERT_FALSE(u.empty()) << q;
        EXPECT_EQ(u, w) << q;
    }
    // Snapshots: each scheduled step once (a new folder starts at its restart step), and the
    // forces and contact list of every one equal to the uninterrupted run's.
    const auto steps_killed = snapshot_steps(f), steps_full = snapshot_steps(g);
    ASSERT_LE(steps_killed.size(), steps_full.size());
    EXPECT_GE(steps_full.size(), 6u);  // 0, 0.01, 0.0153, 0.02 s, ... and the end
    for (std::size_t k = 1; k < steps_killed.size(); ++k) EXPECT_GT(steps_killed[k], steps_killed[k - 1]);
    const std::size_t first = steps_full.size() - steps_killed.size();
    for (std::size_t k = 0; k < steps_killed.size(); ++k) {
        if (k == 0 && folders > 1) continue;  // the first snapshot of a new folder: its restart step
        ASSERT_EQ(steps_killed[k], steps_full[first + k]) << "snapshot " << k;
        char p[64];
        std::snprintf(p, sizeof p, "/snapshots/%06zu/", k);
        char q[64];
        std::snprintf(q, sizeof q, "/snapshots/%06zu/", first + k);
        for (const char* name :
             {"force", "torque", "contacts/id_i", "contacts/id_j", "contacts/force", "contacts/overlap"}) {
            const auto u = h5read::dataset(f, std::string(p) + name), w = h5read::dataset(g, std::string(q) + name);
            ASSERT_TRUE(w.ok) << q << name;
            EXPECT_TRUE(u.ok) << p << name;
            EXPECT_EQ(u.values, w.values) << p << name;
        }
    }
    H5Fclose(f);
    H5Fclose(g);
    fs::remove_all(dir);
}
