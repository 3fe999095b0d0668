// No tunnelling: a sphere moving 0.2 R per step hits a thin plate (a closed box 1 mm thick) on a
// face, on a face diagonal, on the rim edge and on a corner vertex, with a linear spring whose
// stiffness gives ω dt = 1/3.5 (stable velocity Verlet, peak overlap v/ω = 0.7 R, so the far face
// also comes within reach). It must end on the side it came from, with its kinetic energy not
// grown (elastic law: restitution 1 up to the O((ω dt)^2) Verlet error).
#include <gtest/gtest.h>

#include <cmath>

#include "screwdem/walls/reference_law.hpp"
#include "screwdem/walls/triangle_grid.hpp"
#include "test_meshes.hpp"

namespace screwdem::walls {
namespace {

using namespace testing;

struct Outcome {
    Vec3 x, v;
    double max_overlap = 0.0;
    int rebuilds = 0;
};

Outcome fire(MeshWall& plate, const Vec3& x0, const Vec3& direction, double R, double dt) {
    particles::ParticleStore p;
    p.add(1, x0, normalized(direction) * (0.2 * R / dt), {}, R, 2500.0, 0);
    const double m = p.mass[0];
    const double omega = 1.0 / (3.5 * dt);
    LinearNormalWallLaw law{&p, m * omega * omega, 0.0};
    const double skin = 0.5 * R;
    TriangleGrid grid;
    grid.build(plate, 2 * (R + skin));
    WallCandidates cand;
    WallContactHistory<Vec3> history;
    Outcome out;
    Vec3 x_build = p.position[0];
    cand.build(plate, grid, p.position, p.radius, skin);
    const auto forces = [&](std::uint64_t step) {
        p.clear_forces();
        const auto s = evaluate_wall_contacts(plate, cand, p, history, law, step);
        out.max_overlap = std::max(out.max_overlap, s.max_relative_overlap);
    };
    forces(0);
    for (std::uint64_t step = 1; step <= 400; ++step) {
        p.velocity[0] += p.force[0] * (0.5 * dt / m);
        p.position[0] += p.velocity[0] * dt;
        if (norm(p.position[0] - x_build) + plate.max_displacement_since_build() > 0.5 * skin) {
            cand.build(plate, grid, p.position, p.radius, skin);
            x_build = p.position[0];
            ++out.rebuilds;
        }
        forces(step);
        p.velocity[0] += p.force[0] * (0.5 * dt / m);
    }
    out.x = p.position[0];
    out.v = p.velocity[0];
    return out;
}

TEST(Tunnelling, FastSphereBouncesOffThinPlateFacesEdgesAndVertices) {
    const double R = 0.002, t = 0.001, L = 0.04, dt = 1e-5;
    const Vec3 lo{0, 0, -t}, hi{L, L, 0};
    MeshWall plate(box(lo, hi), 0);
    const double v0 = 0.2 * R / dt;
    struct Shot {
        Vec3 target, direction;
    };
    const Shot shots[] = {
        {{0.013, 0.021, 0.0}, {0, 0, -1}},      // top face
        {{0.02, 0.02, 0.0}, {0.1, -0.05, -1}},  // on the top face's diagonal
        {{0.02, 0.02, -t}, {0, 0, 1}},          // bottom face, from below
        {{L, 0.02, -0.5 * t}, {-1, 0, 0}},      // rim edge face-on (1 mm tall side face)
        {{L, 0.02, 0.0}, {-1, 0, -1}},          // convex rim edge, 45°
        {{L, L, 0.0}, {-1, -1, -1}},            // corner vertex
    };
    for (const Shot& s : shots) {
        const Vec3 d = normalized(s.direction);
        const Vec3 x0 = s.target - d * (R + 40 * 0.2 * R);  // 40 steps of free flight
        const Outcome o = fire(plate, x0, d, R, dt);
        // Side it came from: the centre is back on the approach side of the impact point and
        // outside the plate's reach.
        EXPECT_LT(dot(o.x - s.target, d), -R) << "shot " << s.target.x << " " << s.target.z;
        EXPECT_GT(norm(o.x - clamp_to_box(o.x, lo, hi)), R);
        EXPECT_LE(norm(o.v), v0 * 1.02);
        EXPECT_GT(norm(o.v), v0 * 0.9);  // it bounced rather than got stuck
        EXPECT_LT(o.max_overlap, 0.75);  // analytic peak v0/ω = 0.7 R (face-on)
        EXPECT_GT(o.rebuilds, 5);
    }
}

}  // namespace
}  // namespace screwdem::walls
