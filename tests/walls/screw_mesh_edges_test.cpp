// The two edge configurations of the LIGGGHTS "screw" reference meshes where screwdem and
// LIGGGHTS 3.8 count wall contacts differently (issue 7; "Comparison with LIGGGHTS 3.8" in
// include/screwdem/walls/wall_contacts.hpp): the shallow convex edges of the 32-facet shaft (11.25° between facets) and the
// shallow concave creases of the 64-facet barrel (5.625°). Expected forces come from 2D
// point–segment distances in the cross-section (the facets are long along x), not from the code.
#include <gtest/gtest.h>

#include <cmath>

#include "screwdem/core/constants.hpp"
#include "screwdem/walls/reference_law.hpp"
#include "screwdem/walls/triangle_grid.hpp"

namespace screwdem::walls {
namespace {

constexpr double k_spring = 1e5;  // N/m
constexpr double R = 0.002;       // m, the reference particles

/// Facets k0 .. k0+count-1 of a regular n-gon prism of circumradius rho about the x axis, for
/// x in [0, L], two triangles per facet (vertices on the circumradius, as make_screw_stl.py).
TriangleMesh prism_facets(int n, double rho, double L, int k0, int count) {
    TriangleMesh m;
    m.name = "prism";
    for (int k = k0; k <= k0 + count; ++k) {
        const double phi = 2.0 * pi * k / n;
        m.vertices.push_back({0.0, rho * std::cos(phi), rho * std::sin(phi)});
        m.vertices.push_back({L, rho * std::cos(phi), rho * std::sin(phi)});
    }
    for (int f = 0; f < count; ++f) {
        const auto a = static_cast<std::uint32_t>(2 * f), b = a + 1, c = a + 2, d = a + 3;
        m.triangles.push_back({a, c, d});
        m.triangles.push_back({a, d, b});
    }
    return m;
}

/// Distance from 2D point p to segment [a, b] and the closest point.
double segment_distance(double py, double pz, double ay, double az, double by, double bz, double& cy, double& cz) {
    const double ey = by - ay, ez = bz - az;
    const double t = std::clamp(((py - ay) * ey + (pz - az) * ez) / (ey * ey + ez * ez), 0.0, 1.0);
    cy = ay + t * ey;
    cz = az + t * ez;
    return std::hypot(py - cy, pz - cz);
}

/// Full pipeline (grid, candidates, narrow phase, evaluation) with the linear normal law.
struct Probe {
    MeshWall wall;
    TriangleGrid grid;
    particles::ParticleStore p;
    WallContactHistory<Vec3> history;
    std::uint64_t step = 0;

