// Cartesian coarse-graining: conservation, bulk values, kinematics, stresses and smoothing limits.
// Expected values come from the configuration (total mass, imposed flow, applied forces), never
// from the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "screwdem/cg/coarse_grainer.hpp"
#include "screwdem/core/constants.hpp"

namespace screwdem::cg {
namespace {

using particles::ParticleStore;

constexpr double density_p = 2500.0;  // particle material density [kg/m^3]

domain::Box periodic_box(double L) {
    domain::Box b;
    b.lo = {0, 0, 0};
    b.hi = {L, L, L};
    b.boundary = {domain::Boundary::periodic, domain::Boundary::periodic, domain::Boundary::periodic};
    return b;
}

ParticleStore random_particles(std::size_t n, const Vec3& lo, const Vec3& hi, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ParticleStore ps;
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 x{lo.x + u(rng) * (hi.x - lo.x), lo.y + u(rng) * (hi.y - lo.y), lo.z + u(rng) * (hi.z - lo.z)};
        ps.add(i, x, {u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}, {}, 2e-4 + 3e-4 * u(rng), density_p, 0);
    }
    return ps;
}

double total(const ParticleStore& ps, const std::vector<double>& v) {
    double s = 0.0;
    for (std::size_t i = 0; i < ps.size(); ++i) s += v[i];
    return s;
}

double integral(const Fields& f, const char* name, std::size_t comp = 0) {
    double s = 0.0;
    for (std::size_t c = 0; c < f.size(); ++c) s += f.at(name, c, comp) * f.cell_volume[c];
    return s;
}

class CartesianKernels : public ::testing::TestWithParam<KernelType> {};

TEST_P(CartesianKernels, DensityIntegratesToTheTotalMassForAnyWidth) {
    const double L = 0.01;
    const domain::Box box = periodic_box(L);
    const ParticleStore ps = random_particles(300, {0, 0, 0}, {L, L, L}, 7);
    const double mass = total(ps, ps.mass);
    const std::vector<GridSpec> grids = {GridSpec::cartesian({0, 0, 0}, {L, L, L}, {1, 1, 23}, {true, true, false}),
                                         GridSpec::cartesian({0, 0, 0}, {L, L, L}, {11, 1, 7}, {false, true, false}),
                                         GridSpec::cartesian({0, 0, 0}, {L, L, L}, {6, 7, 8})};
    for (const GridSpec& g : grids)
        for (double w : {1e-6, 4e-4, 2e-3, 2e-2}) {  // from far below a cell to twice the box edge
            CoarseGrainer cg(g, GetParam(), w);
            cg.accumulate(ps, {}, box);
            EXPECT_NEAR(integral(cg.fields(), "density"), mass, 1e-12 * mass) << "w = " << w;
        }
    // Walls instead of periodic faces: exact as long as the kernel mass stays inside the grid.
    domain::Box walled = box;
    walled.boundary = {domain::Boundary::walls, domain::Boundary::walls, domain::Boundary::walls};
    const ParticleStore inner = random_particles(200, {0.3 * L, 0.3 * L, 0.3 * L}, {0.7 * L, 0.7 * L, 0.7 * L}, 8);
    CoarseGrainer cg(grids[2], GetParam(), 0.2 * L / 3.0);
    cg.accumulate(inner, {}, walled);
    EXPECT_NEAR(integral(cg.fields(), "density"), total(inner, inner.mass), 1e-12 * total(inner, inner.mass));
}

// Random sequential addition of equal spheres at volume fraction phi in a periodic cube.
ParticleStore random_packing(double L, double R, double phi, unsigned seed) {
    const double vp = 4.0 / 3.0 * pi * R * R * R;
    const std::size_t n = std::size_t(phi * L * L * L / vp);
    const int nc = int(L / (2.0 * R));
    const double cell = L / nc;
    std::vector<std::vector<std::size_t>> bins(std::size_t(nc) * nc * nc);
    const domain::Box box = periodic_box(L);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, L);
    ParticleStore ps;
    auto bin = [&](int i, int j, int k) -> auto& {
        auto m = [nc](int a) { return ((a % nc) + nc) % nc; };
        return bins[(std::size_t(m(i)) * nc + m(j)) * nc + m(k)];
    };
    while (ps.size() < n) {
        const Vec3 x{u(rng), u(rng), u(rng)};
        const int ci = int(x.x / cell), cj = int(x.y / cell), ck = int(x.z / cell);
        bool free = true;
        for (int a = -1; a <= 1 && free; ++a)
            for (int b = -1; b <= 1 && free; ++b)
                for (int c = -1; c <= 1 && free; ++c)
                    for (std::size_t o : bin(ci + a, cj + b, ck + c))
                        if (norm2(box.minimum_image(ps.position[o], x)) < 4.0 * R * R) free = false;
        if (!free) continue;
        bin(ci, cj, ck).push_back(ps.size());
        ps.add(ps.size(), x, {}, {}, R, density_p, 0);
    }
    return ps;
}

