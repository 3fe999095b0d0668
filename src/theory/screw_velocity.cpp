// Velocity problem of the screw channel: residual, exact Jacobian and Newton solve; see
// nonlocal_screw.hpp and docs/theory.md section 5.
#include "screw_layout.hpp"

#include "screwdem/core/constants.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace screwdem::theory::screw {
namespace {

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
    if (P.intervals_r < 4 || P.intervals_zeta < 4)
        throw std::invalid_argument("screw: need at least 4 intervals each way");
    if (!(P.regularisation > 0.0)) throw std::invalid_argument("screw: regularisation must be positive");
    for (const ScrewWall* w : {&P.flight, &P.shaft, &P.barrel})
        if (!(w->mu_w >= 0.0 && w->slip_coefficient >= 0.0))
            throw std::invalid_argument("screw: wall friction and slip coefficients must be >= 0");
}

}  // namespace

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

/// Trapezoidal weights of int f r dr dzeta on the grid.
std::vector<double> area_weights(const Layout& L) {
    std::vector<double> w((L.Nr + 1) * (L.Nz + 1));
    for (int i = 0; i <= L.Nr; ++i)
        for (int j = 0; j <= L.Nz; ++j)
            w[L.node(i, j)] = (i == 0 || i == L.Nr ? 0.5 : 1.0) * (j == 0 || j == L.Nz ? 0.5 : 1.0) * L.hr * L.hz *
                              L.r(i);
    return w;
}

namespace {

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
        at(0, -1.5);
        at(1, 2.0);
        at(2, -0.5);
    } else if (k == N || corner(1)) {
        at(0, 1.5);
        at(-1, -2.0);
        at(-2, 0.5);
    } else {
        at(1, 0.5);
        at(-1, -0.5);
    }
}

/// Rows being written: the scaled unknowns X, residual F, Jacobian triplets, row scales.
struct ScrewRows {
    const Eigen::VectorXd& X;
    Eigen::VectorXd& F;
    std::vector<Eigen::Triplet<double>>& t;
    std::vector<double>& scale;
    int row = 0;
    /// Adds a * X[c] to row rw, with its Jacobian entry.
    void lin(int rw, int c, double a) {
        F[rw] += a * X[c];
        t.emplace_back(rw, c, a);
    }
};

/// Residual and exact Jacobian of the scaled velocity equations. Unknowns: U/omega, w/omega,
/// (tau/mu)/p_ref. Every term is linear in the unknowns except gamma_dot tau and the friction
/// laws, whose derivatives are written out.
struct VelocityAssembler {
    const Layout& L;
    const ScrewVelocityProblem& pb;
    double pref, eps, ell2, omega;

    double sgn(double x) const { return x / std::sqrt(x * x + eps * eps); }
    double dsgn(double x) const { return eps * eps / std::pow(x * x + eps * eps, 1.5); }
    double src(ScrewEquation e, int i, int j) const { return pb.source ? pb.source(e, L.r(i), L.zeta(j)) : 0.0; }

    void operator()(const Eigen::VectorXd& X, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) const {
        F.setZero(L.n);
        std::vector<Eigen::Triplet<double>> t;
        t.reserve(static_cast<std::size_t>(L.n) * 12);
        std::vector<double> scale(L.n, 1.0);
        ScrewRows w{X, F, t, scale};
        for (int i = 0; i <= L.Nr; ++i)
            for (int j = 0; j <= L.Nz; ++j) {
                if (L.corner(i, j)) continue;
                definition_rows(w, i, j);
                if (!(i == 0 || i == L.Nr || j == 0 || j == L.Nz)) interior_rows(w, i, j);
                else wall_rows(w, i, j);
            }
        if (w.row != L.n) throw std::logic_error("screw: equation count does not match the unknowns");
        for (auto& e : t) e = Eigen::Triplet<double>(e.row(), e.col(), e.value() * scale[e.row()]);
        for (int k = 0; k < L.n; ++k) F[k] *= scale[k];
        J.resize(L.n, L.n);
        J.setFromTriplets(t.begin(), t.end());
    }

