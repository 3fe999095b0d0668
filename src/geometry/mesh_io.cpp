/// \file
/// Mesh files: CGAL's IO reads every format (cgal_mesh_io.cpp); when it refuses a text file, the line
/// scanners here re-read it to name the line at fault (CGAL reports only success or failure). Writers
/// for STL, OFF and OBJ in plain C++ (binary STL with a named header, %.17g text), PLY through CGAL.

#include "screwdem/geometry/mesh_io.hpp"

#include "cgal_mesh_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "screwdem/core/error.hpp"

namespace screwdem::geometry {
namespace {

std::string lower_extension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return e;
}

[[noreturn]] void fail(const std::string& file, int line, const std::string& what, const std::string& fix = {}) {
    throw InputError(SourceLocation{file, line, 0}, "", what, fix);
}

std::string read_all(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, 0, "cannot open mesh file", "check the path (relative paths are relative to the case file)");
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Bit pattern of a coordinate with -0 folded onto +0, for exact-equality hashing.
std::uint64_t bits(double v) {
    if (v == 0.0) v = 0.0;
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
}

struct Vec3Hash {
    std::size_t operator()(const std::array<std::uint64_t, 3>& k) const {
        return std::hash<std::uint64_t>()(k[0] * 0x9E3779B97F4A7C15ull ^ (k[1] + 0x7F4A7C15ull) * 31 ^ k[2]);
    }
};

TriangleMesh from_soup(const std::vector<Vec3>& corners, const std::string& name) {
    TriangleMesh m;
    m.name = name;
    m.vertices = corners;
    for (std::uint32_t i = 0; i + 2 < corners.size(); i += 3) m.triangles.push_back({i, i + 1, i + 2});
    merge_duplicate_vertices(m);
    return m;
}

/// Binary STL is recognised by its size (84 + 50 n bytes); a header may begin with "solid" too, so
/// text is recognised by its keywords.
bool is_binary_stl(const std::string& data) {
    std::uint32_t n = 0;
    if (data.size() < 84) return false;
    std::memcpy(&n, data.data() + 80, 4);
    return data.size() == 84 + 50ull * n;
}

bool is_text_stl(const std::string& data) {
    return data.compare(0, 5, "solid") == 0 &&
           (data.find("facet") != std::string::npos || data.find("endsolid") != std::string::npos);
}

/// Checks CGAL cannot make: a binary STL whose size disagrees with its triangle count (CGAL ignores
/// trailing bytes) and non-finite float coordinates (CGAL merges vertices in a std::map, whose order
/// a NaN breaks, so they must be refused before it reads).
void check_stl_before_cgal(const std::string& path, const std::string& data) {
    const bool binary = is_binary_stl(data);
    if (!binary && !is_text_stl(data) && data.size() >= 84) {
        std::uint32_t n = 0;
        std::memcpy(&n, data.data() + 80, 4);
        fail(path, 0,
             "binary STL announces " + std::to_string(n) + " triangles (84 + 50 x " + std::to_string(n) + " = " +
                 std::to_string(84 + 50ull * n) + " bytes) but the file has " + std::to_string(data.size()) +
                 " bytes: it is truncated or padded",
             "copy or export the mesh file again");
    }
    if (!binary) return;
    const std::size_t n = (data.size() - 84) / 50;
    for (std::size_t f = 0; f < n; ++f) {
        float xyz[9];
        std::memcpy(xyz, data.data() + 84 + 50 * f + 12, sizeof xyz);  // skip the stored normal
        for (float c : xyz)
            if (!std::isfinite(c))
                fail(path, 0,
                     "triangle " + std::to_string(f) + " of the binary STL has a non-finite coordinate (NaN or infinity)",
                     "repair or export the mesh again");
    }
}

/// Line scanner of ASCII STL: run only when CGAL refused a file, to name the line at fault.
TriangleMesh scan_ascii_stl(const std::string& path, const std::string& name) {
    const std::string data = read_all(path);
    std::vector<Vec3> corners;
    std::istringstream in(data);
    std::string line;
    int lineno = 0;
    bool seen_solid = false, seen_end = false, in_facet = false;
    int in_loop = 0, facet_line = 0;
    while (std::getline(in, line)) {
        ++lineno;
        std::istringstream ls(line);
        std::string word;
        if (!(ls >> word)) continue;
        if (word == "solid") seen_solid = true;
        else if (word == "endsolid") seen_end = true;
        else if (word == "facet") {
            if (in_facet)
                fail(path, lineno, "STL facet opened inside the facet of line " + std::to_string(facet_line),
                     "each facet must end with 'endfacet'");
            in_facet = true;
            facet_line = lineno;
        } else if (word == "endfacet") in_facet = false;
        else if (word == "vertex") {
            double x, y, z;
            if (!(ls >> x >> y >> z)) fail(path, lineno, "malformed STL vertex line", "expected 'vertex x y z'");
            corners.emplace_back(x, y, z);
            ++in_loop;
        } else if (word == "endloop") {
            if (in_loop != 3)
                fail(path, lineno, "STL facet with " + std::to_string(in_loop) + " vertices",
                     "each facet's outer loop must have exactly 3 vertices");
            in_loop = 0;
        } else if (!seen_solid) {
            fail(path, lineno, "not an STL file (neither binary nor starting with 'solid')");
        }
    }
    if (!seen_solid) fail(path, 0, "empty or truncated STL file");
    if (in_facet || in_loop != 0)
        fail(path, lineno,
             "truncated ASCII STL: the file ends inside the facet that begins at line " + std::to_string(facet_line),
             "copy or export the mesh file again");
    if (!seen_end)
        fail(path, lineno, "truncated ASCII STL: no 'endsolid' line after the last facet",
             "copy or export the mesh file again");
    return from_soup(corners, name);
}

/// Next non-empty, non-comment line split into tokens.
bool next_tokens(std::istream& in, int& lineno, std::vector<std::string>& tok) {
    std::string line;
    while (std::getline(in, line)) {
        ++lineno;
        if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
        std::istringstream ls(line);
        tok.clear();
        for (std::string w; ls >> w;) tok.push_back(w);
        if (!tok.empty()) return true;
    }
    return false;
}

double to_double(const std::string& s, const std::string& path, int lineno) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0') fail(path, lineno, "expected a number, found '" + s + "'");
    return v;
}

