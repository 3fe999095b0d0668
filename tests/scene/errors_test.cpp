// Every class of input error gives one InputError at the right file:line:column, naming the key and
// a fix. Line and column numbers are those of the test texts below (counted by hand from the
// minimal case, whose line numbers are listed next to it).
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "screwdem/scene/load_case.hpp"
#include "scene_test_cases.hpp"

namespace screwdem::scene {
namespace {

// minimal_case, line by line:
//  1 [domain]                 7 density = 2500       13 size = { radius = 0.002 }
//  2 lo = [0, 0, 0]           8 [[interactions]]     14 region = { lo = [0, 0, 0], hi = [0.1, 0.1, 0.1] }
//  3 hi = [0.1, 0.1, 0.1]     9 a = "glass"          15 count = 100
//  4 [[materials]]           10 b = "glass"          16 [time]
//  5 name = "glass"          11 [[insertion]]        17 end_time = 1
//  6 youngs_modulus = 1e7    12 material = "glass"
std::vector<std::string> minimal_lines() {
    std::vector<std::string> lines;
    std::istringstream in(test_cases::minimal_case);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
}

std::string join(const std::vector<std::string>& lines) {
    std::string s;
    for (const auto& l : lines) s += l + "\n";
    return s;
}

/// The minimal case with line n (1-based) replaced by `text` (which may hold several lines).
std::string replace_line(int n, const std::string& text) {
    auto lines = minimal_lines();
    lines.at(static_cast<std::size_t>(n - 1)) = text;
    return join(lines);
}

/// The minimal case with `text` inserted after line n.
std::string insert_after(int n, const std::string& text) {
    auto lines = minimal_lines();
    lines.insert(lines.begin() + n, text);
    return join(lines);
}

/// The minimal case without lines first..last.
std::string drop_lines(int first, int last) {
    auto lines = minimal_lines();
    lines.erase(lines.begin() + (first - 1), lines.begin() + last);
    return join(lines);
}

struct ErrorCase {
    const char* name;
    std::string text;
    int line, column;                   ///< expected location (column 0: not checked)
    std::string key;                    ///< expected key path
    std::vector<std::string> contains;  ///< substrings of the message
};

std::vector<ErrorCase> error_cases() {
    return {
        {"syntax", replace_line(6, "youngs_modulus = = 1e7"), 6, 18, "", {"TOML syntax", "fix:"}},
        {"unknown key with suggestion",
         insert_after(10, "restitutoin = 0.5"),
         11,
         1,
         "interactions.0.restitutoin",
         {"unknown key 'restitutoin' in [[interactions]]", "did you mean 'restitution'?"}},
        {"misspelt required key is reported as a typo",
         replace_line(6, "youngs_modulos = 1e7"),
         6,
         1,
         "materials.0.youngs_modulos",
         {"did you mean 'youngs_modulus'?"}},
        {"key under the wrong table",
         insert_after(17, "gravity = [0, 0, -9.81]"),
         18,
         1,
         "time.gravity",
         {"unknown key 'gravity' in [time]", "is a key of [domain]"}},
        {"unknown key without a close match",
         insert_after(17, "zzzz = 1"),
         18,
         1,
         "time.zzzz",
         {"valid keys here:", "'end_time'"}},
        {"wrong type",
         replace_line(7, "density = \"2500\""),
         7,
         11,
         "materials.0.density",
         {"'density' must be a number", "not a string"}},
        {"wrong vector length", replace_line(2, "lo = [0, 0]"), 2, 6, "domain.lo", {"must have 3 components, not 2"}},
        {"missing required key",
         replace_line(7, ""),
         4,
         1,
         "materials.0.density",
         {"missing required key 'density' in [[materials]]", "density = 2500"}},
        {"missing required table", replace_line(16, "[output]"), 0, 0, "time", {"missing required key 'time'"}},
        {"negative radius",
         replace_line(13, "size = { radius = -0.002 }"),
         13,
         19,
         "insertion.0.size.radius",
         {"radius must be > 0 m (got -0.002)"}},
        {"restitution above 1",
         insert_after(10, "restitution = 1.5"),
         11,
         15,
         "interactions.0.restitution",
         {"restitution must lie in (0, 1] (got 1.5)"}},
        {"restitution zero", insert_after(10, "restitution = 0"), 11, 15, "interactions.0.restitution", {"(0, 1] (got 0)"}},
        {"Poisson ratio 0.5",
         insert_after(7, "poisson_ratio = 0.5"),
         8,
         17,
         "materials.0.poisson_ratio",
         {"must lie in (-1, 0.5) (got 0.5)"}},
        {"negative friction",
         insert_after(10, "friction = -0.1"),
         11,
         12,
         "interactions.0.friction",
         {"friction coefficient must be >= 0 (got -0.1)"}},
        {"zero time step", insert_after(16, "dt = 0"), 17, 6, "time.dt", {"time step must be > 0 s (got 0)"}},
        {"negative time step", insert_after(16, "dt = -1e-5"), 17, 6, "time.dt", {"(got -1e-05)"}},
        {"region lo >= hi",
         replace_line(14, "region = { lo = [0, 0, 0.05], hi = [0.1, 0.1, 0.05] }"),
         14,
         36,
         "insertion.0.region.hi",
         {"region hi must exceed lo along z"}},
        {"unknown material",
         replace_line(12, "material = \"glas\""),
         12,
         12,
         "insertion.0.material",
         {"unknown material 'glas'", "did you mean 'glass'?"}},
        {"unknown material in interactions",
         replace_line(10, "b = \"glasss\""),
         10,
         5,
         "interactions.0.b",
         {"unknown material 'glasss'", "did you mean 'glass'?"}},
        {"bidisperse fraction above 1",
         replace_line(13, "size = { kind = \"bidisperse\", radius = 0.002, radius2 = 0.003, fraction2 = 1.2 }"),
         13,
         76,
         "insertion.0.size.fraction2",
         {"must lie in [0, 1] (got 1.2)"}},
        {"key that does not apply to the size kind",
         replace_line(13, "size = { radius = 0.002, sigma = 0.1 }"),
         13,
         34,
         "insertion.0.size.sigma",
         {"'sigma' does not apply to size kind \"monodisperse\""}},
        {"uniform bounds reversed",
         replace_line(13, "size = { kind = \"uniform\", min_radius = 0.003, max_radius = 0.002 }"),
         13,
         61,
         "insertion.0.size.max_radius",
         {"max_radius must exceed min_radius"}},
        {"fill with count and volume_fraction",
         insert_after(15, "volume_fraction = 0.2"),
         16,
         19,
         "insertion.0.volume_fraction",
         {"either 'count' or 'volume_fraction', not both"}},
        {"fill without target",
         replace_line(15, "seed = 3"),
         11,
         1,
         "insertion.0",
         {"needs a target: 'count' or 'volume_fraction'"}},
        {"key of rate insertion in a fill",
         insert_after(15, "mass_rate = 1.0"),
         16,
         13,
         "insertion.0.mass_rate",
         {"applies only to kind = \"rate\""}},
        {"level control on a fill",
         insert_after(15, "level_mass = 0.01"),
         16,
         14,
         "insertion.0.level_mass",
         {"applies only to kind = \"rate\"", "level-controlled"}},
        {"level_mass not positive",
         replace_line(15, "kind = \"rate\"\nmass_rate = 0.01\nlevel_mass = -0.5"),
         17,
         14,
         "insertion.0.level_mass",
         {"level_mass must be > 0 kg", "got -0.5"}},
        {"level_region without level_mass",
         replace_line(15, "kind = \"rate\"\nmass_rate = 0.01\nlevel_region = { lo = [0, 0, 0], hi = [0.1, 0.1, 0.1] }"),
         17,
         0,
         "insertion.0.level_region",
         {"no level_mass", "add level_mass"}},
        {"misspelt key of the level region",
         replace_line(15,
                      "kind = \"rate\"\nmass_rate = 0.01\nlevel_mass = 0.1\n"
                      "level_region = { lo = [0, 0, 0], hii = [0.1, 0.1, 0.1] }"),
         18,
         0,
         "insertion.0.level_region.hii",
         {"did you mean 'hi'"}},
        {"particles cannot fit",
         replace_line(15, "count = 100000"),
         15,
         9,
         "insertion.0.count",
         {"cannot fit", "method = \"lattice\""}},
        {"region outside the domain",
         replace_line(14, "region = { lo = [0, 0, 0], hi = [0.1, 0.1, 0.2] }"),
         14,
         33,
         "insertion.0.region.hi",
         {"region of [[insertion]] 0 extends outside the domain along z", "[0, 0.2]"}},
        {"cylinder region outside the domain",
         replace_line(14,
                      "region = { kind = \"cylinder\", axis_point = [0.05, 0.05, 0.05], axis_dir = [1, 0, 0], "
                      "radius = 0.01, length = 0.06 }"),
         14,
         10,
         "insertion.0.region",
         {"outside the domain along x: region x in [0.05, 0.11] m"}},
        {"single brackets for an array of tables",
         replace_line(11, "[insertion]"),
         11,
         1,
         "insertion",
         {"must be an array of tables, not a table", "[[insertion]]"}},
        {"mesh with file and generator",
         insert_after(17, "[[mesh]]\nfile = \"x.stl\"\ngenerator = \"screw\"\nmaterial = \"glass\""),
         20,
         13,
         "mesh.0.generator",
         {"from a file or from a generator, not both"}},
        {"mesh with neither file nor generator",
         insert_after(17, "[[mesh]]\nmaterial = \"glass\""),
         18,
         1,
         "mesh.0",
         {"needs a 'file' or a 'generator'"}},
        {"spin-up of a mesh that does not rotate",
         insert_after(17, "[[mesh]]\ngenerator = \"barrel\"\nmaterial = \"glass\"\nspin_up_time = 0.1"),
         21,
         16,
         "mesh.0.spin_up_time",
         {"applies only to motion = \"rotate\""}},
        {"negative spin-up time",
         insert_after(17,
                      "[[mesh]]\ngenerator = \"barrel\"\nmaterial = \"glass\"\nmotion = \"rotate\"\nrpm = 60\n"
                      "spin_up_time = -1"),
         23,
         16,
         "mesh.0.spin_up_time",
         {"spin_up_time must be >= 0 s (got -1)"}},
        {"mesh file not found",
         insert_after(17, "[[mesh]]\nfile = \"no_such.stl\"\nmaterial = \"glass\""),
         19,
         8,
         "mesh.0.file",
         {"file 'no_such.stl' not found"}},
        // wall_material becomes line 4, so the minimal case ends at line 18 and [[mesh]] is line 19.
        {"missing interaction pair",
         replace_line(3, "hi = [0.1, 0.1, 0.1]\nwall_material = \"glass\"") +
             "[[mesh]]\ngenerator = \"barrel\"\nmaterial = \"steel\"\n"
             "[[materials]]\nname = \"steel\"\nyoungs_modulus = 2e11\ndensity = 7800\n",
         19,
         1,
         "interactions",
         {"no [[interactions]] entry for the material pair ('glass', 'steel')", "b = \"steel\""}},
        {"missing particle-wall pair",
         replace_line(3, "hi = [0.1, 0.1, 0.1]\nwall_material = \"steel\"") +
             "[[materials]]\nname = \"steel\"\nyoungs_modulus = 2e11\ndensity = 7800\n",
         1,
         1,
         "interactions",
         {"('glass', 'steel')", "touch the plane walls of [domain]"}},
        {"choice typo",
         insert_after(17, "[contact]\nnormal = \"herz\""),
         19,
         10,
         "contact.normal",
         {"'herz' is not a valid value of 'normal'", "did you mean 'hertz'?"}},
        {"rolling friction without a rolling model",
         insert_after(10, "rolling_friction = 0.1"),
         11,
         20,
         "interactions.0.rolling_friction",
         {"no effect while contact.rolling = \"none\""}},
        {"linear law without stiffness",
         insert_after(17, "[contact]\nnormal = \"linear\""),
         8,
         1,
         "interactions.0.normal_stiffness",
         {"missing required key 'normal_stiffness'"}},
        {"duplicate material",
         insert_after(7, "[[materials]]\nname = \"glass\"\nyoungs_modulus = 1e7\ndensity = 2500"),
         9,
         8,
         "materials.1.name",
         {"material 'glass' is defined twice (first at e.toml:4:1)"}},
        {"dt together with rayleigh_fraction",
         insert_after(16, "dt = 1e-5\nrayleigh_fraction = 0.2"),
         18,
         21,
         "time.rayleigh_fraction",
         {"cannot be combined with an explicit dt"}},
        {"negative count", replace_line(15, "count = -5"), 15, 9, "insertion.0.count", {"must be >= 0 (got -5)"}},
        {"boundary typo",
         insert_after(3, "boundary = [\"periodic\", \"periodc\", \"walls\"]"),
         4,
         12,
         "domain.boundary",
         {"boundary along y 'periodc'", "did you mean 'periodic'?"}},
        {"no particles", drop_lines(11, 15), 0, 0, "", {"the case has no particles"}},
        {"snapshot every 0 steps",
         insert_after(17, "[output]\nsnapshot_every_steps = 0"),
         19,
         24,
         "output.snapshot_every_steps",
         {"snapshot_every_steps must be >= 1 step (got 0)"}},
        {"snapshot every -5 steps",
         insert_after(17, "[output]\nsnapshot_every_steps = -5"),
         19,
         24,
         "output.snapshot_every_steps",
         {"must be >= 0 (got -5)"}},
        {"snapshot interval and steps",
         insert_after(17, "[output]\nsnapshot_interval = 0.01\nsnapshot_every_steps = 100"),
         20,
         24,
         "output.snapshot_every_steps",
         {"cannot be combined with snapshot_interval = 0.01 s", "not both"}},
        {"unsorted snapshot times",
         insert_after(17, "[output]\nsnapshot_times = [0.1, 0.05]"),
         19,
         18,
         "output.snapshot_times",
         {"strictly increasing: element 1 (0.05 s) does not follow element 0 (0.1 s)", "sort the times"}},
        {"repeated snapshot time",
         insert_after(17, "[output]\nsnapshot_times = [0.1, 0.1]"),
         19,
         18,
         "output.snapshot_times",
         {"strictly increasing", "remove the repeated time"}},
        {"negative snapshot time",
         insert_after(17, "[output]\nsnapshot_times = [-0.1]"),
         19,
         18,
         "output.snapshot_times",
         {"element 0 of 'snapshot_times' is negative (got -0.1)"}},
        {"snapshot time after the end",
         insert_after(17, "[output]\nsnapshot_times = [0.5, 2]"),
         19,
         18,
         "output.snapshot_times",
         {"element 1 of 'snapshot_times' (2 s) lies after time.end_time = 1 s"}},
        {"snapshot field typo",
         insert_after(17, "[output]\nsnapshot_fields = [\"forse\"]"),
         19,
         20,
         "output.snapshot_fields",
         {"'forse' is not a snapshot field", "did you mean 'force'?"}},
        {"contacts as a snapshot field",
         insert_after(17, "[output]\nsnapshot_fields = [\"force\", \"contacts\"]"),
         19,
         29,
         "output.snapshot_fields",
         {"'contacts' is not a per-particle field", "snapshot_contacts = true"}},
        {"snapshot field twice",
         insert_after(17, "[output]\nsnapshot_fields = [\"torque\", \"torque\"]"),
         19,
         30,
         "output.snapshot_fields",
         {"snapshot field 'torque' is listed twice"}},
        {"snapshot contacts not a boolean",
         insert_after(17, "[output]\nsnapshot_contacts = 1"),
         19,
         21,
         "output.snapshot_contacts",
         {"must be a boolean"}},
    };
}

TEST(SceneErrors, EachProblemGivesOneLocatedErrorWithAFix) {
    for (const ErrorCase& c : error_cases()) {
        SCOPED_TRACE(c.name);
        try {
            load_case_from_string(c.text, "e.toml");
            ADD_FAILURE() << "no error for: " << c.name;
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_EQ(e.where().file, "e.toml") << msg;
            EXPECT_EQ(e.where().line, c.line) << msg;
            if (c.column > 0) {
                EXPECT_EQ(e.where().column, c.column) << msg;
            }
            EXPECT_EQ(e.key(), c.key) << msg;
            for (const auto& part : c.contains)
                EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' in\n" << msg;
            EXPECT_NE(msg.find("\n  fix: "), std::string::npos) << msg;
        }
    }
}

TEST(SceneErrors, MessageHasTheDocumentedShape) {
    try {
        load_case_from_string(insert_after(10, "  restitutoin = 0.5"), "cases/x.toml");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_STREQ(e.what(),
                     "cases/x.toml:11:3: error: unknown key 'restitutoin' in [[interactions]] "
                     "(key 'interactions.0.restitutoin')\n  fix: did you mean 'restitution'?");
    }
}

TEST(SceneErrors, MissingFileIsAnInputError) { EXPECT_THROW(load_case("/nonexistent/dir/case.toml"), InputError); }

}  // namespace
}  // namespace screwdem::scene
