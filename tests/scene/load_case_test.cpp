// A complete case loads into the expected Scene values; defaults follow scene.hpp; derived values
// (rpm -> rad/s, default truncation of normal sizes, absolute file paths) are right; the resolved
// TOML reloads to the same Scene; the shipped demo cases load.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "screwdem/core/constants.hpp"
#include "screwdem/scene/load_case.hpp"
#include "scene_test_cases.hpp"

namespace screwdem::scene {
namespace {

using test_cases::full_case;
using test_cases::minimal_case;

TEST(LoadCase, FullCaseHasTheWrittenValues) {
    const Scene s = load_case_from_string(full_case, "full.toml");
    EXPECT_EQ(s.title, "full");
    EXPECT_EQ(s.source_file, "full.toml");
    EXPECT_EQ(s.box.lo, Vec3(-0.01, 0.0, 0.0));
    EXPECT_EQ(s.box.hi, Vec3(0.05, 0.04, 0.1));
    EXPECT_EQ(s.box.boundary[0], domain::Boundary::periodic);
    EXPECT_EQ(s.box.boundary[1], domain::Boundary::open);
    EXPECT_EQ(s.box.boundary[2], domain::Boundary::walls);
    EXPECT_EQ(s.wall_material, "steel");
    EXPECT_EQ(s.gravity, Vec3(0.0, -1.5, -9.0));

    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.materials[0].name, "glass");
    EXPECT_EQ(s.materials[0].youngs_modulus, 5e6);
    EXPECT_EQ(s.materials[0].poisson_ratio, 0.25);
    EXPECT_EQ(s.materials[0].density, 2500.0);
    EXPECT_EQ(s.materials[0].where.line, 9);       // the [[materials]] header
    EXPECT_EQ(s.materials[1].poisson_ratio, 0.3);  // default
    EXPECT_EQ(s.materials[1].density, 7800.0);

    EXPECT_EQ(s.contact.normal, NormalModel::hertz);
    EXPECT_EQ(s.contact.tangential_spring, TangentialSpring::rescaled);
    EXPECT_EQ(s.contact.lever_arm, LeverArm::radius);
    EXPECT_TRUE(s.contact.clamp_normal_force);
    EXPECT_FALSE(s.contact.tangential_damping);
    EXPECT_EQ(s.contact.rolling, RollingModel::elastic_plastic_spring_dashpot);
    EXPECT_EQ(s.contact.cohesion, CohesionModel::simplified_jkr);

    ASSERT_EQ(s.interactions.size(), 2u);
    EXPECT_EQ(s.interactions[0].restitution, 0.7);
    EXPECT_EQ(s.interactions[0].friction, 0.0);  // frictionless is allowed
    EXPECT_EQ(s.interactions[0].rolling_friction, 0.05);
    EXPECT_EQ(s.interactions[0].rolling_damping, 0.2);
    EXPECT_EQ(s.interactions[0].cohesion_energy_density, 1e5);
    EXPECT_EQ(s.interactions[1].a, "steel");
    EXPECT_EQ(s.interactions[1].b, "glass");
    EXPECT_EQ(s.interactions[1].restitution, 1.0);
    EXPECT_EQ(s.interactions[1].rolling_damping, 0.3);  // default
    EXPECT_EQ(s.interactions[1].where.line, 38);

