/// \file
/// Exact (un-meshed) screw: signed distance and inside test of shaft ∪ helical flights.
///
/// The flight of start s is the union over θ ∈ [0, θ_max] of the planar rectangles
///   S(θ) = { (x_c(θ) + a, r cos ψ, r sin ψ) : a ∈ [-t/2, t/2], r ∈ [R_s, R_f] },  ψ = θ + phase + 2πs/n,
/// so dist(x, flight) = min_θ dist(x, S(θ)), and for a point at (x, ρ, φ) the squared distance to
/// S(θ) separates into the axial and the in-plane part:
///   d²(θ) = (x - clamp(x, x_c - t/2, x_c + t/2))² + ρ² + r_c² - 2 ρ r_c cos(φ - ψ),
///   r_c = clamp(ρ cos(φ - ψ), R_s, R_f)
/// (same construction as dist_to_flight_mid in the LIGGGHTS reference make_screw_stl.py). The 1-D
/// minimum over θ is found by sampling every 5° in the window where the axial gap can still beat
/// the best distance, then golden-section refinement of each sampled local minimum.

#include <algorithm>
#include <cmath>
#include <limits>

#include "screwdem/core/constants.hpp"
#include "screwdem/geometry/screw.hpp"

namespace screwdem::geometry {
namespace {

struct Cyl {
    double x, rho, phi;
};
Cyl to_cyl(const Vec3& v) { return {v.x, std::hypot(v.y, v.z), std::atan2(v.z, v.y)}; }

/// Squared distance from c to the rectangle of start s at θ, axial offsets [a_lo, a_hi] from x_c.
double d2_rect(const ScrewParams& p, int s, const Cyl& c, double th, double a_lo, double a_hi) {
    const double xc = flight_centre_x(p, th);
    const double dx = c.x - std::clamp(c.x, xc + a_lo, xc + a_hi);
    const double cs = std::cos(c.phi - (th + p.phase + 2.0 * pi * s / p.starts));
    const double rc = std::clamp(c.rho * cs, p.shaft_radius, p.flight_radius);
    return dx * dx + std::max(0.0, c.rho * c.rho + rc * rc - 2.0 * c.rho * rc * cs);
}

/// θ ∈ [0, θ_max] with x_c(θ) = X, clamped (x_c is increasing); bisection.
double theta_at_x(const ScrewParams& p, double X) {
    double lo = 0.0, hi = 2.0 * pi * p.turns;
    if (X <= flight_centre_x(p, lo)) return lo;
    if (X >= flight_centre_x(p, hi)) return hi;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (flight_centre_x(p, mid) < X ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

/// min_θ d2_rect over one start (see file comment), given an upper bound `best2` on the result.
double min_d2(const ScrewParams& p, int s, const Cyl& c, double a_lo, double a_hi, double best2) {
    const double th_max = 2.0 * pi * p.turns;
    // Nearest branch: ψ(θ) = φ with x_c(θ) closest to x gives an upper bound.
    const double th_off = p.phase + 2.0 * pi * s / p.starts;
    const double th_x = theta_at_x(p, c.x);
    const double k = std::round((th_x - (c.phi - th_off)) / (2.0 * pi));
    const double th_b = std::clamp(c.phi - th_off + 2.0 * pi * k, 0.0, th_max);
    best2 = std::min({best2, d2_rect(p, s, c, th_b, a_lo, a_hi), d2_rect(p, s, c, 0.0, a_lo, a_hi),
                      d2_rect(p, s, c, th_max, a_lo, a_hi)});
    // Window: only θ with |x - x_c(θ)| <= max(|a|) + best can improve (d ≥ axial gap).
    const double reach = std::max(std::abs(a_lo), std::abs(a_hi)) + std::sqrt(best2);
    const double lo = theta_at_x(p, c.x - reach), hi = theta_at_x(p, c.x + reach);
    const int n = std::max(2, static_cast<int>(std::ceil((hi - lo) / (2.0 * pi / 72.0))));
    const double h = (hi - lo) / n;
    std::vector<double> f(n + 1);
    for (int i = 0; i <= n; ++i) f[i] = d2_rect(p, s, c, lo + i * h, a_lo, a_hi);
    for (int i = 0; i <= n; ++i) {
        best2 = std::min(best2, f[i]);
        const bool local_min = (i == 0 || f[i] <= f[i - 1]) && (i == n || f[i] <= f[i + 1]);
        if (!local_min) continue;
        double ga = lo + std::max(0, i - 1) * h, gb = lo + std::min(n, i + 1) * h;
        const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
        double m1 = gb - gr * (gb - ga), m2 = ga + gr * (gb - ga);
        double f1 = d2_rect(p, s, c, m1, a_lo, a_hi), f2 = d2_rect(p, s, c, m2, a_lo, a_hi);
        for (int it = 0; it < 45; ++it) {
            if (f1 < f2) {
                gb = m2;
                m2 = m1;
                f2 = f1;
                m1 = gb - gr * (gb - ga);
                f1 = d2_rect(p, s, c, m1, a_lo, a_hi);
            } else {
                ga = m1;
                m1 = m2;
                f1 = f2;
                m2 = ga + gr * (gb - ga);
                f2 = d2_rect(p, s, c, m2, a_lo, a_hi);
            }
        }
        best2 = std::min({best2, f1, f2});
    }
    return best2;
}

bool inside_flight(const ScrewParams& p, const Cyl& c) {
    if (c.rho < p.shaft_radius || c.rho > p.flight_radius) return false;
    const double th_max = 2.0 * pi * p.turns, ht = 0.5 * p.flight_thickness;
    for (int s = 0; s < p.starts; ++s) {
        const double th0 = c.phi - p.phase - 2.0 * pi * s / p.starts;
        const int k_lo = static_cast<int>(std::ceil(-th0 / (2.0 * pi))) - 1;
        const int k_hi = static_cast<int>(std::floor((th_max - th0) / (2.0 * pi))) + 1;
        for (int k = k_lo; k <= k_hi; ++k) {
            const double th = th0 + 2.0 * pi * k;
            if (th < 0.0 || th > th_max) continue;
            if (std::abs(c.x - flight_centre_x(p, th)) <= ht) return true;
        }
    }
    return false;
}

}  // namespace

double shaft_signed_distance(const ScrewParams& p, const Vec3& v) {
    // Capped cylinder: exact SDF from the radial and axial excesses.
    const double dr = std::hypot(v.y, v.z) - p.shaft_radius;
    const double dx = std::abs(v.x - (p.x0 + 0.5 * p.shaft_length)) - 0.5 * p.shaft_length;
    return std::hypot(std::max(dr, 0.0), std::max(dx, 0.0)) + std::min(std::max(dr, dx), 0.0);
}

double flight_signed_distance(const ScrewParams& p, const Vec3& v) {
    const Cyl c = to_cyl(v);
    const double ht = 0.5 * p.flight_thickness;
    const double inf = std::numeric_limits<double>::infinity();
    if (!inside_flight(p, c)) {
        double best2 = inf;
        for (int s = 0; s < p.starts; ++s) best2 = std::min(best2, min_d2(p, s, c, -ht, ht, best2));
        return std::sqrt(best2);
    }
    // Inside: the boundary is the two helicoid faces, the rims and the two end faces; each term is
    // the distance to a superset of that piece, so the minimum is a lower bound of the depth.
    double depth2 = std::min(std::pow(p.flight_radius - c.rho, 2), std::pow(c.rho - p.shaft_radius, 2));
    const double th_max = 2.0 * pi * p.turns;
    for (int s = 0; s < p.starts; ++s) {
        depth2 = std::min(depth2, min_d2(p, s, c, ht, ht, depth2));
        depth2 = std::min(depth2, min_d2(p, s, c, -ht, -ht, depth2));
        depth2 = std::min({depth2, d2_rect(p, s, c, 0.0, -ht, ht), d2_rect(p, s, c, th_max, -ht, ht)});
    }
    // d2_rect(θ = 0 or θ_max) measures to the end face's plane rectangle only if the point projects
    // off it; for a point inside, the in-plane term is its distance to that plane, as needed.
    return -std::sqrt(depth2);
}

double screw_signed_distance(const ScrewParams& p, const Vec3& v) {
    return std::min(shaft_signed_distance(p, v), flight_signed_distance(p, v));
}

bool inside_screw(const ScrewParams& p, const Vec3& v) {
    return shaft_signed_distance(p, v) < 0.0 || inside_flight(p, to_cyl(v));
}

}  // namespace screwdem::geometry
