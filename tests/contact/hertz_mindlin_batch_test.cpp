// The vectorised Hertz–Mindlin batch kernel against the composed law, one contact at a time. Each
// batch lane runs the composed law's own code, but the batch file alone is compiled with FMA
// contraction and scatters its forces pair by pair (the composed loop sums a row in registers),
// so on a CPU with FMA the two agree to rounding, not bit for bit: over many steps in which contacts
// start, stick, slide and end, with one material (the branch-free uniform path) and two materials
// (pairs of the batch's material go through the batch, the others through the composed law), with
// one and two threads; and two threads (halo buffers, zeroing inside the ranges) against one.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>

#include "screwdem/contact/pair_forces.hpp"
#include "force_test_support.hpp"

using namespace screwdem;
using namespace screwdem::contact;
using screwdem::contact::test::set_threads;

namespace {

struct System {
    particles::ParticleStore store;
    domain::Box box;
    neighbour::NeighbourList list;
    InteractionTable table;
};

System make_system(unsigned seed, bool one_material = false) {
    System s;
    s.box.lo = {0, 0, 0};
    s.box.hi = {0.02, 0.02, 0.02};
    s.box.boundary = {domain::Boundary::periodic, domain::Boundary::periodic, domain::Boundary::walls};
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> U(0, 1);
    for (int k = 0; k < 600; ++k) {
        const Vec3 x{0.02 * U(g), 0.02 * U(g), 0.02 * U(g)};
        const Vec3 v{U(g) - 0.5, U(g) - 0.5, U(g) - 0.5};
        const Vec3 w{400 * (U(g) - 0.5), 400 * (U(g) - 0.5), 400 * (U(g) - 0.5)};
        s.store.add(k, x, v, w, 1e-3 * (1 + U(g)), 2500, !one_material && k % 3 == 2 ? 1 : 0);
    }
    contact::Material a{"a", 5e6, 0.3, 2500, {}}, b{"b", 2e7, 0.25, 2500, {}};
    contact::Interaction aa, ab, bb;
    aa.a = aa.b = "a";
    ab.a = "a";
    ab.b = "b";
    bb.a = bb.b = "b";
    aa.friction = 0.4;
    aa.restitution = 0.6;
    ab.friction = 0.3;
    bb.friction = 0.2;
    s.table = InteractionTable({a, b}, {aa, ab, bb});
    s.list = test::brute_force_half_list(s.store, s.box, 1e-3);
    return s;
}

double max_abs(const std::vector<Vec3>& a) {
    double m = 0;
    for (const auto& x : a) m = std::max({m, std::fabs(x.x), std::fabs(x.y), std::fabs(x.z)});
    return m;
}

double max_diff(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, norm(a[i] - b[i]));
    return m;
}

}  // namespace

