#pragma once
/// \file
/// Steady 2-D cylindrical Couette flow in the non-local model of Dsouza & Nott (2020), as posed in
/// the seed paper "Dilatancy and its coupling to the kinematics in sheared granular media",
/// eqs. (3.3)-(3.6): phi(r) from the r-momentum balance (packing_fraction.hpp), then u_theta(r) from
/// the theta-momentum balance
///   (1/r^2) d/dr (r^2 sigma_rtheta) = mu_base phi rho_p g            (3.3b, friction resists u > 0)
///   sigma_rtheta / mu = [p_c w - l^2 Pi(phi) L] / |w|,  w = u' - u/r  (3.1a, rtheta component)
/// with slip u - u_w = K d_p (u' + u/r) (3.4a) and |sigma_rtheta / sigma_rr| = mu_w (3.4b) at r_i,
/// u = u' = 0 at r_o (3.5). In terms of w the operator printed in (3.3b),
/// u''' + u'/r^2 - u/r^3, equals w'' + w'/r, whereas the rtheta component of the tensor Laplacian of
/// D', u''' - 3u'/r^2 + 3u/r^3, equals w'' + w'/r - 4w/r^2 (ShearOperator selects).
/// Integrating (3.3b) once with (3.4b) gives sigma_rtheta(r) in closed form (the seed does the same,
/// section 4), so u solves a third-order problem that is linear except for |w|:
///   p_c w - l^2 Pi L[w] - (sigma_rtheta/mu) |w| = 0,   u' = w + u/r.
/// Second-order finite differences (central for L, trapezoidal for u' = w + u/r) and Newton.

#include "screwdem/theory/critical_state.hpp"
#include "screwdem/theory/newton.hpp"
#include "screwdem/theory/packing_fraction.hpp"

#include <vector>

namespace screwdem::theory {

/// Which rtheta operator multiplies l^2 Pi in the non-local shear stress.
enum class ShearOperator {
    printed,           ///< u''' + u'/r^2 - u/r^3 as printed in seed eq. (3.3b) (= w'' + w'/r)
    tensor_laplacian,  ///< u''' - 3u'/r^2 + 3u/r^3, (lap D')_rtheta (= w'' + w'/r - 4w/r^2)
};

/// Where phi(r) comes from.
enum class PhiProfileModel {
    nonlocal,  ///< solve seed eq. (3.3a) with (3.6)
    uniform,   ///< phi = phi_mean everywhere (the seed's figure 4b dashed line)
};

/// Parameters of the steady Couette problem; defaults are the seed paper's (sections 2, 4, appendix).
struct CouetteParams {
    double r_i = 0.16;               ///< inner (rotating) cylinder radius [m]
    double r_o = 0.27;               ///< outer (fixed) cylinder radius [m]
    double d_p = 0.01;               ///< mean particle diameter [m]
    double ell_over_dp = 10.0;       ///< l / d_p; the seed's "l = 10" read as 10 d_p [-]
    CriticalStateLaw law;            ///< Pi(phi), seed eq. (4.1)
    double phi_mean = 0.76;          ///< area-weighted mean area fraction, eq. (3.6a) [-]
    double phi_inner = 0.70;         ///< phi(r_i), eq. (3.6b) [-]
    double phi_outer = 0.77;         ///< phi(r_o), eq. (3.6c) [-]
    double mu_w_over_mu = 0.99;      ///< inner-wall to internal friction ratio (captions, appendix) [-]
    double mu_base_over_mu = 3.76;   ///< base to internal friction ratio [-]
    double slip_coefficient = 0.63;  ///< K of the slip condition (3.4a) [-]
    double rho_p = 1060.0;           ///< particle density [kg/m^3]
    double g = 9.81;                 ///< gravitational acceleration [m/s^2]
    double u_w = 0.011;              ///< inner-wall speed r_i Omega [m/s]; u scales with it
    ShearOperator shear_operator = ShearOperator::printed;  ///< operator in the non-local term
    PhiProfileModel phi_model = PhiProfileModel::nonlocal;  ///< non-local or uniform phi
    int intervals = 100;                                    ///< grid intervals N (the seed uses N = 100)
};

/// Steady Couette profiles on the nodes r_j = r_i + j (r_o - r_i)/N.
struct CouetteSolution {
    std::vector<double> r;                     ///< radius [m]
    std::vector<double> phi;                   ///< area fraction [-]
    std::vector<double> u;                     ///< azimuthal velocity u_theta [m/s]
    std::vector<double> shear_rate;            ///< gamma_dot = |u' - u/r| [1/s]
    std::vector<double> sigma_rtheta_over_mu;  ///< sigma_rtheta / mu from the integrated (3.3b) [Pa]
    double p_c = 0.0;                          ///< critical-state pressure = -sigma_rr [Pa]
    double slip_velocity = 0.0;                ///< u_w - u(r_i) [m/s]
    double min_u = 0.0;                        ///< min of u sign(u_w): checks u sign(u_w) >= 0 [m/s]
    double mean_phi = 0.0;                     ///< discrete weighted mean of phi [-]
    double shear_band_width = 0.0;             ///< first r - r_i where u/u_w < 0.01 [m] (0 if none)
    NewtonReport newton_phi;                   ///< phi solve (rows scaled by 1/alpha)
    NewtonReport newton_u;                     ///< u solve (rows nondimensional)
};

/// Solves the steady Couette problem; throws std::invalid_argument or std::runtime_error.
CouetteSolution solve_couette(const CouetteParams& params, const NewtonOptions& options = {});

}  // namespace screwdem::theory
