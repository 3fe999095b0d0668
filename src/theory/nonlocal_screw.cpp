// Fully developed non-local flow in a screw-feeder channel: pressure closure, phi and outputs;
// see nonlocal_screw.hpp and docs/theory.md section 5. The velocity problem: screw_velocity.cpp.
#include "screw_layout.hpp"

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

using namespace screw;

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
                t.emplace_back(k, k,
                               rs * (d1 - ell2 * critical_pressure_d2(law, X[k]) / a * lap + ell2 * d1 * 2.0 * (ar + az)));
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
    require_converged(rep, "screw: phi Newton");
    return {X.data(), X.data() + nn};
}

/// tau_eta (physical) at the nodes, filtered (1/4, 1/2, 1/4) along zeta off the flights: the
/// collocated central differences leave an odd-even oscillation of the node stresses that the
/// integrals should not see (docs/theory.md 5.4); wall values extrapolated linearly in r.
std::vector<double> filtered_tau_eta(const Layout& L, const ScrewChannelParams& P, const ScrewVelocityField& V) {
    std::vector<double> te((L.Nr + 1) * (L.Nz + 1));
    for (int j = 0; j <= L.Nz; ++j) {
        auto node_te = [&](int i, int jj) { return V.tau_eta[L.node(i, jj)]; };
        auto filt = [&](int i) {
            if (j == 0 || j == L.Nz) return node_te(i, j);
            return 0.25 * node_te(i, j - 1) + 0.5 * node_te(i, j) + 0.25 * node_te(i, j + 1);
        };
        for (int i = 0; i <= L.Nr; ++i) {
            const int ii = std::clamp(i, 1, L.Nr - 1);
            const int d = i == 0 ? 1 : -1;
            te[L.node(i, j)] = i == ii ? P.mu * filt(i) : P.mu * (2.0 * filt(ii) - filt(ii + d));
        }
    }
    return te;
}

/// The slice balance's coefficients at each zeta node from the current velocity:
///   (a P)' = -g P,  a = A - c int kappa pi dr,   A = (R_b^2 - R_s^2) / 2,
///   g = G_b pi_b + G_s pi_s,  G_b = mu_b R_b c U_b / |v_rel|,  G_s = mu_s R_s sign(U_s) c / s_s,
/// (a P: the axial force on a helical slice, int (p r - c tau_eta) dr; g P: the z parts of the
/// barrel and shaft friction), with the pressure's shape pi = p / P over r and the helical
/// stress ratio kappa = tau_eta / p of the velocity solution (the stresses scale with p).
/// Radial closure: pi = exp(int_{R_s}^r 2 c kappa / s^2 dr) / m with int pi r dr = A, the r
/// balance dp/dr = 2 c tau_eta / s^2 solved exactly for the current kappa (positive for any
/// kappa); uniform closure: pi = 1.
struct SliceTerms {
    std::vector<double> a, g;
    std::vector<double> shape;  ///< pi at the nodes; 1 for the uniform closure
    double radial = 0.0;        ///< max_zeta |int 2 c tau_eta / s^2 dr| / P
};

SliceTerms slice_terms(const Layout& L, const ScrewChannelParams& P, const ScrewVelocityField& V,
                       const std::vector<double>& mean_pressure, const std::vector<double>& pressure) {
    const double eps = P.regularisation;
    const double A = 0.5 * (L.Rb * L.Rb - L.Rs * L.Rs);
    const bool radial_closure = P.pressure_closure == ScrewPressureClosure::radial;
    const auto te_nodes = filtered_tau_eta(L, P, V);
    SliceTerms T;
    T.a.resize(L.Nz + 1);
    T.g.resize(L.Nz + 1);
    T.shape.assign((L.Nr + 1) * (L.Nz + 1), 1.0);
    std::vector<double> pi(L.Nr + 1);
    for (int j = 0; j <= L.Nz; ++j) {
        auto te = [&](int i) { return te_nodes[L.node(i, j)]; };
        double integ = 0.0, radial = 0.0;
        for (int i = 0; i < L.Nr; ++i) {
            integ += 0.5 * L.hr * (te(i) + te(i + 1));
            radial += 0.5 * L.hr *
                      (2.0 * L.c * te(i) / std::pow(L.s(i), 2) + 2.0 * L.c * te(i + 1) / std::pow(L.s(i + 1), 2));
        }
        T.radial = std::max(T.radial, std::abs(radial) / mean_pressure[j]);
        T.a[j] = A - L.c * integ / mean_pressure[j];
        if (radial_closure) {
            auto kappa = [&](int i) { return te(i) / pressure[L.node(i, j)]; };
            double expo = 0.0, m = 0.0, ckpi = 0.0;
            pi[0] = 1.0;
            for (int i = 0; i < L.Nr; ++i) {
                expo += 0.5 * L.hr *
                        (2.0 * L.c * kappa(i) / std::pow(L.s(i), 2) + 2.0 * L.c * kappa(i + 1) / std::pow(L.s(i + 1), 2));
                pi[i + 1] = std::exp(expo);
            }
            for (int i = 0; i <= L.Nr; ++i) {
                const double w = (i == 0 || i == L.Nr ? 0.5 : 1.0) * L.hr;
                m += w * L.r(i) * pi[i];
                ckpi += w * L.c * kappa(i) * pi[i];
            }
            m /= A;
            for (int i = 0; i <= L.Nr; ++i) T.shape[L.node(i, j)] = pi[i] / m;
            T.a[j] = A - ckpi / m;
        }
        const double Ub = V.U[L.node(L.Nr, j)], Us = V.U[L.node(0, j)];
        const double vt = L.s(L.Nr) * Ub - P.omega * L.Rb * L.Rb / L.s(L.Nr), vn = P.omega * L.Rb * L.c / L.s(L.Nr);
        const double vz_hat = L.c * Ub / std::sqrt(vt * vt + vn * vn);
        const double sg = Us / std::sqrt(Us * Us + std::pow(eps * P.omega, 2));
        const double Gb = P.barrel.mu_w * L.Rb * vz_hat, Gs = P.shaft.mu_w * L.Rs * sg * L.c / L.s(0);
        T.g[j] = radial_closure ? Gb * T.shape[L.node(L.Nr, j)] + Gs * T.shape[L.node(0, j)] : Gb + Gs;
    }
    return T;
}

