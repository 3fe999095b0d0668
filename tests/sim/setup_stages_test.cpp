// The set-up stages of a Simulation (src/sim/setup_stages.hpp), one at a time, each against what
// the test derives by itself: the imported particles' masses, the radii that set the skin, the
// time step against the Rayleigh and Hertz formulas, the walls keeping particles out of a closed
// mesh, a fill without overlaps, the thread and insertion cadence, and the step-0 Hertz force.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "../../src/sim/contact_inputs.hpp"
#include "../../src/sim/dynamics.hpp"
#include "../../src/sim/setup_stages.hpp"
#include "../../src/sim/sim_state.hpp"
#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/scene/load_case.hpp"
#include "test_scenes.hpp"

using namespace screwdem;

namespace {

const double E = 5e6, nu = 0.3, rho = 2500.0;  // the soft glass of the LIGGGHTS reference cases

std::string case_text(const std::string& domain, const std::string& body, const std::string& time) {
    return domain + test_scenes::soft_glass_with_friction("0.0") + body + "[time]\n" + time + "end_time = 0.01\n";
}

const std::string open_box =
    "[domain]\nlo = [0.0, 0.0, 0.0]\nhi = [0.05, 0.05, 0.05]\nboundary = \"open\"\n"
    "gravity = [0.0, 0.0, 0.0]\n";

std::filesystem::path scratch(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / "screwdem_setup_stages_test";
    std::filesystem::create_directories(dir);
    return dir / name;
}

/// A case whose only particles come from a CSV file of (x, y, z, radius) rows.
std::string import_case(const std::vector<std::array<double, 4>>& rows, const std::string& time = "dt = 1e-6\n") {
    const auto path = scratch("beads.csv");
    std::ofstream f(path);
    f.precision(17);
    f << "x,y,z,radius,vx,vy,vz,wx,wy,wz\n";
    for (const auto& r : rows) f << r[0] << "," << r[1] << "," << r[2] << "," << r[3] << ",0,0,0,0,0,0\n";
    return case_text(open_box, "[[import]]\nfile = \"" + path.string() + "\"\nmaterial = \"glass\"\n", time);
}

/// The state after the scene stage, ready for the stages after it.
std::unique_ptr<sim::SimState> state_of(const std::string& text) {
    auto s = std::make_unique<sim::SimState>();
    sim::scene_stage(*s, scene::load_case_from_string(text, scratch("case.toml").string()));
    return s;
}

/// The state with every stage up to (not including) the first build run.
std::unique_ptr<sim::SimState> state_before_build(const std::string& text) {
    auto s = state_of(text);
    sim::import_stage(*s);
    sim::radii_stage(*s, nullptr);
    s->scales = sim::time_step_stage(s->scene, s->table, s->setup_min_radius, -1);
    s->params = sim::law_params_of(s->scene.contact, s->dt());
    sim::walls_stage(*s, false);
    sim::insertion_stage(*s, false);
    sim::threads_stage(*s, 1, s->store.size());
    return s;
}

/// A closed unit cube [lo, lo + a]^3 as an OFF file (normals outward).
std::string cube_off(double lo, double a) {
    const auto path = scratch("cube.off");
    std::ofstream f(path);
    f.precision(17);
    f << "OFF\n8 12 0\n";
    for (int k = 0; k < 8; ++k)
        f << lo + a * (k & 1) << " " << lo + a * ((k >> 1) & 1) << " " << lo + a * ((k >> 2) & 1) << "\n";
    const int tri[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (const auto& t : tri) f << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
    return path.string();
}

}  // namespace

TEST(SetupStages, ImportStageTakesEveryParticleWithItsSphereMass) {
    const double r = 0.002;
    auto s = state_of(import_case({{{0.01, 0.01, 0.01, r}}, {{0.03, 0.02, 0.01, 1.5 * r}}}));
    sim::import_stage(*s);
    ASSERT_EQ(s->store.size(), 2u);
    EXPECT_EQ(s->inserted, 2u);
    EXPECT_EQ(s->next_id, 3u);
    EXPECT_DOUBLE_EQ(s->store.position[1].x, 0.03);
    EXPECT_NEAR(s->store.mass[0], 4.0 / 3.0 * pi * r * r * r * rho, 1e-12 * s->store.mass[0]);
    EXPECT_NEAR(s->store.mass[1], 4.0 / 3.0 * pi * std::pow(1.5 * r, 3) * rho, 1e-12 * s->store.mass[1]);
    auto outside = state_of(import_case({{{0.01, 0.01, 0.06, r}}}));
    try {
        sim::import_stage(*outside);
        FAIL() << "a particle outside the domain was imported";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("outside the domain"), std::string::npos) << e.what();
    }
}

