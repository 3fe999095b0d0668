#pragma once
/// \file
/// Which physical effects a scene has (STYLE.md principle 2: the scene decides the effects), and
/// the one place where the run-time contact options become a compiled contact-law type
/// (dispatch_contact_law). The simulation instantiates its stepper with the type it is handed.

#include <string>
#include <type_traits>

#include "screwdem/contact/contact_law.hpp"
#include "screwdem/contact/interaction_table.hpp"
#include "screwdem/contact/materials.hpp"
#include "screwdem/core/error.hpp"

namespace screwdem::contact {

/// The effects that are on. Off means: no code in the inner loop and no memory for it.
struct Effects {
    bool friction = false;  ///< some material pair has μ > 0
    bool rolling = false;   ///< a rolling model is chosen and some pair has μ_r > 0
    bool cohesion = false;  ///< a cohesion model is chosen and some pair has k_c > 0 (sjkr) or γ > 0 (jkr)
    bool rotation = false;  ///< angular velocities are integrated: friction or rolling
    bool gravity = false;   ///< g ≠ 0

    /// One line for `screwdem check`, e.g. "friction on, rolling off, cohesion off, rotation on, gravity on".
    std::string describe() const;
};

/// Effects of a law choice with these coefficients and gravity [m/s^2].
Effects effects_of(const LawChoice& contact, const InteractionTable& table, const Vec3& gravity);

namespace detail {

template <class N, class T, class R, class F>
void dispatch_cohesion(const LawChoice& spec, const Effects& e, F&& f) {
    if (!e.cohesion || spec.cohesion == CohesionModel::none) return f(ContactLaw<N, T, R, NoCohesion>{});
    if (spec.cohesion == CohesionModel::simplified_jkr) return f(ContactLaw<N, T, R, SimplifiedJKR>{});
    if constexpr (std::is_same_v<N, HertzTsuji>) {
        return f(ContactLaw<N, T, R, JKR>{});
    } else {
        throw InputError(spec.where, "contact.cohesion", "JKR cohesion is derived for Hertz contacts only",
                         "use contact.normal = \"hertz\" or contact.cohesion = \"sjkr\"");
    }
}

template <class N, class T, class F>
void dispatch_rolling(const LawChoice& spec, const Effects& e, F&& f) {
    if (!e.rolling || spec.rolling == RollingModel::none) return dispatch_cohesion<N, T, NoRolling>(spec, e, f);
    if (spec.rolling == RollingModel::constant_torque) return dispatch_cohesion<N, T, ConstantTorque>(spec, e, f);
    return dispatch_cohesion<N, T, ElasticPlasticSpringDashpot>(spec, e, f);
}

template <class N, class F>
void dispatch_tangential(const LawChoice& spec, const Effects& e, F&& f) {
    if (!e.friction) return dispatch_rolling<N, Frictionless>(spec, e, f);
    if (spec.tangential_spring == TangentialSpring::rescaled)
        return dispatch_rolling<N, MindlinHistory<RescaledRotation>>(spec, e, f);
    return dispatch_rolling<N, MindlinHistory<IncrementalProjection>>(spec, e, f);
}

}  // namespace detail

/// THE dispatch point: calls f(Law{}) with the ContactLaw type for this specification and these
/// effects (an absent effect selects the empty slot whatever the choice says). Lever arm,
/// normal-force clamp and tangential damping are run-time LawParams. Throws InputError for JKR with a linear law.
template <class F>
void dispatch_contact_law(const LawChoice& spec, const Effects& e, F&& f) {
    if (spec.normal == NormalModel::linear) return detail::dispatch_tangential<LinearSpringDashpot>(spec, e, f);
    return detail::dispatch_tangential<HertzTsuji>(spec, e, f);
}

}  // namespace screwdem::contact
