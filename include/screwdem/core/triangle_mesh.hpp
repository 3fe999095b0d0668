#pragma once
/// \file
/// A triangle soup with shared vertices: the plain-data form in which geometry (CGAL) hands meshes
/// to the walls module. The hot loop never sees CGAL types.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "screwdem/core/vec3.hpp"

namespace screwdem {

/// Indexed triangle mesh [m]. Triangles are counter-clockwise seen from the side their normal
/// points to; for a closed solid the normals point out of the solid (into the particle space).
struct TriangleMesh {
    std::string name;                                     ///< part name, e.g. "screw", "barrel"
    std::vector<Vec3> vertices;                           ///< vertex positions [m]
    std::vector<std::array<std::uint32_t, 3>> triangles;  ///< vertex indices per triangle
};

}  // namespace screwdem
