// Steady phi of the non-local model: closed forms (uniform phi; modified-Bessel and cosh profiles
// for a linear Pi), second-order convergence, the mean constraint, and closure consistency.
#include "screwdem/theory/packing_fraction.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>

namespace screwdem::theory {
namespace {

TEST(CriticalState, DerivativesMatchFiniteDifferences) {
    const CriticalStateLaw law;
    for (double phi : {0.66, 0.70, 0.76, 0.80}) {
        const double h = 1e-6;
        const double d1 = (critical_pressure(law, phi + h) - critical_pressure(law, phi - h)) / (2 * h);
        const double d2 = (critical_pressure_d1(law, phi + h) - critical_pressure_d1(law, phi - h)) / (2 * h);
        EXPECT_NEAR(critical_pressure_d1(law, phi) / d1, 1.0, 1e-7);
        EXPECT_NEAR(critical_pressure_d2(law, phi) / d2, 1.0, 1e-7);
        EXPECT_NEAR(critical_packing_fraction(law, critical_pressure(law, phi)), phi, 1e-12);
    }
    // Seed eq. (4.1) by hand at phi = 0.76: 30 * 0.11^2 / 0.06 Pa.
    EXPECT_NEAR(critical_pressure(law, 0.76), 30.0 * 0.0121 / 0.06, 1e-12);
    EXPECT_EQ(critical_pressure(law, 0.60), 0.0);
}

TEST(PackingFraction, UniformWhenWallsEqualMean) {
    for (auto geom : {Geometry::cylindrical, Geometry::planar}) {
        PackingFractionProblem pb;
        pb.geometry = geom;
        if (geom == Geometry::planar) {
            pb.x_begin = 0.0;
            pb.x_end = 0.3;
        }
        pb.phi_begin = pb.phi_end = pb.phi_mean = 0.76;
        const auto s = solve_packing_fraction(pb);
        for (double p : s.phi) EXPECT_NEAR(p, 0.76, 1e-12);
        EXPECT_NEAR(s.p_c / critical_pressure(pb.law, 0.76), 1.0, 1e-12);
        EXPECT_LT(s.newton.residual_norm, 1e-10);
    }
}

TEST(PackingFraction, MeanConstraintHeldToRounding) {
    PackingFractionProblem pb;  // seed defaults: 0.70, 0.77, mean 0.76
    for (int N : {100, 400}) {
        pb.intervals = N;
        const auto s = solve_packing_fraction(pb);
        // Independent check of the area-weighted mean: Simpson's rule is not the solver's rule,
        // so compare the trapezoid (exact weight, the discrete closure) to rounding only.
        EXPECT_NEAR(s.mean_phi, 0.76, 1e-12);
        EXPECT_LT(s.newton.residual_norm, 1e-10);
        EXPECT_GT(s.newton.iterations, 0);
        EXPECT_DOUBLE_EQ(s.phi.front(), 0.70);
        EXPECT_DOUBLE_EQ(s.phi.back(), 0.77);
    }
}

// Linear Pi (n1 = 1, n2 = 0): phi - l^2 lap(phi) = const. Cylindrical: phi = A + B I0(r/l) +
// D K0(r/l); planar: phi = A + B cosh(y/l) + D sinh(y/l). A, B, D from the two wall values and the
// exact mean (int r I0 = l r I1, int r K0 = -l r K1).
struct Exact {
    double A, B, D;
    bool cyl;
    double l;
    double operator()(double x) const {
        return cyl ? A + B * std::cyl_bessel_i(0.0, x / l) + D * std::cyl_bessel_k(0.0, x / l)
                   : A + B * std::cosh(x / l) + D * std::sinh(x / l);
    }
};

Exact exact_linear(const PackingFractionProblem& pb) {
    const bool cyl = pb.geometry == Geometry::cylindrical;
    const double l = pb.ell, a = pb.x_begin, b = pb.x_end;
    auto f1 = [&](double x) { return cyl ? std::cyl_bessel_i(0.0, x / l) : std::cosh(x / l); };
    auto f2 = [&](double x) { return cyl ? std::cyl_bessel_k(0.0, x / l) : std::sinh(x / l); };
    // Antiderivatives of weight * f.
    auto F1 = [&](double x) { return cyl ? l * x * std::cyl_bessel_i(1.0, x / l) : l * std::sinh(x / l); };
    auto F2 = [&](double x) { return cyl ? -l * x * std::cyl_bessel_k(1.0, x / l) : l * std::cosh(x / l); };
    const double W = cyl ? 0.5 * (b * b - a * a) : b - a;
    Eigen::Matrix3d M;
    M << 1, f1(a), f2(a), 1, f1(b), f2(b), 1, (F1(b) - F1(a)) / W, (F2(b) - F2(a)) / W;
    const Eigen::Vector3d c = M.lu().solve(Eigen::Vector3d(pb.phi_begin, pb.phi_end, pb.phi_mean));
    return {c[0], c[1], c[2], cyl, l};
}

double max_error(const PackingFractionProblem& pb, const Exact& ex) {
    const auto s = solve_packing_fraction(pb);
    double e = 0.0;
    for (std::size_t j = 0; j < s.x.size(); ++j) e = std::max(e, std::abs(s.phi[j] - ex(s.x[j])));
    return e;
}

TEST(PackingFraction, SecondOrderAgainstClosedForm) {
    for (auto geom : {Geometry::cylindrical, Geometry::planar}) {
        PackingFractionProblem pb;
        pb.geometry = geom;
        pb.law.n1 = 1.0;
        pb.law.n2 = 0.0;
        pb.ell = 0.03;  // curved profile across the 0.11 m gap
        if (geom == Geometry::planar) {
            pb.x_begin = 0.0;
            pb.x_end = 0.11;
        }
        const Exact ex = exact_linear(pb);
        double e[3];
        for (int k = 0; k < 3; ++k) {
            pb.intervals = 40 << k;
            e[k] = max_error(pb, ex);
        }
        EXPECT_NEAR(std::log2(e[0] / e[1]), 2.0, 0.2);
        EXPECT_NEAR(std::log2(e[1] / e[2]), 2.0, 0.2);
        // p_c of the linear law is alpha (A - phi_min).
        pb.intervals = 400;
        const auto s = solve_packing_fraction(pb);
        EXPECT_NEAR(s.p_c / (pb.law.alpha * (ex.A - pb.law.phi_min)), 1.0, 1e-4);
    }
}

TEST(PackingFraction, PressureClosureReproducesMeanClosure) {
    PackingFractionProblem pb;
    const auto a = solve_packing_fraction(pb);
    pb.closure = PhiClosure::critical_pressure;
    pb.critical_pressure = a.p_c;
    const auto b = solve_packing_fraction(pb);
    for (std::size_t j = 0; j < a.phi.size(); ++j) EXPECT_NEAR(a.phi[j], b.phi[j], 1e-10);
    EXPECT_NEAR(b.mean_phi, 0.76, 1e-10);
}

TEST(PackingFraction, RejectsOutOfRangeInput) {
    PackingFractionProblem pb;
    pb.phi_begin = 0.60;  // below phi_min
    EXPECT_THROW(solve_packing_fraction(pb), std::invalid_argument);
}

}  // namespace
}  // namespace screwdem::theory
