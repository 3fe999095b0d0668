#include "screwdem/neighbour/cell_grid.hpp"

#include <algorithm>
#include <cmath>

namespace screwdem::neighbour {

CellGrid::CellGrid(const domain::Box& box, double range, int reach, std::size_t max_cells)
    : reach_(std::clamp(reach, 1, max_reach)) {
    const double min_cell_size = range / reach_;
    for (int a = 0; a < 3; ++a) {
        lo_[a] = box.lo[a];
        length_[a] = box.length(a);
        inverse_length_[a] = 1.0 / length_[a];
        periodic_[a] = box.periodic(a);
        const double cells = std::floor(length_[a] / min_cell_size);
        // Clamp in double first: a huge box must not overflow the int conversion.
        n_[a] = static_cast<int>(std::clamp(cells, 1.0, 1.0e6));
    }
    // Enlarge cells uniformly until the grid fits the memory bound; a coarser grid stays correct.
    while (size() > max_cells) {
        const double f = std::cbrt(static_cast<double>(size()) / static_cast<double>(max_cells));
        for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>(std::floor(n_[a] / std::max(f, 1.01))));
    }
    for (int a = 0; a < 3; ++a) {
        h_[a] = length_[a] / n_[a];
        inverse_h_[a] = 1.0 / h_[a];
        const int width = 2 * reach_ + 1;
        neighbours_[a].assign(static_cast<std::size_t>(width) * n_[a], AxisNeighbour{});
        for (int c = 0; c < n_[a]; ++c)
            for (int o = -reach_; o <= reach_; ++o) {
                int cn = c + o;
                double shift = 0.0;
                if (periodic_[a]) {
                    // Images below lo sit at x - L, above hi at x + L. With few cells several
                    // offsets reach the same cell through different images: each image is a
                    // different cell of the infinite lattice and is scanned once.
                    while (cn < 0) {
                        cn += n_[a];
                        shift -= length_[a];
                    }
                    while (cn >= n_[a]) {
                        cn -= n_[a];
                        shift += length_[a];
                    }
                } else if (cn < 0 || cn >= n_[a]) {
                    continue;
                }
                neighbours_[a][static_cast<std::size_t>(width * c + o + reach_)] = {cn, shift};
            }
    }
    // Merge the x-stencil into contiguous runs: cells cx-reach..cx+reach are consecutive in the
    // sorted particle order, so one loop covers them instead of 2 reach + 1.
    x_segments_.assign(static_cast<std::size_t>(n_[0]), CellSegments{});
    for (int cx = 0; cx < n_[0]; ++cx) {
        CellSegments& s = x_segments_[cx];
        for (int o = -reach_; o <= reach_; ++o) {
            const AxisNeighbour& nb = neighbour(0, cx, o);
            if (nb.cell < 0) continue;
            const auto c = static_cast<std::uint32_t>(nb.cell);
            if (s.count > 0 && s.segment[s.count - 1].end == c && s.segment[s.count - 1].shift == nb.shift)
                ++s.segment[s.count - 1].end;
            else s.segment[s.count++] = {c, c + 1, nb.shift};
        }
    }
}

void CellGrid::sort(std::span<const Vec3> positions, std::vector<std::uint32_t>& cell_of,
                    std::vector<std::uint32_t>& cell_start, std::vector<std::uint32_t>& order) const {
    const std::size_t n = positions.size();
    cell_of.resize(n);
    cell_start.assign(size() + 1, 0);
    for (std::size_t s = 0; s < n; ++s) {
        const std::uint32_t c = index_of(wrap(positions[s]));
        cell_of[s] = c;
        ++cell_start[c + 1];
    }
    for (std::size_t c = 0; c < size(); ++c) cell_start[c + 1] += cell_start[c];
    order.resize(n);
    // Scatter with a moving cursor per cell; cell_start is restored afterwards by shifting back.
    for (std::size_t s = 0; s < n; ++s) order[cell_start[cell_of[s]]++] = static_cast<std::uint32_t>(s);
    for (std::size_t c = size(); c > 0; --c) cell_start[c] = cell_start[c - 1];
    cell_start[0] = 0;
}

}  // namespace screwdem::neighbour
