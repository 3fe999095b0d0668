// The dense fill's protocol (screwdem/sim/dense_fill.hpp): the free volume, the final radii,
// the loose placement and the growth of the radius scale; the packing it relaxes is in
// dense_fill_packing.cpp, the closure check of the region in dense_fill_closure.cpp.
#include "screwdem/sim/dense_fill.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "dense_fill_packing.hpp"
#include "region_geometry.hpp"
#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"

namespace screwdem::sim {

namespace {

using detail::Packing;

/// Loose solid fraction of the first placement (random sequential addition places it at once).
constexpr double loose_fraction = 0.2;
/// FIRE iterations allowed to relax one growth step, and the last one (s = 1). A step that needs
/// more is jammed: the region holds no more at this tolerance.
constexpr std::uint64_t stage_cap = 20000, final_cap = 60000;

/// Volume of the region outside every solid mesh, from a stratified sample of points (one
/// jittered point per cell of an n³ grid in coordinates uniform in volume). Returns the estimate
/// and sets `error` to the binomial standard error, an upper bound for stratified sampling.
double free_volume_of(const scene::Region& g, const ClearancePredicate& clear, std::mt19937_64& rng, double& error) {
    const double v = g.volume();
    error = 0.0;
    if (!clear) return v;
    constexpr int n = 32;
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    Vec3 a, e1, e2;
    if (g.kind == scene::Region::Kind::cylinder) {
        a = normalized(g.axis_dir);
        detail::perpendicular_basis(a, e1, e2);
    }
    std::uint64_t free = 0, total = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const double q0 = (i + u01(rng)) / n, q1 = (j + u01(rng)) / n, q2 = (k + u01(rng)) / n;
                Vec3 x;
                if (g.kind == scene::Region::Kind::box) {
                    x = g.lo + Vec3{(g.hi.x - g.lo.x) * q0, (g.hi.y - g.lo.y) * q1, (g.hi.z - g.lo.z) * q2};
                } else {
                    const double ri2 = g.inner_radius * g.inner_radius;
                    const double rad = std::sqrt(ri2 + (g.radius * g.radius - ri2) * q0);  // uniform in area
                    const double th = 2.0 * pi * q1;
                    x = g.axis_point + a * (g.length * q2) + e1 * (rad * std::cos(th)) + e2 * (rad * std::sin(th));
                }
                ++total;
                if (clear(x, 0.0)) ++free;
            }
    const double p = static_cast<double>(free) / static_cast<double>(total);
    error = v * std::sqrt(p * (1.0 - p) / static_cast<double>(total));
    return v * p;
}

std::string fraction_text(double phi) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", phi);
    return buf;
}

/// Step 1: final radii, until their volume reaches the target (the last one rounds to the
/// nearer); adds their volume to rep.inserted_volume.
std::vector<double> draw_radii(const scene::InsertionSpec& spec, DenseFillReport& rep, std::mt19937_64& rng) {
    const SizeSampler sizes(spec.size);
    const double target = spec.volume_fraction * rep.free_volume;
    std::vector<double> radii;
    for (;;) {
        const double r = sizes.sample(rng), v = 4.0 / 3.0 * pi * r * r * r;
        if (rep.inserted_volume + 0.5 * v > target) break;
        radii.push_back(r);
        rep.inserted_volume += v;
    }
    if (radii.empty())
        throw InputError(spec.where, "insertion.volume_fraction",
                         "the dense fill target holds no particle: volume_fraction x free volume " +
                             std::to_string(target) + " m^3 is below half a particle",
                         "raise volume_fraction or enlarge the region");
    return radii;
}

/// Centres and radii of the packing: the obstacles first, the fill's spheres after them.
struct Spheres {
    std::vector<Vec3> x;
    std::vector<double> a;
    std::size_t fixed = 0;  ///< obstacles: the particles already present near the region
    double margin = 0.0;    ///< reach of the obstacles around the region's bounds [m]
};

/// The particles already in `store` near the region: immobile obstacles of the packing.
Spheres gather_obstacles(const particles::ParticleStore& store, const scene::Region& region, const domain::Box& box,
                         double a_max, double a_mean) {
    Spheres p;
    Vec3 lo, hi;
    detail::bounds_of(region, lo, hi);
    double r_store = 0.0;
    for (double q : store.radius) r_store = std::max(r_store, q);
    p.margin = 2.0 * std::max(a_max, r_store) + a_mean;
    for (std::size_t i = 0; i < store.size(); ++i) {
        const Vec3& x = store.position[i];
        bool near = true;
        for (int k = 0; k < 3; ++k)
            if (!box.periodic(k) && (x[k] < lo[k] - p.margin || x[k] > hi[k] + p.margin)) near = false;
        if (!near) continue;
        p.x.push_back(x);
        p.a.push_back(store.radius[i]);
    }
    p.fixed = p.x.size();
    return p;
}

