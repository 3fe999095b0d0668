#pragma once
/// \file
/// Warnings `screwdem check` prints for cases that load but are set up to fail: geometry that will
/// pinch particles (geometry/opening_pinch.hpp).

#include <string>
#include <vector>

#include "screwdem/scene/scene.hpp"

namespace screwdem::sim {

/// Largest particle diameter the case can hold [m]: over every insertion's size distribution and
/// `largest_present_radius` (imported particles) [m].
double largest_particle_diameter(const scene::Scene& scene, double largest_present_radius);

/// One warning (several lines: "warning: ...", what will happen, "  fix: ...") for every rotating
/// generated screw coaxial with a fixed generated barrel whose clearance R_b - R_f is below
/// `d_max` [m] where the barrel has an opening the flight sweeps inside the domain's x range.
/// Empty when there is none.
std::vector<std::string> opening_pinch_warnings(const scene::Scene& scene, double d_max);

}  // namespace screwdem::sim
