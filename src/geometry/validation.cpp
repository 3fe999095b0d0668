/// \file
/// Combinatorial mesh checks (edge-use counting) plus CGAL's self-intersection test.

#include "screwdem/geometry/validation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "screwdem/core/error.hpp"
#include "screwdem/geometry/cgal_bridge.hpp"

namespace screwdem::geometry {
namespace {

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

/// Union-find over faces for the component count.
struct DisjointSets {
    std::vector<std::uint32_t> parent;
    explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    std::uint32_t find(std::uint32_t i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
    }
    void unite(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
};

}  // namespace

double signed_volume(const TriangleMesh& m) {
    // Divergence theorem: V = Σ_f (v0 · (v1 × v2)) / 6 over outward-oriented faces.
    double v = 0.0;
    for (const auto& t : m.triangles) v += dot(m.vertices[t[0]], cross(m.vertices[t[1]], m.vertices[t[2]]));
    return v / 6.0;
}

double surface_area(const TriangleMesh& m) {
    double a = 0.0;
    for (const auto& t : m.triangles)
        a += 0.5 * norm(cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]));
    return a;
}

namespace {

bool repeats_vertex(const std::array<std::uint32_t, 3>& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

/// The counts of one pass over the faces: invalid indices, degenerate, duplicate faces, boundary,
/// non-manifold and inconsistent edges, unreferenced vertices. Returns the faces joined by shared edges.
DisjointSets count_faces_and_edges(const TriangleMesh& m, const ValidationOptions& opt, ValidationReport& r) {
    const std::size_t nv = m.vertices.size();
    // Per undirected edge: number of uses and the net direction (+1 for a→b with a<b, -1 reverse).
    struct EdgeUse {
        std::uint32_t count = 0;
        int net = 0;
        std::uint32_t first_face = 0;
    };
    std::unordered_map<std::uint64_t, EdgeUse> edges;
    edges.reserve(3 * m.triangles.size());
    std::vector<std::array<std::uint32_t, 3>> sorted_faces;
    std::vector<char> used(nv, 0);
    DisjointSets sets(m.triangles.size());

    for (std::uint32_t f = 0; f < m.triangles.size(); ++f) {
        const auto& t = m.triangles[f];
        if (t[0] >= nv || t[1] >= nv || t[2] >= nv) {
            ++r.invalid_indices;
            continue;
        }
        for (auto i : t) used[i] = 1;
        const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
        const double longest = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
        const double area = 0.5 * norm(cross(b - a, c - a));
        if (repeats_vertex(t) || !(area > opt.degenerate_area_ratio * longest)) {
            ++r.degenerate_faces;
            if (repeats_vertex(t)) continue;
        }
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t u = t[k], w = t[(k + 1) % 3];
            EdgeUse& e = edges[edge_key(u, w)];
            if (e.count == 0) e.first_face = f;
            else sets.unite(f, e.first_face);
            ++e.count;
            e.net += u < w ? 1 : -1;
        }
        auto s = t;
        std::sort(s.begin(), s.end());
        sorted_faces.push_back(s);
    }
    for (const auto& [key, e] : edges) {
        if (e.count == 1) ++r.boundary_edges;
        else if (e.count > 2) ++r.non_manifold_edges;
        else if (e.net != 0) ++r.inconsistent_edges;  // both faces run the edge the same way
    }
    std::sort(sorted_faces.begin(), sorted_faces.end());
    for (std::size_t i = 1; i < sorted_faces.size(); ++i)
        if (sorted_faces[i] == sorted_faces[i - 1]) ++r.duplicate_faces;
    r.unreferenced_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
    return sets;
}

/// Edge-connected bodies among the usable faces.
std::size_t count_components(const TriangleMesh& m, DisjointSets& sets) {
    const std::size_t nv = m.vertices.size();
    std::vector<char> root(m.triangles.size(), 0);
    for (std::uint32_t f = 0; f < m.triangles.size(); ++f) {
        const auto& t = m.triangles[f];
        if (t[0] >= nv || t[1] >= nv || t[2] >= nv || repeats_vertex(t)) continue;
        root[sets.find(f)] = 1;
    }
    return static_cast<std::size_t>(std::count(root.begin(), root.end(), 1));
}

/// The report's counts as sentences: problems (non-zero counts) and notes.
void describe(ValidationReport& r) {
    auto add = [&](std::size_t n, const std::string& what) {
        if (n > 0) r.problems.push_back(std::to_string(n) + " " + what);
    };
    add(r.invalid_indices, "faces with vertex indices past the vertex list");
    add(r.boundary_edges, "boundary edges (the surface has holes or open ends; it does not enclose a volume)");
    add(r.non_manifold_edges, "non-manifold edges (shared by more than two faces)");
    add(r.inconsistent_edges, "edges where neighbouring faces have opposite orientation (flipped faces)");
    add(r.degenerate_faces, "degenerate faces (repeated vertex or zero area)");
    add(r.duplicate_faces, "duplicate faces (same three vertices as another face)");
    add(r.self_intersecting_pairs, "pairs of intersecting faces (self-intersection)");
    if (r.components > 1)
        r.notes.push_back(std::to_string(r.components) + " separate bodies (edge-connected components)");
    if (!r.self_intersection_checked)
        r.notes.push_back("self-intersection not checked (too many faces, or not an oriented manifold)");
}

}  // namespace

