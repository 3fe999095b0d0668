#pragma once
/// \file
/// Parametric helical screw: a cylindrical shaft plus one or two helical flights, united into one
/// closed solid (CGAL corefinement). Axis along +x; right-handed: the flight mid-surface is
///   x_c(θ) = x0 + flight_start + p0 τ + (p1 - p0) τ² / (2N),   τ = θ / 2π ∈ [0, N],
///   (y, z) = r (cos ψ, sin ψ),  ψ = θ + phase + 2π s / starts  (start s),
/// i.e. the pitch varies linearly with the turn count τ from p0 to p1 (dx_c/dτ = p(τ)). The flight
/// faces lie at x_c ∓ t/2: the flight thickness t is measured ALONG THE AXIS (as in the LIGGGHTS
/// reference, /work/shared/reference/liggghts/make_screw_stl.py). Triangle normals point out of the
/// solid, into the particle space.

#include "screwdem/core/vec3.hpp"
#include "screwdem/geometry/generated_mesh.hpp"

namespace screwdem::geometry {

/// Shape and resolution of a helical screw. Lengths in m, angles in rad.
struct ScrewParams {
    double x0 = 0.0;                  ///< axial position of the shaft's first end cap [m]
    double shaft_radius = 0.008;      ///< R_s [m]
    double shaft_length = 0.168;      ///< shaft from x0 to x0 + shaft_length [m]
    double flight_radius = 0.024;     ///< outer flight radius R_f [m]
    double pitch = 0.05;              ///< pitch p0 at the flight start [m]
    double pitch_end = 0.0;           ///< pitch p1 at the flight end [m]; 0 means constant pitch p0
    double flight_thickness = 0.002;  ///< flight thickness t measured along the axis [m]
    double turns = 3.0;               ///< flight length N in turns
    int starts = 1;                   ///< 1 (single) or 2 (double start, second flight at ψ + π)
    double flight_start = 0.009;      ///< x of the flight mid-surface at θ = 0, relative to x0 [m]
    double phase = 0.0;               ///< angle ψ of the flight start about +x, from +y to +z [rad]
    int segments_per_turn = 64;       ///< flight segments per turn (also sets the rim chords)
    int radial_segments = 4;          ///< flight segments from R_s to R_f
    int shaft_segments = 48;          ///< segments around the shaft
    int shaft_axial_segments = 34;    ///< segments along the shaft
};

/// Pitch at flight parameter τ = θ/2π (turns from the flight start) [m].
double pitch_at(const ScrewParams& p, double tau);
/// Axial position of the flight mid-surface at θ (rad from the flight start) [m].
double flight_centre_x(const ScrewParams& p, double theta);
/// Throws InputError (key named) if the parameters do not describe a valid screw.
void check_screw(const ScrewParams& p);

/// Shaft ∪ flights as one closed, outward-oriented solid; exact_volume = π R_s² L + starts N t π (R_f² - R_s²).
GeneratedMesh generate_screw(const ScrewParams& p);

/// Signed distance from x to the exact (un-meshed) screw surface [m]: > 0 outside the solid (particle
/// side). Exact outside (up to a 1e-9 rad angle search); inside it is a lower bound of the depth.
double screw_signed_distance(const ScrewParams& p, const Vec3& x);
/// Signed distance to the exact shaft (capped cylinder) alone [m], > 0 outside; exact.
double shaft_signed_distance(const ScrewParams& p, const Vec3& x);
/// Signed distance to the exact flights alone [m], > 0 outside; exact outside, depth bound inside.
double flight_signed_distance(const ScrewParams& p, const Vec3& x);
/// True if x lies inside the exact screw solid (shaft or flight).
bool inside_screw(const ScrewParams& p, const Vec3& x);

}  // namespace screwdem::geometry
