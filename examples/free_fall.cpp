// Loads a case, steps it and reads the results through the installed screwdem library.
//   free_fall CASE.toml [key=value ...]
// Prints, per particle, the simulated height against the free-fall formula z0 - g t^2 / 2, and the
// whole-system kinetic energy against sum(m (g t)^2 / 2); exits 1 if they differ by more than
// 1e-9 (relative), 2 for a bad case (the message names file, line and key).
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "screwdem/core/error.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/simulation.hpp"

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: free_fall CASE.toml [key=value ...]\n");
        return 2;
    }
    std::vector<std::string> overrides(argv + 2, argv + argc);
    try {
        const screwdem::scene::Scene scene = screwdem::scene::load_case(argv[1], overrides);
        screwdem::sim::Simulation sim(scene, 1);
        const double g = -scene.gravity.z;   // [m/s^2]
        std::map<std::uint64_t, double> z0;  // start height by stable id [m]
        for (std::size_t i = 0; i < sim.particle_count(); ++i)
            z0[sim.particles().id[i]] = sim.particles().position[i].z;

        const auto steps = static_cast<std::uint64_t>(std::llround(scene.time.end_time / sim.dt()));
        sim.advance(steps);

        const double t = sim.time();
        const auto& p = sim.particles();
        double worst = 0.0, ke_expected = 0.0;
        std::printf("t = %.6f s after %llu steps of dt = %.4e s\n", t,
                    static_cast<unsigned long long>(sim.step_count()), sim.dt());
        for (std::size_t i = 0; i < p.size(); ++i) {
            const double expected = z0.at(p.id[i]) - 0.5 * g * t * t;
            worst = std::max(worst, std::abs(p.position[i].z - expected) / std::abs(expected));
            ke_expected += 0.5 * p.mass[i] * g * g * t * t;
            std::printf("particle %llu: z = %.9f m, z0 - g t^2/2 = %.9f m\n", static_cast<unsigned long long>(p.id[i]),
                        p.position[i].z, expected);
        }
        const screwdem::sim::Diagnostics d = sim.diagnostics();
        worst = std::max(worst, std::abs(d.kinetic_energy - ke_expected) / ke_expected);
        std::printf("kinetic energy %.9e J, expected %.9e J; contacts %llu\n", d.kinetic_energy, ke_expected,
                    static_cast<unsigned long long>(d.contacts));
        std::printf("largest relative deviation %.3e\n", worst);
        return worst < 1e-9 ? 0 : 1;
    } catch (const screwdem::InputError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
}
