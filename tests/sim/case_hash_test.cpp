// The case hash is taken of the resolved case text and the contents of the files it reads: it
// changes with any physics key and with a mesh file's contents, not with title, end time or
// [output]; restore() refuses a checkpoint of another case and reads one that carries its case text.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "screwdem/core/error.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/simulation.hpp"
#include "test_scenes.hpp"

using namespace screwdem;

namespace {

std::filesystem::path scratch(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / "screwdem_case_hash_test";
    std::filesystem::create_directories(dir);
    return dir / name;
}

/// A closed cube [lo, lo + a]^3 as an OFF file at `path`.
void write_cube(const std::filesystem::path& path, double lo, double a) {
    std::ofstream f(path);
    f.precision(17);
    f << "OFF\n8 12 0\n";
    for (int k = 0; k < 8; ++k)
        f << lo + a * (k & 1) << " " << lo + a * ((k >> 1) & 1) << " " << lo + a * ((k >> 2) & 1) << "\n";
    const int tri[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (const auto& t : tri) f << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
}

/// Beads filled beside a fixed cube mesh read from `mesh` (friction μ, a title and an end time).
std::string case_text(const std::string& mesh, double friction = 0.3, const std::string& extra = "") {
    return R"(title = "beads beside a cube"
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.05, 0.05, 0.05]
boundary = "walls"
wall_material = "glass"
gravity = [0.0, 0.0, -9.81]
)" + test_scenes::soft_glass_with_friction(std::to_string(friction)) +
           R"([[mesh]]
name = "cube"
file = ")" +
           mesh + R"("
material = "glass"
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "monodisperse", radius = 0.002 }
region = { kind = "box", lo = [0.035, 0.0, 0.0], hi = [0.05, 0.05, 0.05] }
count = 20
seed = 2
[time]
rayleigh_fraction = 0.1
end_time = 0.01
)" + extra;
}

scene::Scene load(const std::string& text) { return scene::load_case_from_string(text, scratch("case.toml").string()); }

}  // namespace

TEST(CaseHash, FollowsPhysicsKeysAndMeshContentsNotOutputs) {
    const auto mesh = scratch("cube.off");
    write_cube(mesh, 0.01, 0.02);
    const std::string h = sim::Simulation(load(case_text(mesh.string())), 1).case_hash();
    EXPECT_EQ(h.size(), 16u);
    // Title, end time and [output] may change between a run and its restart: the same hash.
    std::string text = case_text(mesh.string(), 0.3, "[output]\ntimeseries_interval = 0.002\n");
    text.replace(text.find("end_time = 0.01"), 15, "end_time = 0.02");
    text.replace(text.find("beads beside"), 12, "other title ");
    EXPECT_EQ(sim::Simulation(load(text), 1).case_hash(), h);
    // A physics key changes it.
    EXPECT_NE(sim::Simulation(load(case_text(mesh.string(), 0.31)), 1).case_hash(), h);
    // So does the mesh file's content under the same path (a field-by-field hash missed it).
    write_cube(mesh, 0.01, 0.021);
    EXPECT_NE(sim::Simulation(load(case_text(mesh.string())), 1).case_hash(), h);
}

TEST(CaseHash, RestoreRefusesAnotherMeshAndReadsACheckpointByItsCaseText) {
    const auto mesh = scratch("cube_restore.off");
    write_cube(mesh, 0.01, 0.02);
    const scene::Scene sc = load(case_text(mesh.string()));
    sim::Simulation a(sc, 1);
    a.advance(5);
    io::Checkpoint c = a.checkpoint();
    // The same case continues; a checkpoint whose hash field is of another kind (as written by
    // earlier screwdem versions) is read by the hash of the case text it carries.
    {
        io::Checkpoint old = c;
        old.case_hash = "0123456789abcdef";
        old.case_text = sim::case_identity(sc);
        sim::Simulation b(sc, 1, old);
        EXPECT_NO_THROW(b.restore(old));
        EXPECT_EQ(b.step_count(), 5u);
        // Without the case text that hash is the only record, and it does not match.
        old.case_text.clear();
        sim::Simulation d(sc, 1, old);
        EXPECT_THROW(d.restore(old), InputError);
    }
    // The same case text with a different mesh file content is another case.
    write_cube(mesh, 0.01, 0.021);
    const scene::Scene other = load(case_text(mesh.string()));
    sim::Simulation e(other, 1, c);
    try {
        e.restore(c);
        FAIL() << "a checkpoint of another mesh was restored";
    } catch (const InputError& err) {
        EXPECT_NE(std::string(err.what()).find("case hash"), std::string::npos) << err.what();
    }
}
