#pragma once
/// \file
/// Steady packing-fraction profile of the non-local model of Dsouza & Nott (2020): at the critical
/// state the normal stress is uniform, so (seed eq. 3.3a, its planar analogue for plane shear)
///   p_c = Pi(phi) - l^2 Pi'(phi) lap(phi) = const,  lap = d2/dx2 + (k/x) d/dx,
/// with k = 1 for the cylindrical Couette cell (x = r) and k = 0 for plane shear (x = y).
/// Three conditions close the second-order equation with its unknown constant p_c: phi at both
/// walls (seed eq. 3.6b,c) and either the area-weighted mean (3.6a) or p_c itself (a
/// pressure-controlled wall, as in a DEM plane-shear cell).
/// Discretisation: uniform grid, second-order central differences, the mean by the trapezoidal
/// rule (exact for the weight r); solved by Newton with SparseLU (newton.hpp).

#include "screwdem/theory/critical_state.hpp"
#include "screwdem/theory/newton.hpp"

#include <vector>

namespace screwdem::theory {

/// Planar (weight 1) or cylindrical (weight r) one-dimensional domain.
enum class Geometry { planar, cylindrical };

/// Which third condition fixes the level of phi.
enum class PhiClosure {
    mean_packing_fraction,  ///< area-weighted mean of phi given (seed eq. 3.6a)
    critical_pressure,      ///< p_c given (pressure-controlled wall)
};

/// Input of solve_packing_fraction.
struct PackingFractionProblem {
    CriticalStateLaw law;                                    ///< Pi(phi)
    Geometry geometry = Geometry::cylindrical;               ///< weight of the mean and of lap
    double x_begin = 0.16;                                   ///< first wall position (r_i or 0) [m]
    double x_end = 0.27;                                     ///< second wall position (r_o or H) [m]
    double ell = 0.1;                                        ///< mesoscopic length l [m]
    double phi_begin = 0.70;                                 ///< phi at x_begin [-]
    double phi_end = 0.77;                                   ///< phi at x_end [-]
    PhiClosure closure = PhiClosure::mean_packing_fraction;  ///< third condition
    double phi_mean = 0.76;                                  ///< imposed mean (mean closure) [-]
    double critical_pressure = 6.0;                          ///< imposed p_c (pressure closure) [Pa]
    int intervals = 100;                                     ///< number of grid intervals N (N+1 nodes)
};

/// Result of solve_packing_fraction.
struct PackingFractionProfile {
    std::vector<double> x;    ///< node positions [m]
    std::vector<double> phi;  ///< packing (area) fraction at the nodes [-]
    double p_c = 0.0;         ///< critical-state pressure, uniform across the gap [Pa]
    double mean_phi = 0.0;    ///< trapezoidal weighted mean of phi (check of the closure) [-]
    NewtonReport newton;      ///< residual (rows / alpha, interior rows x h^2/(h^2+l^2)), iterations
};

/// Solves the phi problem; throws std::invalid_argument on inconsistent input and
/// std::runtime_error if Newton fails to converge.
PackingFractionProfile solve_packing_fraction(const PackingFractionProblem& problem, const NewtonOptions& options = {});

/// Trapezoidal weighted mean of values on a uniform grid (weight 1 or r) [same unit as values].
double weighted_mean(const std::vector<double>& x, const std::vector<double>& values, Geometry g);

}  // namespace screwdem::theory
