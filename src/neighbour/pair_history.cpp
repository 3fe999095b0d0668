#include "screwdem/neighbour/pair_history.hpp"

#include <algorithm>
#include <bit>

#include "screwdem/core/parallel_thresholds.hpp"

namespace screwdem::neighbour {

namespace {

constexpr std::uint32_t no_slot = 0xFFFFFFFFu;

/// Open-addressing (linear probing) map from stable id to slot, load factor ≤ 1/2. Faster than
/// std::unordered_map here because it is one flat array built once per rebuild.
class IdToSlot {
public:
    explicit IdToSlot(std::span<const std::uint64_t> ids) {
        const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * ids.size()));
        shift_ = 64 - std::countr_zero(capacity);
        mask_ = capacity - 1;
        table_.assign(capacity, Entry{0, no_slot});
        for (std::size_t s = 0; s < ids.size(); ++s) {
            std::size_t h = hash(ids[s]);
            while (table_[h].slot != no_slot) h = (h + 1) & mask_;
            table_[h] = {ids[s], static_cast<std::uint32_t>(s)};
        }
    }
    std::uint32_t find(std::uint64_t id) const {
        for (std::size_t h = hash(id);; h = (h + 1) & mask_) {
            if (table_[h].slot == no_slot) return no_slot;
            if (table_[h].id == id) return table_[h].slot;
        }
    }

private:
    struct Entry {
        std::uint64_t id;
        std::uint32_t slot;
    };
    // Fibonacci hashing (Knuth, TAOCP vol. 3, sec. 6.4): spreads consecutive ids over the table.
    std::size_t hash(std::uint64_t id) const {
        return static_cast<std::size_t>((id * 0x9E3779B97F4A7C15ull) >> shift_) & mask_;
    }
    std::vector<Entry> table_;
    int shift_ = 0;
    std::size_t mask_ = 0;
};

}  // namespace

std::vector<PairKey> pair_keys(const NeighbourList& list, std::span<const std::uint64_t> ids_by_slot) {
    std::vector<PairKey> keys;
    keys.reserve(list.partner.size());
    const std::size_t rows = list.offset.empty() ? 0 : list.offset.size() - 1;
    for (std::size_t i = 0; i < rows; ++i)
        for (std::uint32_t p = list.offset[i]; p < list.offset[i + 1]; ++p)
            keys.push_back({ids_by_slot[i], ids_by_slot[list.partner[p]]});
    return keys;
}

bool slots_permuted(const std::vector<std::uint32_t>& old_slot_of_new, const std::vector<std::uint64_t>& old_ids,
                    const std::vector<std::uint64_t>& new_ids) {
    if (old_slot_of_new.size() != new_ids.size() || old_ids.size() != new_ids.size()) return false;
    for (std::size_t s = 0; s < new_ids.size(); ++s)
        if (old_slot_of_new[s] >= old_ids.size() || old_ids[old_slot_of_new[s]] != new_ids[s]) return false;
    return true;
}

