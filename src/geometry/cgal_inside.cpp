/// \file
/// SolidInsideTest with CGAL::Side_of_triangle_mesh (Surface_mesh, EPICK kernel).

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include "screwdem/geometry/solid_inside.hpp"
#include "screwdem/geometry/validation.hpp"

namespace screwdem::geometry {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Side = CGAL::Side_of_triangle_mesh<SurfaceMesh, Kernel>;
}  // namespace

struct SolidInsideTest::Impl {
    SurfaceMesh mesh;
    std::unique_ptr<Side> side;  // refers to `mesh`: built after it, destroyed before it
};

std::optional<SolidInsideTest> SolidInsideTest::of_closed(const TriangleMesh& m) {
    ValidationOptions vo;
    vo.check_self_intersection = false;
    const ValidationReport r = validate_mesh(m, vo);
    // Normals point into particle space (screwdem's convention: out of a screw, into a barrel), so
    // only a positive enclosed volume is a solid; a closed container (negative volume) encloses
    // the particles' space instead.
    if (!r.closed() || r.inconsistent_edges > 0 || r.degenerate_faces > 0 || !(r.signed_volume > 0.0))
        return std::nullopt;
    auto impl = std::make_unique<Impl>();
    std::vector<SurfaceMesh::Vertex_index> v;
    v.reserve(m.vertices.size());
    for (const Vec3& p : m.vertices) v.push_back(impl->mesh.add_vertex(Kernel::Point_3(p.x, p.y, p.z)));
    for (const auto& t : m.triangles)
        if (impl->mesh.add_face(v[t[0]], v[t[1]], v[t[2]]) == SurfaceMesh::null_face()) return std::nullopt;
    impl->side = std::make_unique<Side>(impl->mesh);
    return SolidInsideTest(std::move(impl));
}

SolidInsideTest::SolidInsideTest(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SolidInsideTest::~SolidInsideTest() = default;
SolidInsideTest::SolidInsideTest(SolidInsideTest&&) noexcept = default;
SolidInsideTest& SolidInsideTest::operator=(SolidInsideTest&&) noexcept = default;

bool SolidInsideTest::contains(const Vec3& p) const {
    return (*impl_->side)(Kernel::Point_3(p.x, p.y, p.z)) != CGAL::ON_UNBOUNDED_SIDE;
}

}  // namespace screwdem::geometry
