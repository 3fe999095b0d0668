#pragma once
/// \file
/// Adapter from the composed particle contact law (contact::ContactLaw, contact_law.hpp) to the
/// wall-law functor interface of evaluate_wall_contacts, so pairs and meshes share one law and
/// one coefficient table (LAMMPS GRANULAR lesson, STYLE.md). A mesh contact goes through
/// contact::evaluate_wall_contact, the entry point of the box faces too, so both build the one
/// wall contact state (contact::wall_contact_state, its conventions there).

#include <cstddef>

#include "screwdem/contact/contact_law.hpp"
#include "screwdem/contact/interaction_table.hpp"
#include "screwdem/contact/wall_forces.hpp"
#include "screwdem/particles/particle_store.hpp"
#include "screwdem/walls/wall_forces.hpp"

namespace screwdem::walls {

/// Per-contact history of the composed law: tangential spring ξ [m] and rolling torque M_k [N m].
struct MeshContactHistory {
    Vec3 tangential;  ///< ξ [m]
    Vec3 rolling;     ///< M_k [N m]
};

/// Wall-law functor evaluating contact::ContactLaw Law for particle–mesh contacts.
template <class Law>
struct MeshContactLaw {
    const particles::ParticleStore* particles = nullptr;  ///< particle state
    const contact::InteractionTable* table = nullptr;     ///< coefficients per material pair
    contact::LawParams params;                            ///< dt, lever arm, damping options

    /// Force and torque on the particle in `slot`.
    WallForce operator()(std::size_t slot, const Vec3& /*c*/, const Vec3& n, double delta, const Vec3& wall_velocity,
                         MeshContactHistory& h, WallMaterialPair m) const {
        const particles::ParticleStore& p = *particles;
        const contact::ContactResult r = contact::evaluate_wall_contact<Law>(
            n, delta, p.velocity[slot], p.angular_velocity[slot], wall_velocity, p.radius[slot], p.mass[slot],
            Law::needs_rolling_inertia ? p.inertia[slot] : 0.0, table->pair(m.particle, m.wall), params,
            Law::needs_tangential_history ? &h.tangential : nullptr, Law::needs_rolling_history ? &h.rolling : nullptr);
        return {r.force, r.torque_i};
    }
};

}  // namespace screwdem::walls
