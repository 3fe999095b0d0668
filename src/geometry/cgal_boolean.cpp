/// \file
/// CGAL corefinement (union, split). The only translation unit with corefinement.h: it alone
/// takes ~20 s to compile, so everything else in geometry stays CGAL-free or uses cgal_checks.cpp.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

#include "screwdem/geometry/cgal_bridge.hpp"

namespace screwdem::geometry::detail {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

SurfaceMesh to_surface_mesh(const TriangleMesh& m) {
    SurfaceMesh sm;
    std::vector<SurfaceMesh::Vertex_index> v;
    v.reserve(m.vertices.size());
    for (const Vec3& p : m.vertices) v.push_back(sm.add_vertex(Point(p.x, p.y, p.z)));
    for (const auto& t : m.triangles) {
        if (sm.add_face(v[t[0]], v[t[1]], v[t[2]]) == SurfaceMesh::null_face())
            throw std::runtime_error("mesh '" + m.name + "' is not an oriented 2-manifold");
    }
    return sm;
}

/// Puts a mesh in an order that depends only on its geometry: vertices sorted by (x, y, z), each
/// triangle rotated to start at its smallest vertex index (orientation kept), triangles sorted by
/// their index triples. CGAL's corefinement returns the same triangles in an order that depends on
/// the addresses of its internal objects (it hashes handles), so the same case gave a differently
/// ordered barrel — and, through the order of the wall contacts, a different trajectory — when the
/// program was started from another path.
void canonical_order(TriangleMesh& m) {
    std::vector<std::uint32_t> by_position(m.vertices.size());
    for (std::uint32_t i = 0; i < by_position.size(); ++i) by_position[i] = i;
    std::sort(by_position.begin(), by_position.end(), [&](std::uint32_t a, std::uint32_t b) {
        const Vec3 &p = m.vertices[a], &q = m.vertices[b];
        if (p.x != q.x) return p.x < q.x;
        if (p.y != q.y) return p.y < q.y;
        if (p.z != q.z) return p.z < q.z;
        return a < b;  // equal positions (not produced by the compaction): keep their order
    });
    std::vector<std::uint32_t> renumber(m.vertices.size());
    std::vector<Vec3> vertices(m.vertices.size());
    for (std::uint32_t k = 0; k < by_position.size(); ++k) {
        renumber[by_position[k]] = k;
        vertices[k] = m.vertices[by_position[k]];
    }
    m.vertices = std::move(vertices);
    for (auto& t : m.triangles) {
        for (auto& i : t) i = renumber[i];
        const int first = t[0] <= t[1] && t[0] <= t[2] ? 0 : (t[1] <= t[2] ? 1 : 2);
        std::rotate(t.begin(), t.begin() + first, t.end());
    }
    std::sort(m.triangles.begin(), m.triangles.end());
}

/// Faces of sm (skipping those `drop` rejects) as a TriangleMesh with compacted vertices, in the
/// canonical order above.
template <class Drop>
TriangleMesh to_triangle_mesh(const SurfaceMesh& sm, const std::string& name, Drop drop) {
    TriangleMesh out;
    out.name = name;
    std::unordered_map<std::uint32_t, std::uint32_t> index;
    for (auto f : sm.faces()) {
        std::array<Vec3, 3> p;
        std::array<std::uint32_t, 3> id{};
        int k = 0;
        for (auto h : CGAL::halfedges_around_face(sm.halfedge(f), sm)) {
            if (k == 3) throw std::runtime_error("non-triangular face after corefinement");
            const auto v = sm.target(h);
            const Point& q = sm.point(v);
            p[k] = Vec3(q.x(), q.y(), q.z());
            id[k++] = static_cast<std::uint32_t>(v.idx());
        }
        if (drop(p)) continue;
        std::array<std::uint32_t, 3> t{};
        for (int i = 0; i < 3; ++i) {
            auto [it, fresh] = index.try_emplace(id[i], static_cast<std::uint32_t>(out.vertices.size()));
            if (fresh) out.vertices.push_back(p[i]);
            t[i] = it->second;
        }
        out.triangles.push_back(t);
    }
    canonical_order(out);
    return out;
}

}  // namespace

TriangleMesh boolean_union(const TriangleMesh& a, const TriangleMesh& b) {
    SurfaceMesh sa = to_surface_mesh(a), sb = to_surface_mesh(b), out;
    if (!PMP::corefine_and_compute_union(sa, sb, out))
        throw std::runtime_error("CGAL corefinement union of '" + a.name + "' and '" + b.name + "' failed");
    PMP::remove_degenerate_faces(out);
    out.collect_garbage();
    return to_triangle_mesh(out, a.name, [](const std::array<Vec3, 3>&) { return false; });
}

void cut_vertical_prism(TriangleMesh& surface, const std::vector<std::array<double, 2>>& poly, double z_min,
                        double z_max) {
    SurfaceMesh sm = to_surface_mesh(surface);
    SurfaceMesh prism;
    const std::size_t n = poly.size();
    std::vector<SurfaceMesh::Vertex_index> lo(n), hi(n);
    for (std::size_t i = 0; i < n; ++i) {
        lo[i] = prism.add_vertex(Point(poly[i][0], poly[i][1], z_min));
        hi[i] = prism.add_vertex(Point(poly[i][0], poly[i][1], z_max));
    }
    for (std::size_t i = 0; i < n; ++i) {  // walls of a counter-clockwise polygon, outward normals
        const std::size_t j = (i + 1) % n;
        prism.add_face(lo[i], lo[j], hi[j]);
        prism.add_face(lo[i], hi[j], hi[i]);
    }
    for (std::size_t i = 1; i + 1 < n; ++i) {
        prism.add_face(lo[0], lo[i + 1], lo[i]);
        prism.add_face(hi[0], hi[i], hi[i + 1]);
    }
    PMP::split(sm, prism);
    // Rounded intersection points can leave collinear (zero-area) triangles where a prism wall
    // meets a barrel edge almost exactly; collapse them (exact predicates decide degeneracy).
    PMP::remove_degenerate_faces(sm);
    sm.collect_garbage();
    // Point in polygon by the crossing rule (Shimrat 1962, algorithm 112).
    auto inside = [&](const std::array<Vec3, 3>& p) {
        const Vec3 c = (p[0] + p[1] + p[2]) / 3.0;
        if (c.z < z_min || c.z > z_max) return false;
        bool in = false;
        for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
            const auto& a = poly[i];
            const auto& b = poly[j];
            if ((a[1] > c.y) != (b[1] > c.y) && c.x < (b[0] - a[0]) * (c.y - a[1]) / (b[1] - a[1]) + a[0]) in = !in;
        }
        return in;
    };
    surface = to_triangle_mesh(sm, surface.name, inside);
}

}  // namespace screwdem::geometry::detail
