// Absurd values found only at set-up are refused naming the key and the number: a time step
// below 1e-12 Rayleigh times (dt = 5e-324 used to "finish" at t = 4.9e-324 s), a rate-insertion
// region that can never place a particle, and a case that needs more memory than is available.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "screwdem/core/error.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/memory_check.hpp"
#include "screwdem/sim/simulation.hpp"

using namespace screwdem;

namespace {

std::string bed(const std::string& time_block, const std::string& insertion = "count = 50\n") {
    return R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.02, 0.02, 0.02]
boundary = ["periodic", "periodic", "walls"]
wall_material = "glass"
[[materials]]
name = "glass"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 2500.0
[[interactions]]
a = "glass"
b = "glass"
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "monodisperse", radius = 0.001 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.02, 0.02, 0.02] }
)" + insertion +
           "[time]\n" + time_block + "end_time = 0.1\n";
}

/// Key and message of the InputError that setting `text` up throws ("" when it sets up).
std::string setup_error(const std::string& text, std::string* key) {
    try {
        const auto sc = scene::load_case_from_string(text, "limits.toml");
        sim::Simulation s(sc, 1);
    } catch (const InputError& e) {
        *key = e.key();
        return e.what();
    }
    return "";
}

}  // namespace

TEST(SetupLimits, TimeStepBelow1e12RayleighTimesIsRefused) {
    std::string key;
    std::string e = setup_error(bed("dt = 5e-324\n"), &key);
    EXPECT_EQ(key, "time.dt") << e;
    EXPECT_NE(e.find("1e-12"), std::string::npos) << e;
    e = setup_error(bed("rayleigh_fraction = 1e-13\n"), &key);
    EXPECT_EQ(key, "time.rayleigh_fraction") << e;
    // 1e-6 t_R is wasteful but legitimate: it sets up.
    EXPECT_EQ(setup_error(bed("rayleigh_fraction = 1e-6\n"), &key), "");
}

TEST(SetupLimits, RateInsertionRegionInsideAClosedMeshIsRefused) {
    // A closed cube (outward normals) covering the middle of the domain, and a rate insertion
    // region inside it: no particle can ever be placed.
    const auto dir = std::filesystem::temp_directory_path() / ("screwdem_rate_region_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    {
        std::ofstream f(dir / "cube.obj");
        const double a = 0.004, b = 0.016;
        for (int k = 0; k < 8; ++k)
            f << "v " << ((k & 1) ? b : a) << " " << ((k & 2) ? b : a) << " " << ((k & 4) ? b : a) << "\n";
        // 1-based vertex k+1 has bits (x, y, z) = (k&1, k&2, k&4); faces counter-clockwise seen from outside.
        f << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    }
    std::string text = bed("dt = 1e-5\n");
    text.replace(text.find("[[insertion]]"), 13,
                 "[[mesh]]\nname = \"cube\"\nfile = \"" + (dir / "cube.obj").string() +
                     "\"\nmaterial = \"glass\"\n[[insertion]]");
    text +=
        "[[insertion]]\nkind = \"rate\"\nmaterial = \"glass\"\nmass_rate = 0.01\n"
        "size = { kind = \"monodisperse\", radius = 0.001 }\n"
        "region = { kind = \"box\", lo = [0.007, 0.007, 0.007], hi = [0.013, 0.013, 0.013] }\n";
    // The fill must avoid the cube too: keep it small, below the cube.
    text.replace(text.find("hi = [0.02, 0.02, 0.02] }"), 25, "hi = [0.02, 0.02, 0.004] }");
    text.replace(text.find("count = 50"), 10, "count = 10");
    std::string key;
    const std::string e = setup_error(text, &key);
    EXPECT_EQ(key, "insertion.region") << e;
    EXPECT_NE(e.find("0 of 1000"), std::string::npos) << e;
    std::filesystem::remove_all(dir);
}

TEST(SetupLimits, MemoryAboveWhatIsAvailableIsRefusedBeforeAllocating) {
    if (sim::available_memory_bytes() <= 0) GTEST_SKIP() << "no /proc/meminfo";
    // 10^10 beads of 1 mm in a 100 m cube (solid fraction 0.04): about 10 TB.
    std::string text = bed("dt = 1e-5\n", "count = 10000000000\n");
    text.replace(text.find("hi = [0.02, 0.02, 0.02]\nboundary"), 23, "hi = [100.0, 100.0, 100.0]");
    text.replace(text.find("hi = [0.02, 0.02, 0.02] }"), 25, "hi = [100.0, 100.0, 100.0] }");
    const auto sc = scene::load_case_from_string(text, "big.toml");
    try {
        sim::check_memory(sc, false);
        ADD_FAILURE() << "10^10 particles accepted";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_EQ(e.key(), "insertion.0.count");
        EXPECT_NE(m.find("GiB"), std::string::npos) << m;
        EXPECT_NE(m.find("MemAvailable"), std::string::npos) << m;
        EXPECT_NE(m.find("--force"), std::string::npos) << m;
    }
    EXPECT_GT(sim::check_memory(sc, true), 1e12);  // forced: returns the estimate (1e10 x 1 KiB)
    // A small case passes.
    EXPECT_LT(sim::check_memory(scene::load_case_from_string(bed("dt = 1e-5\n"), "small.toml"), false), 1e6);
}
