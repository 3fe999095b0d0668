// Broad phase: the body-frame grid finds exactly the brute-force candidate set for random
// particles around a rotated and shifted mesh, a list built earlier stays valid (same contacts
// as a fresh brute-force search) while particle + wall displacement stays below the skin, and
// rows refreshed particle by particle (WallCandidates::refresh) give, at every step of a turning
// mesh with slow and fast particles and slot changes, the contacts of a search over all triangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "screwdem/walls/mesh_wall.hpp"
#include "screwdem/walls/triangle_grid.hpp"
#include "screwdem/walls/wall_candidates.hpp"
#include "screwdem/walls/wall_contacts.hpp"
#include "test_meshes.hpp"

namespace screwdem::walls {
namespace {

using namespace testing;

/// A mesh with long thin triangles (barrel) plus small ones (irregular lid) in one part.
TriangleMesh mixed_mesh() {
    TriangleMesh m = barrel(0.05, 0.2, 40, 3);
    const TriangleMesh lid = irregular_square(0.06, 0.1, 300, 4);
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    for (const Vec3& v : lid.vertices) m.vertices.push_back(v - Vec3{0.03, 0.03, 0.0});
    for (const auto& t : lid.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    return m;
}

struct Cloud {
    std::vector<Vec3> x;
    std::vector<double> r;
};

Cloud random_cloud(int n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.09, 0.09), uz(-0.05, 0.25), ur(0.002, 0.006);
    Cloud c;
    for (int i = 0; i < n; ++i) {
        c.x.push_back({u(rng), u(rng), uz(rng)});
        c.r.push_back(ur(rng));
    }
    return c;
}

WallMotion turning_motion() {
    WallMotion m;
    m.axis_point = {0.01, 0.0, 0.0};
    m.axis_direction = {0.1, 0.2, 1.0};
    m.angular_velocity = 2.0;
    m.velocity = {0.01, -0.02, 0.03};
    return m;
}

TEST(BroadPhase, GridCandidatesEqualBruteForceAroundRotatedMesh) {
    MeshWall wall(mixed_mesh(), 0, turning_motion());
    wall.move_to(0.77);  // turned by 1.54 rad and shifted
    const Cloud c = random_cloud(3000, 1);
    const double skin = 0.002;
    for (double cell : {0.004, 0.016, 0.1}) {
        TriangleGrid grid;
        grid.build(wall, cell);
        WallCandidates fast;
        fast.build(wall, grid, c.x, c.r, skin);
        const WallCandidates brute = all_pairs_candidates(wall, c.x, c.r, skin);
        ASSERT_EQ(fast.size(), brute.size());
        for (std::size_t i = 0; i < c.x.size(); ++i)
            ASSERT_TRUE(std::ranges::equal(fast.of(i), brute.of(i))) << "cell " << cell << " particle " << i;
        EXPECT_GT(brute.pair_count(), 500u);  // the test really exercises candidates
    }
}

TEST(BroadPhase, ListStaysValidWhileDisplacementsStayBelowSkin) {
    MeshWall wall(mixed_mesh(), 0, turning_motion());
    wall.move_to(0.3);
    Cloud c = random_cloud(3000, 2);
    const double skin = 0.004;
    TriangleGrid grid;
    grid.build(wall, 0.012);
    WallCandidates list;
    list.build(wall, grid, c.x, c.r, skin);
    // Move particles by up to skin/4 and the wall until its bound reaches skin/2: total < skin.
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (Vec3& x : c.x) {
        Vec3 d{u(rng), u(rng), u(rng)};
        x += normalized(d) * (0.25 * skin);
    }
    double t = 0.3;
    while (wall.max_displacement_since_build() < 0.5 * skin) wall.move_to(t += 1e-4);
    wall.move_to(t - 1e-4);
    ASSERT_LT(wall.max_displacement_since_build(), 0.5 * skin);
    const WallCandidates brute = all_pairs_candidates(wall, c.x, c.r, 0.0);
    std::vector<WallContact> a, b;
    std::size_t contacts = 0;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        const Vec3 xb = wall.pose().to_body(c.x[i]);
        find_contacts(wall, xb, c.r[i], list.of(i), a);
        find_contacts(wall, xb, c.r[i], brute.of(i), b);
        ASSERT_EQ(a.size(), b.size()) << "particle " << i;
        for (std::size_t k = 0; k < a.size(); ++k) {
            ASSERT_EQ(a[k].triangle, b[k].triangle);
            ASSERT_EQ(a[k].distance, b[k].distance);
        }
        contacts += a.size();
    }
    EXPECT_GT(contacts, 100u);
}

/// The contacts of every particle from its candidate row against those from all triangles.
std::size_t expect_contacts_of_all_triangles(const MeshWall& wall, const WallCandidates& rows, const Cloud& c, int step) {
    const WallCandidates all = all_pairs_candidates(wall, c.x, c.r, 0.0);
    std::vector<WallContact> a, b;
    std::size_t contacts = 0;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        const Vec3 xb = wall.pose().to_body(c.x[i]);
        find_contacts(wall, xb, c.r[i], rows.of(i), a);
        find_contacts(wall, xb, c.r[i], all.of(i), b);
        EXPECT_EQ(a.size(), b.size()) << "step " << step << " particle " << i;
        if (a.size() != b.size()) return contacts;
        for (std::size_t k = 0; k < a.size(); ++k) {
            EXPECT_EQ(a[k].triangle, b[k].triangle) << "step " << step << " particle " << i;
            EXPECT_EQ(a[k].distance, b[k].distance) << "step " << step << " particle " << i;
        }
        contacts += a.size();
    }
    return contacts;
}

