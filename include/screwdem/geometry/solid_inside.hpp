#pragma once
/// \file
/// Point-in-solid test for a closed triangle mesh (CGAL Side_of_triangle_mesh: ray parity on an
/// AABB tree with exact predicates). Used by insertion, so that a bead is never created inside a
/// solid wall part (a shaft, a thick flight): such a bead touches no surface, passes the clearance
/// test, and would stay trapped inside the solid for the whole run.

#include <memory>
#include <optional>

#include "screwdem/core/triangle_mesh.hpp"

namespace screwdem::geometry {

/// Inside test of one closed mesh, in the mesh's own frame.
class SolidInsideTest {
public:
    /// The test for `mesh`, or nothing when the mesh does not bound a solid: boundary or
    /// non-manifold edges or inconsistent orientation (an open surface has no inside), or normals
    /// pointing inwards (negative enclosed volume: a closed container such as a capped barrel,
    /// whose inside is where the particles belong).
    static std::optional<SolidInsideTest> of_closed(const TriangleMesh& mesh);
    ~SolidInsideTest();
    SolidInsideTest(SolidInsideTest&&) noexcept;
    SolidInsideTest& operator=(SolidInsideTest&&) noexcept;

    /// True when p lies inside the solid or on its surface. Not thread-safe (CGAL builds its tree
    /// on first use); insertion calls it from one thread.
    bool contains(const Vec3& p) const;

private:
    struct Impl;
    explicit SolidInsideTest(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace screwdem::geometry
