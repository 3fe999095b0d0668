#pragma once
/// \file
/// Verlet neighbour list with a skin (Verlet 1967, Phys. Rev. 159:98), built by linked cells
/// (CellGrid) in O(N), and the displacement criterion that says when it must be rebuilt.
///
/// List: every unordered pair {i, j} with |d_ij| < R_i + R_j + skin at build time (d the minimum
/// image on periodic axes), once, under the smaller slot i, partners of a row ascending. Pair order
/// is a function of the slots and positions only (never of the thread count).
///
/// Rebuild criterion. Let δ1 ≥ δ2 be the two largest particle displacements since the build
/// (minimum image) and δw the largest wall displacement. A pair missing from the list had
/// |d| ≥ R_i + R_j + skin, so it can touch only after |Δd| ≤ δ_i + δ_j ≤ δ1 + δ2 exceeds the skin.
/// A particle–wall pair missing from the walls' list had gap ≥ wall_margin() = skin, and its gap
/// closes by at most δ_p + δw ≤ δ1 + δw. So every contact is listed while δ1 + max(δ2, δw) ≤ skin.
/// For particle pairs this is as safe as, and never triggered earlier than, the classical
/// 2 δ1 > skin ("largest displacement exceeds half the skin").
///
/// Domain: cells are ≥ half the cut-off r_c = 2 R_max + skin, scanned with a 5^3 stencil (CellGrid
/// reach 2; 20% faster than 3^3 cells of one cut-off, measured); a periodic axis must be ≥ 2 r_c so
/// that at most one image of a partner is within range (otherwise a half list with one separation
/// per pair cannot represent the contacts; the constructor throws). Particles outside the box on
/// walls/open axes are clamped into the boundary cells (exact, see CellGrid), so the grid never has
/// to be recomputed when particles leave; a larger radius than announced regrows the cells.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "screwdem/domain/box.hpp"
#include "screwdem/neighbour/cell_grid.hpp"
#include "screwdem/neighbour/neighbour_list.hpp"
#include "screwdem/particles/particle_store.hpp"

namespace screwdem::neighbour {

/// The two largest displacements of distinct particles since the last build [m].
struct DisplacementBound {
    double largest = 0.0;  ///< δ1 [m]
    double second = 0.0;   ///< δ2 ≤ δ1 [m]
};

/// Linked-cell Verlet neighbour list builder for one box.
class VerletNeighbours {
public:
    /// Builder for `box` with Verlet skin `skin` [m] and the largest radius expected `max_radius` [m].
    /// Throws InputError when the skin or radius is not positive or a periodic axis is shorter than
    /// 2 (2 max_radius + skin).
    VerletNeighbours(const domain::Box& box, double skin, double max_radius);

    /// Rebuilds `list` from the current positions and remembers them (and the ids) as reference.
    void build(const particles::ParticleStore& store, NeighbourList& list);

    /// True when the list may miss a contact: never built, invalidated, particle count changed, or
    /// δ1 + max(δ2, wall_displacement) > skin (see the file comment). `wall_displacement` [m] is
    /// the largest displacement of any wall point since the last build.
    bool needs_rebuild(const particles::ParticleStore& store, double wall_displacement = 0.0) const;

    /// The two largest particle displacements since the last build (minimum image) [m].
    DisplacementBound displacements(const particles::ParticleStore& store) const;

    /// Permutation sorting particles by cell (new slot k = old slot order[k]), for
    /// ParticleStore::permute; rebuild after applying it.
    std::vector<std::uint32_t> cell_order(const particles::ParticleStore& store) const;

    /// Forces the next needs_rebuild() to return true (after slots changed: permute, insert, remove).
    void invalidate() { built_ = false; }

    /// Replaces the box (e.g. a moving boundary); takes effect at the next build.
    void set_box(const domain::Box& box);

    /// Verlet skin [m].
    double skin() const { return skin_; }
    /// Largest radius the cells are sized for [m].
    double max_radius() const { return max_radius_; }
    /// Largest pair cut-off, 2 max_radius + skin [m].
    double cutoff() const { return 2.0 * max_radius_ + skin_; }
    /// Contract for the walls module: its candidate lists, built at the same times as this list,
    /// must keep every particle–wall pair whose surface gap is below this [m] (= skin).
    double wall_margin() const { return skin_; }
    /// The cell grid in use.
    const CellGrid& grid() const { return grid_; }
    /// Stable ids by slot at the last build (the "old ids" for PairHistoryRemap).
    const std::vector<std::uint64_t>& ids_at_build() const { return reference_id_; }
    /// Number of builds so far.
    std::size_t build_count() const { return build_count_; }
    /// Positions by slot at the last build: the reference of the displacement criterion [m]. A
    /// checkpoint saves them, so that a restart builds the very list of the last build (same pairs,
    /// same rebuild steps after it) instead of a new one at the restart step.
    const std::vector<Vec3>& positions_at_build() const { return reference_position_; }
    /// Continues the build count of a checkpointed run (the next build is number n + 1).
    void continue_build_count(std::size_t n) { build_count_ = n; }

private:
    void make_grid();
    void build_rows(const particles::ParticleStore& store, std::size_t first, std::size_t last,
                    std::vector<std::uint32_t>& partners, std::uint32_t* row_size) const;


    /// Position and radius packed for the pair loop (one cache line holds two particles).
    struct Sphere {
        double x, y, z, r;
    };

    domain::Box box_;
    double skin_;
    double max_radius_;
    CellGrid grid_;
    bool built_ = false;
    std::size_t build_count_ = 0;

    std::vector<Vec3> reference_position_;
    std::vector<std::uint64_t> reference_id_;

    std::vector<std::uint32_t> cell_of_;      // cell of each slot
    std::vector<std::uint32_t> cell_start_;   // CSR offsets of cells into the sorted arrays
    std::vector<std::uint32_t> sorted_slot_;  // slots in cell order
    std::vector<Sphere> sorted_;              // wrapped positions and radii in cell order
    std::vector<std::vector<std::uint32_t>> thread_partners_;

};

}  // namespace screwdem::neighbour
