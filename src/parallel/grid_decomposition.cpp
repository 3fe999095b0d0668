#include "screwdem/parallel/grid_decomposition.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace screwdem::parallel {

double Grid::distance(const Vec3& x, int r) const {
    const std::array<int, 3> c = cell_of(r);
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
        const double d = axis[static_cast<std::size_t>(a)].distance(x[a], c[static_cast<std::size_t>(a)]);
        d2 += d * d;
    }
    return std::sqrt(d2);
}

std::array<int, 3> grid_dims(int ranks, const Vec3& extent, int only_axis) {
    if (ranks < 1) throw std::invalid_argument("grid_dims: ranks must be >= 1");
    std::array<int, 3> best{1, 1, 1};
    if (only_axis >= 0) {
        best[static_cast<std::size_t>(only_axis)] = ranks;
        return best;
    }
    const double area[3] = {extent.y * extent.z, extent.x * extent.z, extent.x * extent.y};
    double best_cost = std::numeric_limits<double>::infinity();
    for (int px = 1; px <= ranks; ++px) {
        if (ranks % px) continue;
        for (int py = 1; py <= ranks / px; ++py) {
            if ((ranks / px) % py) continue;
            const int pz = ranks / (px * py);
            const double cost = (px - 1) * area[0] + (py - 1) * area[1] + (pz - 1) * area[2];
            if (cost < best_cost * (1.0 - 1e-12)) {
                best_cost = cost;
                best = {px, py, pz};
            }
        }
    }
    return best;
}

Grid equal_grid(const domain::Box& box, const std::array<int, 3>& dims) {
    Grid g;
    for (int a = 0; a < 3; ++a)
        g.axis[static_cast<std::size_t>(a)] = equal_slabs(box, a, dims[static_cast<std::size_t>(a)]);
    return g;
}

Grid balanced_grid(const domain::Box& box, const std::array<int, 3>& dims,
                   const std::array<std::span<const std::uint64_t>, 3>& work) {
    Grid g;
    for (std::size_t a = 0; a < 3; ++a)
        g.axis[a] = dims[a] > 1 ? balanced_slabs(box, static_cast<int>(a), dims[a], work[a])
                                : equal_slabs(box, static_cast<int>(a), 1);
    return g;
}

}  // namespace screwdem::parallel