TEST_P(CartesianKernels, RandomPackingHasItsVolumeFractionInTheBulk) {
    const double L = 0.02, R = 5e-4, phi = 0.3;
    const ParticleStore ps = random_packing(L, R, phi, 11);
    const double phi_exact = double(ps.size()) * 4.0 / 3.0 * pi * R * R * R / (L * L * L);
    CoarseGrainer cg(GridSpec::cartesian({0, 0, 0}, {L, L, L}, {1, 1, 10}, {true, true, false}), GetParam(), 2 * R);
    cg.accumulate(ps, {}, periodic_box(L));
    const Fields f = cg.fields();
    double mean = 0.0;
    for (std::size_t c = 0; c < f.size(); ++c) {
        // Each slab holds ~700 spheres; RSA at φ = 0.3 fluctuates well below the 4 % allowed here.
        EXPECT_NEAR(f.at("volume_fraction", c), phi_exact, 0.04 * phi_exact) << "cell " << c;
        mean += f.at("volume_fraction", c) / double(f.size());
    }
    EXPECT_NEAR(mean, phi_exact, 1e-12);
    EXPECT_NEAR(phi_exact, phi, 1e-3);
}

TEST_P(CartesianKernels, UniformShearGivesTheImposedGradient) {
    // Equal-mass layers at the cell centres: every interior kernel sees a symmetric set of layers,
    // so u_x(z) = γ̇ z holds exactly; random positions give it up to sampling noise.
    const double L = 0.01, H = 0.02, dz = 1e-3, rate = 40.0;
    domain::Box box = periodic_box(L);
    box.hi.z = H;
    box.boundary[2] = domain::Boundary::walls;
    ParticleStore layers;
    for (int k = 0; k < 20; ++k)
        for (int n = 0; n < 9; ++n) {
            const Vec3 x{(n % 3 + 0.3) * L / 3, (n / 3 + 0.6) * L / 3, (k + 0.5) * dz};
            layers.add(layers.size(), x, {rate * x.z, 0, 0}, {}, 3e-4, density_p, 0);
        }
    const double w = 0.8e-3;
    CoarseGrainer cg(GridSpec::cartesian({0, 0, 0}, {L, L, H}, {1, 1, 20}, {true, true, false}), GetParam(), w);
    cg.accumulate(layers, {}, box);
    Fields f = cg.fields();
    for (std::size_t c = 3; c < 17; ++c) {
        EXPECT_NEAR(f.at("velocity", c, 0), rate * f.centres[2][c], 1e-12) << c;
        EXPECT_NEAR(f.at("velocity", c, 2), 0.0, 1e-15);
    }
    ParticleStore cloud = random_particles(20000, {0, 0, 0}, {L, L, H}, 3);
    for (std::size_t i = 0; i < cloud.size(); ++i) cloud.velocity[i] = {rate * cloud.position[i].z, 0, 0};
    cg.reset();
    cg.accumulate(cloud, {}, box);
    f = cg.fields();
    double sz = 0, su = 0, szz = 0, szu = 0;
    for (std::size_t c = 3; c < 17; ++c) {
        const double z = f.centres[2][c], u = f.at("velocity", c, 0);
        sz += z;
        su += u;
        szz += z * z;
        szu += z * u;
    }
    const double n = 14.0, slope = (n * szu - sz * su) / (n * szz - sz * sz);
    EXPECT_NEAR(slope, rate, 0.01 * rate);
}

TEST_P(CartesianKernels, SolidBodyRotationGivesOmegaCrossR) {
    // Square lattice at the cell centres of a 2-D grid (z averaged); rotation about a vertical
    // axis through (ox, oy): interior cells must give u = ω × (x_c - o) to rounding.
    const double a = 1e-3, omega = 3.0;
    const Vec3 o{7.3e-3, 8.1e-3, 0};
    ParticleStore ps;
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j) {
            const Vec3 x{(i + 0.5) * a, (j + 0.5) * a, 0.5 * a};
            ps.add(ps.size(), x, cross(Vec3{0, 0, omega}, x - o), {}, 0.4 * a, density_p, 0);
        }
    domain::Box box;
    box.hi = {16 * a, 16 * a, a};
    CoarseGrainer cg(GridSpec::cartesian({0, 0, 0}, box.hi, {16, 16, 1}, {false, false, true}), GetParam(), 0.7 * a);
    cg.accumulate(ps, {}, box);
    const Fields f = cg.fields();
    for (std::size_t i = 3; i < 13; ++i)
        for (std::size_t j = 3; j < 13; ++j) {
            const std::size_t c = f.index(i, j, 0);
            const Vec3 expect = cross(Vec3{0, 0, omega}, Vec3{f.centres[0][i], f.centres[1][j], 0} - o);
            EXPECT_NEAR(f.at("velocity", c, 0), expect.x, 1e-13);
            EXPECT_NEAR(f.at("velocity", c, 1), expect.y, 1e-13);
        }
}

