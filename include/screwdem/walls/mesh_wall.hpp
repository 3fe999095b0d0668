#pragma once
/// \file
/// A moving triangle-mesh wall: the mesh in its body frame with everything the contact search
/// needs precomputed once (Ericson data per triangle, welded vertices, edge adjacency with the
/// convex/concave/flat class of every edge, smooth patches), its material, its prescribed motion
/// (fixed, rotation about an axis with constant or time-dependent ω, translation, both) and the
/// loads (force, torque about the axis point) the particles put on it. See docs/walls.md.

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "screwdem/core/triangle_mesh.hpp"
#include "screwdem/core/vec3.hpp"
#include "screwdem/walls/closest_point.hpp"
#include "screwdem/walls/rigid_pose.hpp"

namespace screwdem::walls {

/// Prescribed rigid motion. Before start_time the wall is at rest in its body frame (= world).
struct WallMotion {
    Vec3 axis_point;                                         ///< point on the rotation axis at start time [m]
    Vec3 axis_direction{0, 0, 1};                            ///< rotation axis (normalised on use)
    double angular_velocity = 0.0;                           ///< ω [rad/s], right-handed about axis_direction
    std::function<double(double)> angular_velocity_of_time;  ///< ω(t) [rad/s]; overrides the constant
    Vec3 velocity;                                           ///< translational velocity v [m/s]
    double start_time = 0.0;                                 ///< motion begins at this time [s]
    /// Rotation: ω rises linearly from 0 at start_time to angular_velocity at start_time +
    /// spin_up_time [s] (0: full speed at once). The angle is the closed-form integral, so the
    /// pose at any time does not depend on the steps taken to get there (restarts are exact).
    double spin_up_time = 0.0;

    /// True when the wall never moves.
    bool is_fixed() const;
};

/// Class of an edge from the dihedral angle of its two triangles (consistent orientation assumed;
/// a neighbour with opposite winding is flipped first).
enum class EdgeKind : std::uint8_t { boundary, flat, convex, concave, non_manifold };

/// Construction parameters (angles in radians).
struct MeshWallOptions {
    double patch_angle = 0.349065850398865915;  ///< 20°: edges bending less join one smooth patch
    double flat_angle = 1e-6;                   ///< below this dihedral angle an edge is flat
    double weld_tolerance = 1e-12;              ///< vertices closer than this × bbox diagonal merge
};

/// Total load of the particles on a wall in the current step.
struct WallLoads {
    Vec3 force;   ///< Σ force on the wall [N]
    Vec3 torque;  ///< Σ torque on the wall about its current axis point [N m]
};

/// A triangle is degenerate when its area is below this × (its longest edge)²: the cross product
/// then carries no direction beyond rounding. Per triangle, so a large stray triangle does not
/// make the others degenerate (the same ratio as geometry::ValidationOptions).
inline constexpr double degenerate_area_ratio = 1e-12;

/// One moving triangle-mesh wall (see file comment).
class MeshWall {
public:
    /// Precomputes the body-frame data. Degenerate triangles (repeated vertex, or area below
    /// degenerate_area_ratio × its longest edge², so that its normal is undefined) are dropped
    /// and counted (dropped_triangles()).
    MeshWall(const TriangleMesh& mesh, std::uint32_t material, WallMotion motion = {},
             const MeshWallOptions& options = {});

