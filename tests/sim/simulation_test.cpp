// Whole-pipeline tests of the simulation: restart is bit-exact, results do not depend on the thread
// count beyond rounding, an elastic frictionless gas conserves energy with an O(dt^2) error,
// momentum is conserved with friction, and bad cases are refused with a clear error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <filesystem>
#include <map>
#include <random>
#include <string>

#include "screwdem/core/error.hpp"
#include "screwdem/geometry/screw.hpp"
#include "screwdem/io/checkpoint.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/feed_rate_recompute.hpp"
#include "screwdem/sim/run.hpp"
#include "screwdem/sim/simulation.hpp"
#include "test_scenes.hpp"

using namespace screwdem;

namespace {

/// The soft glass of the LIGGGHTS reference cases (E = 5 MPa, ν = 0.3, ρ = 2500 kg/m³).
const std::string soft_glass = R"([[materials]]
name = "glass"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 2500.0
)";

/// A small frictional bed: periodic in x, walls in y and z, gravity on.
std::string bed_case(int count = 300, double friction = 0.5, const std::string& time_block = "rayleigh_fraction = 0.1") {
    return R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.04, 0.03, 0.06]
boundary = ["periodic", "walls", "walls"]
wall_material = "glass"
gravity = [0.0, 0.0, -9.81]
)" + soft_glass +
           R"([[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = )" +
           std::to_string(friction) + R"(
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "uniform", min_radius = 0.0015, max_radius = 0.0025 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.04, 0.03, 0.06] }
count = )" +
           std::to_string(count) + R"(
seed = 7
[time]
)" + time_block +
           R"(
end_time = 1.0
)";
}

std::map<std::uint64_t, std::array<Vec3, 3>> state_by_id(const sim::Simulation& s) {
    std::map<std::uint64_t, std::array<Vec3, 3>> m;
    const auto& p = s.particles();
    for (std::size_t i = 0; i < p.size(); ++i) m[p.id[i]] = {p.position[i], p.velocity[i], p.angular_velocity[i]};
    return m;
}

/// Runs `sc` with `screwdem run` semantics (one thread) into a fresh temporary folder `name`,
/// asserting success; returns the folder.
std::filesystem::path run_in_fresh_dir(const scene::Scene& sc, const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(dir);
    sim::RunOptions opt;
    opt.out_dir = dir.string();
    opt.threads = 1;
    std::ostringstream out, err;
    const int code = sim::run_case(sc, opt, out, err);
    EXPECT_EQ(code, 0) << err.str();
    return dir;
}

}  // namespace

TEST(Simulation, RestartIsBitIdenticalWithOneThread) {
    const auto sc = scene::load_case_from_string(bed_case(), "bed.toml");
    sim::Simulation a(sc, 1);
    a.advance(1500);  // particles fall onto the floor and collide: history is non-trivial
    const auto path = (std::filesystem::temp_directory_path() / "screwdem_restart_test.ckpt").string();
    io::write_checkpoint(path, a.checkpoint());
    a.advance(1500);

    sim::Simulation b(sc, 1);
    b.restore(io::read_checkpoint(path));
    EXPECT_EQ(b.step_count(), 1500u);
    b.advance(1500);
    ASSERT_EQ(a.particles().size(), b.particles().size());
    const auto sa = state_by_id(a), sb = state_by_id(b);
    for (const auto& [id, st] : sa) {
        const auto& other = sb.at(id);
        for (int q = 0; q < 3; ++q) {
            EXPECT_EQ(st[q].x, other[q].x) << "id " << id;
            EXPECT_EQ(st[q].y, other[q].y) << "id " << id;
            EXPECT_EQ(st[q].z, other[q].z) << "id " << id;
        }
    }
    // The run must have had contacts and rotation, or the test proves nothing.
    EXPECT_GT(a.diagnostics().contacts, 50u);
    EXPECT_GT(a.diagnostics().rotational_energy, 0.0);
    std::filesystem::remove(path);
}

TEST(Simulation, RestartOfAMeshCaseIsBitIdentical) {
    // The frictional periodic screw: particles slide on the rotating flights and the barrel, so the
    // mesh contacts carry tangential springs. The restart must take them over from the checkpoint
    // (a restart that reset them to zero drifts from the uninterrupted run within a few steps).
    const auto sc = scene::load_case(std::string(SCREWDEM_SOURCE_DIR) + "/cases/screw_periodic_frictional.toml");
    sim::Simulation a(sc, 1);
    a.advance(1200);  // the fill settles onto shaft and barrel under gravity and the screw turns
    ASSERT_GT(a.diagnostics().wall_contacts, 20u) << "no mesh contacts: the test would prove nothing";
    const auto path = (std::filesystem::temp_directory_path() / "screwdem_mesh_restart_test.ckpt").string();
    io::write_checkpoint(path, a.checkpoint());
    const io::Checkpoint written = io::read_checkpoint(path);
    EXPECT_GT(written.mesh_history.particle_id.size(), 20u);
    a.advance(600);

    sim::Simulation b(sc, 1);
    b.restore(written);
    b.advance(600);
    ASSERT_EQ(a.particles().size(), b.particles().size());
    const auto sa = state_by_id(a), sb = state_by_id(b);
    std::size_t differing = 0;
    for (const auto& [id, st] : sa) {
        const auto& other = sb.at(id);
        for (int q = 0; q < 3; ++q)
            if (st[q].x != other[q].x || st[q].y != other[q].y || st[q].z != other[q].z) ++differing;
    }
    EXPECT_EQ(differing, 0u);

    // A checkpoint whose mesh history does not fit this case's meshes is refused by name.
    io::Checkpoint foreign = written;
    foreign.mesh_history.triangle.front() = 1u << 30;
    sim::Simulation c(sc, 1);
    try {
        c.restore(foreign);
        ADD_FAILURE() << "restore accepted a triangle index beyond the mesh";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("triangle 1073741824"), std::string::npos) << e.what();
    }
    std::filesystem::remove(path);
}

