// Unsteady Couette flow of the non-local model, seed eqs. (4.2)-(4.5); see nonlocal_couette_unsteady.hpp.
#include "screwdem/theory/nonlocal_couette_unsteady.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <limits>
#include <string>

namespace screwdem::theory {
namespace {

// Unknowns per node j, interleaved as X[8j + k] so the Jacobian is banded. All nondimensional:
// lengths by L = r_o - r_i, velocities by |u_w|, shear rates by |u_w|/L, stresses by p_ref.
enum Var { PHI = 0, UR, WR, TRR, PRS, UT, WT, SRT, NVAR };

struct Grid {
    int N = 0;
    double hh = 0.0;                      // step / L
    std::vector<double> rho, wq;          // r/L; trapezoidal weights hh*rho (halved at the walls)
    std::vector<double> cm, c0, cp;       // hh^2 L[w] = cm w_{j-1} + c0 w_j + cp w_{j+1}
    std::vector<double> dm, dp;           // hh^2 lap f = dm f_{j-1} - 2 f_j + dp f_{j+1}
};

// The nondimensional problem; assemble() evaluates all 8(N+1) rows and their Jacobian.
struct Problem {
    Grid g;
    CriticalStateLaw law;
    double p_ref = 1.0;      // Pi(mean phi_0) [Pa]
    double l2 = 0.0;         // (l/L)^2
    double mu = 0.5, mu_b = 0.5, beta = 1.0, eps = 1e-6;
    double mu_w_over_mu = 0.99;
    double kslip = 0.0;      // K d_p / L
    double phi_i = 0.7;      // critical-state wall value of (4.5b)
    double base_r = 0.0;     // mu_base rho_p g L / p_ref (r momentum, absolute mu_base)
    double base_t = 0.0;     // (mu_base/mu) rho_p g L / p_ref (theta momentum divided by mu)
    // Time-derivative row: a phi_j - rhs_j + dt/wq_j (flux difference); frozen: phi_j - rhs_j.
    bool frozen = false;
    double a = 1.0, dt = 0.0;
    std::vector<double> rhs;

    static int ix(int j, int k) { return NVAR * j + k; }

