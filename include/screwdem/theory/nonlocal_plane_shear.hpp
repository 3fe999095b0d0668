#pragma once
/// \file
/// Steady plane shear without gravity in the non-local model of Dsouza & Nott (2020): material
/// between walls at y = 0 (velocity -u_w) and y = H (velocity +u_w), the DEM validation case of
/// Dsouza & Nott (2020). Planar analogue of seed eqs. (3.3)-(3.6):
///   phi:  p_c = Pi - l^2 Pi' phi'' = const, phi at both walls, mean phi (or p_c) given;
///   u:    sigma_xy / mu = [p_c u' - l^2 Pi u'''] / |u'| = const = (mu_w/mu) p_c   (wall friction),
///         slip u - u_wall = K d_p du/dn at each wall (n the normal into the material; planar form
///         of seed eq. 3.4a), and the mean velocity equal to the mean wall velocity.
/// The last condition is needed because sigma_xy is uniform: wall friction at the second wall
/// repeats the first, and with w = u' the equation ell^2 Pi w'' = (p_c - tau) w leaves the
/// amplitude of the odd mode of w undetermined (see docs/theory.md). Zero net flux relative to the
/// walls removes that mode without forcing symmetry pointwise.

#include "screwdem/theory/critical_state.hpp"
#include "screwdem/theory/newton.hpp"
#include "screwdem/theory/packing_fraction.hpp"

#include <vector>

namespace screwdem::theory {

/// Parameters of steady plane shear; material defaults as in the Couette case.
struct PlaneShearParams {
    double height = 0.3;                                     ///< wall separation H [m] (30 d_p)
    double d_p = 0.01;                                       ///< particle diameter [m]
    double ell_over_dp = 10.0;                               ///< l / d_p [-]
    CriticalStateLaw law;                                    ///< Pi(phi)
    double phi_bottom = 0.70;                                ///< phi at y = 0 [-]
    double phi_top = 0.70;                                   ///< phi at y = H [-]
    PhiClosure closure = PhiClosure::mean_packing_fraction;  ///< mean phi or p_c imposed
    double phi_mean = 0.76;                                  ///< imposed mean phi [-]
    double critical_pressure = 6.0;                          ///< imposed p_c when closure = critical_pressure [Pa]
    double mu_w_over_mu = 0.99;                              ///< wall to internal friction ratio [-]
    double slip_coefficient = 0.63;                          ///< K of the slip condition [-]
    double u_w = 0.011;   ///< wall speed; walls move at -u_w (y = 0) and +u_w (y = H) [m/s]
    int intervals = 100;  ///< grid intervals N
};

/// Steady plane-shear profiles on the nodes y_j = j H / N.
struct PlaneShearSolution {
    std::vector<double> y;              ///< position [m]
    std::vector<double> phi;            ///< packing fraction [-]
    std::vector<double> u;              ///< velocity along the walls [m/s]
    std::vector<double> shear_rate;     ///< |du/dy| [1/s]
    double p_c = 0.0;                   ///< critical-state pressure = -sigma_yy [Pa]
    double sigma_xy_over_mu = 0.0;      ///< uniform shear stress / mu = sign(u_w) (mu_w/mu) p_c [Pa]
    double slip_velocity_bottom = 0.0;  ///< u(0) - (-u_w) [m/s]
    double slip_velocity_top = 0.0;     ///< u_w - u(H) [m/s]
    double mean_phi = 0.0;              ///< discrete mean phi [-]
    NewtonReport newton_phi;            ///< phi solve
    NewtonReport newton_u;              ///< u solve
};

/// Solves steady plane shear; throws std::invalid_argument or std::runtime_error.
PlaneShearSolution solve_plane_shear(const PlaneShearParams& params, const NewtonOptions& options = {});

}  // namespace screwdem::theory
