// The decomposed simulation (sim/distributed_simulation.hpp) on the ranks it is started with:
// CTest runs this program under `mpirun -np 2` and `mpirun -np 3 --oversubscribe` (and once
// without mpirun, one rank). Every rank runs every test (the collectives need all ranks); rank 0
// also runs the serial Simulation of the same case and makes the comparisons.
//
// What is checked, against what:
//  - a pair straddling a cut: forces and velocities of the serial run, to rounding;
//  - Chung & Ooi (2011) test 1 (Hertz impact of two spheres) across a cut: Hertz theory at the
//    serial test's tolerances (tests/verification/chung_ooi_normal_test.cpp);
//  - a periodic granular gas crossing the cuts and the periodic boundary: the particle count and
//    the set of ids are conserved, the total momentum too (Newton's third law across ranks);
//  - a box settle (walls, gravity): serial state to rounding early on, contacts per particle and
//    kinetic energy of the serial run at the end;
//  - a rerun with the same rank count: bit-identical;
//  - replicated mesh walls (a screw turning in a closed barrel): serial state and summed mesh
//    loads to rounding early on, contact statistics later; a bead's mesh-contact history
//    migrating with it across a cut: the serial velocity to rounding.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "screwdem/parallel/communicator.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/distributed_simulation.hpp"
#include "screwdem/sim/simulation.hpp"

using namespace screwdem;

namespace {

parallel::Communicator& comm() { return parallel::world(); }
bool root() { return comm().rank() == 0; }
int ranks() { return comm().size(); }

/// A scratch folder shared by the ranks (rank 0 writes, the others read after the barrier-like
/// collective in the caller's set-up).
std::string scratch(const std::string& name) {
    const char* t = std::getenv("TMPDIR");
    const std::filesystem::path dir = std::filesystem::path(t ? t : "/tmp") / ("screwdem_mpi_" + std::to_string(ranks()));
    std::filesystem::create_directories(dir);
    return (dir / name).string();
}

/// Writes a CSV of particles (x y z R vx vy vz wx wy wz per row) on rank 0, identically on all
/// ranks' views (every rank writes its own file to avoid a race).
std::string write_particles(const std::string& name, const std::vector<std::array<double, 10>>& rows) {
    const std::string path = scratch(name + "_r" + std::to_string(comm().rank()) + ".csv");
    std::ofstream f(path);
    f.precision(17);
    f << "x,y,z,radius,vx,vy,vz,wx,wy,wz\n";
    for (const auto& r : rows) {
        for (int k = 0; k < 10; ++k) f << (k ? "," : "") << r[static_cast<std::size_t>(k)];
        f << "\n";
    }
    return path;
}

const std::string glass = R"(
[[materials]]
name = "glass"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 2500.0
)";

std::string case_text(const std::string& domain, const std::string& interaction, const std::string& particles,
                      const std::string& time) {
    return domain + glass + interaction + "\n[contact]\nnormal = \"hertz\"\n" + particles + time;
}

/// Particles sorted by id (the serial run's slots are in cell order).
particles::ParticleStore by_id(const particles::ParticleStore& p) {
    particles::ParticleStore s = p;
    std::vector<std::uint32_t> order(s.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::uint32_t>(k);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return s.id[a] < s.id[b]; });
    s.permute(order);
    return s;
}

/// Largest |a - b| over all particles, for one Vec3 array.
double max_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double m = 0.0;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, norm(a[i] - b[i]));
    return m;
}
double max_norm(const std::vector<Vec3>& a) {
    double m = 0.0;
    for (const auto& v : a) m = std::max(m, norm(v));
    return m;
}

/// Cuts with the straddled one at `at` on the x axis of [lo, hi]: rank 0 below it, the other
/// ranks share the rest equally.
std::vector<double> cuts_at(double lo, double at, double hi) {
    std::vector<double> c{lo, at};
    const int rest = ranks() - 1;
    for (int r = 1; r <= rest; ++r) c.push_back(at + (hi - at) * r / rest);
    if (ranks() == 1) c = {lo, hi};
    c.back() = hi;
    return c;
}

}  // namespace

