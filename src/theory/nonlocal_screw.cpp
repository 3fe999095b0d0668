// Fully developed non-local flow in a screw-feeder channel; see nonlocal_screw.hpp and
// docs/theory.md section 5.
#include "screwdem/theory/nonlocal_screw.hpp"

#include "screwdem/core/constants.hpp"
#include "screwdem/theory/janssen_fit.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace screwdem::theory {
namespace {

enum Var { vU = 0, vWr = 1, vWe = 2, vTr = 3, vTe = 4 };
constexpr int n_vars = 5;

/// Grid, geometry and the unknown layout of the velocity problem.
struct Layout {
    int Nr = 0, Nz = 0;
    double Rs = 0, Rb = 0, c = 0, W = 0, hr = 0, hz = 0;
    std::vector<int> col;  // node * n_vars + var -> unknown index, -1 if absent
    int n = 0;
    int node(int i, int j) const { return i * (Nz + 1) + j; }
    double r(int i) const { return Rs + hr * i; }
    double zeta(int j) const { return hz * j; }
    double s(int i) const { return std::sqrt(r(i) * r(i) + c * c); }
    bool corner(int i, int j) const { return (i == 0 || i == Nr) && (j == 0 || j == Nz); }
    int at(int i, int j, int v) const { return col[node(i, j) * n_vars + v]; }
};

void check_geometry(const ScrewChannelParams& P) {
    if (!(P.shaft_radius > 0.0 && P.barrel_radius > P.shaft_radius))
        throw std::invalid_argument("screw: need 0 < shaft_radius < barrel_radius");
    if (!(P.pitch > 0.0 && P.starts >= 1 && P.flight_thickness >= 0.0))
        throw std::invalid_argument("screw: need pitch > 0, starts >= 1, flight_thickness >= 0");
    if (!(P.pitch / P.starts - P.flight_thickness > 0.0))
        throw std::invalid_argument("screw: the flights fill the channel (pitch / starts <= flight_thickness)");
    if (!(P.omega > 0.0)) throw std::invalid_argument("screw: omega must be positive");
    if (!(P.d_p > 0.0 && P.ell_over_dp >= 0.0 && P.mu > 0.0))
        throw std::invalid_argument("screw: need d_p > 0, ell_over_dp >= 0, mu > 0");
    if (P.intervals_r < 4 || P.intervals_zeta < 4) throw std::invalid_argument("screw: need at least 4 intervals each way");
    if (!(P.regularisation > 0.0)) throw std::invalid_argument("screw: regularisation must be positive");
    for (const ScrewWall* w : {&P.flight, &P.shaft, &P.barrel})
        if (!(w->mu_w >= 0.0 && w->slip_coefficient >= 0.0))
            throw std::invalid_argument("screw: wall friction and slip coefficients must be >= 0");
}

Layout make_layout(const ScrewChannelParams& P) {
    check_geometry(P);
    Layout L;
    L.Nr = P.intervals_r;
    L.Nz = P.intervals_zeta;
    L.Rs = P.shaft_radius;
    L.Rb = P.barrel_radius;
    L.c = P.pitch / (2.0 * pi);
    L.W = P.pitch / P.starts - P.flight_thickness;
    L.hr = (L.Rb - L.Rs) / L.Nr;
    L.hz = L.W / L.Nz;
    L.col.assign((L.Nr + 1) * (L.Nz + 1) * n_vars, -1);
    for (int i = 0; i <= L.Nr; ++i)
        for (int j = 0; j <= L.Nz; ++j) {
            if (L.corner(i, j)) continue;  // no equation needs a corner value
            const bool rwall = i == 0 || i == L.Nr;
            const bool zwall = j == 0 || j == L.Nz;
            for (int v = 0; v < n_vars; ++v) {
                // On a wall only the wall-normal helical stress is an unknown (set by friction);
                // the tangential one enters no equation there.
                if ((v == vTe && rwall) || (v == vTr && zwall)) continue;
                L.col[L.node(i, j) * n_vars + v] = L.n++;
            }
        }
    return L;
}

/// Calls add(i, j, weight) for a second-order first derivative along r (axis 0) or zeta (axis 1)
/// at (i, j): central where both neighbours exist (not corners), one-sided three-point otherwise.
template <class Add>
void first_derivative(const Layout& L, int i, int j, int axis, Add&& add) {
    const int N = axis == 0 ? L.Nr : L.Nz;
    const int k = axis == 0 ? i : j;
    const double h = axis == 0 ? L.hr : L.hz;
    auto at = [&](int o, double w) { axis == 0 ? add(i + o, j, w / h) : add(i, j + o, w / h); };
    auto corner = [&](int o) { return axis == 0 ? L.corner(i + o, j) : L.corner(i, j + o); };
    if (k == 0 || (k < N && corner(-1))) {
        at(0, -1.5); at(1, 2.0); at(2, -0.5);
    } else if (k == N || corner(1)) {
        at(0, 1.5); at(-1, -2.0); at(-2, 0.5);
    } else {
        at(1, 0.5); at(-1, -0.5);
    }
}

/// Residual and exact Jacobian of the scaled velocity equations. Unknowns: U/omega, w/omega,
/// (tau/mu)/p_ref. Every term is linear in the unknowns except gamma_dot tau and the friction
/// laws, whose derivatives are written out.
struct VelocityAssembler {
    const Layout& L;
    const ScrewVelocityProblem& pb;
    double pref, eps, ell2, omega;