ValidationReport validate_mesh(const TriangleMesh& m, const ValidationOptions& opt) {
    ValidationReport r;
    r.vertices = m.vertices.size();
    r.triangles = m.triangles.size();
    DisjointSets sets = count_faces_and_edges(m, opt, r);
    r.components = count_components(m, sets);
    if (r.invalid_indices == 0) r.signed_volume = signed_volume(m);

    if (opt.check_self_intersection && r.invalid_indices == 0 && m.triangles.size() <= opt.max_self_intersection_faces &&
        r.non_manifold_edges == 0 && r.inconsistent_edges == 0) {
        const std::size_t n = detail::count_self_intersections(m);
        if (n != std::numeric_limits<std::size_t>::max()) {
            r.self_intersection_checked = true;
            r.self_intersecting_pairs = n;
        }
    }
    describe(r);
    return r;
}

ValidationReport require_valid_mesh(const TriangleMesh& mesh, const std::string& file, MeshKind kind,
                                    const ValidationOptions& opt) {
    ValidationReport r = validate_mesh(mesh, opt);
    const bool closed_kind = kind != MeshKind::open_surface;
    std::string what;
    std::string fix;
    if (closed_kind && !r.closed()) {
        what = "mesh is not closed: ";
        fix =
            "close the surface (cap open ends, fill holes, e.g. in MeshLab: Filters > Remeshing > Close Holes) "
            "or declare this wall an open surface in the case file";
    } else if (r.inconsistent_edges > 0 || r.degenerate_faces > 0 || r.duplicate_faces > 0 || r.invalid_indices > 0 ||
               (closed_kind && r.self_intersecting_pairs > 0)) {
        what = "mesh is invalid: ";
        fix =
            "re-export the mesh from CAD, or repair it (MeshLab: Filters > Cleaning and Repairing: remove "
            "duplicate/zero-area faces, re-orient all faces coherently; separate or unite intersecting bodies)";
    } else if (kind == MeshKind::solid && r.signed_volume <= 0.0) {
        what = "closed solid has inward-pointing normals (signed volume " + std::to_string(r.signed_volume) + " m^3): ";
        fix =
            "flip all faces (MeshLab: Filters > Normals > Invert Faces Orientation), or declare the wall a "
            "container if the particles are inside it";
        r.problems.push_back("normals point into the solid");
    } else if (kind == MeshKind::container && r.signed_volume >= 0.0) {
        what = "closed container has outward-pointing normals (signed volume " + std::to_string(r.signed_volume) +
               " m^3): ";
        fix =
            "flip all faces so they point into the particle space (MeshLab: Filters > Normals > Invert Faces "
            "Orientation), or declare the wall a solid if the particles are outside it";
        r.problems.push_back("normals point away from the particles inside");
    } else {
        return r;
    }
    for (std::size_t i = 0; i < r.problems.size(); ++i) what += (i ? "; " : "") + r.problems[i];
    for (const std::string& n : r.notes) what += "; note: " + n;
    throw InputError(SourceLocation{file, 0, 0}, "", what, fix);
}

}  // namespace screwdem::geometry