TEST(Simulation, RestartSetUpFromTheCheckpointNeedsNoImportFile) {
    // A bed imported from CSV. The restart set-up takes particles and radii from the checkpoint, so
    // it must work (and continue bit for bit) after the import file is gone; a checkpoint without
    // the recorded radii (older files) falls back to reading the import, which is then missing.
    const auto dir = std::filesystem::temp_directory_path() / "screwdem_restart_import_test";
    std::filesystem::create_directories(dir);
    const auto csv = dir / "beads.csv";
    {
        std::ofstream out(csv);
        out << "x,y,z,radius\n";
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 6; ++j)
                for (int k = 0; k < 4; ++k)
                    out << 0.0025 + 0.0048 * i << ',' << 0.0028 + 0.0048 * j + 0.0002 * k << ',' << 0.003 + 0.0052 * k
                        << ',' << (k % 2 ? 0.0019 : 0.0021) << '\n';
    }
    std::string text = bed_case();
    const std::size_t from = text.find("[[insertion]]"), to = text.find("[time]");
    text.replace(from, to - from, "[[import]]\nfile = \"" + csv.string() + "\"\nmaterial = \"glass\"\n");
    const auto sc = scene::load_case_from_string(text, (dir / "bed.toml").string());
    sim::Simulation a(sc, 1);
    ASSERT_EQ(a.particles().size(), 192u);
    a.advance(1000);
    const io::Checkpoint c = a.checkpoint();
    a.advance(800);
    std::filesystem::remove(csv);

    sim::Simulation b(sc, 1, c);
    b.restore(c);
    EXPECT_EQ(b.dt(), a.dt());
    b.advance(800);
    const auto sa = state_by_id(a), sb = state_by_id(b);
    ASSERT_EQ(sa.size(), sb.size());
    std::size_t differing = 0;
    for (const auto& [id, st] : sa)
        for (int q = 0; q < 3; ++q) differing += !(st[q].x == sb.at(id)[q].x && st[q].z == sb.at(id)[q].z);
    EXPECT_EQ(differing, 0u);
    EXPECT_GT(a.diagnostics().contacts, 50u);

    io::Checkpoint old = c;
    old.accumulators.erase("setup.min_radius");
    EXPECT_THROW(sim::Simulation(sc, 1, old), InputError);
    std::filesystem::remove_all(dir);
}

TEST(Simulation, WallStressAveragesSurviveARestart) {
    // The closed barrel bins its normal and shear stress over the whole run. A run restarted from
    // a checkpoint must end with the same averages as the uninterrupted run (sums and sample count
    // carried in the checkpoint), not with averages of the part after the restart.
    const auto sc = scene::load_case(std::string(SCREWDEM_SOURCE_DIR) + "/cases/screw_closed_barrel.toml",
                                     {"insertion.0.count=250"});
    auto sample_steps = [](sim::Simulation& s, int samples) {
        for (int k = 0; k < samples; ++k) {
            s.request_energy();  // a sampling step: forces also feed the stress bins
            s.advance(50);
        }
    };
    sim::Simulation a(sc, 1);
    std::size_t barrel = 0;
    while (barrel < 2 && a.mesh_stress(barrel).axial_bins == 0) ++barrel;
    ASSERT_LT(barrel, 2u) << "the case has no stress bins";
    sample_steps(a, 8);
    const io::Checkpoint c = a.checkpoint();
    sample_steps(a, 8);
    sim::Simulation b(sc, 1, c);
    b.restore(c);
    sample_steps(b, 8);
    const auto wa = a.mesh_stress(barrel), wb = b.mesh_stress(barrel);
    EXPECT_EQ(wa.samples, 16u);
    EXPECT_EQ(wb.samples, wa.samples);
    ASSERT_EQ(wa.normal_stress.size(), wb.normal_stress.size());
    double largest = 0.0;
    for (std::size_t k = 0; k < wa.normal_stress.size(); ++k) {
        EXPECT_EQ(wa.normal_stress[k], wb.normal_stress[k]) << "bin " << k;
        EXPECT_EQ(wa.shear_stress[k], wb.shear_stress[k]) << "bin " << k;
        largest = std::max(largest, std::fabs(wa.normal_stress[k]));
    }
    EXPECT_GT(largest, 0.0) << "no stress sampled: the test would prove nothing";
}

