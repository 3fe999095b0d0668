// The dense fill (method = "dense", sim/dense_fill.hpp) reaches random close packing in a walled
// box and in the channel of a periodic screw. Each test measures what it checks on its own:
// the solid fraction by sampling points (a point counts when it lies in the free part of the
// region and inside some particle, so overlaps and the parts of particles cut by a wall are
// counted once or not at all), overlaps pair by pair, and the screw against its exact
// (un-meshed) geometry, geometry::screw_signed_distance.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "../app/cli_support.hpp"
#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/geometry/screw.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/simulation.hpp"

using namespace screwdem;

namespace {

const std::string glass = R"(
[[materials]]
name = "glass"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 2500.0

[[materials]]
name = "steel"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 7800.0

[[interactions]]
a = "glass"
b = "glass"
friction = 0.5

[[interactions]]
a = "glass"
b = "steel"
friction = 0.5
)";

/// Spheres binned for "is this point inside a particle" queries; on periodic axes the point's
/// images one period away are looked up too.
class PointInParticles {
public:
    PointInParticles(const particles::ParticleStore& p, const domain::Box& box) : p_(p), box_(box) {
        for (double r : p.radius) cell_ = std::max(cell_, 2.0 * r);
        for (std::size_t i = 0; i < p.size(); ++i) bins_[key(cell_of(box.wrap(p.position[i])))].push_back(i);
    }
    bool inside(const Vec3& x) const {
        const Vec3 w = box_.wrap(x);
        for (int ix = -1; ix <= 1; ++ix)
            for (int iy = -1; iy <= 1; ++iy)
                for (int iz = -1; iz <= 1; ++iz) {
                    const int img[3] = {ix, iy, iz};
                    Vec3 q = w;
                    bool skip = false;
                    for (int k = 0; k < 3; ++k) {
                        if (img[k] != 0 && !box_.periodic(k)) skip = true;
                        q[k] += img[k] * box_.length(k);
                    }
                    if (!skip && inside_plain(q)) return true;
                }
        return false;
    }

private:
    bool inside_plain(const Vec3& q) const {
        const auto c = cell_of(q);
        for (long dx = -1; dx <= 1; ++dx)
            for (long dy = -1; dy <= 1; ++dy)
                for (long dz = -1; dz <= 1; ++dz) {
                    auto it = bins_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
                    if (it == bins_.end()) continue;
                    for (std::size_t i : it->second)
                        if (norm2(q - box_.wrap(p_.position[i])) < p_.radius[i] * p_.radius[i]) return true;
                }
        return false;
    }
    std::array<long, 3> cell_of(const Vec3& x) const {
        return {static_cast<long>(std::floor(x.x / cell_)), static_cast<long>(std::floor(x.y / cell_)),
                static_cast<long>(std::floor(x.z / cell_))};
    }
    static long long key(const std::array<long, 3>& c) { return (c[0] * 1000003LL + c[1]) * 1000003LL + c[2]; }
    const particles::ParticleStore& p_;
    const domain::Box& box_;
    double cell_ = 0.0;
    std::unordered_map<long long, std::vector<std::size_t>> bins_;
};

/// Largest overlap / smaller radius over all particle pairs (all pairs, no neighbour search).
double largest_pair_overlap(const particles::ParticleStore& p, const domain::Box& box) {
    double worst = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = i + 1; j < p.size(); ++j) {
            const double d = norm(box.minimum_image(p.position[i], p.position[j]));
            const double delta = p.radius[i] + p.radius[j] - d;
            if (delta > 0) worst = std::max(worst, delta / std::min(p.radius[i], p.radius[j]));
        }
    return worst;
}

double total_volume(const particles::ParticleStore& p) {
    double v = 0.0;
    for (double r : p.radius) v += 4.0 / 3.0 * pi * r * r * r;
    return v;
}

std::string box_case(double phi, double tol) {
    return R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.016, 0.016, 0.016]
boundary = ["walls", "walls", "walls"]
wall_material = "steel"
gravity = [0.0, 0.0, 0.0]
)" + glass +
           R"(
[[insertion]]
kind = "fill"
method = "dense"
material = "glass"
size = { kind = "uniform", min_radius = 0.0006, max_radius = 0.0008 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.016, 0.016, 0.016] }
volume_fraction = )" +
           std::to_string(phi) + R"(
