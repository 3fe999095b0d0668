// Watching a run never changes it, and a restart continues it exactly (docs/output.md,
// "Reproducibility"). Every comparison is against a reference run that was never sampled, never
// looked at and never checkpointed, bit for bit:
//  - sampling (energies, contact records), looking (particles(), diagnostics()) and checkpoints at
//    random steps leave the trajectory unchanged;
//  - a checkpoint taken at any of 20 random steps, written to disk, read back and restored in a new
//    simulation continues to the reference's final state;
//  - the set-up force evaluation and re-evaluations do not advance the tangential history
//    (analytic step-0 force of a sheared pair: tangential damping only, no spring increment).
// Scenes: a frictional bed (the batched Hertz–Mindlin kernel), the same with rolling resistance
// (the composed law), a screw spinning up in a closed barrel (mesh contacts), a rate insertion
// draining into an outlet (slots change), the same with a level-controlled supply, and the bed on
// two threads.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "screwdem/io/checkpoint.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/simulation.hpp"
#include "test_scenes.hpp"

using namespace screwdem;
using test_scenes::feed_and_drain;
using test_scenes::soft_glass;

namespace {

/// A frictional bed falling onto the floor of a box, periodic in x. `extra` goes into the
/// glass–glass interaction (e.g. rolling resistance).
std::string bed(int count, const std::string& extra = "", const std::string& contact = "", double min_radius = 0.0015,
                double max_radius = 0.0025) {
    return R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.04, 0.03, 0.05]
boundary = ["periodic", "walls", "walls"]
wall_material = "glass"
gravity = [0.0, 0.0, -9.81]
)" + soft_glass +
           contact + R"([[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.5
)" + extra +
           R"([[insertion]]
kind = "fill"
material = "glass"
size = { kind = "uniform", min_radius = )" +
           std::to_string(min_radius) + ", max_radius = " + std::to_string(max_radius) + R"( }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.04, 0.03, 0.05] }
count = )" +
           std::to_string(count) + R"(
seed = 3
[time]
rayleigh_fraction = 0.2
end_time = 1.0
)";
}

scene::Scene screw_spinning_up() {
    // Spin-up inside the test window: the angle is quadratic in time while the lists are rebuilt.
    return scene::load_case(std::string(SCREWDEM_SOURCE_DIR) + "/cases/screw_closed_barrel.toml",
                            {"mesh.1.start_time=0.1", "mesh.1.spin_up_time=0.05", "insertion.0.count=250"});
}

using State = std::map<std::uint64_t, std::array<Vec3, 3>>;

State state_by_id(const sim::Simulation& s) {
    State m;
    const auto& p = s.particles();
    for (std::size_t i = 0; i < p.size(); ++i) m[p.id[i]] = {p.position[i], p.velocity[i], p.angular_velocity[i]};
    return m;
}

/// Particles whose position, velocity or angular velocity differ in any bit (or that exist in one
/// state only).
std::size_t differing(const State& a, const State& b) {
    std::size_t n = 0;
    for (const auto& [id, st] : a) {
        auto it = b.find(id);
        if (it == b.end()) {
            ++n;
            continue;
        }
        for (int q = 0; q < 3; ++q)
            if (std::memcmp(&st[q], &it->second[q], sizeof(Vec3)) != 0) {
                ++n;
                break;
            }
    }
    for (const auto& [id, st] : b) n += a.count(id) == 0;
    return n;
}

/// 20 distinct random steps in [1, n).
std::vector<std::uint64_t> random_steps(std::uint64_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::uint64_t> pick(1, n - 1);
    std::vector<std::uint64_t> k;
    while (k.size() < 20) {
        const auto s = pick(rng);
        if (std::find(k.begin(), k.end(), s) == k.end()) k.push_back(s);
    }
    std::sort(k.begin(), k.end());
    return k;
}

struct Scenario {
    std::string name;
    scene::Scene scene;
    int threads = 1;
    std::uint64_t landing = 0;  ///< steps from the fill to the landed start state
    std::uint64_t steps = 0;    ///< steps compared
    io::Checkpoint start;       ///< the landed state (checkpoints are exact: see the restart test)
};

