// Contact history follows the stable-id pair across rebuilds, permutations, removals, insertions
// and checkpoint records, with the sign of antisymmetric quantities following the orientation.

#include "screwdem/neighbour/pair_history.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "screwdem/neighbour/verlet_neighbours.hpp"

namespace screwdem::neighbour {
namespace {

using domain::Boundary;
using domain::Box;
using particles::ParticleStore;
using IdPair = std::pair<std::uint64_t, std::uint64_t>;

constexpr double skin = 0.4e-3;

ParticleStore random_store(std::size_t n, const Box& box, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ParticleStore s;
    for (std::size_t k = 0; k < n; ++k) {
        Vec3 x;
        for (int a = 0; a < 3; ++a) x[a] = box.lo[a] + box.length(a) * u(rng);
        s.add(5 + 3 * k, x, {}, {}, 1.0e-3 * (1.0 + 2.0 * u(rng)), 2500.0, 0);
    }
    return s;
}

// A value that depends on the ordered id pair and changes sign when the ids are swapped, like a
// tangential spring ξ_ij = -ξ_ji; and a symmetric one.
Vec3 antisymmetric_value(std::uint64_t a, std::uint64_t b) {
    const double x = static_cast<double>(a), y = static_cast<double>(b);
    return {x - y, x * x - y * y, std::sin(x) - std::sin(y)};
}
double symmetric_value(std::uint64_t a, std::uint64_t b) { return static_cast<double>(a + b + a * b); }

struct PairHistory : ::testing::Test {
    Box box = [] {
        Box b;
        b.hi = {0.03, 0.03, 0.03};
        b.boundary = {Boundary::periodic, Boundary::walls, Boundary::periodic};
        return b;
    }();
    ParticleStore s = random_store(1500, box, 9);
    VerletNeighbours nb{box, skin, 3e-3};
    NeighbourList list;
    std::vector<Vec3> spring;  // non-zero only for pairs in actual contact, like a real history
    std::vector<double> plastic;
    std::map<IdPair, Vec3> expected;  // oriented (id_i, id_j) -> value

    void SetUp() override {
        nb.build(s, list);
        spring.assign(list.pair_count(), Vec3{});
        plastic.assign(list.pair_count(), 0.0);
        for (std::size_t i = 0; i + 1 < list.offset.size(); ++i)
            for (std::uint32_t p = list.offset[i]; p < list.offset[i + 1]; ++p) {
                const std::uint32_t j = list.partner[p];
                if (norm(box.minimum_image(s.position[i], s.position[j])) >= s.radius[i] + s.radius[j]) continue;
                spring[p] = antisymmetric_value(s.id[i], s.id[j]);
                plastic[p] = symmetric_value(s.id[i], s.id[j]);
                expected[{s.id[i], s.id[j]}] = spring[p];
            }
        ASSERT_GT(expected.size(), 200u);
    }

