#include "screwdem/walls/wall_output.hpp"

#include <algorithm>
#include <cmath>

#include "screwdem/core/constants.hpp"
#include "screwdem/walls/mesh_wall.hpp"

namespace screwdem::walls {

WallStressBins::WallStressBins(const MeshWall& mesh, const StressBinning& binning) : binning_(binning) {
    axis_ = normalized(binning_.axis_direction);
    Vec3 r = binning_.reference_direction - axis_ * dot(binning_.reference_direction, axis_);
    if (norm(r) < 1e-12)
        r = std::abs(axis_.x) < 0.9 ? Vec3{1, 0, 0} - axis_ * axis_.x : Vec3{0, 1, 0} - axis_ * axis_.y;
    e1_ = normalized(r);
    e2_ = cross(axis_, e1_);
    const std::size_t nb = static_cast<std::size_t>(binning_.axial_bins) * binning_.angular_bins;
    area_.assign(nb, 0.0);
    normal_sum_.assign(nb, 0.0);
    shear_sum_.assign(nb, 0.0);

    // Area per bin: subdivide each triangle into m^2 similar pieces (m chosen from the smallest
    // bin size at the triangle's radius) and bin each piece by its centroid.
    const double axial_size = (binning_.axial_max - binning_.axial_min) / binning_.axial_bins;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const TriangleGeometry& g = mesh.geometry()[t];
        const Vec3 centroid = g.a + (g.ab + g.ac) / 3.0;
        const Vec3 rc = centroid - binning_.axis_point;
        const double rho = norm(rc - axis_ * dot(rc, axis_));
        double bin_size = axial_size;
        if (binning_.angular_bins > 1 && rho > 0.0)
            bin_size = std::min(bin_size, 2.0 * pi * rho / binning_.angular_bins);
        const double longest = std::sqrt(std::max({g.ab2, g.ac2, norm2(g.ac - g.ab)}));
        const int m = std::clamp(static_cast<int>(std::ceil(4.0 * longest / bin_size)), 1, 64);
        const double piece = mesh.areas()[t] / (m * m);
        const Vec3 u = g.ab / m, v = g.ac / m;
        for (int i = 0; i < m; ++i)
            for (int j = 0; i + j < m; ++j) {
                const Vec3 base = g.a + u * i + v * j;
                const int b1 = bin_of(base + (u + v) / 3.0);  // upright piece
                if (b1 >= 0) area_[b1] += piece;
                if (i + j + 1 < m) {  // inverted piece with corners base+u, base+v, base+u+v
                    const int b2 = bin_of(base + (u + v) * (2.0 / 3.0));
                    if (b2 >= 0) area_[b2] += piece;
                }
            }
    }
}

int WallStressBins::bin_of(const Vec3& x) const {
    const Vec3 r = x - binning_.axis_point;
    const double s = dot(r, axis_);
    const double f = (s - binning_.axial_min) / (binning_.axial_max - binning_.axial_min);
    if (!(f >= 0.0 && f < 1.0)) return -1;
    const int ia = std::min(static_cast<int>(f * binning_.axial_bins), binning_.axial_bins - 1);
    double theta = std::atan2(dot(r, e2_), dot(r, e1_));
    if (theta < 0.0) theta += 2.0 * pi;
    const int it = std::min(static_cast<int>(theta / (2.0 * pi) * binning_.angular_bins), binning_.angular_bins - 1);
    return ia * binning_.angular_bins + it;
}

void WallStressBins::add(const Vec3& point, const Vec3& normal, const Vec3& force) {
    const int b = bin_of(point);
    if (b < 0) return;
    const double fn = dot(force, normal);
    normal_sum_[b] += fn;
    shear_sum_[b] += norm(force - normal * fn);
}

void WallStressBins::reset() {
    std::fill(normal_sum_.begin(), normal_sum_.end(), 0.0);
    std::fill(shear_sum_.begin(), shear_sum_.end(), 0.0);
    samples_ = 0;
}

void WallLoadSeries::record(double t, const WallLoads& loads) {
    time.push_back(t);
    force.push_back(loads.force);
    torque.push_back(loads.torque);
}

}  // namespace screwdem::walls
