#pragma once
/// \file
/// Re-keying of contact history by stable ids (STYLE.md principle 5): the one map that says, for
/// each entry of a history after a change, which entry it was before. It serves every history
/// kept in arrays — particle pairs (parallel to NeighbourList::partner) across rebuilds, sorts,
/// insertion and removal, and per-particle entries (box faces: `per` entries per slot) — and the
/// records of a checkpoint. contact::ContactHistory::transfer applies it.
///
/// Orientation: entry p of row i with partner j is the quantity of "i relative to j". When the
/// new list stores the pair the other way round (the slot order of the two ids flipped), an
/// antisymmetric quantity (tangential displacement ξ_ij = -ξ_ji, relative rotation) changes sign;
/// a symmetric one (e.g. a largest-overlap-so-far) does not. The caller says which.
///
/// A pair no longer in the new list loses its history (it separated beyond the cut-off, so it is
/// not in contact); new pairs and new particles start with zero (value-initialised) history.

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "screwdem/core/parallel_thresholds.hpp"
#include "screwdem/neighbour/neighbour_list.hpp"

namespace screwdem::neighbour {

/// Whether a per-pair quantity changes sign when the pair's two particles are swapped.
enum class PairSymmetry { symmetric, antisymmetric };

/// The stable ids of one pair as stored: id of the row particle and of the partner.
struct PairKey {
    std::uint64_t id_i = 0;  ///< id of the row (first) particle
    std::uint64_t id_j = 0;  ///< id of the partner (second) particle
};

/// Keys of every pair of `list`, in list order (ids_by_slot = ParticleStore::id at build time).
std::vector<PairKey> pair_keys(const NeighbourList& list, std::span<const std::uint64_t> ids_by_slot);

/// True when slot s holds the particle of old slot old_slot_of_new[s] for every s (same count).
bool slots_permuted(const std::vector<std::uint32_t>& old_slot_of_new, const std::vector<std::uint64_t>& old_ids,
                    const std::vector<std::uint64_t>& new_ids);

/// For each entry of a history after a change (the target), the entry it was before (the source)
/// and whether the pair's orientation flipped; or none (a new contact: zero).
class HistoryRemap {
public:
    /// Pair history across a rebuild from `old_list` (slots with ids `old_ids`) to `new_list`
    /// (slots with ids `new_ids`). Same ids in the same slots: rows merged slot by slot (both
    /// lists' rows ascending); slots only permuted (`old_slot_of_new[s]` the old slot of the
    /// particle now in slot s, checked by slots_permuted()): each pair found in its old row;
    /// otherwise the old slots are looked up by id (one hash per particle) and only pairs with
    /// non-zero history are carried. The three give the same history. Rows in parallel.
    static HistoryRemap pairs(const NeighbourList& old_list, std::span<const std::uint64_t> old_ids,
                              const NeighbourList& new_list, std::span<const std::uint64_t> new_ids,
                              const std::vector<std::uint32_t>* old_slot_of_new = nullptr);
    /// Pair history from records keyed by id pairs (a checkpoint) to `new_list`.
    static HistoryRemap pairs(std::span<const PairKey> source, const NeighbourList& new_list,
                              std::span<const std::uint64_t> new_ids);
    /// Per-particle history (`per` entries per slot, entry per·slot + q) when the slots change
    /// from `old_ids` to `new_ids`; `old_slot_of_new` as for pairs (checked by the caller).
    static HistoryRemap particles(std::size_t per, std::span<const std::uint64_t> old_ids,
                                  std::span<const std::uint64_t> new_ids,
                                  const std::vector<std::uint32_t>* old_slot_of_new = nullptr);
    /// Per-particle history from records (record r: particle `ids[r]`, entry `entry[r]` < per).
    static HistoryRemap particles(std::size_t per, std::span<const std::uint64_t> ids,
                                  std::span<const std::uint32_t> entry, std::span<const std::uint64_t> new_ids);

    /// Calls f(target, source, flipped) for every target entry with a source.
    /// Targets without a source are zero. With live_only(), a source whose values are all zero
    /// stays zero (the caller tests that).
    /// Targets in parallel (each call writes only its target) when there are many.
    template <class F>
    void for_each(F&& f) const {
        const std::int64_t n = static_cast<std::int64_t>(source_.size());
#pragma omp parallel for schedule(static) if (n >= static_cast <std::int64_t>(core::parallel_min_list_particles))
        for (std::int64_t t = 0; t < n; ++t)
            if (source_[t] != none) f(static_cast<std::size_t>(t), source_[t] >> 1, (source_[t] & 1u) != 0u);
    }

    /// Replaces `history` (one entry per source) by one entry per target: values follow their
    /// key (negated if antisymmetric and flipped), new entries get T{}. Throws std::logic_error if
    /// `history` does not have one entry per source.
    template <class T>
    void apply(std::vector<T>& history, PairSymmetry symmetry) const {
        if (identity_) return history.resize(source_.size(), T{});
        check_source(history.size());
        std::vector<T> out(source_.size(), T{});
        for_each([&](std::size_t t, std::uint32_t s, bool flip) {
            if (live_only_ && history[s] == T{}) return;
            out[t] = (flip && symmetry == PairSymmetry::antisymmetric) ? T(-history[s]) : history[s];
        });
        history.swap(out);
    }

    /// Throws std::logic_error unless `entries` is the number of source entries.
    void check_source(std::size_t entries) const {
        if (entries != source_size_)
            throw std::logic_error("HistoryRemap: history has " + std::to_string(entries) + " entries for " +
                                   std::to_string(source_size_) + " source entries");
    }

    /// Every target is the source of the same index (nothing moves; new entries at the end, and
    /// apply() only resizes).
    bool identity() const { return identity_; }
    /// Sources whose values are carried only when not all zero (the id-lookup path).
    bool live_only() const { return live_only_; }
    /// Number of source entries.
    std::size_t source_size() const { return source_size_; }
    /// Number of entries after the change.
    std::size_t target_size() const { return source_.size(); }
    /// Source entries that have no target (particle removed or pair out of range).
    std::size_t dropped() const;

    /// Marks a target without a source.
    static constexpr std::uint32_t none = 0xFFFFFFFFu;

private:
    std::vector<std::uint32_t> source_;  // per target: (source index << 1) | flipped, or none
    std::size_t source_size_ = 0;
    bool identity_ = false;
    bool live_only_ = false;
};

}  // namespace screwdem::neighbour
