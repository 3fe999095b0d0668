// Restart: a run resumed from a checkpoint step (after writing past it and stopping) must leave
// run.h5 and run.xmf identical to those of an uninterrupted run.
#include <gtest/gtest.h>

#include "test_dirs.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "h5_read.hpp"
#include "screwdem/io/run_file.hpp"

using namespace screwdem;
using namespace screwdem::io;

namespace {

/// Sample r of a synthetic run: time 0.01 r, step 10 r; snapshot every 4 samples, an outlet row
/// every 5, a frame of a moving wall every 8.
void write_sample(RunFile& run, int r) {
    TimeSample s;
    s.time = 0.01 * r;
    s.step = 10u * r;
    s.kinetic_energy = 1.0 / (1 + r);
    const double extra = 3.0 * r;
    run.append_sample(s, {&extra, 1});
    if (r % 4 == 0) {
        particles::ParticleStore p;
        for (int i = 0; i < 3 + r; ++i) p.add(i, {0.1 * i, 0.01 * r, 0}, {}, {}, 1e-3, 2500, 0);
        run.append_snapshot(s.time, s.step, p);
    }
    if (r % 5 == 0) {
        const double row[2] = {s.time, 1e-4 * r};
        run.append_table_rows("/outlet/removed", {{"time", "s"}, {"mass", "kg"}}, row);
    }
    if (r % 8 == 0) run.add_mesh_frame("paddle", s.time, {{0, 0, 0.01 * r}, {1, 0, 0}, {0, 1, 0}}, {{{0, 1, 2}}});
}

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace

TEST(RunFileResume, ResumedRunEqualsUninterruptedRun) {
    const auto a = fresh_dir("resume_a"), b = fresh_dir("resume_b");
    RunFileOptions opt;
    opt.extra_series = {{"wall_force_z", "N"}};
    {
        RunFile run(a.string(), opt);
        for (int r = 0; r < 20; ++r) write_sample(run, r);
    }
    {
        RunFile run(b.string(), opt);
        for (int r = 0; r < 14; ++r) write_sample(run, r);  // ran on past the checkpoint, then stopped
    }
    {
        RunFileOptions again = opt;
        again.resume = true;
        again.resume_step = 90;  // checkpoint after sample 9 (t = 0.09 s)
        again.resume_time = 0.09;
        RunFile run(b.string(), again);
        EXPECT_EQ(run.sample_count(), 10u);
        EXPECT_EQ(run.snapshot_count(), 3u);  // samples 0, 4, 8
        for (int r = 10; r < 20; ++r) write_sample(run, r);
    }
    EXPECT_EQ(slurp(a / "run.xmf"), slurp(b / "run.xmf"));
    const hid_t fa = h5read::open((a / "run.h5").string()), fb = h5read::open((b / "run.h5").string());
    ASSERT_GE(fa, 0);
    ASSERT_GE(fb, 0);
    std::vector<std::string> paths = {"/timeseries/time", "/timeseries/step", "/timeseries/kinetic_energy",
                                      "/timeseries/wall_force_z", "/outlet/removed"};
    for (int k = 0; k < 5; ++k) {
        char g[48];
        std::snprintf(g, sizeof g, "/snapshots/%06d/position", k);
        paths.push_back(g);
    }
    for (int k = 0; k < 3; ++k) {
        char g[48];
        std::snprintf(g, sizeof g, "/meshes/paddle/%06d/vertices", k);
        paths.push_back(g);
    }
    for (const auto& p : paths) {
        const auto da = h5read::dataset(fa, p), db = h5read::dataset(fb, p);
        ASSERT_TRUE(da.ok && db.ok) << p;
        EXPECT_EQ(da.dims, db.dims) << p;
        EXPECT_EQ(da.values, db.values) << p;
    }
    EXPECT_EQ(h5read::dataset(fa, "/timeseries/time").values.size(), 20u);
    EXPECT_EQ(h5read::attr_double(fb, "/timeseries", "rows"), 20.0);
    EXPECT_EQ(h5read::attr_double(fb, "/snapshots", "count"), 5.0);
    EXPECT_EQ(h5read::attr_double(fb, "/outlet/removed", "rows"), 4.0);
    EXPECT_EQ(h5read::attr_double(fb, "/meshes/paddle", "count"), 3.0);
    EXPECT_FALSE(h5read::dataset(fb, "/snapshots/000005/position").ok);
    H5Fclose(fa);
    H5Fclose(fb);
    std::filesystem::remove_all(a);
    std::filesystem::remove_all(b);
}
