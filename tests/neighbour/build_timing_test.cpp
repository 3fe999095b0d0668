// MEASUREMENT, not a speed test: prints the cost of the neighbour stages for the box benchmark
// (20,000 spheres, d = 4 mm, skin 0.4 mm, 0.1 x 0.1 x 0.3 m, periodic in x and y). Times are only
// printed; what is asserted is the pair count, against all pairs and against the lattice geometry.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include <time.h>

#include "screwdem/neighbour/brute_force.hpp"
#include "screwdem/neighbour/pair_history.hpp"
#include "screwdem/neighbour/verlet_neighbours.hpp"

namespace screwdem::neighbour {
namespace {

// Process CPU time: on a shared, loaded machine wall time mostly measures the other processes.
double cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

template <class F>
double mean_ms(int repeats, F&& f) {
    const double t0 = cpu_ms();
    for (int k = 0; k < repeats; ++k) f();
    return (cpu_ms() - t0) / repeats;
}

TEST(Measurement, BoxBenchmarkNeighbourStages) {
    domain::Box box;
    box.lo = {0, 0, 0};
    box.hi = {0.1, 0.1, 0.3};
    box.boundary = {domain::Boundary::periodic, domain::Boundary::periodic, domain::Boundary::walls};
    const double r = 2.0e-3, skin = 0.4e-3;
    // FCC bed that tiles the periodic x-y period: a = 0.1/17 m, nearest neighbours at a/√2 =
    // 4.16 mm < 2r + skin = 4.4 mm, second shell at a = 5.88 mm beyond it. Jitter ±0.05 mm keeps
    // both shells on their side, so every particle has 12 listed neighbours except at the floor and
    // the top of the bed: 6 pairs per particle in the bulk.
    const double a = 0.1 / 17;
    const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> jitter(-0.05e-3, 0.05e-3);
    std::vector<Vec3> x;
    for (int k = 0; x.size() < 20000; ++k)
        for (int j = 0; j < 17; ++j)
            for (int i = 0; i < 17; ++i)
                for (const Vec3& b : basis)
                    x.push_back(Vec3{(i + b.x) * a, (j + b.y) * a, r + (k + b.z) * a} +
                                Vec3{jitter(rng), jitter(rng), jitter(rng)});
    x.resize(20000);
    std::shuffle(x.begin(), x.end(), rng);  // slots in random order, as after random insertion
    particles::ParticleStore s;
    for (std::size_t k = 0; k < x.size(); ++k) s.add(k, x[k], {}, {}, r, 2500.0, 0);

    VerletNeighbours nb(box, skin, r);
    NeighbourList list;
    const double t_unsorted = mean_ms(10, [&] { nb.build(s, list); });
    const std::size_t pairs = list.pair_count();
    const double per_particle = static_cast<double>(pairs) / s.size();
    EXPECT_GT(per_particle, 5.5);
    EXPECT_LT(per_particle, 6.0);

    std::vector<std::uint64_t> old_ids = s.id;
    NeighbourList old_list = list;
    std::vector<std::uint32_t> order;
    const double t_order = mean_ms(1, [&] { order = nb.cell_order(s); });
    const double t_permute = mean_ms(1, [&] { s.permute(order); });
    const double t_sorted = mean_ms(10, [&] { nb.build(s, list); });
    EXPECT_EQ(list.pair_count(), pairs);
    bool rebuild = true;
    const double t_check = mean_ms(100, [&] { rebuild = nb.needs_rebuild(s); });
    EXPECT_FALSE(rebuild);
    std::vector<Vec3> history(old_list.pair_count(), Vec3{1, 2, 3});
    const double t_remap = mean_ms(1, [&] {
        HistoryRemap::pairs(old_list, old_ids, list, s.id).apply(history, PairSymmetry::antisymmetric);
    });
    EXPECT_EQ(history.size(), list.pair_count());

    const double t0 = cpu_ms();
    const auto reference = brute_force_pairs(s, box, skin);
    const double t_brute = cpu_ms() - t0;
    EXPECT_EQ(sorted_pairs(list), reference);

    std::printf(
        "MEASUREMENT (printed, not asserted; CPU ms summed over threads) N = %zu, pairs = %zu (%.3f per particle), cells %d x %d x %d\n",
        s.size(), pairs, per_particle, nb.grid().counts()[0], nb.grid().counts()[1], nb.grid().counts()[2]);
    std::printf("  build, random slot order     %8.3f ms\n", t_unsorted);
    std::printf("  cell_order                   %8.3f ms\n", t_order);
    std::printf("  ParticleStore::permute       %8.3f ms\n", t_permute);
    std::printf("  build, cell-sorted slots     %8.3f ms\n", t_sorted);
    std::printf("  needs_rebuild                %8.3f ms\n", t_check);
    std::printf("  history remap + apply (Vec3) %8.3f ms\n", t_remap);
    std::printf("  brute force O(N^2)           %8.1f ms\n", t_brute);
}

}  // namespace
}  // namespace screwdem::neighbour
