// The 1-D kernels: normalisation on the support and the closed-form antiderivatives F and H,
// checked against numerical integration of W (independent of the closed forms).
#include "screwdem/cg/kernel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace screwdem::cg {
namespace {

// Composite Simpson rule on [a, b] with n (even) intervals.
template <class F>
double simpson(F f, double a, double b, int n) {
    const double h = (b - a) / n;
    double s = f(a) + f(b);
    for (int i = 1; i < n; ++i) s += f(a + i * h) * (i % 2 ? 4.0 : 2.0);
    return s * h / 3.0;
}

// W evaluated with the closed support: the cut Gaussian jumps at ±3w, and Simpson needs the
// one-sided limit at the end points.
double closed(const Kernel1D& k, double x) {
    const double c = k.cutoff() * (1.0 - 1e-15);
    return k.density(std::clamp(x, -c, c));
}

class KernelTest : public ::testing::TestWithParam<KernelType> {};

TEST_P(KernelTest, IsNormalisedExactlyOnItsSupport) {
    const Kernel1D k{GetParam(), 2.5e-4};
    const double c = k.cutoff();
    EXPECT_NEAR(simpson([&](double x) { return closed(k, x); }, -c, c, 20000), 1.0, 1e-12);
    EXPECT_EQ(k.density(1.0001 * c), 0.0);
    EXPECT_EQ(k.cdf(-c), 0.0);
    EXPECT_EQ(k.cdf(c), 1.0);
}

TEST_P(KernelTest, CdfIsTheIntegralOfTheDensity) {
    const Kernel1D k{GetParam(), 1.0};
    const double c = k.cutoff();
    for (double x = -c; x <= c; x += 0.37 * c)
        EXPECT_NEAR(k.cdf(x), simpson([&](double t) { return closed(k, t); }, -c, x, 4000), 1e-12) << x;
    for (double x = 0.1; x < c; x += 0.3) EXPECT_NEAR(k.cdf(x) + k.cdf(-x), 1.0, 1e-14);
}

TEST_P(KernelTest, CdfIntegralIsTheIntegralOfTheCdf) {
    const Kernel1D k{GetParam(), 0.5};
    const double c = k.cutoff();
    for (double x = -c; x <= 2.0 * c; x += 0.29 * c)
        // F has a kink at +c: integrate up to it and add the part where F = 1.
        EXPECT_NEAR(k.cdf_integral(x),
                    simpson([&](double t) { return k.cdf(t); }, -c, std::min(x, c), 4000) + std::max(0.0, x - c), 1e-11)
            << x;
    EXPECT_EQ(k.cdf_integral(-1.5 * c), 0.0);
    EXPECT_DOUBLE_EQ(k.cdf_integral(3.0 * c), 3.0 * c);  // H(x) = x beyond the support (W even)
}

TEST(Kernel, VariancesMatchTheirClosedForms) {
    // Lucy: ∫x²W = 2c²/21; Gaussian cut at 3w: w²(1 - 6φ(3)/erf(3/√2)) (truncated normal).
    const Kernel1D lucy{KernelType::lucy, 1.0}, gauss{KernelType::gaussian, 1.0};
    EXPECT_NEAR(simpson([&](double x) { return x * x * closed(lucy, x); }, -1, 1, 4000), 2.0 / 21.0, 1e-12);
    const double phi3 = std::exp(-4.5) / std::sqrt(2.0 * M_PI);
    EXPECT_NEAR(simpson([&](double x) { return x * x * closed(gauss, x); }, -3, 3, 4000),
                1.0 - 6.0 * phi3 / std::erf(3.0 / std::sqrt(2.0)), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Shapes, KernelTest, ::testing::Values(KernelType::gaussian, KernelType::lucy),
                         [](const auto& info) { return std::string(kernel_name(info.param)); });

}  // namespace
}  // namespace screwdem::cg
