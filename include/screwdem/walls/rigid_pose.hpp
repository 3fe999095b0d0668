#pragma once
/// \file
/// Rigid-body pose of a wall: a rotation about a pivot followed by a shift. Meshes keep their
/// triangles in the BODY frame (the frame of the input mesh at t <= start time); particles are
/// brought into that frame instead of moving thousands of vertices every step.

#include <cmath>

#include "screwdem/core/vec3.hpp"

namespace screwdem::walls {

/// A 3x3 matrix stored by rows.
struct Mat3 {
    Vec3 r0{1, 0, 0};  ///< first row
    Vec3 r1{0, 1, 0};  ///< second row
    Vec3 r2{0, 0, 1};  ///< third row
};

/// m v.
inline Vec3 apply(const Mat3& m, const Vec3& v) { return {dot(m.r0, v), dot(m.r1, v), dot(m.r2, v)}; }
/// m^T v (the inverse for a rotation).
inline Vec3 apply_transpose(const Mat3& m, const Vec3& v) { return m.r0 * v.x + m.r1 * v.y + m.r2 * v.z; }

/// Rotation by angle theta [rad] about the unit axis a (right-handed), Rodrigues' formula
/// R = cos θ I + sin θ [a]x + (1 - cos θ) a a^T.
inline Mat3 rotation_about(const Vec3& a, double theta) {
    const double c = std::cos(theta), s = std::sin(theta), k = 1.0 - c;
    Mat3 m;
    m.r0 = {c + a.x * a.x * k, a.x * a.y * k - a.z * s, a.x * a.z * k + a.y * s};
    m.r1 = {a.y * a.x * k + a.z * s, c + a.y * a.y * k, a.y * a.z * k - a.x * s};
    m.r2 = {a.z * a.x * k - a.y * s, a.z * a.y * k + a.x * s, c + a.z * a.z * k};
    return m;
}

/// x_world = R (x_body - pivot) + pivot + shift.
struct RigidPose {
    Mat3 rotation;  ///< body-to-world rotation R
    Vec3 pivot;     ///< fixed point of the rotation, in the body frame [m]
    Vec3 shift;     ///< translation accumulated since the start time [m]

    /// Body-frame point to world frame [m].
    Vec3 to_world(const Vec3& x_body) const { return apply(rotation, x_body - pivot) + pivot + shift; }
    /// World-frame point to body frame [m].
    Vec3 to_body(const Vec3& x_world) const { return apply_transpose(rotation, x_world - pivot - shift) + pivot; }
    /// Body-frame direction to world frame.
    Vec3 direction_to_world(const Vec3& v_body) const { return apply(rotation, v_body); }
    /// World-frame direction to body frame.
    Vec3 direction_to_body(const Vec3& v_world) const { return apply_transpose(rotation, v_world); }
};

}  // namespace screwdem::walls