overlap_tolerance = )" +
           std::to_string(tol) + R"(
seed = 5

[time]
end_time = 0.01
)";
}

}  // namespace

TEST(DenseFill, WalledBoxReachesRandomClosePackingWithSmallOverlaps) {
    const double tol = 0.005;
    const auto sc = scene::load_case_from_string(box_case(0.59, tol), "dense_box.toml");
    sim::Simulation sim(sc, 1);
    const auto& p = sim.particles();
    const domain::Box& box = sc.box;
    const double v_box = box.length(0) * box.length(1) * box.length(2);
    ASSERT_GT(p.size(), 1000u);

    // Overlaps: every pair, and every particle against the six walls (the region's faces).
    EXPECT_LT(largest_pair_overlap(p, box), tol);
    double wall = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            wall = std::max(wall, (p.radius[i] - (p.position[i][k] - box.lo[k])) / p.radius[i]);
            wall = std::max(wall, (p.radius[i] - (box.hi[k] - p.position[i][k])) / p.radius[i]);
        }
    EXPECT_LT(wall, tol);

    // Solid fraction by points: 2e5 uniform points, binomial error 1.1e-3.
    const PointInParticles inside(p, box);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int n = 200000;
    int hit = 0;
    for (int k = 0; k < n; ++k)
        hit += inside.inside(Vec3{box.lo.x + box.length(0) * u(rng), box.lo.y + box.length(1) * u(rng),
                                  box.lo.z + box.length(2) * u(rng)});
    const double phi_points = static_cast<double>(hit) / n;
    const double phi_sum = total_volume(p) / v_box;
    std::cout << "box: solid fraction by points " << phi_points << ", by volume sum " << phi_sum
              << ", largest pair overlap " << largest_pair_overlap(p, box) << ", wall " << wall << "\n";
    EXPECT_GE(phi_points, 0.58);
    EXPECT_NEAR(phi_points, phi_sum, 4.0 * std::sqrt(0.25 / n));
    ASSERT_EQ(sim.fill_summaries().size(), 1u);
    EXPECT_NEAR(sim.fill_summaries()[0].volume_fraction, phi_sum, 1e-12);  // the box has no mesh: exact volume
    EXPECT_LT(sim.fill_summaries()[0].max_overlap_ratio, tol);
}

TEST(DenseFill, TargetAboveRandomClosePackingIsAnInputError) {
    try {
        (void)scene::load_case_from_string(box_case(0.66, 0.005), "dense_box.toml");
        FAIL() << "no error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("volume_fraction"), std::string::npos) << m;
        EXPECT_NE(m.find("0.64"), std::string::npos) << m;
    }
    try {
        (void)scene::load_case_from_string(box_case(0.6, 0.2), "dense_box.toml");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("overlap_tolerance"), std::string::npos) << e.what();
    }
}

namespace {

/// The screw of cases/screw_periodic_frictionless.toml (R_s = 3 mm, R_f = 9.5 mm, R_b = 10 mm,
/// p = 20 mm, one pitch periodic along x), with a finer mesh (96 segments per turn).
geometry::ScrewParams test_screw() {
    geometry::ScrewParams p;
    p.x0 = -0.004;
    p.shaft_length = 0.028;
    p.shaft_radius = 0.003;
    p.flight_radius = 0.0095;
    p.pitch = 0.02;
    p.flight_thickness = 0.0015;
    p.turns = 1.3;
    p.flight_start = 0.001;
    p.segments_per_turn = 96;
    p.radial_segments = 3;
    p.shaft_segments = 48;
    p.shaft_axial_segments = 8;
    return p;
}

std::string screw_case(double phi) {
    return R"(
[domain]
lo = [0.0, -0.011, -0.011]
hi = [0.02, 0.011, 0.011]
boundary = ["periodic", "open", "open"]
gravity = [0.0, 0.0, 0.0]
)" + glass +
           R"(
[[mesh]]
name = "screw"
generator = "screw"
material = "steel"
[mesh.parameters]
x0 = -0.004
shaft_length = 0.028
shaft_radius = 0.003
flight_radius = 0.0095
pitch = 0.02
flight_thickness = 0.0015
turns = 1.3
flight_start = 0.001
segments_per_turn = 96
radial_segments = 3
shaft_segments = 48
shaft_axial_segments = 8

[[mesh]]
name = "barrel"
generator = "barrel"
material = "steel"
[mesh.parameters]
x0 = -0.003
radius = 0.01
length = 0.026
closed_start = false
closed_end = false
segments = 48

[[insertion]]
kind = "fill"
method = "dense"
material = "glass"
size = { kind = "uniform", min_radius = 0.0005, max_radius = 0.0006 }
region = { kind = "cylinder", axis_point = [0.0, 0.0, 0.0], axis_dir = [1.0, 0.0, 0.0], radius = 0.01, inner_radius = 0.003, length = 0.02 }
volume_fraction = )" +
           std::to_string(phi) + R"(
