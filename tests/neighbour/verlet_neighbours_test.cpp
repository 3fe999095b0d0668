// Linked cells versus all pairs (identical pair sets), the rebuild criterion, cell ordering, and
// the per-particle policies (kinematic skins, renewal of the movers' pairs, slots followed without
// a build) against all pairs at every step.

#include "screwdem/neighbour/verlet_neighbours.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <random>
#include <set>
#include <string>

#include "screwdem/core/error.hpp"
#include "screwdem/neighbour/brute_force.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::neighbour {
namespace {

using domain::Boundary;
using domain::Box;
using particles::ParticleStore;

// N spheres with radii uniform in [r_min, ratio r_min], centres uniform in the box grown by
// `outside` [m] on every side, ids 1000 + 7k (sparse, so ids are not slots).
ParticleStore random_store(std::size_t n, const Box& box, double r_min, double ratio, std::uint64_t seed,
                           double outside = 0.0) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ParticleStore s;
    s.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
        Vec3 x;
        for (int a = 0; a < 3; ++a) x[a] = box.lo[a] - outside + (box.length(a) + 2 * outside) * u(rng);
        s.add(1000 + 7 * k, x, {}, {}, r_min * (1.0 + (ratio - 1.0) * u(rng)), 2500.0, 0);
    }
    return s;
}

Box make_box(Vec3 lo, Vec3 hi, Boundary bx, Boundary by, Boundary bz) {
    Box b;
    b.lo = lo;
    b.hi = hi;
    b.boundary = {bx, by, bz};
    return b;
}

// The CSR invariants of the half list: offsets monotone, partners strictly ascending and > row.
void expect_well_formed(const NeighbourList& list, std::size_t n) {
    ASSERT_EQ(list.offset.size(), n + 1);
    EXPECT_EQ(list.offset.front(), 0u);
    EXPECT_EQ(list.offset.back(), list.partner.size());
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t p = list.offset[i]; p < list.offset[i + 1]; ++p) {
            EXPECT_GT(list.partner[p], i);
            if (p > list.offset[i]) {
                EXPECT_GT(list.partner[p], list.partner[p - 1]);
            }
        }
}

struct Configuration {
    std::string name;
    Box box;
    double outside;  // particles up to this far outside the box [m]
};
void PrintTo(const Configuration& c, std::ostream* os) { *os << c.name; }

// Radii 1..3 mm (ratio 3), skin 0.5 mm: cut-off 2 R_max + skin = 6.5 mm.
constexpr double r_min = 1.0e-3, ratio = 3.0, skin = 0.5e-3, rc = 2 * 3.0e-3 + 0.5e-3;

std::vector<Configuration> configurations() {
    const Boundary P = Boundary::periodic, W = Boundary::walls, O = Boundary::open;
    return {
        {"walls", make_box({0, 0, 0}, {0.04, 0.03, 0.05}, W, W, W), 0.0},
        {"walls_outside", make_box({0, 0, 0}, {0.04, 0.03, 0.05}, W, W, W), 0.5 * rc},
        {"open_far_outside", make_box({-0.02, 0, 0}, {0.02, 0.03, 0.05}, O, O, O), 3.0 * rc},
        {"periodic_x", make_box({0, 0, 0}, {0.04, 0.03, 0.05}, P, W, W), 0.0},
        {"periodic_xy", make_box({-0.02, -0.01, 0}, {0.02, 0.02, 0.05}, P, P, W), 0.0},
        {"periodic_xyz", make_box({0, 0, 0}, {0.04, 0.03, 0.05}, P, P, P), 0.0},
        // Exactly two cut-offs: two cells, the two stencil images of the other cell coincide.
        {"periodic_two_cutoffs", make_box({0, 0, 0}, {2 * rc, 0.03, 2 * rc}, P, W, P), 0.0},
        // 2.9 cut-offs: still two cells of 1.45 r_c; one axis of one cell (non-periodic).
        {"periodic_short_thin", make_box({0, 0, 0}, {2.9 * rc, 0.03, 0.9 * rc}, P, P, W), 0.0},
        // Unwrapped positions up to half a cut-off beyond the periodic faces.
        {"periodic_unwrapped", make_box({0, 0, 0}, {0.04, 0.03, 0.05}, P, P, P), 0.5 * rc},
    };
}

