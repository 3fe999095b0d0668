// The force loops: the pair loop over a brute-force half list against a direct sum over all
// pairs, Newton's third law for the whole system, history zeroing for pairs that separate,
// thread-count independence and bit-identical repeats, and the box walls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "screwdem/contact/pair_forces.hpp"
#include "force_test_support.hpp"
#include "screwdem/contact/wall_forces.hpp"

using namespace screwdem;
using namespace screwdem::contact;
using screwdem::contact::test::set_threads;

namespace {

using FrictionLaw = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, ConstantTorque, NoCohesion>;

struct System {
    particles::ParticleStore store;
    domain::Box box;
    neighbour::NeighbourList list;
    InteractionTable table;
};

/// Random dense polydisperse packing (overlapping), periodic in x and y, walls in z.
System make_system(int n, unsigned seed) {
    System s;
    s.box.lo = {0, 0, 0};
    s.box.hi = {0.02, 0.02, 0.02};
    s.box.boundary = {domain::Boundary::periodic, domain::Boundary::periodic, domain::Boundary::walls};
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> U(0, 1);
    for (int k = 0; k < n; ++k) {
        const Vec3 x{0.02 * U(g), 0.02 * U(g), 0.02 * U(g)};
        const Vec3 v{U(g) - 0.5, U(g) - 0.5, U(g) - 0.5};
        const Vec3 w{100 * (U(g) - 0.5), 100 * (U(g) - 0.5), 100 * (U(g) - 0.5)};
        s.store.add(k, x, v, w, 1e-3 * (1 + U(g)), 2500, k % 2);
    }
    contact::Material a{"a", 5e6, 0.3, 2500, {}}, b{"b", 2e7, 0.25, 2500, {}};
    contact::Interaction aa, ab, bb;
    aa.a = aa.b = "a";
    ab.a = "a";
    ab.b = "b";
    bb.a = bb.b = "b";
    aa.friction = 0.5;
    ab.friction = 0.3;
    bb.friction = 0.0;
    aa.rolling_friction = ab.rolling_friction = bb.rolling_friction = 0.05;
    s.table = InteractionTable({a, b}, {aa, ab, bb});
    // Brute-force half list, skin 0.2 mm.
    s.list = test::brute_force_half_list(s.store, s.box, 2e-4);
    return s;
}

LawParams params() {
    LawParams p;
    p.dt = 1e-6;
    return p;
}

}  // namespace