long to_long(const std::string& s, const std::string& path, int lineno) {
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (end == s.c_str() || (*end != '\0' && *end != '/')) fail(path, lineno, "expected an integer, found '" + s + "'");
    return v;
}

void add_polygon(TriangleMesh& m, const std::vector<std::uint32_t>& poly, const std::string& path, int lineno) {
    if (poly.size() < 3) fail(path, lineno, "face with fewer than 3 vertices");
    for (auto i : poly)
        if (i >= m.vertices.size()) fail(path, lineno, "face index " + std::to_string(i) + " past the vertex list");
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) m.triangles.push_back({poly[0], poly[k], poly[k + 1]});
}

/// Line scanner of OFF (names the line at fault when CGAL refused the file).
TriangleMesh scan_off(const std::string& path, const std::string& name) {
    std::istringstream in(read_all(path));
    TriangleMesh m;
    m.name = name;
    int lineno = 0;
    std::vector<std::string> tok;
    if (!next_tokens(in, lineno, tok) || tok[0].rfind("OFF", 0) != 0) fail(path, lineno, "missing 'OFF' header");
    tok.erase(tok.begin());
    if (tok.empty() && !next_tokens(in, lineno, tok)) fail(path, lineno, "missing vertex/face counts");
    if (tok.size() < 2) fail(path, lineno, "expected 'nv nf [ne]'");
    const long nv = to_long(tok[0], path, lineno), nf = to_long(tok[1], path, lineno);
    for (long i = 0; i < nv; ++i) {
        if (!next_tokens(in, lineno, tok) || tok.size() < 3) fail(path, lineno, "expected vertex 'x y z'");
        m.vertices.emplace_back(to_double(tok[0], path, lineno), to_double(tok[1], path, lineno),
                                to_double(tok[2], path, lineno));
    }
    for (long f = 0; f < nf; ++f) {
        if (!next_tokens(in, lineno, tok)) fail(path, lineno, "file ends before all faces were read");
        const long k = to_long(tok[0], path, lineno);
        if (k < 3 || static_cast<long>(tok.size()) < k + 1) fail(path, lineno, "malformed face line");
        std::vector<std::uint32_t> poly;
        for (long j = 1; j <= k; ++j) poly.push_back(static_cast<std::uint32_t>(to_long(tok[j], path, lineno)));
        add_polygon(m, poly, path, lineno);
    }
    return m;
}

