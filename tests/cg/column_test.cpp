// A static column under gravity and the small/large-width limits of the coarse-grained fields.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "screwdem/cg/coarse_grainer.hpp"
#include "screwdem/core/constants.hpp"

namespace screwdem::cg {
namespace {

using particles::ParticleStore;

constexpr double density_p = 2500.0, g = 9.81;

// A simple-cubic stack of touching spheres (diameter d) in n × n columns of K spheres on a floor at
// z = 0, periodic in x and y. Static equilibrium fixes every force: the contact between spheres k
// and k+1 of a column carries the weight of the K-1-k spheres above k, the floor carries K.
struct Column {
    double d = 1e-3;
    int n = 3, K = 20;
    ParticleStore particles;
    std::vector<ContactSample> contacts;
    domain::Box box;
    double m = 0.0;

    Column() {
        box.lo = {0, 0, 0};
        box.hi = {n * d, n * d, (K + 4) * d};
        box.boundary = {domain::Boundary::periodic, domain::Boundary::periodic, domain::Boundary::walls};
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < K; ++k)
                    particles.add(particles.size(), {(i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d}, {}, {}, 0.5 * d,
                                  density_p, 0);
        m = particles.mass[0];
        for (std::uint32_t c = 0; c < std::uint32_t(n * n); ++c) {
            const std::uint32_t base = c * std::uint32_t(K);
            const Vec3 x0 = particles.position[base];
            contacts.push_back({base, -1, {x0.x, x0.y, 0.0}, {0, 0, K * m * g}});
            for (int k = 0; k + 1 < K; ++k)
                contacts.push_back(
                    {base + std::uint32_t(k), std::int64_t(base) + k + 1, {}, {0, 0, -(K - 1 - k) * m * g}});
        }
    }
};

TEST(StaticColumn, SmallWidthGivesTheForcePerColumnArea) {
    // Between the centres of spheres k and k+1 the microscopic stress is (K-1-k) m g / d².
    const Column col;
    const double w = col.d / 200.0, dz = col.d / 10.0;
    const std::size_t cells = std::size_t(std::lround(col.box.hi.z / dz));
    CoarseGrainer cg(GridSpec::cartesian(col.box.lo, col.box.hi, {1, 1, cells}, {true, true, false}),
                     KernelType::gaussian, w, {.fabric = true});
    cg.accumulate(col.particles, col.contacts, col.box);
    const Fields f = cg.fields();
    for (std::size_t c = 0; c < cells; ++c) {
        const double z0 = f.edges[2][c], z1 = f.edges[2][c + 1];
        const double k = std::floor((z0 - 0.5 * col.d) / col.d);  // sphere below the cell
        if (k < 0 || k + 1 >= col.K) continue;
        if (z0 - (k + 0.5) * col.d < 3 * w || (k + 1.5) * col.d - z1 < 3 * w) continue;  // kernel on a centre
        EXPECT_NEAR(f.at("contact_stress", c, 8), (col.K - 1 - k) * col.m * g / (col.d * col.d), 1e-9) << c;
        EXPECT_NEAR(f.at("contact_stress", c, 0), 0.0, 1e-12);
    }
    // Every sphere of the bulk has two contacts (below and above), all vertical.
    const std::size_t mid = std::size_t(10.5 * col.d / dz);
    EXPECT_NEAR(f.at("coordination_number", mid), 2.0, 1e-12);
    EXPECT_NEAR(f.at("fabric", mid, 8), 2.0 * f.at("volume_fraction", mid), 1e-12);
    EXPECT_NEAR(f.at("fabric", mid, 0), 0.0, 1e-15);
}

class ColumnKernels : public ::testing::TestWithParam<KernelType> {};

TEST_P(ColumnKernels, VerticalStressBalancesTheWeightAbove) {
    // σ_zz(z) = ρ_p g ∫_z^∞ φ dz' with the integral taken from the coarse-grained φ itself.
    const Column col;
    const double w = GetParam() == KernelType::gaussian ? 0.5 * col.d : 1.5 * col.d;
    const double dz = col.d / 10.0;
    const std::size_t cells = std::size_t(std::lround(col.box.hi.z / dz));
    CoarseGrainer cg(GridSpec::cartesian(col.box.lo, col.box.hi, {1, 1, cells}, {true, true, false}), GetParam(), w);
    cg.accumulate(col.particles, col.contacts, col.box);
    const Fields f = cg.fields();
    double above = 0.0;  // ∫ φ dz over the cells above the current one
    double worst = 0.0;
    for (std::size_t c = cells; c-- > 0;) {
        const double phi = f.at("volume_fraction", c);
        const double weight = density_p * g * (above + 0.5 * phi * dz);
        above += phi * dz;
        const double z = f.centres[2][c];
        if (z < 3.0 * col.d || z > (col.K - 3) * col.d) continue;  // away from floor and free top
        const double szz = f.at("contact_stress", c, 8);
        worst = std::max(worst, std::abs(szz - weight) / weight);
        EXPECT_NEAR(szz, weight, 1e-3 * weight) << "z = " << z;
    }
    RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST_P(ColumnKernels, BranchQuadratureAgreesWithTheExactLineIntegral) {
    // A single smoothed cell along the periodic x axis gives weight 1 everywhere but sends the
    // contacts through the Gauss-Legendre path: it must reproduce the closed-form 1-D result.
    const Column col;
    const double dz = col.d / 10.0;
    const std::size_t cells = std::size_t(std::lround(col.box.hi.z / dz));
    for (double w : {0.25 * col.d, 0.5 * col.d, col.d}) {
        CoarseGrainer exact(GridSpec::cartesian(col.box.lo, col.box.hi, {1, 1, cells}, {true, true, false}), GetParam(),
                            w);
        CoarseGrainer quad(GridSpec::cartesian(col.box.lo, col.box.hi, {1, 1, cells}, {false, true, false}), GetParam(),
                           w);
        exact.accumulate(col.particles, col.contacts, col.box);
        quad.accumulate(col.particles, col.contacts, col.box);
        const Fields a = exact.fields(), b = quad.fields();
        const double scale = col.K * col.m * g / (col.d * col.d);
        double worst = 0.0;
        for (std::size_t c = 0; c < cells; ++c)
            worst = std::max(worst, std::abs(a.at("contact_stress", c, 8) - b.at("contact_stress", c, 8)) / scale);
        EXPECT_LT(worst, 2e-3) << "w = " << w;
        RecordProperty("worst_w" + std::to_string(int(std::lround(w / col.d * 100))), std::to_string(worst));
    }
}

TEST_P(ColumnKernels, SmallWidthRecoversParticleLevelDensity) {
    // With w far below the cell size, each cell holds exactly the mass of the centres inside it.
    const double L = 0.01, dz = L / 16;
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(0.0, L);
    ParticleStore ps;
    for (int i = 0; i < 500; ++i) ps.add(i, {u(rng), u(rng), u(rng)}, {}, {}, 2e-4, density_p, 0);
    domain::Box box;
    box.hi = {L, L, L};
    CoarseGrainer cg(GridSpec::cartesian({0, 0, 0}, {L, L, L}, {1, 1, 16}, {true, true, false}), GetParam(), 1e-9);
    cg.accumulate(ps, {}, box);
    const Fields f = cg.fields();
    std::vector<double> hist(16, 0.0);
    for (std::size_t i = 0; i < ps.size(); ++i) hist[std::size_t(ps.position[i].z / dz)] += ps.mass[i];
    for (std::size_t c = 0; c < 16; ++c)
        EXPECT_NEAR(f.at("density", c), hist[c] / (L * L * dz), 1e-12 * density_p) << c;
}

TEST_P(ColumnKernels, LargerWidthSmoothsMonotonically) {
    // A single layer of spheres at z0: once the support spans more than a cell (below that the
    // cell average is the binned value, tested above) the peak of φ(z) falls and its spread grows.
    const double L = 0.01, z0 = 0.503 * L;
    ParticleStore ps;
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 10; ++j)
            ps.add(ps.size(), {(i + 0.5) * 1e-3, (j + 0.5) * 1e-3, z0}, {}, {}, 5e-4, density_p, 0);
    domain::Box box;
    box.hi = {L, L, L};
    double last_peak = INFINITY, last_spread = 0.0;
    for (double w : {2e-4, 3e-4, 5e-4, 8e-4, 1.3e-3, 2e-3}) {
        CoarseGrainer cg(GridSpec::cartesian({0, 0, 0}, {L, L, L}, {1, 1, 100}, {true, true, false}), GetParam(), w);
        cg.accumulate(ps, {}, box);
        const Fields f = cg.fields();
        double peak = 0.0, m0 = 0.0, m2 = 0.0;
        for (std::size_t c = 0; c < f.size(); ++c) {
            const double phi = f.at("volume_fraction", c), z = f.centres[2][c] - z0;
            peak = std::max(peak, phi);
            m0 += phi;
            m2 += phi * z * z;
        }
        EXPECT_LT(peak, last_peak) << "w = " << w;
        EXPECT_GT(m2 / m0, last_spread) << "w = " << w;
        last_peak = peak;
        last_spread = m2 / m0;
    }
}

INSTANTIATE_TEST_SUITE_P(Shapes, ColumnKernels, ::testing::Values(KernelType::gaussian, KernelType::lucy),
                         [](const auto& info) { return std::string(kernel_name(info.param)); });

}  // namespace
}  // namespace screwdem::cg
