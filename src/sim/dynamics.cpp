#include "dynamics.hpp"

#include <algorithm>

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

#include "screwdem/contact/effects.hpp"
#include "screwdem/contact/history.hpp"
#include "screwdem/contact/wall_forces.hpp"
#include "contact_inputs.hpp"
#include "screwdem/neighbour/pair_history.hpp"
#include "sim_state.hpp"

namespace screwdem::sim {

namespace {

template <class Law>
class LawDynamics final : public Dynamics {
public:
    contact::ContactStats forces(SimState& s, bool want_energy, contact::ContactStats& wall_stats,
                                 bool forces_cleared) override {
        std::vector<contact::RecordedContact>* record = nullptr;
        if (s.record_contacts) {
            s.recorded.clear();
            record = &s.recorded;
            want_energy = true;
        }
        // The box walls are added range by range inside the pair-force region, once each range's
        // pair forces are complete (one parallel region per step fewer); statistics and records
        // merge in range order, so results stay bit-identical for a given thread count.
        const contact::BoxWallPass<Law> box_walls(s.store, s.box, s.wall_material, wall_history_, s.table, s.params,
                                                  want_energy, s.has_box_walls ? &wall_candidates_ : nullptr);
        const bool with_box_walls = s.has_box_walls && !box_walls.empty();
        if (with_box_walls) {
            box_wall_stats_.assign(static_cast<std::size_t>(max_ranges()), contact::ContactStats{});
            box_wall_records_.assign(record ? box_wall_stats_.size() : 0, {});
            for (std::size_t c = 0; c < box_wall_records_.size(); ++c)
                box_wall_stats_[c].record = &box_wall_records_[c];
        }
        auto rows_done = [&](int range, std::uint32_t b, std::uint32_t e) {
            if (with_box_walls) box_walls.add_slots(b, e, box_wall_stats_[static_cast<std::size_t>(range)]);
        };
        contact::PairRequest request;
        request.energy = want_energy;
        request.record = record;
        request.zero_first = !forces_cleared;
        if (with_box_walls) request.row_work = box_wall_work();
        contact::ContactStats st = contact::compute_pair_forces<Law>({s.store, s.list, pair_history_, s.table, s.box,
                                                                      s.params},
                                                                     scratch_, request, rows_done);
        wall_stats = {};
        if (with_box_walls) {
            for (auto& ws : box_wall_stats_) {
                ws.record = nullptr;
                wall_stats.merge(ws);
            }
            for (const auto& r : box_wall_records_) record->insert(record->end(), r.begin(), r.end());
            st.merge(wall_stats);
        }
        if (s.meshes.size() > 0) {
            StageClock clock;  // mesh contacts count as "walls" in the timing breakdown
            walls::MeshContactLaw<Law> law{&s.store, &s.table, s.params};
            walls::WallContactStats ms;
            if (record) {
                // Sampling steps only: the same law, plus a record of each contact (coarse-graining,
                // snapshot contact lists) naming the mesh it touches.
                struct Recording {
                    walls::MeshContactLaw<Law>& law;
                    std::vector<contact::RecordedContact>* record;
                    std::int32_t wall = 0;
                    void begin_wall(std::size_t w) { wall = contact::box_face_count + static_cast<std::int32_t>(w); }
                    walls::WallForce operator()(std::size_t slot, const Vec3& c, const Vec3& n, double delta,
                                                const Vec3& wall_velocity, walls::MeshContactHistory& h,
                                                walls::WallMaterialPair m) {
                        const walls::WallForce f = law(slot, c, n, delta, wall_velocity, h, m);
                        record->push_back({static_cast<std::uint32_t>(slot), -1, c, f.force, delta, wall});
                        return f;
                    }
                } recording{law, record};
                ms = s.meshes.evaluate(s.store, recording, s.step, s.sampling);
            } else {
                ms = s.meshes.evaluate(s.store, law, s.step, s.sampling, mesh_threads(s.store.size()));
            }
            wall_stats.contacts += ms.contacts;
            wall_stats.max_overlap_ratio = std::max(wall_stats.max_overlap_ratio, ms.max_relative_overlap);
            st.contacts += ms.contacts;
            st.max_overlap_ratio = std::max(st.max_overlap_ratio, ms.max_relative_overlap);
            s.timing.walls += clock.lap();
        }
        return st;
    }