TEST(Simulation, FillNeverPlacesABeadInsideASolidMesh) {
    // Beads of 0.5 mm radius filled into a cylinder that contains a screw with an 8 mm shaft and
    // 6 mm thick flights: most of the screw's volume is more than a radius from its surface, so a
    // bead placed there touches no triangle. None may be created inside (exact test: inside_screw).
    const std::string text = R"(
[domain]
lo = [0.0, -0.03, -0.03]
hi = [0.17, 0.03, 0.03]
boundary = ["walls", "walls", "walls"]
wall_material = "glass"
gravity = [0.0, 0.0, 0.0]
)" + soft_glass + R"([[materials]]
name = "steel"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 7800.0
[[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.0
[[interactions]]
a = "glass"
b = "steel"
restitution = 0.5
friction = 0.0
[[mesh]]
generator = "screw"
material = "steel"
parameters = { flight_thickness = 0.006 }
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "monodisperse", radius = 0.0005 }
region = { kind = "cylinder", axis_point = [0.0, 0.0, 0.0], axis_dir = [1.0, 0.0, 0.0], radius = 0.025, length = 0.168 }
count = 3000
seed = 4
[time]
rayleigh_fraction = 0.1
end_time = 0.01
)";
    const auto sc = scene::load_case_from_string(text, "solid.toml");
    sim::Simulation s(sc, 1);
    geometry::ScrewParams screw;
    screw.flight_thickness = 0.006;
    const auto& p = s.particles();
    ASSERT_EQ(p.size(), 3000u);
    std::size_t inside = 0;
    for (std::size_t i = 0; i < p.size(); ++i) inside += geometry::inside_screw(screw, p.position[i]);
    EXPECT_EQ(inside, 0u);
}

TEST(Simulation, LookingAtTheStateDoesNotChangeTheTrajectory) {
    // The closing half kick of a step is merged into the next step's opening kick; reading the
    // particles or diagnostics brings them to the full step without changing the integration.
    const auto sc = scene::load_case_from_string(bed_case(), "bed.toml");
    sim::Simulation watched(sc, 1), unwatched(sc, 1), settled(sc, 1);
    double ke_sum = 0.0;
    for (int k = 0; k < 430; ++k) {  // 3010 steps: the beads have landed and collide
        watched.advance(7);
        ke_sum += watched.diagnostics().kinetic_energy + watched.particles().velocity[3].z;
        unwatched.advance(7);
        // mutable access makes the full-step state the integration state (the plain
        // velocity-Verlet path, closing kick applied at the step): equal to rounding only.
        settled.advance(6);
        settled.mutable_particles();
        settled.advance(1);
    }
    EXPECT_TRUE(std::isfinite(ke_sum));
    const auto sw = state_by_id(watched), su = state_by_id(unwatched), ss = state_by_id(settled);
    std::size_t differing = 0;
    double worst = 0.0;
    for (const auto& [id, st] : su) {
        for (int q = 0; q < 3; ++q)
            differing += !(st[q].x == sw.at(id)[q].x && st[q].y == sw.at(id)[q].y && st[q].z == sw.at(id)[q].z);
        worst = std::max(worst, norm(st[0] - ss.at(id)[0]));
    }
    EXPECT_EQ(differing, 0u);
    EXPECT_LT(worst, 1e-9) << worst;  // m, after 3010 steps of a colliding bed: rounding only
    EXPECT_GT(unwatched.diagnostics().contacts, 50u);

    // What one sees is the full step: a lone bead in free fall has v_z = g t and z = z0 + g t²/2
    // (velocity Verlet is exact for constant force), not the half-step v = g (t - dt/2).
    sim::Simulation fall(scene::load_case_from_string(bed_case(1), "bed.toml"), 1);
    const double z0 = fall.particles().position[0].z;
    for (int k = 1; k <= 5; ++k) {
        fall.advance(9);
        const double t = fall.time();
        EXPECT_NEAR(fall.particles().velocity[0].z, -9.81 * t, 1e-12) << "t = " << t;
        EXPECT_NEAR(fall.particles().position[0].z, z0 - 0.5 * 9.81 * t * t, 1e-12) << "t = " << t;
        EXPECT_NEAR(fall.diagnostics().kinetic_energy, 0.5 * fall.particles().mass[0] * 9.81 * 9.81 * t * t, 1e-15);
    }
}

/// A bed of 400 beads settled on the floor and against both side walls (6000 steps from the
/// fill), as a checkpoint: a state with many pair and wall contacts to start thread tests from.
namespace {
io::Checkpoint landed_bed(const scene::Scene& sc) {
    sim::Simulation settle(sc, 1);
    settle.advance(6000);
    return settle.checkpoint();
}
}  // namespace

