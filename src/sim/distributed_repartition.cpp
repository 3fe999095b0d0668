// The repartition of the decomposed simulation, at set-up and at every neighbour rebuild: cuts
// balanced on the measured work, owned particles and their contact history migrated to their
// new owners, ghosts sent afresh, this rank's pair list and history rebuilt.
#include <algorithm>
#include <array>
#include <span>
#include <stdexcept>
#include <unordered_map>

#include "checkpoint_state.hpp"
#include "distributed_state.hpp"
#include "dynamics.hpp"
#include "sim_state.hpp"

namespace screwdem::sim {

using namespace distributed;

namespace {

/// Measured work of the particles held here: 1 per particle plus 1 per touching pair, the pair
/// counted at its particle of lower id (where it is evaluated), plus 1 per candidate triangle of
/// the particle's mesh rows (the narrow phase's work); and its histograms along the divided axes
/// (bins_per_rank per slab of a divided axis, none else), all three in one array.
struct WorkMeasure {
    std::vector<std::uint64_t> weight;  ///< per particle [0, n_local)
    std::vector<std::uint64_t> work;    ///< the histograms, axis a at [first[a], first[a + 1])
    std::array<std::size_t, 4> first{0, 0, 0, 0};
};

WorkMeasure measure_work(const SimState& s, const parallel::Grid& grid, std::size_t n_local) {
    WorkMeasure w;
    const std::array<int, 3> dims = grid.dims();
    for (std::size_t a = 0; a < 3; ++a) w.first[a + 1] = w.first[a] + (dims[a] > 1 ? bins_per_rank * dims[a] : 0);
    w.work.assign(w.first[3], 0);
    w.weight.assign(n_local, 1);
    const auto& x = s.store.position;
    for (std::size_t i = 0; i + 1 < s.list.offset.size(); ++i)
        for (std::uint32_t k = s.list.offset[i]; k < s.list.offset[i + 1]; ++k) {
            const std::uint32_t j = s.list.partner[k];
            const double rs = s.store.radius[i] + s.store.radius[j];
            if (norm2(s.box.minimum_image(x[i], x[j])) >= rs * rs) continue;
            const std::size_t lower = s.store.id[i] < s.store.id[j] ? i : j;
            if (lower < n_local) ++w.weight[lower];
        }
    for (std::size_t m = 0; m < s.meshes.size(); ++m) {
        const walls::WallCandidates& c = s.meshes[m].candidates;
        for (std::size_t i = 0; i < std::min(n_local, c.size()); ++i) w.weight[i] += c.count[i];
    }
    for (std::size_t a = 0; a < 3; ++a) {
        const std::size_t bins = w.first[a + 1] - w.first[a];
        if (bins == 0) continue;
        for (std::size_t i = 0; i < n_local; ++i)
            w.work[w.first[a] + parallel::work_bin(grid.axis[a], x[i][static_cast<int>(a)], bins)] += w.weight[i];
    }
    return w;
}

/// The new rank boxes: the fixed cuts of the options, or cuts balanced on the (global) histograms.
void place_cuts(DistributedSimulation::State& d, const domain::Box& box, const WorkMeasure& w) {
    if (!d.options.fixed_cuts.empty()) {
        if (static_cast<int>(d.options.fixed_cuts.size()) != d.comm->size() + 1)
            throw std::invalid_argument("DistributedOptions::fixed_cuts needs ranks + 1 values");
        d.grid.axis[static_cast<std::size_t>(d.fixed_axis)].cut = d.options.fixed_cuts;
        return;
    }
    std::array<std::span<const std::uint64_t>, 3> hist;
    for (std::size_t a = 0; a < 3; ++a)
        hist[a] = std::span<const std::uint64_t>(w.work.data() + w.first[a], w.first[a + 1] - w.first[a]);
    d.grid = parallel::balanced_grid(box, d.grid.dims(), hist);
}

/// One section of a migration message: its records and their count.
struct Section {
    std::vector<double> values;
    std::uint64_t count = 0;
};

/// What travels to one rank at a repartition, in message order.
struct Outgoing {
    Section particles, pairs, walls, mesh;
};

/// What this rank holds after a repartition (before the ghosts): its particles, the pair and
/// box-wall history (by id) of their contacts, their mesh-contact history.
struct Kept {
    particles::ParticleStore store;
    io::Checkpoint history;
    io::MeshHistory mesh;
};

/// Where each record goes: the new owner of a particle id (this rank's particles only).
using Owners = std::unordered_map<std::uint64_t, int>;

/// The particles: kept (with their force: at set-up, the serial set-up's) or packed for their
/// new owner; at set-up nothing travels, every rank keeps its own slab of the full set.
void route_particles(const particles::ParticleStore& store, const std::vector<int>& dest, int me, bool initial,
                     Kept& kept, std::vector<Outgoing>& out, std::uint64_t& migrated) {
    kept.store.reserve(dest.size());
    for (std::size_t i = 0; i < dest.size(); ++i) {
        if (dest[i] == me) {
            append_slot(store, i, kept.store);
        } else if (!initial) {
            Section& m = out[static_cast<std::size_t>(dest[i])].particles;
            pack_particle(store, i, m.values);
            ++m.count;
            ++migrated;
        }
    }
}

/// Pair history goes with the particle of lower id (where the pair is evaluated); entries at
/// the default (apart) are dropped. At set-up every rank keeps every entry it can place.
void route_pair_history(const io::PairHistory& h, const Owners& owner, int me, bool initial, io::PairHistory& kept,
                        std::vector<Outgoing>& out) {
    const std::uint32_t per = h.values_per_record;
    for (std::size_t e = 0; e < h.id_a.size(); ++e) {
        const double* v = h.values.data() + per * e;
        if (all_zero(v, per)) continue;  // apart: the default
        const std::uint64_t a = h.id_a[e], b = h.id_b[e];
        const auto it = owner.find(std::min(a, b));
        if (it == owner.end()) continue;  // (set-up: a pair of ghosts-to-be; never otherwise)
        const int r = it->second;
        if (r == me || initial) {
            kept.id_a.push_back(a);
            kept.id_b.push_back(b);
            kept.values.insert(kept.values.end(), v, v + per);
        } else {
            Section& m = out[static_cast<std::size_t>(r)].pairs;
            m.values.push_back(as_double(a));
            m.values.push_back(as_double(b));
            m.values.insert(m.values.end(), v, v + per);
            ++m.count;
        }
    }
}

/// Box-wall history goes with its particle; a ghost's entry is dropped (its owner has it).
void route_wall_history(const io::WallHistory& h, const Owners& owner, int me, bool initial, io::WallHistory& kept,
                        std::vector<Outgoing>& out) {
    const std::uint32_t per = h.values_per_record;
    for (std::size_t e = 0; e < h.particle_id.size(); ++e) {
        const double* v = h.values.data() + per * e;
        if (all_zero(v, per)) continue;
        const auto it = owner.find(h.particle_id[e]);
        if (it == owner.end()) continue;  // a ghost's entry: its owner has it
        const int r = it->second;
        if (r == me || initial) {
            kept.particle_id.push_back(h.particle_id[e]);
            kept.wall_index.push_back(h.wall_index[e]);
            kept.values.insert(kept.values.end(), v, v + per);
        } else {
            Section& m = out[static_cast<std::size_t>(r)].walls;
            m.values.push_back(as_double(h.particle_id[e]));
            m.values.push_back(static_cast<double>(h.wall_index[e]));
            m.values.insert(m.values.end(), v, v + per);
            ++m.count;
        }
    }
}

/// Mesh-contact history (kept in the meshes, by id; the checkpoint's export): the entries of
/// particles that leave go with them; at set-up every rank keeps those of its own particles.
void route_mesh_history(const io::MeshHistory& h, const Owners& owner, int me, bool initial, io::MeshHistory& kept,
                        std::vector<Outgoing>& out) {
    kept.values_per_record = h.values_per_record;
    for (std::size_t e = 0; e < h.particle_id.size(); ++e) {
        const auto it = owner.find(h.particle_id[e]);
        if (it == owner.end()) continue;
        const int r = it->second;
        if (r == me) {
            copy_mesh_record(h, e, kept);
        } else if (!initial) {
            Section& m = out[static_cast<std::size_t>(r)].mesh;
            pack_mesh_record(h, e, m.values);
            ++m.count;
        }
    }
}

/// Sends every rank its migration message [particles][pair history][wall history][mesh
/// history], each section led by its count, and appends what arrives, in rank order
/// (deterministic slots). Collective.
void exchange_migration(DistributedSimulation::State& d, const std::vector<Outgoing>& out, Kept& kept) {
    const int P = d.comm->size(), me = d.comm->rank();
    d.send.assign(P, {});
    for (int r = 0; r < P; ++r) {
        auto& m = d.send[static_cast<std::size_t>(r)];
        const Outgoing& o = out[static_cast<std::size_t>(r)];
        for (const Section* sec : {&o.particles, &o.pairs, &o.walls, &o.mesh}) {
            m.push_back(static_cast<double>(sec->count));
            m.insert(m.end(), sec->values.begin(), sec->values.end());
        }
    }
    count_traffic(d.send, me, d.traffic.rebuild_bytes, d.traffic.rebuild_messages);
    d.comm->exchange(d.send, d.received);
    io::PairHistory& pairs = kept.history.pair_history;
    io::WallHistory& walls = kept.history.wall_history;
    const std::uint32_t per = pairs.values_per_record, wper = walls.values_per_record;
    for (int r = 0; r < P; ++r) {
        if (r == me) continue;
        const double* m = d.received[static_cast<std::size_t>(r)].data();
        const auto np = static_cast<std::size_t>(*m++);
        for (std::size_t k = 0; k < np; ++k, m += particle_record) unpack_particle(m, kept.store);
        const auto nh = static_cast<std::size_t>(*m++);
        for (std::size_t k = 0; k < nh; ++k, m += 2 + per) {
            pairs.id_a.push_back(as_id(m[0]));
            pairs.id_b.push_back(as_id(m[1]));
            pairs.values.insert(pairs.values.end(), m + 2, m + 2 + per);
        }
        const auto nw = static_cast<std::size_t>(*m++);
        for (std::size_t k = 0; k < nw; ++k, m += 2 + wper) {
            walls.particle_id.push_back(as_id(m[0]));
            walls.wall_index.push_back(static_cast<std::uint32_t>(m[1]));
            walls.values.insert(walls.values.end(), m + 2, m + 2 + wper);
        }
        const auto ne = static_cast<std::size_t>(*m++);
        for (std::size_t k = 0; k < ne; ++k, m += mesh_record_head + kept.mesh.values_per_record)
            unpack_mesh_record(m, kept.mesh);
    }
}

/// Ghosts: the owned particles within the cut-off of another rank's box are sent there; those
/// received are appended after the owned slots, in rank order. Collective.
void exchange_new_ghosts(DistributedSimulation::State& d, SimState& s) {
    const int P = d.comm->size(), me = d.comm->rank();
    d.ghost_send.assign(P, {});
    d.ghost_begin.assign(P, d.owned);
    d.ghost_count.assign(P, 0);
    if (P == 1) return;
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
    d.comm->exchange(d.send, d.received);
    for (int r = 0; r < P; ++r) {
        d.ghost_begin[static_cast<std::size_t>(r)] = s.store.size();
        if (r == me) continue;
        const auto& m = d.received[static_cast<std::size_t>(r)];
        const std::size_t n = m.size() / particle_record;
        for (std::size_t k = 0; k < n; ++k) unpack_particle(m.data() + k * particle_record, s.store);
        d.ghost_count[static_cast<std::size_t>(r)] = n;
    }
}

}  // namespace

void DistributedSimulation::repartition(bool initial) {
    State& d = *st_;
    SimState& s = *d.s;
    parallel::Communicator& comm = *d.comm;
    const int P = comm.size(), me = comm.rank();
    // 1. Measured work along each divided axis. At set-up every rank holds all particles and all
    //    pairs, so its own histograms are the global ones.
    const std::size_t n_local = initial ? s.store.size() : d.owned;
    WorkMeasure w = measure_work(s, d.grid, n_local);
    if (!initial && !w.work.empty()) comm.sum(std::span<std::uint64_t>(w.work));
    place_cuts(d, s.box, w);
    // 2. History keyed by ids, before the slots change (this rank's pairs and its particles' walls).
    io::Checkpoint h;
    s.dynamics->export_history(s, h);
    // 3. Owned particles only, wrapped into the box; the new owner of each.
    truncate(s.store, n_local);
    if (s.box.any_periodic())
        for (auto& x : s.store.position) x = s.box.wrap(x);
    std::vector<int> dest(n_local);
    std::vector<double> rank_work(static_cast<std::size_t>(P), 0.0);
    for (std::size_t i = 0; i < n_local; ++i) {
        dest[i] = d.grid.owner(s.store.position[i]);
        rank_work[static_cast<std::size_t>(dest[i])] += static_cast<double>(w.weight[i]);
    }
    if (!initial) comm.sum(std::span<double>(rank_work));
    d.imbalance = parallel::imbalance(rank_work);
    // 4. What stays and what travels (at set-up nothing travels).
    Owners owner;
    owner.reserve(n_local);
    for (std::size_t i = 0; i < n_local; ++i) owner.emplace(s.store.id[i], dest[i]);
    Kept kept;
    kept.history.pair_history.values_per_record = h.pair_history.values_per_record;
    kept.history.wall_history.values_per_record = h.wall_history.values_per_record;
    std::vector<Outgoing> out(static_cast<std::size_t>(P));
    route_particles(s.store, dest, me, initial, kept, out, d.migrated);
    route_pair_history(h.pair_history, owner, me, initial, kept.history.pair_history, out);
    route_wall_history(h.wall_history, owner, me, initial, kept.history.wall_history, out);
    const io::MeshHistory mh = s.meshes.size() > 0 ? export_mesh_history(s.meshes) : io::MeshHistory{};
    route_mesh_history(mh, owner, me, initial, kept.mesh, out);
    if (!initial && P > 1) exchange_migration(d, out, kept);
    // Cell order for the pair loop's memory access (the serial engine's sort; no history in slots).
    if (s.scene.neighbour.sort_every > 0 && kept.store.size() > 1)
        kept.store.permute(s.neighbours->cell_order(kept.store));
    s.store = std::move(kept.store);
    d.owned = s.store.size();
    // 5. Ghosts.
    exchange_new_ghosts(d, s);
    s.ghost_begin = d.owned;
    // Mesh candidate rows: the slots were renumbered, so every owned particle's rows are built
    // afresh at the next refresh (ghosts get none: their wall forces are their owner's).
    if (s.meshes.size() > 0) {
        s.meshes.follow_slots(std::vector<std::uint32_t>(d.owned, walls::no_old_slot), s.step);
        import_mesh_history(s.meshes, kept.mesh, s.scene.source_file);  // grouped by (mesh, particle) per sender
    }
    // 6. The list of this rank's pairs, and their history by id.
    neighbour::NeighbourList full;
    s.neighbours->build(s.store, full);
    s.list = owned_pairs(full, s.store.id, d.owned);
    s.dynamics->import_history(s, kept.history);
    s.displacement_bound = 0.0;
    if (!initial) ++d.rebuilds;
}

}  // namespace screwdem::sim