    double sgn(double x) const { return x / std::sqrt(x * x + eps * eps); }
    double dsgn(double x) const { return eps * eps / std::pow(x * x + eps * eps, 1.5); }

    void operator()(const Eigen::VectorXd& X, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) const {
        const auto& P = pb.params;
        F.setZero(L.n);
        std::vector<Eigen::Triplet<double>> t;
        t.reserve(static_cast<std::size_t>(L.n) * 12);
        std::vector<double> scale(L.n, 1.0);
        int row = 0;
        auto lin = [&](int rw, int c, double a) {
            F[rw] += a * X[c];
            t.emplace_back(rw, c, a);
        };
        auto src = [&](ScrewEquation e, int i, int j) { return pb.source ? pb.source(e, L.r(i), L.zeta(j)) : 0.0; };
        auto xv = [&](int i, int j, int v) { return X[L.at(i, j, v)]; };
        for (int i = 0; i <= L.Nr; ++i)
            for (int j = 0; j <= L.Nz; ++j) {
                if (L.corner(i, j)) continue;
                const int nd = L.node(i, j);
                const double r = L.r(i), s = L.s(i);
                const double ph = pb.pressure[nd] / pref, pih = pb.pi[nd] / pref;
                // Definitions of the shear rates (both exist at every non-corner node).
                {
                    const int rw = row++;
                    lin(rw, L.at(i, j, vWr), 1.0);
                    first_derivative(L, i, j, 0, [&](int a, int b, double w) { lin(rw, L.at(a, b, vU), -s * w); });
                    F[rw] -= src(ScrewEquation::definition_r, i, j) / omega;
                    scale[rw] = 1.0 / (1.0 + s / L.hr);
                }
                {
                    const int rw = row++;
                    const double m = s * s / r;
                    lin(rw, L.at(i, j, vWe), 1.0);
                    first_derivative(L, i, j, 1, [&](int a, int b, double w) { lin(rw, L.at(a, b, vU), -m * w); });
                    F[rw] -= src(ScrewEquation::definition_eta, i, j) / omega;
                    scale[rw] = 1.0 / (1.0 + m / L.hz);
                }
                const bool shaft = i == 0, barrel = i == L.Nr, f0 = j == 0, fW = j == L.Nz;
                if (!(shaft || barrel || f0 || fW)) {
                    // Constitutive law (3.1a) times gamma_dot, one row per helical stress component:
                    // gamma_dot tau_k / mu - p w_k + l^2 Pi lap(w_k) = 0, lap = d_rr + d_r/r + (s/r)^2 d_zz.
                    const double wr = xv(i, j, vWr), we = xv(i, j, vWe);
                    const double g = std::sqrt(wr * wr + we * we + eps * eps);
                    const double ar = 1.0 / (L.hr * L.hr), br = 1.0 / (2.0 * L.hr * r);
                    const double az = s * s / (r * r * L.hz * L.hz);
                    for (int k = 0; k < 2; ++k) {
                        const int vw = k == 0 ? vWr : vWe, vt = k == 0 ? vTr : vTe;
                        const int rw = row++;
                        const double tau = xv(i, j, vt);
                        F[rw] += g * tau;
                        t.emplace_back(rw, L.at(i, j, vt), g);
                        t.emplace_back(rw, L.at(i, j, vWr), tau * wr / g);
                        t.emplace_back(rw, L.at(i, j, vWe), tau * we / g);
                        const double a = ell2 * pih;
                        lin(rw, L.at(i, j, vw), -ph - a * 2.0 * (ar + az));
                        lin(rw, L.at(i + 1, j, vw), a * (ar + br));
                        lin(rw, L.at(i - 1, j, vw), a * (ar - br));
                        lin(rw, L.at(i, j + 1, vw), a * az);
                        lin(rw, L.at(i, j - 1, vw), a * az);
                        F[rw] -= src(k == 0 ? ScrewEquation::constitutive_r : ScrewEquation::constitutive_eta, i, j) /
                                 (omega * pref);
                        scale[rw] = 1.0 / (ph + a * 2.0 * (ar + az) + 1e-300);
                    }
                    // Helical momentum balance div(sigma . xi) = 0, central differences.
                    const int rw = row++;
                    for (int o : {-1, 1}) {
                        lin(rw, L.at(i + o, j, vTr), o * L.r(i + o) * L.s(i + o) / (2.0 * L.hr * r));
                        lin(rw, L.at(i, j + o, vTe), o * s * s / (r * 2.0 * L.hz));
                    }
                    F[rw] -= src(ScrewEquation::balance, i, j) / pref;
                    scale[rw] = std::min(L.hr, L.hz) / (s * std::max(ph, 1e-300));
                    continue;
                }
                // Wall node: friction on the wall-normal helical stress and a kinematic condition.
                const ScrewWall& wall = (shaft || barrel) ? (shaft ? P.shaft : P.barrel) : P.flight;
                const int vw = (shaft || barrel) ? vWr : vWe;
                const int vt = (shaft || barrel) ? vTr : vTe;
                const double Uh = xv(i, j, vU);
                const double ratio = wall.mu_w / P.mu;
                {
                    const int rw = row++;
                    lin(rw, L.at(i, j, vt), 1.0);
                    if (barrel) {
                        // Sliding along the full relative velocity (material - barrel): helical part
                        // s U - omega R_b^2 / s, normal-to-flight part omega R_b c / s.
                        const double vt_ = s * Uh - L.Rb * L.Rb / s, vn = L.Rb * L.c / s;
                        const double m = std::sqrt(vt_ * vt_ + vn * vn);
                        F[rw] += ratio * ph * vt_ / m;
                        t.emplace_back(rw, L.at(i, j, vU), ratio * ph * s * vn * vn / (m * m * m));
                    } else {
                        // Stationary wall (screw frame): traction -mu_w p sign(U) along the helix;
                        // tau_n = +- (mu_w/mu) p sign(U) with + where the wall normal is -e_r or -n.
                        const double sg = (shaft || f0) ? 1.0 : -1.0;
                        F[rw] -= sg * ratio * ph * sgn(Uh);
                        t.emplace_back(rw, L.at(i, j, vU), -sg * ratio * ph * dsgn(Uh));
                    }
                    F[rw] -= src(ScrewEquation::friction, i, j) / pref;
                    scale[rw] = 1.0 / std::max(ph, 1e-300);
                }
                {
                    const int rw = row++;
                    if (wall.slip == WallSlip::free) {
                        lin(rw, L.at(i, j, vw), 1.0);
                        F[rw] -= src(ScrewEquation::kinematic, i, j) / omega;
                    } else {
                        // v - v_wall = K d_p w_n, n into the material (+e_r shaft, -e_r barrel,
                        // +n at zeta = 0, -n at zeta = W); lengths scaled by R_b.
                        const double sg = (shaft || f0) ? 1.0 : -1.0;
                        lin(rw, L.at(i, j, vU), s / L.Rb);
                        lin(rw, L.at(i, j, vw), -sg * wall.slip_coefficient * P.d_p / L.Rb);
                        if (barrel) F[rw] -= L.Rb / s;
                        F[rw] -= src(ScrewEquation::kinematic, i, j) / (omega * L.Rb);
                    }
                }
            }
        if (row != L.n) throw std::logic_error("screw: equation count does not match the unknowns");
        for (auto& e : t) e = Eigen::Triplet<double>(e.row(), e.col(), e.value() * scale[e.row()]);
        for (int k = 0; k < L.n; ++k) F[k] *= scale[k];
        J.resize(L.n, L.n);
        J.setFromTriplets(t.begin(), t.end());
    }
};

ScrewVelocityField unpack(const Layout& L, const Eigen::VectorXd& X, double omega, double pref) {
    const int nn = (L.Nr + 1) * (L.Nz + 1);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    ScrewVelocityField f;
    for (auto* v : {&f.U, &f.w_r, &f.w_eta, &f.tau_r, &f.tau_eta}) v->assign(nn, nan);
    std::vector<double>* dst[n_vars] = {&f.U, &f.w_r, &f.w_eta, &f.tau_r, &f.tau_eta};
    const double unit[n_vars] = {omega, omega, omega, pref, pref};
    for (int nd = 0; nd < nn; ++nd)
        for (int v = 0; v < n_vars; ++v) {
            const int c = L.col[nd * n_vars + v];
            if (c >= 0) (*dst[v])[nd] = X[c] * unit[v];
        }
    // Corners: mean of the two wall neighbours (only for output and integrals).
    for (int i : {0, L.Nr})
        for (int j : {0, L.Nz}) {
            const int a = L.node(i == 0 ? 1 : L.Nr - 1, j), b = L.node(i, j == 0 ? 1 : L.Nz - 1);
            f.U[L.node(i, j)] = 0.5 * (f.U[a] + f.U[b]);
        }
    return f;
}

/// Trapezoidal weights of int f r dr dzeta on the grid.
std::vector<double> area_weights(const Layout& L) {
    std::vector<double> w((L.Nr + 1) * (L.Nz + 1));
    for (int i = 0; i <= L.Nr; ++i)
        for (int j = 0; j <= L.Nz; ++j)
            w[L.node(i, j)] = (i == 0 || i == L.Nr ? 0.5 : 1.0) * (j == 0 || j == L.Nz ? 0.5 : 1.0) * L.hr * L.hz * L.r(i);
    return w;
}

}  // namespace