    void assemble(const Eigen::VectorXd& X, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) const {
        const int N = g.N;
        const double hh = g.hh, h2 = hh * hh;
        const int n = NVAR * (N + 1);
        std::vector<Eigen::Triplet<double>> t;
        t.reserve(40 * n);
        F.setZero(n);
        int row = 0;
        auto add = [&](int col, double v) { t.emplace_back(row, col, v); };
        auto x = [&](int j, int k) { return X[ix(j, k)]; };

        // p_c = Pi - l^2 Pi' lap phi (3.1c) at interior nodes, and its phi derivatives.
        std::vector<double> pc(N + 1, 0.0), dpc_m(N + 1, 0.0), dpc_0(N + 1, 0.0), dpc_p(N + 1, 0.0);
        std::vector<double> lam(N + 1, 0.0), dlam(N + 1, 0.0);
        for (int j = 1; j < N; ++j) {
            const double f = x(j, PHI);
            const double P0 = critical_pressure(law, f) / p_ref;
            const double P1 = critical_pressure_d1(law, f) / p_ref;
            const double P2 = critical_pressure_d2(law, f) / p_ref;
            const double lap = (g.dm[j] * x(j - 1, PHI) - 2.0 * f + g.dp[j] * x(j + 1, PHI)) / h2;
            pc[j] = P0 - l2 * P1 * lap;
            dpc_0[j] = P1 - l2 * P2 * lap + 2.0 * l2 * P1 / h2;
            dpc_m[j] = -l2 * P1 * g.dm[j] / h2;
            dpc_p[j] = -l2 * P1 * g.dp[j] / h2;
            lam[j] = l2 * P0;
            dlam[j] = l2 * P1;
        }

        for (int j = 0; j <= N; ++j) {
            // (4.2a) in conservative form on the trapezoidal cells: wq_j d phi_j/dt = -(F_{j+1/2} -
            // F_{j-1/2}), F = rho phi u_r, so sum_j wq_j phi_j is conserved exactly. Interior faces
            // average the two nodes; the faces next to the walls are closed with the wall values,
            // F_{1/2} = wq_0 phi_0 u_r'(r_i) and F_{N-1/2} = wq_N phi_N u_r'(r_o) = 0, so the wall
            // nodes obey (4.2a) at the wall, d phi/dt = -phi u_r' (u_r = 0 there): phi(r_i)
            // relaxes by (4.5b) and phi(r_o) stays at phi_0(r_o) by (4.5d).
            if (frozen) {
                F[row] = x(j, PHI) - rhs[j];
                add(ix(j, PHI), 1.0);
            } else {
                const double c = dt / g.wq[j];
                double flux = 0.0;
                auto face = [&](int jf, double sign) {  // sign * c * F_{jf+1/2}
                    if (jf == N - 1) return;            // F_{N-1/2} = wq_N phi_N w_r,N = 0
                    if (jf == 0) {
                        const double s = sign * c * g.wq[0];
                        flux += s * x(0, PHI) * x(0, WR);
                        add(ix(0, PHI), s * x(0, WR));
                        add(ix(0, WR), s * x(0, PHI));
                        return;
                    }
                    for (int m : {jf, jf + 1}) {
                        const double s = sign * 0.5 * c * g.rho[m];
                        flux += s * x(m, PHI) * x(m, UR);
                        add(ix(m, PHI), s * x(m, UR));
                        add(ix(m, UR), s * x(m, PHI));
                    }
                };
                if (j < N) face(j, 1.0);
                if (j > 0) face(j - 1, -1.0);
                F[row] = a * x(j, PHI) - rhs[j] + flux;
                add(ix(j, PHI), a);
            }
            ++row;
            if (j < N) {
                // u' = w + u/r by the trapezoidal rule, for u_r and u_theta (as the steady solver).
                for (auto [u, w] : {std::pair{UR, WR}, std::pair{UT, WT}}) {
                    F[row] = (x(j + 1, u) - x(j, u)) / hh - 0.5 * (x(j, w) + x(j + 1, w)) -
                             0.5 * (x(j, u) / g.rho[j] + x(j + 1, u) / g.rho[j + 1]);
                    add(ix(j + 1, u), 1.0 / hh - 0.5 / g.rho[j + 1]);
                    add(ix(j, u), -1.0 / hh - 0.5 / g.rho[j]);
                    add(ix(j, w), -0.5);
                    add(ix(j + 1, w), -0.5);
                    ++row;
                }
                // (4.2c) integrated over [r_j, r_{j+1}] (trapezoid): (rho^2 S)' = base_t phi rho^2 e,
                // e = u_theta/|u| with the regularised sliding direction (u_r, u_theta + eps).
                double b = 0.0;
                for (int m : {j, j + 1}) {
                    const double U = x(m, UR), V = x(m, UT) + eps;
                    const double s = std::sqrt(U * U + V * V);
                    const double e = V / s;
                    const double k = 0.5 * hh * base_t * g.rho[m] * g.rho[m];
                    b += k * x(m, PHI) * e;
                    add(ix(m, PHI), -k * e);
                    add(ix(m, UR), -k * x(m, PHI) * (-V * U / (s * s * s)));
                    add(ix(m, UT), -k * x(m, PHI) * (U * U / (s * s * s)));
                }
                F[row] = g.rho[j + 1] * g.rho[j + 1] * x(j + 1, SRT) - g.rho[j] * g.rho[j] * x(j, SRT) - b;
                add(ix(j + 1, SRT), g.rho[j + 1] * g.rho[j + 1]);
                add(ix(j, SRT), -g.rho[j] * g.rho[j]);
                ++row;
            }
            if (j >= 1 && j <= N - 1) {
                const double wr = x(j, WR), wt = x(j, WT);
                const double gam = std::sqrt(wr * wr + wt * wt + 1e-300);
                const double gr = wr / gam, gt = wt / gam;  // d gamma / d w_r, d w_theta
                // Constitutive rows multiplied by gamma_dot and h^2 (as the steady solver):
                //   h^2 (gamma T - p_c w) + l^2 Pi h^2 L[w] = 0, for T = tau_rr/mu (w = w_r) and
                //   S = sigma_rtheta/mu (w = w_theta), from (3.1a).
                for (auto [v, w] : {std::pair{TRR, WR}, std::pair{SRT, WT}}) {
                    const double lw = g.cm[j] * x(j - 1, w) + g.c0[j] * x(j, w) + g.cp[j] * x(j + 1, w);
                    F[row] = h2 * (gam * x(j, v) - pc[j] * x(j, w)) + lam[j] * lw;
                    add(ix(j, v), h2 * gam);
                    add(ix(j, WR), h2 * gr * x(j, v));
                    add(ix(j, WT), h2 * gt * x(j, v));
                    add(ix(j, w), -h2 * pc[j] + lam[j] * g.c0[j]);
                    add(ix(j - 1, w), lam[j] * g.cm[j]);
                    add(ix(j + 1, w), lam[j] * g.cp[j]);
                    add(ix(j, PHI), -h2 * dpc_0[j] * x(j, w) + dlam[j] * lw);
                    add(ix(j - 1, PHI), -h2 * dpc_m[j] * x(j, w));
                    add(ix(j + 1, PHI), -h2 * dpc_p[j] * x(j, w));
                    ++row;
                }
                // (3.1b) times gamma_dot: h^2 [gamma (p - p_c) + mu_b p_c d] - mu_b l^2 Pi h^2 lap d = 0,
                // d = div u = w_r + 2 u_r/r (the seed's + sign of the l^2 term, see docs/theory.md).
                auto dvar = [&](int m) { return x(m, WR) + 2.0 * x(m, UR) / g.rho[m]; };
                const double d = dvar(j);
                const double ld = g.dm[j] * dvar(j - 1) - 2.0 * d + g.dp[j] * dvar(j + 1);
                const double P = x(j, PRS);
                F[row] = h2 * (gam * (P - pc[j]) + mu_b * pc[j] * d) - mu_b * lam[j] * ld;
                add(ix(j, PRS), h2 * gam);
                add(ix(j, WR), h2 * gr * (P - pc[j]));
                add(ix(j, WT), h2 * gt * (P - pc[j]));
                const double dF_dpc = h2 * (-gam + mu_b * d);
                add(ix(j, PHI), dF_dpc * dpc_0[j] - mu_b * dlam[j] * ld);
                add(ix(j - 1, PHI), dF_dpc * dpc_m[j]);
                add(ix(j + 1, PHI), dF_dpc * dpc_p[j]);
                auto add_d = [&](int m, double coef) {  // coef * d_m
                    add(ix(m, WR), coef);
                    add(ix(m, UR), coef * 2.0 / g.rho[m]);
                };
                add_d(j, h2 * mu_b * pc[j] + 2.0 * mu_b * lam[j]);
                add_d(j - 1, -mu_b * lam[j] * g.dm[j]);
                add_d(j + 1, -mu_b * lam[j] * g.dp[j]);
                ++row;
            }
            if (j >= 1 && j <= N - 2) {
                // (4.2b) at r_{j+1/2}, times h: -(p_{j+1} - p_j) + mu [(T_{j+1} - T_j) + h (T_j +
                // T_{j+1})/r_{j+1/2}] - h base_r phi u_r/|u| = 0 (averages of the two nodes).
                const double rm = 0.5 * (g.rho[j] + g.rho[j + 1]);
                const double fm = 0.5 * (x(j, PHI) + x(j + 1, PHI));
                const double U = 0.5 * (x(j, UR) + x(j + 1, UR));
                const double V = 0.5 * (x(j, UT) + x(j + 1, UT)) + eps;
                const double s = std::sqrt(U * U + V * V);
                const double f = U / s;
                const double dfdU = V * V / (s * s * s), dfdV = -U * V / (s * s * s);
                F[row] = -(x(j + 1, PRS) - x(j, PRS)) +
                         mu * (x(j + 1, TRR) - x(j, TRR) + hh * (x(j, TRR) + x(j + 1, TRR)) / rm) -
                         hh * base_r * fm * f;
                add(ix(j + 1, PRS), -1.0);
                add(ix(j, PRS), 1.0);
                add(ix(j + 1, TRR), mu * (1.0 + hh / rm));
                add(ix(j, TRR), mu * (-1.0 + hh / rm));
                for (int m : {j, j + 1}) {
                    add(ix(m, PHI), -0.5 * hh * base_r * f);
                    add(ix(m, UR), -0.5 * hh * base_r * fm * dfdU);
                    add(ix(m, UT), -0.5 * hh * base_r * fm * dfdV);
                }
                ++row;
            }
            // Wall values of T and p (needed by (3.4b)) by quadratic extrapolation, third order.
            auto extrapolate = [&](int v, int j0, int dir) {
                F[row] = x(j0, v) - 3.0 * x(j0 + dir, v) + 3.0 * x(j0 + 2 * dir, v) - x(j0 + 3 * dir, v);
                add(ix(j0, v), 1.0);
                add(ix(j0 + dir, v), -3.0);
                add(ix(j0 + 2 * dir, v), 3.0);
                add(ix(j0 + 3 * dir, v), -1.0);
                ++row;
            };
            auto fix = [&](int v, int jj) {
                F[row] = x(jj, v);
                add(ix(jj, v), 1.0);
                ++row;
            };
            if (j == 0) {
                fix(UR, 0);  // (4.5a)
                // (4.5b): 2 u_r'/|w_theta| = beta (phi - phi_i); u_r' = w_r + u_r/r = w_r at r_i.
                const double wt = x(0, WT);
                const double sg = wt > 0.0 ? 1.0 : (wt < 0.0 ? -1.0 : 0.0);
                F[row] = 2.0 * x(0, WR) - beta * (x(0, PHI) - phi_i) * std::abs(wt);
                add(ix(0, WR), 2.0);
                add(ix(0, PHI), -beta * std::abs(wt));
                add(ix(0, WT), -beta * (x(0, PHI) - phi_i) * sg);
                ++row;
                // Slip (3.4a): u - u_w = K d_p (w + 2u/r).
                F[row] = x(0, UT) - 1.0 - kslip * (x(0, WT) + 2.0 * x(0, UT) / g.rho[0]);
                add(ix(0, UT), 1.0 - 2.0 * kslip / g.rho[0]);
                add(ix(0, WT), -kslip);
                ++row;
                // (3.4b), the wall driving the material: sigma_rtheta = -mu_w (-sigma_rr),
                // -sigma_rr = p - tau_rr, so S = -(mu_w/mu) (p - mu T).
                F[row] = x(0, SRT) + mu_w_over_mu * (x(0, PRS) - mu * x(0, TRR));
                add(ix(0, SRT), 1.0);
                add(ix(0, PRS), mu_w_over_mu);
                add(ix(0, TRR), -mu_w_over_mu * mu);
                ++row;
                extrapolate(TRR, 0, 1);
                extrapolate(PRS, 0, 1);
            }
            if (j == N) {
                fix(UR, N);  // (4.5c)
                fix(WR, N);  // (4.5d): u_r' = w_r + u_r/r = w_r at r_o
                fix(UT, N);  // (3.5a)
                fix(WT, N);  // (3.5b): u' = w + u/r = w at r_o
                extrapolate(TRR, N, -1);
                extrapolate(PRS, N, -1);
            }
        }
        J.resize(n, n);
        J.setFromTriplets(t.begin(), t.end());
    }
};

Grid make_grid(const CouetteParams& P) {
    Grid g;
    g.N = P.intervals;
    const double L = P.r_o - P.r_i;
    g.hh = 1.0 / g.N;
    const double c4 = P.shear_operator == ShearOperator::tensor_laplacian ? 4.0 : 0.0;
    const int N = g.N;
    g.rho.resize(N + 1);
    g.wq.resize(N + 1);
    g.cm.resize(N + 1);
    g.c0.resize(N + 1);
    g.cp.resize(N + 1);
    g.dm.resize(N + 1);
    g.dp.resize(N + 1);
    for (int j = 0; j <= N; ++j) {
        g.rho[j] = (P.r_i + (P.r_o - P.r_i) * j / N) / L;
        g.wq[j] = (j == 0 || j == N ? 0.5 : 1.0) * g.hh * g.rho[j];
        g.dm[j] = 1.0 - 0.5 * g.hh / g.rho[j];
        g.dp[j] = 1.0 + 0.5 * g.hh / g.rho[j];
        g.cm[j] = g.dm[j];
        g.cp[j] = g.dp[j];
        g.c0[j] = -2.0 - c4 * g.hh * g.hh / (g.rho[j] * g.rho[j]);
    }
    return g;
}

void validate(const UnsteadyCouetteParams& U) {
    const auto& P = U.steady;
    if (!(P.r_o > P.r_i && P.r_i > 0.0)) throw std::invalid_argument("couette-unsteady: need 0 < r_i < r_o");
    if (!(P.d_p > 0.0 && P.ell_over_dp >= 0.0))
        throw std::invalid_argument("couette-unsteady: need d_p > 0, l >= 0");
    if (!(P.u_w != 0.0)) throw std::invalid_argument("couette-unsteady: u_w must be non-zero");
    if (P.intervals < 8) throw std::invalid_argument("couette-unsteady: need at least 8 grid intervals");
    if (!(U.mu > 0.0 && U.mu_b >= 0.0 && U.beta >= 0.0 && U.sliding_regularisation > 0.0))
        throw std::invalid_argument("couette-unsteady: need mu > 0, mu_b >= 0, beta >= 0, eps > 0");
    if (!(U.time_step > 0.0 && U.end_time >= 0.0))
        throw std::invalid_argument("couette-unsteady: need time_step > 0 and end_time >= 0");
    if (!U.phi_initial.empty() && static_cast<int>(U.phi_initial.size()) != P.intervals + 1)
        throw std::invalid_argument("couette-unsteady: phi_initial needs N+1 = " +
                                    std::to_string(P.intervals + 1) + " values");
    const auto& law = P.law;
    for (double f : initial_profile(U))
        if (!(f > law.phi_min && f < law.phi_max))
            throw std::invalid_argument("couette-unsteady: phi_0 must lie in (phi_min, phi_max)");
    if (!(P.phi_inner > law.phi_min && P.phi_inner < law.phi_max))
        throw std::invalid_argument("couette-unsteady: phi_inner must lie in (phi_min, phi_max)");
}

double trapezoid_mass(const Grid& g, const Eigen::VectorXd& X, double L) {
    double m = 0.0;
    for (int j = 0; j <= g.N; ++j) m += g.wq[j] * X[Problem::ix(j, PHI)];
    return m * L * L;
}

// Problem set up from the parameters (shared by the solver and the Jacobian check).
Problem make_problem(const UnsteadyCouetteParams& U, const std::vector<double>& phi0, std::vector<double>& r) {
    const auto& P = U.steady;
    const double L = P.r_o - P.r_i;
    Problem pb;
    pb.g = make_grid(P);
    const int N = pb.g.N;
    pb.law = P.law;
    r.resize(N + 1);
    for (int j = 0; j <= N; ++j) r[j] = pb.g.rho[j] * L;
    pb.p_ref = critical_pressure(P.law, weighted_mean(r, phi0, Geometry::cylindrical));
    if (!(pb.p_ref > 0.0)) throw std::invalid_argument("couette-unsteady: Pi(mean phi_0) must be positive");
    const double ell = P.ell_over_dp * P.d_p;
    pb.l2 = ell * ell / (L * L);
    pb.mu = U.mu;
    pb.mu_b = U.mu_b;
    pb.beta = U.beta;
    pb.eps = U.sliding_regularisation;
    pb.mu_w_over_mu = P.mu_w_over_mu;
    pb.kslip = P.slip_coefficient * P.d_p / L;
    pb.phi_i = P.phi_inner;
    // Base friction mu_base phi rho_p g: divided by mu in the theta balance (only mu_base/mu enters,
    // as in the steady solver), absolute in the r balance, where -dp/dr is not divided by mu.
    pb.base_t = P.mu_base_over_mu * P.rho_p * P.g * L / pb.p_ref;
    pb.base_r = pb.base_t * U.mu;
    return pb;
}

}  // namespace

namespace detail {

double couette_unsteady_jacobian_error(const UnsteadyCouetteParams& U) {
    validate(U);
    std::vector<double> r;
    const auto phi0 = initial_profile(U);
    Problem pb = make_problem(U, phi0, r);
    const int N = pb.g.N;
    pb.dt = U.time_step;
    pb.a = 1.5;
    pb.rhs = phi0;
    // A smooth state with every field non-zero (u_theta > 0, w_theta < 0 as in the flow).
    Eigen::VectorXd X(NVAR * (N + 1));
    for (int j = 0; j <= N; ++j) {
        const double y = static_cast<double>(j) / N;
        X[Problem::ix(j, PHI)] = phi0[j] + 0.01 * std::sin(3.0 * y);
        X[Problem::ix(j, UR)] = 0.02 * y * (1.0 - y) + 0.003;
        X[Problem::ix(j, WR)] = 0.05 * std::cos(2.0 * y);
        X[Problem::ix(j, TRR)] = 0.3 + 0.1 * y;
        X[Problem::ix(j, PRS)] = 1.0 + 0.2 * y * y;
        X[Problem::ix(j, UT)] = std::exp(-3.0 * y);
        X[Problem::ix(j, WT)] = -2.0 - y;
        X[Problem::ix(j, SRT)] = -1.0 + 5.0 * y;
    }
    Eigen::VectorXd F, Fp, Fm;
    Eigen::SparseMatrix<double> J, Jd;
    pb.assemble(X, F, J);
    const Eigen::MatrixXd Ja = Eigen::MatrixXd(J);
    double err = 0.0;
    for (int c = 0; c < X.size(); ++c) {
        const double h = 1e-6 * std::max(1.0, std::abs(X[c]));
        Eigen::VectorXd Y = X;
        Y[c] += h;
        pb.assemble(Y, Fp, Jd);
        Y[c] -= 2.0 * h;
        pb.assemble(Y, Fm, Jd);
        const Eigen::VectorXd col = (Fp - Fm) / (2.0 * h);
        err = std::max(err, (col - Ja.col(c)).lpNorm<Eigen::Infinity>() / (1.0 + Ja.col(c).lpNorm<Eigen::Infinity>()));
    }
    return err;
}

}  // namespace detail

std::vector<double> initial_profile(const UnsteadyCouetteParams& U) {
    if (!U.phi_initial.empty()) return U.phi_initial;
    return std::vector<double>(U.steady.intervals + 1, U.steady.phi_mean);
}

std::vector<double> perturbed_profile(const CouetteParams& P, double amplitude, int modes) {
    const int N = P.intervals;
    std::vector<double> r(N + 1), phi(N + 1);
    for (int j = 0; j <= N; ++j) {
        r[j] = P.r_i + (P.r_o - P.r_i) * j / N;
        phi[j] = P.phi_mean + amplitude * std::sin(modes * 3.14159265358979323846 * j / N);
    }
    const double shift = P.phi_mean - weighted_mean(r, phi, Geometry::cylindrical);
    for (auto& f : phi) f += shift;
    return phi;
}

CouetteParams steady_limit_params(const UnsteadyCouetteParams& U) {
    CouetteParams s = U.steady;
    const auto phi0 = initial_profile(U);
    std::vector<double> r(phi0.size());
    for (std::size_t j = 0; j < r.size(); ++j) r[j] = s.r_i + (s.r_o - s.r_i) * j / (r.size() - 1.0);
    s.phi_model = PhiProfileModel::nonlocal;
    s.phi_outer = phi0.back();
    s.phi_mean = weighted_mean(r, phi0, Geometry::cylindrical);
    return s;
}

UnsteadyCouetteSolution solve_couette_unsteady(const UnsteadyCouetteParams& U, const NewtonOptions& options) {
    validate(U);
    const auto& P = U.steady;
    const double L = P.r_o - P.r_i;
    const double uw = std::abs(P.u_w);
    const double sgn_w = P.u_w > 0.0 ? 1.0 : -1.0;  // u_w < 0 mirrors u_theta and sigma_rtheta
    const std::vector<double> phi0 = initial_profile(U);

    std::vector<double> r;
    Problem pb = make_problem(U, phi0, r);
    const int N = pb.g.N;

    // Guess for the consistent initial state: the steady u_theta for uniform phi = mean phi_0.
    CouetteParams guess = P;
    guess.u_w = uw;
    guess.phi_model = PhiProfileModel::uniform;
    guess.phi_mean = weighted_mean(r, phi0, Geometry::cylindrical);
    const auto gs = solve_couette(guess, options);
    const int n = NVAR * (N + 1);
    Eigen::VectorXd X = Eigen::VectorXd::Zero(n);
    for (int j = 0; j <= N; ++j) {
        X[Problem::ix(j, PHI)] = phi0[j];
        X[Problem::ix(j, UT)] = gs.u[j] / uw;
        X[Problem::ix(j, WT)] = -gs.shear_rate[j] * L / uw;  // w = u' - u/r < 0 for a driving wall
        X[Problem::ix(j, SRT)] = gs.sigma_rtheta_over_mu[j] / pb.p_ref;
        X[Problem::ix(j, PRS)] = gs.p_c / pb.p_ref;
    }
    auto admissible = [&](const Eigen::VectorXd& Y) {
        for (int j = 0; j <= N; ++j) {
            const double f = Y[Problem::ix(j, PHI)];
            if (!(f > P.law.phi_min && f < P.law.phi_max)) return false;
        }
        return true;
    };
    auto assemble = [&](const Eigen::VectorXd& Y, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) {
        pb.assemble(Y, F, J);
    };

    UnsteadyCouetteSolution S;
    S.r = r;
    auto record_step = [&](double th, const NewtonReport& rep) {
        S.t_hat.push_back(th);
        S.mass.push_back(trapezoid_mass(pb.g, X, L));
        S.phi_inner.push_back(X[Problem::ix(0, PHI)]);
        double m = 0.0;
        for (int j = 0; j <= N; ++j) m = std::max(m, std::abs(X[Problem::ix(j, UR)]) * uw);
        S.max_abs_u_r.push_back(m);
        S.max_relative_mass_drift = std::max(S.max_relative_mass_drift, std::abs(S.mass.back() / S.mass.front() - 1.0));
        S.max_newton_residual = std::max(S.max_newton_residual, rep.residual_norm);
        S.max_newton_iterations = std::max(S.max_newton_iterations, rep.iterations);
    };
    auto snapshot = [&](double th) {
        UnsteadyCouetteSnapshot s;
        s.t_hat = th;
        s.t = th * L / uw;
        s.mass = trapezoid_mass(pb.g, X, L);
        for (int j = 0; j <= N; ++j) {
            auto x = [&](int k) { return X[Problem::ix(j, k)]; };
            s.phi.push_back(x(PHI));
            s.u_theta.push_back(sgn_w * x(UT) * uw);
            s.u_r.push_back(x(UR) * uw);
            s.shear_rate.push_back(std::sqrt(x(WR) * x(WR) + x(WT) * x(WT)) * uw / L);
            s.normal_stress.push_back((x(PRS) - U.mu * x(TRR)) * pb.p_ref);
            s.sigma_rtheta_over_mu.push_back(sgn_w * x(SRT) * pb.p_ref);
        }
        // p_c from (3.1c) at interior nodes; no equation involves it at the walls (NaN there).
        s.p_c.assign(N + 1, std::numeric_limits<double>::quiet_NaN());
        for (int j = 1; j < N; ++j) {
            const double f = s.phi[j];
            const double lap = (pb.g.dm[j] * s.phi[j - 1] - 2.0 * f + pb.g.dp[j] * s.phi[j + 1]) / (pb.g.hh * pb.g.hh);
            s.p_c[j] = critical_pressure(P.law, f) - pb.l2 * critical_pressure_d1(P.law, f) * lap;
        }
        S.snapshots.push_back(std::move(s));
    };

    // t = 0: the quasi-static velocity field consistent with phi_0 (4.3). Strong base friction
    // defeats Newton from the steady guess, so the base friction is switched on by continuation
    // (the fraction s grows by up to 2x per solve and is halved back after a failure).
    pb.frozen = true;
    pb.rhs = phi0;
    {
        const double bt = pb.base_t, br = pb.base_r;
        double s_ok = 0.0, ds = 1.0, s = 1.0;
        NewtonReport rep;
        Eigen::VectorXd X_ok = X;
        for (int tries = 0; tries < 60; ++tries) {
            pb.base_t = s * bt;
            pb.base_r = s * br;
            rep = solve_newton(assemble, X, options, admissible);
            if (rep.converged) {
                X_ok = X;
                s_ok = s;
                if (s_ok == 1.0) break;
                ds *= 2.0;
            } else {
                X = X_ok;
                ds *= 0.5;
            }
            s = std::min(1.0, s_ok + ds);
        }
        pb.base_t = bt;
        pb.base_r = br;
        if (s_ok != 1.0)
            throw std::runtime_error("couette-unsteady: no consistent initial state (base friction continuation "
                                     "stopped at " + std::to_string(s_ok) + " of the full value)");
        record_step(0.0, rep);
    }

    std::vector<double> outs = U.output_times;
    std::sort(outs.begin(), outs.end());
    std::size_t next_out = 0;
    const double dt = U.time_step;
    auto emit_outputs = [&](double th) {
        while (next_out < outs.size() && outs[next_out] <= th + 0.5 * dt) {
            snapshot(th);
            ++next_out;
        }
    };
    emit_outputs(0.0);

    // Steps of the nominal size; a step whose Newton fails is split in two (recursively, up to
    // 2^-12 of dt). Variable-step BDF2 with w = k_n / k_{n-1}:
    //   (1 + 2w)/(1 + w) phi^{n+1} - (1 + w) phi^n + w^2/(1 + w) phi^{n-1} = k_n d phi/dt |^{n+1},
    // which is the usual (3, -4, 1)/2 for w = 1; backward Euler for the first step.
    const int steps = static_cast<int>(std::ceil(U.end_time / dt - 1e-9));
    std::vector<double> phi_n(phi0), phi_nm1;
    double k_prev = 0.0;  // 0: no history yet
    // One implicit solve of a phi_{n+1} - rhs = -k (flux)/wq from the current X.
    auto implicit_solve = [&](const std::vector<double>& rhs, double a, double k) {
        pb.frozen = false;
        pb.rhs = rhs;
        pb.a = a;
        pb.dt = k;
        return solve_newton(assemble, X, options, admissible);
    };
    auto phi_of_X = [&]() {
        std::vector<double> f(N + 1);
        for (int j = 0; j <= N; ++j) f[j] = X[Problem::ix(j, PHI)];
        return f;
    };
    std::function<void(double, double, int)> advance = [&](double t0, double t1, int depth) {
        const double k = t1 - t0;
        const Eigen::VectorXd X_start = X;
        const bool bdf2 = U.scheme == TimeScheme::bdf2 && k_prev > 0.0;  // Euler first step
        const double w = bdf2 ? k / k_prev : 0.0;
        std::vector<double> rhs(N + 1);
        for (int j = 0; j <= N; ++j)
            rhs[j] = bdf2 ? (1.0 + w) * phi_n[j] - w * w / (1.0 + w) * phi_nm1[j] : phi_n[j];
        const NewtonReport rep = implicit_solve(rhs, bdf2 ? (1.0 + 2.0 * w) / (1.0 + w) : 1.0, k);
        if (!rep.converged) {
            X = X_start;
            if (depth >= 12)
                throw std::runtime_error("couette-unsteady: Newton did not converge at t_hat = " + std::to_string(t1) +
                                         " even with time step " + std::to_string(k) + " (residual " +
                                         std::to_string(rep.residual_norm) + ")");
            ++S.step_halvings;
            const double tm = 0.5 * (t0 + t1);
            advance(t0, tm, depth + 1);
            advance(tm, t1, depth + 1);
            return;
        }
        record_step(t1, rep);
        ++S.steps;
        phi_nm1 = phi_n;
        phi_n = phi_of_X();
        k_prev = k;
    };
    for (int s = 1; s <= steps; ++s) {
        advance((s - 1) * dt, s * dt, 0);
        emit_outputs(s * dt);
    }
    return S;
}

}  // namespace screwdem::theory
