// SolidInsideTest (CGAL ray parity) against the exact screw solid: every sampled point farther
// from the exact surface than the mesh's chord error is classified as inside_screw says; open
// surfaces get no test.
#include <gtest/gtest.h>

#include <random>

#include "screwdem/geometry/barrel.hpp"
#include "screwdem/geometry/screw.hpp"
#include "screwdem/geometry/solid_inside.hpp"

using namespace screwdem;
using namespace screwdem::geometry;

TEST(SolidInside, AgreesWithTheExactScrewAwayFromItsSurface) {
    ScrewParams p;
    p.flight_thickness = 0.006;  // thick enough to hold points well inside the flight
    const GeneratedMesh g = generate_screw(p);
    ASSERT_TRUE(g.closed);
    const auto test = SolidInsideTest::of_closed(g.mesh);
    ASSERT_TRUE(test.has_value());
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> X(p.x0 - 0.01, p.x0 + p.shaft_length + 0.01),
        Y(-1.2 * p.flight_radius, 1.2 * p.flight_radius);
    const double margin = 2.0 * g.max_deviation + 1e-6;
    int inside = 0, outside = 0;
    for (int k = 0; k < 4000; ++k) {
        const Vec3 x{X(rng), Y(rng), Y(rng)};
        if (std::abs(screw_signed_distance(p, x)) < margin) continue;  // within the chord error
        const bool exact = inside_screw(p, x);
        ASSERT_EQ(test->contains(x), exact) << "point " << x.x << ' ' << x.y << ' ' << x.z;
        (exact ? inside : outside) += 1;
    }
    // Both answers were exercised, in the shaft and in the flight.
    EXPECT_GT(inside, 200);
    EXPECT_GT(outside, 1000);
    EXPECT_TRUE(test->contains({p.x0 + 0.5 * p.shaft_length, 0.0, 0.0}));  // on the axis
}

TEST(SolidInside, OpenSurfacesAndContainersHaveNoSolidInside) {
    ScrewParams p;
    GeneratedMesh g = generate_screw(p);
    g.mesh.triangles.pop_back();  // a hole: no longer bounds a solid
    EXPECT_FALSE(SolidInsideTest::of_closed(g.mesh).has_value());
    // A capped barrel is closed but its normals point inwards: its inside is particle space.
    BarrelParams b;
    b.closed_start = true;
    b.closed_end = true;
    const GeneratedMesh barrel = generate_barrel(b);
    ASSERT_TRUE(barrel.closed);
    EXPECT_FALSE(SolidInsideTest::of_closed(barrel.mesh).has_value());
    // The same screw turned inside out (reversed winding) is a container, not a solid.
    GeneratedMesh flipped = generate_screw(p);
    for (auto& t : flipped.mesh.triangles) std::swap(t[1], t[2]);
    EXPECT_FALSE(SolidInsideTest::of_closed(flipped.mesh).has_value());
}