namespace {

std::size_t rows_of(const NeighbourList& list) { return list.offset.empty() ? 0 : list.offset.size() - 1; }

bool ascending_rows(const NeighbourList& list) {
    const std::int64_t n = static_cast<std::int64_t>(rows_of(list));
    int descending = 0;  // a pass over the list at every rebuild: in parallel
#pragma omp parallel for schedule(static) \
    reduction(|                           \
              : descending) if (n >= static_cast <std::int64_t>(core::parallel_min_list_particles))
    for (std::int64_t i = 0; i < n; ++i)
        for (std::uint32_t k = list.offset[i] + 1; k < list.offset[i + 1]; ++k)
            descending |= list.partner[k] <= list.partner[k - 1];
    return descending == 0;
}

/// Fills the sources of `new_list` row by row, rows in parallel (each row writes only its own
/// targets: the map does not depend on the thread count).
template <class Row>
void by_rows(const NeighbourList& new_list, Row&& row) {
    const std::int64_t n = static_cast<std::int64_t>(rows_of(new_list));
#pragma omp parallel for schedule(static) if (n >= static_cast <std::int64_t>(core::parallel_min_list_particles))
    for (std::int64_t i = 0; i < n; ++i) row(static_cast<std::uint32_t>(i));
}

/// Entry of the pair (row, partner) in `list`, or HistoryRemap::none. Rows are short (about a
/// dozen partners), so a linear scan beats a binary search and needs no order.
std::uint32_t find_pair(const NeighbourList& list, std::uint32_t row, std::uint32_t partner) {
    if (row >= rows_of(list)) return HistoryRemap::none;
    for (std::uint32_t q = list.offset[row]; q < list.offset[row + 1]; ++q)
        if (list.partner[q] == partner) return q;
    return HistoryRemap::none;
}

/// Same particles in the same slots (a rebuild between sorts, the common case): a pair keeps its
/// row (the smaller slot), so each new row is merged with the old row of the same slot, both
/// ascending. O(pairs), no hashing.
void merge_same_slots(const NeighbourList& old_list, const NeighbourList& new_list, std::vector<std::uint32_t>& src) {
    by_rows(new_list, [&](std::uint32_t i) {
        std::uint32_t ko = old_list.offset[i];
        const std::uint32_t ko_end = old_list.offset[i + 1];
        for (std::uint32_t k = new_list.offset[i]; k < new_list.offset[i + 1]; ++k) {
            const std::uint32_t j = new_list.partner[k];
            while (ko < ko_end && old_list.partner[ko] < j) ++ko;
            if (ko == ko_end) break;
            if (old_list.partner[ko] == j) src[k] = ko << 1;
        }
    });
}

/// Slots permuted since the old build (a sort): the pair (i, j) of new row i was in the old row of
/// the smaller of its old slots, oriented the same way when old_slot[i] < old_slot[j] and reversed
/// otherwise.
void follow_permutation(const NeighbourList& old_list, const NeighbourList& new_list,
                        const std::vector<std::uint32_t>& old_slot, std::vector<std::uint32_t>& src) {
    by_rows(new_list, [&](std::uint32_t i) {
        const std::uint32_t oi = old_slot[i];
        for (std::uint32_t k = new_list.offset[i]; k < new_list.offset[i + 1]; ++k) {
            const std::uint32_t oj = old_slot[new_list.partner[k]];
            const bool same_way = oi < oj;
            const std::uint32_t ko = same_way ? find_pair(old_list, oi, oj) : find_pair(old_list, oj, oi);
            if (ko != HistoryRemap::none) src[k] = (ko << 1) | (same_way ? 0u : 1u);
        }
    });
}

/// Any other change (insertion, removal, followed slots): the old slot of each particle by id,
/// then each new pair (a, b) is looked for as (a, b) in the old row of a, else as (b, a) in the
/// old row of b (reversed).
void look_up_by_ids(const NeighbourList& old_list, std::span<const std::uint64_t> old_ids, const NeighbourList& new_list,
                    std::span<const std::uint64_t> new_ids, std::vector<std::uint32_t>& src) {
    const IdToSlot lookup(old_ids);
    std::vector<std::uint32_t> old_slot(new_ids.size());
    for (std::size_t s = 0; s < new_ids.size(); ++s) old_slot[s] = lookup.find(new_ids[s]);
    by_rows(new_list, [&](std::uint32_t i) {
        const std::uint32_t oi = old_slot[i];
        if (oi == no_slot) return;
        for (std::uint32_t k = new_list.offset[i]; k < new_list.offset[i + 1]; ++k) {
            const std::uint32_t oj = old_slot[new_list.partner[k]];
            if (oj == no_slot) continue;
            std::uint32_t ko = find_pair(old_list, oi, oj);
            if (ko != HistoryRemap::none) {
                src[k] = ko << 1;
            } else if ((ko = find_pair(old_list, oj, oi)) != HistoryRemap::none) {
                src[k] = (ko << 1) | 1u;
            }
        }
    });
}

}  // namespace

