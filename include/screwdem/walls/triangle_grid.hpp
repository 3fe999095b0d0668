#pragma once
/// \file
/// Broad phase, static part: the triangles of a mesh binned in a uniform grid of the mesh BODY
/// frame, so a rotating or translating wall never rebuilds its bins (particles are mapped into the
/// body frame instead). A triangle is put in every cell whose circumscribed sphere it meets
/// (AABB overlap, then closest-point distance <= half cell diagonal): long thin triangles do not
/// fill their whole bounding box.

#include <cstdint>
#include <vector>

#include "screwdem/core/vec3.hpp"

namespace screwdem::walls {

class MeshWall;

/// Uniform body-frame grid of triangle indices in compressed-row form.
struct TriangleGrid {
    Vec3 origin;                        ///< lower corner of cell (0,0,0) [m]
    double cell = 0.0;                  ///< cell edge length [m]
    int n[3]{0, 0, 0};                  ///< cells per axis
    std::vector<std::uint32_t> offset;  ///< size cells+1; triangles of cell c: item[offset[c]..offset[c+1])
    std::vector<std::uint32_t> item;    ///< triangle indices

    /// Bins the triangles of `mesh` with cells of at least `cell_size` [m] (typically
    /// 2 (R_max + skin)); the cell grows if the grid would exceed max(4096, 16 × triangles) cells.
    void build(const MeshWall& mesh, double cell_size);

    /// Linear index of cell (i, j, k).
    std::size_t index(int i, int j, int k) const { return (static_cast<std::size_t>(k) * n[1] + j) * n[0] + i; }
};

}  // namespace screwdem::walls