TEST(PairForces, MatchesDirectSumOverAllPairsAndNewtonsThirdLaw) {
    set_threads(1);
    System s = make_system(400, 3);
    PairHistory h;
    h.prepare<FrictionLaw>(s.list.pair_count());
    ForceScratch scratch;
    const ContactStats st = compute_pair_forces<FrictionLaw>({s.store, s.list, h, s.table, s.box, params()}, scratch,
                                                             {.energy = true});
    ASSERT_GT(st.contacts, 100u);

    // Direct O(N²) sum with periodic images found by shifting by ±L (not minimum_image).
    const std::size_t n = s.store.size();
    std::vector<Vec3> f(n), t(n);
    std::size_t contacts = 0;
    double energy = 0;
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j)
            for (int sx = -1; sx <= 1; ++sx)
                for (int sy = -1; sy <= 1; ++sy) {
                    const Vec3 xj = s.store.position[j] + Vec3{0.02 * sx, 0.02 * sy, 0};
                    const Vec3 d = s.store.position[i] - xj;
                    const double ri = s.store.radius[i], rj = s.store.radius[j];
                    if (norm(d) >= ri + rj) continue;
                    ContactState c;
                    c.distance = norm(d);
                    c.normal = d / c.distance;
                    c.overlap = ri + rj - c.distance;
                    c.relative_velocity = s.store.velocity[i] - s.store.velocity[j];
                    c.omega_i = s.store.angular_velocity[i];
                    c.omega_j = s.store.angular_velocity[j];
                    c.radius_i = ri;
                    c.radius_j = rj;
                    c.effective_radius = ri * rj / (ri + rj);
                    c.effective_mass = s.store.mass[i] * s.store.mass[j] / (s.store.mass[i] + s.store.mass[j]);
                    Vec3 xi{};
                    const ContactResult r = FrictionLaw::evaluate<true>(
                        c, s.table.pair(s.store.material[i], s.store.material[j]), params(), &xi, nullptr);
                    f[i] += r.force;
                    f[j] -= r.force;
                    t[i] += r.torque_i;
                    t[j] += r.torque_j;
                    ++contacts;
                    energy += r.energy;
                }
    EXPECT_EQ(st.contacts, contacts);
    EXPECT_NEAR(st.elastic_energy, energy, 1e-12 * energy);
    Vec3 total;
    double fmax = 0;
    for (std::size_t i = 0; i < n; ++i) {
        fmax = std::max(fmax, norm(f[i]));
        total += s.store.force[i];
    }
    for (std::size_t i = 0; i < n; ++i) {
        EXPECT_LT(norm(s.store.force[i] - f[i]), 1e-12 * fmax) << i;
        EXPECT_LT(norm(s.store.torque[i] - t[i]), 1e-12 * fmax * 4e-3) << i;
    }
    EXPECT_LT(norm(total), 1e-12 * fmax * n);  // F_i = -F_j for every pair

    // Pairs in the list but apart have zero history; touching frictional pairs have non-zero history.
    for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t k = s.list.offset[i]; k < s.list.offset[i + 1]; ++k) {
            const std::uint32_t j = s.list.partner[k];
            const double d = norm(s.box.minimum_image(s.store.position[i], s.store.position[j]));
            if (d >= s.store.radius[i] + s.store.radius[j]) EXPECT_EQ(h.tangential[k], Vec3{});
            else if (s.table.pair(s.store.material[i], s.store.material[j]).friction > 0)
                EXPECT_FALSE(h.tangential[k] == Vec3{});
            else EXPECT_EQ(h.tangential[k], Vec3{});  // μ = 0: the cap resets ξ to zero
        }
}

TEST(PairForces, ThreadCountIndependentAndBitIdenticalRepeats) {
    System s = make_system(600, 9);
    auto run = [&](int threads) {
        set_threads(threads);
        particles::ParticleStore store = s.store;
        PairHistory h;
        h.prepare<FrictionLaw>(s.list.pair_count());
        ForceScratch scratch;
        for (int step = 0; step < 3; ++step) {  // history carried over steps; buffers reused
            store.clear_forces();
            compute_pair_forces<FrictionLaw>({store, s.list, h, s.table, s.box, params()}, scratch);
        }
        return store;
    };
    const auto one = run(1), two = run(2), two_again = run(2);
    double fmax = 0;
    for (const auto& f : one.force) fmax = std::max(fmax, norm(f));
    for (std::size_t i = 0; i < one.size(); ++i) {
        EXPECT_LT(norm(one.force[i] - two.force[i]), 1e-13 * fmax);
        EXPECT_LT(norm(one.torque[i] - two.torque[i]), 1e-13 * fmax * 4e-3);
        EXPECT_TRUE(two.force[i] == two_again.force[i]);
        EXPECT_TRUE(two.torque[i] == two_again.torque[i]);
    }
    set_threads(1);
}

