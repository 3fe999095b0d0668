// Fully developed non-local flow in a screw channel: plug flow for a frictionless screw and shaft,
// observed order on a manufactured solution, grid independence, and the thin, wide channel
// against the plane-shear solver.
#include "screwdem/theory/nonlocal_screw.hpp"

#include "screwdem/theory/nonlocal_plane_shear.hpp"
#include "screwdem/theory/theory_cli.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <numbers>

namespace screwdem::theory {
namespace {

constexpr double pi = std::numbers::pi;

ScrewChannelParams frictionless_screw(double x) {
    ScrewChannelParams p;
    p.pitch = 2.0 * x * p.barrel_radius;
    p.flight = {0.0, WallSlip::free, 0.0};
    p.shaft = {0.0, WallSlip::free, 0.0};
    p.barrel = {0.3, WallSlip::free, 0.0};
    p.intervals_r = 10;
    p.intervals_zeta = 10;
    return p;
}

// Plug flow (docs/theory.md section 1): v_z / (omega R_b) = pi x / (pi^2 + x^2), independent of
// the barrel friction; the barrel stress decays as exp(-K zeta), K = 2 mu_b R_b^2 / (s_b (R_b^2 - R_s^2))
// from the axial balance of a rigid slice (section 5).
TEST(ScrewChannel, FrictionlessScrewAndShaftRecoverPlugFlow) {
    for (const double x : {0.5, 1.0, 2.0, pi, 4.0, 6.0}) {
        const auto p = frictionless_screw(x);
        const auto s = solve_screw_channel(p);
        const double plug = pi * x / (pi * pi + x * x);
        EXPECT_NEAR(s.feed_ratio, plug, 1e-10) << "x = " << x;
        const double c = p.pitch / (2.0 * pi), Rb = p.barrel_radius, Rs = p.shaft_radius;
        const double K = 2.0 * 0.3 * Rb * Rb / (std::sqrt(Rb * Rb + c * c) * (Rb * Rb - Rs * Rs));
        EXPECT_NEAR(s.decay_rate, K, 1e-9 * K) << "x = " << x;
        for (std::size_t j = 0; j < s.zeta.size(); ++j)
            EXPECT_NEAR(s.pressure[j], p.flight_pressure * std::exp(-K * s.zeta[j]), 1e-9 * p.flight_pressure);
        // Drive torque: the barrel friction acts along the flight normal, so its theta part is
        // mu_b P c / s_b: T/L = 2 pi R_b^2 (starts / p) int mu_b P c / s_b dzeta.
        // The solver integrates with the trapezoidal rule on its zeta nodes: so does this sum.
        const int Nz = p.intervals_zeta;
        const double hz = s.channel_width / Nz;
        double integral = 0.0;
        for (int j = 0; j <= Nz; ++j)
            integral += (j == 0 || j == Nz ? 0.5 : 1.0) * hz * p.flight_pressure * std::exp(-K * j * hz);
        const double torque = 2.0 * pi * Rb * Rb / p.pitch * 0.3 * c / std::sqrt(Rb * Rb + c * c) * integral;
        EXPECT_NEAR(s.drive_torque_per_length, torque, 1e-9 * torque) << "x = " << x;
    }
}

TEST(ScrewChannel, PlugIsReachedFromAShearedStart) {
    // The velocity solve alone, from its default start (shaft at rest, barrel speed at the
    // barrel): Newton must move to the uniform plug rate U = omega R_b^2 / s_b^2.
    const auto p = frictionless_screw(1.5);
    ScrewVelocityProblem vp;
    vp.params = p;
    const std::size_t nn = static_cast<std::size_t>((p.intervals_r + 1) * (p.intervals_zeta + 1));
    vp.pressure.assign(nn, 800.0);
    vp.pi.assign(nn, 700.0);
    const auto v = solve_screw_velocity(vp);
    EXPECT_GE(v.newton.iterations, 1);
    const double c = p.pitch / (2.0 * pi), Rb = p.barrel_radius;
    const double plug = p.omega * Rb * Rb / (Rb * Rb + c * c);
    for (const double U : v.U) EXPECT_NEAR(U, plug, 1e-10 * plug);
}

// Manufactured solution: independent smooth fields for U, w_r, w_eta, tau_r, tau_eta and sources
// that make them exact; the discrete solution must approach them at second order.
struct Manufactured {
    ScrewChannelParams p;
    double c, W, pref, ell2, eps;
    Manufactured() {
        p.flight = {0.3, WallSlip::slip_law, 0.63};
        p.shaft = {0.2, WallSlip::free, 0.0};
        p.barrel = {0.4, WallSlip::slip_law, 0.5};
        c = p.pitch / (2.0 * pi);
        W = p.pitch - p.flight_thickness;
        pref = p.flight_pressure;
        ell2 = std::pow(p.ell_over_dp * p.d_p, 2);
        eps = p.regularisation;
    }
    double rho(double r) const { return (r - p.shaft_radius) / (p.barrel_radius - p.shaft_radius); }
    double s(double r) const { return std::sqrt(r * r + c * c); }
    double U(double r, double z) const {
        return p.omega * (0.4 + 0.1 * std::sin(2.0 * rho(r) + 0.3) * std::cos(1.5 * z / W + 0.2));
    }
    double wr(double r, double z) const {
        return p.omega * (0.5 + 0.3 * std::cos(1.7 * rho(r)) * std::sin(z / W + 0.4));
    }
    double we(double r, double z) const {
        return p.omega * (0.2 + 0.25 * std::sin(1.3 * rho(r) + 0.1) * std::cos(2.0 * z / W));
    }
    double tr(double r, double z) const { return pref * (0.3 + 0.2 * std::cos(rho(r) + z / W)); }
    double te(double r, double z) const { return pref * (0.1 + 0.15 * std::sin(2.0 * rho(r) - z / W)); }
    double pressure(double, double z) const { return pref * (1.0 - 0.3 * z / W); }
    double pi_field(double r, double z) const { return 0.9 * pressure(r, z); }
    // Fourth-order central differences of an analytic function (independent of the solver's grid).
    static double d(const std::function<double(double)>& f, double x, double h) {
        return (-f(x + 2 * h) + 8 * f(x + h) - 8 * f(x - h) + f(x - 2 * h)) / (12 * h);
    }
    static double dd(const std::function<double(double)>& f, double x, double h) {
        return (-f(x + 2 * h) + 16 * f(x + h) - 30 * f(x) + 16 * f(x - h) - f(x - 2 * h)) / (12 * h * h);
    }
    double lap(double (Manufactured::*g)(double, double) const, double r, double z) const {
        const double hr = 1e-3 * (p.barrel_radius - p.shaft_radius), hz = 1e-3 * W;
        auto fr = [&](double x) { return (this->*g)(x, z); };
        auto fz = [&](double x) { return (this->*g)(r, x); };
        return dd(fr, r, hr) + d(fr, r, hr) / r + s(r) * s(r) / (r * r) * dd(fz, z, hz);
    }
    double source(ScrewEquation e, double r, double z) const {
        const double hr = 1e-4 * (p.barrel_radius - p.shaft_radius), hz = 1e-4 * W;
        const double tol = 1e-12;
        const bool shaft = std::abs(r - p.shaft_radius) < tol, barrel = std::abs(r - p.barrel_radius) < tol;
        const bool f0 = std::abs(z) < tol * W, fW = std::abs(z - W) < 1e-9 * W;
        const double ph = pressure(r, z);
        const double g = std::sqrt(wr(r, z) * wr(r, z) + we(r, z) * we(r, z) + std::pow(eps * p.omega, 2));
        switch (e) {
            case ScrewEquation::definition_r: return wr(r, z) - s(r) * d([&](double x) { return U(x, z); }, r, hr);
            case ScrewEquation::definition_eta:
                return we(r, z) - s(r) * s(r) / r * d([&](double x) { return U(r, x); }, z, hz);
            case ScrewEquation::constitutive_r:
                return g * tr(r, z) - ph * wr(r, z) + ell2 * pi_field(r, z) * lap(&Manufactured::wr, r, z);
            case ScrewEquation::constitutive_eta:
                return g * te(r, z) - ph * we(r, z) + ell2 * pi_field(r, z) * lap(&Manufactured::we, r, z);
            case ScrewEquation::balance:
                return d([&](double x) { return x * s(x) * tr(x, z); }, r, hr) / r +
                       s(r) * s(r) / r * d([&](double x) { return te(r, x); }, z, hz);
            case ScrewEquation::friction: {
                const double u = U(r, z), sg = u / std::sqrt(u * u + std::pow(eps * p.omega, 2));
                if (shaft) return tr(r, z) - p.shaft.mu_w / p.mu * ph * sg;
                if (barrel) {
                    const double vt = s(r) * u - p.omega * r * r / s(r), vn = p.omega * r * c / s(r);
                    return tr(r, z) + p.barrel.mu_w / p.mu * ph * vt / std::hypot(vt, vn);
                }
                return te(r, z) - (f0 ? 1.0 : -1.0) * p.flight.mu_w / p.mu * ph * sg;
            }
            case ScrewEquation::kinematic:
                if (shaft) return wr(r, z);  // free
                if (barrel)
                    return s(r) * U(r, z) - p.omega * r * r / s(r) + p.barrel.slip_coefficient * p.d_p * wr(r, z);
                return s(r) * U(r, z) - (f0 ? 1.0 : -1.0) * p.flight.slip_coefficient * p.d_p * we(r, z);
        }
        (void)fW;
        return 0.0;
    }
    double max_error(int N) const {
        ScrewVelocityProblem vp;
        vp.params = p;
        vp.params.intervals_r = N;
        vp.params.intervals_zeta = N;
        const double hr = (p.barrel_radius - p.shaft_radius) / N, hz = W / N;
        for (int i = 0; i <= N; ++i)
            for (int j = 0; j <= N; ++j) {
                vp.pressure.push_back(pressure(p.shaft_radius + i * hr, j * hz));
                vp.pi.push_back(pi_field(p.shaft_radius + i * hr, j * hz));
            }
        vp.source = [this](ScrewEquation e, double r, double z) { return source(e, r, z); };
        // Start near (not at) the manufactured fields: the test is about the discretisation.
        ScrewVelocityField start;
        for (int i = 0; i <= N; ++i)
            for (int j = 0; j <= N; ++j) {
                const double r = p.shaft_radius + i * hr, z = j * hz;
                start.U.push_back(1.05 * U(r, z));
                start.w_r.push_back(0.95 * wr(r, z));
                start.w_eta.push_back(1.05 * we(r, z));
                start.tau_r.push_back(0.9 * tr(r, z));
                start.tau_eta.push_back(1.1 * te(r, z));
            }
        const auto v = solve_screw_velocity(vp, start);
        double err = 0.0;
        for (int i = 0; i <= N; ++i)
            for (int j = 0; j <= N; ++j) {
                if ((i == 0 || i == N) && (j == 0 || j == N)) continue;  // corners are not unknowns
                err = std::max(err, std::abs(v.U[i * (N + 1) + j] - U(p.shaft_radius + i * hr, j * hz)) / p.omega);
            }
        return err;
    }
};

TEST(ScrewChannel, ManufacturedSolutionConvergesAtSecondOrder) {
    const Manufactured m;
    const double e1 = m.max_error(8), e2 = m.max_error(16), e3 = m.max_error(32);
    const double o1 = std::log2(e1 / e2), o2 = std::log2(e2 / e3);
    // Measured: errors 0.068, 0.0162, 0.0052 (and 0.0014 at N = 64), orders 2.07, 1.65 (1.88);
    // the largest error sits on the free-slip shaft.
    EXPECT_NEAR(o1, 2.0, 0.4) << e1 << ' ' << e2 << ' ' << e3;
    EXPECT_NEAR(o2, 2.0, 0.4) << e1 << ' ' << e2 << ' ' << e3;
    EXPECT_LT(e3, 1e-2);
}

TEST(ScrewChannel, FrictionalScrewIsGridIndependent) {
    ScrewChannelParams p;  // frictional flights, shaft and barrel, non-local phi
    double f[3], K[3], T[3];
    const int Ns[3] = {8, 16, 24};
    for (int k = 0; k < 3; ++k) {
        p.intervals_r = p.intervals_zeta = Ns[k];
        const auto s = solve_screw_channel(p);
        f[k] = s.feed_ratio;
        K[k] = s.decay_rate;
        T[k] = s.drive_torque_per_length;
    }
    // Successive differences shrink at least as fast as first order would (measured: 5.5 for
    // the feed ratio) and the finest change is small.
    EXPECT_LT(std::abs(f[2] - f[1]), 0.5 * std::abs(f[1] - f[0]));
    EXPECT_LT(std::abs(f[2] - f[1]), 1e-2 * f[2]);
    EXPECT_LT(std::abs(K[2] - K[1]), 5e-3 * K[2]);
    EXPECT_LT(std::abs(T[2] - T[1]), 1e-2 * T[2]);
    // Friction on the screw and shaft holds material back: below the plug value.
    EXPECT_LT(f[2], pi * 1.0 / (pi * pi + 1.0));
}

// The radial closure (docs/theory.md 5.2) adds nothing where the stresses vanish: plug flow and
// its Janssen decay stay exact.
TEST(ScrewChannel, RadialClosureKeepsPlugFlowExact) {
    for (const double x : {0.5, 1.0, pi, 6.0}) {
        auto p = frictionless_screw(x);
        p.pressure_closure = ScrewPressureClosure::radial;
        const auto s = solve_screw_channel(p);
        EXPECT_NEAR(s.feed_ratio, pi * x / (pi * pi + x * x), 1e-10) << "x = " << x;
        const double K = plug_decay_rate(p);
        EXPECT_NEAR(s.decay_rate, K, 1e-9 * K) << "x = " << x;
        for (std::size_t k = 0; k < s.pressure_field.size(); ++k)
            EXPECT_NEAR(s.pressure_field[k], s.mean_pressure[k % s.zeta.size()], 1e-9 * p.flight_pressure);
    }
}

// Frictional screw with the radial closure: between the rows next to shaft and barrel,
// ln p(r) follows the r balance dp/dr = 2 c tau_eta / s^2 (Cauchy's r equation for this flow,
// docs/theory.md 5.2) with tau_eta/p of the solution (tau_eta filtered (1/4, 1/2, 1/4) along zeta,
// as the closure integrates it; trapezoidal rule); P(zeta) is the r-weighted mean of p and
// P(0) the imposed flight pressure.
TEST(ScrewChannel, RadialClosureHoldsTheRadialBalance) {
    ScrewChannelParams p;  // frictional flights, shaft and barrel
    p.pressure_closure = ScrewPressureClosure::radial;
    p.intervals_r = p.intervals_zeta = 16;
    const auto s = solve_screw_channel(p);
    const int Nr = p.intervals_r, Nz = p.intervals_zeta;
    const double hr = (p.barrel_radius - p.shaft_radius) / Nr,
                 A = 0.5 * (std::pow(p.barrel_radius, 2) - std::pow(p.shaft_radius, 2));
    auto at = [&](const std::vector<double>& f, int i, int j) { return f[i * (Nz + 1) + j]; };
    double largest = 0.0;
    for (int j = 1; j < Nz; ++j) {
        auto f = [&](int i) {
            const double te = p.mu * (0.25 * at(s.velocity.tau_eta, i, j - 1) + 0.5 * at(s.velocity.tau_eta, i, j) +
                                      0.25 * at(s.velocity.tau_eta, i, j + 1));
            return 2.0 * s.c * te / (at(s.pressure_field, i, j) * (s.r[i] * s.r[i] + s.c * s.c));
        };
        double integral = 0.0;
        for (int i = 1; i < Nr - 1; ++i) integral += 0.5 * hr * (f(i) + f(i + 1));
        const double rise = std::log(at(s.pressure_field, Nr - 1, j) / at(s.pressure_field, 1, j));
        EXPECT_NEAR(rise, integral, 1e-6) << "zeta node " << j;
        largest = std::max(largest, std::abs(rise));
    }
    EXPECT_GT(largest, 0.1);  // the balance is not trivially met: p varies by > 10 % over r
    for (int j = 0; j <= Nz; ++j) {
        double m = 0.0;
        for (int i = 0; i <= Nr; ++i) m += (i == 0 || i == Nr ? 0.5 : 1.0) * hr * s.r[i] * at(s.pressure_field, i, j);
        EXPECT_NEAR(m / A, s.mean_pressure[j], 1e-9 * p.flight_pressure) << "zeta node " << j;
        EXPECT_NEAR(s.pressure[j], at(s.pressure_field, Nr, j), 1e-12 * p.flight_pressure);
    }
    EXPECT_NEAR(s.mean_pressure[0], p.flight_pressure, 1e-9 * p.flight_pressure);
}

// A thin annulus (H << R) with frictionless, free-slip flights: far from the flights (here
// everywhere, the solution is independent of zeta) the flow is plane shear along the helix.
// The plane-shear solver fixes the level by zero mean velocity relative to the walls; the screw
// by the barrel's friction, whose direction depends on the slip. Choosing mu_barrel so that the
// barrel's helical traction equals the stress the shaft's friction transmits through the gap
// (r s tau_r uniform) at the plane-shear slip makes the two problems the same up to curvature,
// which vanishes as H/R at a fixed helix angle.
double thin_annulus_difference(double R) {
    const double H = 0.01;
    PlaneShearParams ps;
    ps.height = H;
    ps.d_p = 0.001;
    ps.ell_over_dp = 10.0;
    ps.law = ScrewChannelParams{}.law;
    ps.phi_bottom = ps.phi_top = ps.phi_mean = 0.6;  // uniform phi: Pi = p_c
    ps.mu_w_over_mu = 0.7;
    ps.slip_coefficient = 0.63;
    ps.u_w = 0.05;
    ps.intervals = 32;
    const auto pl = solve_plane_shear(ps);

    ScrewChannelParams p;
    p.barrel_radius = R;
    p.shaft_radius = R - H;
    const double c = 0.1 * R;  // helix angle atan(0.1) at the barrel for every R
    p.pitch = 2.0 * pi * c;
    p.flight_thickness = 0.0;
    p.d_p = ps.d_p;
    p.ell_over_dp = ps.ell_over_dp;
    p.mu = 0.5;
    const double sb = std::hypot(R, c), ss = std::hypot(R - H, c);
    p.omega = 2.0 * ps.u_w * sb / (R * R);  // barrel helical speed 2 u_w
    p.flight = {0.0, WallSlip::free, 0.0};
    p.shaft = {0.7 * p.mu, WallSlip::slip_law, ps.slip_coefficient};
    const double vt = pl.slip_velocity_top, vn = p.omega * R * c / sb;
    p.barrel = {0.7 * p.mu * ((R - H) * ss) / (R * sb) * std::hypot(vt, vn) / vt, WallSlip::slip_law,
                ps.slip_coefficient};
    p.phi_model = ScrewPhiModel::local;
    p.intervals_r = ps.intervals;
    p.intervals_zeta = 4;
    const auto s = solve_screw_channel(p);
    double diff = 0.0;
    const int nz = p.intervals_zeta + 1;
    for (int i = 0; i <= p.intervals_r; ++i)
        for (int j = 1; j < p.intervals_zeta; ++j) {
            const double v = std::hypot(s.r[i], c) * s.velocity.U[i * nz + j];  // helical speed
            diff = std::max(diff, std::abs(v - ps.u_w - pl.u[i]) / ps.u_w);
        }
    return diff;
}

TEST(ScrewChannel, ThinWideChannelApproachesPlaneShear) {
    const double d1 = thin_annulus_difference(0.25), d2 = thin_annulus_difference(0.5), d3 = thin_annulus_difference(1.0);
    // First order in H/R: halving H/R halves the difference.
    EXPECT_NEAR(d1 / d2, 2.0, 0.3) << d1 << ' ' << d2 << ' ' << d3;
    EXPECT_NEAR(d2 / d3, 2.0, 0.3) << d1 << ' ' << d2 << ' ' << d3;
    EXPECT_LT(d3, 0.02);
}

TEST(ScrewChannel, RejectsImpossibleGeometry) {
    ScrewChannelParams p;
    p.shaft_radius = 0.03;
    EXPECT_THROW(solve_screw_channel(p), std::invalid_argument);
    p = ScrewChannelParams{};
    p.flight_thickness = 0.05;
    EXPECT_THROW(solve_screw_channel(p), std::invalid_argument);
}

TEST(ScrewChannel, CommandPrintsPlugValueWritesCsvAndRejectsBadKeys) {
    const std::string path = std::string(SCREWDEM_BINARY_DIR) + "/theory_screw.csv";
    std::ostringstream out, err;
    const int rc = run_theory_command("screw",
                                      {{"pitch", "0.08"},
                                       {"mu_flight", "0"},
                                       {"slip_flight", "free"},
                                       {"mu_shaft", "0"},
                                       {"slip_shaft", "free"},
                                       {"intervals_r", "6"},
                                       {"intervals_zeta", "6"}},
                                      path, out, err);
    ASSERT_EQ(rc, 0) << err.str();
    const std::string text = out.str();
    const auto at = text.find("\nfeed_ratio=");
    ASSERT_NE(at, std::string::npos) << text;
    const double x = 2.0;  // 0.08 / (2 * 0.02)
    EXPECT_NEAR(std::stod(text.substr(at + 12)), pi * x / (pi * pi + x * x), 1e-9);
    std::ifstream f(path);
    std::string header;
    std::getline(f, header);
    EXPECT_EQ(header.rfind("r[m],zeta[m],U=u^phi_rel_screw[1/s]", 0), 0u) << header;
    std::ostringstream o2, e2;
    EXPECT_EQ(run_theory_command("screw", {{"mu_flihgt", "0.2"}}, "", o2, e2), 2);
    EXPECT_NE(e2.str().find("did you mean 'mu_flight'"), std::string::npos) << e2.str();
    EXPECT_EQ(run_theory_command("screw", {{"slip_barrel", "sticky"}}, "", o2, e2), 2);
    EXPECT_EQ(run_theory_command("screw", {{"flight_thickness", "0.05"}}, "", o2, e2), 2);  // flights fill the channel
}

}  // namespace
}  // namespace screwdem::theory