    // Definitions of the shear rates (both exist at every non-corner node).
    void definition_rows(ScrewRows& w, int i, int j) const {
        const double r = L.r(i), s = L.s(i);
        {
            const int rw = w.row++;
            w.lin(rw, L.at(i, j, vWr), 1.0);
            first_derivative(L, i, j, 0, [&](int a, int b, double wt) { w.lin(rw, L.at(a, b, vU), -s * wt); });
            w.F[rw] -= src(ScrewEquation::definition_r, i, j) / omega;
            w.scale[rw] = 1.0 / (1.0 + s / L.hr);
        }
        {
            const int rw = w.row++;
            const double m = s * s / r;
            w.lin(rw, L.at(i, j, vWe), 1.0);
            first_derivative(L, i, j, 1, [&](int a, int b, double wt) { w.lin(rw, L.at(a, b, vU), -m * wt); });
            w.F[rw] -= src(ScrewEquation::definition_eta, i, j) / omega;
            w.scale[rw] = 1.0 / (1.0 + m / L.hz);
        }
    }

    void interior_rows(ScrewRows& w, int i, int j) const {
        const int nd = L.node(i, j);
        const double r = L.r(i), s = L.s(i);
        const double ph = pb.pressure[nd] / pref, pih = pb.pi[nd] / pref;
        auto xv = [&](int ii, int jj, int v) { return w.X[L.at(ii, jj, v)]; };
        // Constitutive law (3.1a) times gamma_dot, one row per helical stress component:
        // gamma_dot tau_k / mu - p w_k + l^2 Pi lap(w_k) = 0, lap = d_rr + d_r/r + (s/r)^2 d_zz.
        const double wr = xv(i, j, vWr), we = xv(i, j, vWe);
        const double g = std::sqrt(wr * wr + we * we + eps * eps);
        const double ar = 1.0 / (L.hr * L.hr), br = 1.0 / (2.0 * L.hr * r);
        const double az = s * s / (r * r * L.hz * L.hz);
        for (int k = 0; k < 2; ++k) {
            const int vw = k == 0 ? vWr : vWe, vt = k == 0 ? vTr : vTe;
            const int rw = w.row++;
            const double tau = xv(i, j, vt);
            w.F[rw] += g * tau;
            w.t.emplace_back(rw, L.at(i, j, vt), g);
            w.t.emplace_back(rw, L.at(i, j, vWr), tau * wr / g);
            w.t.emplace_back(rw, L.at(i, j, vWe), tau * we / g);
            const double a = ell2 * pih;
            w.lin(rw, L.at(i, j, vw), -ph - a * 2.0 * (ar + az));
            w.lin(rw, L.at(i + 1, j, vw), a * (ar + br));
            w.lin(rw, L.at(i - 1, j, vw), a * (ar - br));
            w.lin(rw, L.at(i, j + 1, vw), a * az);
            w.lin(rw, L.at(i, j - 1, vw), a * az);
            w.F[rw] -= src(k == 0 ? ScrewEquation::constitutive_r : ScrewEquation::constitutive_eta, i, j) /
                       (omega * pref);
            w.scale[rw] = 1.0 / (ph + a * 2.0 * (ar + az) + 1e-300);
        }
        // Helical momentum balance div(sigma . xi) = 0, central differences.
        const int rw = w.row++;
        for (int o : {-1, 1}) {
            w.lin(rw, L.at(i + o, j, vTr), o * L.r(i + o) * L.s(i + o) / (2.0 * L.hr * r));
            w.lin(rw, L.at(i, j + o, vTe), o * s * s / (r * 2.0 * L.hz));
        }
        w.F[rw] -= src(ScrewEquation::balance, i, j) / pref;
        w.scale[rw] = std::min(L.hr, L.hz) / (s * std::max(ph, 1e-300));
    }

