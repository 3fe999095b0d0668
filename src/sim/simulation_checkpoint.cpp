// Checkpoints of a Simulation: the state written and read back through its components
// (checkpoint_state.hpp), and the case hash that guards a restart.

#include <cstdio>
#include <sstream>

#include "checkpoint_state.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/io/atomic_file.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/simulation.hpp"
#include "sim_state.hpp"

namespace screwdem::sim {

std::string case_identity(const scene::Scene& sc) {
    std::ostringstream t;
    t << sc.resolved_toml << "\n[content_hashes]\n";
    auto hash_of = [](const std::string& path) {
        std::string bytes;
        try {
            bytes = io::read_whole_file(path);
        } catch (const InputError&) {
            return std::string("unreadable");  // reported by the set-up, which reads it too
        }
        char h[64];
        std::snprintf(h, sizeof h, "fnv1a64:%016llx (%zu bytes)",
                      static_cast<unsigned long long>(io::fnv1a64(bytes.data(), bytes.size())), bytes.size());
        return std::string(h);
    };
    for (std::size_t k = 0; k < sc.imports.size(); ++k)
        t << "\"import." << k << "\" = \"" << hash_of(sc.imports[k].file) << "\"\n";
    for (std::size_t k = 0; k < sc.meshes.size(); ++k)
        if (!sc.meshes[k].file.empty()) t << "\"mesh." << k << "\" = \"" << hash_of(sc.meshes[k].file) << "\"\n";
    return t.str();
}

std::string case_hash_of(const std::string& identity) {
    // The particle import files are left out: the particles of a restart come from its checkpoint,
    // and the restart set-up needs no import file (Simulation's checkpoint constructor).
    std::istringstream keys(scene::physics_text(identity));
    std::string text, line;
    while (std::getline(keys, line))
        if (line.rfind("content_hashes.import.", 0) != 0) text += line + "\n";
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(io::fnv1a64(text.data(), text.size())));
    return buf;
}

std::string Simulation::case_hash() const {
    if (impl_->case_hash.empty()) impl_->case_hash = case_hash_of(case_identity(impl_->scene));
    return impl_->case_hash;
}

io::Checkpoint Simulation::checkpoint() {
    // The integration state exactly as the next step will find it, changing nothing: velocities at
    // the half step while the closing kick is pending (leapfrog form, SimState), this step's forces,
    // and the neighbour list's build (positions, count, pose of the walls, displacement bound), so
    // that the restart rebuilds the same lists and the run goes on as if never interrupted.
    const Impl& s = *impl_;
    io::Checkpoint c;
    c.time = s.time;
    c.step = s.step;
    c.next_id = s.next_id;
    c.particles = s.store;
    if (s.observed_at_full_step) {
        c.particles.velocity = s.half_step_velocity;
        c.particles.angular_velocity = s.half_step_angular_velocity;
    }
    save_components(s, c);
    c.case_hash = case_hash();
    return c;
}

void Simulation::restore(const io::Checkpoint& c) { restore_from(c, particles::ParticleStore(c.particles)); }

void Simulation::restore(io::Checkpoint&& c) {
    particles::ParticleStore p = std::move(c.particles);
    restore_from(c, std::move(p));
}

void Simulation::restore_from(const io::Checkpoint& c, particles::ParticleStore&& particles) {
    Impl& s = *impl_;
    s.closing_kick_pending = false;
    s.observed_at_full_step = false;
    // The hash of the case text the checkpoint carries (format 3; its own case_hash field may be
    // of an older kind), else its recorded hash (in-memory checkpoints, formats 1 and 2).
    const std::string written = c.case_text.empty() ? c.case_hash : case_hash_of(c.case_text);
    if (written != case_hash())
        throw InputError({s.scene.source_file}, "--restart",
                         "the checkpoint was written by a case with different physics (case hash " + written +
                             ", this case " + case_hash() + ")" +
                             (c.case_text.empty() ? "; it carries no case text (checkpoint format 1 or 2), and the "
                                                    "hash of those formats covered other fields than this screwdem's"
                                                  : ""),
                         c.case_text.empty() ? "continue it with the screwdem that wrote it, or start a new run"
                                             : "restart with the same case file and --set overrides as the original "
                                               "run (only time.end_time and [output] may change)");
    s.time = c.time;
    s.step = c.step;
    s.next_id = c.next_id;
    s.store = std::move(particles);
    load_components(s, c);
}

}  // namespace screwdem::sim
