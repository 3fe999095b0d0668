// The discrete unsteady Couette problem (seed eqs. 4.2-4.5); see couette_unsteady_problem.hpp.
#include "couette_unsteady_problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace screwdem::theory::unsteady {

CriticalPressureRows Problem::critical_pressure_rows(const Eigen::VectorXd& X) const {
    const int N = g.N;
    const double h2 = g.hh * g.hh;
    auto x = [&](int j, int k) { return X[ix(j, k)]; };
    // p_c = Pi - l^2 Pi' lap phi (3.1c) at interior nodes, and its phi derivatives.
    CriticalPressureRows c;
    for (auto* v : {&c.pc, &c.dpc_m, &c.dpc_0, &c.dpc_p, &c.lam, &c.dlam}) v->assign(N + 1, 0.0);
    for (int j = 1; j < N; ++j) {
        const double f = x(j, PHI);
        const double P0 = critical_pressure(law, f) / p_ref;
        const double P1 = critical_pressure_d1(law, f) / p_ref;
        const double P2 = critical_pressure_d2(law, f) / p_ref;
        const double lap = (g.dm[j] * x(j - 1, PHI) - 2.0 * f + g.dp[j] * x(j + 1, PHI)) / h2;
        c.pc[j] = P0 - l2 * P1 * lap;
        c.dpc_0[j] = P1 - l2 * P2 * lap + 2.0 * l2 * P1 / h2;
        c.dpc_m[j] = -l2 * P1 * g.dm[j] / h2;
        c.dpc_p[j] = -l2 * P1 * g.dp[j] / h2;
        c.lam[j] = l2 * P0;
        c.dlam[j] = l2 * P1;
    }
    return c;
}

void Problem::mass_row(RowWriter& w, int j) const {
    const int N = g.N;
    // (4.2a) in conservative form on the trapezoidal cells: wq_j d phi_j/dt = -(F_{j+1/2} -
    // F_{j-1/2}), F = rho phi u_r, so sum_j wq_j phi_j is conserved exactly. Interior faces
    // average the two nodes; the faces next to the walls are closed with the wall values,
    // F_{1/2} = wq_0 phi_0 u_r'(r_i) and F_{N-1/2} = wq_N phi_N u_r'(r_o) = 0, so the wall
    // nodes obey (4.2a) at the wall, d phi/dt = -phi u_r' (u_r = 0 there): phi(r_i)
    // relaxes by (4.5b) and phi(r_o) stays at phi_0(r_o) by (4.5d).
    if (frozen) {
        w.F[w.row] = w.x(j, PHI) - rhs[j];
        w.add(ix(j, PHI), 1.0);
    } else {
        const double c = dt / g.wq[j];
        double flux = 0.0;
        auto face = [&](int jf, double sign) {  // sign * c * F_{jf+1/2}
            if (jf == N - 1) return;            // F_{N-1/2} = wq_N phi_N w_r,N = 0
            if (jf == 0) {
                const double s = sign * c * g.wq[0];
                flux += s * w.x(0, PHI) * w.x(0, WR);
                w.add(ix(0, PHI), s * w.x(0, WR));
                w.add(ix(0, WR), s * w.x(0, PHI));
                return;
            }
            for (int m : {jf, jf + 1}) {
                const double s = sign * 0.5 * c * g.rho[m];
                flux += s * w.x(m, PHI) * w.x(m, UR);
                w.add(ix(m, PHI), s * w.x(m, UR));
                w.add(ix(m, UR), s * w.x(m, PHI));
            }
        };
        if (j < N) face(j, 1.0);
        if (j > 0) face(j - 1, -1.0);
        w.F[w.row] = a * w.x(j, PHI) - rhs[j] + flux;
        w.add(ix(j, PHI), a);
    }
    ++w.row;
}

