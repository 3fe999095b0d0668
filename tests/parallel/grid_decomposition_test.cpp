// Grid of rank boxes (parallel/grid_decomposition.hpp): the shape with the smallest cut area,
// ownership and distances, against values worked out by hand.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "screwdem/parallel/grid_decomposition.hpp"

using namespace screwdem;

TEST(GridDims, SmallestCutAreaForTheExtent) {
    // A long feeder (0.5 x 0.05 x 0.05 m): every cut across its axis (area 0.0025 m^2 each).
    EXPECT_EQ(parallel::grid_dims(4, {0.5, 0.05, 0.05}), (std::array<int, 3>{4, 1, 1}));
    // A cube: 8 ranks as 2 x 2 x 2 (3 cuts of L^2) rather than 8 x 1 x 1 (7 cuts) or 4 x 2 x 1 (4).
    EXPECT_EQ(parallel::grid_dims(8, {0.1, 0.1, 0.1}), (std::array<int, 3>{2, 2, 2}));
    // A flat bed 0.2 x 0.2 x 0.05: 4 ranks as 2 x 2 x 1 (2 cuts of 0.01 m^2) rather than 4 slabs
    // along x (3 cuts of 0.01) or along z (3 cuts of 0.04).
    EXPECT_EQ(parallel::grid_dims(4, {0.2, 0.2, 0.05}), (std::array<int, 3>{2, 2, 1}));
    // A prime count can only be slabs: across the longest extent.
    EXPECT_EQ(parallel::grid_dims(3, {0.1, 0.3, 0.1}), (std::array<int, 3>{1, 3, 1}));
    EXPECT_EQ(parallel::grid_dims(6, {0.1, 0.1, 0.1}, 2), (std::array<int, 3>{1, 1, 6}));
    EXPECT_EQ(parallel::grid_dims(1, {0.1, 0.1, 0.1}), (std::array<int, 3>{1, 1, 1}));
}

TEST(Grid, OwnerAndDistanceOfATwoByTwoGrid) {
    domain::Box box;
    box.lo = {0, 0, 0};
    box.hi = {2, 2, 1};
    box.boundary = {domain::Boundary::periodic, domain::Boundary::walls, domain::Boundary::walls};
    const parallel::Grid g = parallel::equal_grid(box, {2, 2, 1});
    ASSERT_EQ(g.count(), 4);
    // Rank = i + 2 j.
    EXPECT_EQ(g.owner({0.5, 0.5, 0.5}), 0);
    EXPECT_EQ(g.owner({1.5, 0.5, 0.5}), 1);
    EXPECT_EQ(g.owner({0.5, 1.5, 0.5}), 2);
    EXPECT_EQ(g.owner({1.5, 1.5, 0.5}), 3);
    for (int r = 0; r < 4; ++r) EXPECT_EQ(g.rank_of(g.cell_of(r)), r);
    // (0.9, 0.8): 0.1 from rank 1's box in x, 0.2 from rank 2's in y, both from rank 3's.
    const Vec3 x{0.9, 0.8, 0.5};
    EXPECT_DOUBLE_EQ(g.distance(x, 0), 0.0);
    EXPECT_NEAR(g.distance(x, 1), 0.1, 1e-15);
    EXPECT_NEAR(g.distance(x, 2), 0.2, 1e-15);
    EXPECT_NEAR(g.distance(x, 3), std::hypot(0.1, 0.2), 1e-15);
    // x periodic: (0.05, 0.5) is 0.05 from rank 1's box across the boundary (x = 2 ≡ 0).
    EXPECT_NEAR(g.distance({0.05, 0.5, 0.5}, 1), 0.05, 1e-15);
}
