// bench/step0_forces: the set-up (step-0) force and torque of every particle of a case, as CSV, for
// comparison with another code's step-0 dump (bench/step0_vs_liggghts).
//
// Loads the case (scene::load_case with --set overrides, as `screwdem run`), constructs
// sim::Simulation — whose constructor evaluates the forces of the initial state with the stored
// contact history and no history increment — and writes, sorted by id:
//   id, sid, mass, x, y, z, fx, fy, fz, tx, ty, tz
// id   : the particle's id in the imported file (LAMMPS atom id), so rows match the other code's;
// sid  : screwdem's own id (1-based import order);
// mass : [kg]; x, y, z : centre [m] as the simulation holds it (wrapped into periodic boxes);
// f    : ParticleStore::force = the sum of the contact forces (particle pairs, box plane walls,
//        meshes) [N]. Gravity is NOT included: screwdem applies it in the kick (m g dt/2 per half
//        kick), never in ParticleStore::force. A comparison with a code whose force array holds
//        gravity (LAMMPS/LIGGGHTS `fix gravity`) must add m g or remove it there;
// t    : ParticleStore::torque, contact torques about the centre [N m].
// The case must hold exactly one [[import]] and no [[insertion]], so ids map one to one.
//   build: part of the normal build (target step0_forces, binary build/step0_forces)
//   run:   build/step0_forces cases/bench/box.toml --set import.0.file=/path/box_settled.data.gz
//          [--set key=value ...] [--threads 1] [--out forces.csv]      (exit 2 on input errors)
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

#include "screwdem/core/error.hpp"
#include "screwdem/io/particle_import.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/simulation.hpp"

using namespace screwdem;

namespace {

int usage(const char* what) {
    std::cerr << "step0_forces: " << what
              << "\nusage: step0_forces CASE.toml [--set key=value ...] [--threads N] [--out FILE.csv]\n";
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    std::string case_file, out_file;
    std::vector<std::string> overrides;
    int threads = 1;
    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        const bool has_value = a + 1 < argc;
        if (arg == "--set" && has_value) {
            overrides.emplace_back(argv[++a]);
        } else if (arg == "--threads" && has_value) {
            try {
                threads = std::stoi(argv[++a]);
            } catch (const std::exception&) {
                return usage("--threads expects an integer");
            }
        } else if (arg == "--out" && has_value) {
            out_file = argv[++a];
        } else if (!arg.empty() && arg[0] != '-' && case_file.empty()) {
            case_file = arg;
        } else {
            return usage(("unexpected argument '" + arg + "'").c_str());
        }
    }
    if (case_file.empty()) return usage("no case file given");
    try {
        const scene::Scene scene = scene::load_case(case_file, overrides);
        if (scene.imports.size() != 1 || !scene.insertions.empty())
            throw InputError({scene.source_file}, "import",
                             "step0_forces needs exactly one [[import]] and no [[insertion]] (the case has " +
                                 std::to_string(scene.imports.size()) + " imports and " +
                                 std::to_string(scene.insertions.size()) + " insertions)",
                             "use a case that imports one particle file, e.g. cases/bench/box.toml");
        // File ids in file order: the simulation numbers imported particles 1, 2, ... in that order.
        const io::ImportedParticles file = io::read_particle_file(scene.imports[0].file, scene.imports[0].format);
        const sim::Simulation sim(scene, threads);  // evaluates the step-0 forces
        const particles::ParticleStore& p = sim.particles();
        if (p.size() != file.particles.size())
            throw InputError({scene.imports[0].file}, "import.file",
                             "the simulation holds " + std::to_string(p.size()) + " particles, the file " +
                                 std::to_string(file.particles.size()),
                             "check the import");
        std::vector<std::size_t> order(p.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::vector<std::uint64_t> file_id(p.size());
        for (std::size_t i = 0; i < p.size(); ++i) {
            const std::uint64_t sid = p.id[i];
            if (sid < 1 || sid > file.particles.size())
                throw InputError({scene.source_file}, "import",
                                 "particle id " + std::to_string(sid) + " is not an imported particle",
                                 "use a case without insertions");
            file_id[i] = file.particles[sid - 1].id;
        }
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return file_id[a] < file_id[b]; });

        std::FILE* out = out_file.empty() ? stdout : std::fopen(out_file.c_str(), "w");
        if (!out) {
            std::cerr << "step0_forces: cannot write '" << out_file << "'\n";
            return 2;
        }
        std::fprintf(out, "id,sid,mass,x,y,z,fx,fy,fz,tx,ty,tz\n");
        for (const std::size_t i : order) {
            const Vec3 &x = p.position[i], &f = p.force[i], &t = p.torque[i];
            std::fprintf(out, "%llu,%llu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                         static_cast<unsigned long long>(file_id[i]), static_cast<unsigned long long>(p.id[i]),
                         p.mass[i], x.x, x.y, x.z, f.x, f.y, f.z, t.x, t.y, t.z);
        }
        if (out != stdout && std::fclose(out) != 0) {
            std::cerr << "step0_forces: error writing '" << out_file << "'\n";
            return 1;
        }
        std::cerr << "step0_forces: " << p.size() << " particles, law: " << sim.law_description() << "\n";
        return 0;
    } catch (const InputError& e) {
        std::cerr << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "step0_forces: " << e.what() << "\n";
        return 1;
    }
}
