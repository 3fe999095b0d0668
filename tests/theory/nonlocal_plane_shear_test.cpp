// Steady plane shear of the non-local model: symmetry, closed form for uniform phi and its
// second-order convergence.
#include "screwdem/theory/nonlocal_plane_shear.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace screwdem::theory {
namespace {

TEST(PlaneShear, SymmetricWallsGiveSymmetricProfiles) {
    PlaneShearParams p;  // phi_bottom = phi_top = 0.70, walls at -u_w and +u_w
    p.mu_w_over_mu = 0.8;
    const auto s = solve_plane_shear(p);
    const int N = p.intervals;
    for (int j = 0; j <= N; ++j) {
        EXPECT_NEAR(s.phi[j], s.phi[N - j], 1e-12);
        EXPECT_NEAR(s.u[j] / p.u_w, -s.u[N - j] / p.u_w, 1e-12);
    }
    EXPECT_NEAR(s.slip_velocity_bottom, s.slip_velocity_top, 1e-12 * p.u_w);
    EXPECT_GT(s.slip_velocity_top, 0.0);  // the material lags the wall
    // Dilation at the walls: the mean constraint pushes the bulk above the mean.
    EXPECT_GT(s.phi[N / 2], p.phi_mean);
    EXPECT_LT(s.newton_u.residual_norm, 1e-10);
    EXPECT_LT(s.newton_phi.residual_norm, 1e-10);
    EXPECT_NEAR(s.mean_phi, p.phi_mean, 1e-12);
}

TEST(PlaneShear, AsymmetricWallsBreakSymmetry) {
    PlaneShearParams p;
    p.phi_top = 0.74;
    const auto s = solve_plane_shear(p);
    double asym = 0.0;
    for (int j = 0; j <= p.intervals; ++j) asym = std::max(asym, std::abs(s.u[j] + s.u[p.intervals - j]) / p.u_w);
    EXPECT_GT(asym, 1e-6);
}

// Uniform phi: w = u' obeys l^2 Pi w'' = p_c (1 - mu_w/mu) w, so w = A cosh(k (y - H/2)),
// u = (A/k) sinh(k (y - H/2)), slip u_w - u(H) = K d_p w(H) gives A.
TEST(PlaneShear, UniformPhiClosedFormSecondOrder) {
    PlaneShearParams p;
    p.phi_bottom = p.phi_top = p.phi_mean = 0.75;
    p.mu_w_over_mu = 0.5;
    p.ell_over_dp = 5.0;
    const double l = p.ell_over_dp * p.d_p, H = p.height;
    const double k = std::sqrt(1.0 - p.mu_w_over_mu) / l;
    const double A = p.u_w / (std::sinh(0.5 * k * H) / k + p.slip_coefficient * p.d_p * std::cosh(0.5 * k * H));
    double e[3];
    for (int m = 0; m < 3; ++m) {
        p.intervals = 50 << m;
        const auto s = solve_plane_shear(p);
        e[m] = 0.0;
        for (std::size_t j = 0; j < s.y.size(); ++j)
            e[m] = std::max(e[m], std::abs(s.u[j] - A / k * std::sinh(k * (s.y[j] - 0.5 * H))) / p.u_w);
    }
    EXPECT_LT(e[2], 1e-3);
    EXPECT_NEAR(std::log2(e[0] / e[1]), 2.0, 0.2);
    EXPECT_NEAR(std::log2(e[1] / e[2]), 2.0, 0.2);
}

TEST(PlaneShear, PressureClosureGivesImposedPressure) {
    PlaneShearParams p;
    p.closure = PhiClosure::critical_pressure;
    p.critical_pressure = 20.0;
    const auto s = solve_plane_shear(p);
    EXPECT_NEAR(s.p_c, 20.0, 1e-10);
    EXPECT_NEAR(s.sigma_xy_over_mu, p.mu_w_over_mu * 20.0, 1e-10);
}

}  // namespace
}  // namespace screwdem::theory
