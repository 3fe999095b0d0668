// The decomposed simulation's set-up and step: the ghosts' exchange every step and the forces
// on ghosts returned to their owners (the repartition is in distributed_repartition.cpp).
#include "screwdem/sim/distributed_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

#include "dynamics.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/integrate/velocity_verlet.hpp"
#include "distributed_state.hpp"
#include "setup_stages.hpp"
#include "sim_state.hpp"

namespace screwdem::sim {

using namespace distributed;

void check_distributed_support(const scene::Scene& sc) {
    const std::string fix =
        "run with 1 rank (without mpirun, or mpirun -np 1); docs/parallel.md lists what runs on several ranks";
    auto refuse = [&](const SourceLocation& where, const std::string& key, const std::string& what) {
        throw InputError(where, key, what + " is not supported with several MPI ranks yet", fix);
    };
    for (const auto& m : sc.meshes)
        if (m.stress_axial_bins > 0) refuse(m.where, "mesh.stress_axial_bins", "binned wall stress of a mesh");
    for (const auto& ins : sc.insertions)
        if (ins.kind == scene::InsertionSpec::Kind::rate) refuse(ins.where, "insertion.kind", "rate insertion");
    if (!sc.outlets.empty()) refuse(sc.outlets.front().where, "outlet", "an outlet ([[outlet]])");
    if (!sc.coarse_graining.empty()) refuse(sc.coarse_graining.front().where, "cg", "coarse-graining ([[cg]])");
    const auto& o = sc.output;
    if (o.snapshot_interval > 0.0) refuse(o.where, "output.snapshot_interval", "particle snapshots (run.h5)");
    if (o.snapshot_every_steps > 0) refuse(o.where, "output.snapshot_every_steps", "particle snapshots (run.h5)");
    if (!o.snapshot_times.empty()) refuse(o.where, "output.snapshot_times", "particle snapshots (run.h5)");
    if (o.snapshot_force || o.snapshot_torque || o.snapshot_contacts)
        refuse(o.where, "output.snapshot_force", "snapshot contents (run.h5)");
    if (o.timeseries_interval > 0.0) refuse(o.where, "output.timeseries_interval", "the time series (run.h5)");
    if (o.checkpoint_interval > 0.0) refuse(o.where, "output.checkpoint_interval", "checkpoints");
    if (!o.flow_planes.empty()) refuse(o.where, "output.flow_planes", "flow planes");
}

DistributedSimulation::DistributedSimulation(const scene::Scene& scene, parallel::Communicator& comm,
                                             const DistributedOptions& options)
    : st_(std::make_unique<State>()) {
    State& d = *st_;
    d.comm = &comm;
    d.options = options;
    if (comm.size() > 1) check_distributed_support(scene);
    d.sim = std::make_unique<Simulation>(scene, options.threads);
    d.s = &d.sim->state();
    SimState& s = *d.s;
    d.rotation = s.dynamics->exerts_torque();
    // Uniform skins: the ghost width must bound every pair of the list (kinematic skins would
    // widen some particles' reach beyond 2 R_max + skin).
    const double r_max = s.neighbours->max_radius();
    s.neighbours = std::make_unique<neighbour::VerletNeighbours>(s.box, s.skin, r_max);
    s.neighbours->track_wall_margin(s.has_box_walls);
    d.ghost_width = s.neighbours->cutoff() * (1.0 + 1e-9);
    // The grid's shape from the extent the particles occupy (a periodic axis: its period), the
    // same on every rank (all hold every particle at set-up). Fixed cuts are slabs.
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3& x : s.store.position)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], x[a]);
            hi[a] = std::max(hi[a], x[a]);
        }
    Vec3 extent;
    for (int a = 0; a < 3; ++a)
        extent[a] = s.box.periodic(a) || s.store.size() == 0 ? s.box.length(a) : std::max(hi[a] - lo[a], 0.0) + 2 * r_max;
    d.fixed_axis = options.axis >= 0 ? options.axis : parallel::longest_axis(s.box);
    const int only_axis = options.axis >= 0 || !options.fixed_cuts.empty() ? d.fixed_axis : -1;
    d.grid = parallel::equal_grid(s.box, parallel::grid_dims(comm.size(), extent, only_axis));
    repartition(true);
    // Step 0's statistics for this rank's pairs and owned particles' mesh contacts; the forces
    // stay those of the serial set-up, the mesh-contact history too (the at-rest evaluation
    // would claim its entries).
    const std::vector<Vec3> force = s.store.force, torque = s.store.torque;
    s.meshes.refresh(s.store, s.skin, s.threads, d.owned);
    s.last_stats = evaluate_at_rest(s);
    s.store.force = force;
    s.store.torque = torque;
}

DistributedSimulation::~DistributedSimulation() = default;

