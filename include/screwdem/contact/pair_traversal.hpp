#pragma once
/// \file
/// The one pair traversal: it owns the split of the slots into thread ranges, the zeroing of the
/// forces, the halo buffers and the rows_done callback (compute_pair_forces), and the candidate
/// loop over the half neighbour list (for_each_candidate), into which a contact law plugs as an
/// evaluator (pair_evaluators.hpp; HOOMD's generic loop with inlined evaluators, Cabana's
/// neighbor_parallel_for with a functor).
///
/// Threads split the particles into ranges of equal work. The half list holds each pair under its
/// smaller slot (partner j > i), so a range writes only to its own slots and to slots above it; a
/// thread writes its own slots in the store directly and the few partners above its range (the
/// next range's first cell layers, since slots are cell ordered) into a halo buffer, which the
/// owning thread adds in thread order after one barrier. Results are bit-identical for a given
/// thread count; no pass over all particles is added, and one thread has no buffers at all.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

#include "screwdem/core/parallel_thresholds.hpp"
#include "screwdem/contact/pair_request.hpp"
#include "screwdem/domain/box.hpp"
#include "screwdem/neighbour/neighbour_list.hpp"
#include "screwdem/particles/particle_store.hpp"

namespace screwdem::contact {

/// Below this many particles the loops run on one thread: a parallel region's fork and barrier
/// cost more than the work (and on a loaded machine much more).
inline constexpr std::size_t parallel_min_particles = core::parallel_min_pair_particles;

/// Halo buffers of the thread ranges, kept between steps (zero between uses): force[c] and
/// torque[c] receive what range c adds to partners above its end, indexed by slot (only the
/// slots [end of c, halo_end[c]) are ever touched).
struct ForceScratch {
    std::vector<std::vector<Vec3>> force;   ///< force[c] for ranges c < last
    std::vector<std::vector<Vec3>> torque;  ///< torque[c] for ranges c < last (when the law has torque)
    std::vector<std::uint32_t> halo_end;    ///< 1 + largest slot range c wrote to its halo
    std::vector<ContactStats> stats;        ///< per-range statistics

    /// Makes room for `ranges` ranges and n particles (buffers zero).
    void prepare(int ranges, std::size_t n, bool with_torque) {
        force.resize(ranges);
        torque.resize(ranges);
        halo_end.assign(ranges, 0);
        stats.assign(ranges, {});
        for (int c = 0; c + 1 < ranges; ++c) {
            if (force[c].size() != n) force[c].assign(n, Vec3{});
            if (with_torque && torque[c].size() != n) torque[c].assign(n, Vec3{});
        }
    }
};

/// Where a range's forces go: its own slots (below own_end) straight into the store, partners at
/// or above own_end into the halo buffers (ForceScratch). One thread: own_end = n, no halo.
struct ForceTarget {
    Vec3* force = nullptr;       ///< the store's forces
    Vec3* torque = nullptr;      ///< the store's torques (null when the law has none)
    Vec3* halo_force = nullptr;  ///< halo of this range (null with one range)
    Vec3* halo_torque = nullptr;
    std::uint32_t own_end = 0;   ///< first slot not owned by this range
    std::uint32_t halo_end = 0;  ///< 1 + largest slot written to the halo