    explicit Probe(const TriangleMesh& m) : wall(m, 0) {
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

TEST(ScrewMeshEdges, ShaftConvexEdgeGivesOneContactWithTheExactDistanceForce) {
    // Two facets of the 32-gon shaft (r_s = 8 mm) meeting at the edge at angle 2π/32. Sphere
    // centres outside, over facet A near the edge, over the edge wedge and over facet B, at
    // distances R - δ with δ up to 40 µm. Where the centre is over facet A and within R of the
    // shared edge, LIGGGHTS 3.8 adds an edge contact of facet B (when B owns the edge) on top of
    // the face contact; the surface distance has one minimum there, so one contact is right.
    const int n = 32;
    const double rho = 0.008, L = 0.02;
    Probe probe(prism_facets(n, rho, L, 0, 2));
    const double a0 = 0.0, a1 = 2 * pi / n, a2 = 4 * pi / n;
    const double y0 = rho * std::cos(a0), z0 = rho * std::sin(a0), y1 = rho * std::cos(a1), z1 = rho * std::sin(a1),
                 y2 = rho * std::cos(a2), z2 = rho * std::sin(a2);
    int tested = 0, near_edge_over_face = 0;
    for (double delta : {5e-6, 2e-5, 4e-5})
        for (int s = -40; s <= 40; ++s) {
            // polar angle around the edge vertex direction a1, from a1 - 0.1 to a1 + 0.1 rad
            const double phi = a1 + 0.0025 * s;
            // place the centre at distance R - delta from the surface: search the radius along phi
            double lo = rho * 0.5, hi = rho + 2 * R;
            auto surf = [&](double r, double& cy, double& cz) {
                const double py = r * std::cos(phi), pz = r * std::sin(phi);
                double c1y, c1z, c2y, c2z;
                const double d1 = segment_distance(py, pz, y0, z0, y1, z1, c1y, c1z);
                const double d2 = segment_distance(py, pz, y1, z1, y2, z2, c2y, c2z);
                if (d1 <= d2) {
                    cy = c1y;
                    cz = c1z;
                    return d1;
                }
                cy = c2y;
                cz = c2z;
                return d2;
            };
            double cy = 0, cz = 0;
            for (int it = 0; it < 200; ++it) {
                const double mid = 0.5 * (lo + hi);
                (surf(mid, cy, cz) < R - delta ? lo : hi) = mid;
            }
            const double r = 0.5 * (lo + hi);
            const double d = surf(r, cy, cz);
            const Vec3 x{0.5 * L, r * std::cos(phi), r * std::sin(phi)};
            // is the shared edge also within R while the closest point is inside a facet?
            const double d_edge = std::hypot(x.y - y1, x.z - z1);
            if (d_edge < R && d_edge > d + 1e-9) ++near_edge_over_face;
            Vec3 f;
            ASSERT_EQ(probe.force_at(x, f), 1u) << "phi=" << phi << " delta=" << delta;
            const Vec3 dir = normalized(Vec3{0.0, x.y - cy, x.z - cz});
            const Vec3 expect = dir * (k_spring * (R - d));
            EXPECT_NEAR(f.x, expect.x, 1e-9 * k_spring * R);
            EXPECT_NEAR(f.y, expect.y, 1e-9 * k_spring * R);
            EXPECT_NEAR(f.z, expect.z, 1e-9 * k_spring * R);
            ++tested;
        }
    EXPECT_EQ(tested, 3 * 81);
    EXPECT_GT(near_edge_over_face, 30);  // the LIGGGHTS double-count configuration really occurs
}

TEST(ScrewMeshEdges, BarrelConcaveCreaseGivesOneContactAtTheDeeperFacet) {
    // Inside two facets of the 64-gon barrel (R_b = 25 mm, 5.625° crease). A centre near the
    // crease overlaps both facets; the mesh approximates one smooth cylinder, so screwdem keeps one
    // contact, the deeper facet (merge rule, wall_contacts.hpp): F = k (R - min(d_A, d_B)). LIGGGHTS
    // 3.8 applies both face contacts (force up to twice as large at a crease).
    const int n = 64;
    const double rho = 0.025, L = 0.02;
    Probe probe(prism_facets(n, rho, L, 0, 2));
    const double a0 = 0.0, a1 = 2 * pi / n, a2 = 4 * pi / n;
    const double y0 = rho * std::cos(a0), z0 = rho * std::sin(a0), y1 = rho * std::cos(a1), z1 = rho * std::sin(a1),
                 y2 = rho * std::cos(a2), z2 = rho * std::sin(a2);
    int both = 0;
    for (double delta : {5e-6, 2e-5, 4e-5})
        for (int s = -20; s <= 20; ++s) {
            const double phi = a1 + 0.002 * s;
            // centre on the ray phi at distance R - delta from the nearer facet plane (inside)
            double lo = rho - 2 * R, hi = rho;
            double d1 = 0, d2 = 0, c1y, c1z, c2y, c2z;
            for (int it = 0; it < 200; ++it) {
                const double mid = 0.5 * (lo + hi);
                d1 = segment_distance(mid * std::cos(phi), mid * std::sin(phi), y0, z0, y1, z1, c1y, c1z);
                d2 = segment_distance(mid * std::cos(phi), mid * std::sin(phi), y1, z1, y2, z2, c2y, c2z);
                (std::min(d1, d2) > R - delta ? lo : hi) = mid;
            }
            const double r = 0.5 * (lo + hi);
            d1 = segment_distance(r * std::cos(phi), r * std::sin(phi), y0, z0, y1, z1, c1y, c1z);
            d2 = segment_distance(r * std::cos(phi), r * std::sin(phi), y1, z1, y2, z2, c2y, c2z);
            const Vec3 x{0.5 * L, r * std::cos(phi), r * std::sin(phi)};
            if (d1 < R && d2 < R) ++both;
            Vec3 f;
            ASSERT_EQ(probe.force_at(x, f), 1u) << "phi=" << phi;
            // on the bisector (d1 = d2) either facet is the deeper one
            const Vec3 ca{0.5 * L, c1y, c1z}, cb{0.5 * L, c2y, c2z};
            const double err_a = norm(f - normalized(x - ca) * (k_spring * (R - d1)));
            const double err_b = norm(f - normalized(x - cb) * (k_spring * (R - d2)));
            const double tie = 1e-12;
            const double err = d1 < d2 - tie ? err_a : d2 < d1 - tie ? err_b : std::min(err_a, err_b);
            EXPECT_NEAR(err, 0.0, 1e-9 * k_spring * R) << "phi=" << phi;
        }
    EXPECT_GT(both, 20);  // the crease configuration really occurs
}

}  // namespace
}  // namespace screwdem::walls
