#pragma once
/// \file
/// What every parametric generator returns: the mesh plus how well it represents the exact surface.

#include "screwdem/core/triangle_mesh.hpp"

namespace screwdem::geometry {

/// A generated mesh with its quality figures. Distances in m, volumes in m^3.
struct GeneratedMesh {
    TriangleMesh mesh;           ///< the triangles (orientation convention: see the generator)
    double max_deviation = 0.0;  ///< max distance from sampled mesh points (vertices, edge midpoints,
                                 ///< centroids) to the exact surface [m]
    double chord_sagitta = 0.0;  ///< analytic largest chord sagitta r(1 - cos(dθ/2)) of the arcs [m]
    double mesh_volume = 0.0;    ///< signed volume enclosed by the mesh, divergence theorem [m^3]
    double exact_volume = 0.0;   ///< signed volume of the exact solid (same sign convention) [m^3]
    bool closed = false;         ///< no boundary edges (a watertight surface)
};

}  // namespace screwdem::geometry