/// Line scanner of OBJ (names the line at fault when CGAL refused the file).
TriangleMesh scan_obj(const std::string& path, const std::string& name) {
    std::istringstream in(read_all(path));
    TriangleMesh m;
    m.name = name;
    int lineno = 0;
    std::vector<std::string> tok;
    while (next_tokens(in, lineno, tok)) {
        if (tok[0] == "v") {
            if (tok.size() < 4) fail(path, lineno, "expected 'v x y z'");
            m.vertices.emplace_back(to_double(tok[1], path, lineno), to_double(tok[2], path, lineno),
                                    to_double(tok[3], path, lineno));
        } else if (tok[0] == "f") {
            std::vector<std::uint32_t> poly;
            for (std::size_t j = 1; j < tok.size(); ++j) {
                long i = to_long(tok[j], path, lineno);                    // "i", "i/t", "i//n", "i/t/n"
                if (i < 0) i += static_cast<long>(m.vertices.size()) + 1;  // negative = relative
                if (i <= 0) fail(path, lineno, "invalid OBJ vertex index '" + tok[j] + "'");
                poly.push_back(static_cast<std::uint32_t>(i - 1));
            }
            add_polygon(m, poly, path, lineno);
        }
    }
    return m;
}

/// What makes CGAL's soup unusable as a wall (a face with fewer than 3 corners, an index past the
/// vertex list), in words; empty when nothing.
std::string soup_fault(const PolygonSoup& soup) {
    for (std::size_t f = 0; f < soup.polygons.size(); ++f) {
        const auto& poly = soup.polygons[f];
        if (poly.size() < 3) return "face " + std::to_string(f) + " has fewer than 3 vertices";
        for (std::size_t i : poly)
            if (i >= soup.points.size())
                return "face " + std::to_string(f) + " uses vertex " + std::to_string(i) + " of " +
                       std::to_string(soup.points.size());
    }
    return {};
}

/// Fan triangulation of every polygon (soup_fault found none unusable).
TriangleMesh triangulate(const PolygonSoup& soup, const std::string& name) {
    TriangleMesh m;
    m.name = name;
    m.vertices = soup.points;
    for (const auto& poly : soup.polygons)
        for (std::size_t k = 1; k + 1 < poly.size(); ++k)
            m.triangles.push_back({static_cast<std::uint32_t>(poly[0]), static_cast<std::uint32_t>(poly[k]),
                                   static_cast<std::uint32_t>(poly[k + 1])});
    return m;
}

/// A wall needs at least one triangle and finite corners.
void require_usable(const TriangleMesh& m, const std::string& path) {
    if (m.triangles.empty())
        fail(path, 0, "the mesh file holds no triangles",
             "export the wall surface again (a wall needs at least one triangle)");
    for (const auto& t : m.triangles)
        for (std::uint32_t i : t)
            if (i < m.vertices.size() &&
                !(std::isfinite(m.vertices[i].x) && std::isfinite(m.vertices[i].y) && std::isfinite(m.vertices[i].z)))
                fail(path, 0,
                     "vertex " + std::to_string(i) + " of the mesh has a non-finite coordinate (NaN or infinity)",
                     "repair or export the mesh again");
}

Vec3 facet_normal(const TriangleMesh& m, const std::array<std::uint32_t, 3>& t) {
    const Vec3 n = cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]);
    const double l = norm(n);
    return l > 0 ? n / l : Vec3{};
}

}  // namespace

void merge_duplicate_vertices(TriangleMesh& m) {
    std::unordered_map<std::array<std::uint64_t, 3>, std::uint32_t, Vec3Hash> index;
    std::vector<Vec3> merged;
    std::vector<std::uint32_t> remap(m.vertices.size(), UINT32_MAX);
    for (auto& t : m.triangles)
        for (auto& i : t) {
            if (remap[i] == UINT32_MAX) {
                const Vec3& p = m.vertices[i];
                auto [it, fresh] = index.try_emplace({bits(p.x), bits(p.y), bits(p.z)},
                                                     static_cast<std::uint32_t>(merged.size()));
                if (fresh) merged.push_back(p);
                remap[i] = it->second;
            }
            i = remap[i];
        }
    m.vertices = std::move(merged);
}

MeshFormat format_from_path(const std::string& path, bool ascii_stl) {
    const std::string e = lower_extension(path);
    if (e == ".stl") return ascii_stl ? MeshFormat::stl_ascii : MeshFormat::stl_binary;
    if (e == ".off") return MeshFormat::off;
    if (e == ".obj") return MeshFormat::obj;
    if (e == ".ply") return MeshFormat::ply;
    fail(path, 0, "unknown mesh file extension '" + e + "'", "use .stl, .off, .obj or .ply");
}

