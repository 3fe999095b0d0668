#pragma once
/// \file
/// Narrow phase: the contacts of one sphere with one mesh, one per contact region of the surface.
/// 1. Closest point (Ericson 2005, §5.1.5) on every candidate triangle; keep those within R.
/// 2. Local-minimum test: an edge or vertex contact of triangle t is dropped if another triangle
///    incident to that edge/vertex (sharing its welded vertices) is strictly closer. Such a point
///    is not a local minimum of the distance over the surface, so it is an artefact of the
///    triangulation (e.g. the rim of a neighbouring triangle of a flat or convex-edged surface),
///    not a contact (the "Voronoi region" rule of Hu et al. 2013, Su et al. 2011, Kremmer &
///    Favier 2001). Every closer incident triangle is itself within R, so the test only needs the
///    sphere's own contact set.
/// 3. Merge, deepest first: drop a contact whose point coincides with a kept one (the same edge or
///    vertex seen from several triangles), or that lies in the same smooth patch as a kept one with
///    normals within merge_angle (facets of a tessellated concave smooth surface, which would
///    otherwise double the force at every edge).
/// See docs/walls.md for the argument and the limits.
///
/// Comparison with LIGGGHTS 3.8 (`fix wall/gran ... mesh`, issue 7, measured on the reference
/// "screw" meshes). LIGGGHTS takes the closest point on every neighbour triangle, with each
/// non-coplanar shared edge "active" for one of its two triangles only and each corner for one
/// triangle, and skips a triangle only when a *coplanar* neighbour (|n_a·n_b| > 1 - 1e-5) is in
/// contact already. So, unlike here: (a) at a shallow concave crease (barrel facets, 5.6°) both
/// face contacts act (up to twice the force; rule 3 keeps the deeper one); (b) over a facet near a
/// convex edge (shaft facets, 11.25°; blade-face facets) the face contact AND an edge contact of
/// the neighbour that owns the edge act (rule 2 drops the latter: the edge point is not a local
/// minimum of the distance). Same settled state, same pose: LIGGGHTS 1288 wall contacts against
/// 1173 here, every one of the 115 extra being (a) or (b); the summed elastic normal wall force
/// is 2.4 % (barrel) and 8.7 % (screw) larger in LIGGGHTS, and more at deep overlaps, where a
/// sphere reaches several neighbouring facets. tests/walls/screw_mesh_edges_test.cpp pins (a)
/// and (b) to the exact-distance force.

#include <cstdint>
#include <span>
#include <vector>

#include "screwdem/core/vec3.hpp"
#include "screwdem/walls/closest_point.hpp"

namespace screwdem::walls {

class MeshWall;

/// One sphere–mesh contact, in the mesh BODY frame.
struct WallContact {
    std::uint32_t triangle = 0;       ///< triangle owning the contact point
    std::uint32_t patch = 0;          ///< its smooth patch
    Feature feature = Feature::face;  ///< region of the point on that triangle
    Vec3 point;                       ///< contact point c on the surface [m]
    Vec3 normal;                      ///< unit normal from c towards the sphere centre
    double distance = 0.0;            ///< |x - c| [m]; overlap is R - distance
};

/// Tolerances of the merge step.
struct ContactMergeOptions {
    double merge_angle = 1.0471975511965976;  ///< 60°: same-patch contacts closer in normal merge
    double point_tolerance = 1e-9;            ///< coincident points: |c_i - c_j| < this × R
};

/// Contacts of the sphere (centre x_body in the body frame, radius R) with the candidate
/// triangles; `out` is overwritten, deepest first.
void find_contacts(const MeshWall& mesh, const Vec3& x_body, double radius, std::span<const std::uint32_t> candidates,
                   std::vector<WallContact>& out, const ContactMergeOptions& options = {});

}  // namespace screwdem::walls