class BatchKernel : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(BatchKernel, EqualsTheComposedLawOverStickSlipAndSeparation) {
    using Law = BatchedHertzMindlinLaw;
    set_threads(std::get<0>(GetParam()));
    System batched = make_system(11, std::get<1>(GetParam()));
    System scalar = batched;
    PairHistory hb, hs;
    hb.prepare<Law>(batched.list.pair_count());
    hs.prepare<Law>(scalar.list.pair_count());
    ForceScratch sb, ss;
    LawParams p;
    p.dt = 2e-6;
    std::size_t contacts = 0, sliding = 0, released = 0;
    for (int step = 0; step < 60; ++step) {
        for (System* s : {&batched, &scalar})
            for (std::size_t i = 0; i < s->store.size(); ++i) s->store.force[i] = s->store.torque[i] = Vec3{};
        const ContactStats a = compute_pair_forces<Law>({batched.store, batched.list, hb, batched.table, batched.box, p},
                                                        sb);
        const ContactStats b = compute_pair_forces<Law>({scalar.store, scalar.list, hs, scalar.table, scalar.box, p},
                                                        ss, {.evaluator = PairEvaluator::composed});
        ASSERT_EQ(a.contacts, b.contacts);
        ASSERT_NEAR(a.max_overlap, b.max_overlap, 1e-15);
        ASSERT_NEAR(a.max_overlap_ratio, b.max_overlap_ratio, 1e-12 * b.max_overlap_ratio);
        const double fscale = max_abs(scalar.store.force), tscale = max_abs(scalar.store.torque);
        const double hscale = max_abs(hs.tangential);
        ASSERT_GT(fscale, 0.0);
        EXPECT_LE(max_diff(batched.store.force, scalar.store.force), 1e-12 * fscale) << "step " << step;
        EXPECT_LE(max_diff(batched.store.torque, scalar.store.torque), 1e-12 * tscale) << "step " << step;
        EXPECT_LE(max_diff(hb.tangential, hs.tangential), 1e-12 * hscale) << "step " << step;
        contacts += b.contacts;
        // Contacts at the Coulomb limit (|k_t ξ| = μ|F_n|) after this evaluation: the sliding branch ran.
        for (std::size_t i = 0; i + 1 < scalar.list.offset.size(); ++i)
            for (std::uint32_t k = scalar.list.offset[i]; k < scalar.list.offset[i + 1]; ++k) {
                const std::uint32_t j = scalar.list.partner[k];
                const Vec3 d = scalar.box.minimum_image(scalar.store.position[i], scalar.store.position[j]);
                const double R = scalar.store.radius[i] + scalar.store.radius[j];
                if (norm(d) >= R) {
                    released += norm2(hs.tangential[k]) == 0.0 && step > 0;
                    continue;
                }
                const PairCoefficients& c = scalar.table.pair(scalar.store.material[i], scalar.store.material[j]);
                const double r_eff = scalar.store.radius[i] * scalar.store.radius[j] / R;
                const double kt = 8 * c.shear_eff * std::sqrt(r_eff * (R - norm(d)));
                const double kn = 4.0 / 3.0 * c.youngs_eff * std::sqrt(r_eff * (R - norm(d)));
                // Elastic part only as a proxy: the spring is near the cap.
                if (kt * norm(hs.tangential[k]) > 0.5 * c.friction * kn * (R - norm(d))) ++sliding;
            }
        for (System* s : {&batched, &scalar})
            for (std::size_t i = 0; i < s->store.size(); ++i)
                s->store.position[i] += s->store.velocity[i] * p.dt * 20.0;
    }
    EXPECT_GT(contacts, 20000u);
    EXPECT_GT(sliding, 1000u);   // the sliding branch of both paths was exercised
    EXPECT_GT(released, 1000u);  // contacts ended and their history was zeroed
    set_threads(1);
}

INSTANTIATE_TEST_SUITE_P(ThreadsAndMaterials, BatchKernel,
                         ::testing::Combine(::testing::Values(1, 2), ::testing::Bool()));

