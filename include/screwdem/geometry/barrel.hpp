#pragma once
/// \file
/// Barrel (the can that contains the particles), its optional exit slot and inlet opening, and the
/// hopper joined to it. Axis along +x, the barrel spans x0 ≤ x ≤ x0 + length.
///
/// Orientation convention (differs from a solid!): the barrel and the hopper are WALLS around the
/// particle space, so their triangle normals point INTO the barrel (towards the axis, and away from
/// the end caps), i.e. to the particle side, as the wall contact needs. A closed can therefore has
/// a NEGATIVE signed volume, -π R_b² L. barrel_signed_distance is positive on the particle side too.
///
/// Angles about +x are measured from +y towards +z: y = r cos φ, z = r sin φ; top is φ = π/2.

#include "screwdem/core/vec3.hpp"
#include "screwdem/geometry/generated_mesh.hpp"

namespace screwdem::geometry {

/// Where the exit slot is cut.
enum class SlotSide { none, top, bottom };
/// Shape of the hopper (and of the inlet opening it needs in the barrel).
enum class HopperShape { none, conical, wedge };

/// A hopper standing on the barrel top (+z), centred at x = x_center, y = 0. Its bottom opening
/// (circle of bottom_radius, or bottom_length × bottom_width rectangle) is a vertical neck from the
/// barrel surface z = sqrt(R_b² - y²) up to z = R_b + neck_height; above it the walls open at
/// wall_angle from the vertical (conical: all around; wedge: the two long walls y = ±w/2, the end
/// walls x = x_center ± l/2 stay vertical) for `height`. The barrel cuts the same opening when its
/// `inlet` holds these parameters. Lengths in m, angles in rad.
struct HopperParams {
    HopperShape shape = HopperShape::conical;  ///< conical (circular) or wedge (rectangular)
    double barrel_radius = 0.025;              ///< R_b of the barrel it sits on [m]
    double x_center = 0.03;                    ///< axial position of the hopper centre [m]
    double bottom_radius = 0.012;              ///< conical: radius of the bottom opening (< R_b) [m]
    double bottom_length = 0.04;               ///< wedge: axial (x) length of the bottom opening [m]
    double bottom_width = 0.03;                ///< wedge: width (y) of the bottom opening (< 2 R_b) [m]
    double neck_height = 0.004;              ///< vertical neck from the barrel surface up to z = R_b + neck_height [m]
    double height = 0.05;                    ///< height of the sloped part above the neck [m]
    double wall_angle = 0.5235987755982988;  ///< wall inclination from the vertical [rad] (30°)
    int segments = 48;                       ///< conical: segments around; wedge: segments across the arc
    int height_segments = 8;                 ///< segments up the sloped walls
};

/// Barrel shape and resolution. Lengths in m, angles in rad.
struct BarrelParams {
    double x0 = 0.0;                         ///< inlet end of the barrel [m]
    double radius = 0.025;                   ///< inner radius R_b [m]
    double length = 0.168;                   ///< L [m]
    bool closed_start = true;                ///< end cap at x0 (inlet end)
    bool closed_end = true;                  ///< end cap at x0 + L (outlet end)
    SlotSide slot = SlotSide::none;          ///< exit slot at the outlet end, top or bottom
    double slot_length = 0.02;               ///< axial length of the slot, ending at x0 + L - slot_offset [m]
    double slot_offset = 0.0;                ///< axial distance of the slot from the outlet end [m]
    double slot_angle = 1.5707963267948966;  ///< angular width of the slot [rad] (90°)
    HopperParams inlet;                      ///< inlet opening cut for this hopper (shape none: no inlet)
    int segments = 64;                       ///< segments around
    double max_axial_cell = 0.005;           ///< largest axial cell [m]
    /// Defaults: the LIGGGHTS reference barrel, closed, without slot or inlet.
    BarrelParams() { inlet.shape = HopperShape::none; }
};

/// Throws InputError (key named) for invalid barrel parameters.
void check_barrel(const BarrelParams& b);
/// Throws InputError (key named) for invalid hopper parameters.
void check_hopper(const HopperParams& h);

/// The barrel wall (normals into the barrel). Closed iff both caps, no slot and no inlet.
GeneratedMesh generate_barrel(const BarrelParams& b);
/// The hopper wall, open at the top and at the bottom (where it meets the barrel); normals point
/// into the hopper (particle side). exact_volume is 0 (not a solid).
GeneratedMesh generate_hopper(const HopperParams& h);

/// Signed distance to the exact barrel (cylinder r = R_b, plus the caps that are closed) [m],
/// positive inside (particle side). Open ends extend the cylinder to infinity; slot and inlet are
/// ignored (a particle that left through them is outside the cylinder or beyond a cap).
double barrel_signed_distance(const BarrelParams& b, const Vec3& x);
/// True if a sphere of radius `radius` at x lies inside the exact barrel (distance ≥ radius).
bool inside_barrel(const BarrelParams& b, const Vec3& x, double radius = 0.0);

}  // namespace screwdem::geometry
