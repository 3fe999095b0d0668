#pragma once
/// \file
/// Particle state as a structure of arrays: one contiguous array per property, indexed by the
/// particle's current slot. Slots change when particles are sorted or removed; `id` is the stable
/// identity (used for contact history, outputs and restarts).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "screwdem/core/vec3.hpp"

namespace screwdem::particles {

/// All per-particle data of the simulation (SI units).
struct ParticleStore {
    std::vector<Vec3> position;           ///< centre position [m]
    std::vector<Vec3> velocity;           ///< translational velocity [m/s]
    std::vector<Vec3> angular_velocity;   ///< angular velocity [rad/s]
    std::vector<Vec3> force;              ///< total force of the current step [N]
    std::vector<Vec3> torque;             ///< total torque about the centre [N m]
    std::vector<double> radius;           ///< radius [m]
    std::vector<double> mass;             ///< mass [kg]
    std::vector<double> inverse_mass;     ///< 1/mass [1/kg]
    std::vector<double> inertia;          ///< moment of inertia of a solid sphere, 2/5 m R^2 [kg m^2]
    std::vector<double> inverse_inertia;  ///< 1/inertia [1/(kg m^2)]
    std::vector<std::uint32_t> material;  ///< index into the material table
    std::vector<std::uint64_t> id;        ///< stable identity, unique over the run

    /// Number of particles present.
    std::size_t size() const { return position.size(); }

    /// Appends a solid sphere of the given radius [m] and density [kg/m^3]; returns its slot.
    std::size_t add(std::uint64_t stable_id, const Vec3& x, const Vec3& v, const Vec3& w, double r, double density,
                    std::uint32_t material_index);

    /// Removes the particle in `slot` by moving the last particle into it (O(1); changes slots).
    void swap_remove(std::size_t slot);

    /// Reorders all arrays so that new slot k holds old slot order[k] (e.g. cell-ordered sorting).
    void permute(const std::vector<std::uint32_t>& order);

    /// Reserves capacity for n particles in every array.
    void reserve(std::size_t n);

    /// Sets force and torque of every particle to zero.
    void clear_forces();
};

/// Mass of a solid sphere, 4/3 π R^3 ρ [kg].
double sphere_mass(double radius, double density);

}  // namespace screwdem::particles
