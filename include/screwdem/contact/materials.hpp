#pragma once
/// \file
/// The plain inputs of the contact module: materials, the coefficients of a material pair as
/// given, and the slots of the composed law a case chose. The contact module reads only these;
/// the simulation's set-up converts the validated case into them in one place, so contact/
/// does not depend on the case format.

#include <string>

#include "screwdem/core/error.hpp"

namespace screwdem::contact {

/// Bulk properties of one material (a particle material or a wall's) [SI].
struct Material {
    std::string name;             ///< name the interactions refer to
    double youngs_modulus = 0.0;  ///< E [Pa]; infinite for a rigid wall
    double poisson_ratio = 0.3;   ///< ν [-]
    double density = 0.0;         ///< ρ [kg/m^3]
    SourceLocation where;         ///< where it was defined (for error messages)
};

/// Coefficients of one material pair, as given (the table derives Y*, G*, β and the damping
/// constants from them and the two materials).
struct Interaction {
    std::string a, b;                               ///< material names (order irrelevant)
    double restitution = 0.5;                       ///< normal coefficient of restitution e in (0, 1] [-]
    double friction = 0.5;                          ///< Coulomb sliding friction μ [-]
    double rolling_friction = 0.0;                  ///< rolling friction μ_r [-]
    double rolling_damping = 0.3;                   ///< EPSD viscous damping ratio η_r [-]
    double cohesion_energy_density = 0.0;           ///< SJKR k_c [J/m^3]
    double surface_energy = 0.0;                    ///< JKR γ [J/m^2]
    double normal_stiffness = 0.0;                  ///< linear law k_n [N/m]
    double tangential_stiffness_ratio = 2.0 / 7.0;  ///< linear law k_t / k_n [-]
    SourceLocation where;                           ///< where it was defined (for error messages)
};

/// Normal-force slot of the composed law.
enum class NormalModel { hertz, linear };
/// Tangential spring variant of MindlinHistory.
enum class TangentialSpring { incremental, rescaled };
/// Rolling-resistance slot.
enum class RollingModel { none, constant_torque, elastic_plastic_spring_dashpot };
/// Cohesion slot.
enum class CohesionModel { none, simplified_jkr, jkr };

/// The slots a case chose for the composed law; dispatch_contact_law compiles them into one
/// ContactLaw type (the run-time options are LawParams).
struct LawChoice {
    NormalModel normal = NormalModel::hertz;                             ///< normal slot
    TangentialSpring tangential_spring = TangentialSpring::incremental;  ///< ξ update
    RollingModel rolling = RollingModel::none;                           ///< rolling slot
    CohesionModel cohesion = CohesionModel::none;                        ///< cohesion slot
    SourceLocation where;                                                ///< the [contact] block (for error messages)
};

}  // namespace screwdem::contact
