// Validation must catch each defect on a mesh where we plant exactly that defect.
#include <gtest/gtest.h>

#include <string>

#include "screwdem/core/error.hpp"
#include "screwdem/geometry/validation.hpp"

using namespace screwdem;
using namespace screwdem::geometry;

namespace {
/// Axis-aligned cube [o, o + s]³, 12 triangles, outward normals.
TriangleMesh cube(Vec3 o = {}, double s = 1.0) {
    TriangleMesh m;
    m.name = "cube";
    for (int i = 0; i < 8; ++i) m.vertices.push_back(o + Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1) * s);
    m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    return m;
}
void append(TriangleMesh& a, const TriangleMesh& b) {
    const auto off = static_cast<std::uint32_t>(a.vertices.size());
    a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
    for (auto t : b.triangles) a.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
}
std::string message_of(const TriangleMesh& m, MeshKind kind) {
    try {
        require_valid_mesh(m, "walls/part.stl", kind);
    } catch (const InputError& e) {
        return e.what();
    }
    return {};
}
}  // namespace

TEST(Validation, CubeIsAValidSolidOfUnitVolume) {
    const TriangleMesh m = cube();
    const ValidationReport r = validate_mesh(m);
    EXPECT_TRUE(r.valid_solid());
    EXPECT_TRUE(r.problems.empty());
    EXPECT_EQ(r.components, 1u);
    EXPECT_DOUBLE_EQ(r.signed_volume, 1.0);
    EXPECT_DOUBLE_EQ(surface_area(m), 6.0);
    EXPECT_NO_THROW(require_valid_mesh(m, "cube.stl", MeshKind::solid));
}

TEST(Validation, SignedVolumeIsTranslationInvariantForClosedMeshes) {
    EXPECT_NEAR(signed_volume(cube({3.0, -2.0, 7.0}, 0.5)), 0.125, 1e-13);
}

TEST(Validation, CatchesAnOpenMesh) {
    TriangleMesh m = cube();
    m.triangles.pop_back();
    const ValidationReport r = validate_mesh(m);
    EXPECT_FALSE(r.closed());
    EXPECT_EQ(r.boundary_edges, 3u);
    const std::string msg = message_of(m, MeshKind::solid);
    EXPECT_NE(msg.find("walls/part.stl"), std::string::npos) << msg;
    EXPECT_NE(msg.find("not closed"), std::string::npos) << msg;
    EXPECT_NE(msg.find("fix:"), std::string::npos) << msg;
    EXPECT_TRUE(message_of(m, MeshKind::open_surface).empty()) << "an open wall is fine when closedness is not required";
}

TEST(Validation, CatchesAFlippedFace) {
    TriangleMesh m = cube();
    std::swap(m.triangles[3][1], m.triangles[3][2]);
    const ValidationReport r = validate_mesh(m);
    EXPECT_TRUE(r.closed());
    EXPECT_EQ(r.inconsistent_edges, 3u);
    EXPECT_FALSE(r.valid_solid());
    EXPECT_NE(message_of(m, MeshKind::open_surface).find("opposite orientation"), std::string::npos);
}

TEST(Validation, CatchesAllFacesInward) {
    TriangleMesh m = cube();
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
    EXPECT_DOUBLE_EQ(validate_mesh(m).signed_volume, -1.0);
    EXPECT_NE(message_of(m, MeshKind::solid).find("inward"), std::string::npos);
    EXPECT_TRUE(message_of(m, MeshKind::container).empty()) << "an inward cube is a valid container";
    EXPECT_NE(message_of(cube(), MeshKind::container).find("outward"), std::string::npos);
}

TEST(Validation, CatchesDegenerateFaces) {
    TriangleMesh m = cube();
    m.triangles.push_back({0, 0, 1});       // repeated index
    m.vertices.push_back({0.5, 0.0, 0.0});  // on edge 0-1: zero-area triangle
    m.triangles.push_back({0, 1, 8});
    const ValidationReport r = validate_mesh(m);
    EXPECT_EQ(r.degenerate_faces, 2u);
    EXPECT_NE(message_of(m, MeshKind::open_surface).find("degenerate"), std::string::npos);
}

TEST(Validation, CatchesDuplicateFaces) {
    TriangleMesh m = cube();
    m.triangles.push_back({2, 1, 0});  // same vertex set as face 0, either orientation
    const ValidationReport r = validate_mesh(m);
    EXPECT_EQ(r.duplicate_faces, 1u);
    EXPECT_EQ(r.non_manifold_edges, 3u);
    EXPECT_FALSE(r.closed());
}

TEST(Validation, CatchesSelfIntersectionButNotSeparateBodies) {
    TriangleMesh apart = cube();
    append(apart, cube({2.0, 0.0, 0.0}));
    const ValidationReport ra = validate_mesh(apart);
    EXPECT_EQ(ra.components, 2u);
    EXPECT_TRUE(ra.self_intersection_checked);
    EXPECT_EQ(ra.self_intersecting_pairs, 0u);
    TriangleMesh overlapping = cube();
    append(overlapping, cube({0.5, 0.25, 0.25}));
    const ValidationReport ro = validate_mesh(overlapping);
    EXPECT_TRUE(ro.closed());
    EXPECT_GT(ro.self_intersecting_pairs, 0u);
    EXPECT_FALSE(ro.valid_solid());
    EXPECT_NE(message_of(overlapping, MeshKind::solid).find("self-intersection"), std::string::npos);
}

TEST(Validation, CatchesIndicesPastTheVertexList) {
    TriangleMesh m = cube();
    m.triangles.push_back({0, 1, 99});
    EXPECT_EQ(validate_mesh(m).invalid_indices, 1u);
    EXPECT_FALSE(message_of(m, MeshKind::open_surface).empty());
}
