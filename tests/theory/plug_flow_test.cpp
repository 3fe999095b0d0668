// Plug flow in a screw feeder: kinematic and force-balance identities, the optimum x = pi, and the
// open area against a direct geometric integration over the flight helicoid.
#include "screwdem/theory/plug_flow.hpp"

#include "screwdem/core/constants.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace screwdem::theory {
namespace {

// For x in a wide range: the plug advances one lead per relative revolution (no penetration of
// the flight), and its lab velocity at the barrel is normal to the helix there (the frictionless
// flight pushes only along its normal, so the barrel friction, antiparallel to the lab velocity,
// must point along that normal). Both follow from geometry, not from the formula under test.
TEST(PlugFlow, KinematicAndForceBalanceIdentities) {
    const double Rb = 0.02, omega = 3.0;
    for (double x = 0.05; x < 20.0; x *= 1.3) {
        const double p = 2.0 * x * Rb;
        const double vz = omega * Rb * plug_axial_velocity_ratio(x);
        const double Om = omega * plug_angular_velocity_ratio(x);
        // (1) relative velocity ((Om - omega) Rb, vz) parallel to the helix tangent (2 pi Rb, -p).
        EXPECT_NEAR((Om - omega) * Rb * (-p) - vz * 2.0 * pi * Rb, 0.0, 1e-12 * omega * Rb * Rb);
        // (2) lab velocity (Om Rb, vz) perpendicular to the tangent.
        EXPECT_NEAR(Om * Rb * 2.0 * pi * Rb - vz * p, 0.0, 1e-12 * omega * Rb * Rb);
        // Helix-angle form: v_z = omega Rb sin(theta) cos(theta), tan(theta) = p/(2 pi Rb).
        const double th = std::atan(p / (2.0 * pi * Rb));
        EXPECT_NEAR(vz, omega * Rb * std::sin(th) * std::cos(th), 1e-14);
        EXPECT_NEAR(Om, omega * std::sin(th) * std::sin(th), 1e-14);
    }
}

TEST(PlugFlow, AxialVelocityMaximumAtXEqualsPi) {
    // Golden-section search on the ratio, independent of optimum_x_axial_velocity().
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = 0.1, b = 30.0;
    while (b - a > 1e-12) {
        const double x1 = b - g * (b - a), x2 = a + g * (b - a);
        if (plug_axial_velocity_ratio(x1) < plug_axial_velocity_ratio(x2)) a = x1;
        else b = x2;
    }
    EXPECT_NEAR(0.5 * (a + b), pi, 1e-6);
    EXPECT_DOUBLE_EQ(optimum_x_axial_velocity(), pi);
    EXPECT_NEAR(plug_axial_velocity_ratio(pi), 0.5, 1e-15);  // sin 45 cos 45
}

// Axial half-width of the flight at radius r, from the exact Euclidean distance to the helicoid
// mid-surface z = c theta: a point (r, 0, z0) is inside when min_theta d <= e/2, with
// d^2 = r^2 sin^2 theta + (z0 - c theta)^2 after minimising over the radial coordinate.
double exact_half_width(double r, double c, double e) {
    auto dist = [&](double z0) {
        double th = z0 * c / (r * r + c * c);
        for (int it = 0; it < 50; ++it) {  // Newton on d(d^2)/dtheta = 0
            const double f1 = r * r * std::sin(2.0 * th) - 2.0 * c * (z0 - c * th);
            const double f2 = 2.0 * r * r * std::cos(2.0 * th) + 2.0 * c * c;
            th -= f1 / f2;
        }
        const double s = std::sin(th);
        return std::sqrt(r * r * s * s + (z0 - c * th) * (z0 - c * th));
    };
    double lo = 0.0, hi = 4.0 * e * std::sqrt(r * r + c * c) / r;
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (dist(mid) < 0.5 * e ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

TEST(PlugFlow, OpenAreaMatchesGeometricIntegration) {
    ScrewGeometry s;
    s.barrel_radius = 0.02;
    s.shaft_radius = 0.006;
    s.pitch = 0.04;
    s.flight_thickness = 1e-4;  // thin flight: formula exact to O((e/R_s)^2)
    s.starts = 2;
    const double c = s.pitch / (2.0 * pi);
    // Simpson over r of 2 pi r (1 - n 2 z*(r) / p).
    const int M = 400;
    const double h = (s.barrel_radius - s.shaft_radius) / M;
    double blocked = 0.0;
    for (int i = 0; i <= M; ++i) {
        const double r = s.shaft_radius + i * h;
        const double wgt = (i == 0 || i == M) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        blocked += wgt * 2.0 * pi * r * s.starts * 2.0 * exact_half_width(r, c, s.flight_thickness) / s.pitch;
    }
    blocked *= h / 3.0;
    const double annulus = pi * (s.barrel_radius * s.barrel_radius - s.shaft_radius * s.shaft_radius);
    const double formula_blocked = annulus - open_area(s);
    const double eps = s.flight_thickness / s.shaft_radius;
    EXPECT_NEAR(formula_blocked / blocked, 1.0, 3.0 * eps * eps);
    EXPECT_GT(formula_blocked, 0.0);
}

TEST(PlugFlow, FeedRatesAndOptimumWithFlights) {
    PlugFlowParams P;
    P.screw.pitch = 2.0 * pi * P.screw.barrel_radius;  // x = pi
    const auto r = plug_flow(P);
    EXPECT_NEAR(r.x, pi, 1e-14);
    EXPECT_NEAR(r.axial_velocity, 0.5 * P.omega * P.screw.barrel_radius, 1e-15);
    EXPECT_NEAR(r.volumetric_feed_rate, r.axial_velocity * r.open_area, 1e-18);
    EXPECT_NEAR(r.mass_feed_rate, P.rho_p * P.phi * r.volumetric_feed_rate, 1e-15);
    // Without flights the feed-rate optimum is the velocity optimum; thicker flights block more of
    // the channel at small pitch, so the optimum moves to larger x.
    PlugFlowParams thin = P;
    thin.screw.flight_thickness = 0.0;
    EXPECT_NEAR(optimum_x_feed_rate(thin), pi, 1e-6);
    EXPECT_GT(optimum_x_feed_rate(P), pi);
}

TEST(PlugFlow, RejectsBlockedChannel) {
    PlugFlowParams P;
    P.screw.flight_thickness = 0.05;
    EXPECT_THROW(plug_flow(P), std::invalid_argument);
}

}  // namespace
}  // namespace screwdem::theory
