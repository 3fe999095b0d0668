// Exact (un-meshed) screw and barrel: signed distances and inside tests against closed-form values
// and against an independent brute-force minimum over a dense sampling of the exact surface.
#include <gtest/gtest.h>

#include <cmath>

#include "screwdem/core/constants.hpp"
#include "screwdem/geometry/barrel.hpp"
#include "screwdem/geometry/screw.hpp"

using namespace screwdem;
using namespace screwdem::geometry;

namespace {

Vec3 at(double x, double rho, double phi) { return {x, rho * std::cos(phi), rho * std::sin(phi)}; }

/// Brute force: min distance from q to points of the exact boundary of the flight (both helicoid
/// faces, outer and inner rim) for θ in [th_lo, th_hi], sampled every 1e-3 rad and 4e-5 m: an upper
/// bound within ~1e-7 m of the true distance (sample spacing h gives an excess ≈ h²/(8d)).
double brute_flight_distance(const ScrewParams& p, const Vec3& q, double th_lo, double th_hi) {
    const double c = p.pitch / (2.0 * pi);  // constant pitch here
    const double t = p.flight_thickness;
    double best = 1e9;
    for (double th = std::max(0.0, th_lo); th <= std::min(th_hi, 2.0 * pi * p.turns); th += 1e-3) {
        const double x = p.x0 + p.flight_start + c * th;
        const double cs = std::cos(th), sn = std::sin(th);
        auto visit = [&](double xx, double r) { best = std::min(best, norm2(Vec3(xx, r * cs, r * sn) - q)); };
        for (double r = p.shaft_radius; r <= p.flight_radius + 1e-12; r += 4e-5) {
            visit(x - 0.5 * t, r);
            visit(x + 0.5 * t, r);
        }
        for (double a = -0.5 * t; a <= 0.5 * t + 1e-15; a += 4e-5) {
            visit(x + a, p.flight_radius);
            visit(x + a, p.shaft_radius);
        }
    }
    return std::sqrt(best);
}

}  // namespace

TEST(ExactScrew, ClosedFormDistances) {
    const ScrewParams p;
    const double L = p.shaft_length;
    // On the axis at mid-length: depth R_s below the shaft surface.
    EXPECT_NEAR(screw_signed_distance(p, {p.x0 + 0.5 * L, 0, 0}), -p.shaft_radius, 1e-15);
    EXPECT_TRUE(inside_screw(p, {p.x0 + 0.5 * L, 0, 0}));
    // Beyond the end cap on the axis: distance to the cap.
    EXPECT_NEAR(screw_signed_distance(p, {p.x0 + L + 0.01, 0, 0}), 0.01, 1e-15);
    // Radially outside the flight rim at mid-thickness: distance ρ - R_f.
    const double th = 2.0 * pi * 1.25;
    EXPECT_NEAR(screw_signed_distance(p, at(flight_centre_x(p, th), p.flight_radius + 0.003, th)), 0.003, 1e-9);
    // Inside the flight at mid-thickness, half-way up: inside, depth at most t/2.
    const Vec3 in = at(flight_centre_x(p, th), 0.5 * (p.shaft_radius + p.flight_radius), th);
    EXPECT_TRUE(inside_screw(p, in));
    EXPECT_LT(screw_signed_distance(p, in), 0.0);
    EXPECT_GE(screw_signed_distance(p, in), -0.5 * p.flight_thickness);
    // Just beyond a flight face (axially): outside.
    EXPECT_FALSE(inside_screw(p, in + Vec3(0.5 * p.flight_thickness + 1e-6, 0, 0)));
}

TEST(ExactScrew, DistanceMatchesBruteForceMinimum) {
    const ScrewParams p;
    // Points between the flight turns, at several radii and angles.
    for (double frac : {0.15, 0.35, 0.5}) {
        for (double rho : {0.009, 0.016, 0.023, 0.03}) {
            const double phi = 0.7 + 3.0 * frac;
            const double th = phi + 2.0 * pi;  // second turn
            const Vec3 q = at(flight_centre_x(p, th) + frac * p.pitch, rho, phi);
            const double d = flight_signed_distance(p, q);
            const double b = brute_flight_distance(p, q, th - 2.0, th + 2.0 * pi + 2.0);
            EXPECT_GT(d, 0.0);
            EXPECT_LE(d, b + 1e-12) << "exact distance cannot exceed a sampled upper bound";
            EXPECT_NEAR(d, b, 2e-6) << "rho " << rho << " frac " << frac;
        }
    }
}

TEST(ExactBarrel, SignedDistancePositiveOnParticleSide) {
    BarrelParams b;
    const double R = b.radius, L = b.length;
    EXPECT_NEAR(barrel_signed_distance(b, {0.5 * L, 0, 0}), R, 1e-15);       // nearest: the cylinder
    EXPECT_NEAR(barrel_signed_distance(b, {0.002, 0.01, 0}), 0.002, 1e-15);  // nearest: inlet cap
    EXPECT_NEAR(barrel_signed_distance(b, {0.5 * L, 0, R + 0.004}), -0.004, 1e-15);
    EXPECT_NEAR(barrel_signed_distance(b, {L + 0.003, 0, R + 0.004}), -0.005, 1e-15);  // corner: 3-4-5
    EXPECT_TRUE(inside_barrel(b, {0.5 * L, 0.0, R - 0.003}, 0.002));
    EXPECT_FALSE(inside_barrel(b, {0.5 * L, 0.0, R - 0.001}, 0.002));
    b.closed_end = false;  // open outlet: the cylinder continues, no cap
    EXPECT_NEAR(barrel_signed_distance(b, {L + 1.0, 0, 0}), R, 1e-15);
}
