// Slab cuts and ownership (parallel/slab_decomposition.hpp) against values worked out by hand.
#include <gtest/gtest.h>

#include <vector>

#include "screwdem/parallel/communicator.hpp"
#include "screwdem/parallel/slab_decomposition.hpp"

using namespace screwdem;

namespace {

domain::Box box_x(double lo, double hi, bool periodic) {
    domain::Box b;
    b.lo = {lo, 0, 0};
    b.hi = {hi, 1, 1};
    b.boundary = {periodic ? domain::Boundary::periodic : domain::Boundary::walls, domain::Boundary::walls,
                  domain::Boundary::walls};
    return b;
}

}  // namespace

TEST(SlabDecomposition, EqualSlabsOwnerAndDistance) {
    const auto s = parallel::equal_slabs(box_x(0, 4, false), 0, 4);
    ASSERT_EQ(s.count(), 4);
    EXPECT_EQ(s.owner(0.0), 0);
    EXPECT_EQ(s.owner(0.999), 0);
    EXPECT_EQ(s.owner(1.0), 1);
    EXPECT_EQ(s.owner(3.5), 3);
    EXPECT_EQ(s.owner(4.0), 3);   // the closed end belongs to the last slab
    EXPECT_EQ(s.owner(-0.1), 0);  // outside a closed axis: clamped
    EXPECT_EQ(s.owner(4.2), 3);
    EXPECT_DOUBLE_EQ(s.distance(0.5, 0), 0.0);
    EXPECT_DOUBLE_EQ(s.distance(0.5, 1), 0.5);
    EXPECT_DOUBLE_EQ(s.distance(0.5, 3), 2.5);  // closed: no way round
}

TEST(SlabDecomposition, PeriodicAxisWrapsOwnerAndDistance) {
    const auto s = parallel::equal_slabs(box_x(0, 4, true), 0, 4);
    EXPECT_EQ(s.owner(4.25), 0);  // wrapped into [0, 4)
    EXPECT_EQ(s.owner(-0.25), 3);
    EXPECT_DOUBLE_EQ(s.distance(0.5, 3), 0.5);  // across the boundary: 0.5 - 0 = 0.5 to x = 4 ≡ 0
    EXPECT_DOUBLE_EQ(s.distance(3.75, 0), 0.25);
    EXPECT_DOUBLE_EQ(s.distance(0.5, 2), 1.5);  // 2 - 0.5 direct, 0.5 + (4 - 3) round: both 1.5
}

TEST(SlabDecomposition, CutsSplitTheWorkEqually) {
    // 8 bins over [0, 8): all work in bins 0..1 (100 each) and 6 (200): total 400, halves at 200.
    std::vector<std::uint64_t> work(8, 0);
    work[0] = 100;
    work[1] = 100;
    work[6] = 200;
    const auto s = parallel::balanced_slabs(box_x(0, 8, false), 0, 2, work);
    // Cumulative work reaches 200 at the end of bin 1: the cut is at x = 2.
    EXPECT_DOUBLE_EQ(s.cut[1], 2.0);
    const auto s4 = parallel::balanced_slabs(box_x(0, 8, false), 0, 4, work);
    EXPECT_DOUBLE_EQ(s4.cut[1], 1.0);  // 100 of 400: end of bin 0
    EXPECT_DOUBLE_EQ(s4.cut[2], 2.0);  // 200
    EXPECT_DOUBLE_EQ(s4.cut[3], 6.5);  // 300: half-way through bin 6
    EXPECT_DOUBLE_EQ(s4.cut[4], 8.0);
}

TEST(SlabDecomposition, NoWorkGivesEqualSlabsAndImbalanceIsMaxOverMean) {
    const std::vector<std::uint64_t> none(16, 0);
    const auto s = parallel::balanced_slabs(box_x(0, 3, false), 0, 3, none);
    EXPECT_DOUBLE_EQ(s.cut[1], 1.0);
    EXPECT_DOUBLE_EQ(s.cut[2], 2.0);
    EXPECT_DOUBLE_EQ(parallel::imbalance(std::vector<double>{1, 1, 2}), 1.5);
    EXPECT_DOUBLE_EQ(parallel::imbalance(std::vector<double>{2, 2}), 1.0);
}

TEST(SlabDecomposition, LongestAxisAndWorkBins) {
    domain::Box b;
    b.lo = {0, 0, 0};
    b.hi = {1, 3, 2};
    EXPECT_EQ(parallel::longest_axis(b), 1);
    const auto s = parallel::equal_slabs(box_x(0, 4, false), 0, 2);
    EXPECT_EQ(parallel::work_bin(s, 0.0, 8), 0u);
    EXPECT_EQ(parallel::work_bin(s, 3.99, 8), 7u);
    EXPECT_EQ(parallel::work_bin(s, 4.0, 8), 7u);
}

TEST(SerialCommunicator, IsOneRankAndExchangeKeepsOwnData) {
    parallel::SerialCommunicator c;
    EXPECT_EQ(c.rank(), 0);
    EXPECT_EQ(c.size(), 1);
    std::vector<std::vector<double>> send{{1.0, 2.0}}, received;
    c.exchange(send, received);
    ASSERT_EQ(received.size(), 1u);
    EXPECT_EQ(received[0], send[0]);
}