TEST(Distributed, PairStraddlingACutGetsTheSerialForce) {
    // Two beads (R = 2 mm) closing obliquely across the cut x = 0.05 (spinning, μ = 0.5): the
    // normal, tangential (history) and torque paths all cross the cut. The pair is evaluated on
    // rank 0 (it owns id 1, the lower id); rank 1 receives the force on id 2. A third bead hits
    // id 2 from behind on rank 1 meanwhile, so id 2's motion is known on rank 0 only through the
    // ghost exchange (with two beads alone, a ghost integrated locally would follow its owner).
    const double R = 0.002;
    const std::string csv = write_particles("pair",
                                            {{{0.05 - R - 1e-4, 0.02, 0.02, R, 0.2, 0.05, 0.0, 0.0, 0.0, 30.0}},
                                             {{0.05 + R + 1e-4, 0.02, 0.0203, R, -0.2, -0.05, 0.01, 10.0, 0.0, 0.0}},
                                             {{0.05 + 3 * R + 3e-4, 0.0205, 0.0201, R, -0.5, 0.0, 0.0, 0.0, 0.0, 0.0}}});
    const std::string text = case_text(
        "[domain]\nlo = [0.0, 0.0, 0.0]\nhi = [0.1, 0.04, 0.04]\nboundary = \"open\"\ngravity = [0.0, 0.0, 0.0]\n",
        "[[interactions]]\na = \"glass\"\nb = \"glass\"\nrestitution = 0.5\nfriction = 0.5\n",
        "[[import]]\nfile = \"" + csv + "\"\nmaterial = \"glass\"\n", "[time]\ndt = 1e-6\nend_time = 0.01\n");
    const scene::Scene sc = scene::load_case_from_string(text, scratch("pair.toml"));
    sim::DistributedOptions o;
    o.fixed_cuts = cuts_at(0.0, 0.05, 0.1);
    sim::DistributedSimulation par(sc, comm(), o);
    std::unique_ptr<sim::Simulation> ser;
    if (root()) ser = std::make_unique<sim::Simulation>(sc, 1);
    double worst_force = 0.0, worst_velocity = 0.0, peak_force = 0.0;
    int touching_steps = 0;
    for (int block = 0; block < 40; ++block) {
        par.advance(25);
        const particles::ParticleStore g = par.gather();
        if (!root()) continue;
        ser->advance(25);
        const particles::ParticleStore s = by_id(ser->particles());
        ASSERT_EQ(g.size(), 3u);
        if (ranks() > 1) {
            EXPECT_EQ(par.owned_count(), 1u);  // rank 0 owns id 1 only: the pair straddles the cut
        }
        peak_force = std::max(peak_force, max_norm(s.force));
        if (max_norm(s.force) > 0) ++touching_steps;
        worst_force = std::max(worst_force, max_difference(g.force, s.force));
        worst_force = std::max(worst_force, max_difference(g.torque, s.torque) / R);
        worst_velocity = std::max(worst_velocity, max_difference(g.velocity, s.velocity));
    }
    if (root()) {
        std::printf("[straddling pair, %d ranks] peak force %.3e N, max |dF| %.3e N, max |dv| %.3e m/s\n", ranks(),
                    peak_force, worst_force, worst_velocity);
        EXPECT_GT(touching_steps, 3);  // the contact lasted several samples
        EXPECT_LE(worst_force, 1e-12 * peak_force);
        EXPECT_LE(worst_velocity, 1e-12);
    }
}

TEST(Distributed, ContactHistoryTravelsWithMigratingParticles) {
    // A slow oblique collision (0.02 m/s normal, 0.004 m/s tangential, μ = 0.5: the contact
    // sticks) of two beads that both move along x at 0.5 m/s: id 1 (which holds the pair's
    // history) crosses the cut x = 0.05 in the middle of the ~1 ms contact, so the pair moves
    // from rank 0 to rank 1 with its tangential spring loaded. A history lost or garbled in a
    // migration changes the next step's tangential force far beyond rounding.
    const double R = 0.002, va = 0.51, vb = 0.49;
    const double xa = 0.05 - va * 0.003;  // at the cut 3 ms in, the contact lasting ~2.5-3.6 ms
    const std::string csv = write_particles("oblique",
                                            {{{xa, 0.02, 0.02, R, va, 0.0, 0.002, 0.0, 0.0, 0.0}},
                                             {{xa + 2 * R + 5e-5, 0.02, 0.0202, R, vb, 0.0, -0.002, 0.0, 0.0, 0.0}}});
    const std::string text = case_text(
        "[domain]\nlo = [0.0, 0.0, 0.0]\nhi = [0.1, 0.04, 0.04]\nboundary = \"open\"\ngravity = [0.0, 0.0, 0.0]\n",
        "[[interactions]]\na = \"glass\"\nb = \"glass\"\nrestitution = 0.5\nfriction = 0.5\n",
        "[[import]]\nfile = \"" + csv + "\"\nmaterial = \"glass\"\n", "[time]\ndt = 1e-5\nend_time = 0.01\n");
    const scene::Scene sc = scene::load_case_from_string(text, scratch("oblique.toml"));
    sim::DistributedOptions o;
    o.fixed_cuts = cuts_at(0.0, 0.05, 0.1);
    sim::DistributedSimulation par(sc, comm(), o);
    std::unique_ptr<sim::Simulation> ser;
    if (root()) ser = std::make_unique<sim::Simulation>(sc, 1);
    double worst_velocity = 0.0, worst_spin = 0.0, peak_tangential = 0.0;
    int touching = 0;
    for (int k = 0; k < 600; ++k) {
        par.step();
        const particles::ParticleStore g = par.gather();
        if (!root()) continue;
        ser->step();
        const particles::ParticleStore s = by_id(ser->particles());
        const Vec3 n = (s.position[1] - s.position[0]) / norm(s.position[1] - s.position[0]);
        if (norm(s.position[1] - s.position[0]) < 2 * R) {
            ++touching;
            peak_tangential = std::max(peak_tangential, norm(s.force[0] - n * dot(s.force[0], n)));
        }
        worst_velocity = std::max(worst_velocity, max_difference(g.velocity, s.velocity));
        worst_spin = std::max(worst_spin, max_difference(g.angular_velocity, s.angular_velocity) * R);
    }
    const sim::DistributedDiagnostics d = par.diagnostics();
    if (root()) {
        std::printf(
            "[oblique pair migrating, %d ranks] %d steps in contact, peak tangential force %.3e N, %llu migrations, "
            "max |dv| %.3e m/s, max R|dw| %.3e m/s\n",
            ranks(), touching, peak_tangential, static_cast<unsigned long long>(d.migrated), worst_velocity, worst_spin);
        EXPECT_GT(touching, 50);
        EXPECT_GT(peak_tangential, 0.0);
        if (ranks() > 1) {
            EXPECT_EQ(d.migrated, 1u);  // id 1 crossed the cut (id 2 stays on rank 1)
        }
        EXPECT_LE(worst_velocity, 1e-12);
        EXPECT_LE(worst_spin, 1e-12);
    }
}

