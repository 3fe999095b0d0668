/// \file
/// PLY through CGAL's polygon-soup reader and writer (CGAL/IO/PLY.h, CGAL 5.x).
#include "cgal_ply.hpp"

#include <CGAL/IO/PLY.h>
#include <CGAL/Simple_cartesian.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "screwdem/core/error.hpp"

namespace screwdem::geometry {

namespace {
using Point = CGAL::Simple_cartesian<double>::Point_3;
}  // namespace

TriangleMesh read_ply(const std::string& path, const std::string& name) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError({path, 0, 0}, "", "cannot open mesh file", "check the path (relative to the case file)");
    std::vector<Point> points;
    std::vector<std::vector<std::size_t>> polygons;
    if (!CGAL::IO::read_PLY(in, points, polygons))
        throw InputError({path, 0, 0}, "", "not a readable PLY file (CGAL::IO::read_PLY failed)",
                         "write the mesh as PLY with 'vertex' x, y, z and 'face' vertex_indices, or as STL, OFF or OBJ");
    TriangleMesh m;
    m.name = name;
    m.vertices.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Point& p = points[i];
        if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
            throw InputError({path, 0, 0}, "", "vertex " + std::to_string(i) + " has a non-finite coordinate",
                             "fix the exporter's output");
        m.vertices.emplace_back(p.x(), p.y(), p.z());
    }
    for (std::size_t f = 0; f < polygons.size(); ++f) {
        const auto& poly = polygons[f];
        if (poly.size() < 3)
            throw InputError({path, 0, 0}, "", "face " + std::to_string(f) + " has fewer than 3 vertices",
                             "fix the exporter's output");
        for (std::size_t i : poly)
            if (i >= points.size())
                throw InputError({path, 0, 0}, "",
                                 "face " + std::to_string(f) + " uses vertex " + std::to_string(i) + " of " +
                                     std::to_string(points.size()),
                                 "fix the exporter's output");
        for (std::size_t j = 1; j + 1 < poly.size(); ++j)
            m.triangles.push_back({static_cast<std::uint32_t>(poly[0]), static_cast<std::uint32_t>(poly[j]),
                                   static_cast<std::uint32_t>(poly[j + 1])});
    }
    if (m.triangles.empty())
        throw InputError({path, 0, 0}, "", "the PLY file holds no triangle", "export the surface, not only points");
    return m;
}

void write_ply(const std::string& path, const TriangleMesh& mesh) {
    std::vector<Point> points;
    points.reserve(mesh.vertices.size());
    for (const Vec3& v : mesh.vertices) points.emplace_back(v.x, v.y, v.z);
    std::vector<std::vector<std::size_t>> polygons;
    polygons.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) polygons.push_back({t[0], t[1], t[2]});
    std::ofstream out(path);
    out.precision(17);
    if (!out || !CGAL::IO::write_PLY(out, points, polygons))
        throw InputError({path, 0, 0}, "", "cannot write mesh file", "check that the folder exists and is writable");
}

}  // namespace screwdem::geometry