TEST(SetupStages, RadiiStageTakesParticlesAndSizeDistributionsAndSetsTheSkin) {
    // One imported bead of 2 mm and a uniform fill of 1..3 mm (number mean 2 mm): r_min = 1 mm,
    // r_max = 3 mm, the mean of the two sources (2 + 2) / 2 mm, the skin 0.2 x the mean radius.
    auto s = state_of(import_case({{{0.01, 0.01, 0.01, 0.002}}}) +
                      "[[insertion]]\nkind = \"fill\"\nmaterial = \"glass\"\n"
                      "size = { kind = \"uniform\", min_radius = 0.001, max_radius = 0.003 }\n"
                      "region = { kind = \"box\", lo = [0.0, 0.0, 0.02], hi = [0.05, 0.05, 0.05] }\ncount = 5\n");
    sim::import_stage(*s);
    sim::radii_stage(*s, nullptr);
    EXPECT_DOUBLE_EQ(s->setup_min_radius, 0.001);
    EXPECT_DOUBLE_EQ(s->setup_max_radius, 0.003);
    EXPECT_DOUBLE_EQ(s->setup_mean_radius, 0.002);
    EXPECT_DOUBLE_EQ(s->skin, 0.2 * 0.002);
    // The scene refuses a case without particles; the stage does too, should one reach it.
    auto empty = state_of(import_case({{{0.01, 0.01, 0.01, 0.002}}}));
    empty->scene.imports.clear();
    EXPECT_THROW(sim::radii_stage(*empty, nullptr), InputError);
}

TEST(SetupStages, TimeStepStageFollowsTheRayleighAndHertzFormulas) {
    const double r = 0.002, fraction = 0.15, v = 1.0;
    auto s = state_of(import_case({{{0.01, 0.01, 0.01, r}}},
                                  "rayleigh_fraction = " + std::to_string(fraction) + "\nmax_impact_speed = 1.0\n"));
    // Li et al. 2005: t_R = π R sqrt(ρ / G) / (0.1631 ν + 0.8766), G = E / (2 (1 + ν)).
    const double G = E / (2.0 * (1.0 + nu));
    const double t_R = pi * r * std::sqrt(rho / G) / (0.1631 * nu + 0.8766);
    // Johnson 1985 §11.4: t_c = 2.868 (m*² / (R* E*² v))^(1/5), m* = m/2, R* = R/2, E* = E / (2 (1 - ν²)).
    const double m = 4.0 / 3.0 * pi * r * r * r * rho, E_eff = E / (2.0 * (1.0 - nu * nu));
    const double t_c = 2.8682 * std::pow(0.25 * m * m / (0.5 * r * E_eff * E_eff * v), 0.2);
    const sim::TimeScales ts = sim::time_step_stage(s->scene, s->table, r, -1);
    EXPECT_NEAR(ts.rayleigh_time, t_R, 1e-12 * t_R);
    EXPECT_NEAR(ts.contact_time, t_c, 1e-4 * t_c);
    EXPECT_NEAR(ts.dt, fraction * t_R, 1e-12 * t_R);
    EXPECT_NEAR(ts.stability_limit, std::min(0.2 * t_c, 0.5 * t_R), 1e-4 * t_c);
    // A dt above the limit is refused, naming the key.
    auto big = state_of(import_case({{{0.01, 0.01, 0.01, r}}}, "dt = " + std::to_string(0.6 * t_R) + "\n"));
    try {
        sim::time_step_stage(big->scene, big->table, r, -1);
        FAIL() << "dt = 0.6 t_R was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("time.dt"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("stability limit"), std::string::npos) << e.what();
    }
}

TEST(SetupStages, WallsStageKeepsParticlesOutOfAClosedMesh) {
    // A closed cube [0.01, 0.03]^3 and a rate insertion: the walls stage reads the mesh and its
    // inside test; a sphere inside it, or one touching its faces, is not clear; one apart is.
    const std::string mesh = "[[mesh]]\nname = \"cube\"\nfile = \"" + cube_off(0.01, 0.02) + "\"\nmaterial = \"glass\"\n";
    const std::string rate =
        "[[insertion]]\nkind = \"rate\"\nmaterial = \"glass\"\n"
        "size = { kind = \"monodisperse\", radius = 0.001 }\nmass_rate = 0.01\n";
    auto s = state_of(
        case_text(open_box, mesh + rate + "region = { kind = \"box\", lo = [0.035, 0.0, 0.0], hi = [0.05, 0.05, 0.05] }\n",
                  "dt = 1e-6\n"));
    sim::radii_stage(*s, nullptr);
    sim::walls_stage(*s, false);
    ASSERT_EQ(s->meshes.size(), 1u);
    ASSERT_EQ(s->mesh_solids.size(), 1u);
    ASSERT_TRUE(s->mesh_solids[0].has_value());
    EXPECT_FALSE(sim::clear_of_meshes(*s, {0.02, 0.02, 0.02}, 0.001));    // centre inside, far from faces
    EXPECT_FALSE(sim::clear_of_meshes(*s, {0.0305, 0.02, 0.02}, 0.001));  // outside, touching a face
    EXPECT_TRUE(sim::clear_of_meshes(*s, {0.0315, 0.02, 0.02}, 0.001));   // 0.5 mm from the face
    EXPECT_TRUE(sim::clear_of_meshes(*s, {0.04, 0.04, 0.04}, 0.001));
    // A rate region inside the solid can place no particle: the insertion stage refuses it.
    auto inside = state_of(
        case_text(open_box,
                  mesh + rate + "region = { kind = \"box\", lo = [0.015, 0.015, 0.015], hi = [0.025, 0.025, 0.025] }\n",
                  "dt = 1e-6\n"));
    sim::radii_stage(*inside, nullptr);
    sim::walls_stage(*inside, false);
    try {
        sim::insertion_stage(*inside, false);
        FAIL() << "a rate region inside a closed mesh was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("insertion.region"), std::string::npos) << e.what();
    }
}