    /// Subtracts f from partner j's force and adds t to its torque (Newton's third law). The halo
    /// branch is rare (a range's last cell layers) and never taken with one range.
    [[gnu::always_inline]] void partner(std::uint32_t j, const Vec3& f, const Vec3& t) {
        if (j >= own_end) [[unlikely]] {
            to_halo(j, f, t);
            return;
        }
        force[j] -= f;
        torque[j] += t;  // called only by laws with torque
    }
    [[gnu::always_inline]] void partner(std::uint32_t j, const Vec3& f) {
        if (j >= own_end) [[unlikely]] {
            to_halo(j, f, Vec3{});
            return;
        }
        force[j] -= f;
    }
    [[gnu::noinline]] void to_halo(std::uint32_t j, const Vec3& f, const Vec3& t) {
        halo_force[j] -= f;
        if (halo_torque) halo_torque[j] += t;
        halo_end = std::max(halo_end, j + 1);
    }
};

/// Minimum-image shift of the hot loop: per axis the period L and L/2, with L = 0 and L/2 = ∞ on
/// axes that are not periodic, so the wrap is two compares and selects per axis, no branch and no
/// call. Valid for |d| < 3L/2, which the engine guarantees (positions are wrapped at every rebuild
/// and move by less than the skin between rebuilds; Box::minimum_image keeps the general fallback).
struct PeriodicShift {
    double length[3];
    double half[3];
    explicit PeriodicShift(const domain::Box& box) {
        for (int a = 0; a < 3; ++a) {
            length[a] = box.periodic(a) ? box.length(a) : 0.0;
            half[a] = box.periodic(a) ? 0.5 * box.length(a) : std::numeric_limits<double>::infinity();
        }
    }
    [[gnu::always_inline]] double wrap(double d, int a) const {
        d -= d > half[a] ? length[a] : 0.0;
        d += d < -half[a] ? length[a] : 0.0;
        return d;
    }
    [[gnu::always_inline]] Vec3 apply(Vec3 d) const { return {wrap(d.x, 0), wrap(d.y, 1), wrap(d.z, 2)}; }
};

/// Does nothing: the default rows_done callback.
struct NoRowsDone {
    void operator()(int, std::uint32_t, std::uint32_t) const {}
};

/// The candidate loop over the pairs of slots [b, e): per candidate its separation d = x_i − x_j
/// (minimum image with the MinimumImage tag), |d|² and R_j, handed to the evaluator, which
/// decides what touching means and what to do (evaluate now, or gather into a batch). An evaluator
/// provides prefetch_distance (0: none; else the partner that many pairs ahead is prefetched),
/// begin_row(i, x_i, R_i), candidate(i, j, k, d, |d|², R_j), end_row(i) and finish().
template <class Image, class Evaluator>
[[gnu::always_inline]] inline void for_each_candidate(const particles::ParticleStore& s,
                                                      const neighbour::NeighbourList& list, const PeriodicShift& shift,
                                                      std::uint32_t b, std::uint32_t e, Evaluator& ev) {
    const Vec3* x = s.position.data();
    const double* rad = s.radius.data();
    const std::uint32_t* off = list.offset.data();
    const std::uint32_t* partner = list.partner.data();
    const std::uint32_t last_pair = b < e && off[e] > 0 ? off[e] - 1 : 0;
    for (std::uint32_t i = b; i < e; ++i) {
        const Vec3 xi = x[i];
        const double ri = rad[i];
        ev.begin_row(i, xi, ri);
        for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
            const std::uint32_t j = partner[k];
            if constexpr (Evaluator::prefetch_distance > 0) {
                // Position and radius of the partner a few pairs ahead (large beds: outside the cache).
                const std::uint32_t ahead = partner[std::min(k + Evaluator::prefetch_distance, last_pair)];
                __builtin_prefetch(x + ahead);
                __builtin_prefetch(rad + ahead);
            }
            Vec3 d = xi - x[j];
            if constexpr (Image::value) d = shift.apply(d);
            ev.candidate(i, j, k, d, norm2(d), rad[j]);
        }
        ev.end_row(i);
    }
    ev.finish();
}

/// Range bounds of equal work: range c starts at the first slot where the work before it
/// (candidate pairs, plus the rows_done work) reaches c W / C. Depends on the list only:
/// deterministic.
inline std::vector<std::uint32_t> split_ranges(const neighbour::NeighbourList& list, std::uint32_t n, int ranges,
                                               const RowWork& row_work) {
    std::vector<std::uint32_t> bounds(ranges + 1, n);
    bounds[0] = 0;
    const std::uint32_t* work_end = row_work.slots + row_work.count;
    auto work_before = [&](std::uint32_t i) {  // monotone in i
        const double extra = row_work.count == 0
                                 ? 0.0
                                 : static_cast<double>(std::lower_bound(row_work.slots, work_end, i) - row_work.slots);
        return static_cast<double>(list.offset[i]) + row_work.weight * extra;
    };
    const double work = work_before(n);
    for (int c = 1; c < ranges; ++c) {
        const double target = std::floor(work * c / ranges);  // integer for pairs alone
        std::uint32_t lo = bounds[c - 1], hi = n;             // first slot with work_before >= target
        while (lo < hi) {
            const std::uint32_t mid = lo + (hi - lo) / 2;
            if (work_before(mid) < target) lo = mid + 1;
            else hi = mid;
        }
        bounds[c] = lo;
    }
    return bounds;
}