class AgainstAllPairs : public ::testing::TestWithParam<Configuration> {};

TEST_P(AgainstAllPairs, IdenticalPairSets) {
    const Configuration& c = GetParam();
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        // About 0.3 solid fraction of mean-radius spheres: many pairs per particle.
        ParticleStore s = random_store(1500, c.box, r_min, ratio, seed, c.outside);
        VerletNeighbours nb(c.box, skin, r_min * ratio);
        NeighbourList list;
        nb.build(s, list);
        expect_well_formed(list, s.size());
        const auto reference = brute_force_pairs(s, c.box, skin);
        ASSERT_GT(reference.size(), 500u) << "configuration too sparse to test anything";
        EXPECT_EQ(sorted_pairs(list), reference) << c.name << " seed " << seed;
    }
}

TEST_P(AgainstAllPairs, ParticlesOnPeriodicFaces) {
    // Centres exactly on lo, exactly on hi (the same physical plane) and one ulp inside hi.
    const Configuration& c = GetParam();
    ParticleStore s = random_store(600, c.box, r_min, ratio, 11, c.outside);
    std::mt19937_64 rng(5);
    for (std::size_t k = 0; k < s.size(); k += 3) {
        const int a = static_cast<int>(rng() % 3);
        const int which = static_cast<int>(rng() % 3);
        s.position[k][a] = which == 0 ? c.box.lo[a] : (which == 1 ? c.box.hi[a] : std::nextafter(c.box.hi[a], 0.0));
    }
    VerletNeighbours nb(c.box, skin, r_min * ratio);
    NeighbourList list;
    nb.build(s, list);
    expect_well_formed(list, s.size());
    EXPECT_EQ(sorted_pairs(list), brute_force_pairs(s, c.box, skin)) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Boxes, AgainstAllPairs, ::testing::ValuesIn(configurations()),
                         [](const auto& info) { return info.param.name; });

TEST(VerletNeighbours, RejectsPeriodicAxisShorterThanTwoCutoffs) {
    const Box ok = make_box({0, 0, 0}, {2 * rc, 1, 1}, Boundary::periodic, Boundary::walls, Boundary::walls);
    EXPECT_NO_THROW(VerletNeighbours(ok, skin, 3e-3));
    const Box bad = make_box({0, 0, 0}, {1.99 * rc, 1, 1}, Boundary::periodic, Boundary::walls, Boundary::walls);
    EXPECT_THROW(VerletNeighbours(bad, skin, 3e-3), InputError);
    EXPECT_THROW(VerletNeighbours(ok, 0.0, 3e-3), InputError);
    EXPECT_THROW(VerletNeighbours(ok, skin, -1.0), InputError);
}

TEST(VerletNeighbours, LargerRadiusThanAnnouncedRegrowsCells) {
    const Box box = make_box({0, 0, 0}, {0.05, 0.05, 0.05}, Boundary::periodic, Boundary::walls, Boundary::walls);
    ParticleStore s = random_store(1200, box, r_min, ratio, 3);
    VerletNeighbours nb(box, skin, 1.0e-3);  // announced 1 mm, actual up to 3 mm
    NeighbourList list;
    nb.build(s, list);
    EXPECT_GE(nb.max_radius(), 2.9e-3);
    EXPECT_EQ(sorted_pairs(list), brute_force_pairs(s, box, skin));
}

TEST(VerletNeighbours, NonFinitePositionDoesNotCrash) {
    const Box box = make_box({0, 0, 0}, {0.05, 0.05, 0.05}, Boundary::periodic, Boundary::open, Boundary::walls);
    ParticleStore s = random_store(300, box, r_min, ratio, 4);
    s.position[7] = {std::nan(""), 0.01, std::numeric_limits<double>::infinity()};
    VerletNeighbours nb(box, skin, 3e-3);
    NeighbourList list;
    nb.build(s, list);
    EXPECT_EQ(sorted_pairs(list), brute_force_pairs(s, box, skin));
    EXPECT_TRUE(nb.needs_rebuild(s));  // a NaN displacement must never count as "small"
}

