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
        xi = Vec3{xi.x + v_t.x * dt, xi.y + v_t.y * dt, xi.z + v_t.z * dt};
        const double xi_n = dot(xi, n);
        xi = Vec3{xi.x - xi_n * n.x, xi.y - xi_n * n.y, xi.z - xi_n * n.z};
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
    [[gnu::always_inline]] static Vec3 force(const PairCoefficients& c, const NormalOutput& no, double m_eff,
                                             double fn_abs, const Vec3& n, const Vec3& v_t, const LawParams& p,
                                             Vec3& xi, double& energy) {
        const TangentialCoefficients t = Normal::tangential(c, no, m_eff);
        Vec3 h = xi;  // work on a register copy: one load and one store of the history
        Spring::update(h, n, v_t, p.dt);
        const double cap = c.friction * fn_abs;
        const double h2 = norm2(h);
        // Sliding when |k_t ξ| > μ|F_n|: the Coulomb force along -ξ and the history reset so that
        // k_t ξ = μ|F_n| (one sqrt and one division: s = 1/(k_t |ξ|)); else spring and dashpot.
        // Three factors chosen by selects, not a branch, so that the batch kernel, which evaluates
        // this same code lane by lane, vectorises (hertz_mindlin_batch.cpp); a + v·0 = a, so the
        // sliding force is that of the branch, bit for bit.
        const bool slide = t.stiffness * t.stiffness * h2 > cap * cap;
        const double s = 1.0 / (std::sqrt(slide ? h2 : 1.0) * t.stiffness);
        const double a_f = slide ? -cap * t.stiffness * s : -t.stiffness;
        const double a_v = slide ? 0.0 : -p.tangential_damping * t.damping;
        const double a_h = slide ? cap * s : 1.0;
        // Component by component: the batch kernel is compiled with FMA contraction, and this order
        // of the products is the one its results were first established with.
        const Vec3 f{h.x * a_f + v_t.x * a_v, h.y * a_f + v_t.y * a_v, h.z * a_f + v_t.z * a_v};
        h *= a_h;
        xi = h;
        if constexpr (WantEnergy) energy += 0.5 * t.stiffness * norm2(h);
        return f;
    }
};

}  // namespace screwdem::contact