double plug_decay_rate(const ScrewChannelParams& P) {
    const double c = P.pitch / (2.0 * pi), Rb = P.barrel_radius, Rs = P.shaft_radius;
    return 2.0 * P.barrel.mu_w * Rb * Rb / (std::sqrt(Rb * Rb + c * c) * (Rb * Rb - Rs * Rs));
}

ScrewVelocityField solve_screw_velocity(const ScrewVelocityProblem& pb, const ScrewVelocityField& guess,
                                        const NewtonOptions& options) {
    const auto& P = pb.params;
    const Layout L = make_layout(P);
    const std::size_t nn = static_cast<std::size_t>((L.Nr + 1) * (L.Nz + 1));
    if (pb.pressure.size() != nn || pb.pi.size() != nn)
        throw std::invalid_argument("screw: pressure and Pi fields must have one value per node");
    for (std::size_t k = 0; k < nn; ++k)
        if (!(pb.pressure[k] > 0.0) || !(pb.pi[k] >= 0.0))
            throw std::invalid_argument("screw: the pressure must be positive (compressive) and Pi >= 0");
    const double pref = P.flight_pressure > 0.0 ? P.flight_pressure : 1.0;
    const double ell = P.ell_over_dp * P.d_p;
    VelocityAssembler as{L, pb, pref, P.regularisation, ell * ell, P.omega};

    Eigen::VectorXd X = Eigen::VectorXd::Zero(L.n);
    const bool warm = guess.U.size() == nn;
    const double ub = L.Rb * L.Rb / (L.s(L.Nr) * L.s(L.Nr));  // barrel helical rate / omega
    for (int i = 0; i <= L.Nr; ++i)
        for (int j = 0; j <= L.Nz; ++j) {
            if (L.corner(i, j)) continue;
            const int nd = L.node(i, j);
            const std::vector<double>* from[n_vars] = {&guess.U, &guess.w_r, &guess.w_eta, &guess.tau_r, &guess.tau_eta};
            const double unit[n_vars] = {P.omega, P.omega, P.omega, pref, pref};
            for (int v = 0; v < n_vars; ++v) {
                const int c = L.at(i, j, v);
                if (c < 0) continue;
                if (warm && from[v]->size() == nn && std::isfinite((*from[v])[nd])) {
                    X[c] = (*from[v])[nd] / unit[v];
                } else if (v == vU) {
                    X[c] = ub * i / L.Nr;  // shaft at rest, barrel's helical speed
                } else if (v == vWr) {
                    X[c] = L.s(i) * ub / (L.Rb - L.Rs);
                }
            }
        }
    ScrewVelocityField out;
    auto rep = solve_newton(as, X, options);
    if (!rep.converged && !warm) {
        // Continuation in the regularisation from a smoother problem: eps = 1e-2, 1e-3, ...
        // down to the requested value, each solve starting from the previous one.
        X.setZero();
        for (int i = 0; i <= L.Nr; ++i)
            for (int j = 0; j <= L.Nz; ++j)
                if (!L.corner(i, j)) X[L.at(i, j, vU)] = ub * i / L.Nr;
        for (double e = 1e-2; ; e = std::max(0.1 * e, P.regularisation)) {
            VelocityAssembler smooth{L, pb, pref, e, ell * ell, P.omega};
            rep = solve_newton(smooth, X, options);
            if (!rep.converged || e <= P.regularisation) break;
        }
    }
    out = unpack(L, X, P.omega, pref);
    out.newton = rep;
    if (!rep.converged)
        throw std::runtime_error("screw: velocity Newton did not converge (residual " + std::to_string(rep.residual_norm) +
                                 " after " + std::to_string(rep.iterations) + " iterations)");
    return out;
}

