#include "screwdem/walls/mesh_wall.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

#include "screwdem/core/constants.hpp"

namespace screwdem::walls {

bool WallMotion::is_fixed() const {
    const bool rotates = angular_velocity != 0.0 || static_cast<bool>(angular_velocity_of_time);
    return !rotates && norm2(velocity) == 0.0;
}

namespace {

struct UnionFind {
    std::vector<std::uint32_t> parent;
    explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    std::uint32_t find(std::uint32_t i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
    }
    void unite(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
};

}  // namespace

MeshWall::MeshWall(const TriangleMesh& mesh, std::uint32_t material, WallMotion motion, const MeshWallOptions& options)
    : name_(mesh.name), material_(material), motion_(std::move(motion)) {
    if (norm2(motion_.axis_direction) > 0.0) axis_ = normalized(motion_.axis_direction);
    weld(mesh, options.weld_tolerance);

    // Precompute Ericson data; drop degenerate triangles (their normal is undefined). The test is
    // per triangle: relative to the largest triangle, one far stray triangle once made a whole
    // floor "degenerate" (every bead fell through).
    std::vector<std::array<std::uint32_t, 3>> kept;
    kept.reserve(triangles_.size());
    for (const auto& t : triangles_) {
        const Vec3 &a = vertices_[t[0]], &b = vertices_[t[1]], &c = vertices_[t[2]];
        const double twice_area = norm(cross(b - a, c - a));
        const double longest2 = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
        if (!(0.5 * twice_area > degenerate_area_ratio * longest2) || t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
            ++dropped_;
            continue;
        }
        kept.push_back(t);
        geometry_.push_back(make_triangle_geometry(a, b, c));
        area_.push_back(0.5 * twice_area);
    }
    triangles_.swap(kept);

    box_lo_ = box_hi_ = vertices_.empty() ? Vec3{} : vertices_[0];
    for (const Vec3& v : vertices_) {
        for (int d = 0; d < 3; ++d) {
            box_lo_[d] = std::min(box_lo_[d], v[d]);
            box_hi_[d] = std::max(box_hi_[d], v[d]);
        }
        const Vec3 r = v - motion_.axis_point;
        max_axis_distance_ = std::max(max_axis_distance_, norm(r - axis_ * dot(axis_, r)));
    }
    build_adjacency(options);

    pose_.pivot = motion_.axis_point;
    time_ = std::min(0.0, motion_.start_time);
    move_to(time_);
    mark_build();
}

void MeshWall::weld(const TriangleMesh& mesh, double tolerance) {
    // Sort vertices lexicographically and merge runs closer than tol (STL files repeat every
    // vertex per triangle; the incidence tests of the narrow phase need shared indices).
    const std::size_t n = mesh.vertices.size();
    Vec3 lo, hi;
    if (n > 0) lo = hi = mesh.vertices[0];
    for (const Vec3& v : mesh.vertices)
        for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], v[d]), hi[d] = std::max(hi[d], v[d]);
    const double tol = tolerance * norm(hi - lo);
    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](std::uint32_t i, std::uint32_t j) {
        const Vec3 &a = mesh.vertices[i], &b = mesh.vertices[j];
        return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    });
    std::vector<std::uint32_t> map(n, UINT32_MAX);
    for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t i = order[k];
        if (map[i] != UINT32_MAX) continue;
        map[i] = static_cast<std::uint32_t>(vertices_.size());
        const Vec3& p = mesh.vertices[i];
        for (std::size_t m = k + 1; m < n && mesh.vertices[order[m]].x - p.x <= tol; ++m)
            if (map[order[m]] == UINT32_MAX && norm(mesh.vertices[order[m]] - p) <= tol) map[order[m]] = map[i];
        vertices_.push_back(p);
    }
    triangles_.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) triangles_.push_back({map.at(t[0]), map.at(t[1]), map.at(t[2])});
}