overlap_tolerance = 0.005
seed = 3

[time]
end_time = 0.01
)";
}

}  // namespace

TEST(DenseFill, PeriodicScrewChannelReachesRandomClosePackingClearOfTheScrew) {
    const double tol = 0.005;
    const auto sc = scene::load_case_from_string(screw_case(0.59), "dense_screw.toml");
    sim::Simulation sim(sc, 1);
    const auto& p = sim.particles();
    const domain::Box& box = sc.box;
    const auto screw = test_screw();
    const double r_b = 0.01, r_s = 0.003, length = 0.02;
    ASSERT_GT(p.size(), 4000u);

    // How far the meshed screw is from the exact one: the allowance for its facets.
    ASSERT_EQ(sim.mesh_name(0), "screw");
    const TriangleMesh mesh = sim.mesh_in_world(0);
    double facets = 0.0;
    for (const auto& t : mesh.triangles) {
        const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
        for (const Vec3& q : {(a + b + c) / 3.0, (a + b) / 2.0, (b + c) / 2.0, (c + a) / 2.0})
            facets = std::max(facets, std::abs(geometry::screw_signed_distance(screw, q)));
    }
    EXPECT_LT(facets, 0.05 * 0.0005);  // the finer mesh is within 5 % of the smallest radius

    // No particle outside the barrel, in the shaft or in a flight (exact geometry).
    int outside = 0, in_shaft = 0, in_flight = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec3 c = p.position[i];
        const double r = p.radius[i], rad = std::hypot(c.y, c.z);
        outside += rad + r > r_b + tol * r;
        in_shaft += rad - r < r_s - tol * r;
        in_flight += geometry::inside_screw(screw, c) ||
                     geometry::screw_signed_distance(screw, c) < r * (1 - tol) - facets;
    }
    EXPECT_EQ(outside, 0);
    EXPECT_EQ(in_shaft, 0);
    EXPECT_EQ(in_flight, 0);
    EXPECT_LT(largest_pair_overlap(p, box), tol);

    // Solid fraction of the channel by points: uniform in the annulus, counted where the exact
    // screw is not (the flights take about 7 % of the annulus).
    const PointInParticles inside(p, box);
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int free = 0, hit = 0;
    for (int k = 0; k < 200000; ++k) {
        const double rad = std::sqrt(r_s * r_s + (r_b * r_b - r_s * r_s) * u(rng)), th = 2 * pi * u(rng);
        const Vec3 q{length * u(rng), rad * std::cos(th), rad * std::sin(th)};
        if (geometry::inside_screw(screw, q)) continue;
        ++free;
        hit += inside.inside(q);
    }
    const double phi_points = static_cast<double>(hit) / free;
    std::cout << "screw channel: solid fraction by points " << phi_points << ", facets " << facets
              << " m, free fraction " << static_cast<double>(free) / 200000 << "\n";
    EXPECT_GE(phi_points, 0.58);
    ASSERT_EQ(sim.fill_summaries().size(), 1u);
    // The fill's own figure (free volume from the meshed solid) agrees within sampling and facets.
    EXPECT_NEAR(sim.fill_summaries()[0].volume_fraction, phi_points, 0.01);
    EXPECT_GT(static_cast<double>(free) / 200000, 0.90);  // the flights are in the region
    EXPECT_LT(static_cast<double>(free) / 200000, 0.96);
}

