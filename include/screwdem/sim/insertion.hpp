#pragma once
/// \file
/// Particle insertion: filling a region to a target count or volume fraction without overlaps
/// (random sequential addition, or a lattice with jitter), and insertion at a mass rate for
/// filling hoppers. Overlap with walls is tested by a caller-supplied clearance predicate so this
/// module knows nothing of meshes.

#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include "screwdem/domain/box.hpp"
#include "screwdem/particles/particle_store.hpp"
#include "screwdem/scene/scene.hpp"

namespace screwdem::sim {

/// Draws radii from a scene::SizeDistribution (truncated where bounds are given).
class SizeSampler {
public:
    explicit SizeSampler(const scene::SizeDistribution& d);
    /// One radius [m].
    double sample(std::mt19937_64& rng) const;
    /// Largest radius the distribution can return [m].
    double max_radius() const { return max_; }
    /// Number-mean radius [m] (exact for mono/bi/uniform; of the untruncated law otherwise).
    double mean_radius() const;

private:
    scene::SizeDistribution d_;
    double max_ = 0.0;
};

/// True when a sphere (centre, radius) may be placed without touching any wall.
using ClearancePredicate = std::function<bool(const Vec3&, double)>;

/// Result of one insertion call.
struct InsertionReport {
    std::uint64_t inserted = 0;
    double inserted_volume = 0.0;  ///< [m^3]
    std::uint64_t attempts = 0;
};

/// Fills spec.region (count or volume fraction) at once; throws InputError (naming the
/// [[insertion]] block) when the target cannot be reached.
InsertionReport fill_region(particles::ParticleStore& store, const scene::InsertionSpec& spec,
                            std::uint32_t material_index, double density, const domain::Box& box,
                            const ClearancePredicate& clear, std::uint64_t& next_id, std::mt19937_64& rng);

/// How many of `trials` random centres of spec.region give a particle of the largest radius that
/// lies in the domain and clear of the meshes (no other particle considered): 0 means the region
/// can never yield a particle. Uses its own generator (seeded from spec.seed).
std::uint64_t clear_trial_positions(const scene::InsertionSpec& spec, const domain::Box& box,
                                    const ClearancePredicate& clear, std::uint64_t trials);

/// Insertion at a mass rate: call every step; inserts what the elapsed time owes, in batches.
///
/// With spec.level_mass > 0 it is a level-controlled supply, like the level-switch refill of a
/// feeder's hopper: at each call the mass of the particles whose centres lie in spec.level_region
/// is measured, and mass is owed (at spec.mass_rate) only while that fill is below level_mass;
/// once the fill reaches the target the debt is dropped and nothing is inserted. A batch also
/// stops as soon as its own particles bring the fill to the target. At steady state the insertion
/// thus matches the discharge on average, with mass_rate the largest refill rate (it must exceed
/// the discharge). The decision depends on the particle state only (a serial sum in storage
/// order), never on the clock or the thread count; the controller keeps no state beyond the owed
/// mass and the last measured fill, both checkpointed.
class RateInserter {
public:
    RateInserter(const scene::InsertionSpec& spec, std::uint32_t material_index, double density);
    /// Inserts the particles owed at time t [s]; returns how many went in. Particles that do not
    /// fit now stay owed (the debt is reported in `owed_mass`).
    std::uint64_t step(particles::ParticleStore& store, double t, const domain::Box& box,
                       const ClearancePredicate& clear, std::uint64_t& next_id, std::mt19937_64& rng);
    /// Mass inserted so far [kg].
    double inserted_mass() const { return inserted_mass_; }
    /// Mass owed but not yet inserted [kg].
    double owed_mass() const { return owed_mass_; }
    /// Level control: fill of the level region measured at the last call, before its batch [kg];
    /// NaN without level control or before the first call.
    double level() const { return level_; }
    /// Level control on (spec.level_mass > 0).
    bool level_controlled() const { return spec_.level_mass > 0.0; }
    /// Everything a restart needs to continue the insertion exactly (saved in checkpoints).
    struct State {
        double last_time = -1.0;      ///< time of the last call [s] (-1 before the first)
        double inserted_mass = 0.0;   ///< mass inserted so far [kg]
        double owed_mass = 0.0;       ///< mass owed but not yet inserted [kg]
        double pending_radius = 0.0;  ///< next radius, drawn ahead so the debt compares against a real particle [m]
        double level = std::numeric_limits<double>::quiet_NaN();  ///< last measured fill [kg] (NaN: none)
    };
    /// The state to checkpoint.
    State state() const { return {last_time_, inserted_mass_, owed_mass_, pending_radius_, level_}; }
    /// Continues from a checkpointed state.
    void restore(const State& s) {
        last_time_ = s.last_time;
        inserted_mass_ = s.inserted_mass;
        owed_mass_ = s.owed_mass;
        pending_radius_ = s.pending_radius;
        level_ = s.level;
    }

private:
    scene::InsertionSpec spec_;
    std::uint32_t material_;
    double density_;
    SizeSampler sizes_;
    double last_time_ = -1.0;
    double inserted_mass_ = 0.0;
    double owed_mass_ = 0.0;
    double pending_radius_ = 0.0;
    double level_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace screwdem::sim
