#pragma once
/// \file
/// Helpers shared by the force-loop tests: a brute-force half neighbour list (every pair i < j
/// within R_i + R_j + skin, minimum image) and the OpenMP thread count.

#include <cstdint>

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

#include "screwdem/domain/box.hpp"
#include "screwdem/neighbour/neighbour_list.hpp"
#include "screwdem/particles/particle_store.hpp"

namespace screwdem::contact::test {

inline neighbour::NeighbourList brute_force_half_list(const particles::ParticleStore& store, const domain::Box& box,
                                                      double skin) {
    neighbour::NeighbourList list;
    list.offset.assign(1, 0);
    const std::size_t n = store.size();
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < n; ++j) {
            const Vec3 d = box.minimum_image(store.position[i], store.position[j]);
            if (norm(d) < store.radius[i] + store.radius[j] + skin)
                list.partner.push_back(static_cast<std::uint32_t>(j));
        }
        list.offset.push_back(static_cast<std::uint32_t>(list.partner.size()));
    }
    return list;
}

inline void set_threads(int t) {
#ifdef SCREWDEM_HAVE_OPENMP
    omp_set_num_threads(t);
#else
    (void)t;
#endif
}

}  // namespace screwdem::contact::test