    /// Part name from the mesh.
    const std::string& name() const { return name_; }
    /// Index of the wall material in the material table.
    std::uint32_t material() const { return material_; }
    /// The prescribed motion.
    const WallMotion& motion() const { return motion_; }
    /// Number of (non-degenerate) triangles.
    std::size_t triangle_count() const { return geometry_.size(); }
    /// Triangles dropped as degenerate at construction.
    std::size_t dropped_triangles() const { return dropped_; }
    /// Precomputed body-frame triangle data.
    const std::vector<TriangleGeometry>& geometry() const { return geometry_; }
    /// Welded vertex indices of each triangle.
    const std::vector<std::array<std::uint32_t, 3>>& triangles() const { return triangles_; }
    /// Welded body-frame vertices [m].
    const std::vector<Vec3>& vertices() const { return vertices_; }
    /// Area of each triangle [m^2].
    const std::vector<double>& areas() const { return area_; }
    /// Smooth-patch id of each triangle (0 .. patch_count()-1).
    const std::vector<std::uint32_t>& patch() const { return patch_; }
    /// Number of smooth patches.
    std::uint32_t patch_count() const { return patch_count_; }
    /// Triangle across edge k of triangle t (-1 on a boundary or non-manifold edge).
    std::int32_t edge_neighbour(std::size_t t, int k) const { return neighbour_[t][k]; }
    /// Class of edge k of triangle t.
    EdgeKind edge_kind(std::size_t t, int k) const { return edge_kind_[t][k]; }
    /// Triangles incident to welded vertex v.
    std::vector<std::uint32_t> vertex_triangles(std::uint32_t v) const;
    /// Edges whose two triangles have opposite winding (inconsistent orientation).
    std::size_t inconsistent_edges() const { return inconsistent_edges_; }
    /// Body-frame bounding box corners [m].
    const Vec3& box_lo() const { return box_lo_; }
    /// Body-frame bounding box corners [m].
    const Vec3& box_hi() const { return box_hi_; }

    /// Sets the pose to time t [s]. With ω(t) the angle is integrated from the previous time by
    /// Simpson's rule (exact for ω quadratic in t), so call it every step.
    void move_to(double t);
    /// Current time [s].
    double time() const { return time_; }
    /// Rotation angle about the axis since the start time [rad].
    double angle() const { return angle_; }
    /// Current pose (body to world).
    const RigidPose& pose() const { return pose_; }
    /// Current axis point in the world frame [m].
    Vec3 axis_point() const { return motion_.axis_point + pose_.shift; }
    /// Unit axis direction (world = body for a rotation about it).
    const Vec3& axis_direction() const { return axis_; }
    /// Current angular velocity vector ω a [rad/s] (zero before the start time).
    Vec3 angular_velocity() const { return axis_ * omega_now_; }
    /// Current translational velocity [m/s] (zero before the start time).
    Vec3 translational_velocity() const { return moving_now_ ? motion_.velocity : Vec3{}; }
    /// Velocity of the wall material at world point x: ω × (x - axis point) + v [m/s].
    Vec3 velocity_at(const Vec3& x_world) const {
        return cross(angular_velocity(), x_world - axis_point()) + translational_velocity();
    }

    /// Records the current pose as the one the candidate lists were built at.
    void mark_build();
    /// Upper bound of the displacement of any mesh point since mark_build() [m]:
    /// 2 ρ_max sin(min(|Δθ|, π)/2) + |Δshift|, exact for a pure rotation (ρ_max = largest vertex
    /// distance from the axis).
    double max_displacement_since_build() const;

    /// Loads of the current step (accumulated by the contact evaluation).
    WallLoads& loads() { return loads_; }
    /// Loads of the current step.
    const WallLoads& loads() const { return loads_; }
    /// Sets the loads to zero (call with the particle force clear).
    void clear_loads() { loads_ = {}; }

private:
    void weld(const TriangleMesh& mesh, double tolerance);
    void build_adjacency(const MeshWallOptions& options);

    std::string name_;
    std::uint32_t material_ = 0;
    WallMotion motion_;
    Vec3 axis_{0, 0, 1};
    std::vector<Vec3> vertices_;
    std::vector<std::array<std::uint32_t, 3>> triangles_;
    std::vector<TriangleGeometry> geometry_;
    std::vector<double> area_;
    std::vector<std::array<std::int32_t, 3>> neighbour_;
    std::vector<std::array<EdgeKind, 3>> edge_kind_;
    std::vector<std::uint32_t> vertex_offset_, vertex_triangle_;
    std::vector<std::uint32_t> patch_;
    std::uint32_t patch_count_ = 0;
    std::size_t dropped_ = 0, inconsistent_edges_ = 0;
    Vec3 box_lo_, box_hi_;
    double max_axis_distance_ = 0.0;

    double time_ = 0.0, angle_ = 0.0, omega_now_ = 0.0;
    bool moving_now_ = false;
    RigidPose pose_;
    double build_angle_ = 0.0;
    Vec3 build_shift_;
    WallLoads loads_;
};

}  // namespace screwdem::walls