#ifdef SCREWDEM_HAVE_OPENMP
TEST(VerletNeighbours, ListIndependentOfThreadCount) {
    const Box box = make_box({0, 0, 0}, {0.06, 0.06, 0.06}, Boundary::periodic, Boundary::periodic, Boundary::walls);
    ParticleStore s = random_store(9000, box, r_min, ratio, 8);
    VerletNeighbours nb(box, skin, 3e-3);
    NeighbourList one, two;
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    nb.build(s, one);
    omp_set_num_threads(2);
    nb.build(s, two);
    omp_set_num_threads(saved);
    EXPECT_EQ(one.offset, two.offset);
    EXPECT_EQ(one.partner, two.partner);
}
#endif

class RebuildCriterion : public ::testing::Test {
protected:
    Box box = make_box({0, 0, 0}, {0.04, 0.04, 0.04}, Boundary::periodic, Boundary::walls, Boundary::walls);
    ParticleStore s = random_store(500, box, r_min, ratio, 21);
    VerletNeighbours nb{box, skin, 3e-3};
    NeighbourList list;
    void SetUp() override { nb.build(s, list); }
};

TEST_F(RebuildCriterion, FreshAndInvalidatedAndResized) {
    VerletNeighbours fresh(box, skin, 3e-3);
    EXPECT_TRUE(fresh.needs_rebuild(s));
    EXPECT_FALSE(nb.needs_rebuild(s));
    nb.invalidate();
    EXPECT_TRUE(nb.needs_rebuild(s));
    nb.build(s, list);
    s.swap_remove(3);
    EXPECT_TRUE(nb.needs_rebuild(s));
}

TEST_F(RebuildCriterion, OneParticleMayMoveAlmostTheWholeSkin) {
    // Only particle 5 moved: an unlisted pair (gap ≥ skin) involving it closes by at most δ1.
    const Vec3 x0 = s.position[5];
    s.position[5] = x0 + Vec3{0.0, 0.99 * skin, 0.0};
    EXPECT_FALSE(nb.needs_rebuild(s));
    s.position[5] = x0 + Vec3{0.0, 1.01 * skin, 0.0};
    EXPECT_TRUE(nb.needs_rebuild(s));
}

TEST_F(RebuildCriterion, TwoParticlesEachHalfTheSkin) {
    // Two particles moving towards each other close their gap by δ1 + δ2.
    s.position[1] += Vec3{0.49 * skin, 0.0, 0.0};
    s.position[2] += Vec3{0.0, 0.0, -0.49 * skin};
    EXPECT_FALSE(nb.needs_rebuild(s));
    s.position[2] += Vec3{0.0, 0.0, -0.02 * skin};
    s.position[1] += Vec3{0.02 * skin, 0.0, 0.0};
    EXPECT_TRUE(nb.needs_rebuild(s));
    const DisplacementBound d = nb.displacements(s);
    EXPECT_NEAR(d.largest, 0.51 * skin, 1e-12);
    EXPECT_NEAR(d.second, 0.51 * skin, 1e-12);
}

TEST_F(RebuildCriterion, WallDisplacementCounts) {
    s.position[9] += Vec3{0.0, 0.3 * skin, 0.0};
    EXPECT_FALSE(nb.needs_rebuild(s, 0.69 * skin));
    EXPECT_TRUE(nb.needs_rebuild(s, 0.71 * skin));
}

TEST_F(RebuildCriterion, WrappingAcrossPeriodicFaceIsASmallMove) {
    // A particle just below hi moves +0.4 skin and is wrapped to just above lo by the integrator.
    s.position[4].x = box.hi.x - 0.1 * skin;
    nb.build(s, list);
    s.position[4].x = box.wrap(s.position[4] + Vec3{0.4 * skin, 0, 0}).x;
    ASSERT_LT(s.position[4].x, box.lo.x + skin);
    EXPECT_FALSE(nb.needs_rebuild(s));
    EXPECT_NEAR(nb.displacements(s).largest, 0.4 * skin, 1e-12);
    // And the other way: just above lo, moving -0.4 skin, wrapped to just below hi.
    s.position[4].x = box.lo.x + 0.1 * skin;
    nb.build(s, list);
    s.position[4].x = box.wrap(s.position[4] - Vec3{0.4 * skin, 0, 0}).x;
    ASSERT_GT(s.position[4].x, box.hi.x - skin);
    EXPECT_FALSE(nb.needs_rebuild(s));
    EXPECT_NEAR(nb.displacements(s).largest, 0.4 * skin, 1e-12);
}

