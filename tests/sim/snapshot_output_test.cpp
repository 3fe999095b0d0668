// Forces, torques and contact lists in snapshots, and the snapshot schedules (docs/output.md,
// "Forces and contacts in snapshots"). What is written is checked against physics computed here
// from the written positions and radii:
//  - a head-on Hertz contact without damping: |F| = 4/3 Y* sqrt(R* δ) δ at the written overlap,
//    δ = R_i + R_j − |x_i − x_j|, F along the line of centres, F_j = −F_i (Newton's third law);
//  - a frictional bed in a walled box: per particle the contact forces of the list sum to its
//    written force and branch × force to its written torque; over all particles the written
//    forces sum to the wall contacts' forces (pair forces cancel); wall contact points lie on
//    the named wall.
// Writing all of it every few steps leaves the run bit-identical to one that wrote nothing, and a
// restart from a checkpoint between the snapshots writes exactly the snapshots (steps, forces,
// contact lists) of the uninterrupted run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../io/h5_read.hpp"
#include "screwdem/core/constants.hpp"
#include "screwdem/core/vec3.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/run.hpp"
#include "test_scenes.hpp"

namespace fs = std::filesystem;
using namespace screwdem;

namespace {

/// One snapshot of run.h5, every dataset converted to double.
struct Snap {
    double time = 0.0;
    std::uint64_t step = 0;
    std::map<std::string, h5read::Data> data;  ///< "position", ..., "contacts/force", ...
    bool has_contacts = false;
    std::string wall_names;

    Vec3 vec(const std::string& name, std::size_t k) const {
        const auto& v = data.at(name).values;
        return {v[3 * k], v[3 * k + 1], v[3 * k + 2]};
    }
    double scalar(const std::string& name, std::size_t k) const { return data.at(name).values[k]; }
    std::size_t particles() const { return data.at("id").values.size(); }
    std::size_t contacts() const { return has_contacts ? data.at("contacts/overlap").values.size() : 0; }
};

/// Every committed snapshot of dir/run.h5.
std::vector<Snap> read_snapshots(const fs::path& dir) {
    std::vector<Snap> out;
    const hid_t f = h5read::open((dir / "run.h5").string());
    EXPECT_GE(f, 0) << dir;
    if (f < 0) return out;
    const auto count = static_cast<std::size_t>(h5read::attr_double(f, "/snapshots", "count"));
    for (std::size_t k = 0; k < count; ++k) {
        char g[32];
        std::snprintf(g, sizeof g, "/snapshots/%06zu", k);
        Snap s;
        s.time = h5read::attr_double(f, g, "time");
        s.step = static_cast<std::uint64_t>(h5read::attr_double(f, g, "step"));
        for (const char* name : {"id", "position", "velocity", "angular_velocity", "radius", "force", "torque"}) {
            auto d = h5read::dataset(f, std::string(g) + "/" + name);
            if (d.ok) s.data[name] = std::move(d);
        }
        for (const char* name : {"id_i", "id_j", "wall", "point", "force", "branch", "branch_j", "overlap"}) {
            auto d = h5read::dataset(f, std::string(g) + "/contacts/" + name);
            if (d.ok) s.data[std::string("contacts/") + name] = std::move(d);
        }
        s.has_contacts = s.data.count("contacts/overlap") > 0;
        if (s.has_contacts) s.wall_names = h5read::attr_string(f, std::string(g) + "/contacts", "wall_names");
        out.push_back(std::move(s));
    }
    H5Fclose(f);
    return out;
}

/// Runs `sc` (one thread) into `dir`: a fresh folder, or continuing its newest checkpoint.
void run(const scene::Scene& sc, const fs::path& dir, bool restart = false) {
    if (!restart) fs::remove_all(dir);
    sim::RunOptions opt;
    opt.out_dir = dir.string();
    opt.threads = 1;
    if (restart) opt.restart_dir = dir.string();
    std::ostringstream out, err;
    ASSERT_EQ(sim::run_case(sc, opt, out, err), 0) << err.str();
}

/// The folders this process writes (one per process: ctest runs the tests of this file in
/// parallel processes, and other builds may run them at the same time); removed at exit.
struct TempFolders {
    std::set<fs::path> made;
    ~TempFolders() {
        std::error_code ec;
        for (const auto& p : made) fs::remove_all(p, ec);
    }
};
TempFolders temp_folders;

fs::path temp(const std::string& name) {
    const fs::path p = fs::temp_directory_path() /
                       ("screwdem_snapshot_output_" + name + "_" + std::to_string(::getpid()));
    temp_folders.made.insert(p);
    return p;
}

/// The drain scene of the reproducibility tests (fill, rate insertion, outlet, walls, friction
/// without rolling resistance) with a denser fill (280 beads: contacts from the start), dt =
/// 2e-5 s, to `end_time`, and the given [output] lines.
scene::Scene drain(double end_time, const std::string& output) {
    std::string text = test_scenes::feed_and_drain(end_time) + "[output]\n" + output;
    const std::string rayleigh = "rayleigh_fraction = 0.2\n", count = "count = 150\n";
    text.replace(text.find(rayleigh), rayleigh.size(), "dt = 2e-5\n");
    text.replace(text.find(count), count.size(), "count = 280\n");
    return scene::load_case_from_string(text, "drain.toml");
}

const std::string watched_output = R"(snapshot_every_steps = 7
snapshot_times = [0.0101, 0.02]
snapshot_fields = ["force", "torque"]
snapshot_contacts = true
timeseries_interval = 0.001
checkpoint_interval = 0.005
)";

