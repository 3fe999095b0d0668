#pragma once
/// \file
/// Unsteady axisymmetric Couette flow in the non-local model of Dsouza & Nott (2020), as posed in
/// the seed paper "Dilatancy and its coupling to the kinematics in sheared granular media", §4.1,
/// eqs. (4.2)-(4.5). Inertia is dropped, so only phi carries time:
///   d phi/dt + (1/r) d/dr (r phi u_r) = 0                                        (4.2a)
///   -dp/dr + (d/dr + 2/r) tau_rr - mu_base phi rho_p g u_r/|u| = 0                 (4.2b)
///   (1/r^2) d/dr (r^2 sigma_rtheta) - mu_base phi rho_p g u_theta/|u| = 0          (4.2c)
/// with, from (3.1a-c) in 2-D (D' = D - (1/2) div u), w_r = u_r' - u_r/r, w_theta = u_theta' -
/// u_theta/r, gamma_dot = (w_r^2 + w_theta^2)^(1/2), d = div u = u_r' + u_r/r:
///   tau_rr = (mu/gamma_dot) [p_c w_r - l^2 Pi L[w_r]],
///   sigma_rtheta = (mu/gamma_dot) [p_c w_theta - l^2 Pi L[w_theta]],
///   p = p_c - (mu_b/gamma_dot) [p_c d - l^2 Pi lap d],   p_c = Pi - l^2 Pi' lap phi,
/// L as in nonlocal_couette.hpp (ShearOperator). Boundary conditions: slip (3.4a) and wall friction
/// (3.4b) with sigma_rr = -p + tau_rr at r_i; u_theta = u_theta' = 0 at r_o (3.5); u_r = 0 and
/// 2 u_r'/|w_theta| = beta (phi - phi_i) at r_i (4.5a,b); u_r = u_r' = 0 at r_o (4.5c,d);
/// phi(0, r) = phi_0(r) (4.3). Because u_r = 0 at both walls the mass int phi r dr is conserved;
/// phi(r_o) is frozen by (4.5d) and phi(r_i) relaxes to phi_i by (4.5b), so the steady state is the
/// steady solver's with phi_outer = phi_0(r_o) and phi_mean = mean of phi_0 (steady_limit_params).
/// Discretisation: the grid, operators and u_theta equations of nonlocal_couette.cpp; the mass
/// balance in conservative (finite-volume) form on the trapezoidal weights of the mean, so the
/// discrete mass is conserved to the Newton tolerance; r-momentum at the midpoints of the interior
/// nodes. Time: backward Euler or variable-step BDF2 (backward Euler first step), Newton with
/// SparseLU per step; a step whose Newton fails is split in two.

#include "screwdem/theory/nonlocal_couette.hpp"

#include <vector>