TEST(Distributed, ChungOoiHertzImpactAcrossACut) {
    // Chung & Ooi test 1 (glass, R = 0.01 m, 10 m/s each way) with the contact on the cut x = 0,
    // dt = t_H / 2000 as the serial test; Hertz theory as there (Johnson 1985, §11.4).
    const double R = 0.01, v = 10.0, E = 4.8e10, nu = 0.2, rho = 2800.0;
    const std::string root_dir = SCREWDEM_SOURCE_DIR;
    const scene::Scene sc = scene::load_case(root_dir + "/cases/verification/chung_ooi_1_normal_spheres.toml",
                                             {"output.timeseries_interval=0", "output.snapshot_interval=0",
                                              "time.dt=2.017e-8", "time.end_time=6e-5"});
    sim::DistributedOptions o;
    o.fixed_cuts = cuts_at(-0.05, 0.0, 0.05);
    sim::DistributedSimulation par(sc, comm(), o);
    const double m = 4.0 / 3.0 * M_PI * R * R * R * rho;
    const double m_eff = m / 2, r_eff = R / 2, y_eff = E / (2 * (1 - nu * nu)), vr = 2 * v;
    const double d_max = std::pow(15 * m_eff * vr * vr / (16 * y_eff * std::sqrt(r_eff)), 0.4);
    const double f_max = 4.0 / 3.0 * y_eff * std::sqrt(r_eff) * std::pow(d_max, 1.5);
    const double t_c = 2.868266 * std::pow(m_eff * m_eff / (r_eff * y_eff * y_eff * vr), 0.2);
    double t = 0, t_start = -1, prev = 0, max_overlap = 0, max_force = 0, duration = 0, rebound = 0;
    const double dt = par.dt();
    bool over = false;
    for (int k = 0; k < 100000 && !over; ++k) {
        par.step();
        t += dt;
        const particles::ParticleStore g = par.gather();
        double done = 0;
        if (root()) {
            const double d = 2 * R - norm(g.position[1] - g.position[0]);
            if (t_start < 0 && d > 0) t_start = t - dt * d / (d - prev);
            if (t_start >= 0) {
                max_overlap = std::max(max_overlap, d);
                max_force = std::max(max_force, std::fabs(g.force[0].x));
                if (d <= 0) {
                    duration = t - dt * d / (d - prev) - t_start;
                    rebound = norm(g.velocity[0] - g.velocity[1]) / vr;
                    done = 1;
                }
            }
            prev = d;
        }
        std::vector<double> flag{done};
        comm().sum(std::span<double>(flag));  // rank 0 decides when the contact is over
        over = flag[0] > 0;
    }
    if (root()) {
        std::printf("[chung-ooi 1, %d ranks] delta_max %.5e (theory %.5e)  F_max %.5e (%.5e)  t_c %.5e (%.5e)  e %.6f\n",
                    ranks(), max_overlap, d_max, max_force, f_max, duration, t_c, rebound);
        EXPECT_NEAR(max_overlap / d_max, 1.0, 1e-3);
        EXPECT_NEAR(max_force / f_max, 1.0, 1e-3);
        EXPECT_NEAR(duration / t_c, 1.0, 1e-3);
        EXPECT_NEAR(rebound, 1.0, 1e-3);
    }
}

namespace {

/// A granular gas in a fully periodic box: N beads at random positions on a jittered lattice with
/// random velocities of ~0.5 m/s (zero total momentum up to rounding), μ = 0.5, e = 0.9.
scene::Scene periodic_gas(std::size_t per_axis) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double R = 0.002, a = 0.0075;  // lattice spacing [m]
    std::vector<std::array<double, 10>> rows;
    for (std::size_t i = 0; i < per_axis; ++i)
        for (std::size_t j = 0; j < per_axis; ++j)
            for (std::size_t k = 0; k < per_axis; ++k)
                rows.push_back(
                    {{(i + 0.5) * a + 0.001 * u(rng), (j + 0.5) * a + 0.001 * u(rng), (k + 0.5) * a + 0.001 * u(rng), R,
                      0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng), 0.0, 0.0, 0.0}});
    const double L = a * static_cast<double>(per_axis);
    std::ostringstream dom;
    dom.precision(17);
    dom << "[domain]\nlo = [0.0, 0.0, 0.0]\nhi = [" << 2 * L << ", " << L << ", " << L
        << "]\nboundary = \"periodic\"\ngravity = [0.0, 0.0, 0.0]\n";
    // Twice as long in x (the decomposed axis): the beads start in the lower half, so the first
    // balance is far from equal slabs and the gas then spreads across every cut.
    const std::string csv = write_particles("gas", rows);
    return scene::load_case_from_string(
        case_text(dom.str(), "[[interactions]]\na = \"glass\"\nb = \"glass\"\nrestitution = 0.9\nfriction = 0.5\n",
                  "[[import]]\nfile = \"" + csv + "\"\nmaterial = \"glass\"\n", "[time]\ndt = 2e-5\nend_time = 1.0\n"),
        scratch("gas.toml"));
}

}  // namespace