HistoryRemap HistoryRemap::pairs(const NeighbourList& old_list, std::span<const std::uint64_t> old_ids,
                                 const NeighbourList& new_list, std::span<const std::uint64_t> new_ids,
                                 const std::vector<std::uint32_t>* old_slot_of_new) {
    HistoryRemap r;
    r.source_size_ = old_list.partner.size();
    r.source_.assign(new_list.partner.size(), none);
    if (new_list.offset.empty()) return r;
    const std::size_t n_new = rows_of(new_list), n_old = rows_of(old_list);
    const bool same_ids = old_ids.size() == new_ids.size() && std::equal(old_ids.begin(), old_ids.end(), new_ids.begin());
    if (same_ids && n_old == n_new && ascending_rows(old_list) && ascending_rows(new_list)) {
        merge_same_slots(old_list, new_list, r.source_);
    } else if (old_slot_of_new && old_slot_of_new->size() == n_new && n_old == n_new) {
        follow_permutation(old_list, new_list, *old_slot_of_new, r.source_);
    } else {
        look_up_by_ids(old_list, old_ids, new_list, new_ids, r.source_);
        r.live_only_ = true;
    }
    return r;
}

HistoryRemap HistoryRemap::pairs(std::span<const PairKey> source, const NeighbourList& new_list,
                                 std::span<const std::uint64_t> new_ids) {
    HistoryRemap r;
    r.source_size_ = source.size();
    r.source_.assign(new_list.partner.size(), none);
    const IdToSlot lookup(new_ids);
    for (std::size_t k = 0; k < source.size(); ++k) {
        const std::uint32_t a = lookup.find(source[k].id_i), b = lookup.find(source[k].id_j);
        if (a == no_slot || b == no_slot || a == b) continue;
        const bool flipped = a > b;
        const std::uint32_t q = flipped ? find_pair(new_list, b, a) : find_pair(new_list, a, b);
        if (q != none) r.source_[q] = (static_cast<std::uint32_t>(k) << 1) | (flipped ? 1u : 0u);
    }
    return r;
}

HistoryRemap HistoryRemap::particles(std::size_t per, std::span<const std::uint64_t> old_ids,
                                     std::span<const std::uint64_t> new_ids,
                                     const std::vector<std::uint32_t>* old_slot_of_new) {
    HistoryRemap r;
    r.source_size_ = per * old_ids.size();
    r.source_.assign(per * new_ids.size(), none);
    if (old_ids.size() == new_ids.size() && std::equal(old_ids.begin(), old_ids.end(), new_ids.begin())) {
        for (std::size_t t = 0; t < r.source_.size(); ++t) r.source_[t] = static_cast<std::uint32_t>(t) << 1;
        r.identity_ = true;
        return r;
    }
    std::vector<std::uint32_t> old_slot;
    if (old_slot_of_new && old_slot_of_new->size() == new_ids.size()) {
        old_slot = *old_slot_of_new;
    } else {
        const IdToSlot lookup(old_ids);
        old_slot.resize(new_ids.size());
        for (std::size_t s = 0; s < new_ids.size(); ++s) old_slot[s] = lookup.find(new_ids[s]);
    }
    for (std::size_t s = 0; s < new_ids.size(); ++s)
        if (old_slot[s] != no_slot)
            for (std::size_t q = 0; q < per; ++q)
                r.source_[per * s + q] = static_cast<std::uint32_t>(per * old_slot[s] + q) << 1;
    return r;
}

HistoryRemap HistoryRemap::particles(std::size_t per, std::span<const std::uint64_t> ids,
                                     std::span<const std::uint32_t> entry, std::span<const std::uint64_t> new_ids) {
    HistoryRemap r;
    r.source_size_ = ids.size();
    r.source_.assign(per * new_ids.size(), none);
    const IdToSlot lookup(new_ids);
    for (std::size_t k = 0; k < ids.size(); ++k) {
        const std::uint32_t s = lookup.find(ids[k]);
        if (s != no_slot && entry[k] < per) r.source_[per * s + entry[k]] = static_cast<std::uint32_t>(k) << 1;
    }
    return r;
}

std::size_t HistoryRemap::dropped() const {
    std::size_t mapped = 0;
    for (const std::uint32_t s : source_) mapped += s != none && (s >> 1) < source_size_;
    return source_size_ - std::min(mapped, source_size_);
}

}  // namespace screwdem::neighbour
