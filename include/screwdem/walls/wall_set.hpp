#pragma once
/// \file
/// All mesh walls of a simulation with their search and output state, and the three calls the
/// time loop needs (docs/walls.md, "Wiring"): move, rebuild when needed, evaluate. One place to
/// wire, so the simulation does not juggle grids, candidate lists and histories per mesh.

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "screwdem/walls/mesh_wall.hpp"
#include "screwdem/walls/triangle_grid.hpp"
#include "screwdem/walls/wall_candidates.hpp"
#include "screwdem/walls/wall_forces.hpp"
#include "screwdem/walls/wall_history.hpp"
#include "screwdem/walls/wall_output.hpp"

namespace screwdem::walls {

/// One mesh wall and everything the search and the output keep for it.
template <class History>
struct MeshWallState {
    MeshWall wall;                         ///< geometry, motion, loads
    TriangleGrid grid;                     ///< body-frame triangle bins (built once)
    WallCandidates candidates;             ///< per-particle candidate triangles
    WallContactHistory<History> history;   ///< per-contact law state
    std::optional<WallStressBins> stress;  ///< binned wall stress, when requested
    WallLoadSeries loads;                  ///< force / torque time series
};

/// The mesh walls of a run.
template <class History>
class WallSet {
public:
    /// Adds a wall; `cell_size` [m] of its grid, typically 2 (R_max + skin). Returns its index.
    std::size_t add(MeshWall wall, double cell_size) {
        walls_.push_back(MeshWallState<History>{std::move(wall), {}, {}, {}, std::nullopt, {}});
        walls_.back().grid.build(walls_.back().wall, cell_size);
        return walls_.size() - 1;
    }
    /// Requests binned stress output for wall w.
    void bin_stress(std::size_t w, const StressBinning& binning) { walls_[w].stress.emplace(walls_[w].wall, binning); }

    /// Moves every wall to time t [s].
    void move_to(double t) {
        for (auto& s : walls_) s.wall.move_to(t);
    }
    /// Largest wall displacement since the last rebuild [m] (add to the particle displacement).
    double max_displacement_since_build() const {
        double d = 0.0;
        for (const auto& s : walls_) d = std::max(d, s.wall.max_displacement_since_build());
        return d;
    }
    /// Rebuilds every candidate list at the current poses and frees dead history.
    void rebuild(const particles::ParticleStore& p, double skin, std::uint64_t step) {
        for (auto& s : walls_) {
            s.candidates.build(s.wall, s.grid, p.position, p.radius, skin);
            s.history.purge(step);
        }
    }
    /// Candidate rows follow their particles after a change of slots (new slot s held old slot
    /// old_slot_of_new[s], or no_old_slot for an inserted particle), and dead history is freed
    /// (call at each neighbour rebuild). Rows of inserted particles are built by refresh().
    void follow_slots(std::span<const std::uint32_t> old_slot_of_new, std::uint64_t step) {
        for (auto& s : walls_) {
            s.candidates.follow_slots(old_slot_of_new);
            s.history.purge(step);
        }
    }
    /// Rebuilds the candidate rows of the particles that moved past their allowance in a wall's
    /// body frame (WallCandidates::refresh); call every step after the walls moved, before
    /// evaluate(). Returns the rows rebuilt.
    /// With `slots` < p.size() only the first `slots` particles get rows (evaluate() then visits
    /// those only): a rank's owned particles, whose wall forces it computes, not its ghosts.
    std::size_t refresh(const particles::ParticleStore& p, double skin, int threads = 1,
                        std::size_t slots = static_cast<std::size_t>(-1)) {
        const std::size_t k = std::min(slots, p.size());
        std::size_t n = 0;
        for (auto& s : walls_)
            n += s.candidates.refresh(s.wall, s.grid, std::span<const Vec3>(p.position.data(), k),
                                      std::span<const double>(p.radius.data(), k), skin, threads);
        return n;
    }
    /// Candidate rows rebuilt at the saved body-frame centres of each wall (checkpoint restore).
    void restore(const std::vector<std::vector<Vec3>>& reference, const std::vector<double>& radius, double skin) {
        for (std::size_t w = 0; w < walls_.size(); ++w)
            walls_[w].candidates.restore(walls_[w].wall, walls_[w].grid, reference[w], radius, skin);
    }
    /// Clears the wall loads and adds all particle–wall forces. On sampling steps the stress bins
    /// accumulate and close one sample. `threads` > 1: see evaluate_wall_contacts (the law must be
    /// safe to call concurrently for different particles). A law with a member begin_wall(w) has it
    /// called before wall w's contacts. Returns the summed statistics.
    template <class Law>
    WallContactStats evaluate(particles::ParticleStore& p, Law& law, std::uint64_t step, bool sampling = false,
                              int threads = 1) {
        WallContactStats total;
        for (std::size_t w = 0; w < walls_.size(); ++w) {
            auto& s = walls_[w];
            // A law that records contacts is told which wall comes next (no cost for the others).
            if constexpr (requires { law.begin_wall(w); }) law.begin_wall(w);
            s.wall.clear_loads();
            WallStressBins* bins = sampling && s.stress ? &*s.stress : nullptr;
            const WallContactStats st = evaluate_wall_contacts(s.wall, s.candidates, p, s.history, law, step, bins, {},
                                                               threads);
            if (bins) bins->finish_sample();
            total.contacts += st.contacts;
            total.max_relative_overlap = std::max(total.max_relative_overlap, st.max_relative_overlap);
        }
        return total;
    }
    /// Appends every wall's current loads to its time series.
    void record_loads(double t) {
        for (auto& s : walls_) s.loads.record(t, s.wall.loads());
    }

    /// Number of walls.
    std::size_t size() const { return walls_.size(); }
    /// Wall w with its state.
    MeshWallState<History>& operator[](std::size_t w) { return walls_[w]; }
    /// Wall w with its state.
    const MeshWallState<History>& operator[](std::size_t w) const { return walls_[w]; }

private:
    std::vector<MeshWallState<History>> walls_;
};

}  // namespace screwdem::walls