/// The drain to 0.04 s writing forces, torques and contacts every 7 steps (run once, shared).
const std::vector<Snap>& watched_drain() {
    static const std::vector<Snap> snaps = [] {
        run(drain(0.04, watched_output), temp("watched"));
        return read_snapshots(temp("watched"));
    }();
    return snaps;
}

}  // namespace

TEST(SnapshotOutput, HeadOnHertzContactForceIsTheAnalyticForceAtTheWrittenOverlap) {
    // Two glass beads (R = 2 and 3 mm) approach head-on at 1 m/s along x, no gravity, e = 1 (no
    // damping), no friction: the written force must be the Hertz force 4/3 Y* sqrt(R* δ) δ.
    const fs::path dir = temp("head_on");
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "pair.csv") << "id,x,y,z,radius,vx,vy,vz\n1,0.045,0.05,0.05,0.002,0.5,0,0\n"
                                       "2,0.055,0.05,0.05,0.003,-0.5,0,0\n";
    const std::string text = R"([domain]
lo = [0.0, 0.0, 0.0]
hi = [0.1, 0.1, 0.1]
boundary = "walls"
wall_material = "glass"
gravity = [0.0, 0.0, 0.0]
)" + test_scenes::soft_glass +
                             R"([[interactions]]
a = "glass"
b = "glass"
restitution = 1.0
friction = 0.0
[[import]]
file = ")" + (dir / "pair.csv").string() +
                             R"("
material = "glass"
[time]
dt = 2e-5
end_time = 0.008
[output]
snapshot_every_steps = 2
snapshot_fields = ["force", "torque"]
snapshot_contacts = true
)";
    const auto sc = scene::load_case_from_string(text, (dir / "pair.toml").string());
    run(sc, dir / "out");
    const auto snaps = read_snapshots(dir / "out");
    ASSERT_EQ(snaps.size(), 201u);  // every other step 0..400, the last one once
    const double E = 5e6, nu = 0.3;
    const double y_eff = 1.0 / (2.0 * (1.0 - nu * nu) / E);  // Y* = 1 / ((1-ν²)/E + (1-ν²)/E)
    const double r_eff = 0.002 * 0.003 / 0.005;              // R* = R_1 R_2 / (R_1 + R_2)
    std::size_t touching = 0;
    double max_overlap = 0.0;
    for (const Snap& s : snaps) {
        ASSERT_TRUE(s.has_contacts) << "step " << s.step;
        ASSERT_EQ(s.particles(), 2u);
        const std::size_t a = s.scalar("id", 0) == 1.0 ? 0 : 1, b = 1 - a;
        const Vec3 xa = s.vec("position", a), xb = s.vec("position", b);
        const double gap_overlap = s.scalar("radius", a) + s.scalar("radius", b) - norm(xa - xb);
        if (s.contacts() == 0) {
            EXPECT_LE(gap_overlap, 0.0) << "step " << s.step << ": touching but no contact listed";
            EXPECT_EQ(norm(s.vec("force", a)), 0.0);
            continue;
        }
        ASSERT_EQ(s.contacts(), 1u) << "step " << s.step;
        ++touching;
        const double delta = s.scalar("contacts/overlap", 0);
        max_overlap = std::max(max_overlap, delta);
        EXPECT_NEAR(delta, gap_overlap, 1e-15) << "step " << s.step;
        EXPECT_EQ(s.scalar("contacts/wall", 0), -1.0);
        const std::size_t i = s.scalar("contacts/id_i", 0) == s.scalar("id", a) ? a : b, j = 1 - i;
        EXPECT_EQ(s.scalar("contacts/id_j", 0), s.scalar("id", j));
        const Vec3 f = s.vec("contacts/force", 0);
        const double hertz = 4.0 / 3.0 * y_eff * std::sqrt(r_eff * delta) * delta;
        EXPECT_NEAR(norm(f), hertz, 1e-12 * hertz) << "step " << s.step;
        const Vec3 n = (s.vec("position", i) - s.vec("position", j)) / norm(xa - xb);  // from j to i
        EXPECT_NEAR(dot(f, n), hertz, 1e-12 * hertz) << "repulsive, along the line of centres";
        // Branch: from the centre of i to the contact point, length R_i − δ/2, towards j.
        const Vec3 branch = s.vec("contacts/branch", 0);
        EXPECT_NEAR(norm(branch + n * (s.scalar("radius", i) - 0.5 * delta)), 0.0, 1e-15);
        // Per-particle arrays: the only contact's force on i, its reaction on j; no torque.
        EXPECT_LE(norm(s.vec("force", i) - f), 1e-15 * hertz);
        EXPECT_LE(norm(s.vec("force", j) + f), 1e-15 * hertz);
        EXPECT_EQ(norm(s.vec("torque", i)) + norm(s.vec("torque", j)), 0.0);
    }
    // The contact lasts ~0.6 ms (Hertz contact time at 1 m/s), so ~15 snapshots; the peak overlap is
    // (15 m* v² / (16 Y* sqrt(R*)))^(2/5) = 0.21 mm (energy balance).
    EXPECT_GT(touching, 10u);
    const double m1 = 2500.0 * 4.0 / 3.0 * pi * std::pow(0.002, 3), m2 = 2500.0 * 4.0 / 3.0 * pi * std::pow(0.003, 3);
    const double m_eff = m1 * m2 / (m1 + m2);
    const double peak = std::pow(15.0 * m_eff * 1.0 / (16.0 * y_eff * std::sqrt(r_eff)), 0.4);
    EXPECT_NEAR(max_overlap, peak, 0.02 * peak);
}