/// Step 2: loose placement of the radii at s0 a_i by random sequential addition among the
/// obstacles; a region crowded by meshes may need a smaller s0. Appends the centres and radii
/// to `p` and returns s0.
double place_loosely(const scene::InsertionSpec& spec, const std::vector<double>& radii, double a_max,
                     const domain::Box& box, const ClearancePredicate& clear, std::mt19937_64& rng, Spheres& p) {
    double s0 = std::min(1.0, std::cbrt(loose_fraction / spec.volume_fraction));
    for (int attempt = 0;; ++attempt) {
        detail::OverlapGrid grid(2.0 * std::max(a_max, p.margin));
        for (std::size_t i = 0; i < p.fixed; ++i) grid.add(p.x[i], p.a[i]);
        std::vector<Vec3> placed;
        bool ok = true;
        for (double ai : radii) {
            const double r = s0 * ai;
            bool done = false;
            for (int t = 0; t < 5000 && !done; ++t) {
                Vec3 c;
                if (!detail::sample_centre(spec.region, r, rng, c)) break;
                c = box.wrap(c);
                if (!detail::inside_box(box, c, r) || grid.overlaps(c, r, box) || (clear && !clear(c, r))) continue;
                grid.add(c, r);
                placed.push_back(c);
                done = true;
            }
            if (!done) {
                ok = false;
                break;
            }
        }
        if (ok) {
            p.x.insert(p.x.end(), placed.begin(), placed.end());
            break;
        }
        if (attempt == 8)
            throw InputError(spec.where, "insertion",
                             "the dense fill could not place its particles even at " + fraction_text(s0) +
                                 " of their radii (random sequential addition)",
                             "enlarge the region, or check that the meshes leave room inside it");
        s0 *= 0.85;
    }
    for (double r : radii) p.a.push_back(r);
    return s0;
}

/// The error of a growth step that did not relax within its cap: the fraction reached and the
/// fraction to ask for instead.
[[noreturn]] void throw_jammed(const scene::InsertionSpec& spec, const DenseFillReport& rep, double s, double tol,
                               double ratio, std::uint64_t cap) {
    const double phi = s * s * s * rep.inserted_volume / rep.free_volume;
    throw InputError(spec.where, "insertion.volume_fraction",
                     "the dense fill jammed at solid fraction " + fraction_text(phi) +
                         " of the region's free volume: the overlaps did not relax below " + fraction_text(tol) +
                         " of the radius (largest " + fraction_text(ratio) + ") in " + std::to_string(cap) +
                         " iterations; the target " + fraction_text(rep.inserted_volume / rep.free_volume) +
                         " is more than this region holds",
                     "lower volume_fraction to " + fraction_text(0.98 * phi) +
                         " or below, raise overlap_tolerance, or widen the region (walls lower the packing "
                         "a region holds)");
}

/// Step 3: the scale s grows from s0 to 1, each step relaxed; the step adapts to how hard the
/// relaxation was. Counts the steps and iterations in `rep`; returns the largest overlap ratio
/// left at s = 1.
double grow(Packing& pack, const scene::InsertionSpec& spec, double s0, DenseFillReport& rep) {
    const double tol = spec.overlap_tolerance;
    double s = s0, growth = 0.05, ratio = 0.0;
    for (;;) {
        const bool last = s >= 1.0;
        const std::uint64_t cap = last ? final_cap : stage_cap;
        const double step_tol = last ? tol : std::max(tol, 0.01);
        const std::uint64_t used = pack.relax(s, step_tol, cap, ratio);
        rep.iterations += used;
        ++rep.growth_steps;
        if (used >= cap) throw_jammed(spec, rep, s, step_tol, ratio, cap);
        if (last) return ratio;
        // Slow compression packs denser (the jamming fraction rises as the compression rate falls,
        // O'Hern et al. 2003 §III; Lubachevsky & Stillinger 1990): large steps while the packing
        // is loose, steps of ≤ 0.3 % in radius (1 % in φ) once it nears jamming.
        const double phi_now = s * s * s * rep.inserted_volume / rep.free_volume;
        const double largest = phi_now < 0.35 ? 0.1 : (phi_now < 0.48 ? 0.02 : 0.003);
        if (used < 100) growth = std::min(largest, growth * 1.5);
        else if (used > 1000) growth = std::max(1e-3, growth * 0.5);
        growth = std::min(growth, largest);
        s = std::min(1.0, s * (1.0 + growth));
    }
}

}  // namespace

DenseFillReport dense_fill(particles::ParticleStore& store, const scene::InsertionSpec& spec,
                           std::uint32_t material_index, double density, const domain::Box& box,
                           const std::vector<walls::TriangleGeometry>& triangles, const ClearancePredicate& clear,
                           const Vec3& gravity, std::uint64_t& next_id, std::mt19937_64& rng) {
    detail::require_closed_region(spec, detail::region_walls(spec.region, box), box, triangles, gravity);
    DenseFillReport rep;
    rep.region_volume = spec.region.volume();
    rep.free_volume = free_volume_of(spec.region, clear, rng, rep.free_volume_error);
    if (!(rep.free_volume > 0.0))
        throw InputError(spec.region.where, "insertion.region",
                         "the dense fill region has no free volume: every sample point lies inside a solid mesh",
                         "move the region out of the solid (the screw), or enlarge it");
    const std::vector<double> radii = draw_radii(spec, rep, rng);
    const double a_max = *std::max_element(radii.begin(), radii.end());
    double a_mean = 0.0;
    for (double r : radii) a_mean += r / static_cast<double>(radii.size());
    Spheres p = gather_obstacles(store, spec.region, box, a_max, a_mean);
    const double s0 = place_loosely(spec, radii, a_max, box, clear, rng, p);
    Packing pack(std::move(p.x), std::move(p.a), p.fixed, box, detail::region_walls(spec.region, box), triangles, a_max,
                 a_mean);
    rep.max_overlap_ratio = grow(pack, spec, s0, rep);
    rep.volume_fraction = rep.inserted_volume / rep.free_volume;
    const auto& pos = pack.positions();
    for (std::size_t i = p.fixed; i < pos.size(); ++i) {
        store.add(next_id++, box.wrap(pos[i]), spec.velocity, {}, radii[i - p.fixed], density, material_index);
        ++rep.inserted;
    }
    return rep;
}

}  // namespace screwdem::sim