TEST(BoxWalls, FloorContactFollowsTheWallLawAndPeriodicAxesHaveNone) {
    System s = make_system(0, 1);
    // Particle 0 presses on the floor z = 0 with δ = 30 µm; particle 1 sits across the periodic x
    // face (no wall there); particle 2 touches the top face z = 0.02.
    s.store.add(0, {0.01, 0.01, 1e-3 - 3e-5}, {0.1, 0, -0.2}, {0, 50, 0}, 1e-3, 2500, 0);
    s.store.add(1, {-2e-4, 0.01, 0.01}, {}, {}, 1e-3, 2500, 0);
    s.store.add(2, {0.01, 0.01, 0.02 - 1e-3 + 1e-5}, {}, {}, 1e-3, 2500, 1);
    WallHistory h;
    h.prepare<FrictionLaw>(box_faces * s.store.size());
    const ContactStats st = compute_box_wall_forces<FrictionLaw>(s.store, s.box, 0, h, s.table, params());
    EXPECT_EQ(st.contacts, 2u);
    EXPECT_NEAR(st.max_overlap, 3e-5, 1e-15);
    // Independent evaluation of the floor contact: R* = R, m* = m, n = +z.
    const PairCoefficients& c = s.table.pair(0, 0);
    const double R = 1e-3, d = 3e-5, m = s.store.mass[0];
    const double root = std::sqrt(R * d);
    const double fn = 4.0 / 3.0 * c.youngs_eff * root * d +
                      2 * std::sqrt(5.0 / 6.0) * c.beta * std::sqrt(2 * c.youngs_eff * root * m) * (-0.2);
    EXPECT_NEAR(s.store.force[0].z, fn, 1e-12 * fn);
    // Tangential: contact point velocity v + ω × (-(R - δ/2) e_z) = 0.1 - 50 (R - δ/2) along x.
    const double vt = 0.1 - 50 * (R - d / 2);
    const double kt = 8 * c.shear_eff * root;
    const double ft_trial = kt * vt * params().dt;
    ASSERT_LT(ft_trial, 0.5 * fn);  // first step of the contact: sticking
    const double gt = -2 * std::sqrt(5.0 / 6.0) * c.beta * std::sqrt(kt * m);
    EXPECT_NEAR(s.store.force[0].x, -ft_trial - gt * vt, 1e-12 * fn);
    EXPECT_EQ(s.store.force[1], Vec3{});
    EXPECT_LT(s.store.force[2].z, 0.0);  // pushed down by the top face
    // Separating the particle zeroes its floor history.
    s.store.position[0].z = 0.5;
    compute_box_wall_forces<FrictionLaw>(s.store, s.box, 0, h, s.table, params());
    EXPECT_EQ(h.tangential[0 * box_faces + 2 * 2 + 0], Vec3{});
}

TEST(PairHistoryTransfer, FollowsIdsAndFlipsSignWithSlotOrder) {
    neighbour::NeighbourList a, b;
    a.offset = {0, 2, 2, 2};  // slot 0 paired with 1 and 2
    a.partner = {1, 2};
    PairHistory h;
    h.prepare(2, true, false);
    h.tangential[0] = {1, 0, 0};  // ids (10, 11)
    h.tangential[1] = {0, 2, 0};  // ids (10, 12)
    const std::vector<std::uint64_t> old_ids{10, 11, 12};
    // After a permutation: slots now hold ids 12, 11, 10; list pairs (0,2) = (12,10), (1,2) = (11,10).
    b.offset = {0, 1, 2, 2};
    b.partner = {2, 2};
    const std::vector<std::uint64_t> new_ids{12, 11, 10};
    // By ids (hash) and by the sort's permutation (new slot s holds old slot order[s]): the same
    // history. slots_permuted() tells the permutation from a wrong one.
    const std::vector<std::uint32_t> order{2, 1, 0}, wrong{0, 1, 2};
    EXPECT_TRUE(neighbour::slots_permuted(order, old_ids, new_ids));
    EXPECT_FALSE(neighbour::slots_permuted(wrong, old_ids, new_ids));
    for (const std::vector<std::uint32_t>* o : {static_cast<const std::vector<std::uint32_t>*>(nullptr), &order}) {
        PairHistory hh = h;
        hh.transfer(neighbour::HistoryRemap::pairs(a, old_ids, b, new_ids, o));
        ASSERT_EQ(hh.tangential.size(), 2u);
        EXPECT_EQ(hh.tangential[0], (Vec3{0, -2, 0}));
        EXPECT_EQ(hh.tangential[1], (Vec3{-1, 0, 0}));
    }
}

