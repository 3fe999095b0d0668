// `--set key.path=value` overrides: they change the values they name (scalars, array entries by
// index, whole arrays, bare strings, inline tables), are validated like the file, and every
// problem in them is reported against the `--set`, not the file.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "screwdem/scene/load_case.hpp"
#include "scene_test_cases.hpp"

namespace screwdem::scene {
namespace {

using test_cases::full_case;
using test_cases::minimal_case;

Scene load(const std::vector<std::string>& overrides) {
    return load_case_from_string(full_case, "full.toml", overrides);
}

TEST(Overrides, ChangeTheValuesTheyName) {
    const Scene s = load({"time.end_time=2.5", "insertion.0.seed=42", "materials.1.density=2500",
                          "interactions.0.friction = 0.25", "contact.normal=linear", "interactions.0.normal_stiffness=1e4",
                          "interactions.1.normal_stiffness=2e4", "domain.gravity=[0, 0, -1]", "title=My run",
                          "mesh.0.rpm=30", "insertion.1.size.sigma=0.0001", "domain.lo.0=-0.02"});
    EXPECT_EQ(s.time.end_time, 2.5);
    EXPECT_EQ(s.insertions[0].seed, 42u);
    EXPECT_EQ(s.materials[1].density, 2500.0);
    EXPECT_EQ(s.interactions[0].friction, 0.25);
    EXPECT_EQ(s.contact.normal, NormalModel::linear);
    EXPECT_EQ(s.interactions[0].normal_stiffness, 1e4);
    EXPECT_EQ(s.interactions[1].normal_stiffness, 2e4);
    EXPECT_EQ(s.gravity, Vec3(0, 0, -1));
    EXPECT_EQ(s.title, "My run");                                         // bare string
    EXPECT_NEAR(s.meshes[0].angular_velocity, 3.141592653589793, 1e-12);  // 30 rpm = π rad/s
    EXPECT_NEAR(s.insertions[1].size.min_radius, 0.0017, 1e-15);          // default bound follows sigma
    EXPECT_EQ(s.box.lo.x, -0.02);                                         // one entry of an array
    // Values not overridden keep the file's.
    EXPECT_EQ(s.materials[0].density, 2500.0);
    EXPECT_EQ(s.interactions[0].restitution, 0.7);
}

TEST(Overrides, CreateMissingTablesAndReplaceInlineTables) {
    const Scene s = load_case_from_string(minimal_case, "min.toml",
                                          {"neighbour.skin=0.001",
                                           "insertion.0.size={ kind = \"uniform\", min_radius = 0.001, max_radius = 0.002 }",
                                           "contact.tangential_spring=\"rescaled\""});
    EXPECT_EQ(s.neighbour.skin, 0.001);
    EXPECT_EQ(s.insertions[0].size.kind, SizeDistribution::Kind::uniform);
    EXPECT_EQ(s.insertions[0].size.max_radius, 0.002);
    EXPECT_EQ(s.contact.tangential_spring, TangentialSpring::rescaled);
}

TEST(Overrides, LaterOverridesWin) { EXPECT_EQ(load({"time.end_time=1", "time.end_time=3"}).time.end_time, 3.0); }

struct OverrideError {
    std::string override_text, key;
    std::vector<std::string> contains;
};

TEST(Overrides, ProblemsAreReportedAgainstTheSet) {
    const std::vector<OverrideError> cases{
        {"time.dtt=1e-5", "time.dtt", {"unknown key 'dtt' in [time]", "did you mean 'dt'?"}},
        {"insertion.0.cont=5", "insertion.0.cont", {"unknown key 'cont' in [[insertion]]", "did you mean 'count'?"}},
        {"tme.end_time=1", "tme", {"unknown key 'tme' in the top level", "did you mean 'time'?"}},
        {"insertion.5.count=5", "insertion.5.count", {"index 5 is out of range: 'insertion' has 2 entries", "0 to 1"}},
        {"materials.density=1", "materials.density", {"'materials' is an array", "materials.0.<key>"}},
        {"time.end_time.x=1", "time.end_time.x", {"'time.end_time' is an integer, it has no key 'x'"}},
        {"time.end_time=-1", "time.end_time", {"end_time must be > 0 s (got -1)"}},
        {"time.end_time=soon", "time.end_time", {"'end_time' must be a number, not a string"}},
        {"domain.gravity=[0, 0", "domain.gravity", {"is not valid TOML"}},
        {"contact.normal=linaer", "contact.normal", {"did you mean 'linear'?"}},
        {"time.end_time", "", {"must have the form key.path=value"}},
        {"time..dt=1", "time..dt", {"has an empty part"}},
        {"time.dt=", "time.dt", {"has no value"}},
        // An override that replaces a table: errors inside it point at the --set as well.
        {"insertion.0.size={ kind = \"monodisperse\", radius = -1 }", "insertion.0.size.radius", {"radius must be > 0 m"}},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.override_text);
        try {
            load({"time.end_time=1", c.override_text});
            ADD_FAILURE() << "no error";
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_EQ(e.where().file, "--set '" + c.override_text + "'") << msg;
            EXPECT_EQ(e.where().line, 0) << msg;
            EXPECT_EQ(e.key(), c.key) << msg;
            EXPECT_EQ(msg.rfind("--set '" + c.override_text + "': error: ", 0), 0u) << msg;
            for (const auto& part : c.contains)
                EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' in\n" << msg;
        }
    }
}

TEST(Overrides, ErrorsInTheFileStillPointAtTheFile) {
    // Overriding one key must not move the blame for another: restitution stays located in the file.
    std::string text = full_case;
    text.replace(text.find("restitution = 0.7"), 17, "restitution = 7.0");
    try {
        load_case_from_string(text, "full.toml", {"interactions.0.friction=0.1"});
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, "full.toml");
        EXPECT_EQ(e.where().line, 32);
        EXPECT_EQ(e.key(), "interactions.0.restitution");
    }
}

}  // namespace
}  // namespace screwdem::scene
