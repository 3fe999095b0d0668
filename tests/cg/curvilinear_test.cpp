// Cylindrical and helical (screw) grids: coordinates, conservation, rotation and frames.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "screwdem/cg/coarse_grainer.hpp"
#include "screwdem/cg/sampling_window.hpp"
#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"

namespace screwdem::cg {
namespace {

using particles::ParticleStore;

constexpr double density_p = 2500.0;

double integral(const Fields& f, const char* name, std::size_t comp = 0) {
    double s = 0.0;
    for (std::size_t c = 0; c < f.size(); ++c) s += f.at(name, c, comp) * f.cell_volume[c];
    return s;
}

// Particles uniformly inside the cylinder r < R, 0 < z < H about the z axis through (ox, oy).
ParticleStore cylinder_cloud(std::size_t n, double R, double H, const Vec3& o, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ParticleStore ps;
    while (ps.size() < n) {
        const Vec3 d{R * (2 * u(rng) - 1), R * (2 * u(rng) - 1), H * u(rng)};
        if (d.x * d.x + d.y * d.y > R * R) continue;
        ps.add(ps.size(), o + d, {}, {}, 1e-4 + 2e-4 * u(rng), density_p, 0);
    }
    return ps;
}

double total_mass(const ParticleStore& ps) {
    double m = 0.0;
    for (double x : ps.mass) m += x;
    return m;
}

class CurvilinearKernels : public ::testing::TestWithParam<KernelType> {};

TEST_P(CurvilinearKernels, DensityIntegratesToTheTotalMassDownToTheAxis) {
    const double R = 0.01, H = 0.02;
    const Vec3 o{0.03, -0.02, 0.0};
    const ParticleStore ps = cylinder_cloud(400, R, H, o, 4);
    const double mass = total_mass(ps);
    domain::Box box;
    box.lo = {-1, -1, -1};
    box.hi = {1, 1, 1};
    for (double w : {1e-6, 5e-4, 3e-3}) {
        const double c = 3 * w;
        const GridAxis r{0, R + c + 1e-4, 9}, z{-c - 1e-4, H + c + 1e-4, 7};
        for (const GridSpec& g :
             {GridSpec::cylindrical(o, {0, 0, 1}, {1, 0, 0}, r, {0, 2 * pi, 1, true}, z),
              GridSpec::cylindrical(o, {0, 0, 1}, {1, 1, 0}, r, {0, 2 * pi, 12}, z),
              GridSpec::helical(o, {0, 0, 1}, {0, 1, 0}, 0.013, r, z, {0, 2 * pi, 5}),
              GridSpec::helical(o, {0, 0, 1}, {0, 1, 0}, -0.007, r, {-1, 1, 1, true}, {0, 2 * pi, 8})}) {
            CoarseGrainer cg(g, GetParam(), w);
            cg.accumulate(ps, {}, box);
            EXPECT_NEAR(integral(cg.fields(), "density"), mass, 1e-12 * mass) << "w = " << w;
        }
    }
}

TEST_P(CurvilinearKernels, SolidBodyRotationGivesOmegaR) {
    // Equal-mass rings at the radial cell centres: every interior kernel sees rings placed
    // symmetrically about its cell, so u_θ = ω r_c exactly there, and u_r = u_z = 0.
    const double dr = 1e-3, omega = 5.0;
    const Vec3 o{0.1, 0.2, 0.3}, e = normalized(Vec3{1, 2, 2});
    const Vec3 e1 = normalized(cross(e, Vec3{0, 0, 1})), e2 = cross(e, e1);
    ParticleStore ps;
    for (int k = 0; k < 20; ++k) {
        const double r = (k + 0.5) * dr;
        for (int n = 0; n < 12; ++n) {
            const double t = 2 * pi * (n + 0.25 * k) / 12;
            const Vec3 x = o + r * (std::cos(t) * e1 + std::sin(t) * e2) + 1e-3 * std::sin(3.0 * n) * e;
            ps.add(ps.size(), x, omega * cross(e, x - o), {}, 1e-4, density_p, 0);
        }
    }
    domain::Box box;
    box.lo = {-1, -1, -1};
    CoarseGrainer cg(GridSpec::cylindrical(o, e, e1, {0, 20 * dr, 20}, {0, 2 * pi, 1, true}, {-0.01, 0.01, 1, true}),
                     GetParam(), 0.6 * dr);
    cg.accumulate(ps, {}, box);
    const Fields f = cg.fields();
    for (std::size_t c = 3; c < 17; ++c) {
        EXPECT_NEAR(f.at("velocity", c, 1), omega * f.centres[0][c], 1e-13) << c;
        EXPECT_NEAR(f.at("velocity", c, 0), 0.0, 1e-13);
        EXPECT_NEAR(f.at("velocity", c, 2), 0.0, 1e-13);
    }
}

TEST_P(CurvilinearKernels, HelicalCoordinatesPlaceParticlesInTheirCells) {
    // Particles built from (r, ζ, φ) by the documented inverse map land in their cell, with
    // density m / V_cell, V_cell = (r1² - r0²)/2 Δζ Δφ; velocity components follow the frame.
    const double p = -0.012, h = p / (2 * pi), phase = 0.4, Omega = 7.0, V = 0.2;
    const Vec3 o{0.0, 0.01, 0.0}, e{1, 0, 0}, e1{0, 1, 0}, e2 = cross(e, e1);
    const GridAxis r{0.0, 0.01, 5}, zeta{-0.02, 0.02, 8}, phi{0, 2 * pi, 6};
    GridSpec spec = GridSpec::helical(o, e, e1, p, r, zeta, phi);
    spec.phase = phase;
    CoarseGrainer cg(spec, GetParam(), 1e-7);
    ParticleStore ps;
    std::vector<std::array<std::size_t, 3>> cell;
    for (std::size_t i = 0; i < 5; ++i)
        for (std::size_t j = 0; j < 8; j += 3)
            for (std::size_t k = 0; k < 6; k += 2) {
                const double rr = (i + 0.5) * 0.002, zz = -0.02 + (j + 0.3) * 0.005, ff = (k + 0.6) * pi / 3;
                const double theta = ff + 2 * pi * zz / p + phase;
                const Vec3 d = zz * e + rr * (std::cos(theta) * e1 + std::sin(theta) * e2);
                ps.add(ps.size(), o + d, Omega * cross(e, d) + V * e, {}, 1e-4, density_p, 0);
                cell.push_back({i, j, k});
            }
    domain::Box box;
    box.lo = {-1, -1, -1};
    cg.accumulate(ps, {}, box);
    const Fields f = cg.fields();
    for (std::size_t n = 0; n < ps.size(); ++n) {
        const auto [i, j, k] = cell[n];
        const std::size_t c = f.index(i, j, k);
        const double r0 = i * 0.002, r1 = r0 + 0.002;
        EXPECT_NEAR(f.at("density", c) * 0.5 * (r1 * r1 - r0 * r0) * 0.005 * (pi / 3), ps.mass[n], 1e-9 * ps.mass[n]);
        // e_φ = (r e_θ + h e_z)/√(r² + h²), e_ζ = (r e_z - h e_θ)/√(r² + h²), v = Ω r e_θ + V e_z.
        const double rr = (i + 0.5) * 0.002, s = 1 / std::sqrt(rr * rr + h * h);
        EXPECT_NEAR(f.at("velocity", c, 0), 0.0, 1e-12);
        EXPECT_NEAR(f.at("velocity", c, 1), (V * rr - Omega * rr * h) * s, 1e-12);
        EXPECT_NEAR(f.at("velocity", c, 2), (Omega * rr * rr + V * h) * s, 1e-12);
    }
    // Every other cell is empty.
    double occupied = 0.0;
    for (std::size_t c = 0; c < f.size(); ++c) occupied += f.at("density", c) > 0.0;
    EXPECT_EQ(occupied, double(ps.size()));
}

TEST_P(CurvilinearKernels, ContactStressIntegratesToTheVirial) {
    // tr σ is frame invariant and each quadrature point's weights sum to one, so Σ tr σ V = -Σ f·b;
    // e_z is a frame vector of the cylindrical grid, so Σ σ_zz V = -Σ f_z b_z as well.
    const double R = 0.01, H = 0.02, a = 4e-4;
    const Vec3 o{0, 0, 0};
    ParticleStore ps = cylinder_cloud(100, R, H, o, 6);
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<ContactSample> contacts;
    double trace = 0.0, zz = 0.0;
    for (std::uint32_t i = 0; i < 100; ++i) {
        const Vec3 b = 2 * a * normalized(Vec3{u(rng), u(rng), u(rng)});
        ps.add(100 + i, ps.position[i] + b, {}, {}, a, density_p, 0);
        const Vec3 f{u(rng), u(rng), u(rng)};
        contacts.push_back({i, 100 + i, {}, f});
        const Vec3 cp = ps.position[i] + a * normalized(Vec3{u(rng), u(rng), u(rng)});
        const Vec3 fw{u(rng), u(rng), u(rng)};
        contacts.push_back({i, -1, cp, fw});
        trace -= dot(f, b) + dot(fw, cp - ps.position[i]);
        zz -= f.z * b.z + fw.z * (cp - ps.position[i]).z;
    }
    domain::Box box;
    box.lo = {-1, -1, -1};
    const double w = 5e-4, c = 3 * w + 2 * a;
    const GridAxis r{0, R + c, 12}, z{-c, H + c, 10};
    const GridSpec cyl = GridSpec::cylindrical(o, {0, 0, 1}, {1, 0, 0}, r, {0, 2 * pi, 1, true}, z);
    for (const GridSpec& g : {cyl, GridSpec::cylindrical(o, {0, 0, 1}, {1, 0, 0}, r, {0, 2 * pi, 6}, z),
                              GridSpec::helical(o, {0, 0, 1}, {1, 0, 0}, 0.01, r, z, {0, 2 * pi, 4})}) {
        CoarseGrainer cg(g, GetParam(), w);
        cg.accumulate(ps, contacts, box);
        const Fields f = cg.fields();
        EXPECT_NEAR(integral(f, "contact_stress", 0) + integral(f, "contact_stress", 4) + integral(f, "contact_stress", 8),
                    trace, 1e-12 * 200);
        if (g.system == CoordinateSystem::cylindrical) {
            EXPECT_NEAR(integral(f, "contact_stress", 8), zz, 1e-12 * 200);
        }
    }
}

TEST_P(CurvilinearKernels, PeriodicScrewAxisWrapsTheKernel) {
    // Box periodic along the screw axis x with length 3 pitches: mass is conserved for particles
    // at the periodic faces; a length that is not a whole number of pitches is refused.
    const double p = 0.01;
    domain::Box box;
    box.lo = {0, -0.02, -0.02};
    box.hi = {3 * p, 0.02, 0.02};
    box.boundary = {domain::Boundary::periodic, domain::Boundary::walls, domain::Boundary::walls};
    ParticleStore ps;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 200; ++i)
        ps.add(i, {u(rng) < 0.5 ? 1e-4 * u(rng) : 3 * p - 1e-4 * u(rng), 0.008 * u(rng), 0.008 * u(rng)}, {}, {}, 2e-4,
               density_p, 0);
    const GridSpec g = GridSpec::helical({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, p, {0, 0.015, 4}, {0, 3 * p, 9},
                                         {0, 2 * pi, 4});
    CoarseGrainer cg(g, GetParam(), 1e-3);
    cg.accumulate(ps, {}, box);
    EXPECT_NEAR(integral(cg.fields(), "density"), total_mass(ps), 1e-12 * total_mass(ps));
    box.hi.x = 2.5 * p;
    EXPECT_THROW(cg.accumulate(ps, {}, box), InputError);
}

INSTANTIATE_TEST_SUITE_P(Shapes, CurvilinearKernels, ::testing::Values(KernelType::gaussian, KernelType::lucy),
                         [](const auto& info) { return std::string(kernel_name(info.param)); });

TEST(TimeAverage, AveragesSamplesAndCountsThem) {
    // Two samples, the particle moved between them: each position holds half the mass on average;
    // velocities +a and -a average to u = 0 with kinetic stress ρ a² (fluctuations about <u>).
    const double L = 0.01, a = 0.5;
    ParticleStore ps;
    ps.add(0, {0.25 * L, 0.5 * L, 0.5 * L}, {a, 0, 0}, {}, 1e-3, density_p, 0);
    domain::Box box;
    box.hi = {L, L, L};
    CoarseGrainer cg(GridSpec::cartesian({0, 0, 0}, {L, L, L}, {2, 1, 1}, {false, true, true}), KernelType::lucy, 1e-3);
    cg.accumulate(ps, {}, box);
    ps.position[0].x = 0.75 * L;
    ps.velocity[0].x = -a;
    cg.accumulate(ps, {}, box);
    const Fields f = cg.fields();
    EXPECT_EQ(f.samples, 2u);
    const double rho = ps.mass[0] / (0.5 * L * L * L) / 2.0;
    for (std::size_t c = 0; c < 2; ++c) EXPECT_NEAR(f.at("density", c), rho, 1e-12 * rho);
    cg.reset();
    ps.position[0].x = 0.25 * L;
    ps.velocity[0].x = a;
    cg.accumulate(ps, {}, box);
    ps.velocity[0].x = -a;
    cg.accumulate(ps, {}, box);
    const Fields g = cg.fields();
    const double rho1 = ps.mass[0] / (0.5 * L * L * L);
    EXPECT_NEAR(g.at("velocity", 0, 0), 0.0, 1e-15);
    EXPECT_NEAR(g.at("kinetic_stress", 0, 0), rho1 * a * a, 1e-12 * rho1 * a * a);
}

TEST(SamplingWindow, SelectsStepsInsideTheWindow) {
    const SamplingWindow win{0.1, 0.2, 5};
    EXPECT_FALSE(win.due(10, 0.05));
    EXPECT_TRUE(win.due(10, 0.1));
    EXPECT_FALSE(win.due(12, 0.15));
    EXPECT_TRUE(win.due(15, 0.2));
    EXPECT_FALSE(win.due(20, 0.21));
}

TEST(GridValidation, RejectsBadInput) {
    EXPECT_THROW(CoarseGrainer(GridSpec::cartesian({0, 0, 0}, {1, 1, 1}, {1, 1, 4}), KernelType::gaussian, 0.0),
                 InputError);
    EXPECT_THROW(Grid(GridSpec::cartesian({0, 0, 0}, {1, 0, 1}, {1, 1, 4})), InputError);
    EXPECT_THROW(Grid(GridSpec::cylindrical({}, {0, 0, 1}, {0, 0, 2}, {0, 1, 2}, {0, 7, 1}, {0, 1, 1})), InputError);
    EXPECT_THROW(Grid(GridSpec::helical({}, {0, 0, 1}, {1, 0, 0}, 0.0, {0, 1, 2}, {0, 1, 1}, {0, 6, 1})), InputError);
}

}  // namespace
}  // namespace screwdem::cg
