#pragma once
/// \file
/// Mesh files through CGAL's IO (private to the geometry module: only it sees CGAL). CGAL's readers
/// say only whether a file was read; mesh_io.cpp turns a refusal into a message with file:line.

#include <cstddef>
#include <string>
#include <vector>

#include "screwdem/core/triangle_mesh.hpp"
#include "screwdem/geometry/mesh_io.hpp"

namespace screwdem::geometry {

/// Vertices and polygons (indices into points) as CGAL's polygon-soup readers return them.
struct PolygonSoup {
    std::vector<Vec3> points;
    std::vector<std::vector<std::size_t>> polygons;
};

/// Reads `path` with CGAL::IO::read_STL (ASCII or binary), read_OFF, read_OBJ or read_PLY (ASCII or
/// binary) by `format`. Returns false when CGAL refuses the file (or cannot open it); STL vertex
/// copies come back merged by exact coordinate equality (CGAL's reader does it).
bool read_soup_with_cgal(const std::string& path, MeshFormat format, PolygonSoup& soup);

/// The name of the CGAL reader for `format`, for messages ("CGAL::IO::read_OFF").
std::string cgal_reader_name(MeshFormat format);

/// Writes an ASCII PLY file (CGAL::IO::write_PLY) with 17 significant digits (exact).
void write_ply(const std::string& path, const TriangleMesh& mesh);

}  // namespace screwdem::geometry
