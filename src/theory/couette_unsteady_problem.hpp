#pragma once
// The discrete problem of the unsteady Couette solver (seed eqs. 4.2-4.5): unknowns, grid, and the
// residual with its exact Jacobian. Private to src/theory: nonlocal_couette_unsteady.cpp steps it
// in time; detail::couette_unsteady_jacobian_error checks the Jacobian by differences.
#include "screwdem/theory/nonlocal_couette_unsteady.hpp"

#include <vector>

namespace screwdem::theory::unsteady {

/// Unknowns per node j, interleaved as X[8j + k] so the Jacobian is banded. All nondimensional:
/// lengths by L = r_o - r_i, velocities by |u_w|, shear rates by |u_w|/L, stresses by p_ref.
enum Var { PHI = 0, UR, WR, TRR, PRS, UT, WT, SRT, NVAR };

/// Grid and its stencil weights.
struct Grid {
    int N = 0;
    double hh = 0.0;                 ///< step / L
    std::vector<double> rho, wq;     ///< r/L; trapezoidal weights hh*rho (halved at the walls)
    std::vector<double> cm, c0, cp;  ///< hh^2 L[w] = cm w_{j-1} + c0 w_j + cp w_{j+1}
    std::vector<double> dm, dp;      ///< hh^2 lap f = dm f_{j-1} - 2 f_j + dp f_{j+1}
};

/// p_c = Pi - l^2 Pi' lap phi (3.1c) at the interior nodes, its phi derivatives (at j-1, j, j+1),
/// and l^2 Pi with its derivative.
struct CriticalPressureRows {
    std::vector<double> pc, dpc_m, dpc_0, dpc_p, lam, dlam;
};

/// Residual rows being written: F, the Jacobian triplets and the current row.
struct RowWriter {
    const Eigen::VectorXd& X;
    Eigen::VectorXd& F;
    std::vector<Eigen::Triplet<double>>& t;
    int row = 0;
    void add(int col, double v) { t.emplace_back(row, col, v); }
    double x(int j, int k) const { return X[NVAR * j + k]; }
};

/// The nondimensional problem; assemble() evaluates all 8(N+1) rows and their Jacobian.
struct Problem {
    Grid g;
    CriticalStateLaw law;
    double p_ref = 1.0;                                   ///< Pi(mean phi_0) [Pa]
    double l2 = 0.0;                                      ///< (l/L)^2
    double mu = 0.5, mu_b = 0.5, beta = 1.0, eps = 1e-6;  ///< friction, dilatancy, sliding regularisation
    double mu_w_over_mu = 0.99;                           ///< wall friction ratio
    double kslip = 0.0;                                   ///< K d_p / L
    double phi_i = 0.7;                                   ///< critical-state wall value of (4.5b)
    double base_r = 0.0;                                  ///< mu_base rho_p g L / p_ref (r momentum, absolute mu_base)
    double base_t = 0.0;  ///< (mu_base/mu) rho_p g L / p_ref (theta momentum divided by mu)
    /// Time-derivative row: a phi_j - rhs_j + dt/wq_j (flux difference); frozen: phi_j - rhs_j.
    bool frozen = false;
    double a = 1.0, dt = 0.0;  ///< coefficient of phi^{n+1} and the step
    std::vector<double> rhs;   ///< right-hand side of the time-derivative rows

    /// Index of unknown k at node j.
    static int ix(int j, int k) { return NVAR * j + k; }
    /// All rows and the Jacobian at X.
    void assemble(const Eigen::VectorXd& X, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) const;

private:
    CriticalPressureRows critical_pressure_rows(const Eigen::VectorXd& X) const;
    void mass_row(RowWriter& w, int j) const;
    void interval_rows(RowWriter& w, int j) const;
    void constitutive_rows(RowWriter& w, int j, const CriticalPressureRows& c) const;
    void radial_row(RowWriter& w, int j) const;
    void inner_wall_rows(RowWriter& w) const;
    void outer_wall_rows(RowWriter& w) const;
    void extrapolate(RowWriter& w, int v, int j0, int dir) const;
};

/// Throws std::invalid_argument for inconsistent parameters.
void validate(const UnsteadyCouetteParams& U);
/// Problem set up from the parameters (shared by the solver and the Jacobian check); r gets the nodes.
Problem make_problem(const UnsteadyCouetteParams& U, const std::vector<double>& phi0, std::vector<double>& r);
/// int phi r dr by the trapezoidal rule [m^2].
double trapezoid_mass(const Grid& g, const Eigen::VectorXd& X, double L);

}  // namespace screwdem::theory::unsteady
