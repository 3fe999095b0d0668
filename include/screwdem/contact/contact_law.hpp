#pragma once
/// \file
/// The contact law composed at compile time from four slots: normal × tangential × rolling ×
/// cohesion (STYLE.md principle 3). A disabled slot compiles to nothing: no code, no history
/// array, no torque writes. Coefficients stay run-time data per material pair (InteractionTable).
///
/// Kinematics (shared by all slots), n from j to i, lever arms c_i = R_i - λ δ/2, c_j = R_j - λ δ/2
/// with λ = LawParams::half_overlap_lever (1: LIGGGHTS R - δ/2; 0: R):
///   v_n = (v_i - v_j)·n,
///   v_t = (v_i - v_j) - v_n n + n × (c_i ω_i + c_j ω_j)   (velocity of i's contact point rel. j's),
///   force on i F = F_n n + F_t, on j -F;  torques T_i = -c_i n × F_t, T_j = -c_j n × F_t.
/// With λ = 1, c_i + c_j = |x_i - x_j| so the pair conserves angular momentum exactly.

#include <string>

#include "screwdem/contact/cohesion_models.hpp"
#include "screwdem/contact/contact_state.hpp"
#include "screwdem/contact/normal_models.hpp"
#include "screwdem/contact/rolling_models.hpp"
#include "screwdem/contact/tangential_models.hpp"

namespace screwdem::contact {

/// A contact law made of the slot types Normal, Tangential, Rolling, Cohesion.
template <class Normal, class Tangential, class Rolling, class Cohesion>
struct ContactLaw {
    using normal_model = Normal;
    using tangential_model = Tangential;
    using rolling_model = Rolling;
    using cohesion_model = Cohesion;

    static constexpr bool needs_tangential_history = Tangential::needs_history;  ///< allocate ξ per contact
    static constexpr bool needs_rolling_history = Rolling::needs_history;        ///< allocate M_k per contact
    static constexpr bool needs_rolling_inertia = Rolling::needs_inertia;        ///< fill ContactState::rolling_inertia
    static constexpr bool exerts_torque = Tangential::exerts_torque || Rolling::exerts_torque;  ///< rotation needed

    /// "hertz + incremental + none + none" etc.
    static std::string describe() {
        return std::string(Normal::name) + " + " + Tangential::name + " + rolling " + Rolling::name + " + cohesion " +
               Cohesion::name;
    }

    /// Evaluates one contact with δ > 0. `tangential_history` / `rolling_history` point at this
    /// contact's history (may be null when the slot needs none). Energy only when WantEnergy.
    template <bool WantEnergy = false>
    static ContactResult evaluate(const ContactState& s, const PairCoefficients& c, const LawParams& p,
                                  Vec3* tangential_history, Vec3* rolling_history) {
        const Vec3& n = s.normal;
        const double v_n = dot(s.relative_velocity, n);
        const NormalOutput no = Normal::evaluate(c, s.overlap, s.effective_radius, s.effective_mass, v_n,
                                                 p.clamp_normal_force);
        double f_n = no.force;
        if constexpr (Cohesion::enabled) f_n += Cohesion::force(c, s, no);
        ContactResult r;
        r.normal_force = f_n;
        r.force = n * f_n;
        if constexpr (WantEnergy) r.energy = Normal::energy(no, s.overlap);
        if constexpr (Tangential::needs_history) {
            const double shift = 0.5 * p.half_overlap_lever * s.overlap;
            const double c_i = s.radius_i - shift;
            const double c_j = s.radius_j - shift;  // wall: ω_j = 0, so c_j plays no role
            // Component by component, in the order of the products the batch kernel (compiled with
            // FMA contraction) was first established with.
            const Vec3& w_i = s.omega_i;
            const Vec3& w_j = s.omega_j;
            const Vec3 a{w_i.x * c_i + w_j.x * c_j, w_i.y * c_i + w_j.y * c_j, w_i.z * c_i + w_j.z * c_j};
            const Vec3& v = s.relative_velocity;
            const Vec3 v_t{v.x - n.x * v_n + (n.y * a.z - n.z * a.y), v.y - n.y * v_n + (n.z * a.x - n.x * a.z),
                           v.z - n.z * v_n + (n.x * a.y - n.y * a.x)};
            const Vec3 f_t = Tangential::template force<Normal, WantEnergy>(c, no, s.effective_mass, std::fabs(f_n), n,
                                                                            v_t, p, *tangential_history, r.energy);
            r.force = Vec3{n.x * f_n + f_t.x, n.y * f_n + f_t.y, n.z * f_n + f_t.z};  // = n f_n + f_t
            const Vec3 nxf = cross(n, f_t);
            r.torque_i = nxf * (-c_i);
            r.torque_j = nxf * (-c_j);
        }
        if constexpr (Rolling::exerts_torque) {
            const Vec3 m = Rolling::torque(c, s, no, std::fabs(f_n), p, rolling_history);
            r.torque_i += m;
            r.torque_j -= m;
        }
        return r;
    }
};

/// The general law (every slot on): what a code without compile-time composition runs for every
/// scene, with absent effects as zero coefficients. Used by bench/effects.cpp and the tests.
using GeneralHertzLaw =
    ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, ElasticPlasticSpringDashpot, SimplifiedJKR>;

}  // namespace screwdem::contact
