#include "screwdem/contact/wall_forces.hpp"

#include <algorithm>

namespace screwdem::contact {

std::vector<std::uint32_t> wall_candidates(const particles::ParticleStore& store, const domain::Box& box, double reach) {
    std::vector<std::uint32_t> out;
    const std::size_t n = store.size();
    for (std::size_t i = 0; i < n; ++i) {
        const double r = store.radius[i] + reach;
        const Vec3& x = store.position[i];
        bool near = false;
        for (int a = 0; a < 3 && !near; ++a)
            if (box.boundary[a] == domain::Boundary::walls) near = x[a] - box.lo[a] < r || box.hi[a] - x[a] < r;
        if (near) out.push_back(static_cast<std::uint32_t>(i));
    }
    return out;
}

void zero_far_wall_history(WallHistory& history, const std::vector<std::uint32_t>& candidates, std::size_t n) {
    // Blocks of particles in parallel (each finds its first candidate by bisection): this runs at
    // every rebuild, and alone on the main thread it left the other thread waiting.
    auto zero = [&](std::vector<Vec3>& h) {
        if (h.empty()) return;
        const std::int64_t blocks = static_cast<std::int64_t>((n + 4095) / 4096);
#pragma omp parallel for schedule(static) if (blocks > 1)
        for (std::int64_t b = 0; b < blocks; ++b) {
            const std::size_t lo = static_cast<std::size_t>(b) * 4096, hi = std::min(n, lo + 4096);
            auto c = std::lower_bound(candidates.begin(), candidates.end(), static_cast<std::uint32_t>(lo));
            for (std::size_t i = lo; i < hi; ++i) {
                if (c != candidates.end() && *c == i) {
                    ++c;
                    continue;
                }
                for (std::size_t q = 0; q < box_faces; ++q) h[box_faces * i + q] = Vec3{};
            }
        }
    };
    zero(history.tangential);
    zero(history.rolling);
}

}  // namespace screwdem::contact
