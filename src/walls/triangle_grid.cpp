#include "screwdem/walls/triangle_grid.hpp"

#include <algorithm>
#include <cmath>

#include "screwdem/walls/mesh_wall.hpp"

namespace screwdem::walls {

void TriangleGrid::build(const MeshWall& mesh, double cell_size) {
    const Vec3 lo = mesh.box_lo(), hi = mesh.box_hi();
    const Vec3 extent = hi - lo;
    const double cap = std::max(4096.0, 16.0 * static_cast<double>(mesh.triangle_count()));
    double h = std::max(cell_size, 1e-12 * std::max({extent.x, extent.y, extent.z, 1e-300}));
    for (;;) {
        double cells = 1.0;
        for (int d = 0; d < 3; ++d) cells *= std::floor(extent[d] / h) + 1.0;
        if (cells <= cap) break;
        h *= 1.25;
    }
    cell = h;
    origin = lo;
    for (int d = 0; d < 3; ++d) n[d] = static_cast<int>(std::floor(extent[d] / h)) + 1;
    const std::size_t ncell = static_cast<std::size_t>(n[0]) * n[1] * n[2];

    // Two passes (count, fill) over the cells each triangle meets.
    const double reach2 = 0.75 * h * h;  // (h √3 / 2)^2, the half diagonal squared
    const auto& geo = mesh.geometry();
    std::vector<std::uint32_t> count(ncell + 1, 0);
    item.clear();
    for (int pass = 0; pass < 2; ++pass) {
        for (std::uint32_t t = 0; t < geo.size(); ++t) {
            const TriangleGeometry& g = geo[t];
            const Vec3 b = g.a + g.ab, c = g.a + g.ac;
            int lo_i[3], hi_i[3];
            for (int d = 0; d < 3; ++d) {
                const double mn = std::min({g.a[d], b[d], c[d]}), mx = std::max({g.a[d], b[d], c[d]});
                lo_i[d] = std::clamp(static_cast<int>(std::floor((mn - origin[d]) / h)), 0, n[d] - 1);
                hi_i[d] = std::clamp(static_cast<int>(std::floor((mx - origin[d]) / h)), 0, n[d] - 1);
            }
            for (int k = lo_i[2]; k <= hi_i[2]; ++k)
                for (int j = lo_i[1]; j <= hi_i[1]; ++j)
                    for (int i = lo_i[0]; i <= hi_i[0]; ++i) {
                        const Vec3 centre = origin + Vec3{(i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h};
                        if (norm2(closest_point(g, centre).point - centre) > reach2) continue;
                        const std::size_t cidx = index(i, j, k);
                        if (pass == 0) ++count[cidx + 1];
                        else item[count[cidx]++] = t;
                    }
        }
        if (pass == 0) {
            for (std::size_t m = 0; m < ncell; ++m) count[m + 1] += count[m];
            offset = count;
            item.resize(count[ncell]);
        }
    }
}

}  // namespace screwdem::walls