    contact::ContactStats forces_at_rest(SimState& s, contact::ContactStats& wall_stats) override {
        // dt = 0: no spring increment v_t dt; the copies undo the projection, the Coulomb reset and
        // the zeroing of pairs apart, so the history is untouched bit for bit.
        const contact::PairHistory pair_history = pair_history_;
        const contact::WallHistory wall_history = wall_history_;
        const double dt = s.params.dt;
        s.params.dt = 0.0;
        const contact::ContactStats st = forces(s, true, wall_stats, false);
        s.params.dt = dt;
        pair_history_ = pair_history;
        wall_history_ = wall_history;
        return st;
    }

    void after_rebuild(SimState& s, const neighbour::NeighbourList& old_list, const std::vector<std::uint64_t>& old_ids,
                       const std::vector<std::uint32_t>* old_slot_of_new) override {
        if constexpr (Law::needs_tangential_history || Law::needs_rolling_history) {
            // The sort's permutation is checked against the ids once, here, for all histories.
            const auto* order = old_slot_of_new && neighbour::slots_permuted(*old_slot_of_new, old_ids, s.store.id)
                                    ? old_slot_of_new
                                    : nullptr;
            pair_history_.transfer(neighbour::HistoryRemap::pairs(old_list, old_ids, s.list, s.store.id, order));
            if (s.has_box_walls)
                wall_history_.transfer(neighbour::HistoryRemap::particles(contact::box_faces, old_ids, s.store.id, order));
        }
        prepare_histories(s);
    }

    void export_history(const SimState& s, io::Checkpoint& c) const override {
        constexpr std::uint32_t per = contact::ContactHistory::values_per_record<Law>();
        c.pair_history = {};
        c.wall_history = {};
        c.pair_history.values_per_record = per;
        c.wall_history.values_per_record = per;
        if (per == 0) return;
        const auto& ids = s.store.id;
        const std::size_t pairs = s.list.pair_count();  // exact sizes: no growth slack at 10^6 particles
        c.pair_history.id_a.reserve(pairs);
        c.pair_history.id_b.reserve(pairs);
        c.pair_history.values.reserve(per * pairs);
        for (std::size_t i = 0; i + 1 < s.list.offset.size(); ++i)
            for (std::uint32_t k = s.list.offset[i]; k < s.list.offset[i + 1]; ++k) {
                c.pair_history.id_a.push_back(ids[i]);
                c.pair_history.id_b.push_back(ids[s.list.partner[k]]);
                pair_history_.append_record(k, c.pair_history.values);
            }
        if (!s.has_box_walls) return;
        const std::size_t records = contact::box_faces * s.store.size();
        c.wall_history.particle_id.reserve(records);
        c.wall_history.wall_index.reserve(records);
        c.wall_history.values.reserve(per * records);
        for (std::size_t i = 0; i < s.store.size(); ++i)
            for (std::uint32_t q = 0; q < contact::box_faces; ++q) {
                c.wall_history.particle_id.push_back(ids[i]);
                c.wall_history.wall_index.push_back(q);
                wall_history_.append_record(contact::box_faces * i + q, c.wall_history.values);
            }
    }

    void import_history(SimState& s, const io::Checkpoint& c) override {
        prepare_histories(s);
        const std::uint32_t per = c.pair_history.values_per_record;
        if (per == 0) return;
        constexpr bool t = Law::needs_tangential_history, r = Law::needs_rolling_history;
        std::vector<neighbour::PairKey> keys(c.pair_history.id_a.size());
        for (std::size_t k = 0; k < keys.size(); ++k) keys[k] = {c.pair_history.id_a[k], c.pair_history.id_b[k]};
        pair_history_ = contact::ContactHistory::of_records(c.pair_history.values, per, keys.size(), t, r);
        pair_history_.transfer(neighbour::HistoryRemap::pairs(keys, s.list, s.store.id));
        if (s.has_box_walls) {
            const auto& w = c.wall_history;
            wall_history_ = contact::ContactHistory::of_records(w.values, per, w.particle_id.size(), t, r);
            wall_history_.transfer(
                neighbour::HistoryRemap::particles(contact::box_faces, w.particle_id, w.wall_index, s.store.id));
            contact::zero_far_wall_history(wall_history_, wall_candidates_, s.store.size());
        }
        size_histories(s);  // no records: zero history of the right size
    }

