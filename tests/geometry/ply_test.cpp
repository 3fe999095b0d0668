// PLY mesh files (read and written through CGAL): a hand-written tetrahedron, a round trip of a
// generated screw, and the errors for files CGAL cannot use.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "screwdem/core/error.hpp"
#include "screwdem/geometry/mesh_io.hpp"
#include "screwdem/geometry/screw.hpp"
#include "screwdem/geometry/validation.hpp"

using namespace screwdem;
using namespace screwdem::geometry;
namespace fs = std::filesystem;

namespace {
fs::path temp(const std::string& name) {
    return fs::temp_directory_path() / ("screwdem_ply_" + std::to_string(::getpid()) + "_" + name);
}
std::string error_of(const std::string& path) {
    try {
        read_mesh(path);
    } catch (const InputError& e) {
        return e.what();
    }
    return {};
}
}  // namespace

TEST(Ply, ReadsAsciiSolidsAndSplitsQuads) {
    // Unit right tetrahedron with outward faces: closed, volume 1/6.
    const fs::path p = temp("tet.ply");
    std::ofstream(p) << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                        "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
                        "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    const TriangleMesh m = read_mesh(p.string());
    EXPECT_EQ(m.name, fs::path(p).stem().string());
    ASSERT_EQ(m.vertices.size(), 4u);
    ASSERT_EQ(m.triangles.size(), 4u);
    const ValidationReport r = validate_mesh(m);
    EXPECT_TRUE(r.valid_solid());
    EXPECT_NEAR(r.signed_volume, 1.0 / 6.0, 1e-12);  // outward: positive volume of the tetrahedron
    fs::remove(p);

    // A square pyramid (apex above a unit square): the quad base is split into two triangles.
    const fs::path q = temp("pyramid.ply");
    std::ofstream(q) << "ply\nformat ascii 1.0\nelement vertex 5\nproperty double x\nproperty double y\n"
                        "property double z\nelement face 5\nproperty list uchar int vertex_indices\nend_header\n"
                        "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n4 0 3 2 1\n3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n";
    const TriangleMesh pm = read_mesh(q.string());
    EXPECT_EQ(pm.triangles.size(), 6u);
    EXPECT_NEAR(validate_mesh(pm).signed_volume, 1.0 / 3.0, 1e-12);  // base × height / 3
    fs::remove(q);
}

TEST(Ply, RoundTripOfAGeneratedScrewKeepsEveryVertex) {
    ScrewParams sp;
    sp.turns = 1.0;
    sp.shaft_length = 0.07;
    const GeneratedMesh g = generate_screw(sp);
    const fs::path p = temp("screw.ply");
    write_mesh(p.string(), g.mesh);  // by extension: PLY
    const TriangleMesh back = read_mesh(p.string());
    ASSERT_EQ(back.vertices.size(), g.mesh.vertices.size());
    ASSERT_EQ(back.triangles.size(), g.mesh.triangles.size());
    for (std::size_t i = 0; i < back.vertices.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(back.vertices[i][c], g.mesh.vertices[i][c]) << i;  // 17 digits
    EXPECT_EQ(back.triangles, g.mesh.triangles);
    EXPECT_EQ(signed_volume(back), signed_volume(g.mesh));
    EXPECT_TRUE(validate_mesh(back).valid_solid());
    fs::remove(p);
}

TEST(Ply, UnreadableFilesNameTheFile) {
    const fs::path junk = temp("junk.ply");
    std::ofstream(junk) << "this is not a ply file\n";
    EXPECT_NE(error_of(junk.string()).find(junk.string()), std::string::npos) << error_of(junk.string());
    const fs::path out_of_range = temp("range.ply");
    std::ofstream(out_of_range) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                   "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
    const std::string e = error_of(out_of_range.string());
    EXPECT_NE(e.find("vertex 7"), std::string::npos) << e;
    const fs::path points_only = temp("points.ply");
    std::ofstream(points_only) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                  "property float z\nend_header\n0 0 0\n";
    EXPECT_NE(error_of(points_only.string()).find("no triangle"), std::string::npos) << error_of(points_only.string());
    EXPECT_NE(error_of(temp("missing.ply").string()).find("cannot open"), std::string::npos);
    for (const auto& f : {junk, out_of_range, points_only}) fs::remove(f);
}
