// bench/effects: cost per contact of the composed contact law against the general law (all slots
// on) with the absent effects' coefficients set to zero (issue 7, "Simulate only the effects a
// scene calls for"). Scenes: frictionless / friction / friction + rolling / + cohesion.
// A dense jittered simple-cubic packing of 20,000 spheres (≈ 6 contacts each), one pair-force
// evaluation per iteration, history carried between iterations. Prints ns per contact.
//   build: cmake -DSCREWDEM_BUILD_BENCH=ON ... && cmake --build . --target bench_effects
//   run:   ./bench_effects [--benchmark_repetitions=5]   (OMP_NUM_THREADS=1 for the 1-thread figure)
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "screwdem/contact/pair_forces.hpp"

using namespace screwdem;
using namespace screwdem::contact;

namespace {

struct Bed {
    particles::ParticleStore store;
    domain::Box box;
    neighbour::NeighbourList list;
    std::size_t contacts = 0;
};

/// 28³ ≈ 22,000 sites, spacing 3.96 mm for R = 2 mm (overlap ~40 µm), periodic.
Bed make_bed() {
    Bed b;
    const int n = 28;
    const double a = 3.96e-3, R = 2e-3;
    b.box.lo = {0, 0, 0};
    b.box.hi = {n * a, n * a, n * a};
    b.box.boundary = {domain::Boundary::periodic, domain::Boundary::periodic, domain::Boundary::periodic};
    std::mt19937_64 g(1);
    std::uniform_real_distribution<double> U(-1, 1);
    std::uint64_t id = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const Vec3 x{(i + 0.5) * a + 1e-5 * U(g), (j + 0.5) * a + 1e-5 * U(g), (k + 0.5) * a + 1e-5 * U(g)};
                b.store.add(id++, x, Vec3{U(g), U(g), U(g)} * 0.05, Vec3{U(g), U(g), U(g)} * 20.0, R, 2500, 0);
            }
    // Lattice neighbours within R_i + R_j + skin: the six face neighbours, each pair once (i < j).
    auto slot = [&](int i, int j, int k) { return ((i + n) % n * n + (j + n) % n) * n + (k + n) % n; };
    b.list.offset.assign(1, 0);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const int me = slot(i, j, k);
                for (int q : {slot(i + 1, j, k), slot(i, j + 1, k), slot(i, j, k + 1), slot(i - 1, j, k),
                              slot(i, j - 1, k), slot(i, j, k - 1)})
                    if (q > me) b.list.partner.push_back(static_cast<std::uint32_t>(q));
                b.list.offset.push_back(static_cast<std::uint32_t>(b.list.partner.size()));
            }
    return b;
}

InteractionTable table(double mu, double mu_r, double k_c) {
    contact::Material m{"glass", 5e6, 0.3, 2500, {}};
    contact::Interaction i;
    i.a = i.b = "glass";
    i.restitution = 0.5;
    i.friction = mu;
    i.rolling_friction = mu_r;
    i.cohesion_energy_density = k_c;
    return InteractionTable({m}, {i});
}

template <class Law>
void run(benchmark::State& state, double mu, double mu_r, double k_c) {
    static Bed bed = make_bed();
    particles::ParticleStore store = bed.store;
    const InteractionTable t = table(mu, mu_r, k_c);
    PairHistory h;
    h.prepare<Law>(bed.list.pair_count());
    ForceScratch scratch;
    LawParams p;
    p.dt = 2.5e-5;
    std::size_t contacts = 0;
    for (auto _ : state) {
        store.clear_forces();
        contacts += compute_pair_forces<Law>({store, bed.list, h, t, bed.box, p}, scratch).contacts;
        benchmark::DoNotOptimize(store.force.data());
        benchmark::ClobberMemory();
    }
    state.counters["ns_per_contact"] = benchmark::Counter(static_cast<double>(contacts) * 1e-9,
                                                          benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

using Frictionless = ContactLaw<HertzTsuji, contact::Frictionless, NoRolling, NoCohesion>;
using Friction = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, NoRolling, NoCohesion>;
using Rolling = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, ElasticPlasticSpringDashpot, NoCohesion>;

void composed_frictionless(benchmark::State& s) { run<Frictionless>(s, 0, 0, 0); }
void general_frictionless(benchmark::State& s) { run<GeneralHertzLaw>(s, 0, 0, 0); }
void composed_friction(benchmark::State& s) { run<Friction>(s, 0.5, 0, 0); }
void general_friction(benchmark::State& s) { run<GeneralHertzLaw>(s, 0.5, 0, 0); }
void composed_rolling(benchmark::State& s) { run<Rolling>(s, 0.5, 0.1, 0); }
void general_rolling(benchmark::State& s) { run<GeneralHertzLaw>(s, 0.5, 0.1, 0); }
void composed_cohesion(benchmark::State& s) { run<GeneralHertzLaw>(s, 0.5, 0.1, 1e3); }

}  // namespace

BENCHMARK(composed_frictionless)->Unit(benchmark::kMillisecond);
BENCHMARK(general_frictionless)->Unit(benchmark::kMillisecond);
BENCHMARK(composed_friction)->Unit(benchmark::kMillisecond);
BENCHMARK(general_friction)->Unit(benchmark::kMillisecond);
BENCHMARK(composed_rolling)->Unit(benchmark::kMillisecond);
BENCHMARK(general_rolling)->Unit(benchmark::kMillisecond);
BENCHMARK(composed_cohesion)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