TEST(Simulation, BitIdenticalForAGivenThreadCountAndCloseAcrossCounts) {
    const auto sc = scene::load_case_from_string(bed_case(400), "bed.toml");
    const io::Checkpoint c = landed_bed(sc);
    sim::Simulation one(sc, 1, c), two_a(sc, 2, c), two_b(sc, 2, c);
    for (auto* s : {&one, &two_a, &two_b}) s->restore(c);
    one.advance(200);
    two_a.advance(200);
    two_b.advance(200);
    ASSERT_GT(one.diagnostics().contacts, 400u);  // a dense bed: the ranges' halos are used
    const auto s1 = state_by_id(one), s2a = state_by_id(two_a), s2b = state_by_id(two_b);
    double worst = 0.0;
    for (const auto& [id, st] : s2a) {
        for (int q = 0; q < 3; ++q) {
            EXPECT_EQ(st[q].x, s2b.at(id)[q].x);
            EXPECT_EQ(st[q].z, s2b.at(id)[q].z);
        }
        worst = std::max(worst, norm(st[0] - s1.at(id)[0]));
    }
    // Different summation order only: positions agree to far below a particle size after 200 steps.
    EXPECT_LT(worst, 1e-9);
}

TEST(Simulation, ForcesOfOneStepOnALandedBedAgreeAcrossThreadCounts) {
    // The same state (a bed settled on the floor, against both side walls) stepped once with one and
    // with two threads: every particle's force — pairs plus box walls, which two threads add range by
    // range inside the pair-force region — agrees to rounding, and the walls do carry load (their
    // total vertical force balances a good share of the weight).
    const auto sc = scene::load_case_from_string(bed_case(400), "bed.toml");
    const io::Checkpoint c = landed_bed(sc);
    sim::Simulation one(sc, 1, c), two(sc, 2, c);
    one.restore(c);
    two.restore(c);
    one.step();
    two.step();
    std::map<std::uint64_t, Vec3> f1;
    double weight = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < one.particles().size(); ++i) {
        f1[one.particles().id[i]] = one.particles().force[i];
        weight += 9.81 * one.particles().mass[i];
        scale = std::max(scale, norm(one.particles().force[i]));
    }
    ASSERT_EQ(two.particles().size(), f1.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < two.particles().size(); ++i)
        worst = std::max(worst, norm(two.particles().force[i] - f1.at(two.particles().id[i])));
    EXPECT_LT(worst, 1e-9 * scale);
    const Vec3 floor_load = two.diagnostics().box_wall_force;
    EXPECT_GT(std::fabs(floor_load.z), 0.5 * weight);
}

namespace {

/// Elastic (e = 1), frictionless gas in a fully periodic box without gravity.
sim::Simulation make_gas(double rayleigh_fraction) {
    const std::string text = R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.04, 0.04, 0.04]
boundary = ["periodic", "periodic", "periodic"]
gravity = [0.0, 0.0, 0.0]
)" + soft_glass + R"([[interactions]]
a = "glass"
b = "glass"
restitution = 1.0
friction = 0.0
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "monodisperse", radius = 0.002 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.04, 0.04, 0.04] }
volume_fraction = 0.25
seed = 3
[time]
rayleigh_fraction = )" + std::to_string(rayleigh_fraction) +
                             R"(
end_time = 1.0
)";
    return sim::Simulation(scene::load_case_from_string(text, "gas.toml"), 1);
}

/// Largest relative deviation of total energy over `duration` seconds.
double energy_drift(double rayleigh_fraction, double duration, std::size_t* contacts_seen) {
    sim::Simulation s = make_gas(rayleigh_fraction);
    std::mt19937_64 rng(11);
    std::normal_distribution<double> n(0.0, 0.3);
    auto& p = s.mutable_particles();
    for (auto& v : p.velocity) v = {n(rng), n(rng), n(rng)};
    s.invalidate_neighbours();
    const auto steps = static_cast<std::uint64_t>(duration / s.dt());
    s.request_energy();
    s.step();
    const auto d0 = s.diagnostics();
    const double e0 = d0.kinetic_energy + d0.elastic_energy;
    double worst = 0.0;
    *contacts_seen = 0;
    for (std::uint64_t k = 0; k < steps; ++k) {
        s.request_energy();
        s.step();
        const auto d = s.diagnostics();
        *contacts_seen += d.contacts;
        worst = std::max(worst, std::fabs(d.kinetic_energy + d.elastic_energy - e0) / e0);
    }
    return worst;
}

}  // namespace

TEST(Simulation, ElasticFrictionlessGasConservesEnergyWithSecondOrderError) {
    std::size_t c1 = 0, c2 = 0;
    const double coarse = energy_drift(0.2, 0.02, &c1);
    const double fine = energy_drift(0.1, 0.02, &c2);
    ASSERT_GT(c1, 1000u);  // collisions happened
    EXPECT_LT(coarse, 1e-2);
    // Velocity Verlet: energy error ∝ dt² (Hairer, Lubich & Wanner 2003, ch. IX), so halving dt
    // divides it by about 4; Hertz's non-smooth onset of contact makes the ratio approximate.
    const double ratio = coarse / fine;
    std::printf("energy error: %.3e at dt = 0.2 t_R, %.3e at dt = 0.1 t_R, ratio %.2f\n", coarse, fine, ratio);
    EXPECT_GT(ratio, 2.5) << "coarse " << coarse << " fine " << fine;
    EXPECT_LT(ratio, 6.5) << "coarse " << coarse << " fine " << fine;
}