namespace {

/// What a conservation run of the gas saw: particle counts at every check, the largest momentum
/// change, the set of ids at the start and at the end, and the final diagnostics.
struct GasRun {
    std::uint64_t min_count = 0, max_count = 0;
    double worst_momentum = 0, scale = 0;  ///< |ΔP| [kg m/s]; Σ m |v|, the momentum's rounding scale
    std::set<std::uint64_t> ids0, ids;
    sim::DistributedDiagnostics d0, d;
};

/// Runs `blocks` × `steps` steps of `par`, checking count and momentum after every block.
GasRun run_gas(sim::DistributedSimulation& par, int blocks, std::uint64_t steps) {
    GasRun r;
    r.d0 = par.diagnostics();
    {
        const auto g = par.gather();  // rank 0 holds all, the others nothing
        r.ids0.insert(g.id.begin(), g.id.end());
        for (std::size_t i = 0; i < g.size(); ++i) r.scale += g.mass[i] * norm(g.velocity[i]);
    }
    r.min_count = r.max_count = r.d0.particles;
    for (int block = 0; block < blocks; ++block) {
        par.advance(steps);
        const sim::DistributedDiagnostics d = par.diagnostics();
        r.min_count = std::min(r.min_count, d.particles);
        r.max_count = std::max(r.max_count, d.particles);
        r.worst_momentum = std::max(r.worst_momentum, norm(d.momentum - r.d0.momentum));
    }
    r.d = par.diagnostics();
    const auto g = par.gather();
    r.ids.insert(g.id.begin(), g.id.end());
    return r;
}

}  // namespace

TEST(Distributed, PeriodicGasConservesParticlesAndMomentumAcrossCuts) {
    const scene::Scene sc = periodic_gas(6);  // 216 beads
    sim::DistributedSimulation par(sc, comm());
    const GasRun run = run_gas(par, 40, 500);
    const auto &d0 = run.d0, &d = run.d;
    const double worst_momentum = run.worst_momentum, scale = run.scale;
    if (root()) {
        std::printf(
            "[periodic gas, %d ranks] %llu particles, %zu rebuilds, %llu migrations, %llu ghosts, contacts %llu, "
            "|dP| %.3e of sum m|v| %.3e, KE %.3e -> %.3e J\n",
            ranks(), static_cast<unsigned long long>(d.particles), par.rebuild_count(),
            static_cast<unsigned long long>(d.migrated), static_cast<unsigned long long>(d.ghosts),
            static_cast<unsigned long long>(d.contacts), worst_momentum, scale, d0.kinetic_energy, d.kinetic_energy);
        EXPECT_EQ(run.min_count, 216u);
        EXPECT_EQ(run.max_count, 216u);
        EXPECT_EQ(run.ids, run.ids0);  // every particle once, none lost or duplicated
        EXPECT_EQ(run.ids.size(), 216u);
        EXPECT_GT(par.rebuild_count(), 20u);
        if (ranks() > 1) {
            EXPECT_GT(d.migrated, 100u);  // the gas did cross the cuts
        }
        EXPECT_LT(d.kinetic_energy, 0.9 * d0.kinetic_energy);  // it collided (dissipation)
        EXPECT_LE(worst_momentum, 1e-12 * scale);
    }
}

TEST(Distributed, PairAcrossTheEdgeOfFourRankBoxesGetsTheSerialForce) {
    // x and z periodic (0.1 m), y closed and only as wide as the beads: with 4 ranks the grid is
    // 2 x 1 x 2 and the cuts fall between the two beads on both x and z, so they sit in
    // diagonally opposite boxes (ranks 0 and 3) and collide across the edge where four boxes
    // meet. The pair is found only if the ghost test measures the distance to a box in 3-D
    // (a test per axis, or an L1 distance, misses it).
    const double R = 0.002, h = 0.0016, v = 0.1 / std::sqrt(2.0);
    const std::string csv = write_particles("edge", {{{0.05 - h, 0.01, 0.05 - h, R, v, 0.0, v, 0.0, 0.0, 0.0}},
                                                     {{0.05 + h, 0.01, 0.05 + h, R, -v, 0.0, -v, 0.0, 0.0, 0.0}}});
    const std::string text = case_text(
        "[domain]\nlo = [0.0, 0.0, 0.0]\nhi = [0.1, 0.02, 0.1]\nboundary = [\"periodic\", \"walls\", \"periodic\"]\n"
        "wall_material = \"glass\"\ngravity = [0.0, 0.0, 0.0]\n",
        "[[interactions]]\na = \"glass\"\nb = \"glass\"\nrestitution = 0.5\nfriction = 0.5\n",
        "[[import]]\nfile = \"" + csv + "\"\nmaterial = \"glass\"\n", "[time]\ndt = 1e-5\nend_time = 0.01\n");
    const scene::Scene sc = scene::load_case_from_string(text, scratch("edge.toml"));
    sim::DistributedSimulation par(sc, comm());
    std::unique_ptr<sim::Simulation> ser;
    if (root()) ser = std::make_unique<sim::Simulation>(sc, 1);
    const auto dims = par.grid().dims();
    double worst = 0.0;
    for (int k = 0; k < 10; ++k) {
        par.advance(100);
        const auto g = par.gather();
        if (!root()) continue;
        ser->advance(100);
        worst = std::max(worst, max_difference(g.velocity, by_id(ser->particles()).velocity));
    }
    if (root()) {
        const auto s = by_id(ser->particles());
        std::printf("[pair across a box edge, %d x %d x %d grid] serial v_x after %.4f and %.4f m/s, max |dv| %.3e m/s\n",
                    dims[0], dims[1], dims[2], s.velocity[0].x, s.velocity[1].x, worst);
        EXPECT_LT(s.velocity[0].x, 0.0);  // the serial beads did collide and rebound
        if (ranks() == 4) {
            EXPECT_EQ(dims, (std::array<int, 3>{2, 1, 2}));
        }
        EXPECT_LE(worst, 1e-12);
    }
}