// A cell-order sort permutes the slots: the permutation-aware transfer (rows in parallel, no
// hashing) must give exactly what matching by ids gives, on 600 particles shuffled and moved.
TEST(PairHistoryTransfer, SortedSlotsGiveTheSameHistoryAsMatchingByIds) {
    System s = make_system(600, 22);
    const neighbour::NeighbourList old_list = s.list;
    const std::vector<std::uint64_t> old_ids = s.store.id;
    PairHistory h;
    h.prepare(old_list.pair_count(), true, true);
    std::mt19937_64 g(5);
    std::uniform_real_distribution<double> U(-1, 1);
    for (std::size_t k = 0; k < h.tangential.size(); ++k) {
        h.tangential[k] = {U(g), U(g), U(g)};
        h.rolling[k] = {U(g), U(g), U(g)};
    }
    std::vector<std::uint32_t> order(s.store.size());
    for (std::uint32_t k = 0; k < order.size(); ++k) order[k] = k;
    std::shuffle(order.begin(), order.end(), g);
    s.store.permute(order);
    ASSERT_TRUE(neighbour::slots_permuted(order, old_ids, s.store.id));
    for (auto& x : s.store.position) x += Vec3{U(g), U(g), U(g)} * 6e-4;
    const neighbour::NeighbourList new_list = test::brute_force_half_list(s.store, s.box, 2e-4);
    PairHistory by_ids = h, by_order = h;
    by_ids.transfer(neighbour::HistoryRemap::pairs(old_list, old_ids, new_list, s.store.id));
    by_order.transfer(neighbour::HistoryRemap::pairs(old_list, old_ids, new_list, s.store.id, &order));
    ASSERT_EQ(by_order.tangential.size(), new_list.pair_count());
    std::size_t kept = 0;
    for (std::size_t k = 0; k < new_list.pair_count(); ++k) {
        EXPECT_EQ(by_order.tangential[k], by_ids.tangential[k]) << k;
        EXPECT_EQ(by_order.rolling[k], by_ids.rolling[k]) << k;
        kept += !(by_ids.tangential[k] == Vec3{});
    }
    EXPECT_GT(kept, 500u);  // most pairs carried over (some with flipped sign: the shuffle reorders slots)
}

// The usual rebuild keeps every particle in its slot (no sort, insertion or removal in between):
// history is then moved by merging each new row with the old row of the same slot. Against a
// direct search of the old list: pairs present in both keep their tangential and rolling values,
// new pairs start at zero, pairs that left are dropped; lists of 600 particles before and after
// a random move, so rows gain and lose partners.
TEST(PairHistoryTransfer, SameSlotsMergeRowsAndMatchADirectSearch) {
    System s = make_system(600, 21);
    const neighbour::NeighbourList old_list = s.list;
    PairHistory h;
    h.prepare(old_list.pair_count(), true, true);
    std::mt19937_64 g(4);
    std::uniform_real_distribution<double> U(-1, 1);
    for (std::size_t k = 0; k < h.tangential.size(); ++k) {
        h.tangential[k] = {U(g), U(g), U(g)};
        h.rolling[k] = {U(g), U(g), U(g)};
    }
    const PairHistory before = h;
    for (auto& x : s.store.position) x += Vec3{U(g), U(g), U(g)} * 6e-4;
    const neighbour::NeighbourList new_list = test::brute_force_half_list(s.store, s.box, 2e-4);
    h.transfer(neighbour::HistoryRemap::pairs(old_list, s.store.id, new_list, s.store.id));
    ASSERT_EQ(h.tangential.size(), new_list.pair_count());
    ASSERT_EQ(h.rolling.size(), new_list.pair_count());
    std::size_t kept = 0, fresh = 0;
    for (std::size_t i = 0; i + 1 < new_list.offset.size(); ++i)
        for (std::uint32_t k = new_list.offset[i]; k < new_list.offset[i + 1]; ++k) {
            const std::uint32_t j = new_list.partner[k];
            Vec3 t, r;
            bool found = false;
            for (std::uint32_t q = old_list.offset[i]; q < old_list.offset[i + 1]; ++q)
                if (old_list.partner[q] == j) {
                    t = before.tangential[q];
                    r = before.rolling[q];
                    found = true;
                }
            kept += found;
            fresh += !found;
            EXPECT_EQ(h.tangential[k], t) << "pair " << i << "-" << j;
            EXPECT_EQ(h.rolling[k], r) << "pair " << i << "-" << j;
        }
    EXPECT_GT(kept, 500u);                   // most pairs survive the move
    EXPECT_GT(fresh, 50u);                   // and some are new
    EXPECT_LT(kept, old_list.pair_count());  // and some old ones left
}
