// Steady plane shear of the non-local model; see nonlocal_plane_shear.hpp.
#include "screwdem/theory/nonlocal_plane_shear.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace screwdem::theory {

namespace {

/// phi(y) and p_c from (3.1c) with the wall values and the closure of the parameters.
PackingFractionProfile plane_shear_profile(const PlaneShearParams& P, const NewtonOptions& options) {
    const PackingFractionProblem pb{.law = P.law,
                                    .geometry = Geometry::planar,
                                    .x_begin = 0.0,
                                    .x_end = P.height,
                                    .ell = P.ell_over_dp * P.d_p,
                                    .phi_begin = P.phi_bottom,
                                    .phi_end = P.phi_top,
                                    .closure = P.closure,
                                    .phi_mean = P.phi_mean,
                                    .critical_pressure = P.critical_pressure,
                                    .intervals = P.intervals};
    return solve_packing_fraction(pb, options);
}

/// Velocity rows for U = u/u_w, W = u' H/u_w interleaved; rows nondimensional, as in the
/// Couette solver. tau = sigma_xy / (mu p_c), lpi_j = l^2 Pi_j / (H^2 p_c).
struct PlaneShearAssembler {
    int N;
    double kslip, tau;
    std::vector<double> lpi, wq;

    static int U(int j) { return 2 * j; }
    static int W(int j) { return 2 * j + 1; }

    void operator()(const Eigen::VectorXd& X, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) const {
        const int n = 2 * (N + 1);
        const double hh = 1.0 / N;
        std::vector<Eigen::Triplet<double>> t;
        t.reserve(8 * n);
        F.resize(n);
        int row = 0;
        // Slip at y = 0 (normal +y into the material): u + u_w = K d_p u'.
        F[row] = X[U(0)] + 1.0 - kslip * X[W(0)];
        t.emplace_back(row, U(0), 1.0);
        t.emplace_back(row, W(0), -kslip);
        ++row;
        for (int j = 0; j < N; ++j, ++row) {  // u' = w, trapezoidal
            F[row] = (X[U(j + 1)] - X[U(j)]) / hh - 0.5 * (X[W(j)] + X[W(j + 1)]);
            t.emplace_back(row, U(j + 1), 1.0 / hh);
            t.emplace_back(row, U(j), -1.0 / hh);
            t.emplace_back(row, W(j), -0.5);
            t.emplace_back(row, W(j + 1), -0.5);
        }
        for (int j = 1; j < N; ++j, ++row) {  // p_c w - l^2 Pi w'' - tau |w| = 0, times h^2/p_c
            const double w = X[W(j)];
            const double sgn = w > 0.0 ? 1.0 : (w < 0.0 ? -1.0 : 0.0);
            F[row] = hh * hh * (w - tau * std::abs(w)) - lpi[j] * (X[W(j - 1)] - 2.0 * w + X[W(j + 1)]);
            t.emplace_back(row, W(j), hh * hh * (1.0 - tau * sgn) + 2.0 * lpi[j]);
            t.emplace_back(row, W(j - 1), -lpi[j]);
            t.emplace_back(row, W(j + 1), -lpi[j]);
        }
        // Slip at y = H (normal -y into the material): u - u_w = -K d_p u'.
        F[row] = X[U(N)] - 1.0 + kslip * X[W(N)];
        t.emplace_back(row, U(N), 1.0);
        t.emplace_back(row, W(N), kslip);
        ++row;
        // Zero net flux relative to the mean wall velocity (0): trapezoidal mean of U.
        double m = 0.0;
        for (int j = 0; j <= N; ++j) {
            m += wq[j] * X[U(j)];
            t.emplace_back(row, U(j), wq[j]);
        }
        F[row] = m;
        J.resize(n, n);
        J.setFromTriplets(t.begin(), t.end());
    }
};

}  // namespace

PlaneShearSolution solve_plane_shear(const PlaneShearParams& P, const NewtonOptions& options) {
    if (!(P.height > 0.0 && P.d_p > 0.0 && P.ell_over_dp >= 0.0))
        throw std::invalid_argument("plane shear: need H > 0, d_p > 0, l >= 0");
    if (!(P.u_w != 0.0)) throw std::invalid_argument("plane shear: u_w must be non-zero");
    const int N = P.intervals;
    const double ell = P.ell_over_dp * P.d_p;
    auto prof = plane_shear_profile(P, options);

    PlaneShearSolution S;
    S.y = std::move(prof.x);
    S.phi = std::move(prof.phi);
    S.p_c = prof.p_c;
    S.mean_phi = prof.mean_phi;
    S.newton_phi = prof.newton;
    if (!(S.p_c > 0.0))  // tensile normal stress: outside the model (see nonlocal_couette.cpp)
        throw std::invalid_argument("plane shear: the phi conditions give p_c = " + std::to_string(S.p_c) +
                                    " Pa <= 0 (tension); raise phi_mean above the wall values or "
                                    "reduce ell_over_dp");
    // Wall friction at the top wall (which drags the material in +x): sigma_xy = mu_w p_c.
    S.sigma_xy_over_mu = (P.u_w > 0.0 ? 1.0 : -1.0) * P.mu_w_over_mu * S.p_c;

    const double hh = 1.0 / N;
    PlaneShearAssembler as{N, P.slip_coefficient * P.d_p / P.height, P.mu_w_over_mu, std::vector<double>(N + 1),
                           std::vector<double>(N + 1, hh)};
    for (int j = 0; j <= N; ++j)
        as.lpi[j] = ell * ell * critical_pressure(P.law, S.phi[j]) / (P.height * P.height * S.p_c);
    as.wq.front() = as.wq.back() = 0.5 * hh;
    Eigen::VectorXd X(2 * (N + 1));
    for (int j = 0; j <= N; ++j) {
        X[as.U(j)] = -1.0 + 2.0 * j * hh;
        X[as.W(j)] = 2.0;
    }
    S.newton_u = solve_newton(as, X, options);
    require_converged(S.newton_u, "plane shear: velocity Newton");
    S.u.resize(N + 1);
    S.shear_rate.resize(N + 1);
    for (int j = 0; j <= N; ++j) {
        S.u[j] = X[as.U(j)] * P.u_w;
        S.shear_rate[j] = std::abs(X[as.W(j)] * P.u_w / P.height);
    }
    S.slip_velocity_bottom = S.u.front() + P.u_w;
    S.slip_velocity_top = P.u_w - S.u.back();
    return S;
}

}  // namespace screwdem::theory