TEST(Simulation, FrictionConservesLinearAndAngularMomentum) {
    // Open box (no walls), no gravity: a cloud of frictional spheres with random velocities and spins.
    const std::string text = R"(
[domain]
lo = [-1.0, -1.0, -1.0]
hi = [1.0, 1.0, 1.0]
boundary = ["open", "open", "open"]
gravity = [0.0, 0.0, 0.0]
)" + soft_glass + R"([[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.5
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "uniform", min_radius = 0.0015, max_radius = 0.0025 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.03, 0.03, 0.03] }
volume_fraction = 0.2
seed = 5
[time]
rayleigh_fraction = 0.1
end_time = 1.0
)";
    sim::Simulation s(scene::load_case_from_string(text, "cloud.toml"), 1);
    std::mt19937_64 rng(2);
    std::normal_distribution<double> n(0.0, 0.2);
    auto& p = s.mutable_particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
        // converging flow so that many collisions happen
        p.velocity[i] = (Vec3{0.015, 0.015, 0.015} - p.position[i]) * 20.0 + Vec3{n(rng), n(rng), n(rng)};
        p.angular_velocity[i] = {100 * n(rng), 100 * n(rng), 100 * n(rng)};
    }
    s.invalidate_neighbours();
    const auto d0 = s.diagnostics();
    double scale_p = 0, scale_l = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        scale_p += p.mass[i] * norm(p.velocity[i]);
        scale_l += norm(cross(p.position[i], p.velocity[i] * p.mass[i])) + p.inertia[i] * norm(p.angular_velocity[i]);
    }
    std::size_t contacts = 0;
    for (int k = 0; k < 400; ++k) {
        s.step();
        contacts += s.diagnostics().contacts;
    }
    ASSERT_GT(contacts, 2000u);
    const auto d1 = s.diagnostics();
    EXPECT_LT(norm(d1.momentum - d0.momentum), 1e-12 * scale_p);
    EXPECT_LT(norm(d1.angular_momentum - d0.angular_momentum), 1e-10 * scale_l);
    EXPECT_LT(d1.kinetic_energy + d1.rotational_energy, d0.kinetic_energy + d0.rotational_energy);  // dissipative
}

TEST(Simulation, TimeStepAboveStabilityLimitIsAnInputErrorNamingTheKey) {
    const auto sc = scene::load_case_from_string(bed_case(50, 0.5, "dt = 1e-3"), "bed.toml");
    try {
        sim::Simulation s(sc, 1);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("time.dt"), std::string::npos) << m;
        EXPECT_NE(m.find("stability limit"), std::string::npos) << m;
        EXPECT_NE(m.find("fix:"), std::string::npos) << m;
    }
}

TEST(Simulation, ParticlesThatCannotFitAreAnInputError) {
    // Caught by the scene's volume check (above the random-insertion jamming limit) ...
    EXPECT_THROW(scene::load_case_from_string(bed_case(50000), "bed.toml"), InputError);
    // ... or, below it, by the insertion itself when random sequential addition stalls.
    const auto sc = scene::load_case_from_string(bed_case(760), "bed.toml");
    EXPECT_THROW(sim::Simulation(sc, 1), InputError);
}

TEST(Simulation, FillHasNoOverlapsAndStaysInsideWalls) {
    const auto sc = scene::load_case_from_string(bed_case(400), "bed.toml");
    sim::Simulation s(sc, 1);
    const auto& p = s.particles();
    ASSERT_EQ(p.size(), 400u);
    for (std::size_t i = 0; i < p.size(); ++i) {
        EXPECT_GE(p.position[i].y - p.radius[i], 0.0);
        EXPECT_LE(p.position[i].z + p.radius[i], 0.06);
        for (std::size_t j = i + 1; j < p.size(); ++j) {
            const Vec3 d = sc.box.minimum_image(p.position[i], p.position[j]);
            EXPECT_GE(norm(d), p.radius[i] + p.radius[j]);
        }
    }
}

TEST(Simulation, OutletRecordsEveryParticleAtItsAnalyticCrossingTime) {
    // Non-touching particles in free flight along +x (no gravity) cross the outlet plane x = 0.05 at
    // t = (0.05 - x0) / v, to within one step.
    const std::string text = R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.1, 0.02, 0.02]