/// Contacts seen by check_contact_sums, by kind.
struct ContactCounts {
    std::size_t pairs = 0, box_walls = 0, meshes = 0;
};

/// Checks one snapshot's contact list against its particles (file comment); `box_hi` is the upper
/// corner of the scene's box (its lower corner is the origin), for the box-wall contact points.
void check_contact_sums(const Snap& s, const Vec3& box_hi, ContactCounts& n) {
    ASSERT_TRUE(s.data.count("force") && s.data.count("torque")) << "step " << s.step;
    ASSERT_TRUE(s.has_contacts) << "step " << s.step;
    std::map<double, std::size_t> slot_of;  // id -> row
    for (std::size_t k = 0; k < s.particles(); ++k) slot_of[s.scalar("id", k)] = k;
    std::vector<Vec3> force(s.particles()), torque(s.particles());
    std::vector<double> scale(s.particles(), 0.0), torque_scale(s.particles(), 0.0);
    Vec3 on_walls;
    for (std::size_t c = 0; c < s.contacts(); ++c) {
        const std::size_t i = slot_of.at(s.scalar("contacts/id_i", c));
        const Vec3 f = s.vec("contacts/force", c), b = s.vec("contacts/branch", c), x = s.vec("contacts/point", c);
        const double delta = s.scalar("contacts/overlap", c);
        ASSERT_GT(delta, 0.0);
        const Vec3 xi = s.vec("position", i);
        const double ri = s.scalar("radius", i);
        // The lever arm of the law: R − δ/2 from the centre towards the contact point.
        EXPECT_NEAR(norm(b), ri - 0.5 * delta, 1e-15);
        EXPECT_NEAR(dot(b, x - xi), norm(b) * norm(x - xi), 1e-13 * ri * ri);  // towards the contact point
        force[i] += f;
        torque[i] += cross(b, f);
        scale[i] += norm(f);
        torque_scale[i] += norm(b) * norm(f);
        if (s.scalar("contacts/id_j", c) < 0) {
            on_walls += f;
            EXPECT_EQ(norm(s.vec("contacts/branch_j", c)), 0.0);
            const int w = static_cast<int>(s.scalar("contacts/wall", c));
            ASSERT_GE(w, 0);
            // The contact point is on the wall surface, R − δ from the centre.
            EXPECT_NEAR(norm(x - xi), ri - delta, 1e-14) << "wall " << w;
            if (w >= 6) {
                ++n.meshes;
                continue;
            }
            ++n.box_walls;
            const int axis = w / 2;
            const double plane = w % 2 == 0 ? 0.0 : box_hi[axis];
            EXPECT_NEAR(x[axis], plane, 1e-15) << "contact point on wall " << w;
            EXPECT_NEAR(delta, ri - std::fabs(xi[axis] - plane), 1e-15);
        } else {
            ++n.pairs;
            EXPECT_EQ(s.scalar("contacts/wall", c), -1.0);
            const std::size_t j = slot_of.at(s.scalar("contacts/id_j", c));
            const Vec3 xj = s.vec("position", j), bj = s.vec("contacts/branch_j", c);
            EXPECT_NEAR(delta, ri + s.scalar("radius", j) - norm(xi - xj), 1e-15);
            EXPECT_LE(norm(x - b - xi), 1e-15);  // the contact point is where both levers end
            EXPECT_LE(norm(x - bj - xj), 1e-15);
            EXPECT_LE(norm(b - bj - (xj - xi)), 1e-15);  // the branch vector x_j − x_i
            force[j] -= f;                               // Newton's third law: the partner gets the reaction
            torque[j] += cross(bj, -f);
            scale[j] += norm(f);
            torque_scale[j] += norm(bj) * norm(f);
        }
    }
    Vec3 total;
    double total_scale = 0.0;
    for (std::size_t k = 0; k < s.particles(); ++k) {
        EXPECT_LE(norm(force[k] - s.vec("force", k)), 1e-12 * scale[k] + 1e-300) << "step " << s.step << " row " << k;
        EXPECT_LE(norm(torque[k] - s.vec("torque", k)), 1e-12 * torque_scale[k] + 1e-300)
            << "step " << s.step << " row " << k;
        total += s.vec("force", k);
        total_scale += scale[k];
    }
    // The pair forces cancel in the particles' own force sums: only the walls remain.
    EXPECT_LE(norm(total - on_walls), 1e-12 * total_scale + 1e-300) << "step " << s.step;
}

