// The rebuild criterion of the Verlet list: the two largest displacements since the build (or
// the two largest excesses over the per-particle allowances), against the skin.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "screwdem/core/parallel_thresholds.hpp"
#include "screwdem/neighbour/verlet_neighbours.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::neighbour {

namespace {

/// Keeps the two largest values seen, first ≥ second (a value equal to neither moves nothing).
inline void keep_top_two(double v, double& first, double& second) {
    if (v > second) {
        if (v > first) {
            second = first;
            first = v;
        } else {
            second = v;
        }
    }
}

}  // namespace

VerletNeighbours::Top VerletNeighbours::excesses(const particles::ParticleStore& store) const {
    const DisplacementBound d = displacements(store);
    const double half = 0.5 * skin_;
    if (movers_.empty()) return {d.largest - half, d.second - half, d.largest};
    // Per-particle allowances: e_i = δ_i - a_i (NaN: infinite, a rebuild).
    const std::size_t n = std::min(store.size(), reference_position_.size());
    double e1 = -std::numeric_limits<double>::infinity(), e2 = e1;
    for (std::size_t s = 0; s < n; ++s) {
        const Vec3 x = box_.minimum_image(store.position[s], reference_position_[s]);
        double e = std::sqrt(x.x * x.x + x.y * x.y + x.z * x.z) - allowance_[s];
        if (!(e == e)) e = std::numeric_limits<double>::infinity();
        keep_top_two(e, e1, e2);
    }
    if (n < 2) e2 = -half;
    return {e1, e2, d.largest};
}

bool VerletNeighbours::needs_rebuild(const particles::ParticleStore& store, double wall_displacement) const {
    if (!built_ || store.size() != reference_position_.size()) return true;
    const Top t = excesses(store);
    if (t.e1 + std::max(t.e2, wall_displacement - 0.5 * skin_) > 0.0) return true;
    return track_wall_margin_ && t.d1 > skin_;
}

DisplacementBound VerletNeighbours::displacements(const particles::ParticleStore& store) const {
    const std::size_t n = std::min(store.size(), reference_position_.size());
    double L[3], half[3];
    for (int a = 0; a < 3; ++a) {
        L[a] = box_.length(a);
        // Non-periodic axes never wrap; positions wrapped by the integrator jump by exactly ±L.
        half[a] = box_.periodic(a) ? 0.5 * L[a] : std::numeric_limits<double>::infinity();
    }
    const auto image = [](double d, double length, double h) {
        if (d > h) return d - length;
        if (d < -h) return d + length;
        return d;
    };
    const Vec3* x = store.position.data();
    const Vec3* x0 = reference_position_.data();
    // The two largest squared displacements of [b, e); NaN makes both infinite (rebuild, then the
    // health check names the particle).
    const auto top_two = [&](std::size_t b, std::size_t e) {
        double m1 = 0.0, m2 = 0.0;
        bool finite = true;
        for (std::size_t s = b; s < e; ++s) {
            const double dx = image(x[s].x - x0[s].x, L[0], half[0]);
            const double dy = image(x[s].y - x0[s].y, L[1], half[1]);
            const double dz = image(x[s].z - x0[s].z, L[2], half[2]);
            const double d2 = dx * dx + dy * dy + dz * dz;
            finite &= d2 == d2;
            keep_top_two(d2, m1, m2);
        }
        if (!finite) m1 = m2 = std::numeric_limits<double>::infinity();
        return std::array<double, 2>{m1, m2};
    };
    std::array<double, 2> m{0.0, 0.0};
#ifdef SCREWDEM_HAVE_OPENMP
    const int threads = n >= core::parallel_min_integration_particles ? omp_get_max_threads() : 1;
    if (threads > 1) {
        std::vector<std::array<double, 2>> part(threads, {0.0, 0.0});
#pragma omp parallel num_threads(threads)
        {
            const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
            const std::size_t me = static_cast<std::size_t>(omp_get_thread_num());
            part[me] = top_two(n * me / nt, n * (me + 1) / nt);
        }
        // Merging maxima does not depend on the order: the result is the same for any thread count.
        for (const auto& p : part)
            for (double d2 : p) keep_top_two(d2, m[0], m[1]);
        return {std::sqrt(m[0]), std::sqrt(m[1])};
    }
#endif
    m = top_two(0, n);
    return {std::sqrt(m[0]), std::sqrt(m[1])};
}

}  // namespace screwdem::neighbour
