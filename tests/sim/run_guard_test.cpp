// What run_case refuses so that no run is silently mixed with another: an output folder that holds
// a run (unless overwrite, which clears it), and a restart from a checkpoint of a different case
// (named by its first differing key, particle and mesh file contents included).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "screwdem/core/error.hpp"
#include "screwdem/io/checkpoint.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/run.hpp"

using namespace screwdem;
namespace fs = std::filesystem;

namespace {

/// A few beads falling onto a mesh floor (floor.stl next to the case), checkpoints every 20 steps.
std::string floor_case(int count, double end_time) {
    return R"(
[domain]
lo = [0.0, 0.0, -0.01]
hi = [0.02, 0.02, 0.03]
boundary = ["periodic", "periodic", "open"]
gravity = [0.0, 0.0, -9.81]
[[materials]]
name = "glass"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 2500.0
[[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.3
[[insertion]]
kind = "fill"
method = "lattice"
material = "glass"
size = { kind = "monodisperse", radius = 0.001 }
region = { kind = "box", lo = [0.0, 0.0, 0.005], hi = [0.02, 0.02, 0.025] }
count = )" +
           std::to_string(count) + R"(
seed = 3
[[mesh]]
name = "floor"
file = "floor.stl"
material = "glass"
[time]
dt = 2e-5
end_time = )" +
           std::to_string(end_time) + R"(
[output]
checkpoint_interval = 4e-4
)";
}

/// Two triangles covering the square [-0.01, 0.03]^2 at height z [m].
void write_floor(const fs::path& p, double z) {
    std::ofstream f(p);
    f << "solid floor\n";
    const double a = -0.01, b = 0.03;
    const double tri[2][3][2] = {{{a, a}, {b, a}, {b, b}}, {{a, a}, {b, b}, {a, b}}};
    for (const auto& t : tri) {
        f << " facet normal 0 0 1\n  outer loop\n";
        for (const auto& v : t) f << "   vertex " << v[0] << " " << v[1] << " " << z << "\n";
        f << "  endloop\n endfacet\n";
    }
    f << "endsolid floor\n";
}

struct Folder {
    fs::path dir = fs::temp_directory_path() / ("screwdem_run_guard_" + std::to_string(::getpid()));
    Folder() {
        fs::remove_all(dir);
        fs::create_directories(dir);
        write_floor(dir / "floor.stl", 0.0);
    }
    ~Folder() { fs::remove_all(dir); }
    scene::Scene scene(int count, double end_time) const {
        std::ofstream(dir / "case.toml.in") << floor_case(count, end_time);
        return scene::load_case((dir / "case.toml.in").string());
    }
};

int run(const scene::Scene& sc, const fs::path& out_dir, bool overwrite = false, const fs::path& restart = {}) {
    sim::RunOptions opt;
    opt.out_dir = out_dir.string();
    opt.threads = 1;
    opt.overwrite = overwrite;
    opt.restart_dir = restart.string();
    std::ostringstream out, err;
    return sim::run_case(sc, opt, out, err);
}

std::size_t checkpoint_count(const fs::path& out_dir) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(out_dir / "checkpoints")) n += e.path().extension() == ".ckpt";
    return n;
}

std::string key_of_refusal(const scene::Scene& sc, const fs::path& out_dir, bool overwrite, const fs::path& restart,
                           std::string* what = nullptr) {
    try {
        run(sc, out_dir, overwrite, restart);
    } catch (const InputError& e) {
        if (what) *what = e.what();
        return e.key();
    }
    return "";
}

}  // namespace

TEST(RunGuard, OutputFolderHoldingARunIsRefusedUnlessOverwriteWhichClearsIt) {
    const Folder f;
    const fs::path out = f.dir / "out";
    ASSERT_EQ(run(f.scene(20, 0.004), out), 0);  // 10 checkpoints + the final one
    const std::size_t before = checkpoint_count(out);
    ASSERT_GE(before, 10u);
    std::string what;
    EXPECT_EQ(key_of_refusal(f.scene(30, 0.001), out, false, {}, &what), "--out")
        << "a second run wrote into the first's folder";
    EXPECT_NE(what.find("already holds a run"), std::string::npos) << what;
    EXPECT_NE(what.find("--overwrite"), std::string::npos) << what;
    // --overwrite: the old checkpoints go, so a later --restart can only continue the new run.
    ASSERT_EQ(run(f.scene(30, 0.001), out, true), 0);
    EXPECT_LT(checkpoint_count(out), before);
    const io::Checkpoint c = io::read_checkpoint((out / "checkpoints" / "step000000000050.ckpt").string());
    EXPECT_EQ(c.particles.size(), 30u);
    EXPECT_FALSE(fs::exists(out / "checkpoints" / "step000000000200.ckpt"));
}

TEST(RunGuard, RestartFromACheckpointOfAnotherCaseNamesTheFirstDifferingKey) {
    const Folder f;
    const fs::path out = f.dir / "out";
    ASSERT_EQ(run(f.scene(20, 0.002), out), 0);
    // Another particle count (the case hash does not cover it: the restart used to continue).
    std::string what;
    EXPECT_EQ(key_of_refusal(f.scene(30, 0.004), out, false, out, &what), "--restart");
    EXPECT_NE(what.find("insertion.0.count"), std::string::npos) << what;
    // Another mesh file content under the same name.
    write_floor(f.dir / "floor.stl", 0.001);
    EXPECT_EQ(key_of_refusal(f.scene(20, 0.004), out, false, out, &what), "--restart");
    EXPECT_NE(what.find("content_hashes.mesh.0"), std::string::npos) << what;
    // The original case with a later end time (allowed to change) continues.
    write_floor(f.dir / "floor.stl", 0.0);
    EXPECT_EQ(run(f.scene(20, 0.004), out, false, out), 0);
}

TEST(RunGuard, CaseDifferenceIgnoresOnlyKeysARestartMayChange) {
    const std::string a = "title = \"a\"\n[time]\nend_time = 1.0\ndt = 1e-5\n[output]\nsnapshot_interval = 0.1\n";
    const std::string b = "title = \"b\"\n[time]\nend_time = 2.0\ndt = 1e-5\n[output]\nsnapshot_interval = 0.2\n";
    EXPECT_FALSE(scene::first_case_difference(a, b));
    const auto d = scene::first_case_difference(a, "[time]\nend_time = 1.0\ndt = 2e-5\n", "A", "B");
    ASSERT_TRUE(d);
    EXPECT_NE(d->find("'time.dt'"), std::string::npos) << *d;
    const auto missing = scene::first_case_difference(a, "[time]\nend_time = 1.0\n", "A", "B");
    ASSERT_TRUE(missing);
    EXPECT_NE(missing->find("only in A"), std::string::npos) << *missing;
}