namespace {

/// phi from p: local inverse of Pi, or the non-local relation (3.1c) on the cross-section with
/// phi = Pi^-1(p) - dilation on the walls (Newton, 5-point Laplacian).
std::vector<double> solve_phi(const Layout& L, const ScrewChannelParams& P, const std::vector<double>& p,
                              std::vector<double> phi0, const NewtonOptions& options) {
    const int nn = (L.Nr + 1) * (L.Nz + 1);
    std::vector<double> local(nn);
    for (int k = 0; k < nn; ++k) local[k] = critical_packing_fraction(P.law, p[k]);
    if (P.phi_model == ScrewPhiModel::local || P.ell_over_dp == 0.0) return local;
    const auto& law = P.law;
    const double a = law.alpha, ell2 = std::pow(P.ell_over_dp * P.d_p, 2);
    auto assemble = [&](const Eigen::VectorXd& X, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) {
        std::vector<Eigen::Triplet<double>> t;
        F.resize(nn);
        for (int i = 0; i <= L.Nr; ++i)
            for (int j = 0; j <= L.Nz; ++j) {
                const int k = L.node(i, j);
                if (i == 0 || i == L.Nr || j == 0 || j == L.Nz) {
                    F[k] = X[k] - (local[k] - P.wall_dilation);
                    t.emplace_back(k, k, 1.0);
                    continue;
                }
                const double r = L.r(i), s = L.s(i);
                const double ar = 1.0 / (L.hr * L.hr), br = 1.0 / (2.0 * L.hr * r), az = s * s / (r * r * L.hz * L.hz);
                const int e = L.node(i + 1, j), w = L.node(i - 1, j), n = L.node(i, j + 1), so = L.node(i, j - 1);
                const double lap = ar * (X[e] - 2 * X[k] + X[w]) + br * (X[e] - X[w]) + az * (X[n] - 2 * X[k] + X[so]);
                const double d1 = critical_pressure_d1(law, X[k]) / a;
                const double rs = 1.0 / (1.0 + ell2 * 2.0 * (ar + az) * d1);
                F[k] = rs * (critical_pressure(law, X[k]) / a - ell2 * d1 * lap - p[k] / a);
                t.emplace_back(k, k, rs * (d1 - ell2 * critical_pressure_d2(law, X[k]) / a * lap + ell2 * d1 * 2.0 * (ar + az)));
                t.emplace_back(k, e, -rs * ell2 * d1 * (ar + br));
                t.emplace_back(k, w, -rs * ell2 * d1 * (ar - br));
                t.emplace_back(k, n, -rs * ell2 * d1 * az);
                t.emplace_back(k, so, -rs * ell2 * d1 * az);
            }
        J.resize(nn, nn);
        J.setFromTriplets(t.begin(), t.end());
    };
    Eigen::VectorXd X(nn);
    for (int k = 0; k < nn; ++k) X[k] = phi0.size() == static_cast<std::size_t>(nn) ? phi0[k] : local[k];
    auto admissible = [&](const Eigen::VectorXd& Y) {
        for (int k = 0; k < nn; ++k)
            if (!(Y[k] > law.phi_min && Y[k] < law.phi_max)) return false;
        return true;
    };
    const auto rep = solve_newton(assemble, X, options, admissible);
    if (!rep.converged)
        throw std::runtime_error("screw: phi Newton did not converge (residual " + std::to_string(rep.residual_norm) + ")");
    return {X.data(), X.data() + nn};
}

}  // namespace