std::vector<Scenario> scenarios() {
    std::vector<Scenario> v;
    v.push_back(
        {"frictional bed (batched Hertz-Mindlin)", scene::load_case_from_string(bed(300), "bed.toml"), 1, 2500, 800, {}});
    v.push_back({"bed with rolling resistance (composed law)",
                 scene::load_case_from_string(bed(300, "rolling_friction = 0.1\n", "[contact]\nrolling = \"epsd\"\n"),
                                              "rolling.toml"),
                 1,
                 2500,
                 800,
                 {}});
    // Lands during the first 0.1 s; the screw starts at 0.1 s and spins up over the compared steps.
    v.push_back({"screw spinning up in a closed barrel", screw_spinning_up(), 1, 1750, 700, {}});
    v.push_back(
        {"rate insertion into an outlet", scene::load_case_from_string(feed_and_drain(), "drain.toml"), 1, 2000, 1000, {}});
    // The level controller decides from the state alone, so watching and restarts leave it unchanged.
    v.push_back({"level-controlled supply into an outlet",
                 scene::load_case_from_string(test_scenes::level_feed_and_drain(), "level.toml"),
                 1,
                 2000,
                 1000,
                 {}});
    v.push_back({"frictional bed on two threads",
                 scene::load_case_from_string(bed(700, "", "", 0.001, 0.0015), "bed2.toml"),
                 2,
                 3000,
                 500,
                 {}});
    for (auto& c : v) {
        sim::Simulation s(c.scene, c.threads);
        s.advance(c.landing);
        c.start = s.checkpoint();
    }
    return v;
}

/// A simulation of scenario c at its landed start state.
std::unique_ptr<sim::Simulation> at_start(const Scenario& c) {
    auto s = std::make_unique<sim::Simulation>(c.scene, c.threads, c.start);
    s->restore(c.start);
    return s;
}

const std::vector<Scenario>& all_scenarios() {
    static const std::vector<Scenario> v = scenarios();
    return v;
}

}  // namespace

TEST(Reproducibility, WatchingNeverChangesTheTrajectory) {
    for (const Scenario& c : all_scenarios()) {
        SCOPED_TRACE(c.name);
        auto reference = at_start(c);
        reference->advance(c.steps);

        // Sampling steps of every kind, looks at the state and checkpoints, at random steps.
        auto watched = at_start(c);
        const std::uint64_t first = watched->step_count();
        const auto when = random_steps(c.steps, 11);
        std::size_t k = 0, checkpoints = 0, recorded = 0;
        for (std::uint64_t step = 0; step < c.steps; ++step) {
            const bool event = k < when.size() && when[k] == step;
            if (event) {
                switch (k % 4) {
                    case 0: watched->request_energy(); break;
                    case 1: watched->request_contacts(); break;
                    case 2:
                        (void)watched->diagnostics();
                        (void)watched->particles();
                        break;
                    default:
                        (void)watched->checkpoint();
                        ++checkpoints;
                        break;
                }
            }
            watched->step();
            if (event && k % 4 == 1) recorded += watched->recorded_contacts().size();
            if (event) ++k;
        }
        EXPECT_EQ(watched->step_count(), first + c.steps);
        EXPECT_EQ(differing(state_by_id(*reference), state_by_id(*watched)), 0u);
        EXPECT_GT(checkpoints, 3u);
        // The run must have had contacts, or it proves nothing.
        EXPECT_GT(recorded, 100u);
        EXPECT_GT(reference->diagnostics().contacts, 100u);
    }
}

TEST(Reproducibility, RestartAtTwentyRandomStepsContinuesBitForBit) {
    // Per process: other builds' test runs on the same machine must not overwrite these files.
    const auto dir = std::filesystem::temp_directory_path() /
                     ("screwdem_reproducibility_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    for (const Scenario& c : all_scenarios()) {
        SCOPED_TRACE(c.name);
        auto reference = at_start(c);  // never checkpointed after the start
        const std::uint64_t first = reference->step_count(), last = first + c.steps;
        reference->advance(c.steps);
        const State final_state = state_by_id(*reference);

        // One run that stops at each random step to write a checkpoint, as a run with a
        // checkpoint schedule does (a killed run restarts from the newest of them).
        const auto when = random_steps(c.steps, 23);
        auto writer = at_start(c);
        std::vector<std::string> files;
        for (const std::uint64_t s : when) {
            writer->advance(first + s - writer->step_count());
            files.push_back((dir / ("step" + std::to_string(s) + ".ckpt")).string());
            io::write_checkpoint(files.back(), writer->checkpoint());
        }
        std::size_t bad = 0;
        for (std::size_t q = 0; q < files.size(); ++q) {
            io::Checkpoint ck = io::read_checkpoint(files[q]);
            sim::Simulation restarted(c.scene, c.threads, ck);
            restarted.restore(std::move(ck));
            ASSERT_EQ(restarted.step_count(), first + when[q]);
            restarted.advance(last - restarted.step_count());
            const std::size_t d = differing(final_state, state_by_id(restarted));
            EXPECT_EQ(d, 0u) << "restart from step " << first + when[q] << ": " << d << " particles differ";
            bad += d > 0;
            EXPECT_EQ(restarted.rebuild_count(), reference->rebuild_count()) << "from step " << first + when[q];
            EXPECT_EQ(restarted.inserted_count(), reference->inserted_count());
            EXPECT_EQ(restarted.remover().removed_count(), reference->remover().removed_count());
        }
        EXPECT_EQ(bad, 0u);
        // The writer itself went on as the reference did.
        writer->advance(last - writer->step_count());
        EXPECT_EQ(differing(final_state, state_by_id(*writer)), 0u);
        EXPECT_GT(reference->diagnostics().contacts, 100u);
    }
    std::filesystem::remove_all(dir);
}

