#pragma once
/// \file
/// Tangential-force slots of the contact law.
///
/// Frictionless: no tangential force, no history, no torque (and therefore no rotation stage).
///
/// MindlinHistory<Spring>: Mindlin (1949) tangential spring with a per-contact history ξ (the
/// accumulated tangential displacement, Cundall & Strack 1979) and the Coulomb limit, as in
/// LIGGGHTS 3.8 tangential_model_history.h:
///   trial  F_t = -k_t ξ                               (k_t at the current δ)
///   if |k_t ξ| > μ |F_n|:  F_t = -μ|F_n| ξ/|ξ|,  ξ ← -F_t/k_t   (sliding, no damping)
///   else:                  F_t = -k_t ξ - γ_t v_t              (sticking, damped)
/// The Spring policy says how ξ follows the rotating tangent plane:
///   IncrementalProjection (LIGGGHTS): ξ ← ξ + v_t Δt, then ξ ← ξ - (ξ·n) n (shrinks |ξ|);
///   RescaledRotation (LAMMPS granular "rotate" / Luding 2008): ξ is first rotated into the new
///     tangent plane keeping |ξ|, then ξ ← ξ + v_t Δt.

#include <cmath>

#include "screwdem/contact/contact_state.hpp"
#include "screwdem/contact/normal_models.hpp"

namespace screwdem::contact {

/// Spring policy: add the increment, then project onto the tangent plane (LIGGGHTS 3.8).
struct IncrementalProjection {
    static constexpr const char* name = "incremental";
    /// Updates ξ for the current unit normal n and tangential velocity v_t over dt.
    static void update(Vec3& xi, const Vec3& n, const Vec3& v_t, double dt) {
        xi += v_t * dt;
        xi -= dot(xi, n) * n;
    }
};

/// Spring policy: rotate the old ξ into the tangent plane keeping its length, then add v_t Δt.
struct RescaledRotation {
    static constexpr const char* name = "rescaled";
    static void update(Vec3& xi, const Vec3& n, const Vec3& v_t, double dt) {
        const double old2 = norm2(xi);
        Vec3 p = xi - dot(xi, n) * n;
        const double p2 = norm2(p);
        if (p2 > 0.0) p *= std::sqrt(old2 / p2);
        xi = p + v_t * dt;
    }
};

/// No tangential force.
struct Frictionless {
    static constexpr const char* name = "frictionless";
    static constexpr bool needs_history = false;  ///< no per-contact tangential history
    static constexpr bool exerts_torque = false;  ///< no torque: rotation need not be integrated
};

/// Mindlin spring with history and Coulomb cap (see file comment).
template <class Spring>
struct MindlinHistory {
    static constexpr const char* name = Spring::name;
    static constexpr bool needs_history = true;
    static constexpr bool exerts_torque = true;

    /// Tangential force on i [N] from the updated history ξ [m]; adds ½ k_t |ξ|² to *energy.
    template <class Normal, bool WantEnergy>
    [[gnu::always_inline]] static Vec3 force(const PairCoefficients& c, const NormalOutput& no, double m_eff, double fn_abs,
                      const Vec3& n, const Vec3& v_t, const LawParams& p, Vec3& xi, double& energy) {
        const TangentialCoefficients t = Normal::tangential(c, no, m_eff);
        Vec3 h = xi;  // work on a register copy: one load and one store of the history
        Spring::update(h, n, v_t, p.dt);
        const double cap = c.friction * fn_abs;
        const double h2 = norm2(h);
        const double spring2 = t.stiffness * t.stiffness * h2;
        Vec3 f;
        if (spring2 > cap * cap) {
            // Sliding: Coulomb force along -ξ, history reset so that k_t ξ = μ|F_n|
            // (one sqrt and one division: s = 1/(k_t |ξ|)).
            const double s = 1.0 / (std::sqrt(h2) * t.stiffness);
            f = h * (-cap * t.stiffness * s);
            h *= cap * s;
        } else {
            f = h * (-t.stiffness) - v_t * (p.tangential_damping * t.damping);
        }
        xi = h;
        if constexpr (WantEnergy) energy += 0.5 * t.stiffness * norm2(h);
        return f;
    }
};

}  // namespace screwdem::contact
