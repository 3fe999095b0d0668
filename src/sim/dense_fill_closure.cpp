// The dense fill's closure check: rays from inside the region through each of its faces, cast
// against the mesh triangles and the domain's boundaries.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "dense_fill_packing.hpp"
#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"

namespace screwdem::sim::detail {

namespace {

/// True if the ray x + t d (t > 0, d a unit vector) leaves the domain through an open boundary
/// before it meets a mesh triangle or a wall boundary. Along a periodic axis the ray re-enters
/// through the opposite face; one that wraps `max_wraps` times without leaving is bounded.
bool ray_escapes(Vec3 x, const Vec3& d, const domain::Box& box, const std::vector<walls::TriangleGeometry>& tris) {
    constexpr int max_wraps = 64;
    x = box.wrap(x);
    for (int wrap = 0; wrap < max_wraps; ++wrap) {
        double t_exit = 1e300;
        int axis = -1;
        for (int k = 0; k < 3; ++k) {
            if (std::abs(d[k]) < 1e-12) continue;
            const double t = ((d[k] > 0 ? box.hi[k] : box.lo[k]) - x[k]) / d[k];
            if (t < t_exit) {
                t_exit = t;
                axis = k;
            }
        }
        if (axis < 0) return false;
        // Möller & Trumbore (1997, J. Graph. Tools 2:21): the ray meets triangle (a, ab, ac) at
        // t = (q·ac)/(p·ab) when the barycentric coordinates u, v ≥ 0 and u + v ≤ 1.
        for (const auto& tr : tris) {
            const Vec3 p = cross(d, tr.ac);
            const double det = dot(tr.ab, p);
            if (std::abs(det) < 1e-30) continue;
            const double inv = 1.0 / det;
            const Vec3 s = x - tr.a;
            const double u = dot(s, p) * inv;
            if (u < 0.0 || u > 1.0) continue;
            const Vec3 q = cross(s, tr.ab);
            const double v = dot(d, q) * inv;
            if (v < 0.0 || u + v > 1.0) continue;
            const double t = dot(tr.ac, q) * inv;
            if (t > 0.0 && t <= std::max(t_exit, 0.0)) return false;
        }
        if (box.boundary[axis] == domain::Boundary::walls) return false;
        if (box.boundary[axis] == domain::Boundary::open) return true;
        x = x + d * t_exit;
        x[axis] = d[axis] > 0 ? box.lo[axis] : box.hi[axis];
    }
    return false;
}

/// One face of a region: rays start inside the region (half-way across it, so a mesh that lies
/// just inside the face, such as a faceted barrel inscribed in the region's cylinder, is met) and
/// run along the face's outward normal.
struct FaceRays {
    std::string name;
    std::vector<Vec3> start, direction;
};

std::string metres(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::vector<FaceRays> face_rays(const RegionWalls& w) {
    const scene::Region& g = w.g;
    std::vector<FaceRays> faces;
    constexpr int n = 5;
    const char* axis_name[3] = {"x", "y", "z"};
    if (g.kind == scene::Region::Kind::box) {
        const Vec3 mid = (g.lo + g.hi) * 0.5;
        for (int k = 0; k < 3; ++k) {
            if (w.open_axis[k]) continue;
            const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
            for (int side = -1; side <= 1; side += 2) {
                FaceRays f;
                f.name = std::string(side > 0 ? "+" : "-") + axis_name[k] + " face (" + axis_name[k] + " = " +
                         metres(side > 0 ? g.hi[k] : g.lo[k]) + " m)";
                Vec3 dir;
                dir[k] = side;
                for (int i = 0; i < n; ++i)
                    for (int j = 0; j < n; ++j) {
                        Vec3 x = mid;
                        x[k1] = g.lo[k1] + (g.hi[k1] - g.lo[k1]) * (i + 0.5) / n;
                        x[k2] = g.lo[k2] + (g.hi[k2] - g.lo[k2]) * (j + 0.5) / n;
                        f.start.push_back(x);
                        f.direction.push_back(dir);
                    }
                faces.push_back(std::move(f));
            }
        }
        return faces;
    }
    constexpr int angles = 12;
    const double r_mid = 0.5 * (g.inner_radius + g.radius);
    FaceRays outer{"outer (radius " + metres(g.radius) + " m) face", {}, {}};
    FaceRays inner{"inner (radius " + metres(g.inner_radius) + " m) face", {}, {}};
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < angles; ++j) {
            const double th = 2.0 * pi * (j + 0.5) / angles;
            const Vec3 u = w.e1 * std::cos(th) + w.e2 * std::sin(th);
            const Vec3 x = g.axis_point + w.a * (g.length * (i + 0.5) / n) + u * r_mid;
            outer.start.push_back(x);
            outer.direction.push_back(u);
            inner.start.push_back(x);
            inner.direction.push_back(-1.0 * u);
        }
    faces.push_back(std::move(outer));
    if (g.inner_radius > 0) faces.push_back(std::move(inner));
    if (!w.open_ends)
        for (int side = -1; side <= 1; side += 2) {
            FaceRays f{side > 0 ? "far end face (axis_point + length axis_dir)" : "near end face (at axis_point)", {}, {}};
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < angles; ++j) {
                    const double th = 2.0 * pi * (j + 0.5) / angles;
                    const double rad = std::sqrt(g.inner_radius * g.inner_radius +
                                                 (g.radius * g.radius - g.inner_radius * g.inner_radius) * (i + 0.5) / n);
                    f.start.push_back(g.axis_point + w.a * (0.5 * g.length) +
                                      (w.e1 * std::cos(th) + w.e2 * std::sin(th)) * rad);
                    f.direction.push_back(w.a * static_cast<double>(side));
                }
            faces.push_back(std::move(f));
        }
    return faces;
}

}  // namespace

