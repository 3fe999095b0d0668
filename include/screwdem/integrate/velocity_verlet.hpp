#pragma once
/// \file
/// Velocity-Verlet (kick-drift-kick) integration of translation and rotation of spheres
/// (Allen & Tildesley, Computer Simulation of Liquids, 2nd ed., §3.2.1; for spheres the angular
/// update needs no orientation since the inertia tensor is isotropic).
///
/// Stages are separate functions so the pipeline only runs those the scene needs: the rotational
/// kick is skipped when nothing exerts torque, gravity is folded into the kick only when g ≠ 0.

#include <cstddef>

#include "screwdem/core/vec3.hpp"
#include "screwdem/particles/particle_store.hpp"

namespace screwdem::integrate {

/// Half kick of translation: v += (F/m + g) dt/2 for every particle. Gravity g [m/s^2].
void kick_translation(particles::ParticleStore& p, double half_dt, const Vec3& gravity);
/// Half kick of translation without body force: v += F/m dt/2.
void kick_translation(particles::ParticleStore& p, double half_dt);
/// Half kick of rotation: ω += T/I dt/2.
void kick_rotation(particles::ParticleStore& p, double half_dt);
/// Drift: x += v dt. Returns nothing; displacement bookkeeping is the neighbour search's job.
void drift(particles::ParticleStore& p, double dt);

/// The first half of a step in one pass over the particles: half kick of translation (with
/// gravity when `with_gravity`), of rotation when `with_rotation`, then the drift. Same arithmetic
/// as kick_translation + kick_rotation + drift (bit-identical), one memory pass instead of three.
/// The choice of loop is made once per call, outside the particle loop. Returns the largest speed
/// |v| used in the drift [m/s] (+∞ if a velocity is not finite): max |v| dt bounds every
/// particle's displacement, which lets the neighbour search skip its exact check (simulation.cpp).
/// With `clear_forces` the forces (and, with rotation, the torques) are set to zero once used, in
/// the same pass: the next force evaluation then needs no zeroing pass of its own (one stream
/// over 48 B per particle less per step, which counts once the state is out of the cache).
double kick_drift(particles::ParticleStore& p, double half_dt, double dt, const Vec3& gravity, bool with_gravity,
                  bool with_rotation, bool clear_forces = false);
/// The closing half kick in one pass (translation with gravity when asked, rotation when asked).
void kick(particles::ParticleStore& p, double half_dt, const Vec3& gravity, bool with_gravity, bool with_rotation);

}  // namespace screwdem::integrate
