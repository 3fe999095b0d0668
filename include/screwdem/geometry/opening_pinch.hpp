#pragma once
/// \file
/// Where a flight can pinch a particle against the rim of a barrel opening. Where the barrel is
/// closed, a particle in the flight-barrel clearance c = R_b - R_f is held inside the barrel and
/// the flight edge either pushes it along or rolls it through the gap (stability case 1). Where the
/// barrel has an opening (exit slot, hopper inlet, open end) a particle can hang out of the barrel
/// over the flight rim, reaching down below R_b. If c < d (its diameter) it cannot pass under the
/// rim: the rotating flight edge sweeps under it and pinches it against the opening's rim, and a
/// prescribed-motion screw drives the overlap up until the particle is squeezed back out of the
/// opening, which only a light load above it allows. With c >= d_max every particle fits under the
/// rim. Geometry of the generators (screw.hpp, barrel.hpp): coaxial, axis +x.

#include <string>
#include <vector>

#include "screwdem/geometry/barrel.hpp"
#include "screwdem/geometry/screw.hpp"

namespace screwdem::geometry {

/// One barrel opening in the axial reach of a flight whose clearance is below a particle diameter.
struct OpeningPinch {
    std::string opening;     ///< "exit slot", "inlet" or "open start" / "open end"
    double x_lo = 0.0;       ///< axial extent of the opening [m]
    double x_hi = 0.0;       ///< [m]
    double clearance = 0.0;  ///< c = R_b - R_f [m]
};

/// Axial extent [x_lo, x_hi] of the flight(s) of a screw, faces included [m].
std::pair<double, double> flight_axial_extent(const ScrewParams& screw);

/// The openings of `barrel` that the flights of a coaxial `screw` sweep, when the clearance
/// 0 < c < d_max (largest particle diameter [m]); empty otherwise. An opening counts when its axial
/// extent comes within d_max/2 of the flight's: a particle hanging into it can reach the flight.
std::vector<OpeningPinch> openings_pinching(const ScrewParams& screw, const BarrelParams& barrel, double d_max);

}  // namespace screwdem::geometry
