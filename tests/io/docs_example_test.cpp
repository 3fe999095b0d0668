// Writes a small example run into the build tree and runs the h5py snippet of docs/output.md
// against it, so the documented reading recipe is checked on every test run.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "screwdem/io/run_file.hpp"

using namespace screwdem;
using namespace screwdem::io;

namespace {
/// The ```python block of docs/output.md that follows the sentence naming this test.
std::string python_snippet() {
    std::ifstream in(std::string(SCREWDEM_SOURCE_DIR) + "/docs/output.md");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string md = ss.str();
    const auto marker = md.find("`tests/io/docs_example_test.cpp` runs this exact snippet");
    if (marker == std::string::npos) return {};
    const auto b = md.find("```python\n", marker);
    if (b == std::string::npos) return {};
    const auto e = md.find("```", b + 10);
    return md.substr(b + 10, e - b - 10);
}
}  // namespace

TEST(DocsExample, H5pySnippetReadsARunFile) {
    const std::filesystem::path dir = std::string(SCREWDEM_BINARY_DIR) + "/io_example";
    std::filesystem::create_directories(dir);
    // Ten particles falling freely from rest: z(t) = z0 - g t^2 / 2, kinetic energy N m (g t)^2 / 2.
    const double g = 9.81, z0 = 1.0, r = 0.002, rho = 2500.0;
    {
        RunFile run(dir.string(), {{{"wall_force_z", "N"}}});
        for (int k = 0; k <= 10; ++k) {
            const double t = 0.01 * k;
            particles::ParticleStore p;
            for (int i = 0; i < 10; ++i)
                p.add(i + 1, {0.01 * i, 0, z0 - 0.5 * g * t * t}, {0, 0, -g * t}, {}, r, rho, 0);
            TimeSample s;
            s.time = t;
            s.step = 100u * k;
            for (std::size_t i = 0; i < p.size(); ++i) s.kinetic_energy += 0.5 * p.mass[i] * g * g * t * t;
            s.particles_present = p.size();
            const double wall = 0.0;
            run.append_sample(s, {&wall, 1});
            if (k % 5 == 0) run.append_snapshot(t, s.step, p);
        }
    }
    const std::string snippet = python_snippet();
    ASSERT_FALSE(snippet.empty()) << "no ```python block in docs/output.md";
    if (!std::filesystem::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
    std::ofstream(dir / "read_run.py") << snippet;
    const std::string cmd = "/usr/bin/python3 " + (dir / "read_run.py").string() + " " + (dir / "run.h5").string();
    FILE* pipe = ::popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    char buf[256];
    while (std::fgets(buf, sizeof buf, pipe)) out += buf;
    const int status = ::pclose(pipe);
    ASSERT_EQ(status, 0) << cmd << "\n" << out;
    std::printf("%s", out.c_str());
    // Expected values from the free-fall formulas above (printed by the snippet).
    EXPECT_NE(out.find("samples: 11"), std::string::npos) << out;
    EXPECT_NE(out.find("N = 10"), std::string::npos) << out;
    const double mass = 4.0 / 3.0 * 3.141592653589793 * r * r * r * rho;
    char expect[64];
    std::snprintf(expect, sizeof expect, "%.6e", 10 * 0.5 * mass * g * g * 0.1 * 0.1);
    EXPECT_NE(out.find(std::string("final kinetic energy [J]: ") + expect), std::string::npos) << expect << "\n" << out;
    std::snprintf(expect, sizeof expect, "%.6f", z0 - 0.5 * g * 0.1 * 0.1);
    EXPECT_NE(out.find(std::string("mean z [m]: ") + expect), std::string::npos) << expect << "\n" << out;
}
