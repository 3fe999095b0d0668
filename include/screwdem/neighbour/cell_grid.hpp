#pragma once
/// \file
/// Uniform grid of linked cells over the simulation box (Allen & Tildesley, Computer Simulation of
/// Liquids, 2nd ed. 2017, sec. 5.3). Cells are at least range / reach wide, so every pair closer
/// than `range` lies in cells at most `reach` apart along each axis: the stencil is
/// (2 reach + 1)^3 cells, and reach 2 scans 15.6 range^3 around a particle instead of 27 range^3.
/// Periodic axes wrap the stencil with image shifts of ±L. On walls/open axes the grid spans
/// [lo, hi] and particles outside are clamped into the boundary layer of cells. Clamping is exact:
/// c(x) = clamp(floor((x - lo)/h)) is monotone and changes by at most `reach` between two points
/// closer than range ≤ reach h, so their pair still falls within the stencil. It only costs speed
/// when many particles sit outside the box (the outlet removes particles leaving open faces).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "screwdem/core/vec3.hpp"
#include "screwdem/domain/box.hpp"

namespace screwdem::neighbour {

/// A run of consecutive cells [begin, end) along x, seen through the image shift `shift` [m].
struct CellSegment {
    std::uint32_t begin = 0;  ///< first cell coordinate along x
    std::uint32_t end = 0;    ///< one past the last cell coordinate along x
    double shift = 0.0;       ///< periodic image shift added to the positions in these cells [m]
};

/// Largest supported stencil reach (cells on each side).
inline constexpr int max_reach = 2;

/// The x-segments covering the cells cx-reach .. cx+reach (merged where contiguous).
struct CellSegments {
    std::array<CellSegment, 2 * max_reach + 1> segment{};  ///< the segments, first `count` valid
    int count = 0;                                         ///< number of valid segments
};

/// One neighbour cell coordinate along an axis, with its image shift; cell < 0 means "none".
struct AxisNeighbour {
    int cell = -1;       ///< neighbour cell coordinate, or -1 outside a non-periodic axis
    double shift = 0.0;  ///< periodic image shift [m]
};

/// Linked-cell grid: cell index = cx + nx (cy + ny cz) (x fastest).
class CellGrid {
public:
    /// Default upper bound on the number of cells (32 MiB of cell offsets).
    static constexpr std::size_t default_max_cells = std::size_t{1} << 23;

    CellGrid() = default;
    /// Grid over `box` for pairs closer than `range` [m], with cells at least range / reach wide
    /// (reach in 1..max_reach); if that would exceed `max_cells` cells, cells are enlarged
    /// uniformly (still correct, only slower).
    CellGrid(const domain::Box& box, double range, int reach = 1, std::size_t max_cells = default_max_cells);

    /// Cells along each axis.
    const std::array<int, 3>& counts() const { return n_; }
    /// Total number of cells.
    std::size_t size() const { return static_cast<std::size_t>(n_[0]) * n_[1] * n_[2]; }
    /// Cell edge length along axis a [m].
    double cell_size(int a) const { return h_[a]; }

    /// Position mapped into [lo, hi) on periodic axes (other axes unchanged) [m].
    Vec3 wrap(Vec3 x) const {
        for (int a = 0; a < 3; ++a)
            if (periodic_[a]) {
                x[a] -= length_[a] * std::floor((x[a] - lo_[a]) * inverse_length_[a]);
                if (x[a] >= lo_[a] + length_[a]) x[a] -= length_[a];  // rounding at x == hi
            }
        return x;
    }

    /// Cell coordinate along axis a of a (wrapped) coordinate value; clamped into [0, n_a).
    int coordinate(int a, double xa) const {
        const double t = (xa - lo_[a]) * inverse_h_[a];
        if (!(t >= 0.0)) return 0;  // also catches NaN: never an out-of-range index
        return t >= n_[a] ? n_[a] - 1 : static_cast<int>(t);
    }

    /// Cell index of a wrapped position.
    std::uint32_t index_of(const Vec3& wrapped) const {
        return static_cast<std::uint32_t>(coordinate(0, wrapped.x) +
                                          n_[0] * (coordinate(1, wrapped.y) + n_[1] * coordinate(2, wrapped.z)));
    }

    /// Stencil reach: cells on each side that can hold a partner.
    int reach() const { return reach_; }
    /// Neighbour of cell coordinate c along axis a at offset o in [-reach, reach].
    const AxisNeighbour& neighbour(int a, int c, int o) const {
        return neighbours_[a][static_cast<std::size_t>((2 * reach_ + 1) * c + o + reach_)];
    }
    /// The x-segments of the stencil around x-coordinate cx.
    const CellSegments& x_segments(int cx) const { return x_segments_[cx]; }

    /// Counting sort of positions into cells (stable: slot order within a cell). Fills
    /// `cell_of[s]` (cell of slot s), `cell_start` (size()+1 offsets) and `order` (slots by cell).
    void sort(std::span<const Vec3> positions, std::vector<std::uint32_t>& cell_of,
              std::vector<std::uint32_t>& cell_start, std::vector<std::uint32_t>& order) const;

private:
    int reach_ = 1;
    std::array<int, 3> n_{1, 1, 1};
    std::array<double, 3> lo_{};
    std::array<double, 3> length_{1, 1, 1};
    std::array<double, 3> inverse_length_{1, 1, 1};
    std::array<double, 3> h_{1, 1, 1};
    std::array<double, 3> inverse_h_{1, 1, 1};
    std::array<bool, 3> periodic_{};
    std::array<std::vector<AxisNeighbour>, 3> neighbours_;
    std::vector<CellSegments> x_segments_;
};

}  // namespace screwdem::neighbour
