// Checkpoints of a Simulation: the state written and read back through its components
// (checkpoint_state.hpp), and the case hash that guards a restart.

#include <cstdio>
#include <sstream>

#include "checkpoint_state.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/sim/simulation.hpp"
#include "sim_state.hpp"

namespace screwdem::sim {

std::string Simulation::case_hash() const {
    const Impl& s = *impl_;
    std::ostringstream h;
    h.precision(17);
    for (const auto& m : s.scene.materials) h << m.name << m.youngs_modulus << ' ' << m.poisson_ratio << ' ' << m.density << ';';
    for (const auto& i : s.scene.interactions)
        h << i.a << i.b << i.restitution << ' ' << i.friction << ' ' << i.rolling_friction << ' ' << i.rolling_damping << ' '
          << i.cohesion_energy_density << ' ' << i.surface_energy << ' ' << i.normal_stiffness << ';';
    h << static_cast<int>(s.scene.contact.normal) << static_cast<int>(s.scene.contact.tangential_spring)
      << static_cast<int>(s.scene.contact.lever_arm) << s.scene.contact.clamp_normal_force
      << static_cast<int>(s.scene.contact.rolling) << static_cast<int>(s.scene.contact.cohesion) << ';';
    for (int a = 0; a < 3; ++a) h << s.box.lo[a] << ' ' << s.box.hi[a] << ' ' << static_cast<int>(s.box.boundary[a]) << ';';
    h << s.scene.gravity.x << ' ' << s.scene.gravity.y << ' ' << s.scene.gravity.z << ';' << s.dt << ';';
    const std::string text = h.str();
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx",
                  static_cast<unsigned long long>(io::fnv1a64(text.data(), text.size())));
    return buf;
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
    if (c.case_hash != case_hash())
        throw InputError({s.scene.source_file}, "--restart",
                         "the checkpoint was written by a case with different physics (case hash " + c.case_hash +
                             ", this case " + case_hash() + ")",
                         "restart with the same case file and --set overrides as the original run (only time.end_time "
                         "and [output] may change)");
    s.time = c.time;
    s.step = c.step;
    s.next_id = c.next_id;
    s.store = std::move(particles);
    load_components(s, c);
}

}  // namespace screwdem::sim
