// Hard case 4 of issue 3: a sphere rolling over a flat floor made of many triangles of different
// sizes and orientations (cases/stability/rolling_plane.toml), the whole pipeline: mesh file ->
// loader -> walls -> contact law -> integrator -> mesh load. After settling, the vertical force the
// sphere exerts on the mesh equals its weight m g: the sphere's centre does not accelerate
// vertically on a flat floor (Newton: F_n = m g), whatever triangle, edge or vertex lies under it.
// A spike (double-counted contact at an edge, or a missed one) breaks it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "screwdem/sim/simulation.hpp"
#include "stability_support.hpp"

using namespace screwdem;
using namespace screwdem::stability_test;

namespace {

struct PlaneMesh {
    std::vector<Vec3> v;
    std::vector<std::array<int, 3>> t;
};

/// An irregular triangulation of the plane z = 0 over [0, lx] x [0, ly]: grid lines at random
/// spacings in [1, 8] mm; each cell split along one of its diagonals at random, or into a fan of
/// four triangles around a jittered inner point (so triangle sizes span ~1:50 in area, with
/// vertices of valence 3..8). No T-junctions: cells share whole edges. Normals +z (up).
PlaneMesh irregular_plane(double lx, double ly, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> step(0.001, 0.008), unit(0.0, 1.0);
    auto lines = [&](double l) {
        std::vector<double> g{0.0};
        while (g.back() < l) g.push_back(std::min(l, g.back() + step(rng)));
        if (l - g[g.size() - 2] < 0.0005) g.erase(g.end() - 2);
        return g;
    };
    const auto gx = lines(lx), gy = lines(ly);
    PlaneMesh m;
    for (double y : gy)
        for (double x : gx) m.v.push_back({x, y, 0.0});
    const int nx = static_cast<int>(gx.size());
    auto id = [nx](int i, int j) { return j * nx + i; };
    for (int j = 0; j + 1 < static_cast<int>(gy.size()); ++j)
        for (int i = 0; i + 1 < nx; ++i) {
            const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            const double u = unit(rng);
            if (u < 0.35) {
                m.t.push_back({a, b, c});
                m.t.push_back({a, c, d});
            } else if (u < 0.7) {
                m.t.push_back({a, b, d});
                m.t.push_back({b, c, d});
            } else {
                const double fx = 0.3 + 0.4 * unit(rng), fy = 0.3 + 0.4 * unit(rng);
                m.v.push_back({gx[i] + fx * (gx[i + 1] - gx[i]), gy[j] + fy * (gy[j + 1] - gy[j]), 0.0});
                const int e = static_cast<int>(m.v.size()) - 1;
                m.t.push_back({a, b, e});
                m.t.push_back({b, c, e});
                m.t.push_back({c, d, e});
                m.t.push_back({d, a, e});
            }
        }
    return m;
}

/// ASCII STL; shared vertices are printed with the same 17 digits, so the reader welds them.
void write_ascii_stl(const std::string& path, const PlaneMesh& m) {
    std::ofstream out(path);
    out << "solid irregular_plane\n";
    char buf[160];
    for (const auto& t : m.t) {
        out << "  facet normal 0 0 1\n    outer loop\n";
        for (int k : t) {
            std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g\n", m.v[k].x, m.v[k].y, m.v[k].z);
            out << buf;
        }
        out << "    endloop\n  endfacet\n";
    }
    out << "endsolid irregular_plane\n";
}

/// Index of the triangle containing (x, y) (barycentric, inclusive), or -1.
int locate(const PlaneMesh& m, double x, double y) {
    for (std::size_t q = 0; q < m.t.size(); ++q) {
        const Vec3 &a = m.v[m.t[q][0]], &b = m.v[m.t[q][1]], &c = m.v[m.t[q][2]];
        const double d = (b.y - c.y) * (a.x - c.x) + (c.x - b.x) * (a.y - c.y);
        const double l1 = ((b.y - c.y) * (x - c.x) + (c.x - b.x) * (y - c.y)) / d;
        const double l2 = ((c.y - a.y) * (x - c.x) + (a.x - c.x) * (y - c.y)) / d;
        if (l1 >= 0 && l2 >= 0 && 1 - l1 - l2 >= 0) return static_cast<int>(q);
    }
    return -1;
}

}  // namespace

