#include "screwdem/sim/memory_check.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "screwdem/core/error.hpp"
#include "screwdem/scene/size_moments.hpp"

namespace screwdem::sim {

ParticleEstimate estimate_particles(const scene::Scene& sc) {
    ParticleEstimate e;
    double largest = -1.0;
    double domain_volume = 1.0;
    for (int a = 0; a < 3; ++a) domain_volume *= sc.box.length(a);
    for (std::size_t k = 0; k < sc.insertions.size(); ++k) {
        const auto& ins = sc.insertions[k];
        const double v = scene::mean_particle_volume(ins.size);
        double n = 0.0;
        std::string key = "insertion." + std::to_string(k) + ".";
        if (ins.kind == scene::InsertionSpec::Kind::fill) {
            n = ins.count > 0 ? static_cast<double>(ins.count) : ins.volume_fraction * ins.region.volume() / v;
            key += ins.count > 0 ? "count" : "volume_fraction";
        } else {
            double density = 0.0;
            for (const auto& m : sc.materials)
                if (m.name == ins.material) density = m.density;
            const double duration = std::max(0.0, std::min(ins.end_time, sc.time.end_time) - ins.start_time);
            const double by_mass = density > 0 ? ins.mass_rate * duration / (density * v) : 0.0;
            n = std::min(by_mass, 0.64 * domain_volume / v);  // densest random packing of the domain
            key += "mass_rate";
        }
        e.particles += n;
        if (n > largest) {
            largest = n;
            e.largest_key = key;
            e.largest_where = ins.where;
        }
    }
    return e;
}

double available_memory_bytes() {
    std::ifstream in("/proc/meminfo");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("MemAvailable:", 0) == 0) {
            std::istringstream ls(line.substr(13));
            double kib = 0;
            if (ls >> kib) return kib * 1024.0;
        }
    return 0.0;
}

double check_memory(const scene::Scene& sc, bool force) {
    const ParticleEstimate e = estimate_particles(sc);
    const double need = e.particles * bytes_per_particle;
    const double available = available_memory_bytes();
    if (force || available <= 0 || need <= available) return need;
    char what[320], fix[200];
    std::snprintf(what, sizeof what,
                  "the case needs about %.3g GiB of memory (%.4g particles x %.0f B) but the machine has %.3g GiB "
                  "available (MemAvailable, /proc/meminfo)",
                  need / 1073741824.0, e.particles, bytes_per_particle, available / 1073741824.0);
    std::snprintf(fix, sizeof fix, "use at most about %.3g particles, or add --force to try anyway",
                  available / bytes_per_particle);
    throw InputError(e.largest_where, e.largest_key, what, fix);
}

}  // namespace screwdem::sim
