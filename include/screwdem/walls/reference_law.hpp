#pragma once
/// \file
/// The simplest particle–wall law, for tests and as a reference for the composed contact laws:
/// a linear spring-dashpot in the normal direction only (Cundall & Strack 1979),
///   F = (k δ - γ v_n) n,  v_n = (v_i - v_wall(c))·n,
/// frictionless, no torque. It ignores the history argument.

#include <cstddef>

#include "screwdem/particles/particle_store.hpp"
#include "screwdem/walls/wall_forces.hpp"

namespace screwdem::walls {

/// Linear normal spring-dashpot wall law (see file comment).
struct LinearNormalWallLaw {
    const particles::ParticleStore* particles = nullptr;  ///< source of the particle velocity
    double stiffness = 0.0;                               ///< k [N/m]
    double damping = 0.0;                                 ///< γ [N s/m]

    /// Force on the particle in `slot` [N].
    template <class History>
    Vec3 operator()(std::size_t slot, const Vec3& /*c*/, const Vec3& n, double delta, const Vec3& wall_velocity,
                    History& /*history*/, WallMaterialPair /*materials*/) const {
        const double v_n = dot(particles->velocity[slot] - wall_velocity, n);
        return n * (stiffness * delta - damping * v_n);
    }
};

}  // namespace screwdem::walls