boundary = ["open", "periodic", "periodic"]
gravity = [0.0, 0.0, 0.0]
)" + soft_glass + R"([[interactions]]
a = "glass"
b = "glass"
[[insertion]]
kind = "fill"
method = "lattice"
material = "glass"
size = { kind = "monodisperse", radius = 0.001 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.04, 0.02, 0.02] }
count = 200
velocity = [0.5, 0.0, 0.0]
[[outlet]]
name = "exit"
region = { kind = "box", lo = [0.05, -1.0, -1.0], hi = [1.0, 1.0, 1.0] }
[time]
dt = 1e-5
end_time = 1.0
)";
    sim::Simulation s(scene::load_case_from_string(text, "outlet.toml"), 1);
    std::map<std::uint64_t, double> x0;
    double total_mass = 0;
    for (std::size_t i = 0; i < s.particles().size(); ++i) {
        x0[s.particles().id[i]] = s.particles().position[i].x;
        total_mass += s.particles().mass[i];
    }
    ASSERT_EQ(x0.size(), 200u);
    s.advance(static_cast<std::uint64_t>(0.11 / 1e-5));
    const auto rec = s.take_removed();
    ASSERT_EQ(rec.size(), 200u);
    EXPECT_EQ(s.particles().size(), 0u);
    for (const auto& r : rec) {
        const double expected = (0.05 - x0.at(r.id)) / 0.5;
        EXPECT_NEAR(r.time, expected, 1.01e-5) << "id " << r.id;
        EXPECT_EQ(r.outlet, 0u);
    }
    EXPECT_NEAR(s.remover().removed_mass(0), total_mass, 1e-15);
}

TEST(Simulation, RecordedContactsAccountForEveryContactForce) {
    // Coarse-graining reads the contacts a sampling step records. They must be complete: summed per
    // particle (pairs counted on both partners, walls on the particle) they give the force the
    // step applied (gravity is added in the kick, so store.force holds contact forces only).
    const auto sc = scene::load_case_from_string(bed_case(), "bed.toml");
    sim::Simulation s(sc, 2);
    s.advance(4000);  // the bed has landed: many pair and floor contacts
    s.request_contacts();
    s.step();
    const auto& rec = s.recorded_contacts();
    const auto& p = s.particles();
    std::vector<Vec3> sum(p.size());
    std::size_t wall = 0;
    for (const auto& r : rec) {
        sum[r.i] += r.force_on_i;
        if (r.j >= 0) sum[static_cast<std::size_t>(r.j)] -= r.force_on_i;
        else ++wall;
    }
    ASSERT_GT(rec.size(), 50u);
    ASSERT_GT(wall, 10u);
    EXPECT_EQ(rec.size(), s.diagnostics().contacts);
    for (std::size_t i = 0; i < p.size(); ++i)
        EXPECT_LT(norm(sum[i] - p.force[i]), 1e-12 + 1e-9 * norm(p.force[i])) << "slot " << i;
}

TEST(Simulation, RateInsertionDeliversTheRequestedMassAndTheFloorCarriesTheWeight) {
    // 0.02 kg/s for 0.2 s into an empty box: the inserted mass is rate × time to within one particle.
    // Then, once settled, the box walls carry the weight of the bed (Newton's third law: the sum of
    // wall forces equals M g when the bed is at rest).
    const std::string text = R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.04, 0.04, 0.1]
boundary = ["periodic", "periodic", "walls"]
wall_material = "glass"
gravity = [0.0, 0.0, -9.81]
)" + soft_glass + R"([[interactions]]
a = "glass"
b = "glass"
restitution = 0.3
friction = 0.5
[[insertion]]
kind = "rate"
material = "glass"
size = { kind = "monodisperse", radius = 0.002 }
region = { kind = "box", lo = [0.0, 0.0, 0.06], hi = [0.04, 0.04, 0.1] }
mass_rate = 0.02
end_time = 0.2
seed = 4
[time]
rayleigh_fraction = 0.15
end_time = 1.0
)";
    sim::Simulation s(scene::load_case_from_string(text, "rate.toml"), 1);
    EXPECT_EQ(s.particles().size(), 0u);
    s.advance(static_cast<std::uint64_t>(0.25 / s.dt()));
    double mass = 0;
    for (double m : s.particles().mass) mass += m;
    const double m1 = particles::sphere_mass(0.002, 2500.0);
    EXPECT_NEAR(mass, 0.02 * 0.2, m1 * 1.01);
    EXPECT_GT(s.particles().size(), 40u);
    s.advance(static_cast<std::uint64_t>(0.5 / s.dt()));  // settle
    const auto d = s.diagnostics();
    EXPECT_LT(d.kinetic_energy, 1e-3 * mass * 9.81 * 0.01);
    EXPECT_NEAR(d.box_wall_force.z, -mass * 9.81, 0.02 * mass * 9.81);
}