TEST(Distributed, GridOfRanksMatchesSerialThenConserves) {
    // The periodic gas (2L x L x L, all axes periodic) on a grid of rank boxes: with 4 ranks the
    // smallest cut area is a 2 x 1 x 2 grid (parallel::grid_dims), so ghosts also come from the
    // diagonal neighbour, across two periodic boundaries. Before round-off grows (1000 steps,
    // the first collisions) the state is the serial one to rounding; over 4000 more steps the
    // particle set and the total momentum are conserved across the cuts.
    const scene::Scene sc = periodic_gas(6);
    sim::DistributedSimulation par(sc, comm());
    std::unique_ptr<sim::Simulation> ser;
    if (root()) ser = std::make_unique<sim::Simulation>(sc, 1);
    const sim::DistributedDiagnostics d0 = par.diagnostics();
    std::uint64_t collisions = 0;
    for (int k = 0; k < 10; ++k) {
        par.advance(100);
        collisions += par.diagnostics().contacts;
    }
    const auto g = par.gather();
    const auto dims = par.grid().dims();
    int divided = 0;
    for (const int p : dims) divided += p > 1 ? 1 : 0;
    if (root()) {
        ser->advance(1000);
        const auto s = by_id(ser->particles());
        const double dx = max_difference(g.position, s.position), dv = max_difference(g.velocity, s.velocity);
        std::printf(
            "[gas on a %d x %d x %d grid] 1000 steps: max |dx| %.3e m, max |dv| %.3e m/s, %llu contacts in 10 "
            "samples\n",
            dims[0], dims[1], dims[2], dx, dv, static_cast<unsigned long long>(collisions));
        ASSERT_EQ(g.size(), s.size());
        EXPECT_EQ(dims[0] * dims[1] * dims[2], ranks());
        if (ranks() == 4) {
            EXPECT_EQ(divided, 2);
        }
        EXPECT_GT(collisions, 10u);
        EXPECT_LE(dx, 1e-12);
        EXPECT_LE(dv, 1e-10);
    }
    par.advance(4000);
    const sim::DistributedDiagnostics d = par.diagnostics();
    const auto h = par.gather();
    if (root()) {
        const std::set<std::uint64_t> ids(h.id.begin(), h.id.end());
        double scale = 0;
        for (std::size_t i = 0; i < h.size(); ++i) scale += h.mass[i] * norm(h.velocity[i]);
        std::printf("[gas on a %d x %d x %d grid] 5000 steps: %llu particles, %llu migrations, |dP| %.3e\n", dims[0],
                    dims[1], dims[2], static_cast<unsigned long long>(d.particles),
                    static_cast<unsigned long long>(d.migrated), norm(d.momentum - d0.momentum));
        EXPECT_EQ(d.particles, 216u);
        EXPECT_EQ(ids.size(), 216u);
        if (ranks() > 1) {
            EXPECT_GT(d.migrated, 50u);
        }
        EXPECT_LE(norm(d.momentum - d0.momentum), 1e-12 * scale);
    }
}

// 10^5 steps (issue-length check, ~1-5 min on 2 cores: not in CI; run with
// --gtest_also_run_disabled_tests --gtest_filter=*Over1e5Steps under mpirun): the periodic gas
// crossing every cut thousands of times, the particle set and the momentum conserved throughout.
TEST(Distributed, DISABLED_PeriodicGasConservesOver1e5Steps) {
    const scene::Scene sc = periodic_gas(6);
    sim::DistributedSimulation par(sc, comm());
    const GasRun run = run_gas(par, 100, 1000);
    if (root()) {
        std::printf(
            "[periodic gas, %d ranks, 1e5 steps] particles %llu..%llu, %zu ids, %llu migrations, %zu rebuilds, "
            "|dP| %.3e of sum m|v| %.3e\n",
            ranks(), static_cast<unsigned long long>(run.min_count), static_cast<unsigned long long>(run.max_count),
            run.ids.size(), static_cast<unsigned long long>(run.d.migrated), par.rebuild_count(), run.worst_momentum,
            run.scale);
        EXPECT_EQ(run.min_count, 216u);
        EXPECT_EQ(run.max_count, 216u);
        EXPECT_EQ(run.ids, run.ids0);
        EXPECT_LE(run.worst_momentum, 1e-12 * run.scale);
    }
}

namespace {

/// A small bed settling under gravity in a box with walls on every face: 8 x 8 x 16 beads on a
/// jittered lattice, tall in z (the decomposed axis), so the beads fall across the cuts.
scene::Scene settle_case() {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double R = 0.002, a = 0.0045;
    std::vector<std::array<double, 10>> rows;
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j)
            for (int k = 0; k < 16; ++k)
                rows.push_back({{(i + 0.6) * a + 2e-4 * u(rng), (j + 0.6) * a + 2e-4 * u(rng),
                                 (k + 0.6) * a + 2e-4 * u(rng), R, 0.05 * u(rng), 0.05 * u(rng), 0.0, 0.0, 0.0, 0.0}});
    const std::string csv = write_particles("settle", rows);
    return scene::load_case_from_string(
        case_text("[domain]\nlo = [0.0, 0.0, 0.0]\nhi = [0.0378, 0.0378, 0.08]\nboundary = \"walls\"\n"
                  "wall_material = \"glass\"\ngravity = [0.0, 0.0, -9.81]\n",
                  "[[interactions]]\na = \"glass\"\nb = \"glass\"\nrestitution = 0.5\nfriction = 0.5\n",
                  "[[import]]\nfile = \"" + csv + "\"\nmaterial = \"glass\"\n", "[time]\ndt = 4e-5\nend_time = 1.0\n"),
        scratch("settle.toml"));
}

}  // namespace