/// Range c adds the halos that the ranges below it wrote into its slots, in range order
/// (deterministic), and leaves the buffers zero.
inline void add_halos(ForceScratch& scratch, const std::vector<std::uint32_t>& bounds, int c, Vec3* force, Vec3* torque) {
    for (int h = 0; h < c; ++h) {
        const std::uint32_t b = std::max(bounds[c], bounds[h + 1]);
        const std::uint32_t e = std::min(bounds[c + 1], scratch.halo_end[h]);
        Vec3* hf = scratch.force[h].data();
        Vec3* ht = torque ? scratch.torque[h].data() : nullptr;
        for (std::uint32_t j = b; j < e; ++j) {
            force[j] += hf[j];
            hf[j] = Vec3{};
            if (ht) {
                torque[j] += ht[j];
                ht[j] = Vec3{};
            }
        }
    }
}

/// Runs `run_range(b, e, target, stats)` over the thread ranges of the store's slots, with the
/// request's zeroing, and calls `rows_done(range, b, e)` once per range, inside the same parallel
/// region, as soon as the pair forces on slots [b, e) are complete (own pairs and the halos of the
/// ranges below). Ranges are numbered 0 .. omp_get_max_threads() − 1 (one range, 0, on the serial
/// path). Statistics and records are merged in range order.
template <bool WithTorque, class RunRange, class RowsDone>
ContactStats traverse_ranges(particles::ParticleStore& store, const neighbour::NeighbourList& list, ForceScratch& scratch,
                             const PairRequest& request, RunRange&& run_range, RowsDone&& rows_done) {
    const std::uint32_t n = static_cast<std::uint32_t>(store.size());
    ContactStats total;
    if (n == 0) {
        rows_done(0, 0u, 0u);
        return total;
    }
    Vec3* force = store.force.data();
    Vec3* torque = WithTorque ? store.torque.data() : nullptr;
    auto zero = [&](std::uint32_t b, std::uint32_t e) {
        if (!request.zero_first) return;
        std::fill(force + b, force + e, Vec3{});
        if (torque) std::fill(torque + b, torque + e, Vec3{});
    };
#ifdef SCREWDEM_HAVE_OPENMP
    const int ranges = std::min<int>(omp_get_max_threads(), static_cast<int>(n));
#else
    const int ranges = 1;
#endif
    if (ranges <= 1 || n < parallel_min_particles) {
        zero(0, n);
        ForceTarget out{force, torque, nullptr, nullptr, n, 0};
        total.record = request.record;
        run_range(0u, n, out, total);
        total.record = nullptr;
        rows_done(0, 0u, n);
        return total;
    }
#ifdef SCREWDEM_HAVE_OPENMP
    scratch.prepare(ranges, n, WithTorque);
    const std::vector<std::uint32_t> bounds = split_ranges(list, n, ranges, request.row_work);
    std::vector<std::vector<RecordedContact>> per_range(request.record ? ranges : 0);
    for (std::size_t c = 0; c < per_range.size(); ++c) scratch.stats[c].record = &per_range[c];
#pragma omp parallel num_threads(ranges)
    {
        const int nt = omp_get_num_threads();
        const int me = omp_get_thread_num();
        for (int c = me; c < ranges; c += nt) {
            zero(bounds[c], bounds[c + 1]);
            const bool last = c + 1 == ranges;
            ForceTarget out{force,
                            torque,
                            last ? nullptr : scratch.force[c].data(),
                            last || !torque ? nullptr : scratch.torque[c].data(),
                            bounds[c + 1],
                            0};
            run_range(bounds[c], bounds[c + 1], out, scratch.stats[c]);
            scratch.halo_end[c] = out.halo_end;
        }
#pragma omp barrier
        for (int c = me; c < ranges; c += nt) add_halos(scratch, bounds, c, force, torque);
        for (int c = me; c < ranges; c += nt) rows_done(c, bounds[c], bounds[c + 1]);
    }
    for (int c = 0; c < ranges; ++c) total.merge(scratch.stats[c]);
    for (auto& v : per_range) request.record->insert(request.record->end(), v.begin(), v.end());
    for (auto& st : scratch.stats) st.record = nullptr;
#else
    (void)scratch;
    (void)list;
#endif
    return total;
}

}  // namespace screwdem::contact
