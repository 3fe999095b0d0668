#include "screwdem/parallel/slab_decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace screwdem::parallel {

namespace {

/// c wrapped into [lo, hi) on a periodic axis, clamped into [lo, hi] otherwise.
double fold(const Slabs& s, double c) {
    if (s.periodic) {
        const double L = s.hi - s.lo;
        c -= L * std::floor((c - s.lo) / L);
        if (c >= s.hi) c = s.lo;  // rounding of the floor
        return c;
    }
    return std::clamp(c, s.lo, s.hi);
}

}  // namespace

int Slabs::owner(double c) const {
    const double x = fold(*this, c);
    // The last cut at or below x: slab r holds [cut[r], cut[r+1]); x = hi belongs to the last slab.
    const auto it = std::upper_bound(cut.begin() + 1, cut.end() - 1, x);
    return static_cast<int>(it - (cut.begin() + 1));
}

double Slabs::distance(double c, int r) const {
    const double x = fold(*this, c);
    const double a = cut[static_cast<std::size_t>(r)], b = cut[static_cast<std::size_t>(r) + 1];
    if (x >= a && x < b) return 0.0;
    double d = x < a ? a - x : x - b;
    if (x >= b && r + 1 == count() && !periodic) d = 0.0;  // x = hi on a closed axis: in the last slab
    if (periodic) {
        const double L = hi - lo;
        // Across the boundary: the slab's image one period away.
        const double across = x < a ? (x + L) - b : a - (x - L);
        d = std::min(d, std::max(across, 0.0));
    }
    return d;
}

Slabs equal_slabs(const domain::Box& box, int axis, int ranks) {
    if (ranks < 1) throw std::invalid_argument("equal_slabs: ranks must be >= 1");
    Slabs s;
    s.axis = axis;
    s.lo = box.lo[axis];
    s.hi = box.hi[axis];
    s.periodic = box.periodic(axis);
    s.cut.resize(static_cast<std::size_t>(ranks) + 1);
    for (int r = 0; r <= ranks; ++r) s.cut[static_cast<std::size_t>(r)] = s.lo + (s.hi - s.lo) * r / ranks;
    s.cut.back() = s.hi;
    return s;
}

Slabs balanced_slabs(const domain::Box& box, int axis, int ranks, std::span<const std::uint64_t> work) {
    Slabs s = equal_slabs(box, axis, ranks);
    std::uint64_t total = 0;
    for (const auto w : work) total += w;
    if (total == 0 || work.empty()) return s;
    const double width = (s.hi - s.lo) / static_cast<double>(work.size());
    std::size_t bin = 0;
    std::uint64_t before = 0;  // work in the bins below `bin`
    for (int r = 1; r < ranks; ++r) {
        const double target = static_cast<double>(total) * r / ranks;
        while (bin + 1 < work.size() && static_cast<double>(before + work[bin]) < target) before += work[bin++];
        const double in_bin = static_cast<double>(work[bin]);
        const double f = in_bin > 0 ? std::clamp((target - static_cast<double>(before)) / in_bin, 0.0, 1.0) : 0.0;
        s.cut[static_cast<std::size_t>(r)] = std::max(s.cut[static_cast<std::size_t>(r) - 1],
                                                      s.lo + width * (static_cast<double>(bin) + f));
    }
    return s;
}

int longest_axis(const domain::Box& box) {
    int a = 0;
    for (int k = 1; k < 3; ++k)
        if (box.length(k) > box.length(a)) a = k;
    return a;
}

std::size_t work_bin(const Slabs& s, double c, std::size_t bins) {
    const double x = fold(s, c);
    const double f = (x - s.lo) / (s.hi - s.lo);
    return std::min(bins - 1, static_cast<std::size_t>(std::max(0.0, f) * static_cast<double>(bins)));
}

double imbalance(std::span<const double> work_per_rank) {
    if (work_per_rank.empty()) return 1.0;
    double sum = 0.0, mx = 0.0;
    for (const double w : work_per_rank) {
        sum += w;
        mx = std::max(mx, w);
    }
    return sum > 0 ? mx * static_cast<double>(work_per_rank.size()) / sum : 1.0;
}

}  // namespace screwdem::parallel
