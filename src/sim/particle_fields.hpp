#pragma once
// Private to the sim module: every array of a ParticleStore, for the code that copies or resizes
// whole particles (the decomposed run's migrations and ghosts), so that it lists them once.

#include <tuple>

#include "screwdem/particles/particle_store.hpp"

namespace screwdem::sim {

/// The arrays of ParticleStore (all twelve, force and torque included). A new array of the store
/// goes here, and every whole-particle copy follows it.
inline constexpr auto particle_fields = std::make_tuple(
    &particles::ParticleStore::id, &particles::ParticleStore::position, &particles::ParticleStore::velocity,
    &particles::ParticleStore::angular_velocity, &particles::ParticleStore::force, &particles::ParticleStore::torque,
    &particles::ParticleStore::radius, &particles::ParticleStore::mass, &particles::ParticleStore::inverse_mass,
    &particles::ParticleStore::inertia, &particles::ParticleStore::inverse_inertia, &particles::ParticleStore::material);

/// Calls f(a.array, b.array) for each array of particle_fields.
template <class A, class B, class F>
void for_each_field(A& a, B& b, F&& f) {
    std::apply([&](auto... array) { (f(a.*array, b.*array), ...); }, particle_fields);
}

/// Calls f(p.array) for each array of particle_fields.
template <class F>
void for_each_field(particles::ParticleStore& p, F&& f) {
    std::apply([&](auto... array) { (f(p.*array), ...); }, particle_fields);
}

}  // namespace screwdem::sim
