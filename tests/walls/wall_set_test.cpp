// WallSet: two meshes (a fixed floor and a rotating paddle) through the set give the same forces
// as evaluating each mesh alone, the loads series records what the meshes felt, and Newton's
// third law holds for the set as a whole; two threads give the same particle forces and history
// bit for bit as one.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "screwdem/walls/reference_law.hpp"
#include "screwdem/walls/wall_set.hpp"
#include "test_meshes.hpp"

namespace screwdem::walls {
namespace {

using namespace testing;

// The scene of these tests: a fixed irregular floor and a paddle turning at 3 rad/s about a
// vertical axis through the floor's centre.
struct FloorAndPaddle {
    WallMotion spin = [] {
        WallMotion m;
        m.axis_point = {0.05, 0.05, 0.0};
        m.axis_direction = {0.0, 0.0, 1.0};
        m.angular_velocity = 3.0;
        return m;
    }();
    TriangleMesh floor_mesh = irregular_square(0.1, 0.0, 200, 8);
    TriangleMesh paddle_mesh = box({0.02, 0.045, 0.0}, {0.08, 0.055, 0.02});
    void add_to(WallSet<Vec3>& set) const {
        set.add(MeshWall(floor_mesh, 1), 0.012);
        set.add(MeshWall(paddle_mesh, 1, spin), 0.012);
    }
};

TEST(WallSet, SetEqualsSumOfSingleMeshesAndBalancesForces) {
    const FloorAndPaddle scene;
    const WallMotion& spin = scene.spin;
    WallSet<Vec3> set;
    scene.add_to(set);
    set.move_to(0.2);

    particles::ParticleStore p;
    std::mt19937 rng(6);
    std::uniform_real_distribution<double> u(0.01, 0.09), uz(0.002, 0.012);
    for (std::uint64_t i = 0; i < 300; ++i) p.add(i, {u(rng), u(rng), uz(rng)}, {}, {}, 0.004, 2500.0, 0);
    LinearNormalWallLaw law{&p, 1e4, 0.0};
    set.rebuild(p, 0.001, 0);
    const auto stats = set.evaluate(p, law, 0);
    set.record_loads(0.2);
    ASSERT_GT(stats.contacts, 50u);
    const std::vector<Vec3> f_set = p.force;

    // Each mesh alone, by hand.
    std::vector<Vec3> f_sum(p.size());
    for (std::size_t w = 0; w < set.size(); ++w) {
        MeshWall alone(w == 0 ? scene.floor_mesh : scene.paddle_mesh, 1, w == 0 ? WallMotion{} : spin);
        alone.move_to(0.2);
        TriangleGrid grid;
        grid.build(alone, 0.05);
        WallCandidates cand;
        cand.build(alone, grid, p.position, p.radius, 0.0);
        WallContactHistory<Vec3> history;
        p.clear_forces();
        evaluate_wall_contacts(alone, cand, p, history, law, 0);
        for (std::size_t i = 0; i < p.size(); ++i) f_sum[i] += p.force[i];
    }
    Vec3 total, wall_total;
    for (std::size_t i = 0; i < p.size(); ++i) {
        ASSERT_LT(norm(f_set[i] - f_sum[i]), 1e-12 * (1.0 + norm(f_sum[i])));
        total += f_set[i];
    }
    for (std::size_t w = 0; w < set.size(); ++w) {
        ASSERT_EQ(set[w].loads.time.size(), 1u);
        wall_total += set[w].loads.force[0];
    }
    EXPECT_LT(norm(total + wall_total), 1e-12 * norm(total) + 1e-15);
    set.move_to(0.25);
    EXPECT_EQ(set[0].wall.max_displacement_since_build(), 0.0);  // the floor is fixed
    EXPECT_EQ(set.max_displacement_since_build(), set[1].wall.max_displacement_since_build());
    // Paddle corner farthest from the axis: ρ = sqrt(0.03² + 0.005²); turned by 3 × 0.05 rad.
    EXPECT_NEAR(set.max_displacement_since_build(), 2 * std::sqrt(0.03 * 0.03 + 0.005 * 0.005) * std::sin(0.075), 1e-15);
}

// A law with history (a tangential-like spring ξ += v_rel dt) to follow through the threads.
struct SpringWallLaw {
    const particles::ParticleStore* p;
    double k, kt, dt;
    Vec3 operator()(std::size_t slot, const Vec3&, const Vec3& n, double delta, const Vec3& wall_velocity, Vec3& h,
                    WallMaterialPair) const {
        h += (p->velocity[slot] - wall_velocity) * dt;
        return n * (k * delta) - h * kt;
    }
};

// The parallel path (narrow phase and laws over particle ranges, history lookup serial in slot
// order) against the serial one over 40 steps of moving particles and a turning paddle: every
// particle's force and torque bit-identical, histories identical, mesh loads equal to rounding.
TEST(WallSet, TwoThreadsEqualOneThreadBitForBit) {
    const FloorAndPaddle scene;
    WallSet<Vec3> one, two;
    scene.add_to(one);
    scene.add_to(two);
    particles::ParticleStore p1;
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(0.01, 0.09), uz(0.002, 0.012), uv(-0.2, 0.2);
    for (std::uint64_t i = 0; i < 1500; ++i)
        p1.add(i, {u(rng), u(rng), uz(rng)}, {uv(rng), uv(rng), uv(rng)}, {}, 0.003, 2500.0, 0);
    particles::ParticleStore p2 = p1;
    const double dt = 1e-4;
    const SpringWallLaw law1{&p1, 1e4, 2e3, dt}, law2{&p2, 1e4, 2e3, dt};
    std::size_t contacts = 0;
    for (std::uint64_t step = 0; step < 40; ++step) {
        for (WallSet<Vec3>* s : {&one, &two}) {
            s->move_to(static_cast<double>(step) * dt);
            if (step % 10 == 0) s->rebuild(s == &one ? p1 : p2, 0.002, step);
        }
        p1.clear_forces();
        p2.clear_forces();
        SpringWallLaw l1 = law1, l2 = law2;
        const auto a = one.evaluate(p1, l1, step, false, 1);
        const auto b = two.evaluate(p2, l2, step, false, 2);
        ASSERT_EQ(a.contacts, b.contacts);
        ASSERT_EQ(a.max_relative_overlap, b.max_relative_overlap);
        contacts += a.contacts;
        for (std::size_t i = 0; i < p1.size(); ++i) {
            ASSERT_EQ(p1.force[i], p2.force[i]) << "particle " << i << " step " << step;
            ASSERT_EQ(p1.torque[i], p2.torque[i]) << "particle " << i << " step " << step;
        }
        for (std::size_t w = 0; w < one.size(); ++w) {
            const WallLoads& la = one[w].wall.loads();
            const WallLoads& lb = two[w].wall.loads();
            EXPECT_LT(norm(la.force - lb.force), 1e-12 * (1.0 + norm(la.force)));
            EXPECT_LT(norm(la.torque - lb.torque), 1e-12 * (1.0 + norm(la.torque)));
        }
        for (std::size_t i = 0; i < p1.size(); ++i) {
            p1.position[i] += p1.velocity[i] * dt;
            p2.position[i] += p2.velocity[i] * dt;
        }
    }
    EXPECT_GT(contacts, 4000u);
    for (std::size_t w = 0; w < one.size(); ++w)
        for (std::uint64_t id = 0; id < p1.size(); ++id) {
            const auto ea = one[w].history.entries(id), eb = two[w].history.entries(id);
            ASSERT_EQ(ea.size(), eb.size());
            for (std::size_t k = 0; k < ea.size(); ++k) {
                EXPECT_EQ(ea[k].value, eb[k].value);
                EXPECT_EQ(ea[k].triangle, eb[k].triangle);
            }
        }
}

}  // namespace
}  // namespace screwdem::walls
