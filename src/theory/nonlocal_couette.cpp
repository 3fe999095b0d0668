// Steady Couette flow of the non-local model, seed eqs. (3.3)-(3.6); see nonlocal_couette.hpp.
#include "screwdem/theory/nonlocal_couette.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace screwdem::theory {

namespace {

/// phi(r), p_c and the mean phi: non-local (3.3a) with the wall values and the mean, or uniform.
void couette_profile(const CouetteParams& P, const NewtonOptions& options, CouetteSolution& S) {
    const int N = P.intervals;
    if (P.phi_model == PhiProfileModel::nonlocal) {
        const PackingFractionProblem pb{.law = P.law,
                                        .geometry = Geometry::cylindrical,
                                        .x_begin = P.r_i,
                                        .x_end = P.r_o,
                                        .ell = P.ell_over_dp * P.d_p,
                                        .phi_begin = P.phi_inner,
                                        .phi_end = P.phi_outer,
                                        .closure = PhiClosure::mean_packing_fraction,
                                        .phi_mean = P.phi_mean,
                                        .intervals = N};
        auto prof = solve_packing_fraction(pb, options);
        S.r = std::move(prof.x);
        S.phi = std::move(prof.phi);
        S.p_c = prof.p_c;
        S.newton_phi = prof.newton;
    } else {
        if (N < 4) throw std::invalid_argument("couette: need at least 4 grid intervals");
        S.r.resize(N + 1);
        for (int j = 0; j <= N; ++j) S.r[j] = P.r_i + (P.r_o - P.r_i) * j / N;
        S.phi.assign(N + 1, P.phi_mean);
        S.p_c = critical_pressure(P.law, P.phi_mean);
    }
    S.mean_phi = weighted_mean(S.r, S.phi, Geometry::cylindrical);
    // A convex phi profile can make -l^2 Pi' lap(phi) outweigh Pi: p_c <= 0 means a tensile
    // normal stress, outside the model (and the friction conditions lose their meaning).
    if (!(S.p_c > 0.0))
        throw std::invalid_argument("couette: the phi conditions give p_c = " + std::to_string(S.p_c) +
                                    " Pa <= 0 (tension); choose phi_inner, phi_outer, phi_mean with "
                                    "phi_mean above the wall values or a smaller ell_over_dp");
}

/// sigma_rtheta/mu from (3.3b) integrated from r_i with (3.4b): the wall drives the flow in
/// +theta, so the traction -sigma_rtheta on the material is +mu_w p_c (sigma_rr = -p_c).
/// r^2 tau(r) = -r_i^2 (mu_w/mu) p_c + (mu_base/mu) rho_p g int_{r_i}^r phi s^2 ds (trapezoid).
std::vector<double> couette_shear_stress(const CouetteParams& P, const CouetteSolution& S) {
    const int N = P.intervals;
    const double base = P.mu_base_over_mu * P.rho_p * P.g;  // [Pa/m] per unit phi
    std::vector<double> tau(N + 1);
    double integral = 0.0;
    for (int j = 0; j <= N; ++j) {
        if (j > 0) {
            const double h = S.r[j] - S.r[j - 1];
            integral += 0.5 * h * (S.phi[j - 1] * S.r[j - 1] * S.r[j - 1] + S.phi[j] * S.r[j] * S.r[j]);
        }
        tau[j] = (-P.r_i * P.r_i * P.mu_w_over_mu * S.p_c + base * integral) / (S.r[j] * S.r[j]);
    }
    return tau;
}

/// Rows for the nondimensional unknowns U_j = u_j/u_w and W_j = w_j L/u_w with L = r_o - r_i,
/// interleaved as X[2j] = U_j, X[2j+1] = W_j so the Jacobian is banded.
struct CouetteAssembler {
    int N;
    double kslip, c4;
    std::vector<double> rho, lpi, tau;  // r/L, l^2 Pi/(L^2 p_c), sigma_rtheta/(mu p_c)

    static int U(int j) { return 2 * j; }
    static int W(int j) { return 2 * j + 1; }

