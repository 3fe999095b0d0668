// Putting the running sums of a checkpoint back: all or nothing, by size.
#include "screwdem/core/running_sums.hpp"

#include <gtest/gtest.h>

using namespace screwdem;

TEST(RunningSums, RestoresSumsAndCountWhenBothSizesFit) {
    std::uint64_t n = 0;
    std::vector<double> a(2, 0.0), b(3, 0.0);
    EXPECT_TRUE(core::restore_sums_if_sized(n, 7, a, {1, 2}, b, {3, 4, 5}));
    EXPECT_EQ(n, 7u);
    EXPECT_EQ(a, (std::vector<double>{1, 2}));
    EXPECT_EQ(b, (std::vector<double>{3, 4, 5}));
}

TEST(RunningSums, ChangesNothingWhenEitherSizeDiffers) {
    std::uint64_t n = 1;
    std::vector<double> a{9, 9}, b{8};
    EXPECT_FALSE(core::restore_sums_if_sized(n, 7, a, {1, 2}, b, {3, 4}));  // b's size differs
    EXPECT_FALSE(core::restore_sums_if_sized(n, 7, a, {1}, b, {3}));        // a's size differs
    EXPECT_EQ(n, 1u);
    EXPECT_EQ(a, (std::vector<double>{9, 9}));
    EXPECT_EQ(b, (std::vector<double>{8}));
}