/// P(zeta) from a P = a_0 P(0) exp(-int g / a dzeta) (trapezoidal rule).
std::vector<double> integrate_slice_balance(const Layout& L, const ScrewChannelParams& P, const SliceTerms& T) {
    const auto& a = T.a;
    const auto& g = T.g;
    std::vector<double> Pn(L.Nz + 1);
    double expo = 0.0;
    const double Y0 = a[0] * P.flight_pressure;
    for (int j = 0; j <= L.Nz; ++j) {
        if (!(a[j] > 0.0))
            throw std::runtime_error(
                "screw: the axial part of the helical shear stress on a slice, c int tau_eta dr, outweighs "
                "the pressure term int p r dr: no positive P(zeta) (steep flights with flight friction; see "
                "docs/theory.md 5.6); lower mu_flight or the pitch");
        if (j > 0) expo += 0.5 * L.hz * (g[j - 1] / a[j - 1] + g[j] / a[j]);
        Pn[j] = Y0 * std::exp(-expo) / a[j];
    }
    return Pn;
}

/// Largest relative change of P and U in a sweep (1 on the first sweep).
double sweep_change(const std::vector<double>& Pn, const std::vector<double>& Pold, const std::vector<double>& U,
                    const std::vector<double>& U_old) {
    double change = 0.0;
    for (std::size_t j = 0; j < Pn.size(); ++j) change = std::max(change, std::abs(Pn[j] - Pold[j]) / Pn[j]);
    if (U_old.size() == U.size()) {
        double umax = 0.0, du = 0.0;
        for (std::size_t k = 0; k < U.size(); ++k) {
            umax = std::max(umax, std::abs(U[k]));
            du = std::max(du, std::abs(U[k] - U_old[k]));
        }
        change = std::max(change, du / std::max(umax, 1e-300));
    } else {
        change = std::max(change, 1.0);
    }
    return change;
}

/// Feed rates, mean phi, drive torque and the decay fit of the converged solution.
void channel_outputs(const Layout& L, const ScrewChannelParams& P, ScrewChannelSolution& S) {
    const int nn = (L.Nr + 1) * (L.Nz + 1);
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
}

}  // namespace

double plug_decay_rate(const ScrewChannelParams& P) {
    const double c = P.pitch / (2.0 * pi), Rb = P.barrel_radius, Rs = P.shaft_radius;
    return 2.0 * P.barrel.mu_w * Rb * Rb / (std::sqrt(Rb * Rb + c * c) * (Rb * Rb - Rs * Rs));
}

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

    // Start from the plug's Janssen decay, uniform over r.
    const double K0 = plug_decay_rate(P);
    S.mean_pressure.resize(L.Nz + 1);
    for (int j = 0; j <= L.Nz; ++j) S.mean_pressure[j] = P.flight_pressure * std::exp(-K0 * L.zeta(j));
    std::vector<double> shape(nn, 1.0);
    ScrewVelocityProblem vp;
    vp.params = P;
    vp.pressure.resize(nn);
    vp.pi.resize(nn);
    auto spread = [&] {
        for (int i = 0; i <= L.Nr; ++i)
            for (int j = 0; j <= L.Nz; ++j) vp.pressure[L.node(i, j)] = S.mean_pressure[j] * shape[L.node(i, j)];
        S.phi = solve_phi(L, P, vp.pressure, S.phi, options);
        for (int k = 0; k < nn; ++k) vp.pi[k] = critical_pressure(P.law, S.phi[k]);
    };
    spread();
    for (S.outer_iterations = 1; S.outer_iterations <= P.max_outer_iterations; ++S.outer_iterations) {
        const std::vector<double> U_old = S.velocity.U;
        S.velocity = solve_screw_velocity(vp, S.velocity, options);
        SliceTerms T = slice_terms(L, P, S.velocity, S.mean_pressure, vp.pressure);
        S.radial_pressure_variation = T.radial;
        const std::vector<double> Pn = integrate_slice_balance(L, P, T);
        S.outer_change = sweep_change(Pn, S.mean_pressure, S.velocity.U, U_old);
        S.mean_pressure = Pn;
        shape = std::move(T.shape);
        spread();
        if (S.outer_change < P.outer_tolerance) break;
    }
    if (S.outer_iterations > P.max_outer_iterations) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3g", S.outer_change);
        throw std::runtime_error("screw: velocity/pressure sweeps did not converge (last relative change " +
                                 std::string(buf) + ")");
    }
    // Final velocity with the final pressure and phi (consistent outputs).
    S.velocity = solve_screw_velocity(vp, S.velocity, options);
    S.pressure_field = vp.pressure;
    S.pressure.resize(L.Nz + 1);
    for (int j = 0; j <= L.Nz; ++j) S.pressure[j] = vp.pressure[L.node(L.Nr, j)];
    channel_outputs(L, P, S);
    return S;
}

}  // namespace screwdem::theory
