#include "screwdem/contact/history.hpp"

#include <unordered_map>

#include "screwdem/core/parallel_thresholds.hpp"

namespace screwdem::contact {

namespace {

struct PairKey {
    std::uint64_t lo, hi;
    bool operator==(const PairKey& o) const { return lo == o.lo && hi == o.hi; }
};
struct PairKeyHash {
    std::size_t operator()(const PairKey& k) const {
        return std::hash<std::uint64_t>()(k.lo * 0x9E3779B97F4A7C15ULL ^ (k.hi + 0x632BE59BD9B4E019ULL));
    }
};

}  // namespace

namespace {

bool ascending_rows(const neighbour::NeighbourList& list) {
    const std::int64_t n = list.offset.empty() ? 0 : static_cast<std::int64_t>(list.offset.size() - 1);
    int descending = 0;  // a pass over the list at every rebuild: in parallel
#pragma omp parallel for schedule(static) reduction(| : descending) if (n >= static_cast<std::int64_t>(core::parallel_min_list_particles))
    for (std::int64_t i = 0; i < n; ++i)
        for (std::uint32_t k = list.offset[i] + 1; k < list.offset[i + 1]; ++k)
            descending |= list.partner[k] <= list.partner[k - 1];
    return descending == 0;
}

/// Builds the history of `new_list` row by row, rows in parallel (each row writes only its own
/// entries: the result does not depend on the thread count). row(i, carry) calls carry(k, ko, sign)
/// for each entry k of new row i that was entry ko of the old list (sign −1: orientation reversed).
template <class Row>
void transfer_by_rows(const neighbour::NeighbourList& new_list, PairHistory& history, Row&& row) {
    const bool has_t = !history.tangential.empty();
    const bool has_r = !history.rolling.empty();
    std::vector<Vec3> t(has_t ? new_list.pair_count() : 0), r(has_r ? new_list.pair_count() : 0);
    const auto carry = [&](std::uint32_t k, std::uint32_t ko, double sign) {
        if (has_t) t[k] = history.tangential[ko] * sign;
        if (has_r) r[k] = history.rolling[ko] * sign;
    };
    const std::int64_t n = static_cast<std::int64_t>(new_list.offset.size() - 1);
#pragma omp parallel for schedule(static) if (n >= static_cast<std::int64_t>(core::parallel_min_list_particles))
    for (std::int64_t i = 0; i < n; ++i) row(static_cast<std::uint32_t>(i), carry);
    history.tangential.swap(t);
    history.rolling.swap(r);
}

/// The common rebuild (same particles in the same slots: no sort, insertion or removal since the
/// last one): a pair keeps its row (the smaller slot), so each new row is merged with the old row
/// of the same slot, both ascending. O(pairs), no hashing.
void transfer_same_slots(const neighbour::NeighbourList& old_list, const neighbour::NeighbourList& new_list,
                         PairHistory& history) {
    transfer_by_rows(new_list, history, [&](std::uint32_t i, const auto& carry) {
        std::uint32_t ko = old_list.offset[i];
        const std::uint32_t ko_end = old_list.offset[i + 1];
        for (std::uint32_t k = new_list.offset[i]; k < new_list.offset[i + 1]; ++k) {
            const std::uint32_t j = new_list.partner[k];
            while (ko < ko_end && old_list.partner[ko] < j) ++ko;
            if (ko == ko_end) break;
            if (old_list.partner[ko] == j) carry(k, ko, 1.0);
        }
    });
}

/// Slots permuted since the old build (a sort): the pair (i, j) of new row i was in the old row of
/// the smaller of its old slots, oriented the same way when old_slot[i] < old_slot[j] and reversed
/// (history negated, as in the hash path) otherwise. Rows are short (a few partners): a linear
/// scan of the old row needs no order in it.
void transfer_permuted(const neighbour::NeighbourList& old_list, const neighbour::NeighbourList& new_list,
                       const std::vector<std::uint32_t>& old_slot, PairHistory& history) {
    transfer_by_rows(new_list, history, [&](std::uint32_t i, const auto& carry) {
        const std::uint32_t oi = old_slot[i];
        for (std::uint32_t k = new_list.offset[i]; k < new_list.offset[i + 1]; ++k) {
            const std::uint32_t oj = old_slot[new_list.partner[k]];
            const bool same_way = oi < oj;
            const std::uint32_t row = same_way ? oi : oj, partner = same_way ? oj : oi;
            for (std::uint32_t ko = old_list.offset[row]; ko < old_list.offset[row + 1]; ++ko)
                if (old_list.partner[ko] == partner) {
                    carry(k, ko, same_way ? 1.0 : -1.0);
                    break;
                }
        }
    });
}

}  // namespace

bool slots_permuted(const std::vector<std::uint32_t>& old_slot_of_new, const std::vector<std::uint64_t>& old_ids,
                    const std::vector<std::uint64_t>& new_ids) {
    if (old_slot_of_new.size() != new_ids.size() || old_ids.size() != new_ids.size()) return false;
    for (std::size_t s = 0; s < new_ids.size(); ++s)
        if (old_slot_of_new[s] >= old_ids.size() || old_ids[old_slot_of_new[s]] != new_ids[s]) return false;
    return true;
}

void transfer_pair_history(const neighbour::NeighbourList& old_list, const std::vector<std::uint64_t>& old_ids,
                           const neighbour::NeighbourList& new_list, const std::vector<std::uint64_t>& new_ids,
                           PairHistory& history, const std::vector<std::uint32_t>* old_slot_of_new) {
    const bool has_t = !history.tangential.empty();
    const bool has_r = !history.rolling.empty();
    const std::size_t new_pairs = new_list.pair_count();
    if (!has_t && !has_r) return;
    if (old_ids == new_ids && !new_list.offset.empty() && old_list.offset.size() == new_list.offset.size() &&
        ascending_rows(old_list) && ascending_rows(new_list)) {
        transfer_same_slots(old_list, new_list, history);
        return;
    }
    const std::size_t n_old_slots = old_list.offset.empty() ? 0 : old_list.offset.size() - 1;
    if (old_slot_of_new && !new_list.offset.empty() && old_slot_of_new->size() == new_list.offset.size() - 1 &&
        n_old_slots == old_slot_of_new->size()) {
        transfer_permuted(old_list, new_list, *old_slot_of_new, history);
        return;
    }
    // Only pairs with non-zero history need to be carried over (touching ones).
    std::unordered_map<PairKey, std::uint32_t, PairKeyHash> where;
    const std::size_t n_old = old_list.offset.empty() ? 0 : old_list.offset.size() - 1;
    for (std::size_t i = 0; i < n_old; ++i)
        for (std::uint32_t k = old_list.offset[i]; k < old_list.offset[i + 1]; ++k) {
            const bool live = (has_t && !(history.tangential[k] == Vec3{})) ||
                              (has_r && !(history.rolling[k] == Vec3{}));
            if (!live) continue;
            const std::uint64_t a = old_ids[i], b = old_ids[old_list.partner[k]];
            where.emplace(PairKey{a, b}, k);
        }
    std::vector<Vec3> t(has_t ? new_pairs : 0), r(has_r ? new_pairs : 0);
    const std::size_t n_new = new_list.offset.empty() ? 0 : new_list.offset.size() - 1;
    if (!where.empty())
        for (std::size_t i = 0; i < n_new; ++i)
            for (std::uint32_t k = new_list.offset[i]; k < new_list.offset[i + 1]; ++k) {
                const std::uint64_t a = new_ids[i], b = new_ids[new_list.partner[k]];
                double sign = 1.0;
                auto it = where.find(PairKey{a, b});
                if (it == where.end()) {
                    it = where.find(PairKey{b, a});
                    sign = -1.0;
                    if (it == where.end()) continue;
                }
                if (has_t) t[k] = history.tangential[it->second] * sign;
                if (has_r) r[k] = history.rolling[it->second] * sign;
            }
    history.tangential.swap(t);
    history.rolling.swap(r);
}

}  // namespace screwdem::contact