TEST(SetupStages, InsertionStageFillsWithoutOverlapAndRefusesAnUnreachableLevel) {
    const std::string fill =
        "[[insertion]]\nkind = \"fill\"\nmaterial = \"glass\"\n"
        "size = { kind = \"monodisperse\", radius = 0.002 }\n"
        "region = { kind = \"box\", lo = [0.0, 0.0, 0.0], hi = [0.05, 0.05, 0.02] }\ncount = 60\nseed = 3\n";
    auto s = state_of(case_text(open_box, fill, "dt = 1e-6\n"));
    sim::radii_stage(*s, nullptr);
    sim::walls_stage(*s, false);
    sim::insertion_stage(*s, false);
    ASSERT_EQ(s->store.size(), 60u);
    EXPECT_EQ(s->inserted, 60u);
    for (std::size_t i = 0; i < s->store.size(); ++i) {
        const Vec3& x = s->store.position[i];
        EXPECT_TRUE(x.x >= 0.002 && x.x <= 0.048 && x.y >= 0.002 && x.y <= 0.048 && x.z >= 0.002 && x.z <= 0.018)
            << "particle " << i << " not inside the region";
        for (std::size_t j = 0; j < i; ++j) EXPECT_GE(norm(x - s->store.position[j]), 0.004 * (1 - 1e-12));
    }
    // level_mass above what random close packing (0.64) of level_region can hold: 0.64 ρ V.
    const double capacity = 0.64 * rho * 0.05 * 0.05 * 0.01;
    auto level = state_of(
        case_text(open_box,
                  "[[insertion]]\nkind = \"rate\"\nmaterial = \"glass\"\nsize = { kind = \"monodisperse\", radius = 0.002 }\n"
                  "region = { kind = \"box\", lo = [0.0, 0.0, 0.03], hi = [0.05, 0.05, 0.05] }\nmass_rate = 0.1\n"
                  "level_mass = " +
                      std::to_string(1.01 * capacity) +
                      "\n"
                      "level_region = { kind = \"box\", lo = [0.0, 0.0, 0.0], hi = [0.05, 0.05, 0.01] }\n",
                  "dt = 1e-6\n"));
    sim::radii_stage(*level, nullptr);
    sim::walls_stage(*level, false);
    try {
        sim::insertion_stage(*level, false);
        FAIL() << "an unreachable level_mass was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("insertion.level_mass"), std::string::npos) << e.what();
    }
}

TEST(SetupStages, ThreadsStageSetsTheInsertionCadenceAndTheOutlets) {
    auto s = state_of(
        import_case({{{0.01, 0.01, 0.01, 0.002}}}, "dt = 3e-6\n") +
        "[[outlet]]\nname = \"hole\"\nregion = { kind = \"box\", lo = [0.0, 0.0, 0.0], hi = [0.01, 0.01, 0.005] }\n");
    s->scales.dt = 3e-6;
    sim::threads_stage(*s, 0, 1);
    EXPECT_EQ(s->insert_every, 333u);  // every ~1 ms: floor(1e-3 / 3e-6)
    EXPECT_EQ(s->threads, 1);          // a single particle runs serially
    EXPECT_EQ(s->remover.outlets().size(), 1u);
}

TEST(SetupStages, FirstBuildStageGivesTheHertzForceOfAnOverlapAtRest) {
    // Two beads of R = 2 mm overlapping by δ = 20 µm, at rest: the step-0 force is Hertz's
    // F = 4/3 E* sqrt(R*) δ^(3/2) (Johnson 1985 eq. 4.23), R* = R/2, E* = E / (2 (1 - ν²)); no damping
    // without a relative velocity. The pair is in the list, the particles unmoved.
    const double R = 0.002, delta = 2e-5;
    auto s = state_before_build(import_case({{{0.02, 0.02, 0.02, R}}, {{0.02 + 2 * R - delta, 0.02, 0.02, R}}}));
    sim::first_build_stage(*s, false);
    const double E_eff = E / (2.0 * (1.0 - nu * nu));
    const double F = 4.0 / 3.0 * E_eff * std::sqrt(0.5 * R) * std::pow(delta, 1.5);
    ASSERT_EQ(s->store.size(), 2u);
    const std::size_t a = s->store.position[0].x < s->store.position[1].x ? 0 : 1, b = 1 - a;
    EXPECT_NEAR(s->store.force[a].x, -F, 1e-9 * F);
    EXPECT_NEAR(s->store.force[b].x, F, 1e-9 * F);
    EXPECT_EQ(s->list.partner.size(), 1u);
    EXPECT_EQ(s->last_stats.contacts, 1u);
    EXPECT_NEAR(s->last_stats.max_overlap_ratio, delta / R, 1e-9);
}
