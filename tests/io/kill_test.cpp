// A run killed with SIGKILL at an arbitrary moment must leave a readable run.h5 holding every row
// and snapshot whose append call had returned (the writer acknowledges each through a pipe).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "h5_read.hpp"
#include "screwdem/io/run_file.hpp"
#include "xml_check.hpp"

using namespace screwdem;
using namespace screwdem::io;

namespace {

constexpr std::size_t particles_per_snapshot = 500;
constexpr int samples_per_snapshot = 1;  // many snapshots: kills also land around the periodic reopen (every ~36)

/// Child: append forever (sample r at time r·1e-3, a snapshot every 5 samples, a table row every 3);
/// after each append returns, write the number of completed samples and snapshots to the pipe.
[[noreturn]] void writer(const std::string& folder, int fd, bool kill_safe) {
    RunFileOptions opt;
    opt.extra_series = {{"wall_force_z", "N"}};
    opt.chunk_rows = 16;
    opt.kill_safe = kill_safe;
    RunFile run(folder, opt);
    particles::ParticleStore p;
    for (std::size_t i = 0; i < particles_per_snapshot; ++i)
        p.add(i, {static_cast<double>(i), 0, 0}, {}, {}, 1e-3, 2500, 0);
    std::uint64_t snapshots = 0;
    for (std::uint64_t r = 0; r < 200000; ++r) {
        TimeSample s;
        s.time = 1e-3 * static_cast<double>(r);
        s.step = r;
        s.kinetic_energy = 2.0 * static_cast<double>(r);
        const double extra = -static_cast<double>(r);
        run.append_sample(s, {&extra, 1});
        if (r % 3 == 0) {
            const double row[2] = {s.time, static_cast<double>(r)};
            run.append_table_rows("/outlet/removed", {{"time", "s"}, {"id", "1"}}, row);
        }
        if (r % samples_per_snapshot == 0) {
            for (std::size_t i = 0; i < p.size(); ++i) p.position[i].y = static_cast<double>(snapshots);
            run.append_snapshot(s.time, r, p);
            ++snapshots;
        }
        const std::uint64_t ack[2] = {r + 1, snapshots};
        if (::write(fd, ack, sizeof ack) != static_cast<ssize_t>(sizeof ack)) _exit(3);
    }
    _exit(0);
}

struct Outcome {
    bool readable = false;
    bool consistent = false;
    std::string problem;
};

/// Checks the killed run's files against the last acknowledgement.
Outcome inspect(const std::filesystem::path& dir, std::uint64_t acked_rows, std::uint64_t acked_snapshots) {
    Outcome o;
    const hid_t f = h5read::open((dir / "run.h5").string());
    if (f < 0) {
        o.problem = "H5Fopen failed";
        return o;
    }
    o.readable = true;
    std::ostringstream why;
    // The commit counter names the rows that every column holds completely; a kill inside the
    // data flush may leave one more row in some columns (possibly in a chunk beyond the recorded
    // end of file, so only the committed rows are read), never fewer than committed.
    const double committed = h5read::attr_double(f, "/timeseries", "rows");
    const std::size_t rows = committed >= 0 ? static_cast<std::size_t>(committed) : 0;
    const auto t = h5read::dataset_rows(f, "/timeseries/time", rows);
    const auto step = h5read::dataset_rows(f, "/timeseries/step", rows);
    const auto ke = h5read::dataset_rows(f, "/timeseries/kinetic_energy", rows);
    const auto extra = h5read::dataset_rows(f, "/timeseries/wall_force_z", rows);
    if (!t.ok || !step.ok || !ke.ok || !extra.ok) why << "a time series is unreadable; ";
    if (committed < 0) why << "no /timeseries rows attribute; ";
    for (const auto* c : {&t, &step, &ke, &extra})
        if (c->dims.empty() || c->dims[0] < rows || c->dims[0] > rows + 1 || c->values.size() != rows)
            why << "a column has " << (c->dims.empty() ? 0 : c->dims[0]) << " rows for " << rows << " committed; ";
    if (rows < acked_rows || rows > acked_rows + 1)
        why << rows << " rows committed for " << acked_rows << " acknowledged; ";
    for (std::size_t r = 0; why.str().empty() && r < rows; ++r)
        if (t.values[r] != 1e-3 * static_cast<double>(r) || step.values[r] != static_cast<double>(r) ||
            ke.values[r] != 2.0 * static_cast<double>(r) || extra.values[r] != -static_cast<double>(r)) {
            why << "row " << r << " has wrong values; ";
            break;
        }
    // Every committed snapshot is complete and correct, and every acknowledged one is committed.
    const double snaps = h5read::attr_double(f, "/snapshots", "count");
    if (snaps < static_cast<double>(acked_snapshots) || snaps > static_cast<double>(acked_snapshots) + 1)
        why << snaps << " snapshots committed for " << acked_snapshots << " acknowledged; ";
    for (std::uint64_t k = 0; k < static_cast<std::uint64_t>(std::max(0.0, snaps)); ++k) {
        char g[32];
        std::snprintf(g, sizeof g, "/snapshots/%06llu", static_cast<unsigned long long>(k));
        const auto pos = h5read::dataset(f, std::string(g) + "/position");
        if (!pos.ok || pos.values.size() != 3 * particles_per_snapshot || pos.values[1] != static_cast<double>(k) ||
            pos.values[3 * 499] != 499.0) {
            why << "snapshot " << k << " unreadable or wrong; ";
            break;
        }
        if (h5read::attr_double(f, g, "step") != static_cast<double>(k * samples_per_snapshot)) {
            why << "snapshot " << k << " step attribute wrong; ";
            break;
        }
    }
    const double table_rows = h5read::attr_double(f, "/outlet/removed", "rows");
    const auto table = h5read::dataset_rows(f, "/outlet/removed", static_cast<hsize_t>(std::max(0.0, table_rows)));
    if (acked_rows > 0 && (!table.ok || table_rows < static_cast<double>((acked_rows + 2) / 3) ||
                           static_cast<double>(table.dims.empty() ? 0 : table.dims[0]) < table_rows))
        why << "outlet table has " << table_rows << " committed rows for " << (acked_rows + 2) / 3 << " expected; ";
    H5Fclose(f);
    // The XDMF file is always complete, and only names datasets that exist.
    std::ifstream xin(dir / "run.xmf");
    std::stringstream xs;
    xs << xin.rdbuf();
    const auto xml = xmlcheck::parse(xs.str());
    if (!xml.well_formed) why << "run.xmf not well formed: " << xml.error << "; ";
    std::size_t referenced = 0;
    const hid_t f2 = h5read::open((dir / "run.h5").string());
    for (const auto& e : xml.elements)
        if (e.name == "DataItem") {
            ++referenced;
            if (!h5read::dataset(f2, e.text.substr(7)).ok) {
                why << "run.xmf names missing " << e.text << "; ";
                break;
            }
        }
    if (f2 >= 0) H5Fclose(f2);
    if (acked_snapshots > 0 && referenced < 6 * acked_snapshots) why << "run.xmf lacks acknowledged snapshots; ";
    o.problem = why.str();
    o.consistent = o.problem.empty();
    return o;
}

/// Runs `trials` writer children, kills each at a pseudo-random moment after it acknowledged at
/// least `min_rows` rows; returns how many left a readable and a fully consistent file.
std::pair<int, int> kill_trials(int trials, bool kill_safe, std::vector<std::string>& problems) {
    const auto base = std::filesystem::temp_directory_path() / ("screwdem_kill_" + std::to_string(::getpid()));
    std::mt19937 rng(2024);
    int readable = 0, consistent = 0;
    for (int trial = 0; trial < trials; ++trial) {
        const auto dir = base / std::to_string(trial);
        std::filesystem::remove_all(dir);
        std::filesystem::create_directories(dir);
        int fds[2];
        if (::pipe(fds) != 0) throw std::runtime_error("pipe");
        const pid_t pid = ::fork();
        if (pid == 0) {
            ::close(fds[0]);
            try {
                writer(dir.string(), fds[1], kill_safe);
            } catch (...) {
                _exit(4);
            }
        }
        ::close(fds[1]);
        // Wait until the child has some data on disk, then let it run a random while longer so the
        // kill lands anywhere (inside a flush, a snapshot write, the XDMF rename, ...).
        const std::uint64_t min_rows = 10 + rng() % 80;
        std::uint64_t ack[2] = {0, 0}, last[2] = {0, 0};
        while (last[0] < min_rows && ::read(fds[0], ack, sizeof ack) == static_cast<ssize_t>(sizeof ack))
            std::copy(ack, ack + 2, last);
        ::usleep(rng() % 20000);
        ::kill(pid, SIGKILL);
        int status = 0;
        ::waitpid(pid, &status, 0);
        while (::read(fds[0], ack, sizeof ack) == static_cast<ssize_t>(sizeof ack)) std::copy(ack, ack + 2, last);
        ::close(fds[0]);
        const Outcome o = inspect(dir, last[0], last[1]);
        readable += o.readable;
        consistent += o.consistent;
        if (!o.consistent)
            problems.push_back("trial " + std::to_string(trial) + " (" + std::to_string(last[0]) +
                               " rows acked): " + (o.readable ? o.problem : "unreadable"));
        if (o.consistent || !std::getenv("SCREWDEM_KEEP_FAILED")) std::filesystem::remove_all(dir);
    }
    if (!std::getenv("SCREWDEM_KEEP_FAILED")) std::filesystem::remove_all(base);
    return {readable, consistent};
}

}  // namespace

