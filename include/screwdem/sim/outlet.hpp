#pragma once
/// \file
/// Removal of particles: outlet regions that record every particle that leaves (time, id, mass,
/// position, velocity), and the box's open faces, where a leaving particle is recorded as lost —
/// nothing leaves a run without a record.

#include <cstdint>
#include <string>
#include <vector>

#include "screwdem/domain/box.hpp"
#include "screwdem/particles/particle_store.hpp"
#include "screwdem/scene/scene.hpp"

namespace screwdem::sim {

/// One particle that left the simulation.
struct RemovedParticle {
    double time = 0.0;  ///< [s]
    std::uint64_t id = 0;
    double mass = 0.0;         ///< [kg]
    double radius = 0.0;       ///< [m]
    Vec3 position;             ///< [m]
    Vec3 velocity;             ///< [m/s]
    std::uint32_t outlet = 0;  ///< index of the outlet; lost_outlet for an open box face
};

/// Outlet index used for particles that left through an open box face.
inline constexpr std::uint32_t lost_outlet = 0xFFFFFFFFu;

/// Removes particles inside any outlet region or outside the box on open axes.
class Remover {
public:
    explicit Remover(std::vector<scene::OutletSpec> outlets) : outlets_(std::move(outlets)) {}
    /// Scans all particles (in parallel from ~1000 on); removes and records those that left, the
    /// same with any thread count. Returns the number removed.
    std::size_t apply(particles::ParticleStore& store, const domain::Box& box, double time);
    /// Records added since the last call of take_new_records() (moved out: for appending to run.h5).
    std::vector<RemovedParticle> take_new_records();
    /// Total mass removed through outlet k [kg].
    double removed_mass(std::uint32_t k) const { return k < removed_mass_.size() ? removed_mass_[k] : 0.0; }
    /// Number of particles that left through open box faces.
    std::uint64_t lost_count() const { return lost_; }
    /// Total number of removed particles (outlets + lost).
    std::uint64_t removed_count() const { return removed_; }
    const std::vector<scene::OutletSpec>& outlets() const { return outlets_; }
    /// The totals a restart continues from (saved in checkpoints; the records are in run.h5).
    struct State {
        std::uint64_t removed = 0;         ///< particles removed (outlets + lost)
        std::uint64_t lost = 0;            ///< particles that left through open box faces
        std::vector<double> removed_mass;  ///< mass removed per outlet [kg]
    };
    /// The totals to checkpoint.
    State state() const { return {removed_, lost_, removed_mass_}; }
    /// Continues from checkpointed totals (removed_mass resized to the outlets, missing ones 0).
    void restore(const State& s) {
        removed_ = s.removed;
        lost_ = s.lost;
        removed_mass_ = s.removed_mass;
        removed_mass_.resize(outlets_.size(), 0.0);
    }
    bool active(const domain::Box& box) const;

private:
    std::vector<scene::OutletSpec> outlets_;
    std::vector<RemovedParticle> pending_;
    std::vector<double> removed_mass_ = std::vector<double>(outlets_.size(), 0.0);
    std::uint64_t lost_ = 0, removed_ = 0;
    std::vector<std::uint32_t> where_;  // outlet (or lost, or stays) of each slot in apply()
    std::vector<Vec3> axis_;            // unit axis of each outlet region (cylinders)
};

}  // namespace screwdem::sim
