// Readers/writers: round trips through every format, STL vertex merging, and the LIGGGHTS
// reference meshes written by /work/shared/reference/liggghts/make_screw_stl.py.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/geometry/mesh_io.hpp"
#include "screwdem/geometry/screw.hpp"
#include "screwdem/geometry/validation.hpp"

using namespace screwdem;
using namespace screwdem::geometry;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir() {
    const fs::path d = fs::temp_directory_path() / ("screwdem_geometry_test_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}
TriangleMesh small_screw() {
    ScrewParams p;
    p.segments_per_turn = 24;
    p.shaft_segments = 16;
    p.radial_segments = 2;
    p.shaft_axial_segments = 4;
    return generate_screw(p).mesh;
}
void expect_same(const TriangleMesh& a, const TriangleMesh& b, double tol) {
    ASSERT_EQ(a.vertices.size(), b.vertices.size());
    ASSERT_EQ(a.triangles.size(), b.triangles.size());
    for (std::size_t i = 0; i < a.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            const Vec3 d = a.vertices[a.triangles[i][k]] - b.vertices[b.triangles[i][k]];
            ASSERT_LE(norm(d), tol) << "triangle " << i;
        }
}
}  // namespace

TEST(MeshIO, RoundTripsEveryFormat) {
    const TriangleMesh m = small_screw();
    const fs::path d = temp_dir();
    for (const char* name : {"m.off", "m.obj", "m_ascii.stl"}) {
        write_mesh((d / name).string(), m, std::string(name) == "m_ascii.stl");
        expect_same(m, read_mesh((d / name).string()), 0.0);  // %.17g is exact
    }
    write_mesh((d / "m.stl").string(), m);  // binary: float coordinates
    const TriangleMesh b = read_mesh((d / "m.stl").string());
    expect_same(m, b, std::sqrt(3.0) * std::ldexp(1.0, -27));  // |coords| < 0.25 m: half float ulp ≤ 2^-27
    EXPECT_TRUE(validate_mesh(b).closed()) << "merged STL vertices must restore the topology";
    EXPECT_NEAR(signed_volume(b) / signed_volume(m), 1.0, 1e-6);
    fs::remove_all(d);
}

TEST(MeshIO, ObjAndOffPolygonsAreFanTriangulated) {
    const fs::path d = temp_dir();
    {
        std::ofstream f(d / "quad.obj");
        f << "# unit square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1/1 2/2/2 3/3/3 4/4/4\nf -4 -2 -1\n";
    }
    const TriangleMesh o = read_mesh((d / "quad.obj").string());
    EXPECT_EQ(o.triangles.size(), 3u);
    EXPECT_DOUBLE_EQ(surface_area(o), 1.5);
    {
        std::ofstream f(d / "quad.off");
        f << "OFF\n# comment\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
    }
    EXPECT_DOUBLE_EQ(surface_area(read_mesh((d / "quad.off").string())), 1.0);
    {
        std::ofstream f(d / "bad.off");
        f << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
    }
    try {
        read_mesh((d / "bad.off").string());
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().line, 6);
        EXPECT_NE(std::string(e.what()).find("bad.off"), std::string::npos);
    }
    EXPECT_THROW(read_mesh((d / "missing.stl").string()), InputError);
    EXPECT_THROW(read_mesh((d / "mesh.ply").string()), InputError);
    fs::remove_all(d);
}

/// Files are read by CGAL's IO: variants its readers know and a plain line parser would not, such as
/// OFF with vertex colours (COFF) and OBJ with normals and texture coordinates.
TEST(MeshIO, CgalReadsColouredOffAndObjWithNormals) {
    const fs::path d = temp_dir();
    {
        std::ofstream f(d / "tri.off");
        f << "COFF\n3 1 0\n0 0 0 255 0 0 255\n2 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n";
    }
    const TriangleMesh c = read_mesh((d / "tri.off").string());
    ASSERT_EQ(c.triangles.size(), 1u);
    EXPECT_DOUBLE_EQ(surface_area(c), 1.0);  // legs 2 and 1
    {
        std::ofstream f(d / "tri.obj");
        f << "mtllib a.mtl\no tri\nv 0 0 0\nv 0 3 0\nv 0 0 2\nvt 0 0\nvn 1 0 0\nusemtl m\ns off\nf 1/1/1 2/1/1 3/1/1\n";
    }
    const TriangleMesh o = read_mesh((d / "tri.obj").string());
    ASSERT_EQ(o.triangles.size(), 1u);
    EXPECT_DOUBLE_EQ(surface_area(o), 3.0);
    fs::remove_all(d);
}

/// The LIGGGHTS reference meshes. Expected counts derived from make_screw_stl.py's construction:
/// barrel: 64 × (34 + 1) ring vertices + 2 cap centres, 64·34·2 + 2·64 triangles; the script's
/// tube(inward=True) quads (A_j, A_j+1, B_j+1, B_j) have normal e_θ × e_x = +e_r (outward) while
/// its caps face into the can, so the 2 × 64 rim edges are inconsistently oriented.
/// screw: open shaft tube (32 segments, 34 cells: 2 × 32 boundary edges) plus a closed blade
/// whose inner rim is buried in the tube, so the two bodies intersect.
TEST(MeshIO, ReadsTheLiggghtsReferenceMeshes) {
    const fs::path script = "/work/shared/reference/liggghts/make_screw_stl.py";
    if (!fs::exists(script) || !fs::exists("/usr/bin/python3")) GTEST_SKIP() << "reference script not available";
    const fs::path d = temp_dir();
    const std::string cmd = "/usr/bin/python3 " + script.string() + " --outdir " + d.string() + " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);

    const TriangleMesh barrel = read_mesh((d / "barrel.stl").string());
    EXPECT_EQ(barrel.triangles.size(), 4480u);
    EXPECT_EQ(barrel.vertices.size(), 64u * 35u + 2u);
    const ValidationReport rb = validate_mesh(barrel);
    EXPECT_TRUE(rb.closed());
    EXPECT_EQ(rb.inconsistent_edges, 128u);
    EXPECT_EQ(rb.degenerate_faces, 0u);

    const TriangleMesh screw = read_mesh((d / "screw.stl").string());
    EXPECT_EQ(screw.triangles.size(), 6052u);
    const ValidationReport rs = validate_mesh(screw);
    EXPECT_EQ(rs.components, 2u);
    EXPECT_EQ(rs.boundary_edges, 64u);
    EXPECT_EQ(rs.non_manifold_edges, 0u);
    EXPECT_EQ(rs.degenerate_faces, 0u);
    EXPECT_GT(rs.self_intersecting_pairs, 0u);
    try {
        require_valid_mesh(screw, (d / "screw.stl").string(), MeshKind::solid);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("screw.stl"), std::string::npos);
        EXPECT_NE(msg.find("64 boundary edges"), std::string::npos) << msg;
        EXPECT_NE(msg.find("2 separate bodies"), std::string::npos) << msg;
    }
    // Every reference vertex is on the exact geometry the script describes (radii 8 mm shaft,
    // blade 7.5..24 mm): the blade's outer-rim vertices at R_f = 24 mm to print precision.
    int on_rim = 0;
    for (const Vec3& v : screw.vertices)
        if (std::abs(std::hypot(v.y, v.z) - 0.024) < 1e-9) ++on_rim;
    EXPECT_EQ(on_rim, 2 * 194);  // ceil(3.0000000000000004 · 64) + 1 angles, both faces
    fs::remove_all(d);
}
