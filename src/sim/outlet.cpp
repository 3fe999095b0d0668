#include "screwdem/sim/outlet.hpp"

#include "screwdem/core/parallel_thresholds.hpp"

namespace screwdem::sim {

bool Remover::active(const domain::Box& box) const {
    if (!outlets_.empty()) return true;
    for (int k = 0; k < 3; ++k)
        if (box.boundary[k] == domain::Boundary::open) return true;
    return false;
}

std::size_t Remover::apply(particles::ParticleStore& store, const domain::Box& box, double time) {
    if (removed_mass_.size() != outlets_.size()) removed_mass_.assign(outlets_.size(), 0.0);
    // Where each particle is (an outlet, lost through an open face, or neither): one independent
    // test per slot, every step, so it runs in parallel. The removals below then walk the slots
    // backwards as a single serial pass would (swap_remove only moves particles already checked
    // and kept, so the particle tested at slot s is always the one that was there), so the slots
    // and the records are the same with any thread count.
    constexpr std::uint32_t stays = lost_outlet - 1;
    const std::size_t n = store.size();
    where_.resize(n);
    // Each cylinder's unit axis once per call instead of once per particle (Region::contains).
    axis_.resize(outlets_.size());
    for (std::size_t k = 0; k < outlets_.size(); ++k) axis_[k] = normalized(outlets_[k].region.axis_dir);
    const auto test = [&](std::size_t s) {
        const Vec3& x = store.position[s];
        for (std::uint32_t k = 0; k < outlets_.size(); ++k)
            if (outlets_[k].region.contains_along(x, axis_[k])) return k;
        return box.contains(x) ? stays : lost_outlet;
    };
#ifdef SCREWDEM_HAVE_OPENMP
    // Below ~1000 particles the test takes a few microseconds: less than a fork/join.
#pragma omp parallel for schedule(static) if (n >= core::parallel_min_outlet_particles)
#endif
    for (std::size_t s = 0; s < n; ++s) where_[s] = test(s);
    std::size_t n_removed = 0;
    for (std::size_t s = n; s-- > 0;) {
        const std::uint32_t which = where_[s];
        if (which == stays) continue;
        pending_.push_back(
            {time, store.id[s], store.mass[s], store.radius[s], store.position[s], store.velocity[s], which});
        if (which == lost_outlet) ++lost_;
        else removed_mass_[which] += store.mass[s];
        ++removed_;
        store.swap_remove(s);
        ++n_removed;
    }
    return n_removed;
}

std::vector<RemovedParticle> Remover::take_new_records() {
    std::vector<RemovedParticle> out;
    out.swap(pending_);
    return out;
}

}  // namespace screwdem::sim
