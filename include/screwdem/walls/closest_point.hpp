#pragma once
/// \file
/// Exact closest point on a triangle to a point, with the Voronoi region (face, edge k, vertex k)
/// it lies in. Ericson, Real-Time Collision Detection (2005), §5.1.5 "ClosestPtPointTriangle",
/// rearranged so that only two dot products depend on the query point: with ap = p - a,
/// d1 = ab·ap, d2 = ac·ap, Ericson's d3..d6 follow from the precomputed |ab|^2, |ac|^2, ab·ac
/// (d3 = d1 - |ab|^2, d4 = d2 - ab·ac, d5 = d1 - ab·ac, d6 = d2 - |ac|^2). In the face region the
/// point is the projection onto the plane, p - n (n·ap), which is exact for planes such as z = 0.

#include <cstdint>

#include "screwdem/core/vec3.hpp"

namespace screwdem::walls {

/// Region of the triangle (a, b, c) = (v0, v1, v2) holding the closest point. Edge k joins
/// vertex k and vertex (k+1) mod 3: edge0 = v0v1, edge1 = v1v2, edge2 = v2v0.
enum class Feature : std::uint8_t { face, edge0, edge1, edge2, vertex0, vertex1, vertex2 };

/// Per-triangle data precomputed once, in the mesh body frame [m, m^2].
struct TriangleGeometry {
    Vec3 a;             ///< vertex v0 [m]
    Vec3 ab;            ///< v1 - v0 [m]
    Vec3 ac;            ///< v2 - v0 [m]
    Vec3 normal;        ///< unit normal, (ab × ac)/|ab × ac| (counter-clockwise side)
    double ab2 = 0.0;   ///< |ab|^2 [m^2]
    double ac2 = 0.0;   ///< |ac|^2 [m^2]
    double abac = 0.0;  ///< ab·ac [m^2]
};

/// Builds the precomputed data of triangle (a, b, c).
inline TriangleGeometry make_triangle_geometry(const Vec3& a, const Vec3& b, const Vec3& c) {
    TriangleGeometry t;
    t.a = a;
    t.ab = b - a;
    t.ac = c - a;
    t.normal = normalized(cross(t.ab, t.ac));
    t.ab2 = dot(t.ab, t.ab);
    t.ac2 = dot(t.ac, t.ac);
    t.abac = dot(t.ab, t.ac);
    return t;
}

/// Closest point of a triangle and the region it lies in.
struct ClosestPoint {
    Vec3 point;                       ///< closest point on the triangle [m]
    Feature feature = Feature::face;  ///< region of the point
};

/// Closest point on triangle t to p (Ericson 2005, §5.1.5).
inline ClosestPoint closest_point(const TriangleGeometry& t, const Vec3& p) {
    const Vec3 ap = p - t.a;
    const double d1 = dot(t.ab, ap), d2 = dot(t.ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) return {t.a, Feature::vertex0};
    const double d3 = d1 - t.ab2, d4 = d2 - t.abac;
    if (d3 >= 0.0 && d4 <= d3) return {t.a + t.ab, Feature::vertex1};
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return {t.a + t.ab * (d1 / (d1 - d3)), Feature::edge0};
    const double d5 = d1 - t.abac, d6 = d2 - t.ac2;
    if (d6 >= 0.0 && d5 <= d6) return {t.a + t.ac, Feature::vertex2};
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return {t.a + t.ac * (d2 / (d2 - d6)), Feature::edge2};
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return {t.a + t.ab + (t.ac - t.ab) * w, Feature::edge1};
    }
    return {p - t.normal * dot(t.normal, ap), Feature::face};
}

/// Vertices (local indices 0..2) spanned by a feature: count and the indices.
struct FeatureVertices {
    int count = 0;       ///< 0 for the face, 1 for a vertex, 2 for an edge
    int local[2]{0, 0};  ///< local vertex indices
};

/// Local vertices of a feature (edge k = vertices k and (k+1) mod 3).
constexpr FeatureVertices feature_vertices(Feature f) {
    switch (f) {
        case Feature::edge0: return {2, {0, 1}};
        case Feature::edge1: return {2, {1, 2}};
        case Feature::edge2: return {2, {2, 0}};
        case Feature::vertex0: return {1, {0, 0}};
        case Feature::vertex1: return {1, {1, 0}};
        case Feature::vertex2: return {1, {2, 0}};
        default: return {0, {0, 0}};
    }
}

}  // namespace screwdem::walls