TEST(Simulation, LevelControlledSupplyHoldsTheFillAndMatchesTheDischarge) {
    // insertion.level_mass over a box drained through a corner outlet (level_region = the box, so
    // the fill is the mass present). By the controller's design (sim/insertion.hpp): a batch stops
    // once the fill reaches the target, so it overshoots by less than one particle; between two
    // calls (1 ms) the outlet removes ~0.01 g (Beverloo, 12 mm hole, 3.5 mm beads), far less than
    // the 0.2 g a call may refill, so the fill never falls below the target by more than the
    // particles removed since the last call (one or two). Hence target − 2 m_max ≤ fill ≤
    // target + m_max, and by conservation the mass inserted over any span equals the mass removed
    // to within that band's width. A constant 0.2 kg/s (no level control) would add 0.2 kg/s × t.
    const double target = 0.010;
    sim::Simulation s(scene::load_case_from_string(test_scenes::level_feed_and_drain(1.0, target), "level.toml"), 1);
    const double m_max = particles::sphere_mass(0.002, 2500.0);
    auto present = [&s] {
        double m = 0;
        for (double x : s.particles().mass) m += x;
        return m;
    };
    const std::uint64_t every = static_cast<std::uint64_t>(0.01 / s.dt());
    while (present() < target - m_max && s.time() < 0.2) s.advance(every / 10 + 1);
    ASSERT_GE(present(), target - m_max) << "the supply never brought the box to its target";
    const double removed_a = s.remover().removed_mass(0), present_a = present();
    double lowest = present_a, highest = present_a;
    for (int k = 0; k < 30; ++k) {  // 0.3 s
        s.advance(every);
        lowest = std::min(lowest, present());
        highest = std::max(highest, present());
    }
    RecordProperty("lowest_minus_target", std::to_string(lowest - target));
    RecordProperty("highest_minus_target", std::to_string(highest - target));
    EXPECT_GE(lowest, target - 2 * m_max);
    EXPECT_LE(highest, target + m_max);
    const double removed = s.remover().removed_mass(0) - removed_a;
    const double inserted = present() + s.remover().removed_mass(0) - present_a - removed_a;  // conservation
    EXPECT_GT(removed, 10 * m_max);  // the outlet really drained: otherwise the test shows nothing
    EXPECT_NEAR(inserted, removed, 3 * m_max);
}

TEST(Simulation, LevelTargetAboveWhatTheRegionHoldsIsAnInputError) {
    // The box holds at most 0.64 × 2500 kg/m³ × 4.5e-5 m³ = 0.072 kg.
    try {
        sim::Simulation s(scene::load_case_from_string(test_scenes::level_feed_and_drain(1.0, 0.1), "level.toml"), 1);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "insertion.level_mass");
        EXPECT_NE(std::string(e.what()).find("cannot be reached"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("lower level_mass"), std::string::npos) << e.what();
    }
}

TEST(Simulation, RunawayOverlapStopsTheRunNamingTheParticles) {
    // Two spheres driven into each other far faster than the contact can stop them at this dt:
    // the health check must stop the run and name both particles.
    const auto sc = scene::load_case_from_string(R"(
[domain]
lo = [-0.1, -0.1, -0.1]
hi = [0.1, 0.1, 0.1]
boundary = "open"
gravity = [0.0, 0.0, 0.0]
)" + soft_glass + R"([[interactions]]
a = "glass"
b = "glass"
[[insertion]]
kind = "fill"
method = "lattice"
material = "glass"
size = { kind = "monodisperse", radius = 0.002 }
region = { kind = "box", lo = [-0.0045, -0.0023, -0.0023], hi = [0.0045, 0.0023, 0.0023] }
count = 2
[time]
rayleigh_fraction = 0.1
end_time = 1.0
)",
                                                 "runaway.toml");
    sim::Simulation s(sc, 1);
    ASSERT_EQ(s.particles().size(), 2u);
    auto& p = s.mutable_particles();
    const int left = p.position[0].x < p.position[1].x ? 0 : 1;
    p.velocity[left] = {60.0, 0, 0};
    p.velocity[1 - left] = {-60.0, 0, 0};
    s.invalidate_neighbours();
    try {
        s.advance(200);
        FAIL() << "expected SimulationError";
    } catch (const SimulationError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("runaway overlap"), std::string::npos) << m;
        EXPECT_NE(m.find("particles id"), std::string::npos) << m;
        EXPECT_NE(m.find("step"), std::string::npos) << m;
    }
}

TEST(RunCase, AxialPlaneFluxOfAUniformStreamIsMassTimesVelocityOverLength) {
    // Non-touching particles all moving at v = 0.5 m/s along a periodic x axis of length L: the net
    // mass through any plane per unit time is M v / L, exactly, whatever the plane position.
    const std::string text = R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.05, 0.02, 0.02]
