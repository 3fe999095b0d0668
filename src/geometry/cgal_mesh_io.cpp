/// \file
/// STL, OFF, OBJ and PLY through CGAL's polygon-soup readers (CGAL/IO/{STL,OFF,OBJ,PLY}.h, CGAL 5.x)
/// and PLY through its writer.
#include "cgal_mesh_io.hpp"

#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>
#include <CGAL/Simple_cartesian.h>

#include <exception>
#include <fstream>

#include "screwdem/core/error.hpp"

namespace screwdem::geometry {

namespace {
using Point = CGAL::Simple_cartesian<double>::Point_3;
}  // namespace

std::string cgal_reader_name(MeshFormat format) {
    switch (format) {
        case MeshFormat::off: return "CGAL::IO::read_OFF";
        case MeshFormat::obj: return "CGAL::IO::read_OBJ";
        case MeshFormat::ply: return "CGAL::IO::read_PLY";
        default: return "CGAL::IO::read_STL";
    }
}

bool read_soup_with_cgal(const std::string& path, MeshFormat format, PolygonSoup& soup) {
    // Binary mode for every format: binary STL and PLY need it, the text readers do not mind.
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::vector<Point> points;
    std::vector<std::vector<std::size_t>> polygons;
    bool ok = false;
    const auto quiet = CGAL::parameters::verbose(false);
    try {
        switch (format) {
            // verbose(false): a refusal becomes our InputError, not CGAL's text on stderr.
            case MeshFormat::off: ok = CGAL::IO::read_OFF(in, points, polygons, quiet); break;
            case MeshFormat::obj: ok = CGAL::IO::read_OBJ(in, points, polygons, quiet); break;
            case MeshFormat::ply: ok = CGAL::IO::read_PLY(in, points, polygons, quiet); break;
            default: ok = CGAL::IO::read_STL(in, points, polygons, quiet); break;
        }
    } catch (const std::exception&) {  // CGAL's assertions (when enabled) throw on malformed input
        ok = false;
    }
    if (!ok) return false;
    soup.points.clear();
    soup.points.reserve(points.size());
    for (const Point& p : points) soup.points.emplace_back(p.x(), p.y(), p.z());
    soup.polygons = std::move(polygons);
    return true;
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