namespace screwdem::theory {

/// Implicit time integrator of the unsteady Couette problem.
enum class TimeScheme {
    backward_euler,  ///< first order
    bdf2,            ///< second order, backward Euler for the first step
};

/// Parameters of the unsteady problem. The steady ones are reused: phi_inner is the critical-state
/// wall value phi_i of (4.5b); phi_mean sets the uniform initial profile when phi_initial is empty;
/// phi_outer is not used (phi(r_o) stays at phi_0(r_o)); phi_model is ignored.
struct UnsteadyCouetteParams {
    CouetteParams steady;  ///< geometry, Pi(phi), friction ratios, slip, N (seed §4)
    double mu = 0.5;       ///< internal friction coefficient; not given in the seed [-]
    double mu_b = 0.5;     ///< bulk friction coefficient of (3.1b); not given in the seed [-]
    double beta = 1.0;     ///< dilatancy coefficient of (4.4), seed value [-]
    /// Sliding direction regularisation eps: the base friction acts along (u_r, u_theta + eps u_w)
    /// instead of (u_r, u_theta), so it stays fully sliding in theta where u_r = 0 (as in the
    /// steady solver) and the radial drag stays finite where u_theta -> 0 [-].
    double sliding_regularisation = 1e-6;
    std::vector<double> phi_initial;                      ///< phi_0 at the N+1 nodes; empty: uniform phi_mean [-]
    TimeScheme scheme = TimeScheme::bdf2;                 ///< time integrator
    double time_step = 0.01;                              ///< step in t_hat = t u_w/(r_o - r_i) (seed fig. 5) [-]
    double end_time = 10.0;                               ///< final t_hat [-]
    std::vector<double> output_times = {0.0, 1.0, 10.0};  ///< t_hat of the snapshots (rounded to steps) [-]
};

/// Profiles at one time on the nodes of the grid.
struct UnsteadyCouetteSnapshot {
    double t_hat = 0.0;                        ///< t u_w/(r_o - r_i) [-]
    double t = 0.0;                            ///< time [s]
    std::vector<double> phi;                   ///< area fraction [-]
    std::vector<double> u_theta;               ///< azimuthal velocity [m/s]
    std::vector<double> u_r;                   ///< radial velocity [m/s]
    std::vector<double> shear_rate;            ///< gamma_dot = (w_r^2 + w_theta^2)^(1/2) [1/s]
    std::vector<double> p_c;                   ///< critical-state pressure (3.1c), NaN at the walls [Pa]
    std::vector<double> normal_stress;         ///< -sigma_rr = p - tau_rr (walls extrapolated) [Pa]
    std::vector<double> sigma_rtheta_over_mu;  ///< sigma_rtheta/mu [Pa]
    double mass = 0.0;                         ///< trapezoidal int phi r dr [m^2]
};

/// Outcome of solve_couette_unsteady: snapshots plus per-step time series.
struct UnsteadyCouetteSolution {
    std::vector<double> r;                           ///< node radii [m]
    std::vector<UnsteadyCouetteSnapshot> snapshots;  ///< at the requested output times
    std::vector<double> t_hat;                       ///< every step, starting at 0 [-]
    std::vector<double> mass;                        ///< trapezoidal int phi r dr per step [m^2]
    std::vector<double> phi_inner;                   ///< phi(r_i) per step [-]
    std::vector<double> max_abs_u_r;                 ///< max |u_r| per step [m/s]
    double max_relative_mass_drift = 0.0;            ///< max |mass/mass(0) - 1| over the steps [-]
    double max_newton_residual = 0.0;                ///< largest final Newton residual of a step
    int max_newton_iterations = 0;                   ///< most Newton iterations in one step
    int steps = 0;                                   ///< time steps taken (substeps included)
    int step_halvings = 0;                           ///< steps split in two after a Newton failure
};

/// Integrates (4.2)-(4.5) from phi_0; throws std::invalid_argument for bad input and
/// std::runtime_error when Newton fails in a step even after 12 halvings of it.
UnsteadyCouetteSolution solve_couette_unsteady(const UnsteadyCouetteParams& params, const NewtonOptions& options = {});

/// phi_0 at the nodes: params.phi_initial, or uniform phi_mean when it is empty.
std::vector<double> initial_profile(const UnsteadyCouetteParams& params);

/// phi_0 = phi_mean + a sin(m pi y), y = (r - r_i)/(r_o - r_i), shifted to keep the trapezoidal
/// mean at phi_mean (a smooth stand-in for the hand-placed initial packing of seed fig. 2a).
std::vector<double> perturbed_profile(const CouetteParams& params, double amplitude, int modes);

/// Steady problem that the unsteady one tends to: phi_outer = phi_0(r_o), phi_mean = mean phi_0.
CouetteParams steady_limit_params(const UnsteadyCouetteParams& params);

namespace detail {
/// Largest column difference between the analytic Newton Jacobian and central differences, at a
/// smooth state with all fields non-zero, relative to 1 + max |column| (a test of the assembly).
double couette_unsteady_jacobian_error(const UnsteadyCouetteParams& params);
}  // namespace detail

}  // namespace screwdem::theory
