#include "screwdem/sim/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "region_geometry.hpp"

namespace screwdem::sim {

using scene::SizeDistribution;

SizeSampler::SizeSampler(const SizeDistribution& d) : d_(d) {
    switch (d.kind) {
        case SizeDistribution::Kind::monodisperse: max_ = d.radius; break;
        case SizeDistribution::Kind::bidisperse: max_ = std::max(d.radius, d.radius2); break;
        case SizeDistribution::Kind::uniform: max_ = d.max_radius; break;
        case SizeDistribution::Kind::normal:
        case SizeDistribution::Kind::lognormal:
            // Unbounded laws must be truncated: the scene requires max_radius for them.
            max_ = d.max_radius;
            break;
    }
}

double SizeSampler::mean_radius() const {
    switch (d_.kind) {
        case SizeDistribution::Kind::monodisperse: return d_.radius;
        case SizeDistribution::Kind::bidisperse: return (1 - d_.fraction2) * d_.radius + d_.fraction2 * d_.radius2;
        case SizeDistribution::Kind::uniform: return 0.5 * (d_.min_radius + d_.max_radius);
        case SizeDistribution::Kind::normal: return d_.mean_radius;
        case SizeDistribution::Kind::lognormal: return d_.mean_radius * std::exp(0.5 * d_.sigma * d_.sigma);
    }
    return d_.radius;
}

double SizeSampler::sample(std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    switch (d_.kind) {
        case SizeDistribution::Kind::monodisperse: return d_.radius;
        case SizeDistribution::Kind::bidisperse: return u01(rng) < d_.fraction2 ? d_.radius2 : d_.radius;
        case SizeDistribution::Kind::uniform: return d_.min_radius + (d_.max_radius - d_.min_radius) * u01(rng);
        case SizeDistribution::Kind::normal: {
            std::normal_distribution<double> n(d_.mean_radius, d_.sigma);
            for (;;) {  // rejection = exact truncation to [min, max]
                const double r = n(rng);
                if (r >= d_.min_radius && r <= d_.max_radius && r > 0) return r;
            }
        }
        case SizeDistribution::Kind::lognormal: {
            std::lognormal_distribution<double> n(std::log(d_.mean_radius), d_.sigma);
            for (;;) {
                const double r = n(rng);
                if (r >= d_.min_radius && r <= d_.max_radius) return r;
            }
        }
    }
    return d_.radius;
}

namespace {

using detail::inside_box;
using detail::OverlapGrid;
using detail::sample_centre;
using detail::sphere_inside;

OverlapGrid grid_of_existing(const particles::ParticleStore& store, double cell) {
    OverlapGrid grid(cell);
    for (std::size_t i = 0; i < store.size(); ++i) grid.add(store.position[i], store.radius[i]);
    return grid;
}

double largest_radius(const particles::ParticleStore& store, double r) {
    for (double q : store.radius) r = std::max(r, q);
    return r;
}

}  // namespace

InsertionReport fill_region(particles::ParticleStore& store, const scene::InsertionSpec& spec,
                            std::uint32_t material_index, double density, const domain::Box& box,
                            const ClearancePredicate& clear, std::uint64_t& next_id, std::mt19937_64& rng) {
    const SizeSampler sizes(spec.size);
    const double rmax = sizes.max_radius();
    OverlapGrid grid = grid_of_existing(store, 2.0 * largest_radius(store, rmax));
    const double target_volume = spec.volume_fraction * spec.region.volume();
    const std::uint64_t target_count = spec.count;
    InsertionReport rep;
    auto done = [&] {
        if (target_count > 0) return rep.inserted >= target_count;
        const double rm = sizes.mean_radius();
        return rep.inserted_volume + 0.5 * 4.0 / 3.0 * pi * rm * rm * rm >= target_volume;
    };
    auto place = [&](const Vec3& x, double r) {
        store.add(next_id++, x, spec.velocity, {}, r, density, material_index);
        grid.add(x, r);
        ++rep.inserted;
        rep.inserted_volume += 4.0 / 3.0 * pi * r * r * r;
    };

    if (spec.method == scene::InsertionSpec::Method::random) {
        const std::uint64_t expected = target_count > 0
                                           ? target_count
                                           : static_cast<std::uint64_t>(
                                                 target_volume / (4.0 / 3.0 * pi * std::pow(sizes.mean_radius(), 3))) +
                                                 1;
        const std::uint64_t max_attempts = 10000 + 1000 * expected;
        double r = sizes.sample(rng);
        while (!done() && rep.attempts < max_attempts) {
            ++rep.attempts;
            Vec3 x;
            if (!sample_centre(spec.region, r, rng, x)) break;
            x = box.wrap(x);
            if (!inside_box(box, x, r) || grid.overlaps(x, r, box) || (clear && !clear(x, r))) continue;
            place(x, r);
            r = sizes.sample(rng);
        }
    } else {
        // Simple-cubic lattice with spacing 2 r_max (1 + 5 %), each site jittered by up to the gap.
        const double spacing = 2.0 * rmax * 1.05;
        const double jitter = 0.45 * (spacing - 2.0 * rmax);
        std::uniform_real_distribution<double> uj(-jitter, jitter);
        Vec3 lo, hi;
        if (spec.region.kind == scene::Region::Kind::box) {
            lo = spec.region.lo;
            hi = spec.region.hi;
        } else {
            const Vec3 a = normalized(spec.region.axis_dir);
            const Vec3 p0 = spec.region.axis_point, p1 = p0 + a * spec.region.length;
            for (int k = 0; k < 3; ++k) {
                const double ext = spec.region.radius * std::sqrt(std::max(0.0, 1 - a[k] * a[k]));
                lo[k] = std::min(p0[k], p1[k]) - ext;
                hi[k] = std::max(p0[k], p1[k]) + ext;
            }
        }
        const long nx = static_cast<long>((hi.x - lo.x) / spacing), ny = static_cast<long>((hi.y - lo.y) / spacing),
                   nz = static_cast<long>((hi.z - lo.z) / spacing);
        for (long k = 0; k < nz && !done(); ++k)  // bottom-up along z so a bed settles evenly
            for (long j = 0; j < ny && !done(); ++j)
                for (long i = 0; i < nx && !done(); ++i) {
                    ++rep.attempts;
                    const double r = sizes.sample(rng);
                    Vec3 x = lo + Vec3{(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing};
                    x += Vec3{uj(rng), uj(rng), uj(rng)};
                    if (!sphere_inside(spec.region, x, r)) continue;
                    x = box.wrap(x);
                    if (!inside_box(box, x, r) || grid.overlaps(x, r, box) || (clear && !clear(x, r))) continue;
                    place(x, r);
                }
    }
    if (!done()) {
        const double phi = rep.inserted_volume / spec.region.volume();
        throw InputError(spec.where, "insertion",
                         "could not fit the requested particles: placed " + std::to_string(rep.inserted) +
                             " (solid fraction " + std::to_string(phi) + " of the region) after " +
                             std::to_string(rep.attempts) + " attempts",
                         "lower 'count' or 'volume_fraction', enlarge the region, or use method = \"lattice\" "
                         "(random sequential addition jams near a solid fraction of 0.38)");
    }
    return rep;
}

std::uint64_t clear_trial_positions(const scene::InsertionSpec& spec, const domain::Box& box,
                                    const ClearancePredicate& clear, std::uint64_t trials) {
    std::mt19937_64 rng(spec.seed ^ 0x9e3779b97f4a7c15ULL);  // its own generator: the run's stays untouched
    const SizeSampler sizes(spec.size);
    const double r = sizes.max_radius();
    std::uint64_t ok = 0;
    for (std::uint64_t k = 0; k < trials; ++k) {
        Vec3 x;
        if (!sample_centre(spec.region, r, rng, x)) break;
        x = box.wrap(x);
        if (inside_box(box, x, r) && (!clear || clear(x, r))) ++ok;
    }
    return ok;
}

RateInserter::RateInserter(const scene::InsertionSpec& spec, std::uint32_t material_index, double density)
    : spec_(spec), material_(material_index), density_(density), sizes_(spec.size) {}

std::uint64_t RateInserter::step(particles::ParticleStore& store, double t, const domain::Box& box,
                                 const ClearancePredicate& clear, std::uint64_t& next_id, std::mt19937_64& rng) {
    if (last_time_ < 0) last_time_ = t;
    const double t0 = std::max(last_time_, spec_.start_time), t1 = std::min(t, spec_.end_time);
    const bool level_control = spec_.level_mass > 0.0;
    double level = 0.0;
    if (level_control) {
        // Serial sum in storage order: the same state gives the same decision on any thread count.
        for (std::size_t i = 0; i < store.size(); ++i)
            if (spec_.level_region.contains(store.position[i])) level += store.mass[i];
        level_ = level;
        if (level >= spec_.level_mass) {
            // Full: nothing is owed (a real refill valve is simply closed), so no burst follows.
            owed_mass_ = 0.0;
            last_time_ = t;
            return 0;
        }
    }
    if (t1 > t0) owed_mass_ += spec_.mass_rate * (t1 - t0);
    last_time_ = t;
    if (pending_radius_ <= 0) pending_radius_ = sizes_.sample(rng);
    if (owed_mass_ < particles::sphere_mass(pending_radius_, density_)) return 0;

    OverlapGrid grid(2.0 * largest_radius(store, sizes_.max_radius()));
    for (std::size_t i = 0; i < store.size(); ++i) grid.add(store.position[i], store.radius[i]);
    std::uint64_t inserted = 0;
    int failures = 0;
    while (failures < 200) {
        const double m = particles::sphere_mass(pending_radius_, density_);
        if (owed_mass_ < m) break;
        if (level_control && level >= spec_.level_mass) {
            owed_mass_ = 0.0;  // the batch itself filled the region to the target
            break;
        }
        Vec3 x;
        if (!sample_centre(spec_.region, pending_radius_, rng, x)) break;
        x = box.wrap(x);
        if (!inside_box(box, x, pending_radius_) || grid.overlaps(x, pending_radius_, box) ||
            (clear && !clear(x, pending_radius_))) {
            ++failures;
            continue;
        }
        store.add(next_id++, x, spec_.velocity, {}, pending_radius_, density_, material_);
        grid.add(x, pending_radius_);
        owed_mass_ -= m;
        inserted_mass_ += m;
        if (level_control && spec_.level_region.contains(x)) level += m;
        ++inserted;
        pending_radius_ = sizes_.sample(rng);
    }
    return inserted;
}

}  // namespace screwdem::sim
