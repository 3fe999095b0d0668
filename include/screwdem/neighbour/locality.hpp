#pragma once
/// \file
/// Memory locality of a neighbour list: the measure that decides when the particles are re-sorted
/// by cell (VerletNeighbours::cell_order).
///
/// The pair loop reads the data of the partner j of every pair of row i. Right after a sort by cell
/// (x fastest) a partner lies in one of the few cell layers around i, so its data were loaded by
/// the rows just before and are still in cache. As particles wander, and as inserted particles are
/// appended and removed ones swapped out, more partners lie far from i in memory, and each such
/// pair costs a cache miss. The measure is the fraction of the list's pairs whose slots are more
/// than `window` apart ("far pairs"); the particles are sorted when that fraction exceeds the
/// fraction the sorted order would give by more than `tolerance`. While the whole particle array
/// spans no more than `window` slots no pair can be far: such a scene (a few thousand particles,
/// which fit in a core's cache anyway) is never re-sorted.
///
/// Both fractions are functions of the pair set and the positions only, never of the clock, the
/// machine or the thread count, so a rerun or a restart takes the same decisions.

#include <cstdint>
#include <span>

#include "screwdem/neighbour/neighbour_list.hpp"

namespace screwdem::neighbour {

/// When locality counts as decayed (see the file comment).
struct LocalityPolicy {
    /// Slots [-]: a partner within this many slots of i is near. 4096 slots of the ≈ 250–600 B a
    /// particle's data take in the pair loop are 1–2.5 MB, within the cache of a core.
    std::uint32_t window = 4096;
    /// Sort when the far fraction now exceeds that of the sorted order by more than this [-]
    /// (2 % of the pairs: a cache miss costs a few times a pair evaluation, so this is a few per
    /// cent of the pair loop, against a sort that costs about one full list build).
    double tolerance = 0.02;
};

/// The far-pair fractions of a list in the current order and in a proposed one.
struct Locality {
    double far_now = 0.0;     ///< fraction of pairs with slots more than window apart, current order [-]
    double far_sorted = 0.0;  ///< the same fraction with the slots of the proposed order [-]
    bool decayed = false;     ///< far_now > far_sorted + tolerance: sort
};

/// Fraction of the pairs of `list` whose slots differ by more than `window` (0 for an empty list).
double far_pair_fraction(const NeighbourList& list, std::uint32_t window);

/// Locality of `list` in the current order and after the permutation `order` (new slot k = old
/// slot order[k], as VerletNeighbours::cell_order returns; order.size() must equal the list's rows).
Locality measure_locality(const NeighbourList& list, std::span<const std::uint32_t> order,
                          const LocalityPolicy& policy = {});

}  // namespace screwdem::neighbour