TEST(Distributed, BoxSettleAgreesWithSerial) {
    const scene::Scene sc = settle_case();  // 1024 beads
    sim::DistributedSimulation par(sc, comm());
    std::unique_ptr<sim::Simulation> ser;
    if (root()) ser = std::make_unique<sim::Simulation>(sc, 1);
    // Early on (0.02 s, first contacts, before round-off has grown): the serial state to rounding.
    par.advance(500);
    auto g = par.gather();
    if (root()) {
        ser->advance(500);
        const auto s = by_id(ser->particles());
        const double dx = max_difference(g.position, s.position), dv = max_difference(g.velocity, s.velocity);
        std::printf("[settle, %d ranks] t = 0.02 s: max |dx| %.3e m, max |dv| %.3e m/s, %llu serial contacts\n",
                    ranks(), dx, dv, static_cast<unsigned long long>(ser->diagnostics().contacts));
        EXPECT_LE(dx, 1e-12);
        EXPECT_LE(dv, 1e-10);
    }
    // Settled (0.24 s: the top layer lands at ~0.1 s): contacts per particle and the residual
    // kinetic energy against the serial run's. A settled bed's coordination number is a
    // statistic of the packing (round-off changes which contacts form, not how many on average).
    par.advance(5500);
    const sim::DistributedDiagnostics d = par.diagnostics();
    if (root()) {
        ser->advance(5500);
        const sim::Diagnostics s = ser->diagnostics();
        const double n = static_cast<double>(d.particles);
        const double z_par = 2.0 * static_cast<double>(d.contacts - d.wall_contacts) / n;
        const double z_ser = 2.0 * static_cast<double>(s.contacts - s.wall_contacts) / n;
        // Potential energy released by the fall, the scale of "at rest": m g × the fall height ~ 1 cm.
        const double m = 4.0 / 3.0 * M_PI * 8e-9 * 2500.0;
        const double scale = n * m * 9.81 * 0.01;
        std::printf(
            "[settle, %d ranks] t = 0.24 s: contacts per particle %.4f (serial %.4f), wall contacts %llu (%llu), "
            "KE %.3e J (serial %.3e J; scale %.3e J), imbalance %.3f, %zu rebuilds, %llu migrations\n",
            ranks(), z_par, z_ser, static_cast<unsigned long long>(d.wall_contacts),
            static_cast<unsigned long long>(s.wall_contacts), d.kinetic_energy, s.kinetic_energy, scale, d.imbalance,
            par.rebuild_count(), static_cast<unsigned long long>(d.migrated));
        EXPECT_EQ(d.particles, 1024u);
        EXPECT_NEAR(z_par, z_ser, 0.03 * z_ser);
        EXPECT_LT(d.kinetic_energy, 1e-3 * scale);
        EXPECT_LT(s.kinetic_energy, 1e-3 * scale);
        if (ranks() > 1) {
            EXPECT_LT(d.imbalance, 1.3);
        }
    }
    // The traffic tally of one step without a repartition: every ghost costs its update out
    // (x, v, ω: 9 doubles) and its force and torque back (6 doubles), 120 B; each rank sends one
    // update and one force message to each rank it exchanges ghosts with (here its neighbours).
    sim::DistributedDiagnostics before = par.diagnostics(), after = before;
    for (int k = 0; k < 50; ++k) {
        before = par.diagnostics();
        par.step();
        after = par.diagnostics();
        if (after.traffic.rebuilds == before.traffic.rebuilds) break;
    }
    if (root()) {
        EXPECT_EQ(after.traffic.rebuilds, before.traffic.rebuilds);
        EXPECT_EQ(after.traffic.steps, before.traffic.steps + 1);
        EXPECT_EQ(after.traffic.halo_bytes - before.traffic.halo_bytes, 120u * after.ghosts);
        EXPECT_EQ(after.traffic.halo_messages - before.traffic.halo_messages, ranks() > 1 ? 4u * (ranks() - 1) : 0u);
    }
}

TEST(Distributed, RerunIsBitIdentical) {
    const scene::Scene sc = settle_case();
    auto run = [&] {
        sim::DistributedSimulation par(sc, comm());
        par.advance(1500);  // to 0.06 s: the bottom layers in contact, beads crossing the cuts
        return par.gather();
    };
    const auto a = run(), b = run();
    if (root()) {
        ASSERT_EQ(a.size(), b.size());
        EXPECT_EQ(std::memcmp(a.position.data(), b.position.data(), sizeof(Vec3) * a.size()), 0);
        EXPECT_EQ(std::memcmp(a.velocity.data(), b.velocity.data(), sizeof(Vec3) * a.size()), 0);
        EXPECT_EQ(std::memcmp(a.angular_velocity.data(), b.angular_velocity.data(), sizeof(Vec3) * a.size()), 0);
        EXPECT_EQ(std::memcmp(a.force.data(), b.force.data(), sizeof(Vec3) * a.size()), 0);
    }
}