    ASSERT_EQ(s.insertions.size(), 2u);
    const InsertionSpec& fill = s.insertions[0];
    EXPECT_EQ(fill.kind, InsertionSpec::Kind::fill);
    EXPECT_EQ(fill.method, InsertionSpec::Method::lattice);
    EXPECT_EQ(fill.size.kind, SizeDistribution::Kind::bidisperse);
    EXPECT_EQ(fill.size.radius, 0.001);
    EXPECT_EQ(fill.size.radius2, 0.0015);
    EXPECT_EQ(fill.size.fraction2, 0.25);
    EXPECT_EQ(fill.region.kind, Region::Kind::box);
    EXPECT_EQ(fill.region.hi, Vec3(0.04, 0.04, 0.05));
    EXPECT_EQ(fill.volume_fraction, 0.3);
    EXPECT_EQ(fill.count, 0u);
    EXPECT_EQ(fill.velocity, Vec3(0.0, 0.0, -0.5));
    EXPECT_EQ(fill.seed, 7u);
    const InsertionSpec& rate = s.insertions[1];
    EXPECT_EQ(rate.kind, InsertionSpec::Kind::rate);
    EXPECT_EQ(rate.method, InsertionSpec::Method::random);
    EXPECT_EQ(rate.mass_rate, 0.02);
    EXPECT_EQ(rate.start_time, 0.1);
    EXPECT_EQ(rate.end_time, 0.3);
    EXPECT_EQ(rate.seed, 1u);
    EXPECT_EQ(rate.size.kind, SizeDistribution::Kind::normal);
    // Default truncation of a normal distribution: mean ± 3 sigma.
    EXPECT_NEAR(rate.size.min_radius, 0.0014, 1e-15);
    EXPECT_NEAR(rate.size.max_radius, 0.0026, 1e-15);
    EXPECT_EQ(rate.region.kind, Region::Kind::cylinder);
    EXPECT_EQ(rate.region.axis_dir, Vec3(0.0, 0.0, 1.0));  // normalised
    EXPECT_EQ(rate.region.inner_radius, 0.002);
    EXPECT_EQ(rate.region.length, 0.03);

    ASSERT_EQ(s.outlets.size(), 1u);
    EXPECT_EQ(s.outlets[0].name, "floor");
    EXPECT_EQ(s.outlets[0].region.hi.z, 0.005);

    ASSERT_EQ(s.meshes.size(), 2u);
    const MeshWallSpec& screw = s.meshes[0];
    EXPECT_EQ(screw.generator, "screw");
    EXPECT_TRUE(screw.file.empty());
    ASSERT_EQ(screw.generator_parameters.size(), 3u);  // sorted by key
    EXPECT_EQ(screw.generator_parameters[0], std::make_pair(std::string("outer_radius"), std::string("0.02")));
    EXPECT_EQ(screw.generator_parameters[1], std::make_pair(std::string("pitch"), std::string("0.1")));
    EXPECT_EQ(screw.generator_parameters[2], std::make_pair(std::string("turns"), std::string("3")));
    EXPECT_EQ(screw.motion, MeshWallSpec::Motion::rotate);
    EXPECT_EQ(screw.axis_point, Vec3(0.0, 0.02, 0.03));
    EXPECT_NEAR(screw.angular_velocity, 2.0 * pi, 1e-12);  // 60 rpm = 1 rev/s = 2π rad/s
    EXPECT_EQ(screw.start_time, 0.05);
    EXPECT_EQ(s.meshes[1].name, "mesh1");
    EXPECT_EQ(s.meshes[1].motion, MeshWallSpec::Motion::translate);
    EXPECT_EQ(s.meshes[1].velocity, Vec3(0.0, 0.0, 0.01));