void Problem::interval_rows(RowWriter& w, int j) const {
    const double hh = g.hh;
    // u' = w + u/r by the trapezoidal rule, for u_r and u_theta (as the steady solver).
    for (auto [u, wv] : {std::pair{UR, WR}, std::pair{UT, WT}}) {
        w.F[w.row] = (w.x(j + 1, u) - w.x(j, u)) / hh - 0.5 * (w.x(j, wv) + w.x(j + 1, wv)) -
                     0.5 * (w.x(j, u) / g.rho[j] + w.x(j + 1, u) / g.rho[j + 1]);
        w.add(ix(j + 1, u), 1.0 / hh - 0.5 / g.rho[j + 1]);
        w.add(ix(j, u), -1.0 / hh - 0.5 / g.rho[j]);
        w.add(ix(j, wv), -0.5);
        w.add(ix(j + 1, wv), -0.5);
        ++w.row;
    }
    // (4.2c) integrated over [r_j, r_{j+1}] (trapezoid): (rho^2 S)' = base_t phi rho^2 e,
    // e = u_theta/|u| with the regularised sliding direction (u_r, u_theta + eps).
    double b = 0.0;
    for (int m : {j, j + 1}) {
        const double U = w.x(m, UR), V = w.x(m, UT) + eps;
        const double s = std::sqrt(U * U + V * V);
        const double e = V / s;
        const double k = 0.5 * hh * base_t * g.rho[m] * g.rho[m];
        b += k * w.x(m, PHI) * e;
        w.add(ix(m, PHI), -k * e);
        w.add(ix(m, UR), -k * w.x(m, PHI) * (-V * U / (s * s * s)));
        w.add(ix(m, UT), -k * w.x(m, PHI) * (U * U / (s * s * s)));
    }
    w.F[w.row] = g.rho[j + 1] * g.rho[j + 1] * w.x(j + 1, SRT) - g.rho[j] * g.rho[j] * w.x(j, SRT) - b;
    w.add(ix(j + 1, SRT), g.rho[j + 1] * g.rho[j + 1]);
    w.add(ix(j, SRT), -g.rho[j] * g.rho[j]);
    ++w.row;
}

void Problem::constitutive_rows(RowWriter& w, int j, const CriticalPressureRows& c) const {
    const double h2 = g.hh * g.hh;
    const double wr = w.x(j, WR), wt = w.x(j, WT);
    const double gam = std::sqrt(wr * wr + wt * wt + 1e-300);
    const double gr = wr / gam, gt = wt / gam;  // d gamma / d w_r, d w_theta
    // Constitutive rows multiplied by gamma_dot and h^2 (as the steady solver):
    //   h^2 (gamma T - p_c w) + l^2 Pi h^2 L[w] = 0, for T = tau_rr/mu (w = w_r) and
    //   S = sigma_rtheta/mu (w = w_theta), from (3.1a).
    for (auto [v, wv] : {std::pair{TRR, WR}, std::pair{SRT, WT}}) {
        const double lw = g.cm[j] * w.x(j - 1, wv) + g.c0[j] * w.x(j, wv) + g.cp[j] * w.x(j + 1, wv);
        w.F[w.row] = h2 * (gam * w.x(j, v) - c.pc[j] * w.x(j, wv)) + c.lam[j] * lw;
        w.add(ix(j, v), h2 * gam);
        w.add(ix(j, WR), h2 * gr * w.x(j, v));
        w.add(ix(j, WT), h2 * gt * w.x(j, v));
        w.add(ix(j, wv), -h2 * c.pc[j] + c.lam[j] * g.c0[j]);
        w.add(ix(j - 1, wv), c.lam[j] * g.cm[j]);
        w.add(ix(j + 1, wv), c.lam[j] * g.cp[j]);
        w.add(ix(j, PHI), -h2 * c.dpc_0[j] * w.x(j, wv) + c.dlam[j] * lw);
        w.add(ix(j - 1, PHI), -h2 * c.dpc_m[j] * w.x(j, wv));
        w.add(ix(j + 1, PHI), -h2 * c.dpc_p[j] * w.x(j, wv));
        ++w.row;
    }
    // (3.1b) times gamma_dot: h^2 [gamma (p - p_c) + mu_b p_c d] - mu_b l^2 Pi h^2 lap d = 0,
    // d = div u = w_r + 2 u_r/r (the seed's + sign of the l^2 term, see docs/theory.md).
    auto dvar = [&](int m) { return w.x(m, WR) + 2.0 * w.x(m, UR) / g.rho[m]; };
    const double d = dvar(j);
    const double ld = g.dm[j] * dvar(j - 1) - 2.0 * d + g.dp[j] * dvar(j + 1);
    const double P = w.x(j, PRS);
    w.F[w.row] = h2 * (gam * (P - c.pc[j]) + mu_b * c.pc[j] * d) - mu_b * c.lam[j] * ld;
    w.add(ix(j, PRS), h2 * gam);
    w.add(ix(j, WR), h2 * gr * (P - c.pc[j]));
    w.add(ix(j, WT), h2 * gt * (P - c.pc[j]));
    const double dF_dpc = h2 * (-gam + mu_b * d);
    w.add(ix(j, PHI), dF_dpc * c.dpc_0[j] - mu_b * c.dlam[j] * ld);
    w.add(ix(j - 1, PHI), dF_dpc * c.dpc_m[j]);
    w.add(ix(j + 1, PHI), dF_dpc * c.dpc_p[j]);
    auto add_d = [&](int m, double coef) {  // coef * d_m
        w.add(ix(m, WR), coef);
        w.add(ix(m, UR), coef * 2.0 / g.rho[m]);
    };
    add_d(j, h2 * mu_b * c.pc[j] + 2.0 * mu_b * c.lam[j]);
    add_d(j - 1, -mu_b * c.lam[j] * g.dm[j]);
    add_d(j + 1, -mu_b * c.lam[j] * g.dp[j]);
    ++w.row;
}

