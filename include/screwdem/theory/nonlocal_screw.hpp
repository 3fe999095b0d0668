#pragma once
/// \file
/// Steady, fully developed flow of the non-local model of Dsouza & Nott (2020) (seed paper eqs.
/// 3.1) in the flight channel of a periodic screw feeder, no gravity, completely filled. Helical
/// coordinates (r, phi, zeta) of the seed slides: x = (r cos phi, r sin phi, zeta + c phi),
/// c = p / (2 pi); the flight faces are the helicoids zeta = 0 (pushing face) and zeta = W.
/// Fully developed: nothing depends on phi, u_r = 0 (seed slides), and mass balance with no
/// penetration of the flights leaves, in the frame turning with the screw, a velocity along the
/// helix only: u = U(r, zeta) (r e_theta + c e_z). Its helical momentum balance, written with the
/// Killing field xi = r e_theta + c e_z (div(sigma . xi) = 0 because grad xi is skew), is
///   (1/r) d_r(r s tau_r) + d_zeta((s^2/r) tau_eta) = 0,   s = sqrt(r^2 + c^2),
/// with the helical shear stresses tau_r = t.sigma.e_r, tau_eta = t.sigma.n (t = xi/s, n the
/// flight normal) and the shear rates w_r = s dU/dr, w_eta = (s^2/r) dU/dzeta, gamma_dot =
/// |w| (exact for this flow). Constitutive law (3.1a), the non-local term with the
/// cross-section Laplacian of each shear-rate component (the analogue of the Couette solver's
/// printed operator): gamma_dot tau_k / mu = p w_k - l^2 Pi(phi) lap(w_k); div u = 0 so p = p_c.
/// Walls (each its own mu_w): Coulomb sliding friction on the helical traction, with the
/// barrel's direction from the full relative velocity, plus a kinematic condition per wall
/// (slip law u_slip = K d_p w_n of seed eq. 3.4a in planar form, or free slip w_n = 0).
/// Pressure: the r balance dp/dr = 2 c tau_eta / s^2 pointwise and the axial balance integrated
/// over a helical slice, d/dzeta int (p r - c tau_eta) dr = -(barrel and shaft friction, z parts),
/// for P(zeta) = int p r dr / A (the seeds' Janssen analogy, sigma_rr = sigma_rr0 exp(-K zeta));
/// or p = P(zeta) uniform over r. phi from p_c = Pi - l^2 Pi' lap(phi) (3.1c).
/// Choices and their reasons: docs/theory.md section 5.

#include "screwdem/theory/critical_state.hpp"
#include "screwdem/theory/newton.hpp"

#include <functional>
#include <vector>

