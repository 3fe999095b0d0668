#pragma once
/// \file
/// The plain inputs and outputs of one contact evaluation, shared by particle pairs, the box's
/// plane walls and (later) triangle-mesh walls, so all use one contact law (the lesson of LAMMPS
/// GRANULAR: one model object for pairs and walls).

#include <cmath>

#include "screwdem/core/vec3.hpp"

namespace screwdem::contact {

/// Geometry and kinematics of one contact between body i (a particle) and body j (a particle or a
/// wall). For a wall: radius_j = 0, omega_j = 0, effective_radius = R_i, effective_mass = m_i, and
/// relative_velocity = v_i - v_wall(contact point).
struct ContactState {
    Vec3 normal;                    ///< unit normal, from j (or the wall) towards i
    double overlap = 0.0;           ///< δ > 0 [m]
    double distance = 0.0;          ///< centre distance |x_i - x_j| (wall: distance centre to surface) [m]
    Vec3 relative_velocity;         ///< v_i - v_j of the centres [m/s]
    Vec3 omega_i, omega_j;          ///< angular velocities [rad/s]
    double radius_i = 0.0;          ///< R_i [m]
    double radius_j = 0.0;          ///< R_j [m]; 0 marks a wall
    double effective_radius = 0.0;  ///< R* [m]
    double effective_mass = 0.0;    ///< m* [kg]
    double rolling_inertia = 0.0;   ///< I_r (Ai et al. 2011, eq. 32) [kg m^2]; read only by EPSD rolling
};

/// Run-time options of the law that cost one multiply or a conditional move per contact, so they
/// are data rather than template parameters (halves the number of instantiations).
struct LawParams {
    double dt = 0.0;                  ///< time step [s]
    double half_overlap_lever = 1.0;  ///< 1: lever arm R - δ/2 (LIGGGHTS); 0: lever arm R
    double tangential_damping = 1.0;  ///< 1: add -γ_t v_t while sticking (LIGGGHTS default); 0: off
    bool clamp_normal_force = false;  ///< clamp the normal (elastic + damping) force at F_n >= 0
};

/// Result of one contact evaluation.
struct ContactResult {
    Vec3 force;                 ///< force on i [N] (on j: -force)
    Vec3 torque_i;              ///< torque on i about its centre [N m]
    Vec3 torque_j;              ///< torque on j about its centre [N m] (ignored for walls)
    double normal_force = 0.0;  ///< signed normal force F_n (positive = repulsive) [N]
    double energy = 0.0;        ///< elastic energy stored in the contact [J] (only when requested)
};

/// Fills the geometry of the ContactState of touching particles i, j with separation d = x_i − x_j
/// (minimum image), |d|² = dist2, radii R_i, R_j and 1/m_i + 1/m_j = M, and returns 1/min(R_i, R_j)
/// for the statistics. One square root (the distance) and one division: with P = R_i R_j,
/// S = R_i + R_j and q = 1/(P S M |d|),
///   1/|d| = P S M q,   R* = P/S = P² M |d| q,   m* = 1/M = P S |d| q,   1/min(R) = max(R) S M |d| q,
/// instead of four divisions (the divider is the scarce unit of the pair loop). The scalar pair
/// loop and the batch kernel both call this, so their geometry is one formula.
[[gnu::always_inline]] inline double set_pair_geometry(ContactState& cs, const Vec3& d, double dist2, double ri,
                                                       double rj, double M) {
    const double rsum = ri + rj;
    const double dist = std::sqrt(dist2);
    const double P = ri * rj;
    const double q = 1.0 / (P * rsum * M * dist);
    cs.distance = dist;
    cs.normal = d * (P * rsum * M * q);
    cs.overlap = rsum - dist;
    cs.radius_i = ri;
    cs.radius_j = rj;
    const double dq = dist * q;
    cs.effective_radius = P * P * M * dq;
    cs.effective_mass = P * rsum * dq;
    return (ri > rj ? ri : rj) * rsum * M * dq;
}

}  // namespace screwdem::contact