// Two threads split the slots into two ranges; a range writes partners above its end into a halo
// buffer that the other range adds after the barrier, and zeroes its own slots first
// (zero_first). Against one thread and the scalar composed law (no halo, explicit zeroing), over
// steps in which contacts start and end; the slots are in random order, so about half of range 0's
// partners are in range 1 and the halo carries a large share of the forces.
TEST(BatchKernel, TwoThreadsWithHalosAndZeroFirstEqualOneThread) {
    using Law = BatchedHertzMindlinLaw;
    for (const bool one_material : {true, false}) {
        System two = make_system(5, one_material);
        System one = two;
        PairHistory h2, h1;
        h2.prepare<Law>(two.list.pair_count());
        h1.prepare<Law>(one.list.pair_count());
        ForceScratch s2, s1;
        LawParams p;
        p.dt = 2e-6;
        std::size_t contacts = 0;
        for (int step = 0; step < 30; ++step) {
            for (std::size_t i = 0; i < two.store.size(); ++i)  // stale values zero_first must clear
                two.store.force[i] = two.store.torque[i] = Vec3{1.0, -2.0, 3.0};
            one.store.clear_forces();
            set_threads(2);
            const ContactStats a = compute_pair_forces<Law>({two.store, two.list, h2, two.table, two.box, p}, s2,
                                                            {.zero_first = true});
            set_threads(1);
            const ContactStats b = compute_pair_forces<Law>({one.store, one.list, h1, one.table, one.box, p}, s1,
                                                            {.evaluator = PairEvaluator::composed});
            ASSERT_EQ(a.contacts, b.contacts);
            const double fscale = max_abs(one.store.force), tscale = max_abs(one.store.torque);
            EXPECT_LE(max_diff(two.store.force, one.store.force), 1e-12 * fscale) << "step " << step;
            EXPECT_LE(max_diff(two.store.torque, one.store.torque), 1e-12 * tscale) << "step " << step;
            EXPECT_LE(max_diff(h2.tangential, h1.tangential), 1e-12 * max_abs(h1.tangential)) << "step " << step;
            contacts += b.contacts;
            for (System* s : {&two, &one})
                for (std::size_t i = 0; i < s->store.size(); ++i)
                    s->store.position[i] += s->store.velocity[i] * p.dt * 20.0;
        }
        EXPECT_GT(contacts, 10000u);
        // The halo buffers are left zero for the next evaluation.
        for (std::size_t c = 0; c < s2.force.size(); ++c) {
            EXPECT_EQ(max_abs(s2.force[c]), 0.0);
            EXPECT_EQ(max_abs(s2.torque[c]), 0.0);
        }
    }
    set_threads(1);
}

namespace {

/// One system with its history and buffers, evaluated through requests.
struct Evaluation {
    System sys;
    PairHistory history;
    ForceScratch scratch;

    explicit Evaluation(const System& s) : sys(s) { history.prepare<BatchedHertzMindlinLaw>(sys.list.pair_count()); }
    ContactStats forces(const LawParams& p, const PairRequest& request) {
        sys.store.clear_forces();
        return compute_pair_forces<BatchedHertzMindlinLaw>({sys.store, sys.list, history, sys.table, sys.box, p},
                                                           scratch, request);
    }
    void drift(double dt) {
        for (std::size_t i = 0; i < sys.store.size(); ++i) sys.store.position[i] += sys.store.velocity[i] * dt;
    }
};

}  // namespace

// A sampling step (energies and a record of every contact asked for) gives the forces, torques and
// tangential history of a plain step, bit for bit, for both evaluators and with one and two
// threads: watching a run never changes it. The energy is the one of the law's formulas.
TEST(BatchKernel, SamplingRequestGivesThePlainStepsBits) {
    for (const PairEvaluator evaluator : {PairEvaluator::fastest, PairEvaluator::composed})
        for (const int threads : {1, 2})
            for (const bool one_material : {true, false}) {
                set_threads(threads);
                Evaluation plain(make_system(7, one_material)), sampled(plain.sys);
                LawParams p;
                p.dt = 2e-6;
                std::vector<RecordedContact> record;
                for (int step = 0; step < 20; ++step) {
                    record.clear();
                    const ContactStats a = plain.forces(p, {.evaluator = evaluator});
                    const ContactStats b = sampled.forces(p, {.energy = true, .record = &record, .evaluator = evaluator});
                    ASSERT_EQ(a.contacts, b.contacts);
                    ASSERT_EQ(record.size(), b.contacts);
                    ASSERT_GT(b.elastic_energy, 0.0);
                    for (std::size_t i = 0; i < plain.sys.store.size(); ++i) {
                        ASSERT_EQ(plain.sys.store.force[i], sampled.sys.store.force[i])
                            << "step " << step << " slot " << i;
                        ASSERT_EQ(plain.sys.store.torque[i], sampled.sys.store.torque[i])
                            << "step " << step << " slot " << i;
                    }
                    ASSERT_EQ(plain.history.tangential, sampled.history.tangential) << "step " << step;
                    plain.drift(20.0 * p.dt);
                    sampled.drift(20.0 * p.dt);
                }
            }
    set_threads(1);
}
