#pragma once
/// \file
/// Geometry of insertion regions shared by the fills (insertion.cpp, dense_fill.cpp): uniform
/// centres inside a region, sphere-in-region tests and a spatial hash for overlap tests. Internal
/// to the sim module.

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <unordered_map>
#include <vector>

#include "screwdem/core/constants.hpp"
#include "screwdem/domain/box.hpp"
#include "screwdem/scene/scene.hpp"

namespace screwdem::sim::detail {

/// Spatial hash of spheres for overlap tests during insertion.
class OverlapGrid {
public:
    explicit OverlapGrid(double cell) : cell_(cell) {}
    void add(const Vec3& x, double r) {
        items_.push_back({x, r});
        grid_[key(cell_of(x))].push_back(static_cast<std::uint32_t>(items_.size() - 1));
    }
    bool overlaps(const Vec3& x, double r, const domain::Box& box) const {
        const auto c = cell_of(x);
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    auto it = grid_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
                    if (it == grid_.end()) continue;
                    for (auto k : it->second) {
                        const double s = items_[k].r + r;
                        if (norm2(box.minimum_image(items_[k].x, x)) < s * s) return true;
                    }
                }
        return false;
    }

private:
    struct Item {
        Vec3 x;
        double r;
    };
    std::array<long, 3> cell_of(const Vec3& x) const {
        return {static_cast<long>(std::floor(x.x / cell_)), static_cast<long>(std::floor(x.y / cell_)),
                static_cast<long>(std::floor(x.z / cell_))};
    }
    static std::uint64_t key(const std::array<long, 3>& c) {
        return (static_cast<std::uint64_t>(c[0] & 0x1FFFFF) << 42) |
               (static_cast<std::uint64_t>(c[1] & 0x1FFFFF) << 21) | static_cast<std::uint64_t>(c[2] & 0x1FFFFF);
    }
    double cell_;
    std::vector<Item> items_;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
};

/// Orthonormal basis (e1, e2) perpendicular to unit vector a.
inline void perpendicular_basis(const Vec3& a, Vec3& e1, Vec3& e2) {
    const Vec3 t = std::abs(a.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    e1 = normalized(cross(a, t));
    e2 = cross(a, e1);
}

/// Uniform random centre such that the whole sphere of radius r lies inside the region.
inline bool sample_centre(const scene::Region& g, double r, std::mt19937_64& rng, Vec3& out) {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    if (g.kind == scene::Region::Kind::box) {
        for (int k = 0; k < 3; ++k) {
            const double a = g.lo[k] + r, b = g.hi[k] - r;
            if (a > b) return false;
            out[k] = a + (b - a) * u01(rng);
        }
        return true;
    }
    const double rin = g.inner_radius + r, rout = g.radius - r;
    if (rout < rin || g.length < 2 * r) return false;
    const Vec3 a = normalized(g.axis_dir);
    Vec3 e1, e2;
    perpendicular_basis(a, e1, e2);
    const double rad = std::sqrt(rin * rin + (rout * rout - rin * rin) * u01(rng));  // uniform in area
    const double th = 2 * pi * u01(rng);
    const double s = r + (g.length - 2 * r) * u01(rng);
    out = g.axis_point + a * s + e1 * (rad * std::cos(th)) + e2 * (rad * std::sin(th));
    return true;
}

/// Is a sphere of radius r at x fully inside the region?
inline bool sphere_inside(const scene::Region& g, const Vec3& x, double r) {
    if (g.kind == scene::Region::Kind::box) {
        for (int k = 0; k < 3; ++k)
            if (x[k] - r < g.lo[k] || x[k] + r > g.hi[k]) return false;
        return true;
    }
    const Vec3 a = normalized(g.axis_dir);
    const Vec3 d = x - g.axis_point;
    const double s = dot(d, a);
    const double rad = norm(d - a * s);
    return s >= r && s <= g.length - r && rad <= g.radius - r && rad >= g.inner_radius + r;
}

/// Sphere clear of the box's plane walls (non-periodic axes)?
inline bool inside_box(const domain::Box& box, const Vec3& x, double r) {
    for (int k = 0; k < 3; ++k)
        if (!box.periodic(k) && (x[k] - r < box.lo[k] || x[k] + r > box.hi[k])) return false;
    return true;
}

}  // namespace screwdem::sim::detail
