// The locality measure that decides when particles are re-sorted by cell (neighbour/locality.hpp):
// far pairs counted by hand, the far fraction of a random slot order against the probability that
// two uniformly random slots of N lie more than w apart, ((N - w)(N - w - 1)) / (N (N - 1)), and
// the decision (sorted order: no sort; shuffled: sort; few particles: never).

#include "screwdem/neighbour/locality.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "screwdem/neighbour/verlet_neighbours.hpp"

namespace screwdem::neighbour {
namespace {

// A list from explicit pairs (i < j) over n slots.
NeighbourList list_of(std::size_t n, std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs) {
    std::sort(pairs.begin(), pairs.end());
    NeighbourList l;
    l.offset.assign(n + 1, 0);
    for (const auto& [i, j] : pairs) {
        ++l.offset[i + 1];
        l.partner.push_back(j);
    }
    std::partial_sum(l.offset.begin(), l.offset.end(), l.offset.begin());
    return l;
}

TEST(Locality, FarPairsCountedByHand) {
    // Window 4096: 5000 - 0 and 4097 - 0 are far; 4096 - 0 and 4097 - 1 are not (more than w apart).
    const NeighbourList l = list_of(6000, {{0, 1}, {0, 5000}, {0, 4097}, {0, 4096}, {1, 4097}});
    EXPECT_DOUBLE_EQ(far_pair_fraction(l, 4096), 2.0 / 5.0);
    EXPECT_DOUBLE_EQ(far_pair_fraction(l, 10), 4.0 / 5.0);
    EXPECT_DOUBLE_EQ(far_pair_fraction(NeighbourList{}, 4096), 0.0);

    // An order that puts slot 5000 next to 0 and 4097 next to 1 removes both far pairs.
    std::vector<std::uint32_t> order(6000);
    std::iota(order.begin(), order.end(), 0u);
    std::swap(order[2], order[5000]);  // new slot 2 holds old 5000
    std::swap(order[3], order[4097]);  // new slot 3 holds old 4097
    const Locality at_2pct = measure_locality(l, order, {4096, 0.02});
    EXPECT_DOUBLE_EQ(at_2pct.far_now, 0.4);
    EXPECT_DOUBLE_EQ(at_2pct.far_sorted, 0.0);  // 0-2, 0-3, 0-4096 (now 4096 apart), 1-3
    EXPECT_TRUE(at_2pct.decayed);
    EXPECT_FALSE(measure_locality(l, order, {4096, 0.5}).decayed);  // 0.4 is within a tolerance of 0.5
    EXPECT_THROW((void)measure_locality(l, std::vector<std::uint32_t>(5), {}), std::invalid_argument);
}

// A random bed of n beads in a walled box, its list, and the cell order of its slots.
struct Bed {
    particles::ParticleStore store;
    NeighbourList list;
    std::vector<std::uint32_t> order;
};

Bed bed(std::size_t n, bool shuffled) {
    domain::Box box;
    box.lo = {0.0, 0.0, 0.0};
    box.hi = {0.05, 0.05, 0.05};
    box.boundary = {domain::Boundary::walls, domain::Boundary::walls, domain::Boundary::walls};
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 0.05);
    Bed b;
    for (std::size_t k = 0; k < n; ++k) b.store.add(k + 1, {u(rng), u(rng), u(rng)}, {}, {}, 0.001, 2500.0, 0);
    VerletNeighbours nb(box, 0.0002, 0.001);
    b.store.permute(nb.cell_order(b.store));  // as the simulation starts: in cell order
    if (shuffled) {
        std::vector<std::uint32_t> p(n);
        std::iota(p.begin(), p.end(), 0u);
        std::shuffle(p.begin(), p.end(), rng);
        b.store.permute(p);
    }
    nb.build(b.store, b.list);
    b.order = nb.cell_order(b.store);
    return b;
}

TEST(Locality, SortedBedKeepsItsOrderShuffledBedIsSorted) {
    const std::size_t n = 20000;
    const std::uint32_t w = 4096;
    const Bed sorted = bed(n, false), shuffled = bed(n, true);
    ASSERT_GT(sorted.list.pair_count(), 20000u);

    // Sorted: the cell order of a sorted store is itself (a stable counting sort), nothing to gain.
    const Locality ls = measure_locality(sorted.list, sorted.order, {w, 0.02});
    EXPECT_DOUBLE_EQ(ls.far_now, ls.far_sorted);
    EXPECT_FALSE(ls.decayed);

    // Shuffled: slots of a pair are two uniform random slots of n; the sorted order gets back
    // (within the ties inside a cell) the far fraction of the sorted bed.
    const double expected = double(n - w) * double(n - w - 1) / (double(n) * double(n - 1));  // 0.6326
    const Locality lr = measure_locality(shuffled.list, shuffled.order, {w, 0.02});
    EXPECT_NEAR(lr.far_now, expected, 0.01);
    EXPECT_NEAR(lr.far_sorted, ls.far_now, 0.01);
    EXPECT_TRUE(lr.decayed);
}

TEST(Locality, FewParticlesHaveNoFarPairs) {
    const Bed b = bed(4000, true);  // all slots within 4096 of each other
    ASSERT_GT(b.list.pair_count(), 100u);
    const Locality l = measure_locality(b.list, b.order, {4096, 0.0});
    EXPECT_EQ(l.far_now, 0.0);
    EXPECT_FALSE(l.decayed);
    EXPECT_GT(far_pair_fraction(b.list, 100), 0.5);  // the same list with a small window: mostly far
}

}  // namespace
}  // namespace screwdem::neighbour