TEST(VerletNeighbours, NoContactMissedWhileCriterionHolds) {
    // Random walk of every particle; rebuild only when the criterion says so. At every step each
    // pair in actual contact (|d| < R_i + R_j) must be in the list.
    const Box box = make_box({0, 0, 0}, {0.03, 0.03, 0.03}, Boundary::periodic, Boundary::periodic, Boundary::walls);
    ParticleStore s = random_store(1200, box, r_min, ratio, 31);
    VerletNeighbours nb(box, skin, 3e-3);
    NeighbourList list;
    nb.build(s, list);
    std::mt19937_64 rng(2);
    std::normal_distribution<double> g(0.0, 0.04 * skin);
    std::set<SlotPair> first_contacts;
    for (const auto& p : brute_force_pairs(s, box, 0.0)) first_contacts.insert(p);
    std::size_t new_contacts = 0;
    for (int step = 0; step < 80; ++step) {
        for (auto& x : s.position) x = box.wrap(x + Vec3{g(rng), g(rng), g(rng)});
        if (nb.needs_rebuild(s)) nb.build(s, list);
        const auto listed = sorted_pairs(list);
        const std::set<SlotPair> in_list(listed.begin(), listed.end());
        for (const auto& p : brute_force_pairs(s, box, 0.0)) {
            ASSERT_TRUE(in_list.count(p)) << "contact " << p.first << "-" << p.second << " missed at step " << step;
            new_contacts += first_contacts.count(p) == 0;
        }
    }
    EXPECT_GT(nb.build_count(), 3u);  // the walk did trigger rebuilds
    EXPECT_GT(new_contacts, 100u);    // and contacts formed that were not there at the first build
}

TEST(VerletNeighbours, CellOrderIsAPermutationSortedByCell) {
    const Box box = make_box({0, 0, 0}, {0.04, 0.03, 0.05}, Boundary::periodic, Boundary::walls, Boundary::open);
    ParticleStore s = random_store(2000, box, r_min, ratio, 17, 0.01);
    VerletNeighbours nb(box, skin, 3e-3);
    NeighbourList before, after;
    nb.build(s, before);
    const auto order = nb.cell_order(s);
    ASSERT_EQ(order.size(), s.size());
    std::vector<int> seen(s.size(), 0);
    for (auto k : order) ++seen.at(k);
    for (int c : seen) EXPECT_EQ(c, 1);
    std::vector<std::uint64_t> old_id = s.id;
    s.permute(order);
    for (std::size_t k = 1; k < s.size(); ++k)
        EXPECT_LE(nb.sort_grid().index_of(nb.sort_grid().wrap(s.position[k - 1])),
                  nb.sort_grid().index_of(nb.sort_grid().wrap(s.position[k])));
    nb.build(s, after);
    // Same pairs of ids as before the permutation.
    std::set<std::pair<std::uint64_t, std::uint64_t>> a, b;
    for (const auto& [i, j] : sorted_pairs(before)) a.insert(std::minmax(old_id[i], old_id[j]));
    for (const auto& [i, j] : sorted_pairs(after)) b.insert(std::minmax(s.id[i], s.id[j]));
    EXPECT_EQ(a, b);
}

TEST(VerletNeighbours, SparseGridOverTheParticlesListsTheSamePairs) {
    // A small bed in the corner of a large open box, with strays outside the box: the cells cover
    // the particles' bounding box, not the box, and the list equals all pairs.
    const Box box = make_box({-0.1, -0.1, -0.1}, {0.2, 0.2, 0.3}, Boundary::open, Boundary::walls, Boundary::open);
    const Box corner = make_box({0.15, -0.1, -0.1}, {0.2, -0.07, -0.06}, Boundary::open, Boundary::open, Boundary::open);
    ParticleStore s = random_store(1500, corner, r_min, ratio, 5, 0.004);
    VerletNeighbours nb(box, skin, 3e-3);
    NeighbourList list;
    nb.build(s, list);
    expect_well_formed(list, s.size());
    EXPECT_EQ(sorted_pairs(list), brute_force_pairs(s, box, skin));
    EXPECT_LT(nb.grid().size(), 20 * s.size());  // cells follow the particles (the box has 10^6)
}

