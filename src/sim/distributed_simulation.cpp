#include "screwdem/sim/distributed_simulation.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <sstream>
#include <unordered_map>

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

#include "dynamics.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/integrate/velocity_verlet.hpp"
#include "checkpoint_state.hpp"
#include "distributed_state.hpp"
#include "setup_stages.hpp"
#include "sim_state.hpp"

namespace screwdem::sim {

using namespace distributed;


void check_distributed_support(const scene::Scene& sc) {
    const std::string fix = "run with 1 rank (without mpirun, or mpirun -np 1); docs/parallel.md lists what runs on several ranks";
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

void DistributedSimulation::repartition(bool initial) {
    State& d = *st_;
    SimState& s = *d.s;
    parallel::Communicator& comm = *d.comm;
    const int P = comm.size(), me = comm.rank();
    const std::array<int, 3> dims = d.grid.dims();
    // 1. Measured work along each divided axis: 1 per particle plus 1 per touching pair, the pair
    //    counted at its particle of lower id (where it is evaluated). At set-up every rank holds
    //    all particles and all pairs, so its own histograms are the global ones. One array holds
    //    the histograms of the three axes (bins_per_rank per slab of a divided axis, none else).
    const std::size_t n_local = initial ? s.store.size() : d.owned;
    std::array<std::size_t, 4> first{0, 0, 0, 0};
    for (std::size_t a = 0; a < 3; ++a) first[a + 1] = first[a] + (dims[a] > 1 ? bins_per_rank * dims[a] : 0);
    std::vector<std::uint64_t> work(first[3], 0);
    std::vector<std::uint64_t> weight(n_local, 1);
    {
        const auto& x = s.store.position;
        for (std::size_t i = 0; i + 1 < s.list.offset.size(); ++i)
            for (std::uint32_t k = s.list.offset[i]; k < s.list.offset[i + 1]; ++k) {
                const std::uint32_t j = s.list.partner[k];
                const double rs = s.store.radius[i] + s.store.radius[j];
                if (norm2(s.box.minimum_image(x[i], x[j])) >= rs * rs) continue;
                const std::size_t lower = s.store.id[i] < s.store.id[j] ? i : j;
                if (lower < n_local) ++weight[lower];
            }
        // Mesh walls: 1 per candidate triangle of the particle's rows (the narrow phase's work).
        for (std::size_t m = 0; m < s.meshes.size(); ++m) {
            const walls::WallCandidates& c = s.meshes[m].candidates;
            for (std::size_t i = 0; i < std::min(n_local, c.size()); ++i) weight[i] += c.count[i];
        }
        for (std::size_t a = 0; a < 3; ++a) {
            const std::size_t bins = first[a + 1] - first[a];
            if (bins == 0) continue;
            for (std::size_t i = 0; i < n_local; ++i)
                work[first[a] + parallel::work_bin(d.grid.axis[a], x[i][static_cast<int>(a)], bins)] += weight[i];
        }
    }
    if (!initial && !work.empty()) comm.sum(std::span<std::uint64_t>(work));
    if (!d.options.fixed_cuts.empty()) {
        if (static_cast<int>(d.options.fixed_cuts.size()) != P + 1)
            throw std::invalid_argument("DistributedOptions::fixed_cuts needs ranks + 1 values");
        d.grid.axis[static_cast<std::size_t>(d.fixed_axis)].cut = d.options.fixed_cuts;
    } else {
        std::array<std::span<const std::uint64_t>, 3> hist;
        for (std::size_t a = 0; a < 3; ++a) hist[a] = std::span<const std::uint64_t>(work.data() + first[a], first[a + 1] - first[a]);
        d.grid = parallel::balanced_grid(s.box, dims, hist);
    }
    // 2. History keyed by ids, before the slots change (this rank's pairs and its particles' walls).
    io::Checkpoint h;
    s.dynamics->export_history(s, h);
    const std::uint32_t per = h.pair_history.values_per_record;
    // 3. Owned particles only, wrapped into the box; the new owner of each.
    truncate(s.store, n_local);
    if (s.box.any_periodic())
        for (auto& x : s.store.position) x = s.box.wrap(x);
    std::vector<int> dest(n_local);
    std::vector<double> rank_work(static_cast<std::size_t>(P), 0.0);
    for (std::size_t i = 0; i < n_local; ++i) {
        dest[i] = d.grid.owner(s.store.position[i]);
        rank_work[static_cast<std::size_t>(dest[i])] += static_cast<double>(weight[i]);
    }
    if (!initial) comm.sum(std::span<double>(rank_work));
    d.imbalance = parallel::imbalance(rank_work);
    // 4. Messages: [particles][pair history][wall history], each section led by its count.
    //    At set-up nothing travels: every rank keeps its own slab of the full set.
    std::unordered_map<std::uint64_t, int> dest_of_id;
    dest_of_id.reserve(n_local);
    for (std::size_t i = 0; i < n_local; ++i) dest_of_id.emplace(s.store.id[i], dest[i]);
    io::Checkpoint kept;
    kept.pair_history.values_per_record = per;
    kept.wall_history.values_per_record = h.wall_history.values_per_record;
    std::vector<std::vector<double>> parts(P), pairs(P), walls(P);
    std::vector<std::uint64_t> part_count(P, 0), pair_count(P, 0), wall_count(P, 0);
    particles::ParticleStore own;
    own.reserve(n_local);
    for (std::size_t i = 0; i < n_local; ++i) {
        if (dest[i] == me) {
            append_slot(s.store, i, own);  // with its force: at set-up, the serial set-up's
        } else if (!initial) {
            pack_particle(s.store, i, parts[static_cast<std::size_t>(dest[i])]);
            ++part_count[static_cast<std::size_t>(dest[i])];
            ++d.migrated;
        }
    }
    for (std::size_t e = 0; e < h.pair_history.id_a.size(); ++e) {
        const double* v = h.pair_history.values.data() + per * e;
        if (all_zero(v, per)) continue;  // apart: the default
        const std::uint64_t a = h.pair_history.id_a[e], b = h.pair_history.id_b[e];
        const auto it = dest_of_id.find(std::min(a, b));
        if (it == dest_of_id.end()) continue;  // (set-up: a pair of ghosts-to-be; never otherwise)
        const int r = it->second;
        if (r == me || initial) {
            kept.pair_history.id_a.push_back(a);
            kept.pair_history.id_b.push_back(b);
            kept.pair_history.values.insert(kept.pair_history.values.end(), v, v + per);
        } else {
            auto& m = pairs[static_cast<std::size_t>(r)];
            m.push_back(as_double(a));
            m.push_back(as_double(b));
            m.insert(m.end(), v, v + per);
            ++pair_count[static_cast<std::size_t>(r)];
        }
    }
    const std::uint32_t wper = h.wall_history.values_per_record;
    for (std::size_t e = 0; e < h.wall_history.particle_id.size(); ++e) {
        const double* v = h.wall_history.values.data() + wper * e;
        if (all_zero(v, wper)) continue;
        const auto it = dest_of_id.find(h.wall_history.particle_id[e]);
        if (it == dest_of_id.end()) continue;  // a ghost's entry: its owner has it
        const int r = it->second;
        if (r == me || initial) {
            kept.wall_history.particle_id.push_back(h.wall_history.particle_id[e]);
            kept.wall_history.wall_index.push_back(h.wall_history.wall_index[e]);
            kept.wall_history.values.insert(kept.wall_history.values.end(), v, v + wper);
        } else {
            auto& m = walls[static_cast<std::size_t>(r)];
            m.push_back(as_double(h.wall_history.particle_id[e]));
            m.push_back(static_cast<double>(h.wall_history.wall_index[e]));
            m.insert(m.end(), v, v + wper);
            ++wall_count[static_cast<std::size_t>(r)];
        }
    }
    // Mesh-contact history (kept in the meshes, by id; the checkpoint's export): the entries of
    // particles that leave go with them; at set-up every rank keeps those of its own particles.
    const io::MeshHistory mh = s.meshes.size() > 0 ? export_mesh_history(s.meshes) : io::MeshHistory{};
    io::MeshHistory kept_mesh;
    kept_mesh.values_per_record = mh.values_per_record;
    std::vector<std::vector<double>> mesh_entries(P);
    std::vector<std::uint64_t> mesh_entry_count(P, 0);
    for (std::size_t e = 0; e < mh.particle_id.size(); ++e) {
        const auto it = dest_of_id.find(mh.particle_id[e]);
        if (it == dest_of_id.end()) continue;
        const int r = it->second;
        if (r == me) {
            copy_mesh_record(mh, e, kept_mesh);
        } else if (!initial) {
            pack_mesh_record(mh, e, mesh_entries[static_cast<std::size_t>(r)]);
            ++mesh_entry_count[static_cast<std::size_t>(r)];
        }
    }
    if (!initial && P > 1) {
        d.send.assign(P, {});
        for (int r = 0; r < P; ++r) {
            auto& m = d.send[static_cast<std::size_t>(r)];
            m.push_back(static_cast<double>(part_count[r]));
            m.insert(m.end(), parts[r].begin(), parts[r].end());
            m.push_back(static_cast<double>(pair_count[r]));
            m.insert(m.end(), pairs[r].begin(), pairs[r].end());
            m.push_back(static_cast<double>(wall_count[r]));
            m.insert(m.end(), walls[r].begin(), walls[r].end());
            m.push_back(static_cast<double>(mesh_entry_count[r]));
            m.insert(m.end(), mesh_entries[r].begin(), mesh_entries[r].end());
        }
        count_traffic(d.send, me, d.traffic.rebuild_bytes, d.traffic.rebuild_messages);
        comm.exchange(d.send, d.received);
        for (int r = 0; r < P; ++r) {  // rank order: deterministic slots
            if (r == me) continue;
            const double* m = d.received[static_cast<std::size_t>(r)].data();
            const auto np = static_cast<std::size_t>(*m++);
            for (std::size_t k = 0; k < np; ++k, m += particle_record) unpack_particle(m, own);
            const auto nh = static_cast<std::size_t>(*m++);
            for (std::size_t k = 0; k < nh; ++k, m += 2 + per) {
                kept.pair_history.id_a.push_back(as_id(m[0]));
                kept.pair_history.id_b.push_back(as_id(m[1]));
                kept.pair_history.values.insert(kept.pair_history.values.end(), m + 2, m + 2 + per);
            }
            const auto nw = static_cast<std::size_t>(*m++);
            for (std::size_t k = 0; k < nw; ++k, m += 2 + wper) {
                kept.wall_history.particle_id.push_back(as_id(m[0]));
                kept.wall_history.wall_index.push_back(static_cast<std::uint32_t>(m[1]));
                kept.wall_history.values.insert(kept.wall_history.values.end(), m + 2, m + 2 + wper);
            }
            const auto ne = static_cast<std::size_t>(*m++);
            for (std::size_t k = 0; k < ne; ++k, m += mesh_record_head + kept_mesh.values_per_record)
                unpack_mesh_record(m, kept_mesh);
        }
    }
    // Cell order for the pair loop's memory access (the serial engine's sort; no history in slots).
    if (s.scene.neighbour.sort_every > 0 && own.size() > 1) own.permute(s.neighbours->cell_order(own));
    s.store = std::move(own);
    d.owned = s.store.size();
    // 5. Ghosts: owned particles within the cut-off of another rank's box.
    d.ghost_send.assign(P, {});
    d.ghost_begin.assign(P, d.owned);
    d.ghost_count.assign(P, 0);
    if (P > 1) {
        d.send.assign(P, {});
        for (std::size_t i = 0; i < d.owned; ++i) {
            const Vec3& c = s.store.position[i];
            for (int r = 0; r < P; ++r)
                if (r != me && d.grid.distance(c, r) < d.ghost_width) {
                    d.ghost_send[static_cast<std::size_t>(r)].push_back(static_cast<std::uint32_t>(i));
                    pack_particle(s.store, i, d.send[static_cast<std::size_t>(r)]);
                }
        }
        count_traffic(d.send, me, d.traffic.rebuild_bytes, d.traffic.rebuild_messages);
        comm.exchange(d.send, d.received);
        for (int r = 0; r < P; ++r) {
            d.ghost_begin[static_cast<std::size_t>(r)] = s.store.size();
            if (r == me) continue;
            const auto& m = d.received[static_cast<std::size_t>(r)];
            const std::size_t n = m.size() / particle_record;
            for (std::size_t k = 0; k < n; ++k) unpack_particle(m.data() + k * particle_record, s.store);
            d.ghost_count[static_cast<std::size_t>(r)] = n;
        }
    }
    s.ghost_begin = d.owned;
    // Mesh candidate rows: the slots were renumbered, so every owned particle's rows are built
    // afresh at the next refresh (ghosts get none: their wall forces are their owner's).
    if (s.meshes.size() > 0) {
        s.meshes.follow_slots(std::vector<std::uint32_t>(d.owned, walls::no_old_slot), s.step);
        import_mesh_history(s.meshes, kept_mesh, s.scene.source_file);  // grouped by (mesh, particle) per sender
    }
    // 6. The list of this rank's pairs, and their history by id.
    neighbour::NeighbourList full;
    s.neighbours->build(s.store, full);
    s.list = owned_pairs(full, s.store.id, d.owned);
    s.dynamics->import_history(s, kept);
    s.displacement_bound = 0.0;
    if (!initial) ++d.rebuilds;
}

void DistributedSimulation::update_ghosts() {
    State& d = *st_;
    SimState& s = *d.s;
    const int P = d.comm->size();
    if (P == 1) return;
    const std::size_t rec = d.rotation ? 9 : 6;
    d.send.resize(P);
    for (int r = 0; r < P; ++r) {
        auto& m = d.send[static_cast<std::size_t>(r)];
        m.clear();
        for (const std::uint32_t i : d.ghost_send[static_cast<std::size_t>(r)]) {
            const Vec3 &x = s.store.position[i], &v = s.store.velocity[i];
            m.insert(m.end(), {x.x, x.y, x.z, v.x, v.y, v.z});
            if (d.rotation) {
                const Vec3& w = s.store.angular_velocity[i];
                m.insert(m.end(), {w.x, w.y, w.z});
            }
        }
    }
    d.received.resize(P);
    for (int r = 0; r < P; ++r) d.received[static_cast<std::size_t>(r)].resize(rec * d.ghost_count[static_cast<std::size_t>(r)]);
    count_traffic(d.send, d.comm->rank(), d.traffic.halo_bytes, d.traffic.halo_messages);
    d.comm->exchange(d.send, d.received, /*known_counts=*/true);
    for (int r = 0; r < P; ++r) {
        if (r == d.comm->rank()) continue;
        const double* m = d.received[static_cast<std::size_t>(r)].data();
        const std::size_t b = d.ghost_begin[static_cast<std::size_t>(r)];
        for (std::size_t k = 0; k < d.ghost_count[static_cast<std::size_t>(r)]; ++k, m += rec) {
            s.store.position[b + k] = {m[0], m[1], m[2]};
            s.store.velocity[b + k] = {m[3], m[4], m[5]};
            if (d.rotation) s.store.angular_velocity[b + k] = {m[6], m[7], m[8]};
        }
    }
}

void DistributedSimulation::return_ghost_forces() {
    State& d = *st_;
    SimState& s = *d.s;
    const int P = d.comm->size(), me = d.comm->rank();
    if (P == 1) return;
    const std::size_t rec = d.rotation ? 6 : 3;
    d.send.resize(P);
    for (int r = 0; r < P; ++r) {
        auto& m = d.send[static_cast<std::size_t>(r)];
        m.clear();
        if (r == me) continue;
        const std::size_t b = d.ghost_begin[static_cast<std::size_t>(r)];
        for (std::size_t k = 0; k < d.ghost_count[static_cast<std::size_t>(r)]; ++k) {
            const Vec3& f = s.store.force[b + k];
            m.insert(m.end(), {f.x, f.y, f.z});
            if (d.rotation) {
                const Vec3& t = s.store.torque[b + k];
                m.insert(m.end(), {t.x, t.y, t.z});
            }
        }
    }
    d.received.resize(P);
    for (int r = 0; r < P; ++r)
        d.received[static_cast<std::size_t>(r)].resize(r == me ? 0 : rec * d.ghost_send[static_cast<std::size_t>(r)].size());
    count_traffic(d.send, d.comm->rank(), d.traffic.halo_bytes, d.traffic.halo_messages);
    d.comm->exchange(d.send, d.received, /*known_counts=*/true);
    for (int r = 0; r < P; ++r) {  // rank order: the same sum on every rerun
        if (r == me) continue;
        const double* m = d.received[static_cast<std::size_t>(r)].data();
        for (const std::uint32_t i : d.ghost_send[static_cast<std::size_t>(r)]) {
            s.store.force[i] += Vec3{m[0], m[1], m[2]};
            if (d.rotation) s.store.torque[i] += Vec3{m[3], m[4], m[5]};
            m += rec;
        }
    }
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
    const double first_kick = s.closing_kick_pending ? s.dt : 0.5 * s.dt;
    s.closing_kick_pending = false;
    integrate::kick_drift(s.store, first_kick, s.dt, s.scene.gravity, s.effects.gravity, d.rotation,
                          /*clear_forces=*/true);
    ++s.step;
    s.time = static_cast<double>(s.step) * s.dt;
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