namespace {

/// The closed barrel with a rotating screw of cases/screw_closed_barrel.toml (700 beads filled at
/// random, two meshes), without its stress bins and CG, run briefly.
scene::Scene screw_case() {
    const std::string root_dir = SCREWDEM_SOURCE_DIR;
    std::ifstream f(root_dir + "/cases/screw_closed_barrel.toml");
    std::stringstream text;
    text << f.rdbuf();
    std::string t, line;
    while (std::getline(text, line)) {
        if (line.rfind("[[cg]]", 0) == 0) break;
        if (line.rfind("stress_", 0) != 0) t += line + "\n";  // the barrel's stress bins
    }
    t += "[time]\nrayleigh_fraction = 0.15\nend_time = 1.0\n";
    return scene::load_case_from_string(t, root_dir + "/cases/screw_closed_barrel.toml");
}

}  // namespace

TEST(Distributed, MeshWallsAreReplicatedScrewAgreesWithSerial) {
    // Every rank moves both meshes and evaluates its owned beads' mesh contacts. Early on (the
    // beads falling onto the barrel, the screw turning: mesh contacts on every rank) the state
    // and the summed mesh loads equal the serial run's to rounding; later the beads' contact
    // statistics agree with the serial run's, and no bead is lost or doubled.
    const scene::Scene sc = screw_case();
    sim::DistributedSimulation par(sc, comm());
    std::unique_ptr<sim::Simulation> ser;
    if (root()) ser = std::make_unique<sim::Simulation>(sc, 1);
    double worst_dx = 0, worst_dv = 0, worst_load = 0, peak_load = 0;
    std::uint64_t wall_contacts = 0;
    for (int block = 0; block < 10; ++block) {
        par.advance(100);
        const auto g = par.gather();
        const sim::DistributedDiagnostics d = par.diagnostics();
        if (!root()) continue;
        ser->advance(100);
        const auto s = by_id(ser->particles());
        ASSERT_EQ(g.size(), s.size());
        worst_dx = std::max(worst_dx, max_difference(g.position, s.position));
        worst_dv = std::max(worst_dv, max_difference(g.velocity, s.velocity));
        wall_contacts = std::max(wall_contacts, d.wall_contacts);
        ASSERT_EQ(d.mesh_loads.size(), 2u);
        for (std::size_t m = 0; m < 2; ++m) {
            const auto [f, t] = ser->mesh_load(m);
            peak_load = std::max(peak_load, norm(f));
            worst_load = std::max(worst_load, norm(d.mesh_loads[m].first - f));
            worst_load = std::max(worst_load, norm(d.mesh_loads[m].second - t) / 0.025);  // torque / R_b
        }
    }
    if (root()) {
        std::printf(
            "[screw, %d ranks] 1000 steps: max |dx| %.3e m, |dv| %.3e m/s, mesh load |dF| %.3e of %.3e N, "
            "%llu wall contacts\n",
            ranks(), worst_dx, worst_dv, worst_load, peak_load, static_cast<unsigned long long>(wall_contacts));
        EXPECT_GT(wall_contacts, 100u);  // the beads do touch the meshes
        EXPECT_GT(peak_load, 0.0);
        EXPECT_LE(worst_dx, 1e-12);
        EXPECT_LE(worst_dv, 1e-10);
        EXPECT_LE(worst_load, 1e-9 * peak_load);
    }
    // Then 0.035–0.07 s later (600–1200 more steps, the bed stirred by the screw): contact
    // statistics averaged over 6 samples 100 steps apart against the serial run's. Round-off
    // grows into a different realisation (averaged over steps 2200–3200 the coordination numbers
    // of the two differed by 0.04–1.6 % at 1–3 ranks; here by < 0.05 %): 5 % tolerance.
    par.advance(600);
    if (root()) ser->advance(600);
    double z_par = 0, z_ser = 0, w_par = 0, w_ser = 0, ke_par = 0, ke_ser = 0;
    sim::DistributedDiagnostics d;
    for (int k = 0; k < 6; ++k) {
        par.advance(100);
        d = par.diagnostics();
        if (!root()) continue;
        ser->advance(100);
        const sim::Diagnostics s = ser->diagnostics();
        const double n = static_cast<double>(d.particles);
        z_par += 2.0 * static_cast<double>(d.contacts - d.wall_contacts) / n / 6;
        z_ser += 2.0 * static_cast<double>(s.contacts - s.wall_contacts) / n / 6;
        w_par += static_cast<double>(d.wall_contacts) / n / 6;
        w_ser += static_cast<double>(s.wall_contacts) / n / 6;
        ke_par += d.kinetic_energy / 6;
        ke_ser += s.kinetic_energy / 6;
    }
    const auto g = par.gather();
    if (root()) {
        std::printf(
            "[screw, %d ranks] steps 1700-2200: contacts per particle %.4f (serial %.4f), mesh contacts per "
            "particle %.4f (%.4f), KE %.4e J (%.4e), %zu rebuilds, %llu migrations, imbalance %.3f\n",
            ranks(), z_par, z_ser, w_par, w_ser, ke_par, ke_ser, par.rebuild_count(),
            static_cast<unsigned long long>(d.migrated), d.imbalance);
        EXPECT_EQ(d.particles, 700u);
        std::set<std::uint64_t> ids(g.id.begin(), g.id.end());
        EXPECT_EQ(ids.size(), 700u);
        EXPECT_NEAR(z_par, z_ser, 0.05 * z_ser);
        EXPECT_NEAR(w_par, w_ser, 0.05 * w_ser);
        if (ranks() > 1) {
            EXPECT_GT(d.migrated, 0u);
        }
    }
}

