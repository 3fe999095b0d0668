#pragma once
/// \file
/// Normal-force slots of the contact law.
///
/// HertzTsuji: Hertz (1882) elastic force with the Tsuji, Tanaka & Ishida (1992, eq. 10-12)
/// δ^(1/4) viscous damping, written as in LIGGGHTS 3.8 (normal_model_hertz.h):
///   S_n = 2 Y* sqrt(R* δ), k_n = 4/3 Y* sqrt(R* δ), γ_n = -2 sqrt(5/6) β sqrt(S_n m*),
///   F_n = k_n δ - γ_n v_n,   β = ln e / sqrt(ln²e + π²).
/// The restitution of an unclamped contact then equals e for every impact speed (checked in
/// tests/verification, Chung & Ooi test 3).
///
/// LinearSpringDashpot: Cundall & Strack (1979) F_n = k_n δ - γ_n v_n with
///   γ_n = -2 β sqrt(m* k_n)   (critical-damping fraction -β gives restitution e exactly).
///
/// Each slot also provides the tangential (Mindlin) stiffness that belongs with it.

#include <algorithm>
#include <cmath>

#include "screwdem/contact/interaction_table.hpp"

namespace screwdem::contact {

/// What a normal slot hands to the other slots.
struct NormalOutput {
    double force = 0.0;         ///< F_n (signed; clamped when asked) [N]
    double stiffness = 0.0;     ///< k_n at the current δ [N/m] (used by EPSD rolling)
    double root = 0.0;          ///< sqrt(R* δ) [m] (Hertz; 0 for linear)
    double damping_root = 0.0;  ///< Hertz: sqrt(m* sqrt(R* δ)); linear: sqrt(m* k_n) (shared by γ_n and γ_t)
};

/// Tangential spring stiffness k_t [N/m] and damping coefficient γ_t [N s/m].
struct TangentialCoefficients {
    double stiffness = 0.0;
    double damping = 0.0;
};

/// F_n = k_n δ − γ_n v_n [N], clamped at F_n >= 0 when asked; a select, not a branch, so that the
/// batch kernel (which runs this code lane by lane) vectorises it.
[[gnu::always_inline]] inline double spring_dashpot_force(double stiffness, double delta, double gamma_n, double v_n,
                                                          bool clamp) {
    const double f = stiffness * delta - gamma_n * v_n;
    return clamp ? (f > 0.0 ? f : 0.0) : f;
}

/// Hertz elastic force + Tsuji damping (LIGGGHTS form).
struct HertzTsuji {
    static constexpr const char* name = "hertz";

    /// Normal force at overlap δ [m] and normal relative velocity v_n = (v_i - v_j)·n [m/s].
    static NormalOutput evaluate(const PairCoefficients& c, double delta, double r_eff, double m_eff, double v_n,
                                 bool clamp) {
        NormalOutput o;
        o.root = std::sqrt(r_eff * delta);
        o.stiffness = (4.0 / 3.0) * c.youngs_eff * o.root;
        // γ_n = -2 sqrt(5/6) β sqrt(S_n m*), S_n = 2 Y* sqrt(R* δ): the material part is in
        // c.hertz_normal_damping, the contact part sqrt(m* sqrt(R* δ)) is shared with γ_t.
        o.damping_root = std::sqrt(m_eff * o.root);
        const double gamma_n = c.hertz_normal_damping * o.damping_root;
        o.force = spring_dashpot_force(o.stiffness, delta, gamma_n, v_n, clamp);
        return o;
    }
    /// Elastic energy ∫F dδ = 8/15 Y* sqrt(R*) δ^(5/2) = 2/5 k_n δ² [J].
    static double energy(const NormalOutput& o, double delta) { return 0.4 * o.stiffness * delta * delta; }

    /// Mindlin (1949) k_t = S_t = 8 G* sqrt(R* δ); γ_t = -2 sqrt(5/6) β sqrt(S_t m*) (LIGGGHTS 3.8).
    static TangentialCoefficients tangential(const PairCoefficients& c, const NormalOutput& o, double /*m_eff*/) {
        TangentialCoefficients t;
        t.stiffness = 8.0 * c.shear_eff * o.root;
        t.damping = c.hertz_tangential_damping * o.damping_root;
        return t;
    }
};

/// Linear spring-dashpot (Cundall & Strack 1979) with damping from restitution.
struct LinearSpringDashpot {
    static constexpr const char* name = "linear";

    static NormalOutput evaluate(const PairCoefficients& c, double delta, double /*r_eff*/, double m_eff, double v_n,
                                 bool clamp) {
        NormalOutput o;
        o.stiffness = c.normal_stiffness;
        o.damping_root = std::sqrt(m_eff * c.normal_stiffness);
        const double gamma_n = -2.0 * c.beta * o.damping_root;
        o.force = spring_dashpot_force(o.stiffness, delta, gamma_n, v_n, clamp);
        return o;
    }
    /// Elastic energy ½ k_n δ² [J].
    static double energy(const NormalOutput& o, double delta) { return 0.5 * o.stiffness * delta * delta; }

    /// k_t = (k_t/k_n) k_n; γ_t = -2 β sqrt(m* k_t) (same damping ratio as the normal spring).
    static TangentialCoefficients tangential(const PairCoefficients& c, const NormalOutput& o, double /*m_eff*/) {
        TangentialCoefficients t;
        t.stiffness = c.tangential_stiffness_ratio * o.stiffness;
        t.damping = -2.0 * c.beta * c.linear_tangential_damping_ratio * o.damping_root;  // -2β sqrt(m* k_t)
        return t;
    }
};

}  // namespace screwdem::contact
