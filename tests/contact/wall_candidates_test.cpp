// Box walls visit only the particles within a skin of a wall face between neighbour rebuilds.
// The reduced loop must give the same forces and the same history as the loop over all
// particles, as long as no particle moves more than the skin (the Verlet guarantee).
#include <gtest/gtest.h>

#include <random>

#include "screwdem/contact/wall_forces.hpp"

using namespace screwdem;
using namespace screwdem::contact;

namespace {

using FrictionLaw = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, ConstantTorque, NoCohesion>;

InteractionTable table() {
    contact::Material a{"a", 5e6, 0.3, 2500, {}};
    contact::Interaction aa;
    aa.a = aa.b = "a";
    aa.friction = 0.5;
    aa.rolling_friction = 0.05;
    return InteractionTable({a}, {aa});
}

LawParams params() {
    LawParams p;
    p.dt = 1e-5;
    return p;
}

}  // namespace

TEST(WallCandidates, AreExactlyTheParticlesWithinReachOfAWallFace) {
    particles::ParticleStore s;
    domain::Box box;
    box.lo = {0, 0, 0};
    box.hi = {0.01, 0.01, 0.01};
    box.boundary = {domain::Boundary::periodic, domain::Boundary::walls, domain::Boundary::open};
    const double R = 1e-3, reach = 2e-4;
    s.add(0, {0.005, R + reach - 1e-9, 0.005}, {}, {}, R, 2500, 0);       // just within reach of y = 0
    s.add(1, {0.005, R + reach + 1e-9, 0.005}, {}, {}, R, 2500, 0);       // just out of reach
    s.add(2, {0.0, 0.005, 0.005}, {}, {}, R, 2500, 0);                    // on the periodic x face: no wall
    s.add(3, {0.005, 0.01 - R - reach + 1e-9, 0.0}, {}, {}, R, 2500, 0);  // near y = hi; z open
    EXPECT_EQ(wall_candidates(s, box, reach), (std::vector<std::uint32_t>{0, 3}));
}

TEST(WallCandidates, GiveTheSameForcesAndHistoryAsTheFullLoop) {
    const InteractionTable t = table();
    domain::Box box;
    box.lo = {0, 0, 0};
    box.hi = {0.02, 0.02, 0.02};
    box.boundary = {domain::Boundary::periodic, domain::Boundary::periodic, domain::Boundary::walls};
    std::mt19937_64 g(7);
    std::uniform_real_distribution<double> U(0, 1);
    particles::ParticleStore full;
    for (int k = 0; k < 400; ++k) {
        const double r = 1e-3 * (1 + 0.3 * U(g));
        // Particles moving towards either wall at up to 2 m/s, some already touching.
        const Vec3 x{0.02 * U(g), 0.02 * U(g), r - 4e-5 + 0.02 * U(g) * (k % 3 == 0 ? 0.05 : 1.0)};
        const Vec3 v{U(g) - 0.5, U(g) - 0.5, 4 * (U(g) - 0.5)};
        full.add(k, x, v, {100 * (U(g) - 0.5), 0, 100 * (U(g) - 0.5)}, r, 2500, 0);
    }
    particles::ParticleStore reduced = full;
    WallHistory h_full, h_reduced;
    h_full.prepare<FrictionLaw>(box_faces * full.size());
    h_reduced.prepare<FrictionLaw>(box_faces * reduced.size());
    const double skin = 2e-4, dt = params().dt;
    std::vector<std::uint32_t> candidates;
    Vec3 reference_shift;  // displacement since the last "rebuild" (all particles move alike in z)
    std::size_t contacts = 0, rebuilds = 0;
    for (int step = 0; step < 400; ++step) {
        double max_move = 0.0;
        for (std::size_t i = 0; i < full.size(); ++i) max_move = std::max(max_move, std::fabs(full.velocity[i].z));
        if (step == 0 || reference_shift.z + max_move * dt > skin) {
            candidates = wall_candidates(reduced, box, skin);
            zero_far_wall_history(h_reduced, candidates, reduced.size());
            reference_shift = {};
            ++rebuilds;
        }
        for (auto* s : {&full, &reduced}) {
            for (std::size_t i = 0; i < s->size(); ++i) {
                s->force[i] = {};
                s->torque[i] = {};
            }
        }
        const ContactStats a = compute_box_wall_forces<FrictionLaw>(full, box, 0, h_full, t, params());
        const ContactStats b = compute_box_wall_forces<FrictionLaw>(reduced, box, 0, h_reduced, t, params(), false,
                                                                    nullptr, &candidates);
        ASSERT_EQ(a.contacts, b.contacts) << "step " << step;
        contacts += a.contacts;
        for (std::size_t i = 0; i < full.size(); ++i) {
            ASSERT_EQ(full.force[i], reduced.force[i]) << "particle " << i << " step " << step;
            ASSERT_EQ(full.torque[i], reduced.torque[i]);
        }
        ASSERT_EQ(h_full.tangential, h_reduced.tangential) << "step " << step;
        for (auto* s : {&full, &reduced})
            for (std::size_t i = 0; i < s->size(); ++i) s->position[i] += s->velocity[i] * dt;
        reference_shift.z += max_move * dt;
    }
    EXPECT_GT(contacts, 1000u);  // the comparison exercised real wall contacts
    EXPECT_GT(rebuilds, 3u);     // and several candidate refreshes
}
