#pragma once
/// \file
/// Damped Newton iteration for the finite-difference boundary-value problems of the theory module.
/// Each step solves J dx = -F with Eigen's SparseLU (the Jacobians are banded plus one dense row or
/// column for the integral constraints, which SparseLU's column ordering handles well) and halves the
/// step until the residual 2-norm decreases and the iterate is admissible.

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <functional>
#include <string>

namespace screwdem::theory {

/// Residual F(x) and its Jacobian dF/dx, assembled together.
using ResidualAndJacobian =
    std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J)>;
/// Optional test that an iterate lies where F is defined (e.g. phi_min < phi < phi_max).
using Admissible = std::function<bool(const Eigen::VectorXd& x)>;

/// Stopping rules for solve_newton.
struct NewtonOptions {
    double tolerance = 1e-12;  ///< stop when the residual 2-norm (nondimensional) is below this
    int max_iterations = 60;   ///< give up after this many Newton steps
    int max_halvings = 40;     ///< line-search step halvings per Newton step
};

/// Outcome of solve_newton.
struct NewtonReport {
    double residual_norm = 0.0;      ///< 2-norm of F at the returned x (nondimensional)
    int iterations = 0;              ///< Newton steps taken
    bool converged = false;          ///< residual_norm < tolerance, or at_rounding_floor
    bool at_rounding_floor = false;  ///< stopped because ||dx|| <= 1e-12 (1 + ||x||) (fine grids)
};

/// Solves F(x) = 0 starting from x (overwritten with the solution).
NewtonReport solve_newton(const ResidualAndJacobian& f, Eigen::VectorXd& x, const NewtonOptions& options = {},
                          const Admissible& admissible = {});

/// Throws std::runtime_error "<what> did not converge (residual R[ after N iterations])" unless
/// `report` converged; the one wording of every solver's failure.
void require_converged(const NewtonReport& report, const std::string& what, bool with_iterations = false);

}  // namespace screwdem::theory
