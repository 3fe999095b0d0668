#pragma once
/// \file
/// Verlet neighbour list with a skin (Verlet 1967, Phys. Rev. 159:98), built by linked cells
/// (CellGrid) in O(N), and the displacement criterion that says when it must be rebuilt.
///
/// List: every unordered pair {i, j} with |d_ij| < R_i + R_j + skin at build time (d the minimum
/// image on periodic axes), once, under the smaller slot i, partners of a row ascending. Pair order
/// is a function of the slots and positions only (never of the thread count).
///
/// Per-particle skins. Each particle i has a half-skin a_i ≥ skin/2 (its allowance), fixed at the
/// build; the list holds every pair with |d| < (R_i + a_i) + (R_j + a_j) at the build positions.
/// A pair missing from the list can touch only after its particles moved δ_i + δ_j > a_i + a_j.
/// With e_i = δ_i - a_i and e1 ≥ e2 the two largest (distinct particles), every contact is listed
/// while e1 + e2 ≤ 0. With a_i = skin/2 for all this is the classical criterion δ1 + δ2 ≤ skin
/// (never triggered earlier than 2 δ1 > skin). Kinematic skins (set_kinematic_skins): a particle
/// faster than most gets a_i proportional to its speed, so that every particle uses up its
/// allowance in about the same time and a few beads falling freely through a hopper no longer
/// set the rebuild interval of the whole bed (see allowance_of_speeds in the source for the rule;
/// a function of the velocities at the build only, so reruns and restarts are exact).
/// Walls. A particle–wall pair missing from the walls' list had gap ≥ wall_margin() = skin; with
/// δw the largest wall displacement it closes by at most δ_p + δw. needs_rebuild(store, δw)
/// therefore also asks e1 + max(e2, δw - skin/2) ≤ 0 and, unless the walls check their own
/// lists (track_wall_margin(false): the mesh walls' per-particle rows), δ1 ≤ skin.
///
/// Domain: cells are ≥ half the cut-off r_c = 2 R_max + skin, scanned with a 5^3 stencil (CellGrid
/// reach 2; 20% faster than 3^3 cells of one cut-off, measured); a periodic axis must be ≥ 2 r_c so
/// that at most one image of a partner is within range (otherwise a half list with one separation
/// per pair cannot represent the contacts; the constructor throws). On walls/open axes the cells
/// span the particles' bounding box at each build (within the box), so their number follows the
/// particles rather than the domain (a hopper holds its beads in a fraction of its box). Particles
/// outside the box on walls/open axes are clamped into the boundary cells (exact, see CellGrid); a
/// larger radius than announced regrows the cells.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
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
    /// `allowance` (one per slot, ≥ skin/2, e.g. from a checkpoint) replaces the allowances the
    /// builder would choose from the velocities.
    void build(const particles::ParticleStore& store, NeighbourList& list, std::span<const double> allowance = {});

    /// Follows a change of slots since the last build (swap-removals, particles appended) without
    /// a rebuild: pairs of remaining particles are renumbered, appended particles get their pairs
    /// against every particle's build position (and half-skin skin/2), so `list` equals what
    /// build() at the reference positions would give, and the criterion carries on. Returns false
    /// (and changes nothing) when a full build is needed instead: not built yet, many particles
    /// appended (each costs O(N)), or one larger than max_radius().
    bool follow_slots(const particles::ParticleStore& store, NeighbourList& list);

    /// True when the list may miss a contact: never built, invalidated, particle count changed, or
    /// δ1 + max(δ2, wall_displacement) > skin (see the file comment). `wall_displacement` [m] is
    /// the largest displacement of any wall point since the last build.
    bool needs_rebuild(const particles::ParticleStore& store, double wall_displacement = 0.0) const;

    /// The two largest particle displacements since the last build (minimum image) [m].
    DisplacementBound displacements(const particles::ParticleStore& store) const;

    /// Permutation sorting particles by cell (new slot k = old slot order[k]), for
    /// ParticleStore::permute; rebuild after applying it.
    std::vector<std::uint32_t> cell_order(const particles::ParticleStore& store) const;

    /// Partial rebuild when needs_rebuild() says so: only the particles that used up (or nearly
    /// used up) their allowance get a new reference and new pairs; the list then equals a build
    /// at the reference positions and needs_rebuild() is false. Returns false (nothing changed
    /// that matters: call build()) when a full build is needed: many such particles, a
    /// non-finite position, or track_wall_margin(true).
    bool renew_movers(const particles::ParticleStore& store, NeighbourList& list);

    /// Forces the next needs_rebuild() to return true (after slots changed: permute, insert, remove).
    void invalidate() { built_ = false; }

    /// Kinematic skins on or off (default off: every allowance skin/2). Ignored with periodic axes.
    void set_kinematic_skins(bool on) { kinematic_skins_ = on; }
    /// Whether needs_rebuild() also bounds δ1 by wall_margin() (default true; see the file comment).
    void track_wall_margin(bool on) { track_wall_margin_ = on; }
    /// Half-skin of each slot at the last build (or follow_slots) [m].
    const std::vector<double>& allowances() const { return allowance_; }
    /// Number of follow_slots() calls that replaced a build.
    std::size_t follow_count() const { return follow_count_; }
    /// Number of renew_movers() calls that renewed particles, and particles renewed.
    std::size_t renew_count() const { return renew_count_; }
    /// Particles renewed by renew_movers() so far.
    std::size_t renewed_particles() const { return renewed_particles_; }
    /// Speed that sets the kinematic skins (80th percentile at the last build) [m/s].
    double reference_speed() const { return reference_speed_; }
    /// Continues with the reference speed of a checkpointed run [m/s].
    void continue_reference_speed(double v) { reference_speed_ = v; }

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
    /// The cells cell_order() sorts by (over the whole box).
    const CellGrid& sort_grid() const { return sort_grid_; }
    /// The cell grid of the last build (over the particles' bounding box on walls/open axes).
    const CellGrid& grid() const { return grid_; }
    /// Stable ids by slot at the last build (the "old ids" of a HistoryRemap by ids).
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
    /// Cells over the particles' bounding box (periodic axes: the whole period).
    CellGrid grid_for(std::span<const Vec3> position) const;
    void build_rows(const particles::ParticleStore& store, std::size_t first, std::size_t last,
                    std::vector<std::uint32_t>& partners, std::uint32_t* row_size) const;
    void choose_allowances(const particles::ParticleStore& store);
    double allowance_of_speed(double speed) const;
    void add_mover_pairs(const particles::ParticleStore& store, NeighbourList& list) const;
    /// movers_ from allowance_: the slots whose allowance exceeds skin/2.
    void collect_movers();
    struct Top {
        double e1, e2, d1;
    };
    Top excesses(const particles::ParticleStore& store) const;

    /// Position and radius packed for the pair loop (one cache line holds two particles).
    struct Sphere {
        double x, y, z, r;
    };

    domain::Box box_;
    double skin_;
    double max_radius_;
    CellGrid grid_;
    CellGrid sort_grid_;  // over the whole box: the cells of cell_order()
    bool built_ = false;
    bool kinematic_skins_ = false;
    bool track_wall_margin_ = true;
    std::size_t build_count_ = 0;
    std::size_t follow_count_ = 0;
    std::size_t renew_count_ = 0;
    std::size_t renewed_particles_ = 0;
    double reference_speed_ = 0.0;
    std::vector<double> allowance_;      // half-skin a_i of each slot [m]
    std::vector<std::uint32_t> movers_;  // slots with a_i > skin/2 (own wider search)

    std::vector<Vec3> reference_position_;
    std::vector<std::uint64_t> reference_id_;

    std::vector<std::uint32_t> cell_of_;      // cell of each slot
    std::vector<std::uint32_t> cell_start_;   // CSR offsets of cells into the sorted arrays
    std::vector<std::uint32_t> sorted_slot_;  // slots in cell order
    std::vector<Sphere> sorted_;              // wrapped positions and radii in cell order
    std::vector<std::vector<std::uint32_t>> thread_partners_;
};

}  // namespace screwdem::neighbour
