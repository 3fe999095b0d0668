#pragma once
/// \file
/// Coarse-graining grids: Cartesian, cylindrical and helical (screw) coordinates, each axis either
/// resolved into cells (and smoothed by the kernel) or averaged out (one cell spanning its range).
///
/// Coordinates of a point x, with d = x - origin, axis unit e, and e1 = unit part of `reference`
/// normal to e, e2 = e × e1 (see docs/coarse-graining.md, "Grids"):
/// - cartesian   (x, y, z): the components of x.
/// - cylindrical (r, θ, z): z = d·e, ρ = d - z e, r = |ρ|, θ = atan2(ρ·e2, ρ·e1).
/// - helical     (r, ζ, φ): r as above, ζ = z (axial position), φ = θ - 2π ζ/p - phase, the angle
///   from the reference helix of pitch p (signed: p > 0 right-handed). φ is constant along every
///   helical line of pitch p, so a fixed φ follows the screw flight; the map (r, θ, z) -> (r, ζ, φ)
///   is a shear with unit Jacobian, so dV = r dr dζ dφ.
/// Vector and tensor components are given in the local orthonormal frame of the coordinates:
/// cartesian (x̂, ŷ, ẑ); cylindrical (e_r, e_θ, e_z); helical (e_r, e_ζ, e_φ) with e_φ the unit
/// tangent of the helix through the point, (r e_θ + h e_z)/√(r² + h²), h = p/2π, and
/// e_ζ = e_r × e_φ = (r e_z - h e_θ)/√(r² + h²) (across the helix, within the cylinder r = const).

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "screwdem/core/vec3.hpp"

namespace screwdem::cg {

namespace detail {
/// Throws InputError for case key `key` without a source location (the scene adds it when it
/// validates the case); one out-of-line place builds the error, see src/cg/input_error.cpp.
[[noreturn]] void throw_input_error(const std::string& key, const std::string& what, const std::string& fix);
}  // namespace detail

/// Which coordinates the grid uses.
enum class CoordinateSystem { cartesian, cylindrical, helical };

/// One grid axis: the range [lo, hi] of its coordinate (m, or rad for angles) and its cells.
struct GridAxis {
    double lo = 0.0;        ///< lower bound of the coordinate [m or rad]
    double hi = 1.0;        ///< upper bound [m or rad]
    std::size_t cells = 1;  ///< number of cells (1 when averaged)
    bool averaged = false;  ///< true: no smoothing, the field is the average over [lo, hi)
};

/// Everything that defines a grid; plain data, validated by Grid.
struct GridSpec {
    CoordinateSystem system = CoordinateSystem::cartesian;  ///< coordinate system
    std::array<GridAxis, 3> axes{};                         ///< (x, y, z) | (r, θ, z) | (r, ζ, φ)
    Vec3 origin{0, 0, 0};                                   ///< a point on the symmetry axis [m] (curvilinear only)
    Vec3 axis{0, 0, 1};                                     ///< direction of the symmetry axis (normalised by Grid)
    Vec3 reference{1, 0, 0};                                ///< direction of θ = 0 (its part normal to `axis` is used)
    double pitch = 0.0;  ///< helix pitch p [m], axial advance per turn (helical only)
    double phase = 0.0;  ///< angle of the reference helix at ζ = 0 [rad] (helical)

    /// Cartesian grid on the box [lo, hi] with the given cells per axis; averaged axes get 1 cell.
    static GridSpec cartesian(const Vec3& lo, const Vec3& hi, std::array<std::size_t, 3> cells,
                              std::array<bool, 3> averaged = {false, false, false});
    /// Cylindrical grid (r, θ, z) about the line origin + t·axis.
    static GridSpec cylindrical(const Vec3& origin, const Vec3& axis, const Vec3& reference, GridAxis r, GridAxis theta,
                                GridAxis z);
    /// Helical grid (r, ζ, φ) about the line origin + t·axis with pitch p [m].
    static GridSpec helical(const Vec3& origin, const Vec3& axis, const Vec3& reference, double pitch, GridAxis r,
                            GridAxis zeta, GridAxis phi);
};

/// Printable coordinate-system name ("cartesian", "cylindrical", "helical").
const char* coordinate_system_name(CoordinateSystem system);

/// A point expressed in grid coordinates, with the local orthonormal frame (rows of the rotation
/// from Cartesian to local components).
struct LocalPoint {
    std::array<double, 3> q{};    ///< coordinates [m or rad]
    std::array<Vec3, 3> frame{};  ///< unit vectors of the local components
};

/// A validated grid: coordinate map, cell edges and cell volumes.
class Grid {
public:
    /// Validates `spec`; throws InputError naming the offending `cg.grid` key.
    explicit Grid(const GridSpec& spec);

    /// The specification (axis and reference normalised).
    const GridSpec& spec() const { return spec_; }
    /// Number of cells along axis a.
    std::size_t cells(int a) const { return spec_.axes[a].cells; }
    /// Total number of cells, n0 n1 n2.
    std::size_t size() const { return cells(0) * cells(1) * cells(2); }
    /// Flat cell index, axis 0 slowest (C order).
    std::size_t index(std::size_t i0, std::size_t i1, std::size_t i2) const {
        return (i0 * cells(1) + i1) * cells(2) + i2;
    }
    /// Cell width along axis a [m or rad].
    double cell_width(int a) const { return width_[a]; }
    /// Edge j (0..cells) along axis a.
    double edge(int a, std::size_t j) const { return spec_.axes[a].lo + width_[a] * double(j); }
    /// Centre of cell j along axis a.
    double centre(int a, std::size_t j) const { return edge(a, j) + 0.5 * width_[a]; }
    /// Volume of cell (i0, i1, i2) [m³]: product of per-axis measures (r dr for the radius).
    double cell_volume(std::size_t i0, std::size_t i1, std::size_t i2) const {
        return measure_[0][i0] * measure_[1][i1] * measure_[2][i2];
    }
    /// True if axis a is an angle (θ or φ), periodic with 2π.
    bool is_angular(int a) const;
    /// True if axis a is the radius r (kernel reflected at r = 0 so no mass is lost).
    bool is_radial(int a) const;
    /// True if axis a is the coordinate along the symmetry axis (z or ζ).
    bool is_axial(int a) const;
    /// Coordinates and local frame of the Cartesian point x [m].
    LocalPoint locate(const Vec3& x) const;
    /// Cartesian position of the grid coordinates q (inverse of locate).
    Vec3 to_cartesian(const std::array<double, 3>& q) const;
    /// Names of the three coordinates, e.g. {"r", "zeta", "phi"}.
    std::array<std::string, 3> axis_names() const;
    /// Units of the three coordinates ("m" or "rad").
    std::array<std::string, 3> axis_units() const;
    /// Sets the angle of the reference helix [rad] (follow a rotating screw between samples).
    void set_phase(double phase) { spec_.phase = phase; }

private:
    GridSpec spec_;
    Vec3 e1_, e2_;
    std::array<double, 3> width_{};
    std::array<std::vector<double>, 3> measure_;
};

}  // namespace screwdem::cg
