#pragma once
/// \file
/// Domain decomposition into a grid of px × py × pz boxes, one per rank: the product of one set
/// of slabs (slab_decomposition.hpp) per axis, an axis with one slab being undivided. Rank of
/// cell (i, j, k) = i + px (j + py k). The grid's shape is chosen to make the cut area smallest
/// for the extent the particles occupy (grid_dims), so a long, thin feeder is cut along its axis
/// only and a box-like bed in two or three directions. Cuts on each axis balance the work's
/// histogram along that axis (the marginal of the measured work), a pure function of the summed
/// histograms: identical on every rank and rerun. Ghosts: the Euclidean distance from a particle
/// to a rank's box, per axis as Slabs::distance (across the boundary on periodic axes).

#include <array>
#include <cstdint>
#include <span>

#include "screwdem/core/vec3.hpp"
#include "screwdem/domain/box.hpp"
#include "screwdem/parallel/slab_decomposition.hpp"

namespace screwdem::parallel {

/// A grid of rank boxes.
struct Grid {
    std::array<Slabs, 3> axis;  ///< slabs along x, y, z (one slab: the axis is not divided)

    /// Slabs per axis (px, py, pz).
    std::array<int, 3> dims() const { return {axis[0].count(), axis[1].count(), axis[2].count()}; }
    /// Number of ranks, px py pz.
    int count() const { return axis[0].count() * axis[1].count() * axis[2].count(); }
    /// Rank of grid cell c.
    int rank_of(const std::array<int, 3>& c) const { return c[0] + axis[0].count() * (c[1] + axis[1].count() * c[2]); }
    /// Grid cell of rank r.
    std::array<int, 3> cell_of(int r) const {
        const int px = axis[0].count(), py = axis[1].count();
        return {r % px, (r / px) % py, r / (px * py)};
    }
    /// Rank owning position x [m].
    int owner(const Vec3& x) const { return rank_of({axis[0].owner(x.x), axis[1].owner(x.y), axis[2].owner(x.z)}); }
    /// Distance [m] from x to the box of rank r (0 inside).
    double distance(const Vec3& x, int r) const;
};

/// Slabs per axis for `ranks` ranks over a region of the given extent [m] (the particles'
/// bounding box; a periodic axis its period): the factorisation px py pz = ranks with the
/// smallest total cut area Σ_a (p_a − 1) Π_{b≠a} extent_b, ties to the first in (px, py, pz)
/// order. `only_axis` >= 0: all ranks along that axis (a slab decomposition).
std::array<int, 3> grid_dims(int ranks, const Vec3& extent, int only_axis = -1);

/// Equal boxes of the domain for the given dims.
Grid equal_grid(const domain::Box& box, const std::array<int, 3>& dims);

/// Cuts that balance the work along each divided axis: `work[a]` is the histogram over axis a
/// (bins of equal width, summed over ranks), empty for an undivided axis.
Grid balanced_grid(const domain::Box& box, const std::array<int, 3>& dims,
                   const std::array<std::span<const std::uint64_t>, 3>& work);

}  // namespace screwdem::parallel