    EXPECT_EQ(s.time.dt, 2e-6);
    EXPECT_EQ(s.time.end_time, 0.4);
    EXPECT_EQ(s.time.max_impact_speed, 2.5);
    EXPECT_EQ(s.neighbour.skin, 0.0003);
    EXPECT_EQ(s.neighbour.sort_every, 500u);
    EXPECT_EQ(s.output.snapshot_interval, 0.01);
    EXPECT_EQ(s.output.timeseries_interval, 0.001);
    EXPECT_EQ(s.output.checkpoint_interval, 0.1);
    EXPECT_EQ(s.output.log_interval, 10.0);
}

TEST(LoadCase, MinimalCaseTakesTheDocumentedDefaults) {
    const Scene s = load_case_from_string(minimal_case, "min.toml");
    const Scene defaults;  // scene.hpp is the reference for defaults
    EXPECT_EQ(s.box.boundary, defaults.box.boundary);
    EXPECT_EQ(s.wall_material, "glass");  // the only material
    EXPECT_EQ(s.gravity, Vec3(0, 0, -9.81));
    EXPECT_EQ(s.materials[0].poisson_ratio, 0.3);
    EXPECT_EQ(s.interactions[0].restitution, 0.5);
    EXPECT_EQ(s.interactions[0].friction, 0.5);
    EXPECT_EQ(s.interactions[0].tangential_stiffness_ratio, 2.0 / 7.0);
    EXPECT_EQ(s.contact.normal, NormalModel::hertz);
    EXPECT_EQ(s.contact.lever_arm, LeverArm::radius_minus_half_overlap);
    EXPECT_TRUE(s.contact.tangential_damping);
    EXPECT_EQ(s.insertions[0].size.kind, SizeDistribution::Kind::monodisperse);
    EXPECT_EQ(s.insertions[0].region.kind, Region::Kind::box);
    EXPECT_EQ(s.insertions[0].count, 100u);
    EXPECT_EQ(s.time.dt, 0.0);
    EXPECT_EQ(s.time.rayleigh_fraction, 0.1);
    EXPECT_EQ(s.time.max_impact_speed, 1.0);
    EXPECT_EQ(s.neighbour.skin, 0.0);
    EXPECT_EQ(s.neighbour.sort_every, 1000u);
    EXPECT_EQ(s.output.snapshot_interval, 0.0);
}

TEST(LoadCase, LognormalDefaultsTruncateAtThreeSigmaOfLogRadius) {
    std::string text = minimal_case;
    text.replace(text.find("{ radius = 0.002 }"), 18, "{ kind = \"lognormal\", mean_radius = 0.002, sigma = 0.1 }");
    const SizeDistribution d = load_case_from_string(text, "ln.toml").insertions[0].size;
    EXPECT_NEAR(d.min_radius, 0.002 * std::exp(-0.3), 1e-15);
    EXPECT_NEAR(d.max_radius, 0.002 * std::exp(0.3), 1e-15);
}

TEST(LoadCase, RelativeFilesResolveAgainstTheCaseDirectory) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / "screwdem_scene_test_files";
    fs::create_directories(dir / "geo");
    std::ofstream(dir / "geo" / "wall.stl") << "solid x\nendsolid x\n";
    std::ofstream(dir / "beads.csv") << "x,y,z,r\n";
    std::string text = minimal_case;
    text +=
        "[[mesh]]\nfile = \"geo/wall.stl\"\nmaterial = \"glass\"\n"
        "[[import]]\nfile = \"beads.csv\"\nmaterial = \"glass\"\n";
    const fs::path case_path = dir / "case.toml";
    std::ofstream(case_path) << text;
    const Scene s = load_case(case_path.string());
    EXPECT_EQ(s.meshes[0].file, fs::absolute(dir / "geo" / "wall.stl").lexically_normal().string());
    EXPECT_EQ(s.imports[0].file, fs::absolute(dir / "beads.csv").lexically_normal().string());
    EXPECT_EQ(s.imports[0].format, "auto");
    // The resolved text holds the absolute paths, so it loads from anywhere.
    const Scene again = load_case_from_string(s.resolved_toml, "/nowhere/case.toml");
    EXPECT_EQ(again.meshes[0].file, s.meshes[0].file);
    EXPECT_EQ(again.imports[0].file, s.imports[0].file);
    fs::remove_all(dir);
}

TEST(LoadCase, DemoCasesLoad) {
    const std::string dir = std::string(SCREWDEM_SOURCE_DIR) + "/cases/";
    const Scene settle = load_case(dir + "demo_settle.toml");
    ASSERT_EQ(settle.insertions.size(), 1u);
    EXPECT_EQ(settle.insertions[0].count, 2000u);
    EXPECT_EQ(settle.insertions[0].size.radius, 0.002);  // d = 4 mm
    EXPECT_EQ(settle.materials[0].youngs_modulus, 5e6);
    EXPECT_EQ(settle.interactions[0].restitution, 0.5);
    EXPECT_EQ(settle.interactions[0].friction, 0.5);
    EXPECT_TRUE(settle.box.periodic(0) && settle.box.periodic(1) && !settle.box.periodic(2));
    EXPECT_EQ(settle.time.end_time, 0.5);
    if (std::filesystem::exists(dir + "demo_discharge.toml")) {
        const Scene discharge = load_case(dir + "demo_discharge.toml");
        EXPECT_FALSE(discharge.outlets.empty());
    }
}

}  // namespace
}  // namespace screwdem::scene
