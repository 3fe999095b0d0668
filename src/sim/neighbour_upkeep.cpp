#include "neighbour_upkeep.hpp"

#include <unordered_map>

#include "dynamics.hpp"
#include "screwdem/neighbour/locality.hpp"
#include "sim_state.hpp"

namespace screwdem::sim {

namespace {

/// Old slot (at the last neighbour build) of each slot now, no_old_slot for inserted particles.
std::vector<std::uint32_t> old_slots(const std::vector<std::uint64_t>& old_ids, const std::vector<std::uint64_t>& ids) {
    std::vector<std::uint32_t> old_slot(ids.size());
    if (ids == old_ids) {
        for (std::size_t k = 0; k < old_slot.size(); ++k) old_slot[k] = static_cast<std::uint32_t>(k);
        return old_slot;
    }
    std::unordered_map<std::uint64_t, std::uint32_t> slot_of;
    slot_of.reserve(old_ids.size());
    for (std::size_t k = 0; k < old_ids.size(); ++k) slot_of.emplace(old_ids[k], static_cast<std::uint32_t>(k));
    for (std::size_t k = 0; k < old_slot.size(); ++k) {
        const auto it = slot_of.find(ids[k]);
        old_slot[k] = it == slot_of.end() ? walls::no_old_slot : it->second;
    }
    return old_slot;
}

}  // namespace

bool sort_now(SimState& s, const neighbour::NeighbourList& list, const std::vector<std::uint64_t>& list_ids,
              std::vector<std::uint32_t>& order) {
    const std::uint32_t every = s.scene.neighbour.sort_every;
    if (every == 0 || s.step < s.next_sort_step) return false;
    const neighbour::LocalityPolicy policy;
    if (s.store.size() <= policy.window) {  // no pair can be far (locality.hpp)
        s.next_sort_step = s.step + every;
        return false;
    }
    if (list.offset.size() != s.store.size() + 1 || list_ids != s.store.id) return false;
    std::vector<std::uint32_t> o = s.neighbours->cell_order(s.store);
    const neighbour::Locality l = neighbour::measure_locality(list, o, policy);
    s.next_sort_step = s.step + every;
    if (!l.decayed) return false;
    order = std::move(o);
    return true;
}

void follow_slots(SimState& s) {
    neighbour::NeighbourList old_list = s.list;
    std::vector<std::uint64_t> old_ids = s.neighbours->ids_at_build();
    if (s.has_box_walls || !s.neighbours->follow_slots(s.store, s.list)) {
        rebuild(s, true);
        return;
    }
    if (s.meshes.size() > 0) {
        s.meshes.follow_slots(old_slots(old_ids, s.store.id), s.step);
        s.meshes.refresh(s.store, s.skin, s.threads);
    }
    s.dynamics->after_rebuild(s, old_list, old_ids, nullptr);
}

void rebuild(SimState& s, bool allow_sort, std::vector<std::uint32_t>* sort_order) {
    neighbour::NeighbourList old_list = std::move(s.list);
    std::vector<std::uint64_t> old_ids = s.neighbours->ids_at_build();
    std::vector<std::uint32_t> order;  // old slot of each new slot, when the sort is the only change
    bool only_permuted = false;
    if (allow_sort) {
        if (sort_order != nullptr && !sort_order->empty()) order = std::move(*sort_order);
        if (!order.empty() || sort_now(s, old_list, old_ids, order)) {
            only_permuted = s.store.id == old_ids;  // no insertion or removal since the last build
            s.store.permute(order);
            ++s.sort_count;
        }
    }
    if (s.box.any_periodic())
        for (auto& x : s.store.position) x = s.box.wrap(x);
    s.list = {};
    s.neighbours->build(s.store, s.list);
    s.displacement_bound = 0.0;
    if (s.meshes.size() > 0) {
        // The mesh candidate rows are kept per particle (WallCandidates): they follow the
        // particles to their new slots, and only rows past their allowance are rebuilt.
        s.meshes.follow_slots(only_permuted ? order : old_slots(old_ids, s.store.id), s.step);
        s.meshes.refresh(s.store, s.skin, s.threads);
    }
    s.dynamics->after_rebuild(s, old_list, old_ids, only_permuted ? &order : nullptr);
}

}  // namespace screwdem::sim