/// Every pair of `store` in contact (|d| < R_i + R_j) is in `list`.
::testing::AssertionResult every_contact_listed(const ParticleStore& store, const Box& box, const NeighbourList& list) {
    const auto listed = sorted_pairs(list);
    const std::set<SlotPair> in_list(listed.begin(), listed.end());
    for (const auto& p : brute_force_pairs(store, box, 0.0))
        if (!in_list.count(p))
            return ::testing::AssertionFailure() << "contact " << p.first << "-" << p.second << " missed";
    return ::testing::AssertionSuccess();
}

TEST(VerletNeighbours, KinematicSkinsRenewalAndFollowedSlotsMissNoContact) {
    // A bed creeping at 2 mm/s and beads falling through it at up to 1 m/s (the hopper's case),
    // dt = 2e-5 s. Each step: slot changes every 7 steps (one bead removed by swap, one appended
    // above the bed) followed without a build; renew_movers() when the criterion asks, a build
    // only when it refuses. At every step every contact must be listed, and the list must equal a
    // fresh build at the reference positions with the same allowances (what a restart repeats).
    const Box box = make_box({0, 0, 0}, {0.05, 0.05, 0.1}, Boundary::open, Boundary::open, Boundary::walls);
    const Box bed = make_box({0, 0, 0}, {0.05, 0.05, 0.03}, Boundary::open, Boundary::open, Boundary::open);
    ParticleStore s = random_store(900, bed, r_min, ratio, 41);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0), up(0.0, 1.0);
    const double dt = 2e-5;
    std::uint64_t next_id = 1;
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.velocity[i] = Vec3{u(rng), u(rng), u(rng)} * 0.002;
        if (i % 15 == 0) s.velocity[i] = Vec3{0.1 * u(rng), 0.1 * u(rng), -0.3 - 0.7 * up(rng)};  // fallers
    }
    VerletNeighbours nb(box, skin, 3e-3);
    nb.set_kinematic_skins(true);
    nb.track_wall_margin(false);
    NeighbourList list;
    nb.build(s, list);
    EXPECT_GT(*std::max_element(nb.allowances().begin(), nb.allowances().end()), skin);  // fallers got more
    for (int step = 1; step <= 300; ++step) {
        for (std::size_t i = 0; i < s.size(); ++i) {
            s.position[i] += s.velocity[i] * dt;
            // Fallers that reach the floor come back at the top (a swap-removal and an append).
            if (s.position[i].z < 0.0) s.position[i].z += 0.03;
        }
        if (step % 7 == 0) {
            s.swap_remove(static_cast<std::size_t>(step * 13) % s.size());
            s.add(next_id++, {0.05 * up(rng), 0.05 * up(rng), 0.031}, {0.0, 0.0, -0.5}, {}, r_min * 2.0, 2500.0, 0);
            if (!nb.follow_slots(s, list)) nb.build(s, list);
        }
        if (nb.needs_rebuild(s) && !nb.renew_movers(s, list)) nb.build(s, list);
        ASSERT_FALSE(nb.needs_rebuild(s)) << "step " << step;
        expect_well_formed(list, s.size());
        ASSERT_TRUE(every_contact_listed(s, box, list)) << "step " << step;
        if (step % 10 == 0) {
            ParticleStore at_reference = s;
            at_reference.position = nb.positions_at_build();
            VerletNeighbours fresh(box, skin, 3e-3);
            NeighbourList again;
            fresh.build(at_reference, again, nb.allowances());
            ASSERT_EQ(again.offset, list.offset) << "step " << step;
            ASSERT_EQ(again.partner, list.partner) << "step " << step;
        }
    }
    EXPECT_GT(nb.follow_count(), 30u);  // the policies were exercised:
    EXPECT_GT(nb.renew_count(), 5u);
    EXPECT_LT(nb.build_count(), 30u);  // and did replace most builds
}

}  // namespace
}  // namespace screwdem::neighbour
