#include "screwdem/scene/size_moments.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "screwdem/core/constants.hpp"

namespace screwdem::scene {

namespace {

/// Composite Simpson rule on [a, b] with n (even) intervals.
double simpson(const std::function<double(double)>& f, double a, double b, int n = 2000) {
    const double h = (b - a) / n;
    double s = f(a) + f(b);
    for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
    return s * h / 3.0;
}

}  // namespace

double mean_particle_volume(const SizeDistribution& d) {
    using K = SizeDistribution::Kind;
    const double c = 4.0 / 3.0 * pi;
    switch (d.kind) {
        case K::monodisperse: return c * std::pow(d.radius, 3);
        case K::bidisperse:
            return c * ((1.0 - d.fraction2) * std::pow(d.radius, 3) + d.fraction2 * std::pow(d.radius2, 3));
        case K::uniform: {
            // <r^3> of r ~ U(a, b) = (b^4 - a^4) / (4 (b - a)).
            const double a = d.min_radius, b = d.max_radius;
            return b > a ? c * (std::pow(b, 4) - std::pow(a, 4)) / (4.0 * (b - a)) : c * std::pow(a, 3);
        }
        case K::normal: {
            if (d.sigma <= 0.0) return c * std::pow(d.mean_radius, 3);
            // Truncated Gaussian: <r^3> = ∫ r^3 φ dr / ∫ φ dr over [min, max].
            auto w = [&](double r) {
                const double z = (r - d.mean_radius) / d.sigma;
                return std::exp(-0.5 * z * z);
            };
            const double num = simpson([&](double r) { return r * r * r * w(r); }, d.min_radius, d.max_radius);
            const double den = simpson(w, d.min_radius, d.max_radius);
            return c * num / den;
        }
        case K::lognormal: {
            if (d.sigma <= 0.0) return c * std::pow(d.mean_radius, 3);
            // r = r_median exp(σ z), z standard normal truncated to the bounds.
            const double za = std::log(d.min_radius / d.mean_radius) / d.sigma;
            const double zb = std::log(d.max_radius / d.mean_radius) / d.sigma;
            auto phi = [](double z) { return std::exp(-0.5 * z * z); };
            const double num = simpson([&](double z) { return std::exp(3.0 * d.sigma * z) * phi(z); }, za, zb);
            const double den = simpson(phi, za, zb);
            return c * std::pow(d.mean_radius, 3) * num / den;
        }
    }
    return 0.0;
}

double largest_radius(const SizeDistribution& d) {
    using K = SizeDistribution::Kind;
    switch (d.kind) {
        case K::monodisperse: return d.radius;
        case K::bidisperse: return std::max(d.radius, d.radius2);
        default: return d.max_radius;
    }
}

double smallest_radius(const SizeDistribution& d) {
    using K = SizeDistribution::Kind;
    switch (d.kind) {
        case K::monodisperse: return d.radius;
        case K::bidisperse: return std::min(d.radius, d.radius2);
        default: return d.min_radius;
    }
}

}  // namespace screwdem::scene