void MeshWall::build_adjacency(const MeshWallOptions& options) {
    const std::size_t nt = triangles_.size();
    neighbour_.assign(nt, {-1, -1, -1});
    edge_kind_.assign(nt, {EdgeKind::boundary, EdgeKind::boundary, EdgeKind::boundary});

    // Half-edges sorted by their undirected key group the triangles sharing each edge.
    struct HalfEdge {
        std::uint32_t lo, hi, tri;
        int k;
    };
    std::vector<HalfEdge> half;
    half.reserve(3 * nt);
    for (std::uint32_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t u = triangles_[t][k], w = triangles_[t][(k + 1) % 3];
            half.push_back({std::min(u, w), std::max(u, w), t, k});
        }
    std::sort(half.begin(), half.end(), [](const HalfEdge& a, const HalfEdge& b) {
        return std::tie(a.lo, a.hi, a.tri) < std::tie(b.lo, b.hi, b.tri);
    });
    UnionFind patches(nt);
    const double cos_patch = std::cos(options.patch_angle);
    for (std::size_t s = 0; s < half.size();) {
        std::size_t e = s;
        while (e < half.size() && half[e].lo == half[s].lo && half[e].hi == half[s].hi) ++e;
        if (e - s > 2) {
            for (std::size_t m = s; m < e; ++m) edge_kind_[half[m].tri][half[m].k] = EdgeKind::non_manifold;
        } else if (e - s == 2) {
            const HalfEdge &A = half[s], &B = half[s + 1];
            const auto& ta = triangles_[A.tri];
            const auto& tb = triangles_[B.tri];
            // Consistent winding traverses the shared edge in opposite directions.
            const bool consistent = ta[A.k] == tb[(B.k + 1) % 3];
            if (!consistent) ++inconsistent_edges_;
            const Vec3 na = geometry_[A.tri].normal;
            const Vec3 nb = consistent ? geometry_[B.tri].normal : -geometry_[B.tri].normal;
            const double c = std::clamp(dot(na, nb), -1.0, 1.0);
            // Dihedral bend from the normals; sign from the side of A's plane holding B's far vertex.
            const double bend = std::acos(c);
            const Vec3 far_b = vertices_[tb[(B.k + 2) % 3]];
            const Vec3 on_edge = vertices_[ta[A.k]];
            EdgeKind kind = EdgeKind::flat;
            if (bend >= options.flat_angle)
                kind = dot(na, far_b - on_edge) < 0.0 ? EdgeKind::convex : EdgeKind::concave;
            edge_kind_[A.tri][A.k] = edge_kind_[B.tri][B.k] = kind;
            neighbour_[A.tri][A.k] = static_cast<std::int32_t>(B.tri);
            neighbour_[B.tri][B.k] = static_cast<std::int32_t>(A.tri);
            if (c >= cos_patch) patches.unite(A.tri, B.tri);
        }
        s = e;
    }
    patch_.resize(nt);
    std::vector<std::uint32_t> label(nt, UINT32_MAX);
    for (std::uint32_t t = 0; t < nt; ++t) {
        const std::uint32_t r = patches.find(t);
        if (label[r] == UINT32_MAX) label[r] = patch_count_++;
        patch_[t] = label[r];
    }

    vertex_offset_.assign(vertices_.size() + 1, 0);
    for (const auto& t : triangles_)
        for (std::uint32_t v : t) ++vertex_offset_[v + 1];
    std::partial_sum(vertex_offset_.begin(), vertex_offset_.end(), vertex_offset_.begin());
    vertex_triangle_.resize(vertex_offset_.back());
    std::vector<std::uint32_t> fill(vertex_offset_.begin(), vertex_offset_.end() - 1);
    for (std::uint32_t t = 0; t < nt; ++t)
        for (std::uint32_t v : triangles_[t]) vertex_triangle_[fill[v]++] = t;
}

std::vector<std::uint32_t> MeshWall::vertex_triangles(std::uint32_t v) const {
    return {vertex_triangle_.begin() + vertex_offset_[v], vertex_triangle_.begin() + vertex_offset_[v + 1]};
}

void MeshWall::move_to(double t) {
    const double t0 = motion_.start_time;
    const double a = std::max(time_, t0), b = std::max(t, t0);
    if (motion_.angular_velocity_of_time) {
        // Simpson's rule for θ = ∫ ω dt over the step (exact for ω polynomial of degree <= 3).
        const auto& w = motion_.angular_velocity_of_time;
        if (b != a) angle_ += (b - a) / 6.0 * (w(a) + 4.0 * w(0.5 * (a + b)) + w(b));
        omega_now_ = t >= t0 ? w(t) : 0.0;
    } else if (motion_.spin_up_time > 0.0) {
        // ω(τ) = Ω τ / T for τ = t - t0 < T, then Ω:  θ(τ) = Ω τ² / (2T), then Ω (τ - T/2).
        const double T = motion_.spin_up_time, tau = b - t0, W = motion_.angular_velocity;
        angle_ = tau < T ? W * tau * tau / (2.0 * T) : W * (tau - 0.5 * T);
        omega_now_ = t >= t0 ? W * std::min(1.0, tau / T) : 0.0;
    } else {
        angle_ = motion_.angular_velocity * (b - t0);
        omega_now_ = t >= t0 ? motion_.angular_velocity : 0.0;
    }
    moving_now_ = t >= t0;
    time_ = t;
    pose_.rotation = rotation_about(axis_, angle_);
    pose_.shift = motion_.velocity * (b - t0);
}

void MeshWall::mark_build() {
    build_angle_ = angle_;
    build_shift_ = pose_.shift;
}

double MeshWall::max_displacement_since_build() const {
    // A point at distance ρ from the axis turned by Δθ moves along the chord 2 ρ sin(Δθ/2).
    const double turn = std::min(std::abs(angle_ - build_angle_), pi);
    return 2.0 * max_axis_distance_ * std::sin(0.5 * turn) + norm(pose_.shift - build_shift_);
}

}  // namespace screwdem::walls