TEST(DenseFill, InputErrorsNameTheKey) {
    auto message = [](const std::string& text) {
        try {
            (void)scene::load_case_from_string(text, "dense_box.toml");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    auto replace = [](std::string s, const std::string& a, const std::string& b) {
        s.replace(s.find(a), a.size(), b);
        return s;
    };
    const std::string base = box_case(0.59, 0.005);
    EXPECT_NE(message(replace(base, "volume_fraction = 0.590000", "count = 100")).find(".count'"), std::string::npos);
    EXPECT_NE(message(replace(base, "method = \"dense\"", "method = \"random\"")).find(".overlap_tolerance'"),
              std::string::npos);
    const std::string rate = replace(replace(replace(base, "kind = \"fill\"", "kind = \"rate\"\nmass_rate = 0.01"),
                                             "volume_fraction = 0.590000\n", ""),
                                     "overlap_tolerance = 0.005000\n", "");
    EXPECT_NE(message(rate).find(".method'"), std::string::npos) << message(rate);
}

TEST(DenseFill, TargetAboveWhatTheRegionHoldsStopsWithTheFractionReached) {
    // A box two to three diameters wide: its wall layers jam far below 0.63.
    std::string text = box_case(0.63, 0.005);
    const std::string wide = "hi = [0.016, 0.016, 0.016]", narrow = "hi = [0.004, 0.004, 0.004]";
    for (std::size_t at = text.find(wide); at != std::string::npos; at = text.find(wide))
        text.replace(at, wide.size(), narrow);
    const auto sc = scene::load_case_from_string(text, "dense_small.toml");
    try {
        sim::Simulation sim(sc, 1);
        FAIL() << "no error; reached " << sim.fill_summaries()[0].volume_fraction;
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("jammed at solid fraction"), std::string::npos) << m;
        EXPECT_NE(m.find("volume_fraction"), std::string::npos) << m;
    }
}

TEST(DenseFill, ReportSurvivesARestart) {
    const auto sc = scene::load_case_from_string(box_case(0.55, 0.005), "dense_box.toml");
    sim::Simulation a(sc, 1);
    a.advance(5);
    const auto c = a.checkpoint();
    sim::Simulation b(sc, 1, c);
    b.restore(c);
    ASSERT_EQ(b.fill_summaries().size(), 1u);
    EXPECT_EQ(b.fill_summaries()[0].volume_fraction, a.fill_summaries()[0].volume_fraction);
    EXPECT_EQ(b.fill_summaries()[0].max_overlap_ratio, a.fill_summaries()[0].max_overlap_ratio);
    EXPECT_EQ(b.fill_summaries()[0].particles, a.particle_count());
}

namespace {

/// The walled box of box_case with other boundaries, gravity and a loose target (0.2: no growth,
/// so the fill itself costs nothing).
std::string open_box_case(const std::string& boundary, const std::string& gravity, const std::string& extra = {}) {
    std::string text = box_case(0.2, 0.005);
    auto replace = [&text](const std::string& a, const std::string& b) { text.replace(text.find(a), a.size(), b); };
    replace("boundary = [\"walls\", \"walls\", \"walls\"]", "boundary = " + boundary);
    replace("gravity = [0.0, 0.0, 0.0]", "gravity = " + gravity);
    // The region stays clear of the domain's faces, so only what lies beyond it can hold it.
    replace("region = { kind = \"box\", lo = [0.0, 0.0, 0.0], hi = [0.016, 0.016, 0.016] }",
            "region = { kind = \"box\", lo = [0.002, 0.002, 0.004], hi = [0.014, 0.014, 0.014] }");
    return text + extra;
}

/// A floor under the region: a closed slab 2 mm thick below z = 0.002 m, written as an OFF file
/// (12 triangles, normals outward); returns its [[mesh]] block.
std::string floor_mesh() {
    const auto dir = cli_test::scratch("dense_floor");
    const auto file = dir / "floor.off";
    std::ofstream off(file);
    off << "OFF\n8 12 0\n";
    for (int k = 0; k < 8; ++k)
        off << (k & 1 ? 0.026 : -0.01) << ' ' << (k & 2 ? 0.026 : -0.01) << ' ' << (k & 4 ? 0.002 : 0.0) << '\n';
    // Faces of the cube with vertex k = x + 2y + 4z, counter-clockwise seen from outside.
    off << "3 0 2 3\n3 0 3 1\n3 4 5 7\n3 4 7 6\n3 0 1 5\n3 0 5 4\n3 2 6 7\n3 2 7 3\n3 0 4 6\n3 0 6 2\n3 1 3 7\n3 1 7 5\n";
    return "\n[[mesh]]\nname = \"floor\"\nfile = \"" + file.string() + "\"\nmaterial = \"steel\"\n";
}

std::string fill_error(const std::string& text) {
    try {
        const auto sc = scene::load_case_from_string(text, "open_fill.toml");
        sim::Simulation sim(sc, 1);
    } catch (const InputError& e) {
        return e.what();
    }
    return "no error";
}

}  // namespace

TEST(DenseFill, RegionThatNothingBoundsIsAnInputErrorNamingTheFace) {
    // Open on every axis, no mesh, no gravity: the packing would drift out of the domain.
    const std::string m = fill_error(open_box_case(R"(["open", "open", "open"])", "[0.0, 0.0, 0.0]"));
    EXPECT_NE(m.find("open_fill.toml:"), std::string::npos) << m;
    EXPECT_NE(m.find("is not closed"), std::string::npos) << m;
    EXPECT_NE(m.find("key 'insertion.region'"), std::string::npos) << m;
    EXPECT_NE(m.find("-x face (x = 0.002 m)"), std::string::npos) << m;  // the first face checked
    EXPECT_NE(m.find("25 of 25 rays"), std::string::npos) << m;
    EXPECT_NE(m.find("fix:"), std::string::npos) << m;

    // Walls along x and y, open along z and gravity along -z: the top is held by gravity, the
    // bottom by nothing.
    const std::string bottom = fill_error(open_box_case(R"(["walls", "walls", "open"])", "[0.0, 0.0, -9.81]"));
    EXPECT_NE(bottom.find("-z face (z = 0.004 m)"), std::string::npos) << bottom;
    // Periodic along x and y with the region inside (not spanning): its images hold it there.
    const std::string periodic = fill_error(open_box_case(R"(["periodic", "periodic", "open"])", "[0.0, 0.0, -9.81]"));
    EXPECT_NE(periodic.find("-z face"), std::string::npos) << periodic;
}

TEST(DenseFill, RegionHeldByMeshesWallsPeriodicImagesAndGravityIsAccepted) {
    // A floor mesh under the region and gravity: closed below, open above but held.
    EXPECT_EQ(fill_error(open_box_case(R"(["walls", "walls", "open"])", "[0.0, 0.0, -9.81]", floor_mesh())), "no error");
    EXPECT_EQ(fill_error(open_box_case(R"(["periodic", "periodic", "open"])", "[0.0, 0.0, -9.81]", floor_mesh())),
              "no error");
    // Without gravity the open top is not held.
    const std::string top = fill_error(open_box_case(R"(["walls", "walls", "open"])", "[0.0, 0.0, 0.0]", floor_mesh()));
    EXPECT_NE(top.find("+z face (z = 0.014 m)"), std::string::npos) << top;
}

TEST(DenseFill, ScrewChannelWithoutItsBarrelIsOpenRadially) {
    // The periodic screw channel with the barrel: closed (flights, shaft, barrel, periodic x).
    std::string text = screw_case(0.2);
    EXPECT_EQ(fill_error(text), "no error");
    const std::string barrel = "[[mesh]]\nname = \"barrel\"";
    const std::size_t at = text.find(barrel), end = text.find("[[insertion]]");
    text.erase(at, end - at);
    const std::string m = fill_error(text);
    EXPECT_NE(m.find("outer (radius 0.01 m) face"), std::string::npos) << m;
}

TEST(DenseFill, RunOfAnOpenRegionExitsWithCodeTwo) {
    const auto dir = cli_test::scratch("dense_open");
    std::ofstream(dir / "open_fill.toml") << open_box_case(R"(["open", "open", "open"])", "[0.0, 0.0, 0.0]");
    const auto r = cli_test::run({"screwdem", "run", "open_fill.toml", "--out", "out"}, dir);
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("open_fill.toml:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("is not closed"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("fix:"), std::string::npos) << r.err;
}
