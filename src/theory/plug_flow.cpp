// Plug flow in a screw feeder with frictionless screw and shaft; see plug_flow.hpp, docs/theory.md.
#include "screwdem/theory/plug_flow.hpp"

#include "screwdem/core/constants.hpp"

#include <cmath>
#include <stdexcept>

namespace screwdem::theory {

double plug_axial_velocity_ratio(double x) { return pi * x / (pi * pi + x * x); }

double plug_angular_velocity_ratio(double x) { return x * x / (pi * pi + x * x); }

double open_area(const ScrewGeometry& s) {
    const double c = s.pitch / (2.0 * pi);
    // Antiderivative of sqrt(r^2 + c^2).
    auto F = [c](double r) {
        const double q = std::sqrt(r * r + c * c);
        return 0.5 * (r * q + c * c * std::log(r + q));
    };
    const double annulus = pi * (s.barrel_radius * s.barrel_radius - s.shaft_radius * s.shaft_radius);
    const double blocked = 2.0 * pi * s.starts * s.flight_thickness / s.pitch * (F(s.barrel_radius) - F(s.shaft_radius));
    return annulus - blocked;
}

PlugFlowResult plug_flow(const PlugFlowParams& P) {
    const auto& s = P.screw;
    if (!(s.barrel_radius > s.shaft_radius && s.shaft_radius >= 0.0))
        throw std::invalid_argument("plug flow: need 0 <= shaft_radius < barrel_radius");
    if (!(s.pitch > 0.0) || s.starts < 1 || !(s.flight_thickness >= 0.0))
        throw std::invalid_argument("plug flow: need pitch > 0, starts >= 1, flight_thickness >= 0");
    // The flights must leave a gap at every radius; the axial blockage is largest at the shaft.
    const double c = s.pitch / (2.0 * pi);
    const double r_min = std::max(s.shaft_radius, 1e-12);
    if (s.starts * s.flight_thickness * std::sqrt(r_min * r_min + c * c) / r_min >= s.pitch)
        throw std::invalid_argument(
            "plug flow: flights fill the channel at the shaft; reduce "
            "flight_thickness or starts, or increase pitch or shaft_radius");
    PlugFlowResult r;
    r.x = s.pitch / (2.0 * s.barrel_radius);
    r.helix_angle = std::atan(r.x / pi);
    r.axial_velocity = P.omega * s.barrel_radius * plug_axial_velocity_ratio(r.x);
    r.plug_angular_velocity = P.omega * plug_angular_velocity_ratio(r.x);
    r.open_area = open_area(s);
    r.volumetric_feed_rate = r.axial_velocity * r.open_area;
    r.mass_feed_rate = P.rho_p * P.phi * r.volumetric_feed_rate;
    return r;
}

double optimum_x_axial_velocity() { return pi; }

double optimum_x_feed_rate(const PlugFlowParams& P) {
    auto q = [&](double x) {
        PlugFlowParams Q = P;
        Q.screw.pitch = 2.0 * x * P.screw.barrel_radius;
        try {
            return plug_flow(Q).volumetric_feed_rate;
        } catch (const std::invalid_argument&) {
            return 0.0;  // flights block the channel: no flow
        }
    };
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = 0.05, b = 20.0;
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = q(x1), f2 = q(x2);
    while (b - a > 1e-10) {
        if (f1 < f2) {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = q(x2);
        } else {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = q(x1);
        }
    }
    return 0.5 * (a + b);
}

}  // namespace screwdem::theory