    // Every entry of the new list holds the value of its id pair in its new orientation, or zero.
    void expect_follows_ids(const NeighbourList& l, const ParticleStore& st, const std::set<std::uint64_t>& removed,
                            const std::vector<Vec3>& h, std::size_t* flipped) {
        ASSERT_EQ(h.size(), l.pair_count());
        std::size_t found = 0;
        for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
            for (std::uint32_t p = l.offset[i]; p < l.offset[i + 1]; ++p) {
                const std::uint64_t a = st.id[i], b = st.id[l.partner[p]];
                const bool same = expected.count({a, b}) > 0, reversed = expected.count({b, a}) > 0;
                if (same || reversed) {
                    EXPECT_EQ(h[p], antisymmetric_value(a, b)) << a << "-" << b;
                    ++found;
                    if (reversed && flipped) ++*flipped;
                } else {
                    EXPECT_EQ(h[p], Vec3{}) << "new pair " << a << "-" << b << " must start from zero";
                }
            }
        std::size_t surviving = 0;
        for (const auto& [k, v] : expected) surviving += !removed.count(k.first) && !removed.count(k.second);
        EXPECT_EQ(found, surviving);
    }
};

TEST_F(PairHistory, RandomPermutationRemovalAndInsertion) {
    std::vector<std::uint64_t> old_ids = s.id;
    NeighbourList old_list = list;
    // Random permutation (flips the slot order of about half the pairs), then removals, then new ones.
    std::vector<std::uint32_t> order(s.size());
    std::iota(order.begin(), order.end(), 0u);
    std::shuffle(order.begin(), order.end(), std::mt19937_64(4));
    s.permute(order);
    std::set<std::uint64_t> removed;
    for (int k = 0; k < 60; ++k) {
        removed.insert(s.id[7 * k]);
        s.swap_remove(7 * k);
    }
    for (int k = 0; k < 30; ++k) s.add(100000 + k, s.position[k] + Vec3{1e-4, 0, 0}, {}, {}, 1e-3, 2500.0, 0);
    nb.build(s, list);

    const HistoryRemap remap = HistoryRemap::pairs(old_list, old_ids, list, s.id);
    std::size_t expected_dropped = 0;
    for (std::size_t i = 0; i + 1 < old_list.offset.size(); ++i)
        for (std::uint32_t p = old_list.offset[i]; p < old_list.offset[i + 1]; ++p)
            expected_dropped += removed.count(old_ids[i]) || removed.count(old_ids[old_list.partner[p]]);
    // Positions did not change, so the only pairs lost are those of removed particles.
    EXPECT_EQ(remap.dropped(), expected_dropped);
    EXPECT_GT(expected_dropped, 0u);

    remap.apply(spring, PairSymmetry::antisymmetric);
    remap.apply(plastic, PairSymmetry::symmetric);
    std::size_t flipped = 0;
    expect_follows_ids(list, s, removed, spring, &flipped);
    EXPECT_GT(flipped, expected.size() / 4);  // the sign rule was exercised
    for (std::size_t i = 0; i + 1 < list.offset.size(); ++i)
        for (std::uint32_t p = list.offset[i]; p < list.offset[i + 1]; ++p)
            if (plastic[p] != 0.0) {
                EXPECT_EQ(plastic[p], symmetric_value(s.id[i], s.id[list.partner[p]]));
            }
}

TEST_F(PairHistory, CheckpointRecordsRoundTrip) {
    // Records of the non-zero entries, keyed by id pairs, as a checkpoint holds them.
    std::vector<PairKey> keys;
    std::vector<Vec3> values;
    const std::vector<PairKey> all = pair_keys(list, s.id);
    for (std::size_t p = 0; p < all.size(); ++p)
        if (!(spring[p] == Vec3{})) {
            keys.push_back(all[p]);
            values.push_back(spring[p]);
        }
    EXPECT_EQ(keys.size(), expected.size());
    // "Restart": the same particles in another slot order, list built afresh.
    std::vector<std::uint32_t> order(s.size());
    std::iota(order.begin(), order.end(), 0u);
    std::reverse(order.begin(), order.end());
    s.permute(order);
    nb.build(s, list);
    std::vector<Vec3> restored = values;
    HistoryRemap::pairs(keys, list, s.id).apply(restored, PairSymmetry::antisymmetric);
    std::size_t flipped = 0;
    expect_follows_ids(list, s, {}, restored, &flipped);
    EXPECT_EQ(flipped, expected.size());  // reversing all slots reverses every pair
}

TEST_F(PairHistory, PairsThatSeparatedAreDropped) {
    // Move one particle far away: its pairs leave the list and their history is dropped.
    std::vector<std::uint64_t> old_ids = s.id;
    NeighbourList old_list = list;
    std::size_t its_pairs = 0;
    for (std::size_t i = 0; i + 1 < list.offset.size(); ++i)
        for (std::uint32_t p = list.offset[i]; p < list.offset[i + 1]; ++p)
            its_pairs += (i == 0 || list.partner[p] == 0);
    ASSERT_GT(its_pairs, 0u);
    s.position[0] = {0.015, -0.5, 0.015};
    nb.build(s, list);
    const HistoryRemap remap = HistoryRemap::pairs(old_list, old_ids, list, s.id);
    EXPECT_EQ(remap.dropped(), its_pairs);
    EXPECT_EQ(remap.target_size(), list.pair_count());
}

TEST_F(PairHistory, SameSlotsMergePathEqualsIdLookupPath) {
    // Rebuild after small random moves without changing slots: the merge fast path must give what
    // the general id lookup gives (records keyed by ids take the general path).
    std::vector<std::uint64_t> old_ids = s.id;
    NeighbourList old_list = list;
    const std::vector<PairKey> keys = pair_keys(old_list, old_ids);
    std::mt19937_64 rng(12);
    std::normal_distribution<double> g(0.0, 0.3 * skin);
    for (auto& x : s.position) x = box.wrap(x + Vec3{g(rng), g(rng), g(rng)});
    nb.build(s, list);
    const HistoryRemap merged = HistoryRemap::pairs(old_list, old_ids, list, s.id);
    const HistoryRemap looked_up = HistoryRemap::pairs(keys, list, s.id);
    EXPECT_EQ(merged.dropped(), looked_up.dropped());
    EXPECT_GT(merged.dropped(), 0u);  // some pairs moved out of range
    std::vector<Vec3> a = spring, b = spring;
    merged.apply(a, PairSymmetry::antisymmetric);
    looked_up.apply(b, PairSymmetry::antisymmetric);
    EXPECT_EQ(a, b);
    std::size_t kept = 0;
    for (const Vec3& v : a) kept += !(v == Vec3{});
    EXPECT_GT(kept, expected.size() / 2);  // most contacts persist and carry their history
}

// Per-particle history (the box faces: `per` entries per slot) follows the ids through a sort, a
// removal and an insertion, and the same values come back from id-keyed records (a checkpoint).
TEST_F(PairHistory, PerParticleEntriesFollowTheirIds) {
    constexpr std::size_t per = 6;
    const std::vector<std::uint64_t> old_ids = s.id;
    auto value = [](std::uint64_t id, std::size_t q) {
        return Vec3{static_cast<double>(id), static_cast<double>(q), 1.0};
    };
    std::vector<Vec3> h(per * old_ids.size());
    std::vector<std::uint64_t> record_id;
    std::vector<std::uint32_t> record_entry;
    for (std::size_t k = 0; k < old_ids.size(); ++k)
        for (std::size_t q = 0; q < per; ++q) {
            h[per * k + q] = value(old_ids[k], q);
            record_id.push_back(old_ids[k]);
            record_entry.push_back(static_cast<std::uint32_t>(q));
        }
    std::vector<std::uint32_t> order(s.size());
    std::iota(order.begin(), order.end(), 0u);
    std::shuffle(order.begin(), order.end(), std::mt19937_64(8));
    s.permute(order);
    ASSERT_TRUE(slots_permuted(order, old_ids, s.id));
    std::vector<Vec3> sorted = h;
    HistoryRemap::particles(per, old_ids, s.id, &order).apply(sorted, PairSymmetry::antisymmetric);
    const std::uint64_t removed = s.id[3];
    s.swap_remove(3);
    s.add(900000, {}, {}, {}, 1e-3, 2500.0, 0);
    std::vector<Vec3> by_ids = h, by_records = h;
    const HistoryRemap moved = HistoryRemap::particles(per, old_ids, s.id);
    moved.apply(by_ids, PairSymmetry::antisymmetric);
    EXPECT_EQ(moved.dropped(), per);  // the removed particle's entries
    HistoryRemap::particles(per, record_id, record_entry, s.id).apply(by_records, PairSymmetry::antisymmetric);
    ASSERT_EQ(by_ids.size(), per * s.size());
    for (std::size_t k = 0; k < s.size(); ++k)
        for (std::size_t q = 0; q < per; ++q) {
            const Vec3 want = s.id[k] == 900000 ? Vec3{} : value(s.id[k], q);
            EXPECT_EQ(by_ids[per * k + q], want) << k;
            EXPECT_EQ(by_records[per * k + q], want) << k;
            if (k != 3 && k + 1 < s.size()) {
                EXPECT_EQ(sorted[per * k + q], value(s.id[k], q)) << k;
            }
        }
    for (const Vec3& v : by_ids) EXPECT_NE(v.x, static_cast<double>(removed));
}

}  // namespace
}  // namespace screwdem::neighbour
