#pragma once
/// \file
/// Broad phase, per particle: the triangles of one mesh within R + skin of each particle centre,
/// a Verlet-like list kept per particle. Each row remembers the body-frame centre it was built at
/// (x_ref). A triangle missing from the row was at distance ≥ R + skin from x_ref, and the
/// distance of a fixed body-frame triangle to the centre changes by at most the centre's
/// body-frame displacement |x_b - x_ref| (x_b = pose⁻¹ x: particle and wall motion together,
/// exactly, for any distance from a rotation axis). So a row stays valid while
/// |x_b - x_ref| ≤ allowance, with allowance = skin, or, for a row left empty because the centre
/// is outside the mesh's body-frame bounding box, the larger gap (distance to the box) - R. Only
/// the rows past their allowance are rebuilt (refresh()), so a screw turning near a few hundred
/// beads or a few beads falling fast do not rebuild the rows of all the others. Rows follow the
/// particles when slots change (follow_slots()). Cost per step: one body-frame transform per
/// particle, plus the triangles near the refreshed rows.

#include <cstdint>
#include <span>
#include <vector>

#include "screwdem/core/vec3.hpp"

namespace screwdem::walls {

class MeshWall;
struct TriangleGrid;

/// Slot that has no old slot (a particle inserted since), for follow_slots().
inline constexpr std::uint32_t no_old_slot = UINT32_MAX;

/// Candidate triangles of every particle slot for one mesh (one row per slot).
struct WallCandidates {
    std::vector<std::uint32_t> begin;     ///< first entry of each slot's row in `triangle`
    std::vector<std::uint32_t> count;     ///< entries of each slot's row
    std::vector<std::uint32_t> capacity;  ///< room reserved for each row in `triangle`
    std::vector<std::uint32_t> triangle;  ///< rows of triangle indices (ascending within a row)
    std::vector<Vec3> reference;          ///< body-frame centre each row was built at [m] (NaN: none yet)
    std::vector<double> allowance;        ///< body-frame displacement each row allows [m]
    std::size_t pairs = 0;                ///< Σ count
    std::uint64_t rows_built = 0;         ///< rows built so far (full builds and refreshes)

    /// Rebuilds every row at the mesh's current pose and marks the mesh's build pose.
    void build(MeshWall& mesh, const TriangleGrid& grid, const std::vector<Vec3>& position,
               const std::vector<double>& radius, double skin);

    /// Rebuilds the rows whose centre moved past its allowance in the body frame (and rows not
    /// built yet) at the current pose; `threads` > 1 finds and builds them in parallel (same
    /// rows for any thread count). The rows are those of the slots in `position` (a prefix of the
    /// store may be passed: a rank's owned particles, not its ghosts). Returns the rows rebuilt.
    std::size_t refresh(const MeshWall& mesh, const TriangleGrid& grid, std::span<const Vec3> position,
                        std::span<const double> radius, double skin, int threads = 1);

    /// Rows follow their particles after a change of slots: new slot s takes the row of old slot
    /// old_slot_of_new[s], or none (no_old_slot: built at the next refresh()).
    void follow_slots(std::span<const std::uint32_t> old_slot_of_new);

    /// Rebuilds every row at the body-frame centres `reference` (as saved in a checkpoint): the
    /// same rows and allowances as when they were built.
    void restore(const MeshWall& mesh, const TriangleGrid& grid, const std::vector<Vec3>& reference,
                 const std::vector<double>& radius, double skin);

    /// Candidates of slot i.
    std::span<const std::uint32_t> of(std::size_t i) const { return {triangle.data() + begin[i], count[i]}; }
    /// Number of rows (slots).
    std::size_t size() const { return count.size(); }
    /// Number of (particle, triangle) candidate pairs.
    std::size_t pair_count() const { return pairs; }
};

/// Brute-force reference: every triangle within R + skin, O(N × triangles); for tests.
WallCandidates all_pairs_candidates(const MeshWall& mesh, const std::vector<Vec3>& position,
                                    const std::vector<double>& radius, double skin);

}  // namespace screwdem::walls
