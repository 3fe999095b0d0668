#pragma once
/// \file
/// Mesh checks for walls: closedness, manifoldness, degenerate and duplicate faces, orientation
/// consistency, self-intersections (CGAL), and the signed volume of a closed mesh.

#include <cstddef>
#include <string>
#include <vector>

#include "screwdem/core/triangle_mesh.hpp"

namespace screwdem::geometry {

/// Options of validate_mesh.
struct ValidationOptions {
    bool check_self_intersection = true;               ///< run CGAL's self-intersection test
    std::size_t max_self_intersection_faces = 200000;  ///< skip the test above this many faces
    double degenerate_area_ratio = 1e-12;              ///< area < ratio · (longest edge)² is degenerate
};

/// What validate_mesh found. Counts are of edges (unordered vertex pairs) or faces.
struct ValidationReport {
    std::size_t vertices = 0;                 ///< vertex count
    std::size_t triangles = 0;                ///< triangle count
    std::size_t boundary_edges = 0;           ///< edges with one incident face (holes, open ends)
    std::size_t non_manifold_edges = 0;       ///< edges with more than two incident faces
    std::size_t inconsistent_edges = 0;       ///< two faces traverse the edge in the same direction
    std::size_t degenerate_faces = 0;         ///< repeated index or (near) zero area
    std::size_t duplicate_faces = 0;          ///< faces with the same vertex set as an earlier one
    std::size_t invalid_indices = 0;          ///< faces indexing past the vertex array
    std::size_t unreferenced_vertices = 0;    ///< vertices no face uses (harmless)
    std::size_t components = 0;               ///< edge-connected components of faces
    bool self_intersection_checked = false;   ///< whether the CGAL test ran
    std::size_t self_intersecting_pairs = 0;  ///< intersecting face pairs (if checked)
    double signed_volume = 0.0;               ///< divergence-theorem volume [m^3] (meaningful if closed)
    std::vector<std::string> problems;        ///< one human-readable line per kind of problem
    std::vector<std::string> notes;           ///< facts that are not defects (several bodies, checks skipped)

    /// Watertight and manifold: no boundary and no non-manifold edge.
    bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0 && invalid_indices == 0; }
    /// Closed, consistently oriented, no degenerate/duplicate faces, no self-intersection found.
    bool valid_solid() const {
        return closed() && inconsistent_edges == 0 && degenerate_faces == 0 && duplicate_faces == 0 &&
               self_intersecting_pairs == 0;
    }
};

/// Signed volume Σ v0·(v1×v2)/6 (divergence theorem) [m^3]; positive for outward normals.
double signed_volume(const TriangleMesh& mesh);
/// Total surface area [m^2].
double surface_area(const TriangleMesh& mesh);
/// Runs all checks and fills the report (problems empty iff nothing was found).
ValidationReport validate_mesh(const TriangleMesh& mesh, const ValidationOptions& options = {});
/// What a wall mesh is meant to be, which sets what require_valid_mesh demands.
enum class MeshKind {
    open_surface,  ///< any consistently oriented surface (holes allowed), e.g. a hopper
    solid,         ///< closed, normals out of the enclosed volume (signed volume > 0), e.g. a screw
    container,     ///< closed, normals into the enclosed volume (signed volume < 0), e.g. a closed barrel
};

/// Validates and throws InputError naming `file`, the problem and the fix unless the mesh is free
/// of degenerate, duplicate and flipped faces and, for solid/container, closed, without
/// self-intersections and oriented as the kind says.
ValidationReport require_valid_mesh(const TriangleMesh& mesh, const std::string& file, MeshKind kind,
                                    const ValidationOptions& options = {});

}  // namespace screwdem::geometry
