// Unsteady Couette flow of the non-local model (seed eqs. 4.2-4.5): the Newton Jacobian, exact
// discrete mass conservation (u_r = 0 at both walls), the wall dynamics implied by (4.5b,d),
// observed orders in time (backward Euler 1, BDF2 2) and space, and the long-time limit against
// the independent steady solver.
#include "screwdem/theory/nonlocal_couette_unsteady.hpp"
#include "screwdem/theory/theory_cli.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <tuple>

namespace screwdem::theory {
namespace {

// Small, fast configuration: the seed's cell and material with mu_base/mu = 0.5 (the seed's 3.76
// does not converge, see docs/theory.md) and a perturbed initial packing.
UnsteadyCouetteParams small_case(int N) {
    UnsteadyCouetteParams p;
    p.steady.intervals = N;
    p.steady.mu_base_over_mu = 0.5;
    p.phi_initial = perturbed_profile(p.steady, 0.01, 3);
    return p;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b, int ratio, double scale) {
    double d = 0.0;
    for (std::size_t j = 0; j < a.size(); ++j) d = std::max(d, std::abs(a[j] - b[ratio * j]) / scale);
    return d;
}

TEST(CouetteUnsteady, AnalyticJacobianMatchesFiniteDifferences) {
    for (auto op : {ShearOperator::printed, ShearOperator::tensor_laplacian}) {
        auto p = small_case(12);
        p.steady.shear_operator = op;
        EXPECT_LT(detail::couette_unsteady_jacobian_error(p), 1e-7);
    }
}

// u_r = 0 at both walls (4.5a,c): no flux through the walls, so the trapezoidal int phi r dr must
// stay at its initial value to the Newton tolerance, step after step, for both schemes.
TEST(CouetteUnsteady, MassConservedToSolverTolerance) {
    for (auto scheme : {TimeScheme::backward_euler, TimeScheme::bdf2}) {
        auto p = small_case(40);
        p.scheme = scheme;
        p.time_step = 0.02;
        p.end_time = 2.0;
        const auto s = solve_couette_unsteady(p);
        EXPECT_LT(s.max_relative_mass_drift, 1e-12);
        EXPECT_LT(s.max_newton_residual, 1e-10);
        // The mass must be the one of phi_0, and phi must actually have moved.
        EXPECT_NEAR(s.mass.front(),
                    p.steady.phi_mean * 0.5 * (p.steady.r_o * p.steady.r_o - p.steady.r_i * p.steady.r_i), 1e-14);
        EXPECT_GT(std::abs(s.phi_inner.back() - s.phi_inner.front()), 0.02);
    }
}

// (4.5d) u_r'(r_o) = 0 freezes phi(r_o); (4.5b) drives phi(r_i) towards phi_i monotonically here
// (phi_0(r_i) > phi_i); u_r vanishes at both walls and is positive inside (seed fig. 5b).
TEST(CouetteUnsteady, WallConditionsOfPhi) {
    auto p = small_case(40);
    p.time_step = 0.05;
    p.end_time = 3.0;
    p.output_times = {0.0, 0.5, 3.0};
    const auto s = solve_couette_unsteady(p);
    const double phi0_out = p.phi_initial.back();
    ASSERT_EQ(s.snapshots.size(), 3u);
    for (const auto& sn : s.snapshots) {
        EXPECT_NEAR(sn.phi.back(), phi0_out, 1e-13);
        EXPECT_NEAR(sn.u_r.front(), 0.0, 1e-15);
        EXPECT_NEAR(sn.u_r.back(), 0.0, 1e-15);
    }
    for (std::size_t i = 1; i < s.phi_inner.size(); ++i) EXPECT_LE(s.phi_inner[i], s.phi_inner[i - 1] + 1e-14);
    EXPECT_LT(std::abs(s.phi_inner.back() - p.steady.phi_inner), 0.01);
    const auto& early = s.snapshots[1];
    for (std::size_t j = 1; j + 1 < early.u_r.size() / 2; ++j) EXPECT_GT(early.u_r[j], 0.0);
}

// Richardson in time at fixed N: differences between the solutions with dt, dt/2, dt/4 halve
// (Euler) or quarter (BDF2). Measured at N = 16, t_hat = 0.8: Euler 0.85, 0.99 (dt = 0.04..0.01);
// BDF2 1.73, 1.82 (dt = 0.02..0.005; pre-asymptotic, the first step is backward Euler).
TEST(CouetteUnsteady, ObservedOrderInTime) {
    for (auto [scheme, order, dt0] :
         {std::tuple{TimeScheme::backward_euler, 1.0, 0.04}, std::tuple{TimeScheme::bdf2, 2.0, 0.02}}) {
        std::vector<std::vector<double>> phi;
        for (double dt : {dt0, dt0 / 2, dt0 / 4}) {
            auto p = small_case(16);
            p.scheme = scheme;
            p.time_step = dt;
            p.end_time = 0.8;
            p.output_times = {0.8};
            phi.push_back(solve_couette_unsteady(p).snapshots.back().phi);
        }
        const double e1 = max_diff(phi[0], phi[1], 1, 1.0), e2 = max_diff(phi[1], phi[2], 1, 1.0);
        EXPECT_NEAR(std::log2(e1 / e2), order, 0.3) << "e1 " << e1 << " e2 " << e2;
    }
}

// Richardson in space at a small fixed dt (BDF2): the discretisation is second order inside; the
// measured order is checked to lie near 2.
TEST(CouetteUnsteady, ObservedOrderInSpace) {
    std::vector<std::vector<double>> phi, u;
    for (int N : {20, 40, 80}) {
        auto p = small_case(N);
        p.time_step = 0.01;
        p.end_time = 0.5;
        p.output_times = {0.5};
        const auto s = solve_couette_unsteady(p);
        phi.push_back(s.snapshots.back().phi);
        u.push_back(s.snapshots.back().u_theta);
    }
    const double uw = small_case(20).steady.u_w;
    const double e1 = max_diff(phi[0], phi[1], 2, 1.0), e2 = max_diff(phi[1], phi[2], 2, 1.0);
    const double f1 = max_diff(u[0], u[1], 2, uw), f2 = max_diff(u[1], u[2], 2, uw);
    EXPECT_NEAR(std::log2(e1 / e2), 2.0, 0.4) << "e1 " << e1 << " e2 " << e2;
    EXPECT_NEAR(std::log2(f1 / f2), 2.0, 0.4) << "f1 " << f1 << " f2 " << f2;
}

// At a fixed point u_r = 0, so p = p_c is uniform, phi(r_i) = phi_i, phi(r_o) = phi_0(r_o) and the
// mass is that of phi_0: the discrete equations become those of solve_couette with
// phi_outer = phi_0(r_o), phi_mean = mean phi_0. Backward Euler with large steps (A-stable, same
// fixed point) must therefore land on the steady solver's solution. The difference decays from
// 0.04 to 8e-7 (t_hat = 256), 2.7e-8 (1024) and stalls at 2.5e-11 from t_hat = 4096 on (both
// solvers stop at residual 1e-12): the bound 1e-9 leaves a factor 40 above that floor.
TEST(CouetteUnsteady, LongTimeLimitIsSteadySolution) {
    auto p = small_case(40);
    p.scheme = TimeScheme::backward_euler;
    p.time_step = 16.0;
    p.end_time = 8192.0;
    p.output_times = {8192.0};
    const auto s = solve_couette_unsteady(p);
    const auto st = solve_couette(steady_limit_params(p));
    const auto& last = s.snapshots.back();
    EXPECT_LT(max_diff(last.phi, st.phi, 1, 1.0), 1e-9);
    EXPECT_LT(max_diff(last.u_theta, st.u, 1, p.steady.u_w), 1e-9);
    for (std::size_t j = 1; j + 1 < last.p_c.size(); ++j) EXPECT_NEAR(last.p_c[j], st.p_c, 1e-7 * st.p_c);
    EXPECT_LT(s.max_abs_u_r.back(), 1e-9 * p.steady.u_w);
    // and not trivially: the initial state is far from it
    EXPECT_GT(max_diff(p.phi_initial, st.phi, 1, 1.0), 0.03);
}

// Reversing the wall mirrors u_theta and sigma_rtheta; phi and u_r are unchanged.
TEST(CouetteUnsteady, ReversedWallMirrorsSolution) {
    auto p = small_case(20);
    p.time_step = 0.05;
    p.end_time = 0.5;
    p.output_times = {0.5};
    const auto a = solve_couette_unsteady(p).snapshots.back();
    p.steady.u_w = -p.steady.u_w;
    const auto b = solve_couette_unsteady(p).snapshots.back();
    for (std::size_t j = 0; j < a.phi.size(); ++j) {
        EXPECT_DOUBLE_EQ(a.phi[j], b.phi[j]);
        EXPECT_DOUBLE_EQ(a.u_r[j], b.u_r[j]);
        EXPECT_DOUBLE_EQ(a.u_theta[j], -b.u_theta[j]);
    }
}

TEST(CouetteUnsteady, RejectsBadInput) {
    auto p = small_case(20);
    p.phi_initial.resize(5);
    EXPECT_THROW(solve_couette_unsteady(p), std::invalid_argument);
    p = small_case(20);
    p.time_step = 0.0;
    EXPECT_THROW(solve_couette_unsteady(p), std::invalid_argument);
}

// The CLI front: key=value scalars, one CSV row per (snapshot, node), bad output_times rejected.
TEST(CouetteUnsteady, CommandLine) {
    const std::string path = std::string(SCREWDEM_BINARY_DIR) + "/theory_cli_couette_unsteady.csv";
    std::ostringstream out, err;
    const int rc = run_theory_command("couette-unsteady",
                                      {{"intervals", "16"},
                                       {"mu_base_over_mu", "0.5"},
                                       {"end_time", "0.2"},
                                       {"time_step", "0.05"},
                                       {"output_times", "0,0.1,0.2"},
                                       {"initial_amplitude", "0.01"}},
                                      path, out, err);
    ASSERT_EQ(rc, 0) << err.str();
    // 4 nominal steps; each halving of a step adds one.
    const std::string text = "\n" + out.str();
    auto value = [&](const std::string& key) {
        const auto at = text.find("\n" + key + "=");
        return at == std::string::npos ? -1.0 : std::stod(text.substr(at + key.size() + 2));
    };
    EXPECT_EQ(value("steps") - value("step_halvings"), 4.0) << out.str();
    EXPECT_NE(out.str().find("max_relative_mass_drift="), std::string::npos);
    std::ifstream f(path);
    std::string line;
    std::getline(f, line);
    EXPECT_EQ(line.rfind("t_hat[-],t[s],r[m]", 0), 0u) << line;
    int rows = 0;
    while (std::getline(f, line)) ++rows;
    EXPECT_EQ(rows, 3 * 17);
    std::ostringstream out2, err2;
    EXPECT_EQ(run_theory_command("couette-unsteady", {{"output_times", "0,abc"}}, "", out2, err2), 2);
    EXPECT_NE(err2.str().find("output_times"), std::string::npos) << err2.str();
}

}  // namespace
}  // namespace screwdem::theory