TriangleMesh read_mesh(const std::string& path) {
    const std::string name = std::filesystem::path(path).stem().string();
    const MeshFormat format = format_from_path(path);
    const bool stl = format == MeshFormat::stl_ascii || format == MeshFormat::stl_binary;
    if (!std::filesystem::is_regular_file(path))
        fail(path, 0, "cannot open mesh file", "check the path (relative paths are relative to the case file)");
    const bool binary_stl = stl && [&] {
        const std::string data = read_all(path);
        check_stl_before_cgal(path, data);
        return is_binary_stl(data);
    }();

    PolygonSoup soup;
    const bool read = read_soup_with_cgal(path, format, soup);
    const std::string fault = read ? soup_fault(soup) : std::string{};
    if (!read || !fault.empty()) {
        // CGAL says only "refused": re-read the text formats line by line to name the line at fault.
        if (format != MeshFormat::ply && !binary_stl) {
            const TriangleMesh scanned = format == MeshFormat::off   ? scan_off(path, name)
                                         : format == MeshFormat::obj ? scan_obj(path, name)
                                                                     : scan_ascii_stl(path, name);
            require_usable(scanned, path);
        }
        if (!fault.empty()) fail(path, 0, fault, "fix the exporter's output or export the mesh again");
        fail(path, 0, "not a readable mesh file (" + cgal_reader_name(format) + " refused it)",
             format == MeshFormat::ply
                 ? "write the mesh as PLY with 'vertex' x, y, z and 'face' vertex_indices, or as STL, OFF or OBJ"
             : format == MeshFormat::obj
                 ? "keep only v, vt, vn, f, o, g, s, usemtl and mtllib lines, or export as STL, OFF or PLY"
                 : "export the mesh again (or as PLY)");
    }
    // STL vertex copies: CGAL's reader merged them (a std::map on the exact point, -0 = +0).
    TriangleMesh m = triangulate(soup, name);
    require_usable(m, path);
    return m;
}

void write_mesh(const std::string& path, const TriangleMesh& m, MeshFormat format) {
    if (format == MeshFormat::ply) return write_ply(path, m);  // CGAL's writer
    std::ofstream out(path, std::ios::binary);
    if (!out) fail(path, 0, "cannot write mesh file", "check that the directory exists and is writable");
    const std::string name = m.name.empty() ? "mesh" : m.name;
    char buf[128];
    switch (format) {
        case MeshFormat::stl_binary: {
            char header[80] = {};
            std::snprintf(header, sizeof header, "screwdem binary STL: %s", name.c_str());
            out.write(header, 80);
            const auto n = static_cast<std::uint32_t>(m.triangles.size());
            out.write(reinterpret_cast<const char*>(&n), 4);
            for (const auto& t : m.triangles) {
                const Vec3 nn = facet_normal(m, t);
                float rec[12] = {float(nn.x), float(nn.y), float(nn.z)};
                for (int k = 0; k < 3; ++k)
                    for (int c = 0; c < 3; ++c) rec[3 + 3 * k + c] = float(m.vertices[t[k]][c]);
                out.write(reinterpret_cast<const char*>(rec), sizeof rec);
                const std::uint16_t attr = 0;
                out.write(reinterpret_cast<const char*>(&attr), 2);
            }
            break;
        }
        case MeshFormat::stl_ascii:
            out << "solid " << name << "\n";
            for (const auto& t : m.triangles) {
                const Vec3 nn = facet_normal(m, t);
                std::snprintf(buf, sizeof buf, "  facet normal %.9e %.9e %.9e\n    outer loop\n", nn.x, nn.y, nn.z);
                out << buf;
                for (int k = 0; k < 3; ++k) {
                    const Vec3& p = m.vertices[t[k]];
                    std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g\n", p.x, p.y, p.z);
                    out << buf;
                }
                out << "    endloop\n  endfacet\n";
            }
            out << "endsolid " << name << "\n";
            break;
        case MeshFormat::off:
            out << "OFF\n# " << name << "\n" << m.vertices.size() << " " << m.triangles.size() << " 0\n";
            for (const Vec3& p : m.vertices) {
                std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", p.x, p.y, p.z);
                out << buf;
            }
            for (const auto& t : m.triangles) out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
            break;
        case MeshFormat::obj:
            out << "# screwdem mesh " << name << "\no " << name << "\n";
            for (const Vec3& p : m.vertices) {
                std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", p.x, p.y, p.z);
                out << buf;
            }
            for (const auto& t : m.triangles) out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
            break;
        case MeshFormat::ply: break;  // written above
    }
    if (!out) fail(path, 0, "error while writing mesh file", "check free disk space");
}

void write_mesh(const std::string& path, const TriangleMesh& m, bool ascii_stl) {
    write_mesh(path, m, format_from_path(path, ascii_stl));
}

}  // namespace screwdem::geometry
