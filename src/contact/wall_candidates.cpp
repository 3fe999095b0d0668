#include "screwdem/contact/wall_forces.hpp"

namespace screwdem::contact {

std::vector<std::uint32_t> wall_candidates(const particles::ParticleStore& store, const domain::Box& box,
                                           double reach) {
    std::vector<std::uint32_t> out;
    const std::size_t n = store.size();
    for (std::size_t i = 0; i < n; ++i) {
        const double r = store.radius[i] + reach;
        const Vec3& x = store.position[i];
        bool near = false;
        for (int a = 0; a < 3 && !near; ++a)
            if (box.boundary[a] == domain::Boundary::walls)
                near = x[a] - box.lo[a] < r || box.hi[a] - x[a] < r;
        if (near) out.push_back(static_cast<std::uint32_t>(i));
    }
    return out;
}

void zero_far_wall_history(WallHistory& history, const std::vector<std::uint32_t>& candidates, std::size_t n) {
    auto zero = [&](std::vector<Vec3>& h) {
        if (h.empty()) return;
        std::size_t c = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (c < candidates.size() && candidates[c] == i) {
                ++c;
                continue;
            }
            for (std::size_t q = 0; q < WallHistory::faces; ++q) h[WallHistory::faces * i + q] = Vec3{};
        }
    };
    zero(history.tangential);
    zero(history.rolling);
}

}  // namespace screwdem::contact
