// Closest point on a triangle (Ericson 2005 §5.1.5) against an independent brute-force answer:
// the projection onto the plane if its barycentric coordinates are all positive, else the nearest
// of the three edge segments (each solved in closed form by clamped projection).
#include <gtest/gtest.h>

#include <random>

#include "screwdem/walls/closest_point.hpp"

namespace screwdem::walls {
namespace {

struct Brute {
    Vec3 point;
    Feature feature;
};

Brute brute_closest(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p) {
    const Vec3 n = normalized(cross(b - a, c - a));
    const Vec3 q = p - n * dot(n, p - a);
    // Barycentric coordinates of q from sub-triangle areas (signed along n).
    const double area = dot(cross(b - a, c - a), n);
    const double u = dot(cross(c - b, q - b), n) / area;  // weight of a
    const double v = dot(cross(a - c, q - c), n) / area;  // weight of b
    const double w = 1.0 - u - v;
    if (u > 0 && v > 0 && w > 0) return {q, Feature::face};
    const Vec3 verts[3] = {a, b, c};
    Brute best{a, Feature::vertex0};
    double best_d = 1e300;
    for (int k = 0; k < 3; ++k) {
        const Vec3 s0 = verts[k], s1 = verts[(k + 1) % 3];
        const double t = dot(p - s0, s1 - s0) / norm2(s1 - s0);
        Brute cand;
        if (t <= 0) cand = {s0, static_cast<Feature>(4 + k)};
        else if (t >= 1) cand = {s1, static_cast<Feature>(4 + (k + 1) % 3)};
        else cand = {s0 + (s1 - s0) * t, static_cast<Feature>(1 + k)};
        const double d = norm(p - cand.point);
        if (d < best_d) best_d = d, best = cand;
    }
    return best;
}

TEST(ClosestPoint, MatchesBruteForceOnRandomTrianglesAndPoints) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int regions[7] = {0, 0, 0, 0, 0, 0, 0};
    for (int trial = 0; trial < 20000; ++trial) {
        const Vec3 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)}, c{u(rng), u(rng), u(rng)};
        if (norm(cross(b - a, c - a)) < 1e-3) continue;  // skip slivers: brute barycentrics lose digits
        const Vec3 p{2 * u(rng), 2 * u(rng), 2 * u(rng)};
        const ClosestPoint cp = closest_point(make_triangle_geometry(a, b, c), p);
        const Brute bf = brute_closest(a, b, c, p);
        ASSERT_LT(norm(cp.point - bf.point), 1e-10) << "trial " << trial;
        ASSERT_EQ(cp.feature, bf.feature) << "trial " << trial;
        ++regions[static_cast<int>(cp.feature)];
    }
    for (int r = 0; r < 7; ++r) EXPECT_GT(regions[r], 100) << "region " << r << " barely exercised";
}

TEST(ClosestPoint, FacePointIsExactProjectionOnAxisAlignedPlane) {
    // z = 0 plane: the face branch must return exactly (x, y, 0), distance exactly z.
    const TriangleGeometry t = make_triangle_geometry({0, 0, 0}, {1.3, 0.1, 0}, {0.2, 0.9, 0});
    const Vec3 p{0.4, 0.3, 0.123456789};
    const ClosestPoint cp = closest_point(t, p);
    EXPECT_EQ(cp.feature, Feature::face);
    EXPECT_EQ(cp.point.x, p.x);
    EXPECT_EQ(cp.point.y, p.y);
    EXPECT_EQ(cp.point.z, 0.0);
}

TEST(ClosestPoint, FeatureVerticesNameTheEdgeEnds) {
    EXPECT_EQ(feature_vertices(Feature::edge1).count, 2);
    EXPECT_EQ(feature_vertices(Feature::edge1).local[0], 1);
    EXPECT_EQ(feature_vertices(Feature::edge1).local[1], 2);
    EXPECT_EQ(feature_vertices(Feature::edge2).local[1], 0);
    EXPECT_EQ(feature_vertices(Feature::vertex2).count, 1);
    EXPECT_EQ(feature_vertices(Feature::face).count, 0);
}

}  // namespace
}  // namespace screwdem::walls
