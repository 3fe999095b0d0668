#pragma once
/// \file
/// Rolling-resistance slots of the contact law (Ai, Chen, Rotter & Ooi 2011, "Assessment of rolling
/// resistance models in discrete element simulations", Powder Technol. 206:269-282).
/// The relative rolling velocity is ω_r = (ω_i - ω_j) minus its component along n (twisting is
/// not resisted). The torque M is applied to i and -M to j.
///
/// ConstantTorque (Ai et al. 2011, model A, "constant directional torque"):
///   M = -μ_r R* |F_n| ω_r / |ω_r|.
/// Its known flaw is an oscillation when ω_r changes sign every step near rest.
///
/// ElasticPlasticSpringDashpot (Ai et al. 2011, model C, "EPSD"):
///   k_r = 2.25 k_n μ_r² R*²                       (Iwashita & Oda 1998, as used by Ai et al.)
///   M_k ← M_k - k_r ω_r Δt, |M_k| <= μ_r R* |F_n|  (spring torque kept as history)
///   M_d = -η_r 2 sqrt(I_r k_r) ω_r while |M_k| < μ_r R* |F_n|, 0 at full mobilisation (f = 0)
///   I_r = [1/(I_i + m_i R_i²) + 1/(I_j + m_j R_j²)]^-1.
/// The stored M_k is rotated into the current tangent plane keeping its length, like the
/// rescaled tangential spring.

#include <cmath>

#include "screwdem/contact/contact_state.hpp"
#include "screwdem/contact/normal_models.hpp"

namespace screwdem::contact {

/// No rolling resistance.
struct NoRolling {
    static constexpr const char* name = "none";
    static constexpr bool needs_history = false;
    static constexpr bool exerts_torque = false;
    static constexpr bool needs_inertia = false;
};

/// Constant directional torque (Ai et al. 2011, model A).
struct ConstantTorque {
    static constexpr const char* name = "constant_torque";
    static constexpr bool needs_history = false;
    static constexpr bool exerts_torque = true;
    static constexpr bool needs_inertia = false;

    /// Rolling torque on i [N m].
    static Vec3 torque(const PairCoefficients& c, const ContactState& s, const NormalOutput& /*no*/, double fn_abs,
                       const LawParams& /*p*/, Vec3* /*history*/) {
        const Vec3& n = s.normal;
        Vec3 w = s.omega_i - s.omega_j;
        w -= dot(w, n) * n;
        const double w2 = norm2(w);
        if (w2 == 0.0) return {};
        return w * (-c.rolling_friction * s.effective_radius * fn_abs / std::sqrt(w2));
    }
};

/// Elastic-plastic spring-dashpot (Ai et al. 2011, model C).
struct ElasticPlasticSpringDashpot {
    static constexpr const char* name = "epsd";
    static constexpr bool needs_history = true;
    static constexpr bool exerts_torque = true;
    static constexpr bool needs_inertia = true;

    static Vec3 torque(const PairCoefficients& c, const ContactState& s, const NormalOutput& no, double fn_abs,
                       const LawParams& p, Vec3* history) {
        const Vec3& n = s.normal;
        Vec3 w = s.omega_i - s.omega_j;
        w -= dot(w, n) * n;
        Vec3& m = *history;
        const double old2 = norm2(m);
        Vec3 q = m - dot(m, n) * n;
        const double q2 = norm2(q);
        if (q2 > 0.0) q *= std::sqrt(old2 / q2);
        const double R = s.effective_radius;
        const double k_r = 2.25 * no.stiffness * c.rolling_friction * c.rolling_friction * R * R;
        m = q - w * (k_r * p.dt);
        const double cap = c.rolling_friction * R * fn_abs;
        const double m2 = norm2(m);
        if (m2 >= cap * cap) {
            if (m2 > 0.0) m *= cap / std::sqrt(m2);
            return m;  // full mobilisation: no damping (f = 0)
        }
        const double C_r = c.rolling_damping * 2.0 * std::sqrt(s.rolling_inertia * k_r);
        return m - w * C_r;
    }
};

}  // namespace screwdem::contact