namespace {

/// Appends the three components of v to a message.
void append(std::vector<double>& m, const Vec3& v) { m.insert(m.end(), {v.x, v.y, v.z}); }

/// One halo exchange whose sizes both sides know (the ghost lists of the last repartition):
/// `pack(r, message)` appends what goes to rank r, `expected(r)` is the number of doubles rank r
/// sends here, `unpack(r, data)` takes them, in rank order (the same sums on every rerun).
/// Collective.
template <class Pack, class Expected, class Unpack>
void halo_exchange(DistributedSimulation::State& d, Pack&& pack, Expected&& expected, Unpack&& unpack) {
    const int P = d.comm->size(), me = d.comm->rank();
    d.send.resize(P);
    for (int r = 0; r < P; ++r) {
        auto& m = d.send[static_cast<std::size_t>(r)];
        m.clear();
        if (r != me) pack(static_cast<std::size_t>(r), m);
    }
    d.received.resize(P);
    for (int r = 0; r < P; ++r)
        d.received[static_cast<std::size_t>(r)].resize(r == me ? 0 : expected(static_cast<std::size_t>(r)));
    count_traffic(d.send, me, d.traffic.halo_bytes, d.traffic.halo_messages);
    d.comm->exchange(d.send, d.received, /*known_counts=*/true);
    for (int r = 0; r < P; ++r)
        if (r != me) unpack(static_cast<std::size_t>(r), d.received[static_cast<std::size_t>(r)].data());
}

}  // namespace

void DistributedSimulation::update_ghosts() {
    State& d = *st_;
    SimState& s = *d.s;
    if (d.comm->size() == 1) return;
    const std::size_t rec = d.rotation ? 9 : 6;
    // Positions and velocities (and ω) of the owned slots other ranks hold as ghosts.
    auto pack = [&](std::size_t r, std::vector<double>& m) {
        for (const std::uint32_t i : d.ghost_send[r]) {
            append(m, s.store.position[i]);
            append(m, s.store.velocity[i]);
            if (d.rotation) append(m, s.store.angular_velocity[i]);
        }
    };
    auto expected = [&](std::size_t r) { return rec * d.ghost_count[r]; };
    auto unpack = [&](std::size_t r, const double* m) {
        const std::size_t b = d.ghost_begin[r];
        for (std::size_t k = 0; k < d.ghost_count[r]; ++k, m += rec) {
            s.store.position[b + k] = {m[0], m[1], m[2]};
            s.store.velocity[b + k] = {m[3], m[4], m[5]};
            if (d.rotation) s.store.angular_velocity[b + k] = {m[6], m[7], m[8]};
        }
    };
    halo_exchange(d, pack, expected, unpack);
}

void DistributedSimulation::return_ghost_forces() {
    State& d = *st_;
    SimState& s = *d.s;
    if (d.comm->size() == 1) return;
    const std::size_t rec = d.rotation ? 6 : 3;
    // Forces (and torques) on the ghosts of rank r's particles, added to them there.
    auto pack = [&](std::size_t r, std::vector<double>& m) {
        const std::size_t b = d.ghost_begin[r];
        for (std::size_t k = b; k < b + d.ghost_count[r]; ++k) {
            append(m, s.store.force[k]);
            if (d.rotation) append(m, s.store.torque[k]);
        }
    };
    auto expected = [&](std::size_t r) { return rec * d.ghost_send[r].size(); };
    auto unpack = [&](std::size_t r, const double* m) {
        for (const std::uint32_t i : d.ghost_send[r]) {
            s.store.force[i] += Vec3{m[0], m[1], m[2]};
            if (d.rotation) s.store.torque[i] += Vec3{m[3], m[4], m[5]};
            m += rec;
        }
    };
    halo_exchange(d, pack, expected, unpack);
}

void DistributedSimulation::step() {
    State& d = *st_;
    SimState& s = *d.s;
#ifdef SCREWDEM_HAVE_OPENMP
    if (omp_get_max_threads() != s.threads) omp_set_num_threads(s.threads);
#endif
    // The serial step's integration (Simulation::step): the opening half kick merged with the
    // last step's closing one, forces and torques zeroed in the same pass. Ghosts are kicked too
    // (harmless: their state is overwritten below) so that their forces are zeroed as well.
    const double first_kick = s.closing_kick_pending ? s.dt() : 0.5 * s.dt();
    s.closing_kick_pending = false;
    integrate::kick_drift(s.store, first_kick, s.dt(), s.scene.gravity, s.effects.gravity, d.rotation,
                          /*clear_forces=*/true);
    ++s.step;
    s.time = static_cast<double>(s.step) * s.dt();
    // Every rank holds every mesh (replicated) and moves it identically.
    if (s.meshes.size() > 0) s.meshes.move_to(s.time);
    // Ghosts first, so that the displacement criterion sees their true positions; one decision
    // for all ranks: a rebuild anywhere is a repartition everywhere.
    update_ghosts();
    double rebuild = s.neighbours->needs_rebuild(s.store) ? 1.0 : 0.0;
    d.comm->max(std::span<double>(&rebuild, 1));
    ++d.traffic.steps;
    bool cleared = true;
    if (rebuild > 0.0) {
        ++d.traffic.rebuilds;
        repartition(false);
        cleared = false;  // migrated and new ghost slots: forces zeroed by the force stage
    }
    if (s.meshes.size() > 0) s.meshes.refresh(s.store, s.skin, s.threads, d.owned);
    s.last_stats = s.dynamics->forces(s, false, s.last_wall_stats, cleared);
    return_ghost_forces();
    s.closing_kick_pending = true;
    if (s.step % 100 == 0) check_health();
}

void DistributedSimulation::advance(std::uint64_t n) {
    for (std::uint64_t k = 0; k < n; ++k) step();
}

}  // namespace screwdem::sim
