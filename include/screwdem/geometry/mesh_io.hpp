#pragma once
/// \file
/// Reading and writing triangle meshes: STL (ASCII and binary), OFF, OBJ and PLY (ASCII or binary),
/// all read through CGAL's IO (CGAL::IO::read_STL / read_OFF / read_OBJ / read_PLY). Polygons are
/// fan-triangulated; STL's per-facet vertex copies are merged by exact coordinate equality (the
/// LIGGGHTS reference writer prints each shared vertex with the same digits). Errors throw
/// InputError naming the file; for a text file CGAL refused, also the line (a scanner re-reads it).

#include <string>

#include "screwdem/core/triangle_mesh.hpp"

namespace screwdem::geometry {

/// File format, chosen from the extension by format_from_path.
enum class MeshFormat { stl_ascii, stl_binary, off, obj, ply };

/// .stl → stl_binary (or stl_ascii if ascii_stl), .off, .obj, .ply; throws InputError otherwise.
MeshFormat format_from_path(const std::string& path, bool ascii_stl = false);

/// Reads an STL (ASCII or binary, detected from the content), OFF, OBJ or PLY file through CGAL's IO. name = file stem.
/// Throws InputError naming the file for an empty mesh (no triangle), a truncated file (binary STL
/// shorter or longer than its triangle count, ASCII STL ending inside a facet or without
/// 'endsolid') and non-finite (NaN, infinite) vertex coordinates.
TriangleMesh read_mesh(const std::string& path);
/// Writes mesh in the given format; throws InputError if the file cannot be written.
void write_mesh(const std::string& path, const TriangleMesh& mesh, MeshFormat format);
/// Writes mesh in the format of the extension (.stl binary unless ascii_stl).
void write_mesh(const std::string& path, const TriangleMesh& mesh, bool ascii_stl = false);

/// Merges vertices with identical coordinates and drops unreferenced ones; triangles keep order.
void merge_duplicate_vertices(TriangleMesh& mesh);

}  // namespace screwdem::geometry