/// The packing is confined by the region's faces only while it is grown; once the run starts,
/// only meshes, domain walls, periodic images and gravity hold it. A face beyond which nothing
/// stands lets the packed particles (pressed together to the overlap tolerance) spread out and
/// leave the domain: a silently wrong start. A face counts as open when more than half of its
/// rays that gravity does not oppose (rays with an upward component are held by gravity) leave
/// the domain through an open boundary without meeting a mesh or a wall; so a small outlet in
/// a barrel or a hopper's open top does not make its region open, a missing barrel does.
void require_closed_region(const scene::InsertionSpec& spec, const RegionWalls& w, const domain::Box& box,
                           const std::vector<walls::TriangleGeometry>& tris, const Vec3& gravity) {
    for (const FaceRays& f : face_rays(w)) {
        int counted = 0, escaped = 0;
        for (std::size_t i = 0; i < f.start.size(); ++i) {
            if (dot(f.direction[i], gravity) < 0.0) continue;  // upward: gravity holds the packing
            ++counted;
            escaped += ray_escapes(f.start[i], f.direction[i], box, tris);
        }
        if (counted > 0 && 2 * escaped > counted)
            throw InputError(spec.region.where, "insertion.region",
                             "the [[insertion]] region of method = \"dense\" is not closed: nothing bounds its " +
                                 f.name + " (" + std::to_string(escaped) + " of " + std::to_string(counted) +
                                 " rays from inside the region through that face leave the domain through an open "
                                 "boundary without meeting a mesh or a wall); the region's faces confine the "
                                 "particles only while they are packed, so at the start of the run the packing "
                                 "would spread out and leave the domain",
                             "bound the region on that side by a mesh (a barrel, a closed box) or a domain wall "
                             "(domain.boundary = \"walls\" on that axis), make that axis periodic with the region "
                             "spanning the domain along it, or use method = \"random\"");
    }
}

}  // namespace screwdem::sim::detail