    bool exerts_torque() const override { return Law::exerts_torque; }
    std::string describe() const override { return Law::describe(); }
    std::size_t memory_bytes() const override {
        std::size_t b = pair_history_.memory_bytes() + wall_history_.memory_bytes();
        for (const auto& f : scratch_.force) b += sizeof(Vec3) * f.capacity();
        for (const auto& t : scratch_.torque) b += sizeof(Vec3) * t.capacity();
        return b;
    }

private:
    /// The box walls' share of the work, for the split into ranges (the floor's candidates are the
    /// bottom cells, all in the first range: without this that range does ~3.5 % more work and the
    /// other thread waits for it).
    contact::RowWork box_wall_work() const {
        return {wall_candidates_.data(), wall_candidates_.size(), box_wall_candidate_weight};
    }
    /// Cost of a wall candidate in candidate pairs: perf of cases/bench/box.toml at 2 threads gave
    /// 345 samples for its 465 floor candidates against 9818 for its ~66,000 candidate pairs
    /// (0.74 against 0.149 samples each: ≈ 5).
    static constexpr double box_wall_candidate_weight = 5.0;

    /// Most ranges compute_pair_forces can use (its rows_done numbers them below this).
    static int max_ranges() {
#ifdef SCREWDEM_HAVE_OPENMP
        return std::max(1, omp_get_max_threads());
#else
        return 1;
#endif
    }

    /// Threads for the mesh contacts (not on recording steps: the recording law appends to one list).
    static int mesh_threads(std::size_t n) {
#ifdef SCREWDEM_HAVE_OPENMP
        return n >= contact::parallel_min_particles ? omp_get_max_threads() : 1;
#else
        (void)n;
        return 1;
#endif
    }

    /// Sizes the histories for the current list and particles and refreshes the wall candidates.
    void prepare_histories(SimState& s) {
        size_histories(s);
        refresh_wall_candidates(s);
    }
    void size_histories(const SimState& s) {
        pair_history_.template prepare<Law>(s.list.pair_count());
        wall_history_.template prepare<Law>(s.has_box_walls ? contact::box_faces * s.store.size() : 0);
    }

    /// Box walls: only particles within a skin of a wall face are visited between rebuilds.
    void refresh_wall_candidates(const SimState& s) {
        wall_candidates_.clear();
        if (!s.has_box_walls) return;
        wall_candidates_ = contact::wall_candidates(s.store, s.box, s.skin);
        // Ghosts (distributed runs): their owner adds their wall forces.
        if (s.ghost_begin < s.store.size())
            std::erase_if(wall_candidates_, [&](std::uint32_t i) { return i >= s.ghost_begin; });
        contact::zero_far_wall_history(wall_history_, wall_candidates_, s.store.size());
    }

    std::vector<std::uint32_t> wall_candidates_;
    std::vector<contact::ContactStats> box_wall_stats_;                    ///< per range, this step
    std::vector<std::vector<contact::RecordedContact>> box_wall_records_;  ///< per range, sampling steps
    contact::PairHistory pair_history_;
    contact::WallHistory wall_history_;
    contact::ForceScratch scratch_;
};

}  // namespace

std::unique_ptr<Dynamics> make_dynamics(const SimState& s) {
    std::unique_ptr<Dynamics> d;
    contact::dispatch_contact_law(law_choice_of(s.scene.contact), s.effects,
                                  [&](auto law) { d = std::make_unique<LawDynamics<decltype(law)>>(); });
    return d;
}

}  // namespace screwdem::sim