    void operator()(const Eigen::VectorXd& X, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) const {
        const int n = 2 * (N + 1);
        const double hh = 1.0 / N;  // grid step in units of L
        std::vector<Eigen::Triplet<double>> t;
        t.reserve(8 * n);
        F.resize(n);
        int row = 0;
        // Slip (3.4a): u - u_w = K d_p (w + 2u/r) at r_i.
        F[row] = X[U(0)] - 1.0 - kslip * (X[W(0)] + 2.0 * X[U(0)] / rho[0]);
        t.emplace_back(row, U(0), 1.0 - 2.0 * kslip / rho[0]);
        t.emplace_back(row, W(0), -kslip);
        ++row;
        // u' = w + u/r by the trapezoidal rule on each interval (second order).
        for (int j = 0; j < N; ++j, ++row) {
            F[row] = (X[U(j + 1)] - X[U(j)]) / hh - 0.5 * (X[W(j)] + X[W(j + 1)]) -
                     0.5 * (X[U(j)] / rho[j] + X[U(j + 1)] / rho[j + 1]);
            t.emplace_back(row, U(j + 1), 1.0 / hh - 0.5 / rho[j + 1]);
            t.emplace_back(row, U(j), -1.0 / hh - 0.5 / rho[j]);
            t.emplace_back(row, W(j), -0.5);
            t.emplace_back(row, W(j + 1), -0.5);
        }
        // theta momentum multiplied by gamma_dot and by h^2/p_c (rows O(1)):
        // p_c w - l^2 Pi (w'' + w'/r - c4 w/r^2) - tau |w| = 0.
        for (int j = 1; j < N; ++j, ++row) {
            const double w = X[W(j)];
            const double cm = 1.0 - 0.5 * hh / rho[j];
            const double cp = 1.0 + 0.5 * hh / rho[j];
            const double c0 = -2.0 - c4 * hh * hh / (rho[j] * rho[j]);
            const double lap = cm * X[W(j - 1)] + c0 * w + cp * X[W(j + 1)];  // h^2 L[w]
            const double sgn = w > 0.0 ? 1.0 : (w < 0.0 ? -1.0 : 0.0);
            F[row] = hh * hh * (w - tau[j] * std::abs(w)) - lpi[j] * lap;
            t.emplace_back(row, W(j), hh * hh * (1.0 - tau[j] * sgn) - lpi[j] * c0);
            t.emplace_back(row, W(j - 1), -lpi[j] * cm);
            t.emplace_back(row, W(j + 1), -lpi[j] * cp);
        }
        // (3.5): u = 0 and u' = w + u/r = 0 at r_o.
        F[row] = X[U(N)];
        t.emplace_back(row, U(N), 1.0);
        ++row;
        F[row] = X[W(N)];
        t.emplace_back(row, W(N), 1.0);
        J.resize(n, n);
        J.setFromTriplets(t.begin(), t.end());
    }
};

/// Velocity outputs from the solved X; the problem was solved for a wall moving in +theta, for
/// u_w < 0 the solution is its mirror image (u scales with u_w, the shear stress changes sign).
void couette_velocity_outputs(const CouetteParams& P, const Eigen::VectorXd& X, CouetteSolution& S) {
    const int N = P.intervals;
    const double L = P.r_o - P.r_i;
    S.u.resize(N + 1);
    S.shear_rate.resize(N + 1);
    for (int j = 0; j <= N; ++j) {
        S.u[j] = X[CouetteAssembler::U(j)] * P.u_w;
        S.shear_rate[j] = std::abs(X[CouetteAssembler::W(j)]) * std::abs(P.u_w) / L;
    }
    if (P.u_w < 0.0)
        for (auto& t : S.sigma_rtheta_over_mu) t = -t;
    S.slip_velocity = P.u_w - S.u[0];
    const auto [lo, hi] = std::minmax_element(S.u.begin(), S.u.end());
    S.min_u = P.u_w > 0.0 ? *lo : -*hi;
    for (int j = 0; j <= N; ++j)
        if (S.u[j] / P.u_w < 0.01) {
            S.shear_band_width = S.r[j] - P.r_i;
            break;
        }
}

}  // namespace

CouetteSolution solve_couette(const CouetteParams& P, const NewtonOptions& options) {
    if (!(P.r_o > P.r_i && P.r_i > 0.0)) throw std::invalid_argument("couette: need 0 < r_i < r_o");
    if (!(P.d_p > 0.0 && P.ell_over_dp >= 0.0)) throw std::invalid_argument("couette: need d_p > 0, l >= 0");
    if (!(P.u_w != 0.0)) throw std::invalid_argument("couette: u_w must be non-zero");
    const int N = P.intervals;
    const double ell = P.ell_over_dp * P.d_p;
    CouetteSolution S;
    couette_profile(P, options, S);
    const double pc = S.p_c;
    S.sigma_rtheta_over_mu = couette_shear_stress(P, S);

    const double L = P.r_o - P.r_i;
    CouetteAssembler as{N,
                        P.slip_coefficient * P.d_p / L,
                        P.shear_operator == ShearOperator::tensor_laplacian ? 4.0 : 0.0,
                        std::vector<double>(N + 1),
                        std::vector<double>(N + 1),
                        std::vector<double>(N + 1)};
    for (int j = 0; j <= N; ++j) {
        as.rho[j] = S.r[j] / L;
        as.lpi[j] = ell * ell * critical_pressure(P.law, S.phi[j]) / (L * L * pc);  // l^2 Pi/(L^2 p_c)
        as.tau[j] = S.sigma_rtheta_over_mu[j] / pc;
    }
    // Guess: a decaying profile with w < 0 (the wall drags the material in +theta).
    Eigen::VectorXd X(2 * (N + 1));
    for (int j = 0; j <= N; ++j) {
        const double s = static_cast<double>(j) / N;
        X[as.U(j)] = (1.0 - s) * (1.0 - s);
        X[as.W(j)] = j < N ? -1.0 : 0.0;
    }
    S.newton_u = solve_newton(as, X, options);
    require_converged(S.newton_u, "couette: velocity Newton");
    couette_velocity_outputs(P, X, S);
    return S;
}

}  // namespace screwdem::theory
