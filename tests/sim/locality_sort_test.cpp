// Particles are re-sorted by cell only when the locality of the neighbour list has decayed
// (neighbour/locality.hpp), checked every [neighbour] sort_every steps at a rebuild: a bed in cell
// order falling as a whole is never re-sorted; the same bed with its slots shuffled is sorted once,
// at the first check, and then holds as few far pairs as a bed in cell order; a restart before
// that sort continues bit for bit through it (the decision uses only checkpointed state).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <random>
#include <string>

#include "screwdem/neighbour/locality.hpp"
#include "screwdem/neighbour/verlet_neighbours.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/simulation.hpp"
#include "test_scenes.hpp"

using namespace screwdem;

namespace {

// 8,000 beads (more than the 4096-slot window, so far pairs exist when shuffled) falling freely
// in a walled box; strong gravity so that the lists are rebuilt every few tens of steps.
scene::Scene falling_bed() {
    return scene::load_case_from_string(R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.06, 0.06, 0.08]
boundary = "walls"
wall_material = "glass"
gravity = [0.0, 0.0, -200.0]
)" + test_scenes::soft_glass + R"([[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.5
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "uniform", min_radius = 0.0009, max_radius = 0.0011 }
region = { kind = "box", lo = [0.0, 0.0, 0.02], hi = [0.06, 0.06, 0.08] }
count = 8000
seed = 5
[neighbour]
sort_every = 50
[time]
rayleigh_fraction = 0.2
end_time = 1.0
)",
                                        "falling_bed.toml");
}

// Fraction of the pairs within 2.4 mm whose slots are more than 4096 apart.
double far_fraction(const sim::Simulation& s) {
    domain::Box box;
    box.lo = {-1.0, -1.0, -1.0};
    box.hi = {1.0, 1.0, 1.0};
    box.boundary = {domain::Boundary::open, domain::Boundary::open, domain::Boundary::open};
    neighbour::VerletNeighbours nb(box, 0.0002, 0.0011);
    neighbour::NeighbourList list;
    nb.build(s.particles(), list);
    return neighbour::far_pair_fraction(list, neighbour::LocalityPolicy{}.window);
}

void shuffle_slots(sim::Simulation& s) {
    std::vector<std::uint32_t> p(s.particle_count());
    std::iota(p.begin(), p.end(), 0u);
    std::mt19937_64 rng(11);
    std::shuffle(p.begin(), p.end(), rng);
    s.mutable_particles().permute(p);
    s.invalidate_neighbours();
}

constexpr std::uint64_t steps = 300;

TEST(LocalitySort, BedInCellOrderIsNotResorted) {
    sim::Simulation s(falling_bed(), 1);
    const double before = far_fraction(s);
    s.advance(steps);
    EXPECT_GT(s.rebuild_count(), 5u);  // several checks were due at rebuilds
    EXPECT_EQ(s.sort_count(), 0u);
    EXPECT_LT(before, 0.02);
    EXPECT_LT(far_fraction(s), 0.02);
}

TEST(LocalitySort, ShuffledBedIsSortedOnceAndRestartFollows) {
    const scene::Scene sc = falling_bed();
    sim::Simulation s(sc, 1);
    shuffle_slots(s);
    // Two uniform random slots of 8000 are more than 4096 apart with probability
    // (3904 · 3903) / (8000 · 7999) = 0.238.
    EXPECT_NEAR(far_fraction(s), 0.238, 0.02);
    s.advance(20);  // before the first check (step 50)
    EXPECT_EQ(s.sort_count(), 0u);
    const io::Checkpoint c = s.checkpoint();
    s.advance(steps - 20);
    EXPECT_EQ(s.sort_count(), 1u);
    EXPECT_LT(far_fraction(s), 0.02);

    sim::Simulation r(sc, 1, c);
    r.restore(c);
    r.advance(steps - 20);
    EXPECT_EQ(r.sort_count(), 1u);
    ASSERT_EQ(r.particle_count(), s.particle_count());
    const auto &a = s.particles(), &b = r.particles();
    EXPECT_EQ(a.id, b.id);  // the same slot order
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        differ += std::memcmp(&a.position[i], &b.position[i], sizeof(Vec3)) != 0 ||
                  std::memcmp(&a.velocity[i], &b.velocity[i], sizeof(Vec3)) != 0;
    EXPECT_EQ(differ, 0u);
}

}  // namespace
