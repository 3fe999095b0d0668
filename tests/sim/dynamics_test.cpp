// The law-dependent stages allocate the contact history the composed law needs and nothing else:
// the pair and box-wall histories hold ξ only with friction and M_k only with rolling resistance,
// and memory_bytes() counts what is allocated (a frictionless bed is smaller by exactly the
// tangential arrays, a rolling one larger by exactly the rolling arrays).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "../../src/sim/contact_inputs.hpp"
#include "../../src/sim/dynamics.hpp"
#include "../../src/sim/setup_stages.hpp"
#include "../../src/sim/sim_state.hpp"
#include "screwdem/contact/history.hpp"
#include "screwdem/scene/load_case.hpp"

using namespace screwdem;

namespace {

/// A 4 × 4 × 3 simple-cubic stack of touching 1 mm beads on a floor (box walls in z), with
/// friction μ and rolling friction μ_r (EPSD), after the first build.
std::unique_ptr<sim::SimState> bed(double mu, double mu_r) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "screwdem_dynamics_test";
    std::filesystem::create_directories(dir);
    const std::filesystem::path csv = dir / "bed.csv";
    {
        std::ofstream f(csv);
        f.precision(17);
        f << "x,y,z,radius,vx,vy,vz,wx,wy,wz\n";
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j)
                for (int k = 0; k < 3; ++k)
                    f << 2e-3 + 1.99e-3 * i << "," << 2e-3 + 1.99e-3 * j << "," << 0.99e-3 + 1.99e-3 * k
                      << ",1e-3,0,0,0,0,0,0\n";
    }
    const std::string text =
        "[domain]\nlo = [0.0, 0.0, 0.0]\nhi = [0.012, 0.012, 0.02]\n"
        "boundary = [\"periodic\", \"periodic\", \"walls\"]\nwall_material = \"glass\"\n"
        "[[materials]]\nname = \"glass\"\nyoungs_modulus = 5e6\ndensity = 2500.0\n"
        "[[interactions]]\na = \"glass\"\nb = \"glass\"\nfriction = " +
        std::to_string(mu) + "\n" +
        (mu_r > 0 ? "rolling_friction = " + std::to_string(mu_r) + "\n[contact]\nrolling = \"epsd\"\n" : std::string{}) +
        "[[import]]\nfile = \"" + csv.string() + "\"\nmaterial = \"glass\"\n[time]\ndt = 1e-6\nend_time = 1e-5\n";
    auto s = std::make_unique<sim::SimState>();
    sim::scene_stage(*s, scene::load_case_from_string(text, (dir / "case.toml").string()));
    sim::import_stage(*s);
    sim::radii_stage(*s, nullptr);
    s->scales = sim::time_step_stage(s->scene, s->table, s->setup_min_radius,
                                     static_cast<std::int64_t>(s->wall_material));
    s->params = sim::law_params_of(s->scene.contact, s->dt());
    sim::walls_stage(*s, false);
    sim::insertion_stage(*s, false);
    sim::threads_stage(*s, 1, s->store.size());
    sim::first_build_stage(*s, false);
    return s;
}

}  // namespace

TEST(Dynamics, HistoryMemoryIsWhatTheLawNeeds) {
    const auto frictionless = bed(0.0, 0.0), friction = bed(0.5, 0.0), rolling = bed(0.5, 0.1);
    ASSERT_EQ(frictionless->store.size(), 48u);
    const std::size_t pairs = friction->list.pair_count();
    ASSERT_GT(pairs, 48u);
    ASSERT_EQ(frictionless->list.pair_count(), pairs);
    ASSERT_EQ(rolling->list.pair_count(), pairs);
    // One ξ (or M_k) per candidate pair and per particle and box face.
    const std::size_t one_array = sizeof(Vec3) * (pairs + contact::box_faces * friction->store.size());
    EXPECT_EQ(friction->dynamics->memory_bytes() - frictionless->dynamics->memory_bytes(), one_array);
    EXPECT_EQ(rolling->dynamics->memory_bytes() - friction->dynamics->memory_bytes(), one_array);
    EXPECT_FALSE(frictionless->dynamics->exerts_torque());
    EXPECT_TRUE(friction->dynamics->exerts_torque());
}