TEST(Distributed, MeshContactHistoryTravelsWithMigratingParticles) {
    // A bead resting (gravity) on a plate that translates along x at 0.5 m/s; the bead starts at
    // 0.49 m/s, so friction (μ = 0.5) drags it up to the plate's speed and the tangential spring
    // of its mesh contact is loaded. It crosses the cut x = 0.05 3 ms in, migrating with that
    // history: a spring lost or garbled in the migration changes the tangential force, and the
    // bead's velocity, far beyond rounding.
    const std::string plate = scratch("plate_r" + std::to_string(comm().rank()) + ".off");
    {
        std::ofstream f(plate);
        f << "OFF\n4 2 0\n-0.2 -0.01 0\n0.3 -0.01 0\n0.3 0.05 0\n-0.2 0.05 0\n3 0 1 2\n3 0 2 3\n";
    }
    const double R = 0.002, v = 0.49;
    const std::string csv = write_particles("on_plate",
                                            {{{0.05 - 0.5 * 0.003, 0.02, R - 2e-6, R, v, 0.0, 0.0, 0.0, 0.0, 0.0}}});
    const std::string text = case_text(
        "[domain]\nlo = [0.0, 0.0, -0.01]\nhi = [0.1, 0.04, 0.03]\nboundary = \"open\"\ngravity = [0.0, 0.0, -9.81]\n",
        "[[interactions]]\na = \"glass\"\nb = \"glass\"\nrestitution = 0.5\nfriction = 0.5\n",
        "[[import]]\nfile = \"" + csv +
            "\"\nmaterial = \"glass\"\n"
            "[[mesh]]\nname = \"plate\"\nfile = \"" +
            plate +
            "\"\nmaterial = \"glass\"\nmotion = \"translate\"\n"
            "velocity = [0.5, 0.0, 0.0]\n",
        "[time]\ndt = 1e-5\nend_time = 0.01\n");
    const scene::Scene sc = scene::load_case_from_string(text, scratch("on_plate.toml"));
    sim::DistributedOptions o;
    o.fixed_cuts = cuts_at(0.0, 0.05, 0.1);
    sim::DistributedSimulation par(sc, comm(), o);
    std::unique_ptr<sim::Simulation> ser;
    if (root()) ser = std::make_unique<sim::Simulation>(sc, 1);
    double worst_velocity = 0.0, worst_spin = 0.0, peak_tangential = 0.0;
    for (int k = 0; k < 600; ++k) {
        par.step();
        const particles::ParticleStore g = par.gather();
        if (!root()) continue;
        ser->step();
        const particles::ParticleStore s = by_id(ser->particles());
        peak_tangential = std::max(peak_tangential, std::hypot(s.force[0].x, s.force[0].y));
        worst_velocity = std::max(worst_velocity, max_difference(g.velocity, s.velocity));
        worst_spin = std::max(worst_spin, max_difference(g.angular_velocity, s.angular_velocity) * R);
    }
    const sim::DistributedDiagnostics d = par.diagnostics();
    if (root()) {
        std::printf(
            "[bead on a moving plate, %d ranks] peak tangential force %.3e N, %llu migrations, max |dv| %.3e m/s, "
            "max R|dw| %.3e m/s, %llu mesh contacts\n",
            ranks(), peak_tangential, static_cast<unsigned long long>(d.migrated), worst_velocity, worst_spin,
            static_cast<unsigned long long>(d.wall_contacts));
        EXPECT_EQ(d.wall_contacts, 1u);  // still on the plate
        EXPECT_GT(peak_tangential, 0.0);
        if (ranks() > 1) {
            EXPECT_EQ(d.migrated, 1u);
        }
        EXPECT_LE(worst_velocity, 1e-12);
        EXPECT_LE(worst_spin, 1e-12);
    }
}

TEST(Distributed, RefusesWhatItDoesNotSupport) {
    const std::string root_dir = SCREWDEM_SOURCE_DIR;
    const scene::Scene sc = scene::load_case(root_dir + "/cases/demo_settle.toml");
    try {
        sim::check_distributed_support(sc);
        ADD_FAILURE() << "snapshots were accepted";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("output.snapshot_interval"), std::string::npos) << m;
        EXPECT_NE(m.find("run with 1 rank"), std::string::npos) << m;
    }
    // Mesh walls run; their binned wall stress and the feeder's rate insertion do not yet.
    const scene::Scene bins = scene::load_case(root_dir + "/cases/screw_closed_barrel.toml");
    try {
        sim::check_distributed_support(bins);
        ADD_FAILURE() << "binned mesh stress was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("mesh.stress_axial_bins"), std::string::npos) << e.what();
    }
    const scene::Scene feeder = scene::load_case(root_dir + "/cases/feeder_demo.toml");
    EXPECT_THROW(sim::check_distributed_support(feeder), InputError);
}

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    parallel::world();  // MPI initialised before the first test
    if (!root()) {      // one report: rank 0's
        auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
        delete listeners.Release(listeners.default_result_printer());
    }
    const int failed = RUN_ALL_TESTS();
    // A failure on any rank fails the run.
    std::vector<double> f{static_cast<double>(failed)};
    comm().sum(std::span<double>(f));
    return f[0] > 0 ? 1 : 0;
}
