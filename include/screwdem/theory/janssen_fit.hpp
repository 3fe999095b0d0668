#pragma once
/// \file
/// Janssen-type exponential decay of the barrel normal stress along the helical coordinate,
/// sigma_rr(zeta) = sigma_0 exp(-K zeta) (Nott, "Precision powder feeding", seed slide "Solution for
/// the velocity and stress"; same origin as Janssen's silo saturation). Fitted by weighted linear
/// least squares on ln sigma = ln sigma_0 - K zeta, with standard errors from the covariance.

#include <vector>

namespace screwdem::theory {

/// How the weights passed to fit_janssen are to be read.
enum class WeightMeaning {
    relative,          ///< relative weights; covariance scaled by the reduced chi^2 (default)
    inverse_variance,  ///< w_i = 1/variance of the fitted quantity; covariance unscaled
};

/// Result of fit_janssen.
struct JanssenFit {
    double sigma0 = 0.0;            ///< sigma_rr at zeta = 0 [unit of sigma, e.g. Pa]
    double decay_rate = 0.0;        ///< K [1/unit of zeta, e.g. 1/m]
    double sigma0_error = 0.0;      ///< standard error of sigma0 (delta method) [unit of sigma]
    double decay_rate_error = 0.0;  ///< standard error of K [1/unit of zeta]
    double correlation = 0.0;       ///< correlation of ln sigma0 and K [-]
    double decay_length = 0.0;      ///< 1/K [unit of zeta]
    double chi2 = 0.0;              ///< weighted sum of squared residuals of ln sigma [-]
    int dof = 0;                    ///< n - 2
};

/// Fits ln sigma = ln sigma0 - K zeta (multiplicative scatter); weights empty means equal weights.
/// For WeightMeaning::inverse_variance the weights are 1/var(ln sigma_i). Throws
/// std::invalid_argument for fewer than 3 points, non-positive sigma or weights, or sizes that differ.
JanssenFit fit_janssen(const std::vector<double>& zeta, const std::vector<double>& sigma,
                       const std::vector<double>& weights = {}, WeightMeaning meaning = WeightMeaning::relative);

/// Fits sigma = sigma0 exp(-K zeta) by weighted nonlinear least squares on sigma itself
/// (Levenberg-Marquardt from the log-linear fit of the positive points), for additive scatter,
/// where taking logs biases K and fails for sigma <= 0. Weights, if given, are relative or
/// 1/var(sigma_i); covariance (J^T W J)^-1, scaled by the reduced chi^2 for relative weights.
/// Throws std::invalid_argument for bad input and std::runtime_error if it does not converge.
JanssenFit fit_janssen_nonlinear(const std::vector<double>& zeta, const std::vector<double>& sigma,
                                 const std::vector<double>& weights = {},
                                 WeightMeaning meaning = WeightMeaning::relative);

}  // namespace screwdem::theory