TEST(SnapshotOutput, ContactListSumsToTheWrittenForcesAndTorques) {
    const auto& snaps = watched_drain();
    ASSERT_GT(snaps.size(), 100u);
    ContactCounts n;
    for (const Snap& s : snaps) {
        EXPECT_EQ(s.wall_names, "box_x_lo,box_x_hi,box_y_lo,box_y_hi,box_z_lo,box_z_hi");
        check_contact_sums(s, {0.03, 0.03, 0.05}, n);
    }
    EXPECT_GT(n.pairs, 3000u);
    EXPECT_GT(n.box_walls, 2000u);
}

TEST(SnapshotOutput, MeshContactsNameTheirMeshAndSumToTheWrittenForces) {
    // Beads landing in a closed barrel around a screw that turns from the start: contacts with
    // both meshes (indices 6 and 7 after the six box faces), friction on the rotating flights.
    const auto sc = scene::load_case(std::string(SCREWDEM_SOURCE_DIR) + "/cases/screw_closed_barrel.toml",
                                     {"insertion.0.count=250", "time.end_time=0.12", "output.snapshot_interval=0",
                                      "output.snapshot_times=[0.1]", "output.snapshot_fields=[\"force\", \"torque\"]",
                                      "output.snapshot_contacts=true"});
    run(sc, temp("screw"));
    const auto snaps = read_snapshots(temp("screw"));
    ASSERT_EQ(snaps.size(), 3u);  // t = 0, 0.1 s, the end
    ContactCounts n;
    std::set<int> walls;
    for (const Snap& s : snaps) {
        EXPECT_EQ(s.wall_names, "box_x_lo,box_x_hi,box_y_lo,box_y_hi,box_z_lo,box_z_hi,barrel,screw");
        check_contact_sums(s, {}, n);
        for (std::size_t c = 0; c < s.contacts(); ++c) walls.insert(static_cast<int>(s.scalar("contacts/wall", c)));
    }
    EXPECT_EQ(walls, (std::set<int>{-1, 6, 7}));  // pairs, barrel, screw; the box is open
    EXPECT_GT(n.meshes, 100u);
    EXPECT_GT(n.pairs, 100u);
}

TEST(SnapshotOutput, SnapshotsFollowTheStepGridAndTheListedTimes) {
    const auto& snaps = watched_drain();
    std::set<std::uint64_t> expected = {2000};  // the last step
    for (std::uint64_t k = 0; k <= 2000; k += 7) expected.insert(k);
    for (double t : {0.0101, 0.02}) expected.insert(static_cast<std::uint64_t>(std::ceil(t / 2e-5 - 0.5)));
    std::vector<std::uint64_t> steps;
    for (const Snap& s : snaps) {
        steps.push_back(s.step);
        EXPECT_DOUBLE_EQ(s.time, static_cast<double>(s.step) * 2e-5);
    }
    EXPECT_EQ(steps, std::vector<std::uint64_t>(expected.begin(), expected.end()));
}