namespace screwdem::theory {

/// Kinematic wall condition that accompanies wall friction.
enum class WallSlip {
    slip_law,  ///< helical slip velocity = K d_p (shear rate at the wall), seed eq. (3.4a) planar form
    free,      ///< shear rate normal to the wall vanishes (K -> infinity): friction alone acts
};

/// How phi follows from the pressure.
enum class ScrewPhiModel {
    nonlocal,  ///< Pi(phi) - l^2 Pi'(phi) lap(phi) = p, phi = Pi^-1(p) - wall_dilation on the walls
    local,     ///< Pi(phi) = p pointwise (l = 0 in eq. 3.1c)
};

/// How the pressure varies over the cross-section (docs/theory.md 5.2).
enum class ScrewPressureClosure {
    radial,   ///< p(r, zeta) = P(zeta) pi(r, zeta): the r balance dp/dr = 2 c tau_eta / s^2 kept pointwise
    uniform,  ///< p = P(zeta) over r: the r balance dropped
};

/// One wall: friction coefficient and kinematic condition.
struct ScrewWall {
    double mu_w = 0.3;                   ///< Coulomb friction coefficient of the wall [-]
    WallSlip slip = WallSlip::slip_law;  ///< kinematic condition
    double slip_coefficient = 0.63;      ///< K of the slip law [-] (seed Couette fit)
};

/// Parameters of the screw-channel problem. The screw turns at -omega e_z (clockwise seen from
/// +z); the right-handed flight then conveys along +z.
struct ScrewChannelParams {
    double barrel_radius = 0.02;                         ///< R_b [m]
    double shaft_radius = 0.006;                         ///< R_s [m]
    double pitch = 0.04;                                 ///< lead p [m]
    double flight_thickness = 0.002;                     ///< axial thickness of a flight (faces are zeta = const) [m]
    int starts = 1;                                      ///< number of flights per lead [-]
    double omega = 6.283185307179586;                    ///< screw angular speed [rad/s]
    double d_p = 0.001;                                  ///< particle diameter [m]
    double ell_over_dp = 10.0;                           ///< l / d_p [-] (seed value 10)
    CriticalStateLaw law{1000.0, 0.50, 0.64, 2.0, 1.0};  ///< Pi(phi), 3-D packing limits (assumed)
    double mu = 0.5;                                     ///< internal friction coefficient [-]
    ScrewWall flight;                                    ///< both flight faces
    ScrewWall shaft;                                     ///< shaft (root) of the screw
    ScrewWall barrel{0.3, WallSlip::free, 0.63};         ///< barrel
    double flight_pressure = 1000.0;  ///< P(0): r-weighted mean normal stress on the pushing flight face [Pa]
    ScrewPressureClosure pressure_closure = ScrewPressureClosure::uniform;  ///< p over the cross-section
    ScrewPhiModel phi_model = ScrewPhiModel::nonlocal;                      ///< phi from p
    double wall_dilation = 0.0;      ///< phi_wall = Pi^-1(p_wall) - wall_dilation (nonlocal model) [-]
    double rho_p = 2500.0;           ///< particle density, for the mass feed rate [kg/m^3]
    double regularisation = 1e-6;    ///< eps: gamma_dot -> sqrt(gamma_dot^2 + (eps omega)^2), same in sign(U) [-]
    int intervals_r = 24;            ///< grid intervals from shaft to barrel
    int intervals_zeta = 24;         ///< grid intervals across the channel
    int max_outer_iterations = 100;  ///< velocity / pressure / phi sweeps
    double outer_tolerance = 1e-8;   ///< relative change of P and U that ends the sweeps
};

/// Equations of the velocity problem, for manufactured-solution sources.
enum class ScrewEquation {
    definition_r,
    definition_eta,
    constitutive_r,
    constitutive_eta,
    balance,
    friction,
    kinematic
};

/// Optional source S(equation, r, zeta) added to an equation written as "operator = S", in the
/// units of that equation (definitions 1/s, constitutive Pa/s, balance Pa, friction Pa,
/// kinematic m/s for the slip law or 1/s for free slip). Used only to verify the discretisation.
using ScrewSource = std::function<double(ScrewEquation, double r, double zeta)>;

/// The velocity problem with given pressure and Pi(phi) fields (node values, row-major
/// index i (Nz + 1) + j, i along r, j along zeta).
struct ScrewVelocityProblem {
    ScrewChannelParams params;     ///< geometry, walls, grid
    std::vector<double> pressure;  ///< p = p_c at the nodes [Pa]
    std::vector<double> pi;        ///< Pi(phi) at the nodes [Pa]
    ScrewSource source;            ///< empty: no source
};

/// Node fields of the velocity problem (NaN where a component is not an unknown: corners, and
/// the wall-tangential stress on each wall).
struct ScrewVelocityField {
    std::vector<double> U;        ///< helical rate u^phi relative to the screw [1/s]
    std::vector<double> w_r;      ///< shear rate s dU/dr [1/s]
    std::vector<double> w_eta;    ///< shear rate (s^2/r) dU/dzeta [1/s]
    std::vector<double> tau_r;    ///< helical shear stress on r = const, divided by mu [Pa]
    std::vector<double> tau_eta;  ///< helical shear stress on zeta = const, divided by mu [Pa]
    NewtonReport newton;          ///< last Newton solve
};

/// Solves the velocity problem from `guess` (empty: linear from the shaft at rest to the barrel's
/// helical speed). Throws std::invalid_argument or std::runtime_error.
ScrewVelocityField solve_screw_velocity(const ScrewVelocityProblem& problem, const ScrewVelocityField& guess = {},
                                        const NewtonOptions& options = {});

/// Full solution on the nodes r_i = R_s + i h_r, zeta_j = j h_zeta.
struct ScrewChannelSolution {
    std::vector<double> r;                 ///< radius [m]
    std::vector<double> zeta;              ///< axial distance from the pushing flight face [m]
    ScrewVelocityField velocity;           ///< helical velocity, shear rates, stresses
    std::vector<double> phi;               ///< solids fraction at the nodes [-]
    std::vector<double> pressure;          ///< -sigma_rr on the barrel [Pa], per zeta node
    std::vector<double> mean_pressure;     ///< P(zeta) = int p r dr / A, A = (R_b^2 - R_s^2)/2 [Pa], per zeta node
    std::vector<double> pressure_field;    ///< p at the nodes [Pa]
    double c = 0.0;                        ///< p / (2 pi) [m]
    double channel_width = 0.0;            ///< W = p / starts - flight_thickness [m]
    double feed_ratio = 0.0;               ///< mean axial velocity / (omega R_b) [-]
    double plug_feed_ratio = 0.0;          ///< pi x / (pi^2 + x^2), x = p / (2 R_b) [-]
    double mean_axial_velocity = 0.0;      ///< c <U> (r-weighted) [m/s]
    double volumetric_feed_rate = 0.0;     ///< starts * int int U r dr dzeta [m^3/s]
    double mass_feed_rate = 0.0;           ///< rho_p starts * int int phi U r dr dzeta [kg/s]
    double mean_phi = 0.0;                 ///< r-weighted mean solids fraction [-]
    double decay_rate = 0.0;               ///< K of a fit of P(zeta) = P0 exp(-K zeta) [1/m]
    double drive_torque_per_length = 0.0;  ///< torque on the screw in its turning sense, per axial length [N m/m]
    double drive_power_per_length = 0.0;   ///< omega * torque [W/m]
    double radial_pressure_variation =
        0.0;  ///< max_zeta |int 2 c tau_eta / s^2 dr| / P: the r balance's change of p, shaft to barrel [-]
    int outer_iterations = 0;   ///< sweeps done
    double outer_change = 0.0;  ///< relative change in the last sweep [-]
};

/// Solves the coupled problem: velocity, then P(zeta) and phi, repeated until they stop changing.
ScrewChannelSolution solve_screw_channel(const ScrewChannelParams& params, const NewtonOptions& options = {});

/// K of P(zeta) for plug flow with frictionless flights and shaft: 2 mu_b R_b^2 / (s_b (R_b^2 - R_s^2)).
double plug_decay_rate(const ScrewChannelParams& params);

}  // namespace screwdem::theory
