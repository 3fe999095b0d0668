#include "screwdem/geometry/opening_pinch.hpp"

#include <cmath>

#include "screwdem/core/constants.hpp"

namespace screwdem::geometry {

std::pair<double, double> flight_axial_extent(const ScrewParams& p) {
    // x_c(θ) increases monotonically (pitch > 0), so the ends of the helix bound it; a second
    // start has the same axial law (screw.hpp).
    return {flight_centre_x(p, 0.0) - 0.5 * p.flight_thickness,
            flight_centre_x(p, 2.0 * pi * p.turns) + 0.5 * p.flight_thickness};
}

std::vector<OpeningPinch> openings_pinching(const ScrewParams& screw, const BarrelParams& barrel, double d_max) {
    std::vector<OpeningPinch> out;
    const double c = barrel.radius - screw.flight_radius;
    if (!(c > 0.0) || !(c < d_max)) return out;
    const auto [f_lo, f_hi] = flight_axial_extent(screw);
    auto consider = [&](const std::string& name, double lo, double hi) {
        if (hi >= f_lo - 0.5 * d_max && lo <= f_hi + 0.5 * d_max) out.push_back({name, lo, hi, c});
    };
    const double x_end = barrel.x0 + barrel.length;
    if (barrel.slot != SlotSide::none)
        consider("exit slot", x_end - barrel.slot_offset - barrel.slot_length, x_end - barrel.slot_offset);
    const HopperParams& h = barrel.inlet;
    if (h.shape == HopperShape::conical) consider("inlet", h.x_center - h.bottom_radius, h.x_center + h.bottom_radius);
    if (h.shape == HopperShape::wedge)
        consider("inlet", h.x_center - 0.5 * h.bottom_length, h.x_center + 0.5 * h.bottom_length);
    if (!barrel.closed_start) consider("open start", barrel.x0, barrel.x0);
    if (!barrel.closed_end) consider("open end", x_end, x_end);
    return out;
}

}  // namespace screwdem::geometry