TEST(StabilityRollingPlane, NormalForceOnIrregularTriangulationEqualsWeightWithoutSpikes) {
    const auto dir = std::filesystem::temp_directory_path() / "screwdem_stability_rolling";
    std::filesystem::create_directories(dir);
    const std::string stl = (dir / "irregular_plane.stl").string();
    const auto plane = irregular_plane(0.1, 0.04, 11);
    write_ascii_stl(stl, plane);
    double a_min = 1e300, a_max = 0;
    for (const auto& t : plane.t) {
        const Vec3 &a = plane.v[t[0]], &b = plane.v[t[1]], &c = plane.v[t[2]];
        const double area = 0.5 * norm(cross(b - a, c - a));
        a_min = std::min(a_min, area);
        a_max = std::max(a_max, area);
    }
    const auto sc = load_stability_case("rolling_plane.toml", {"mesh.0.file=\"" + stl + "\""});
    sim::Simulation s(sc, 1);
    ASSERT_EQ(s.particles().size(), 1u);
    ASSERT_EQ(s.mesh_count(), 1u);
    const double R = s.particles().radius[0], m = s.particles().mass[0], g = 9.81;
    auto& ps = s.mutable_particles();
    ps.position[0] = {0.02, 0.01, R};  // touching the floor, at rest
    ps.velocity[0] = {};
    ps.angular_velocity[0] = {};
    s.invalidate_neighbours();

    // Settle 0.05 s: the contact's vertical oscillation (period ~ t_c ~ 1e-4 s, damping ratio
    // 0.22 for e = 0.5) has decayed by far more than e^-100.
    s.advance(static_cast<std::uint64_t>(0.05 / s.dt()));
    // Push: 0.1 m/s at 30° to the grid lines, so it crosses edges and vertices obliquely.
    s.mutable_particles().velocity[0] = Vec3{std::cos(pi / 6), std::sin(pi / 6), 0.0} * 0.1;
    const auto n_steps = static_cast<std::uint64_t>(0.4 / s.dt());
    double max_dev = 0.0, min_fz = 1e300, max_fz = -1e300;
    std::uint64_t not_one_contact = 0;
    int last = -1, crossings = 0;
    for (std::uint64_t k = 0; k < n_steps; ++k) {
        s.step();
        const double fz = s.mesh_load(0).first.z;  // force ON the mesh: -m g when at rest
        max_dev = std::max(max_dev, std::abs(-fz - m * g) / (m * g));
        min_fz = std::min(min_fz, -fz);
        max_fz = std::max(max_fz, -fz);
        if (s.diagnostics().wall_contacts != 1) ++not_one_contact;
        const Vec3 x = s.particles().position[0];
        const int q = locate(plane, x.x, x.y);
        if (q != last) ++crossings;
        last = q;
    }
    const Vec3 x_end = s.particles().position[0];
    std::printf(
        "[rolling plane] %zu triangles (area %.2e..%.2e m^2), %llu steps: %d triangle changes under the "
        "contact, travelled %.4f m, normal force %.9g..%.9g N vs m g = %.9g N, max |F - m g|/(m g) = %.3e, "
        "steps without exactly one contact %llu\n",
        plane.t.size(), a_min, a_max, static_cast<unsigned long long>(n_steps), crossings,
        std::hypot(x_end.x - 0.02, x_end.y - 0.01), min_fz, max_fz, m * g, max_dev,
        static_cast<unsigned long long>(not_one_contact));
    EXPECT_GT(crossings, 15) << "the test must cross many triangle edges";
    EXPECT_EQ(not_one_contact, 0u);  // one contact per smooth patch: a flat floor is one patch
    // Rolling on a flat floor: F_n = m g. The bound 1e-8 leaves room for round-off in the Hertz
    // force of a ~1e-5 m overlap (relative ~1e-10 measured) and the settling residue; a spike at an
    // edge (two contacts, or a jump of the contact point between triangles) would be O(1).
    EXPECT_LT(max_dev, 1e-8);
    EXPECT_NEAR(x_end.z, s.particles().radius[0], 0.01 * R);  // still resting on the floor
}
