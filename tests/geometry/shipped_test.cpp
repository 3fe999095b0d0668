// The meshes shipped in geometries/ (written by geometries/regenerate as binary STL) are valid
// walls of the LIGGGHTS reference case after float rounding.
#include <gtest/gtest.h>

#include <cmath>

#include "screwdem/core/constants.hpp"
#include "screwdem/geometry/mesh_io.hpp"
#include "screwdem/geometry/validation.hpp"

using namespace screwdem;
using namespace screwdem::geometry;

namespace {
std::string shipped(const std::string& name) { return std::string(SCREWDEM_SOURCE_DIR) + "/geometries/" + name; }
}  // namespace

TEST(ShippedGeometries, ScrewIsAValidSolidOfTheReferenceVolume) {
    const TriangleMesh m = read_mesh(shipped("screw_small.stl"));
    const ValidationReport r = require_valid_mesh(m, "screw_small.stl", MeshKind::solid);
    EXPECT_EQ(r.components, 1u);
    // Reference screw: π R_s² L + N t π (R_f² - R_s²), R_s = 8 mm, R_f = 24 mm, t = 2 mm, N = 3, L = 0.168 m.
    const double exact = pi * 0.008 * 0.008 * 0.168 + 3 * 0.002 * pi * (0.024 * 0.024 - 0.008 * 0.008);
    EXPECT_NEAR(r.signed_volume / exact, 1.0, 3e-3);
    EXPECT_LT(r.signed_volume, exact) << "inscribed chords lose volume";
}

TEST(ShippedGeometries, BarrelsAndHopperAreValidWalls) {
    const ValidationReport rb = require_valid_mesh(read_mesh(shipped("barrel_small.stl")), "barrel_small.stl",
                                                   MeshKind::container);
    EXPECT_NEAR(rb.signed_volume, -32.0 * 0.025 * 0.025 * std::sin(2.0 * pi / 64) * 0.168, 1e-9);
    const ValidationReport rf = require_valid_mesh(read_mesh(shipped("barrel_feeder.stl")), "barrel_feeder.stl",
                                                   MeshKind::open_surface);
    EXPECT_GT(rf.boundary_edges, 0u);
    const ValidationReport rh = require_valid_mesh(read_mesh(shipped("hopper_conical.stl")), "hopper_conical.stl",
                                                   MeshKind::open_surface);
    EXPECT_EQ(rh.boundary_edges, 96u);
}