    // Wall node: friction on the wall-normal helical stress and a kinematic condition.
    void wall_rows(ScrewRows& w, int i, int j) const {
        const auto& P = pb.params;
        const int nd = L.node(i, j);
        const double s = L.s(i);
        const double ph = pb.pressure[nd] / pref;
        const bool shaft = i == 0, barrel = i == L.Nr, f0 = j == 0;
        const ScrewWall& wall = (shaft || barrel) ? (shaft ? P.shaft : P.barrel) : P.flight;
        const int vw = (shaft || barrel) ? vWr : vWe;
        const int vt = (shaft || barrel) ? vTr : vTe;
        const double Uh = w.X[L.at(i, j, vU)];
        const double ratio = wall.mu_w / P.mu;
        {
            const int rw = w.row++;
            w.lin(rw, L.at(i, j, vt), 1.0);
            if (barrel) {
                // Sliding along the full relative velocity (material - barrel): helical part
                // s U - omega R_b^2 / s, normal-to-flight part omega R_b c / s.
                const double vt_ = s * Uh - L.Rb * L.Rb / s, vn = L.Rb * L.c / s;
                const double m = std::sqrt(vt_ * vt_ + vn * vn);
                w.F[rw] += ratio * ph * vt_ / m;
                w.t.emplace_back(rw, L.at(i, j, vU), ratio * ph * s * vn * vn / (m * m * m));
            } else {
                // Stationary wall (screw frame): traction -mu_w p sign(U) along the helix;
                // tau_n = +- (mu_w/mu) p sign(U) with + where the wall normal is -e_r or -n.
                const double sg = (shaft || f0) ? 1.0 : -1.0;
                w.F[rw] -= sg * ratio * ph * sgn(Uh);
                w.t.emplace_back(rw, L.at(i, j, vU), -sg * ratio * ph * dsgn(Uh));
            }
            w.F[rw] -= src(ScrewEquation::friction, i, j) / pref;
            w.scale[rw] = 1.0 / std::max(ph, 1e-300);
        }
        const int rw = w.row++;
        if (wall.slip == WallSlip::free) {
            w.lin(rw, L.at(i, j, vw), 1.0);
            w.F[rw] -= src(ScrewEquation::kinematic, i, j) / omega;
        } else {
            // v - v_wall = K d_p w_n, n into the material (+e_r shaft, -e_r barrel,
            // +n at zeta = 0, -n at zeta = W); lengths scaled by R_b.
            const double sg = (shaft || f0) ? 1.0 : -1.0;
            w.lin(rw, L.at(i, j, vU), s / L.Rb);
            w.lin(rw, L.at(i, j, vw), -sg * wall.slip_coefficient * P.d_p / L.Rb);
            if (barrel) w.F[rw] -= L.Rb / s;
            w.F[rw] -= src(ScrewEquation::kinematic, i, j) / (omega * L.Rb);
        }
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

/// Newton start: the guess where it has a finite value, else U linear from the shaft at rest to
/// the barrel's helical speed with the matching w_r.
Eigen::VectorXd start_vector(const Layout& L, const ScrewChannelParams& P, const ScrewVelocityField& guess, double pref) {
    const std::size_t nn = static_cast<std::size_t>((L.Nr + 1) * (L.Nz + 1));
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
    return X;
}

}  // namespace

}  // namespace screwdem::theory::screw

namespace screwdem::theory {

ScrewVelocityField solve_screw_velocity(const ScrewVelocityProblem& pb, const ScrewVelocityField& guess,
                                        const NewtonOptions& options) {
    using namespace screw;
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
    Eigen::VectorXd X = start_vector(L, P, guess, pref);
    const bool warm = guess.U.size() == nn;
    const double ub = L.Rb * L.Rb / (L.s(L.Nr) * L.s(L.Nr));  // barrel helical rate / omega
    auto rep = solve_newton(as, X, options);
    if (!rep.converged && !warm) {
        // Continuation in the regularisation from a smoother problem: eps = 1e-2, 1e-3, ...
        // down to the requested value, each solve starting from the previous one.
        X.setZero();
        for (int i = 0; i <= L.Nr; ++i)
            for (int j = 0; j <= L.Nz; ++j)
                if (!L.corner(i, j)) X[L.at(i, j, vU)] = ub * i / L.Nr;
        for (double e = 1e-2;; e = std::max(0.1 * e, P.regularisation)) {
            VelocityAssembler smooth{L, pb, pref, e, ell * ell, P.omega};
            rep = solve_newton(smooth, X, options);
            if (!rep.converged || e <= P.regularisation) break;
        }
    }
    ScrewVelocityField out = unpack(L, X, P.omega, pref);
    out.newton = rep;
    require_converged(rep, "screw: velocity Newton", true);
    return out;
}

}  // namespace screwdem::theory