TEST(BroadPhase, RowsRefreshedPerParticleFindEveryContactAtEveryStep) {
    // A turning, shifting mesh; most particles creep (0.05 skin per step), one in ten flies at
    // 0.6 skin per step, so its row is rebuilt every other step and the others' rarely. Every
    // 20 steps the slots change (a permutation, a removal, an insertion), as at a neighbour
    // rebuild. At every step every contact must be the one found against all triangles.
    WallMotion motion = turning_motion();
    motion.angular_velocity = 4.0;  // rad/s: 0.1 skin per step at 0.05 m from the axis
    MeshWall wall(mixed_mesh(), 0, motion);
    Cloud c = random_cloud(600, 7);
    const double skin = 0.002, dt = 1e-3;
    TriangleGrid grid;
    grid.build(wall, 2.0 * (0.006 + skin));
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Vec3> v(c.x.size());
    for (std::size_t i = 0; i < v.size(); ++i)
        v[i] = normalized(Vec3{u(rng), u(rng), u(rng)}) * ((i % 10 == 0 ? 0.6 : 0.05) * skin / dt);
    WallCandidates rows;
    rows.build(wall, grid, c.x, c.r, skin);
    std::size_t contacts = 0, rebuilt = 0;
    for (int step = 1; step <= 80; ++step) {
        wall.move_to(step * dt);
        for (std::size_t i = 0; i < c.x.size(); ++i) c.x[i] += v[i] * dt;
        if (step % 20 == 0) {
            // New slot s holds old slot old_of[s]: reversed, the last particle removed, one added.
            std::vector<std::uint32_t> old_of;
            Cloud moved;
            std::vector<Vec3> vel;
            for (std::size_t s = c.x.size() - 1; s-- > 0;) {
                old_of.push_back(static_cast<std::uint32_t>(s));
                moved.x.push_back(c.x[s]);
                moved.r.push_back(c.r[s]);
                vel.push_back(v[s]);
            }
            old_of.push_back(no_old_slot);
            moved.x.push_back(wall.pose().to_world(Vec3{0.0, 0.05, 0.1}));
            moved.r.push_back(0.004);
            vel.push_back({0.0, 0.0, -0.5 * skin / dt});
            rows.follow_slots(old_of);
            c = moved;
            v = vel;
        }
        rebuilt += rows.refresh(wall, grid, c.x, c.r, skin, step % 2 == 0 ? 2 : 1);
        contacts += expect_contacts_of_all_triangles(wall, rows, c, step);
        if (HasFailure()) return;
    }
    EXPECT_GT(contacts, 1000u);                 // the test really exercises contacts,
    EXPECT_LT(rebuilt, 80u * c.x.size() / 2);   // rows are not all rebuilt at every step,
    EXPECT_GT(rebuilt, 80u * c.x.size() / 40);  // but the flyers' are, often
}

TEST(BroadPhase, RestoredRowsEqualTheRowsTheyWereBuiltAs) {
    MeshWall wall(mixed_mesh(), 0, turning_motion());
    Cloud c = random_cloud(1000, 9);
    const double skin = 0.002;
    TriangleGrid grid;
    grid.build(wall, 0.016);
    WallCandidates rows;
    rows.build(wall, grid, c.x, c.r, skin);
    for (int step = 1; step <= 30; ++step) {
        wall.move_to(0.01 * step);
        for (Vec3& x : c.x) x += Vec3{0.0002, 0.0, -0.0001};
        rows.refresh(wall, grid, c.x, c.r, skin);
    }
    WallCandidates again;
    again.restore(wall, grid, rows.reference, c.r, skin);
    ASSERT_EQ(again.size(), rows.size());
    for (std::size_t i = 0; i < c.x.size(); ++i) {
        ASSERT_TRUE(std::ranges::equal(again.of(i), rows.of(i))) << "particle " << i;
        ASSERT_EQ(again.allowance[i], rows.allowance[i]) << "particle " << i;
    }
}

}  // namespace
}  // namespace screwdem::walls
