#pragma once
/// \file
/// Per-contact history (tangential spring ξ, rolling spring torque M_k) in arrays parallel to the
/// neighbour list's partner array: history[k] belongs to the pair (i, partner[k]). Only the arrays
/// the composed law asks for are allocated (DEM-Engine "ingredients"). A pair that is in the list
/// but not touching has zero history. Wall history is per particle slot and box face.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "screwdem/core/vec3.hpp"
#include "screwdem/neighbour/neighbour_list.hpp"

namespace screwdem::contact {

/// History of particle-particle contacts, keyed by position in NeighbourList::partner.
struct PairHistory {
    std::vector<Vec3> tangential;  ///< ξ [m], accumulated tangential displacement of i relative to j
    std::vector<Vec3> rolling;     ///< M_k [N m], EPSD spring torque on i

    /// Sizes the arrays the law needs to `pairs` entries (zeroing new ones) and frees the others.
    template <class Law>
    void prepare(std::size_t pairs) {
        prepare(pairs, Law::needs_tangential_history, Law::needs_rolling_history);
    }
    /// Same with explicit needs.
    void prepare(std::size_t pairs, bool need_tangential, bool need_rolling) {
        if (need_tangential) tangential.resize(pairs); else std::vector<Vec3>().swap(tangential);
        if (need_rolling) rolling.resize(pairs); else std::vector<Vec3>().swap(rolling);
    }
};

/// Moves history across a neighbour-list rebuild. Pairs are matched by the stable ids of their
/// particles (old_ids[slot] at the old build, new_ids[slot] now); a pair whose slot order flipped
/// gets its history negated (ξ and M_k are quantities of "i relative to j"). Pairs new to the
/// list start at zero. When the slots hold the same ids as at the old build (the usual rebuild:
/// no sort, insertion or removal in between) rows are merged slot by slot, in parallel. When the
/// slots were only permuted since the old build (a cell-order sort: `old_slot_of_new[s]` is the old
/// slot of the particle now in slot s; the caller checks it with slots_permuted()) each new pair
/// is found in its old row, in parallel, without hashing. Otherwise O(P) with a hash map. All
/// three give the same result.
/// True when slot s holds the particle of old slot old_slot_of_new[s] for every s (same count).
bool slots_permuted(const std::vector<std::uint32_t>& old_slot_of_new, const std::vector<std::uint64_t>& old_ids,
                    const std::vector<std::uint64_t>& new_ids);

void transfer_pair_history(const neighbour::NeighbourList& old_list, const std::vector<std::uint64_t>& old_ids,
                           const neighbour::NeighbourList& new_list, const std::vector<std::uint64_t>& new_ids,
                           PairHistory& history, const std::vector<std::uint32_t>* old_slot_of_new = nullptr);

/// History of contacts with the box's six plane faces: entry 6·slot + 2·axis + (0 lower, 1 upper).
/// The simulation must apply the same permutation / swap-removal to it as to the particle store.
struct WallHistory {
    std::vector<Vec3> tangential;  ///< ξ per particle and face [m]
    std::vector<Vec3> rolling;     ///< M_k per particle and face [N m]

    /// Entries per particle.
    static constexpr std::size_t faces = 6;

    /// Sizes the arrays the law needs for n particles (new entries zero).
    template <class Law>
    void prepare(std::size_t n) {
        if (Law::needs_tangential_history) tangential.resize(faces * n); else std::vector<Vec3>().swap(tangential);
        if (Law::needs_rolling_history) rolling.resize(faces * n); else std::vector<Vec3>().swap(rolling);
    }
};

}  // namespace screwdem::contact
