#include "screwdem/walls/wall_contacts.hpp"

#include <algorithm>
#include <cmath>

#include "screwdem/walls/mesh_wall.hpp"

namespace screwdem::walls {

namespace {

/// True if triangle tri holds every welded vertex of the feature of contact c.
bool incident(const std::array<std::uint32_t, 3>& tri, const std::array<std::uint32_t, 3>& owner, Feature f) {
    const FeatureVertices fv = feature_vertices(f);
    for (int m = 0; m < fv.count; ++m) {
        const std::uint32_t v = owner[fv.local[m]];
        if (tri[0] != v && tri[1] != v && tri[2] != v) return false;
    }
    return true;
}

}  // namespace

void find_contacts(const MeshWall& mesh, const Vec3& x, double radius, std::span<const std::uint32_t> candidates,
                   std::vector<WallContact>& out, const ContactMergeOptions& options) {
    out.clear();
    const auto& geo = mesh.geometry();
    const double r2 = radius * radius;
    for (std::uint32_t t : candidates) {
        // The plane distance bounds the triangle distance from below: one dot product rejects
        // most candidates (those within R + skin but not within R).
        const double h = dot(geo[t].normal, x - geo[t].a);
        if (h * h >= r2) continue;
        const ClosestPoint cp = closest_point(geo[t], x);
        const Vec3 d = x - cp.point;
        const double dist2 = norm2(d);
        if (dist2 >= r2) continue;
        WallContact c;
        c.triangle = t;
        c.feature = cp.feature;
        c.point = cp.point;
        c.distance = std::sqrt(dist2);
        // A centre exactly on the surface has no direction to the point: use the face normal.
        c.normal = c.distance > 1e-300 ? d / c.distance : geo[t].normal;
        out.push_back(c);
    }
    if (out.size() <= 1) {
        if (!out.empty()) out[0].patch = mesh.patch()[out[0].triangle];
        return;
    }

    // Local-minimum test against the full raw set (strict: exact ties are the same point and are
    // merged below), then compaction.
    const auto& tris = mesh.triangles();
    thread_local std::vector<char> genuine;
    genuine.assign(out.size(), 1);
    for (std::size_t i = 0; i < out.size(); ++i) {
        if (out[i].feature == Feature::face) continue;
        const auto& owner = tris[out[i].triangle];
        for (std::size_t j = 0; j < out.size(); ++j)
            if (j != i && out[j].distance < out[i].distance && incident(tris[out[j].triangle], owner, out[i].feature)) {
                genuine[i] = 0;
                break;
            }
    }
    std::size_t kept = 0;
    for (std::size_t i = 0; i < out.size(); ++i)
        if (genuine[i]) out[kept++] = out[i];
    out.resize(kept);

    // Merge, deepest first.
    std::sort(out.begin(), out.end(), [](const WallContact& a, const WallContact& b) {
        return a.distance < b.distance || (a.distance == b.distance && a.triangle < b.triangle);
    });
    const double point_tol2 = std::pow(options.point_tolerance * radius, 2);
    const double cos_merge = std::cos(options.merge_angle);
    kept = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
        out[i].patch = mesh.patch()[out[i].triangle];
        bool merged = false;
        for (std::size_t k = 0; k < kept && !merged; ++k)
            merged = norm2(out[i].point - out[k].point) < point_tol2 ||
                     (out[i].patch == out[k].patch && dot(out[i].normal, out[k].normal) > cos_merge);
        if (!merged) out[kept++] = out[i];
    }
    out.resize(kept);
}

}  // namespace screwdem::walls