ScrewChannelSolution solve_screw_channel(const ScrewChannelParams& P, const NewtonOptions& options) {
    const Layout L = make_layout(P);
    if (!(P.flight_pressure > 0.0)) throw std::invalid_argument("screw: flight_pressure must be positive");
    if (!(P.law.phi_max > P.law.phi_min && P.law.alpha > 0.0))
        throw std::invalid_argument("screw: need phi_max > phi_min and alpha > 0");
    const int nn = (L.Nr + 1) * (L.Nz + 1);
    ScrewChannelSolution S;
    S.c = L.c;
    S.channel_width = L.W;
    for (int i = 0; i <= L.Nr; ++i) S.r.push_back(L.r(i));
    for (int j = 0; j <= L.Nz; ++j) S.zeta.push_back(L.zeta(j));
    const double A = 0.5 * (L.Rb * L.Rb - L.Rs * L.Rs);
    const double eps = P.regularisation;

    // Start from the plug's Janssen decay.
    const double K0 = plug_decay_rate(P);
    S.pressure.resize(L.Nz + 1);
    for (int j = 0; j <= L.Nz; ++j) S.pressure[j] = P.flight_pressure * std::exp(-K0 * L.zeta(j));
    ScrewVelocityProblem vp;
    vp.params = P;
    vp.pressure.resize(nn);
    vp.pi.resize(nn);
    auto spread = [&] {
        for (int i = 0; i <= L.Nr; ++i)
            for (int j = 0; j <= L.Nz; ++j) vp.pressure[L.node(i, j)] = S.pressure[j];
        S.phi = solve_phi(L, P, vp.pressure, S.phi, options);
        for (int k = 0; k < nn; ++k) vp.pi[k] = critical_pressure(P.law, S.phi[k]);
    };
    spread();
    std::vector<double> tau_eta_int(L.Nz + 1);
    for (S.outer_iterations = 1; S.outer_iterations <= P.max_outer_iterations; ++S.outer_iterations) {
        const std::vector<double> U_old = S.velocity.U;
        S.velocity = solve_screw_velocity(vp, S.velocity, options);
        const auto& V = S.velocity;
        // Axial momentum integrated over r at fixed zeta (the dropped r balance is reported):
        //   d/dzeta (A P - c int tau_eta dr) = -P G,
        //   G = mu_b R_b (c U_b / |v_rel|) + mu_s R_s sign(U_s) c / s_s   (friction, z parts).
        std::vector<double> q(L.Nz + 1), G(L.Nz + 1);
        double dropped = 0.0;
        for (int j = 0; j <= L.Nz; ++j) {
            // tau_eta (physical) at (i, j), filtered (1/4, 1/2, 1/4) along zeta off the flights:
            // the collocated central differences leave an odd-even oscillation of the node
            // stresses that the integrals should not see (docs/theory.md 5.3); wall values
            // extrapolated linearly in r.
            auto node_te = [&](int i, int jj) { return V.tau_eta[L.node(i, jj)]; };
            auto filt = [&](int i) {
                if (j == 0 || j == L.Nz) return node_te(i, j);
                return 0.25 * node_te(i, j - 1) + 0.5 * node_te(i, j) + 0.25 * node_te(i, j + 1);
            };
            auto te = [&](int i) {
                const int ii = std::clamp(i, 1, L.Nr - 1);
                if (i == ii) return P.mu * filt(i);
                const int d = i == 0 ? 1 : -1;
                return P.mu * (2.0 * filt(ii) - filt(ii + d));
            };
            double integ = 0.0, radial = 0.0;
            for (int i = 0; i < L.Nr; ++i) {
                integ += 0.5 * L.hr * (te(i) + te(i + 1));
                radial += 0.5 * L.hr * (2.0 * L.c * te(i) / std::pow(L.s(i), 2) + 2.0 * L.c * te(i + 1) / std::pow(L.s(i + 1), 2));
            }
            q[j] = L.c * integ / S.pressure[j];
            dropped = std::max(dropped, std::abs(radial) / S.pressure[j]);
            auto U_at = [&](int i) {
                const double u = V.U[L.node(i, j)];
                return u;
            };
            const double Ub = U_at(L.Nr), Us = U_at(0);
            const double vt = L.s(L.Nr) * Ub - P.omega * L.Rb * L.Rb / L.s(L.Nr), vn = P.omega * L.Rb * L.c / L.s(L.Nr);
            const double vz_hat = L.c * Ub / std::sqrt(vt * vt + vn * vn);
            const double sg = Us / std::sqrt(Us * Us + std::pow(eps * P.omega, 2));
            G[j] = P.barrel.mu_w * L.Rb * vz_hat + P.shaft.mu_w * L.Rs * sg * L.c / L.s(0);
        }
        S.radial_pressure_variation = dropped;
        std::vector<double> Pn(L.Nz + 1);
        double expo = 0.0;
        const double Y0 = (A - q[0]) * P.flight_pressure;
        for (int j = 0; j <= L.Nz; ++j) {
            if (!(A - q[j] > 0.0))
                throw std::runtime_error(
                    "screw: the axial part of the helical shear stress on a slice, c int tau_eta dr, outweighs "
                    "the pressure term (R_b^2 - R_s^2) P / 2: the P(zeta) closure fails (steep flights with "
                    "flight friction; see docs/theory.md 5.6); lower mu_flight or the pitch");
            if (j > 0) expo += 0.5 * L.hz * (G[j - 1] / (A - q[j - 1]) + G[j] / (A - q[j]));
            Pn[j] = Y0 * std::exp(-expo) / (A - q[j]);
        }
        double change = 0.0;
        for (int j = 0; j <= L.Nz; ++j) change = std::max(change, std::abs(Pn[j] - S.pressure[j]) / Pn[j]);
        if (U_old.size() == V.U.size()) {
            double umax = 0.0, du = 0.0;
            for (int k = 0; k < nn; ++k) {
                umax = std::max(umax, std::abs(V.U[k]));
                du = std::max(du, std::abs(V.U[k] - U_old[k]));
            }
            change = std::max(change, du / std::max(umax, 1e-300));
        } else {
            change = std::max(change, 1.0);
        }
        S.pressure = Pn;
        S.outer_change = change;
        spread();
        if (change < P.outer_tolerance) break;
    }
    if (S.outer_iterations > P.max_outer_iterations)
    {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3g", S.outer_change);
        throw std::runtime_error("screw: velocity/pressure sweeps did not converge (last relative change " +
                                 std::string(buf) + ")");
    }
    // Final velocity with the final pressure and phi (consistent outputs).
    S.velocity = solve_screw_velocity(vp, S.velocity, options);
    const auto& V = S.velocity;

    const auto wq = area_weights(L);
    double area = 0.0, uint = 0.0, phiu = 0.0, phii = 0.0;
    for (int k = 0; k < nn; ++k) {
        area += wq[k];
        uint += wq[k] * V.U[k];
        phiu += wq[k] * V.U[k] * S.phi[k];
        phii += wq[k] * S.phi[k];
    }
    const double x = P.pitch / (2.0 * P.barrel_radius);
    S.mean_axial_velocity = L.c * uint / area;
    S.feed_ratio = S.mean_axial_velocity / (P.omega * L.Rb);
    S.plug_feed_ratio = pi * x / (pi * pi + x * x);
    S.volumetric_feed_rate = P.starts * uint;
    S.mass_feed_rate = P.rho_p * P.starts * phiu;
    S.mean_phi = phii / area;
    // Torque of the barrel on the material about +z, per axial length: 2 pi R_b^2 (starts/p)
    // int T_theta dzeta, T_theta = -mu_b P R_b (U - omega) / |v_rel|. The motor supplies it.
    double tq = 0.0;
    for (int j = 0; j <= L.Nz; ++j) {
        const double Ub = V.U[L.node(L.Nr, j)];
        const double vt = L.s(L.Nr) * Ub - P.omega * L.Rb * L.Rb / L.s(L.Nr), vn = P.omega * L.Rb * L.c / L.s(L.Nr);
        const double Tth = -P.barrel.mu_w * S.pressure[j] * L.Rb * (Ub - P.omega) / std::sqrt(vt * vt + vn * vn);
        tq += (j == 0 || j == L.Nz ? 0.5 : 1.0) * L.hz * Tth;
    }
    S.drive_torque_per_length = 2.0 * pi * L.Rb * L.Rb * P.starts / P.pitch * tq;
    S.drive_power_per_length = P.omega * S.drive_torque_per_length;
    if (P.barrel.mu_w > 0.0 || P.shaft.mu_w > 0.0) {
        const auto fit = fit_janssen(S.zeta, S.pressure, {}, WeightMeaning::relative);
        S.decay_rate = fit.decay_rate;
    }
    return S;
}

}  // namespace screwdem::theory
