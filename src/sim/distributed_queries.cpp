// Queries of the decomposed simulation: diagnostics summed over the ranks, the gathered particles,
// accessors and the health check (the stepping is in distributed_simulation.cpp).
#include <algorithm>
#include <sstream>

#include "distributed_state.hpp"
#include "dynamics.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/integrate/velocity_verlet.hpp"

namespace screwdem::sim {

using namespace distributed;

double DistributedSimulation::time() const { return st_->s->time; }
std::uint64_t DistributedSimulation::step_count() const { return st_->s->step; }
double DistributedSimulation::dt() const { return st_->s->dt(); }
std::size_t DistributedSimulation::owned_count() const { return st_->owned; }
std::size_t DistributedSimulation::ghost_count() const { return st_->s->store.size() - st_->owned; }
std::size_t DistributedSimulation::rebuild_count() const { return st_->rebuilds; }
const parallel::Grid& DistributedSimulation::grid() const { return st_->grid; }
std::string DistributedSimulation::law_description() const { return st_->s->dynamics->describe(); }
std::vector<std::string> DistributedSimulation::mesh_names() const {
    std::vector<std::string> names;
    for (std::size_t m = 0; m < st_->s->meshes.size(); ++m) names.push_back(st_->s->meshes[m].wall.name());
    return names;
}
int DistributedSimulation::threads() const { return st_->s->threads; }
parallel::Communicator& DistributedSimulation::communicator() const { return *st_->comm; }

particles::ParticleStore DistributedSimulation::owned_at_full_step() const {
    const State& d = *st_;
    const SimState& s = *d.s;
    particles::ParticleStore p;
    p.reserve(d.owned);
    for (std::size_t i = 0; i < d.owned; ++i) append_slot(s.store, i, p);
    // The closing half kick on a copy: looking does not change the run (as Simulation::particles()).
    if (s.closing_kick_pending) integrate::kick(p, 0.5 * s.dt(), s.scene.gravity, s.effects.gravity, d.rotation);
    return p;
}

DistributedDiagnostics DistributedSimulation::diagnostics() const {
    const State& d = *st_;
    const SimState& s = *d.s;
    const particles::ParticleStore p = owned_at_full_step();
    std::vector<double> sums(6, 0.0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        sums[0] += 0.5 * p.mass[i] * norm2(p.velocity[i]);
        sums[1] += 0.5 * p.inertia[i] * norm2(p.angular_velocity[i]);
        sums[2] += p.mass[i] * p.velocity[i].x;
        sums[3] += p.mass[i] * p.velocity[i].y;
        sums[4] += p.mass[i] * p.velocity[i].z;
    }
    d.comm->sum(std::span<double>(sums));
    std::vector<std::uint64_t> counts{d.owned, s.last_stats.contacts, s.last_wall_stats.contacts,
                                      s.store.size() - d.owned, d.migrated};
    d.comm->sum(std::span<std::uint64_t>(counts));
    double mx = s.last_stats.max_overlap_ratio;
    d.comm->max(std::span<double>(&mx, 1));
    DistributedDiagnostics out;
    out.kinetic_energy = sums[0];
    out.rotational_energy = sums[1];
    out.momentum = {sums[2], sums[3], sums[4]};
    out.particles = counts[0];
    out.contacts = counts[1];
    out.wall_contacts = counts[2];
    out.ghosts = counts[3];
    out.migrated = counts[4];
    out.max_overlap_ratio = mx;
    out.imbalance = d.imbalance;
    std::vector<std::uint64_t> traffic{d.traffic.halo_bytes, d.traffic.halo_messages, d.traffic.rebuild_bytes,
                                       d.traffic.rebuild_messages};
    d.comm->sum(std::span<std::uint64_t>(traffic));
    out.traffic = d.traffic;  // steps and rebuilds: the same on every rank
    out.traffic.halo_bytes = traffic[0];
    out.traffic.halo_messages = traffic[1];
    out.traffic.rebuild_bytes = traffic[2];
    out.traffic.rebuild_messages = traffic[3];
    // Mesh loads: each rank's sum over its owned particles' contacts, summed over the ranks.
    std::vector<double> loads;
    for (std::size_t m = 0; m < s.meshes.size(); ++m) {
        const walls::WallLoads& l = s.meshes[m].wall.loads();
        loads.insert(loads.end(), {l.force.x, l.force.y, l.force.z, l.torque.x, l.torque.y, l.torque.z});
    }
    d.comm->sum(std::span<double>(loads));
    for (std::size_t m = 0; m < s.meshes.size(); ++m)
        out.mesh_loads.push_back({{loads[6 * m], loads[6 * m + 1], loads[6 * m + 2]},
                                  {loads[6 * m + 3], loads[6 * m + 4], loads[6 * m + 5]}});
    return out;
}

particles::ParticleStore DistributedSimulation::gather() const {
    const State& d = *st_;
    parallel::Communicator& comm = *d.comm;
    const particles::ParticleStore p = owned_at_full_step();
    constexpr std::size_t rec = particle_record + 6;
    std::vector<std::vector<double>> send(comm.size()), received;
    auto& m = send[0];
    for (std::size_t i = 0; i < p.size(); ++i) {
        pack_particle(p, i, m);
        m.insert(m.end(), {p.force[i].x, p.force[i].y, p.force[i].z, p.torque[i].x, p.torque[i].y, p.torque[i].z});
    }
    comm.exchange(send, received);
    particles::ParticleStore all;
    if (comm.rank() != 0) return all;
    for (const auto& r : received)
        for (std::size_t k = 0; k + rec <= r.size(); k += rec) {
            unpack_particle(r.data() + k, all);
            const double* f = r.data() + k + particle_record;
            all.force.back() = {f[0], f[1], f[2]};
            all.torque.back() = {f[3], f[4], f[5]};
        }
    std::vector<std::uint32_t> order(all.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::uint32_t>(k);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return all.id[a] < all.id[b]; });
    all.permute(order);
    return all;
}

void DistributedSimulation::check_health() const {
    const State& d = *st_;
    const SimState& s = *d.s;
    for (std::size_t i = 0; i < d.owned; ++i) {
        if (is_finite(s.store.position[i]) && is_finite(s.store.velocity[i])) continue;
        std::ostringstream m;
        m << "particle id " << s.store.id[i] << " (rank " << d.comm->rank()
          << ") has a non-finite position or velocity at step " << s.step << " (t = " << s.time
          << " s). Likely cause: the time step " << s.dt()
          << " s is too large for the contact stiffness (stability limit " << s.scales.stability_limit << " s).";
        throw SimulationError(m.str());
    }
}

}  // namespace screwdem::sim