void Problem::radial_row(RowWriter& w, int j) const {
    const double hh = g.hh;
    // (4.2b) at r_{j+1/2}, times h: -(p_{j+1} - p_j) + mu [(T_{j+1} - T_j) + h (T_j +
    // T_{j+1})/r_{j+1/2}] - h base_r phi u_r/|u| = 0 (averages of the two nodes).
    const double rm = 0.5 * (g.rho[j] + g.rho[j + 1]);
    const double fm = 0.5 * (w.x(j, PHI) + w.x(j + 1, PHI));
    const double U = 0.5 * (w.x(j, UR) + w.x(j + 1, UR));
    const double V = 0.5 * (w.x(j, UT) + w.x(j + 1, UT)) + eps;
    const double s = std::sqrt(U * U + V * V);
    const double f = U / s;
    const double dfdU = V * V / (s * s * s), dfdV = -U * V / (s * s * s);
    w.F[w.row] = -(w.x(j + 1, PRS) - w.x(j, PRS)) +
                 mu * (w.x(j + 1, TRR) - w.x(j, TRR) + hh * (w.x(j, TRR) + w.x(j + 1, TRR)) / rm) - hh * base_r * fm * f;
    w.add(ix(j + 1, PRS), -1.0);
    w.add(ix(j, PRS), 1.0);
    w.add(ix(j + 1, TRR), mu * (1.0 + hh / rm));
    w.add(ix(j, TRR), mu * (-1.0 + hh / rm));
    for (int m : {j, j + 1}) {
        w.add(ix(m, PHI), -0.5 * hh * base_r * f);
        w.add(ix(m, UR), -0.5 * hh * base_r * fm * dfdU);
        w.add(ix(m, UT), -0.5 * hh * base_r * fm * dfdV);
    }
    ++w.row;
}

// Wall values of T and p (needed by (3.4b)) by quadratic extrapolation, third order.
void Problem::extrapolate(RowWriter& w, int v, int j0, int dir) const {
    w.F[w.row] = w.x(j0, v) - 3.0 * w.x(j0 + dir, v) + 3.0 * w.x(j0 + 2 * dir, v) - w.x(j0 + 3 * dir, v);
    w.add(ix(j0, v), 1.0);
    w.add(ix(j0 + dir, v), -3.0);
    w.add(ix(j0 + 2 * dir, v), 3.0);
    w.add(ix(j0 + 3 * dir, v), -1.0);
    ++w.row;
}

