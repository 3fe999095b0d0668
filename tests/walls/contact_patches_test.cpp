// One contact per smooth patch: flat irregular triangulations, convex edges and vertices of a box,
// a concave corner, a tessellated concave barrel. Expected forces are derived from the exact
// geometry (plane height, clamp-to-box distance, facet apothems), never from the code's output.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "screwdem/walls/reference_law.hpp"
#include "screwdem/walls/triangle_grid.hpp"
#include "test_meshes.hpp"

namespace screwdem::walls {
namespace {

using namespace testing;

constexpr double k_spring = 1e5;  // N/m

/// Force on a resting sphere (centre x, radius R) from `wall` with the linear law, and the number
/// of contacts, via the full pipeline (grid, candidates, narrow phase, evaluation).
struct Probe {
    MeshWall& wall;
    TriangleGrid grid;
    double R;
    particles::ParticleStore p;
    WallContactHistory<Vec3> history;
    std::uint64_t step = 0;

    Probe(MeshWall& w, double radius) : wall(w), R(radius) {
        grid.build(wall, 2.5 * R);
        p.add(7, {}, {}, {}, R, 1000.0, 0);
    }
    std::size_t force_at(const Vec3& x, Vec3& f) {
        p.position[0] = x;
        p.clear_forces();
        wall.clear_loads();
        WallCandidates cand;
        cand.build(wall, grid, p.position, p.radius, 0.1 * R);
        LinearNormalWallLaw law{&p, k_spring, 0.0};
        const auto stats = evaluate_wall_contacts(wall, cand, p, history, law, step++);
        f = p.force[0];
        return stats.contacts;
    }
};

TEST(ContactPatches, IrregularFlatSquareGivesTheSinglePlaneForceEverywhere) {
    const double R = 0.01, L = 0.2, delta = 0.1 * R;
    MeshWall wall(irregular_square(L, 0.0, 600, 3), 0);
    ASSERT_GT(wall.triangle_count(), 1000u);
    EXPECT_EQ(wall.patch_count(), 1u);
    Probe probe(wall, R);
    const Vec3 f_plane{0, 0, k_spring * delta};
    // Centres above every vertex, every edge midpoint and random points (the hard places for
    // double counting), at height R - δ.
    std::vector<Vec3> spots;
    for (const Vec3& v : wall.vertices()) spots.push_back(v);
    for (const auto& t : wall.triangles())
        for (int k = 0; k < 3; ++k) spots.push_back((wall.vertices()[t[k]] + wall.vertices()[t[(k + 1) % 3]]) * 0.5);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(R, L - R);
    for (int s = 0; s < 3000; ++s) spots.push_back({u(rng), u(rng), 0.0});
    std::size_t tested = 0;
    for (const Vec3& s : spots) {
        if (s.x < R || s.y < R || s.x > L - R || s.y > L - R) continue;  // keep off the open rim
        Vec3 f;
        ASSERT_EQ(probe.force_at({s.x, s.y, R - delta}, f), 1u) << "at " << s.x << " " << s.y;
        ASSERT_LT(norm(f - f_plane), 1e-12 * norm(f_plane));
        ++tested;
    }
    EXPECT_GT(tested, 5000u);
}

TEST(ContactPatches, SlidingAcrossIrregularSquareForceIsConstantAndHistoryCarriesOver) {
    // A sphere slid (and, geometrically the same for a frictionless law, rolled) along a line over
    // ~hundreds of triangles: constant normal force, and one history entry that lives throughout.
    const double R = 0.01, L = 0.2, delta = 0.05 * R;
    MeshWall wall(irregular_square(L, 0.0, 600, 11), 0);
    Probe probe(wall, R);
    double fmin = 1e300, fmax = 0.0;
    const int steps = 20000;
    std::uint32_t owners = 0, last_owner = UINT32_MAX;
    for (int s = 0; s <= steps; ++s) {
        const double a = static_cast<double>(s) / steps;
        const Vec3 x{R + a * (L - 2 * R), R + a * 0.77 * (L - 2 * R), R - delta};
        Vec3 f;
        ASSERT_EQ(probe.force_at(x, f), 1u);
        fmin = std::min(fmin, f.z);
        fmax = std::max(fmax, f.z);
        const auto e = probe.history.entries(7);
        ASSERT_EQ(e.size(), 1u);  // the entry is carried from triangle to triangle, never recreated
        if (e[0].triangle != last_owner) ++owners, last_owner = e[0].triangle;
    }
    EXPECT_GT(owners, 30u);  // it really crossed many triangles
    EXPECT_LT((fmax - fmin) / (k_spring * delta), 1e-12);
    EXPECT_NEAR(fmax, k_spring * delta, 1e-12 * k_spring * delta);
}

TEST(ContactPatches, ConvexBoxEdgesAndVerticesGiveOneContactWithTheExactDistanceForce) {
    // Outside a convex solid the distance field is d(x) = |x - clamp(x)|; the one contact must
    // give F = k (R - d) (x - clamp(x))/d everywhere, including over edges and corners.
    const Vec3 lo{0, 0, 0}, hi{0.05, 0.04, 0.03};
    const double R = 0.01;
    MeshWall wall(box(lo, hi), 0);
    Probe probe(wall, R);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-R, 0.05 + R);
    int edge_or_vertex = 0, tested = 0;
    for (int s = 0; s < 20000; ++s) {
        const Vec3 x{u(rng), u(rng) * 0.8, u(rng) * 0.6};
        const Vec3 c = clamp_to_box(x, lo, hi);
        const double d = norm(x - c);
        if (d == 0.0 || d >= R) continue;  // inside the box or out of reach
        const int clamped = (c.x != x.x) + (c.y != x.y) + (c.z != x.z);
        edge_or_vertex += clamped >= 2;
        Vec3 f;
        ASSERT_EQ(probe.force_at(x, f), 1u) << x.x << " " << x.y << " " << x.z;
        const Vec3 expected = (x - c) / d * (k_spring * (R - d));
        ASSERT_LT(norm(f - expected), 1e-9 * k_spring * R);
        ++tested;
    }
    EXPECT_GT(edge_or_vertex, 1000);
    EXPECT_GT(tested, 5000);
}

TEST(ContactPatches, ForceIsContinuousWhileRollingOverAConvexEdgeAndVertex) {
    // Path around the edge y = 0, z = hi.z at constant distance R - δ from it: |F| stays k δ;
    // then the same around the corner (lo.x, 0, hi.z) along a quarter circle in the diagonal plane.
    const Vec3 lo{0, 0, 0}, hi{0.05, 0.04, 0.03};
    const double R = 0.01, delta = 0.2 * R;
    MeshWall wall(box(lo, hi), 0);
    Probe probe(wall, R);
    for (int s = 0; s <= 2000; ++s) {
        const double phi = -0.3 + (pi / 2 + 0.6) * s / 2000.0;  // from over the top to beside the side
        const Vec3 edge_point{0.02, 0.0, hi.z};
        const Vec3 x = edge_point + Vec3{0.0, -std::sin(phi), std::cos(phi)} * (R - delta);
        const Vec3 c = clamp_to_box(x, lo, hi);
        Vec3 f;
        ASSERT_EQ(probe.force_at(x, f), 1u);
        ASSERT_NEAR(norm(f), k_spring * (R - norm(x - c)), 1e-9 * k_spring * R);
        if (phi > 0.0 && phi < pi / 2) {  // in the edge wedge: distance R - δ exactly
            ASSERT_NEAR(norm(f), k_spring * delta, 1e-9 * k_spring * R);
        }
    }
    const Vec3 corner{0.0, 0.0, hi.z};
    for (int s = 0; s <= 2000; ++s) {
        const double phi = (pi / 2) * s / 2000.0;
        const Vec3 dir = normalized(Vec3{-std::sin(phi), -std::sin(phi), std::cos(phi) + 0.3});
        const Vec3 x = corner + dir * (R - delta);
        Vec3 f;
        ASSERT_EQ(probe.force_at(x, f), 1u);
        ASSERT_NEAR(norm(f), k_spring * (R - norm(x - clamp_to_box(x, lo, hi))), 1e-9 * k_spring * R);
    }
}

TEST(ContactPatches, ConcaveCornerGivesTwoRealContacts) {
    const double R = 0.01;
    MeshWall wall(corner(0.1, 7), 0);
    Probe probe(wall, R);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(0.2 * R, 1.3 * R), uy(2 * R, 0.1 - 2 * R);
    int both = 0;
    for (int s = 0; s < 5000; ++s) {
        const Vec3 x{u(rng), uy(rng), u(rng)};
        const Vec3 expected{x.x < R ? k_spring * (R - x.x) : 0.0, 0.0, x.z < R ? k_spring * (R - x.z) : 0.0};
        const std::size_t n_expected = (x.x < R) + (x.z < R);
        Vec3 f;
        ASSERT_EQ(probe.force_at(x, f), n_expected);
        ASSERT_LT(norm(f - expected), 1e-9 * k_spring * R);
        both += n_expected == 2;
    }
    EXPECT_GT(both, 1000);
}

TEST(ContactPatches, TessellatedConcaveBarrelHasOneContactNoDoubledForceAtFacetEdges) {
    // Sphere inside a 48-facet barrel, centre at distance ρ from the axis at angle φ: facet k has
    // apothem a = R_b cos(π/n), distance to the centre a - ρ cos(φ - φ_k) with φ_k the facet's
    // mid angle; the one contact must be the deepest facet, overlap R - min_k(...).
    const double Rb = 0.1, R = 0.01, H = 0.1;
    const int n = 48;
    MeshWall wall(barrel(Rb, H, n, 4), 0);
    EXPECT_EQ(wall.patch_count(), 1u);
    Probe probe(wall, R);
    const double apothem = Rb * std::cos(pi / n);
    const double rho = apothem - 0.85 * R;
    for (int s = 0; s < 4000; ++s) {
        const double phi = 2 * pi * s / 4000.0 + 1e-4;
        const Vec3 x{rho * std::cos(phi), rho * std::sin(phi), 0.05};
        double dmin = 1e300;
        for (int k = 0; k < n; ++k) dmin = std::min(dmin, apothem - rho * std::cos(phi - 2 * pi * (k + 0.5) / n));
        Vec3 f;
        ASSERT_EQ(probe.force_at(x, f), 1u) << "phi " << phi;
        ASSERT_NEAR(norm(f), k_spring * (R - dmin), 1e-9 * k_spring * R) << "phi " << phi;
    }
}

/// Test law: normal spring, and the history counts the steps the contact has lived.
struct AgeCountingLaw {
    template <class History>
    Vec3 operator()(std::size_t, const Vec3&, const Vec3& n, double delta, const Vec3&, History& h,
                    WallMaterialPair) const {
        h.x += 1.0;
        return n * (k_spring * delta);
    }
};

TEST(ContactPatches, HistoryFollowsTheContactOverASharpConvexEdge) {
    // Top face -> edge wedge -> side face of a box (three patches' worth of owners): the contact
    // is continuous, so its history must never restart: after s steps its age is s + 1.
    const Vec3 lo{0, 0, 0}, hi{0.05, 0.04, 0.03};
    const double R = 0.01, delta = 0.2 * R;
    MeshWall wall(box(lo, hi), 0);
    TriangleGrid grid;
    grid.build(wall, 2.5 * R);
    particles::ParticleStore p;
    p.add(5, {}, {}, {}, R, 1000.0, 0);
    WallContactHistory<Vec3> history;
    WallCandidates cand;
    AgeCountingLaw law;
    std::vector<std::uint32_t> patches_seen;
    const int steps = 3000;
    for (int s = 0; s < steps; ++s) {
        // Along x on the top face, over the edge y = 0, down the side face y = 0.
        const double a = static_cast<double>(s) / steps;
        Vec3 x;
        if (a < 0.3) x = {0.01 + 0.03 * a, 0.02 * (0.3 - a) / 0.3, hi.z + R - delta};
        else if (a < 0.7) {
            const double phi = (a - 0.3) / 0.4 * (pi / 2);
            x = Vec3{0.019 + 0.01 * (a - 0.3), 0.0, hi.z} + Vec3{0, -std::sin(phi), std::cos(phi)} * (R - delta);
        } else x = {0.023, -(R - delta), hi.z - 0.02 * (a - 0.7) / 0.3};
        p.position[0] = x;
        cand.build(wall, grid, p.position, p.radius, 0.1 * R);
        p.clear_forces();
        ASSERT_EQ(evaluate_wall_contacts(wall, cand, p, history, law, s).contacts, 1u) << "step " << s;
        const auto e = history.entries(5);
        ASSERT_EQ(e.size(), 1u);
        ASSERT_EQ(e[0].value.x, s + 1.0) << "history restarted at step " << s;
        if (patches_seen.empty() || patches_seen.back() != e[0].patch) patches_seen.push_back(e[0].patch);
    }
    EXPECT_GE(patches_seen.size(), 2u);  // the owner really changed patch
}

}  // namespace
}  // namespace screwdem::walls
