// Broken mesh files are refused naming the file: no triangle, truncated (binary STL shorter than
// its triangle count, ASCII STL cut inside a facet or without 'endsolid'), non-finite vertices.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "screwdem/core/error.hpp"
#include "screwdem/geometry/mesh_io.hpp"

using namespace screwdem;
namespace fs = std::filesystem;

namespace {

fs::path scratch() {
    const auto d = fs::temp_directory_path() / ("screwdem_mesh_faults_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

/// The message of the InputError that reading `name` (holding `content`) throws, "" if it reads.
std::string read_error(const std::string& name, const std::string& content) {
    const fs::path p = scratch() / name;
    std::ofstream(p, std::ios::binary) << content;
    try {
        geometry::read_mesh(p.string());
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(p.string()), std::string::npos) << "the message does not name the file: " << m;
        return m;
    }
    return "";
}

const std::string facet =
    " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n"
    "  endloop\n endfacet\n";

/// A binary STL of `count` announced triangles with `stored` records; `header` starts the header.
std::string binary_stl(std::uint32_t count, std::uint32_t stored, const std::string& header, float x0 = 0.0f) {
    std::string s(80, ' ');
    s.replace(0, header.size(), header);
    s.append(reinterpret_cast<const char*>(&count), 4);
    for (std::uint32_t f = 0; f < stored; ++f) {
        const float rec[12] = {0, 0, 1, x0, 0, 0, 1, 0, 0, 0, 1, 0};
        s.append(reinterpret_cast<const char*>(rec), sizeof rec);
        s.append(2, '\0');
    }
    return s;
}

}  // namespace

TEST(MeshFaults, AValidAsciiAndBinarySTLStillRead) {
    EXPECT_EQ(read_error("ok.stl", "solid ok\n" + facet + "endsolid ok\n"), "");
    EXPECT_EQ(read_error("ok_bin.stl", binary_stl(2, 2, "screwdem binary STL")), "");
    EXPECT_EQ(read_error("ok_solid_header.stl", binary_stl(2, 2, "solid header of a binary file")), "");
}

TEST(MeshFaults, MeshWithoutTrianglesIsRefused) {
    EXPECT_NE(read_error("empty.stl", "solid empty\nendsolid empty\n").find("no triangles"), std::string::npos);
    EXPECT_NE(read_error("empty.obj", "v 0 0 0\nv 1 0 0\n").find("no triangles"), std::string::npos);
    EXPECT_NE(read_error("empty.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n").find("no triangles"), std::string::npos);
    EXPECT_NE(read_error("empty_bin.stl", binary_stl(0, 0, "screwdem binary STL")).find("no triangles"),
              std::string::npos);
}

TEST(MeshFaults, TruncatedSTLIsRefused) {
    // ASCII cut in the middle of the second facet, and cut after a complete facet (no endsolid).
    const std::string two = "solid cut\n" + facet + facet + "endsolid cut\n";
    const std::string mid = two.substr(0, two.find("vertex 1 0 0", two.find("vertex 1 0 0") + 1));
    EXPECT_NE(read_error("cut_mid.stl", mid).find("truncated"), std::string::npos);
    EXPECT_NE(read_error("cut_end.stl", "solid cut\n" + facet).find("truncated"), std::string::npos);
    // Binary: 10 triangles announced, 3 stored (also with a header that begins with "solid").
    const std::string m = read_error("short_bin.stl", binary_stl(10, 3, "screwdem binary STL"));
    EXPECT_NE(m.find("truncated"), std::string::npos) << m;
    EXPECT_NE(m.find("10 triangles"), std::string::npos) << m;
    EXPECT_NE(read_error("short_solid_bin.stl", binary_stl(10, 3, "solid exported")).find("truncated"),
              std::string::npos);
}

TEST(MeshFaults, NonFiniteVerticesAreRefused) {
    EXPECT_NE(read_error("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n").find("non-finite"), std::string::npos);
    EXPECT_NE(read_error("inf.off", "OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n").find("non-finite"),
              std::string::npos);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    EXPECT_NE(read_error("nan_bin.stl", binary_stl(1, 1, "screwdem binary STL", nan)).find("non-finite"),
              std::string::npos);
    fs::remove_all(scratch());
}

TEST(MeshFaults, RefusalsByCgalNameTheLineAtFault) {
    // CGAL's readers say only "failed": the line scanners must find the line.
    const std::string four =
        "solid q\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
        "   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid q\n";
    const std::string m4 = read_error("four.stl", four);
    EXPECT_NE(m4.find("four.stl:8"), std::string::npos) << m4;  // the endloop after 4 vertices
    EXPECT_NE(m4.find("4 vertices"), std::string::npos) << m4;
    const std::string mo = read_error("word.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
    EXPECT_NE(mo.find("word.obj:4"), std::string::npos) << mo;
    // An OBJ statement CGAL does not know ('l', a polyline) is refused with the reader named, not
    // read by a second parser that would accept what CGAL does not.
    const std::string ml = read_error("line.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nf 1 2 3\n");
    EXPECT_NE(ml.find("CGAL::IO::read_OBJ"), std::string::npos) << ml;
    EXPECT_NE(ml.find("keep only v, vt, vn, f"), std::string::npos) << ml;
}

TEST(MeshFaults, PaddedBinarySTLIsRefusedThoughCgalWouldReadIt) {
    const std::string m = read_error("padded.stl", binary_stl(2, 2, "screwdem binary STL") + std::string(7, '\0'));
    EXPECT_NE(m.find("truncated or padded"), std::string::npos) << m;
}