void Problem::inner_wall_rows(RowWriter& w) const {
    w.F[w.row] = w.x(0, UR);  // (4.5a)
    w.add(ix(0, UR), 1.0);
    ++w.row;
    // (4.5b): 2 u_r'/|w_theta| = beta (phi - phi_i); u_r' = w_r + u_r/r = w_r at r_i.
    const double wt = w.x(0, WT);
    const double sg = wt > 0.0 ? 1.0 : (wt < 0.0 ? -1.0 : 0.0);
    w.F[w.row] = 2.0 * w.x(0, WR) - beta * (w.x(0, PHI) - phi_i) * std::abs(wt);
    w.add(ix(0, WR), 2.0);
    w.add(ix(0, PHI), -beta * std::abs(wt));
    w.add(ix(0, WT), -beta * (w.x(0, PHI) - phi_i) * sg);
    ++w.row;
    // Slip (3.4a): u - u_w = K d_p (w + 2u/r).
    w.F[w.row] = w.x(0, UT) - 1.0 - kslip * (w.x(0, WT) + 2.0 * w.x(0, UT) / g.rho[0]);
    w.add(ix(0, UT), 1.0 - 2.0 * kslip / g.rho[0]);
    w.add(ix(0, WT), -kslip);
    ++w.row;
    // (3.4b), the wall driving the material: sigma_rtheta = -mu_w (-sigma_rr),
    // -sigma_rr = p - tau_rr, so S = -(mu_w/mu) (p - mu T).
    w.F[w.row] = w.x(0, SRT) + mu_w_over_mu * (w.x(0, PRS) - mu * w.x(0, TRR));
    w.add(ix(0, SRT), 1.0);
    w.add(ix(0, PRS), mu_w_over_mu);
    w.add(ix(0, TRR), -mu_w_over_mu * mu);
    ++w.row;
    extrapolate(w, TRR, 0, 1);
    extrapolate(w, PRS, 0, 1);
}

void Problem::outer_wall_rows(RowWriter& w) const {
    const int N = g.N;
    // (4.5c) u_r = 0, (4.5d) u_r' = w_r + u_r/r = w_r = 0, (3.5a) u_theta = 0, (3.5b) u' = w = 0 at r_o.
    for (int v : {UR, WR, UT, WT}) {
        w.F[w.row] = w.x(N, v);
        w.add(ix(N, v), 1.0);
        ++w.row;
    }
    extrapolate(w, TRR, N, -1);
    extrapolate(w, PRS, N, -1);
}

void Problem::assemble(const Eigen::VectorXd& X, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) const {
    const int N = g.N;
    const int n = NVAR * (N + 1);
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(40 * n);
    F.setZero(n);
    const CriticalPressureRows c = critical_pressure_rows(X);
    RowWriter w{X, F, t};
    for (int j = 0; j <= N; ++j) {
        mass_row(w, j);
        if (j < N) interval_rows(w, j);
        if (j >= 1 && j <= N - 1) constitutive_rows(w, j, c);
        if (j >= 1 && j <= N - 2) radial_row(w, j);
        if (j == 0) inner_wall_rows(w);
        if (j == N) outer_wall_rows(w);
    }
    J.resize(n, n);
    J.setFromTriplets(t.begin(), t.end());
}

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
    if (!(P.d_p > 0.0 && P.ell_over_dp >= 0.0)) throw std::invalid_argument("couette-unsteady: need d_p > 0, l >= 0");
    if (!(P.u_w != 0.0)) throw std::invalid_argument("couette-unsteady: u_w must be non-zero");
    if (P.intervals < 8) throw std::invalid_argument("couette-unsteady: need at least 8 grid intervals");
    if (!(U.mu > 0.0 && U.mu_b >= 0.0 && U.beta >= 0.0 && U.sliding_regularisation > 0.0))
        throw std::invalid_argument("couette-unsteady: need mu > 0, mu_b >= 0, beta >= 0, eps > 0");
    if (!(U.time_step > 0.0 && U.end_time >= 0.0))
        throw std::invalid_argument("couette-unsteady: need time_step > 0 and end_time >= 0");
    if (!U.phi_initial.empty() && static_cast<int>(U.phi_initial.size()) != P.intervals + 1)
        throw std::invalid_argument("couette-unsteady: phi_initial needs N+1 = " + std::to_string(P.intervals + 1) +
                                    " values");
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

}  // namespace screwdem::theory::unsteady

namespace screwdem::theory::detail {

double couette_unsteady_jacobian_error(const UnsteadyCouetteParams& U) {
    using namespace unsteady;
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

}  // namespace screwdem::theory::detail