TEST(Reproducibility, SetUpAndReEvaluationDoNotAdvanceTheTangentialHistory) {
    // Two beads of radius R overlapping by δ along z, the upper one sliding along x at v: at set-up
    // the tangential history is zero, so the tangential force is the damping force alone,
    // F_t = -γ_t v with γ_t = 2 sqrt(5/6) β sqrt(S_t m*), S_t = 8 G* sqrt(R* δ),
    // β = -ln e / sqrt(ln² e + π²) (LIGGGHTS hertz/tangential history, Tsuji et al. 1992). A set-up
    // that advanced the history by v dt adds -S_t v dt.
    const double R = 0.002, delta = 2e-5, v = 0.05, E = 5e6, nu = 0.3, rho = 2500.0, e = 0.5;
    const auto dir = std::filesystem::temp_directory_path() / "screwdem_setup_history_test";
    std::filesystem::create_directories(dir);
    const auto csv = dir / "pair.csv";
    {
        std::ofstream f(csv);
        f << "id,x,y,z,vx,vy,vz,radius\n";
        f.precision(17);
        f << "1,0.01,0.01,0.01,0,0,0," << R << "\n";
        f << "2,0.01,0.01," << 0.01 + 2 * R - delta << "," << v << ",0,0," << R << "\n";
    }
    const std::string text = R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.02, 0.02, 0.02]
boundary = "open"
gravity = [0.0, 0.0, 0.0]
)" + soft_glass + R"([[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.5
[[import]]
file = "pair.csv"
material = "glass"
[time]
rayleigh_fraction = 0.2
end_time = 1.0
)";
    const auto sc = scene::load_case_from_string(text, (dir / "pair.toml").string());
    sim::Simulation s(sc, 1);

    const double pi = std::acos(-1.0);
    const double g = E / (2 * (1 + nu));
    const double G_star = g / (2 * (2 - nu));  // 1/G* = (2-ν_i)/G_i + (2-ν_j)/G_j, equal beads
    const double r_eff = R / 2, m = rho * 4.0 / 3.0 * pi * R * R * R, m_eff = m / 2;
    const double S_t = 8 * G_star * std::sqrt(r_eff * delta);
    const double beta = -std::log(e) / std::sqrt(std::log(e) * std::log(e) + pi * pi);
    const double gamma_t = 2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(S_t * m_eff);
    const double expected = gamma_t * v;  // on bead 1 (below), along +x: bead 2 drags it

    auto tangential_force_on_lower = [&](const sim::Simulation& sim) {
        const auto& p = sim.particles();
        for (std::size_t i = 0; i < p.size(); ++i)
            if (p.id[i] == 1) return p.force[i].x;
        return std::nan("");
    };
    EXPECT_NEAR(tangential_force_on_lower(s), expected, 1e-12 * std::fabs(expected))
        << "spring increment at set-up would add " << S_t * v * s.dt();
    ASSERT_GT(S_t * v * s.dt(), 1e-3 * expected) << "the test could not tell the two apart";
    // The history is still zero after the set-up ...
    const io::Checkpoint c0 = s.checkpoint();
    ASSERT_EQ(c0.pair_history.values_per_record, 3u);
    for (double h : c0.pair_history.values) EXPECT_EQ(h, 0.0);
    // ... and after some steps, a re-evaluation leaves it exactly as it was.
    s.advance(5);
    const io::Checkpoint c1 = s.checkpoint();
    double norm_h = 0.0;
    for (double h : c1.pair_history.values) norm_h += h * h;
    EXPECT_GT(norm_h, 0.0);
    s.invalidate_neighbours();
    const io::Checkpoint c2 = s.checkpoint();
    ASSERT_EQ(c1.pair_history.values.size(), c2.pair_history.values.size());
    for (std::size_t k = 0; k < c1.pair_history.values.size(); ++k)
        EXPECT_EQ(c1.pair_history.values[k], c2.pair_history.values[k]) << k;
    std::filesystem::remove_all(dir);
}