boundary = ["periodic", "periodic", "periodic"]
gravity = [0.0, 0.0, 0.0]
)" + soft_glass + R"([[interactions]]
a = "glass"
b = "glass"
[[insertion]]
kind = "fill"
method = "lattice"
material = "glass"
size = { kind = "monodisperse", radius = 0.001 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.05, 0.02, 0.02] }
count = 300
velocity = [0.5, 0.0, 0.0]
[time]
dt = 1e-5
end_time = 0.4
[output]
timeseries_interval = 0.004
flow_planes = [0.013, 0.049]
)";
    const auto sc = scene::load_case_from_string(text, "stream.toml");
    const auto dir = run_in_fresh_dir(sc, "screwdem_plane_flux_test");
    std::ifstream in(dir / "summary.json");
    const std::string js((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const double M = 300 * particles::sphere_mass(0.001, 2500.0);
    const double expected = M * 0.5 / 0.05;
    // summary.json: "flow_planes": {"plane_0": {..., "mean": {"value": Q, "unit": "kg/s"}, ...}, ...}
    for (const char* plane : {"\"plane_0\": {", "\"plane_1\": {"}) {
        const auto group = js.find(plane);
        ASSERT_NE(group, std::string::npos) << plane << "\n" << js;
        const std::string key = "\"mean\": {\"value\": ";
        const auto at = js.find(key, group);
        ASSERT_NE(at, std::string::npos) << plane << "\n" << js;
        EXPECT_EQ(js.substr(js.find("\"unit\": ", at), 14), "\"unit\": \"kg/s\"");
        const double rate = std::stod(js.substr(at + key.size()));
        // The rate is counted from whole particle crossings over a finite time: within one
        // particle mass over the averaging time.
        EXPECT_NEAR(rate, expected, particles::sphere_mass(0.001, 2500.0) / 0.39 + 1e-12) << plane;
    }
    std::filesystem::remove_all(dir);
}

TEST(RunCase, SummarizeRecomputesTheRunsOwnFeedRateStatistics) {
    // `screwdem summarize` reads run.h5 and case.toml: on a finished run it must reproduce the
    // feed-rate numbers the run wrote into summary.json (same events, same estimators), to the digit.
    const auto sc = scene::load_case_from_string(test_scenes::level_feed_and_drain(0.3), "level.toml");
    const auto dir = run_in_fresh_dir(sc, "screwdem_summarize_test");
    std::ifstream in(dir / "summary.json");
    const std::string js((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto group = js.find("\"feed_rate\": {");
    ASSERT_NE(group, std::string::npos) << js;
    auto value = [&](const std::string& member) {
        const std::string key = "\"" + member + "\": {\"value\": ";
        const auto at = js.find(key, group);
        EXPECT_NE(at, std::string::npos) << member;
        return std::stod(js.substr(at + key.size()));
    };
    const sim::RecomputedFeedRate r = sim::recompute_feed_rate(dir.string());
    ASSERT_GT(r.summary.events, 20);  // the outlet drained: otherwise nothing is compared
    EXPECT_EQ(r.summary.events, static_cast<int>(value("events")));
    EXPECT_DOUBLE_EQ(r.summary.total_mass, value("total_mass"));
    EXPECT_DOUBLE_EQ(r.summary.start_time, value("start_time"));
    EXPECT_DOUBLE_EQ(r.summary.end_time, value("end_time"));
    EXPECT_DOUBLE_EQ(r.summary.mean_rate, value("mean"));
    EXPECT_NE(js.find(std::string("\"steady\": ") + (r.summary.steady ? "true" : "false"), group), std::string::npos);
    std::filesystem::remove_all(dir);
}

TEST(Simulation, RestartWithNothingLeftToRunIsRefusedByName) {
    // A restart whose end_time is not after the checkpoint used to run one step anyway.
    const auto sc = scene::load_case_from_string(bed_case(100, 0.5, "dt = 2e-5"), "bed.toml", {"time.end_time=0.002"});
    const auto dir = run_in_fresh_dir(sc, "screwdem_restart_nothing_left");
    sim::RunOptions again;
    again.threads = 1;
    again.out_dir = (dir / "again").string();
    again.restart_dir = dir.string();
    try {
        std::ostringstream out, err;
        sim::run_case(sc, again, out, err);
        ADD_FAILURE() << "a restart at its end time ran";
    } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "time.end_time");
        EXPECT_NE(std::string(e.what()).find("nothing left to run"), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
}

TEST(Simulation, NeighbourListRebuildsWhenTwoDisplacementsReachTheSkin) {
    // Non-touching particles all moving at v along a periodic x axis, no gravity, no contacts: every
    // particle moves v t since the build, so the Verlet criterion δ1 + δ2 > skin asks for a rebuild
    // every ceil(skin / (2 v dt)) steps (the simulation may skip the exact check only while a bound
    // proves it cannot fire; skipping too much would show here as too few rebuilds).
    const double v = 0.5, dt = 1e-5, skin = 2e-4;
    const std::string text = R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.05, 0.02, 0.02]
boundary = ["periodic", "periodic", "periodic"]
gravity = [0.0, 0.0, 0.0]
)" + soft_glass + R"([[interactions]]
a = "glass"
b = "glass"
[[insertion]]
kind = "fill"
method = "lattice"
material = "glass"
size = { kind = "monodisperse", radius = 0.001 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.05, 0.02, 0.02] }
count = 100
velocity = [0.5, 0.0, 0.0]
[neighbour]
skin = 0.0002
[time]
dt = 1e-5
end_time = 1.0
)";
    sim::Simulation s(scene::load_case_from_string(text, "stream.toml"), 1);
    const std::size_t before = s.rebuild_count();
    const int steps = 1000;
    s.advance(steps);
    // 2 v n dt reaches the skin at n = skin / (2 v dt) = 20 steps; whether n = 20 or 21 fires depends
    // on rounding at equality, so between steps/21 and steps/20 rebuilds.
    const double n_skin = skin / (2 * v * dt);
    const std::size_t rebuilds = s.rebuild_count() - before;
    EXPECT_GE(rebuilds, static_cast<std::size_t>(steps / (n_skin + 1)));
    EXPECT_LE(rebuilds, static_cast<std::size_t>(steps / n_skin));
}
