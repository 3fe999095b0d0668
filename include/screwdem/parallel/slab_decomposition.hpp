#pragma once
/// \file
/// Slab domain decomposition along one axis: rank r owns the particles whose coordinate on the
/// axis lies in [cut[r], cut[r+1]). Cuts are chosen from measured work (a histogram of work along
/// the axis, summed over ranks) so that every slab holds the same work; the choice is a pure
/// function of the histogram, hence identical on every rank and on every rerun. Ghosts: a rank
/// holds copies of the particles of other ranks within `ghost_width` of its slab (periodic axes
/// measured across the boundary).

#include <cstdint>
#include <span>
#include <vector>

#include "screwdem/domain/box.hpp"

namespace screwdem::parallel {

/// The slabs of one decomposition.
struct Slabs {
    int axis = 0;               ///< decomposed axis (0 x, 1 y, 2 z)
    double lo = 0.0, hi = 1.0;  ///< the domain's extent on the axis [m]
    bool periodic = false;      ///< the axis is periodic
    std::vector<double> cut;    ///< ranks + 1 positions, cut[0] = lo, cut[ranks] = hi [m]

    /// Number of slabs (ranks).
    int count() const { return static_cast<int>(cut.size()) - 1; }
    /// Rank owning coordinate c [m] (wrapped into [lo, hi) on a periodic axis, clamped otherwise).
    int owner(double c) const;
    /// Distance [m] along the axis from coordinate c to slab r (0 inside; across the boundary on
    /// a periodic axis, whichever way is shorter).
    double distance(double c, int r) const;
};

/// Equal slabs of [lo, hi) (the start before any work was measured).
Slabs equal_slabs(const domain::Box& box, int axis, int ranks);

/// Cuts that split `work` (bins of equal width over [lo, hi), summed over ranks) into `ranks` slabs
/// of equal work: cut r is where the cumulative work reaches r/ranks of the total, interpolated
/// linearly inside its bin. No work at all gives equal slabs.
Slabs balanced_slabs(const domain::Box& box, int axis, int ranks, std::span<const std::uint64_t> work);

/// The axis to decompose: the longest extent of the box (the first of equals).
int longest_axis(const domain::Box& box);

/// Histogram bin of coordinate c [m] among `bins` bins over [lo, hi) (wrapped or clamped as owner()).
std::size_t work_bin(const Slabs& s, double c, std::size_t bins);

/// Largest slab work over the mean slab work (1 = perfect balance), from per-rank work.
double imbalance(std::span<const double> work_per_rank);

}  // namespace screwdem::parallel
