// Damped Newton with SparseLU; see newton.hpp.
#include "screwdem/theory/newton.hpp"

#include <Eigen/SparseLU>

#include <cmath>
#include <stdexcept>

namespace screwdem::theory {

NewtonReport solve_newton(const ResidualAndJacobian& f, Eigen::VectorXd& x, const NewtonOptions& opt,
                          const Admissible& admissible) {
    NewtonReport rep;
    Eigen::VectorXd F(x.size());
    Eigen::SparseMatrix<double> J(x.size(), x.size());
    f(x, F, J);
    rep.residual_norm = F.norm();
    Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
    Eigen::VectorXd Ftrial(x.size());
    Eigen::SparseMatrix<double> Jtrial(x.size(), x.size());
    while (rep.residual_norm >= opt.tolerance && rep.iterations < opt.max_iterations) {
        lu.compute(J);
        if (lu.info() != Eigen::Success) break;
        const Eigen::VectorXd dx = lu.solve(-F);
        if (lu.info() != Eigen::Success || !dx.allFinite()) break;
        // Backtracking: accept the first step length that is admissible and lowers ||F||; the
        // full step is almost always taken, the halvings only guard the first iterations of the
        // strongly nonlinear phi problem.
        double step = 1.0;
        bool accepted = false;
        for (int h = 0; h <= opt.max_halvings; ++h, step *= 0.5) {
            const Eigen::VectorXd xt = x + step * dx;
            if (admissible && !admissible(xt)) continue;
            f(xt, Ftrial, Jtrial);
            const double nt = Ftrial.norm();
            if (std::isfinite(nt) && nt < rep.residual_norm) {
                x = xt;
                F.swap(Ftrial);
                J.swap(Jtrial);
                rep.residual_norm = nt;
                accepted = true;
                break;
            }
        }
        ++rep.iterations;
        if (!accepted) {
            // No decrease is possible once F is at its rounding floor: accept if the full Newton
            // correction is itself at rounding level.
            rep.at_rounding_floor = dx.lpNorm<Eigen::Infinity>() <= 1e-12 * (1.0 + x.lpNorm<Eigen::Infinity>());
            break;
        }
    }
    rep.converged = rep.residual_norm < opt.tolerance || rep.at_rounding_floor;
    return rep;
}

void require_converged(const NewtonReport& report, const std::string& what, bool with_iterations) {
    if (report.converged) return;
    throw std::runtime_error(what + " did not converge (residual " + std::to_string(report.residual_norm) +
                             (with_iterations ? " after " + std::to_string(report.iterations) + " iterations)" : ")"));
}

}  // namespace screwdem::theory
