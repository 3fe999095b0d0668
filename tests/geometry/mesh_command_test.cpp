// `screwdem mesh` back end: key handling and the file it writes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/geometry/barrel.hpp"
#include "screwdem/geometry/mesh_command.hpp"
#include "screwdem/geometry/mesh_io.hpp"
#include "screwdem/geometry/screw.hpp"
#include "screwdem/geometry/validation.hpp"

using namespace screwdem;
using namespace screwdem::geometry;
namespace fs = std::filesystem;

TEST(MeshCommand, UnknownKeySuggestsTheClosestAndListsAll) {
    std::ostringstream out, err;
    EXPECT_EQ(run_mesh_command("screw", {{"pich", "0.04"}}, "/tmp/unused.stl", out, err), 2);
    EXPECT_NE(err.str().find("did you mean 'pitch'"), std::string::npos) << err.str();
    EXPECT_NE(err.str().find("flight_thickness"), std::string::npos);
    std::ostringstream out2, err2;
    EXPECT_EQ(run_mesh_command("barel", {}, "/tmp/unused.stl", out2, err2), 2);
}

TEST(MeshCommand, BadValuesAndBadGeometryReturnTwo) {
    std::ostringstream out, err;
    EXPECT_EQ(run_mesh_command("barrel", {{"radius", "abc"}}, "/tmp/unused.stl", out, err), 2);
    EXPECT_EQ(run_mesh_command("barrel", {{"slot", "left"}}, "/tmp/unused.stl", out, err), 2);
    EXPECT_EQ(run_mesh_command("screw", {{"flight_radius", "0.001"}}, "/tmp/unused.stl", out, err), 2);
    EXPECT_NE(err.str().find("flight_radius"), std::string::npos);
    EXPECT_EQ(run_mesh_command("screw", {}, "/tmp/unused.xyz", out, err), 2);
}

TEST(MeshCommand, WritesTheScrewItDescribes) {
    const fs::path f = fs::temp_directory_path() / ("screwdem_mesh_cmd_" + std::to_string(::getpid()) + ".off");
    std::ostringstream out, err;
    const double Rs = 0.01, L = 0.2, Rf = 0.03, t = 0.004, N = 2.0;
    ASSERT_EQ(run_mesh_command("screw",
                               {{"shaft_radius", "0.01"},
                                {"shaft_length", "0.2"},
                                {"flight_radius", "0.03"},
                                {"flight_thickness", "0.004"},
                                {"turns", "2"},
                                {"pitch", "0.07"},
                                {"flight_start", "0.02"},
                                {"segments_per_turn", "96"},
                                {"shaft_segments", "64"}},
                               f.string(), out, err),
              0)
        << err.str();
    EXPECT_NE(out.str().find("triangles"), std::string::npos);
    EXPECT_NE(out.str().find("max deviation"), std::string::npos);
    const TriangleMesh m = read_mesh(f.string());
    const ValidationReport r = validate_mesh(m);
    EXPECT_TRUE(r.valid_solid());
    const double exact = pi * Rs * Rs * L + N * t * pi * (Rf * Rf - Rs * Rs);
    EXPECT_NEAR(r.signed_volume / exact, 1.0, 2e-3);
    fs::remove(f);
}