TEST(SnapshotOutput, WritingForcesAndContactsEverySevenStepsLeavesTheRunBitIdentical) {
    const auto& watched = watched_drain();
    run(drain(0.04, ""), temp("plain"));  // nothing but the first and the last snapshot
    const auto plain = read_snapshots(temp("plain"));
    ASSERT_EQ(plain.size(), 2u);
    EXPECT_FALSE(plain.back().has_contacts);
    EXPECT_EQ(plain.back().data.count("force"), 0u);
    const Snap &a = plain.back(), &b = watched.back();
    ASSERT_EQ(a.step, b.step);
    ASSERT_GT(a.particles(), 100u);
    ASSERT_EQ(a.particles(), b.particles());
    std::map<double, std::size_t> row_b;
    for (std::size_t k = 0; k < b.particles(); ++k) row_b[b.scalar("id", k)] = k;
    std::size_t differing = 0;
    for (std::size_t k = 0; k < a.particles(); ++k) {
        const std::size_t m = row_b.at(a.scalar("id", k));
        for (const char* q : {"position", "velocity", "angular_velocity"}) {
            const Vec3 u = a.vec(q, k), w = b.vec(q, m);
            if (std::memcmp(&u, &w, sizeof u) != 0) {
                ++differing;
                break;
            }
        }
    }
    EXPECT_EQ(differing, 0u) << "of " << a.particles() << " particles";
}

TEST(SnapshotOutput, RestartBetweenSnapshotsWritesExactlyTheSnapshotsOfTheUninterruptedRun) {
    // Steps grid every 40 steps, listed times on a checkpoint step (0.008 s = step 400), between
    // steps (0.01012 s -> 506), two in one step (0.0201, 0.020105 s -> 1005), and contacts.
    const std::string output = R"(snapshot_every_steps = 40
snapshot_times = [0.0031, 0.008, 0.01, 0.01012, 0.0201, 0.020105]
snapshot_fields = ["force", "torque"]
snapshot_contacts = true
checkpoint_interval = 0.002
)";
    const fs::path full = temp("restart_full"), cut = temp("restart_cut");
    run(drain(0.03, output), full);
    // The same run stopped at 0.0125 s (step 625), continued from its checkpoint at step 400:
    // run.h5 is cut back to step 400 and the snapshots 440 .. 625 are written again.
    // (The first part's case lists only the times up to its end: listed times must lie within
    // time.end_time, and [output] may change on a restart.)
    run(drain(0.0125,
              "snapshot_every_steps = 40\nsnapshot_times = [0.0031, 0.008, 0.01, 0.01012]\n"
              "snapshot_fields = [\"force\", \"torque\"]\nsnapshot_contacts = true\ncheckpoint_interval = 0.002\n"),
        cut);
    for (const auto& e : fs::directory_iterator(cut / "checkpoints"))
        if (e.path().filename().string() > "step000000000400.ckpt") fs::remove(e.path());
    ASSERT_TRUE(fs::exists(cut / "checkpoints" / "step000000000400.ckpt"));
    run(drain(0.03, output), cut, /*restart=*/true);

    const auto a = read_snapshots(full), b = read_snapshots(cut);
    std::set<std::uint64_t> expected = {1500};
    for (std::uint64_t k = 0; k <= 1500; k += 40) expected.insert(k);
    for (std::uint64_t k : {155, 400, 500, 506, 1005}) expected.insert(k);
    std::vector<std::uint64_t> steps_a, steps_b;
    for (const Snap& s : a) steps_a.push_back(s.step);
    for (const Snap& s : b) steps_b.push_back(s.step);
    EXPECT_EQ(steps_a, std::vector<std::uint64_t>(expected.begin(), expected.end()));
    EXPECT_EQ(steps_b, steps_a) << "no snapshot missing or written twice after the restart";
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        ASSERT_TRUE(a[k].has_contacts && b[k].has_contacts) << "step " << a[k].step;
        for (const char* q : {"position", "force", "torque", "contacts/id_i", "contacts/id_j", "contacts/wall",
                              "contacts/force", "contacts/branch", "contacts/branch_j", "contacts/overlap"})
            EXPECT_EQ(a[k].data.at(q).values, b[k].data.at(q).values) << q << " at step " << a[k].step;
    }
}
