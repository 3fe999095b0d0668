#pragma once
// Internal to the dense fill (dense_fill.cpp, dense_fill_closure.cpp): the region's confining
// faces and the packing of soft frictionless spheres that FIRE relaxes at a growing radius scale
// (the protocol: screwdem/sim/dense_fill.hpp). Not installed.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "screwdem/domain/box.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/walls/closest_point.hpp"

namespace screwdem::sim::detail {

/// Faces of the region that confine the particles. Along a periodic axis that the region spans
/// from face to face it has none: its images tile the axis.
struct RegionWalls {
    scene::Region g;
    std::array<bool, 3> open_axis{false, false, false};  ///< box region: no faces normal to axis k
    bool open_ends = false;                              ///< cylinder: no end faces
    Vec3 a, e1, e2;                                      ///< cylinder axis and a perpendicular basis
};

/// The confining faces of region `g` in `box`.
RegionWalls region_walls(const scene::Region& g, const domain::Box& box);

/// Axis-aligned bounds of a region [m].
void bounds_of(const scene::Region& g, Vec3& lo, Vec3& hi);

class TriangleBins;

/// Soft frictionless spheres of radii s a_i confined by the region and the triangles; particles
/// [0, fixed) are immobile obstacles. Harmonic overlap energy U = ½ Σ δ² (unit stiffness and
/// mass, so time is in units of sqrt(m/k)).
class Packing {
public:
    Packing(std::vector<Vec3> x, std::vector<double> a, std::size_t fixed, const domain::Box& box, RegionWalls walls,
            const std::vector<walls::TriangleGeometry>& tris, double a_max, double a_mean);
    ~Packing();
    Packing(const Packing&) = delete;
    Packing& operator=(const Packing&) = delete;

    /// Minimises U at scale s until the largest overlap ratio is below tol or `cap` iterations;
    /// returns the iterations used and sets `ratio` to the largest overlap ratio reached.
    std::uint64_t relax(double s, double tol, std::uint64_t cap, double& ratio);

    /// Largest overlap ratio at scale s, also computing the forces.
    double forces(double s);

    /// Centres of all spheres, obstacles first [m].
    const std::vector<Vec3>& positions() const { return x_; }

private:
    bool needs_build(double s) const;
    void build(double s);
    void build_pairs(double s);

    std::vector<Vec3> x_;
    std::vector<double> a_;
    std::size_t fixed_;
    const domain::Box& box_;
    RegionWalls walls_;
    const std::vector<walls::TriangleGeometry>& tris_;
    double skin_, a_max_;
    std::vector<Vec3> f_, v_, x_build_;
    double s_build_ = 0.0;
    std::vector<std::uint32_t> pair_offset_, pair_j_, tri_offset_, tri_id_;
    std::unique_ptr<TriangleBins> bins_;
};

/// Throws InputError naming the [[insertion]] region when one of its faces is open: more than
/// half of its rays that gravity does not oppose leave the domain through an open boundary
/// without meeting a mesh or a wall (dense_fill_closure.cpp).
void require_closed_region(const scene::InsertionSpec& spec, const RegionWalls& w, const domain::Box& box,
                           const std::vector<walls::TriangleGeometry>& tris, const Vec3& gravity);

}  // namespace screwdem::sim::detail