TEST_P(CartesianKernels, KineticStressIsTheVelocityFluctuation) {
    // Co-located pairs moving at U ± δ: u = U and σᵏ_xx = ρ δ² in every occupied cell.
    const double L = 0.01, delta = 0.3;
    const Vec3 U{1.0, -2.0, 0.5};
    ParticleStore base = random_particles(400, {0, 0, 0}, {L, L, L}, 5);
    ParticleStore ps;
    for (std::size_t i = 0; i < base.size(); ++i) {
        ps.add(2 * i, base.position[i], U + Vec3{delta, 0, 0}, {}, base.radius[i], density_p, 0);
        ps.add(2 * i + 1, base.position[i], U - Vec3{delta, 0, 0}, {}, base.radius[i], density_p, 0);
    }
    CoarseGrainer cg(GridSpec::cartesian({0, 0, 0}, {L, L, L}, {5, 5, 5}), GetParam(), 1e-3);
    cg.accumulate(ps, {}, periodic_box(L));
    const Fields f = cg.fields();
    for (std::size_t c = 0; c < f.size(); ++c) {
        const double rho = f.at("density", c);
        ASSERT_GT(rho, 0.0);
        EXPECT_NEAR(f.at("velocity", c, 0), U.x, 1e-12);
        EXPECT_NEAR(f.at("kinetic_stress", c, 0), rho * delta * delta, 1e-10 * rho * delta * delta);
        for (std::size_t k = 1; k < 9; ++k) EXPECT_NEAR(f.at("kinetic_stress", c, k), 0.0, 1e-9 * rho * delta * delta);
    }
}

TEST_P(CartesianKernels, ContactStressIntegratesToTheVirial) {
    // ∫σᶜ dV = -Σ_c f_c ⊗ b_c in a periodic box, component by component, including contacts
    // across the periodic faces and wall-type contacts ending at a contact point.
    const double L = 0.01, R = 4e-4;
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    ParticleStore ps;
    std::vector<ContactSample> contacts;
    double virial[9] = {};
    const domain::Box box = periodic_box(L);
    for (std::uint32_t k = 0; k < 150; ++k) {
        // Half the pairs straddle a periodic face.
        const Vec3 xi = k % 2 ? Vec3{L * (0.5 + 0.5 * u(rng)), L * (0.5 + 0.5 * u(rng)), L * (0.5 + 0.5 * u(rng))}
                              : Vec3{0.3 * R, L * (0.5 + 0.5 * u(rng)), L - 0.2 * R};
        const Vec3 b = 2.0 * R * normalized(Vec3{u(rng), u(rng), u(rng)});
        ps.add(2 * k, xi, {}, {}, R, density_p, 0);
        ps.add(2 * k + 1, box.wrap(xi + b), {}, {}, R, density_p, 0);
        const Vec3 fo{u(rng), u(rng), u(rng)};
        contacts.push_back({2 * k, 2 * k + 1, {}, fo});
        const Vec3 cp = xi - R * normalized(Vec3{u(rng), u(rng), u(rng)});  // a wall touching i
        const Vec3 fw{u(rng), u(rng), u(rng)};
        contacts.push_back({2 * k, -1, box.wrap(cp), fw});
        for (int p = 0; p < 3; ++p)
            for (int q = 0; q < 3; ++q) virial[3 * p + q] -= fo[p] * b[q] + fw[p] * (cp - xi)[q];
    }
    for (const GridSpec& g : {GridSpec::cartesian({0, 0, 0}, {L, L, L}, {1, 1, 17}, {true, true, false}),
                              GridSpec::cartesian({0, 0, 0}, {L, L, L}, {1, 9, 1}, {true, false, true}),
                              GridSpec::cartesian({0, 0, 0}, {L, L, L}, {9, 1, 13}, {false, true, false}),
                              GridSpec::cartesian({0, 0, 0}, {L, L, L}, {7, 6, 5})})
        for (double w : {1e-4, 1e-3}) {
            CoarseGrainer cg(g, GetParam(), w);
            cg.accumulate(ps, contacts, box);
            const Fields f = cg.fields();
            for (std::size_t k = 0; k < 9; ++k)
                EXPECT_NEAR(integral(f, "contact_stress", k), virial[k], 1e-12 * 150) << k << " w " << w;
            const double trace = integral(f, "contact_stress", 0) + integral(f, "contact_stress", 4) +
                                 integral(f, "contact_stress", 8);
            EXPECT_NEAR(trace, virial[0] + virial[4] + virial[8], 1e-10);
        }
}

INSTANTIATE_TEST_SUITE_P(Shapes, CartesianKernels, ::testing::Values(KernelType::gaussian, KernelType::lucy),
                         [](const auto& info) { return std::string(kernel_name(info.param)); });

}  // namespace
}  // namespace screwdem::cg