TEST(RunFileKill, SigkillAtAnyMomentLeavesAValidFileWithEveryAcknowledgedAppend) {
    const int trials = 25;
    std::vector<std::string> problems;
    const auto [readable, consistent] = kill_trials(trials, true, problems);
    for (const auto& p : problems) ADD_FAILURE() << p;
    EXPECT_EQ(readable, trials);
    EXPECT_EQ(consistent, trials);
}

// Measurement only (run with --gtest_also_run_disabled_tests): the same kills without the
// kill-safety settings, to show what they buy. Prints the counts; asserts nothing.
TEST(RunFileKill, DISABLED_MeasureWithoutKillSafetySettings) {
    const int trials = std::getenv("SCREWDEM_KILL_TRIALS") ? std::atoi(std::getenv("SCREWDEM_KILL_TRIALS")) : 100;
    std::vector<std::string> problems;
    const auto [readable, consistent] = kill_trials(trials, false, problems);
    std::printf("without kill-safety settings: %d/%d readable, %d/%d consistent\n", readable, trials, consistent, trials);
    for (std::size_t i = 0; i < std::min<std::size_t>(problems.size(), 10); ++i)
        std::printf("  %s\n", problems[i].c_str());
}

TEST(RunFileKill, DISABLED_MeasureWithKillSafetySettings) {
    const int trials = std::getenv("SCREWDEM_KILL_TRIALS") ? std::atoi(std::getenv("SCREWDEM_KILL_TRIALS")) : 100;
    std::vector<std::string> problems;
    const auto [readable, consistent] = kill_trials(trials, true, problems);
    std::printf("with kill-safety settings: %d/%d readable, %d/%d consistent\n", readable, trials, consistent, trials);
    for (std::size_t i = 0; i < std::min<std::size_t>(problems.size(), 10); ++i)
        std::printf("  %s\n", problems[i].c_str());
}