TEST(MeshCommand, ParameterTableListsEveryKeyWithUnitAndTheStructDefault) {
    // Defaults from the parameter structs themselves (screw.hpp, barrel.hpp), not from the table.
    const ScrewParams sp;
    const BarrelParams bp;
    const HopperParams hp;
    const std::map<std::string, std::map<std::string, double>> expected{{"screw",
                                                                         {{"shaft_radius", sp.shaft_radius},
                                                                          {"pitch", sp.pitch},
                                                                          {"flight_radius", sp.flight_radius},
                                                                          {"flight_thickness", sp.flight_thickness},
                                                                          {"turns", sp.turns},
                                                                          {"starts", sp.starts},
                                                                          {"segments_per_turn", sp.segments_per_turn},
                                                                          {"phase", sp.phase}}},
                                                                        {"barrel",
                                                                         {{"radius", bp.radius},
                                                                          {"length", bp.length},
                                                                          {"slot_angle", bp.slot_angle},
                                                                          {"max_axial_cell", bp.max_axial_cell},
                                                                          {"segments", bp.segments}}},
                                                                        {"hopper",
                                                                         {{"wall_angle", hp.wall_angle},
                                                                          {"height", hp.height},
                                                                          {"bottom_radius", hp.bottom_radius},
                                                                          {"height_segments", hp.height_segments}}}};
    for (const auto& [part, values] : expected) {
        const std::vector<MeshParameterInfo> keys = mesh_parameters(part);
        const std::string help = mesh_parameter_help(part);
        ASSERT_GT(keys.size(), values.size()) << part;
        std::vector<std::pair<std::string, std::string>> all_defaults;
        for (const auto& k : keys) {
            EXPECT_FALSE(k.unit.empty()) << part << "." << k.key;
            EXPECT_FALSE(k.default_value.empty()) << part << "." << k.key;
            EXPECT_NE(help.find("  " + k.key + " "), std::string::npos) << part << "." << k.key << "\n" << help;
            all_defaults.emplace_back(k.key, k.default_value);
        }
        // Every listed key, at its listed default, is accepted by the validation (the same table).
        EXPECT_NO_THROW(generate_part(part, all_defaults, {"test"})) << part;
        for (const auto& [name, v] : values) {
            auto it = std::find_if(keys.begin(), keys.end(), [&](const MeshParameterInfo& k) { return k.key == name; });
            ASSERT_NE(it, keys.end()) << part << "." << name;
            // printed with 6 significant digits
            EXPECT_NEAR(std::stod(it->default_value), v, 1e-5 * std::max(1.0, std::abs(v))) << part << "." << name;
        }
    }
    auto unit_of = [](const std::string& part, const std::string& key) {
        for (const auto& k : mesh_parameters(part))
            if (k.key == key) return k.unit;
        return std::string("?");
    };
    EXPECT_EQ(unit_of("screw", "pitch"), "m");
    EXPECT_EQ(unit_of("hopper", "wall_angle"), "rad");
    EXPECT_EQ(unit_of("barrel", "slot"), "none|top|bottom");
    EXPECT_TRUE(mesh_parameters("barel").empty());
}

TEST(MeshCommand, HelpOfThePartPrintsItsTable) {
    const std::string bin = std::string(SCREWDEM_BINARY_DIR) + "/screwdem";
    if (!fs::exists(bin)) GTEST_SKIP() << "no " << bin;
    for (const std::string part : {"screw", "barrel", "hopper"}) {
        FILE* pipe = ::popen((bin + " mesh " + part + " --help").c_str(), "r");
        ASSERT_NE(pipe, nullptr);
        std::string text;
        char buf[512];
        while (std::fgets(buf, sizeof buf, pipe)) text += buf;
        EXPECT_EQ(::pclose(pipe), 0) << text;
        EXPECT_NE(text.find(mesh_parameter_help(part)), std::string::npos) << text;
    }
}

// Generator integers beyond their range are refused naming the key and the range (they used to
// wrap modulo 2^32).
TEST(MeshCommand, GeneratorIntegerOutOfRangeIsRefusedNotWrapped) {
    // 4294967344 = 2^32 + 48: an int cast made it 48 segments.
    for (const char* v : {"4294967344", "-5", "99999999999999999999999"}) {
        try {
            generate_part("barrel", {{"segments", v}}, {"case.toml", 3, 1});
            ADD_FAILURE() << "segments = " << v << " was accepted";
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_EQ(e.key(), "segments");
            EXPECT_NE(m.find("0 to 1000000"), std::string::npos) << m;
        }
    }
}
