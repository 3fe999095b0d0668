#pragma once
/// \file
/// PLY mesh files through CGAL's reader (private to the geometry module: only it sees CGAL).

#include <string>

#include "screwdem/core/triangle_mesh.hpp"

namespace screwdem::geometry {

/// Reads an ASCII or binary PLY file (vertex x, y, z; face vertex_indices) with CGAL::IO::read_PLY;
/// polygons with more than three vertices are split into a fan. Throws InputError naming the file
/// when CGAL cannot parse it, an index is out of range, a coordinate is not finite, or it holds no
/// triangle.
TriangleMesh read_ply(const std::string& path, const std::string& name);

/// Writes an ASCII PLY file (CGAL::IO::write_PLY).
void write_ply(const std::string& path, const TriangleMesh& mesh);

}  // namespace screwdem::geometry
