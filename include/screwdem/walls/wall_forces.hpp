#pragma once
/// \file
/// Contact evaluation of one mesh wall: for every particle with candidates, the narrow phase
/// (find_contacts) in the body frame, then per contact the overlap δ = R - |x - c|, the unit
/// normal n from c to x, the wall velocity ω × (c - axis point) + v at c, and a call of the law
/// functor. The law returns the force on the particle (Vec3, torque then (c - x) × F) or a
/// WallForce with its own torque about the centre. The particle gets F and T; the mesh gets -F and
/// the torque -((x - p) × F + T) about its axis point p (angular momentum balance of the contact).
/// The law is a template parameter: no virtual call per contact (STYLE.md principle 3).

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <vector>

#include "screwdem/particles/particle_store.hpp"
#include "screwdem/walls/mesh_wall.hpp"
#include "screwdem/walls/wall_candidates.hpp"
#include "screwdem/walls/wall_contacts.hpp"
#include "screwdem/walls/wall_history.hpp"
#include "screwdem/walls/wall_output.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::walls {

/// Material indices of one particle–wall contact.
struct WallMaterialPair {
    std::uint32_t particle = 0;  ///< material of the particle
    std::uint32_t wall = 0;      ///< material of the mesh
};

/// A law result carrying its own torque on the particle about its centre.
struct WallForce {
    Vec3 force;   ///< force on the particle [N]
    Vec3 torque;  ///< torque on the particle about its centre [N m]
};

/// Counters of one evaluation (for logs and the stability tests).
struct WallContactStats {
    std::size_t contacts = 0;           ///< contacts evaluated
    double max_relative_overlap = 0.0;  ///< max δ / R
};

/// Reusable scratch of the evaluation (avoids allocation per particle).
template <class History>
struct WallScratch {
    std::vector<WallContact> contacts;  ///< contacts of the current particle
    std::vector<History*> history;      ///< their history
};

namespace detail {

/// Applies one contact's law result to the particle and the mesh loads; returns δ.
template <class History, class Law>
[[gnu::always_inline]] inline double apply_wall_contact(const MeshWall& mesh, const WallContact& wc, std::size_t i,
                                                        particles::ParticleStore& p, History& h, Law& law,
                                                        WallLoads& loads, WallStressBins* stress) {
    const RigidPose& pose = mesh.pose();
    const Vec3 x = p.position[i];
    const double radius = p.radius[i];
    const Vec3 c = pose.to_world(wc.point);
    const Vec3 normal = pose.direction_to_world(wc.normal);
    const double delta = radius - wc.distance;
    const auto result = law(i, c, normal, delta, mesh.velocity_at(c), h,
                            WallMaterialPair{p.material[i], mesh.material()});
    Vec3 f, t;
    if constexpr (std::same_as<std::decay_t<decltype(result)>, WallForce>) {
        f = result.force;
        t = result.torque;
    } else {
        f = result;
        t = cross(c - x, f);
    }
    p.force[i] += f;
    p.torque[i] += t;
    loads.force -= f;
    loads.torque -= cross(x - mesh.axis_point(), f) + t;
    if (stress) stress->add(wc.point, wc.normal, pose.direction_to_body(f));
    return delta;
}

/// Contacts found for a range of particles (the narrow phase of one thread), in slot order.
template <class History>
struct FoundContacts {
    std::vector<std::uint32_t> slot;    ///< particle of each group
    std::vector<std::uint32_t> end;     ///< end of each group in `contacts`
    std::vector<WallContact> contacts;  ///< the contacts, grouped by particle
    std::vector<std::vector<typename WallContactHistory<History>::Entry>*> lists;  ///< history list of each group
    std::vector<History*> scratch_history;                                         ///< acquire output of one group
    std::vector<WallContact> scratch;  ///< find_contacts output of one particle
    WallLoads loads;
    WallContactStats stats;
};

}  // namespace detail

/// Evaluates all contacts of `mesh` at its current pose and adds the forces to particles and mesh.
/// `step` must increase by one per time step (history bookkeeping); `stress` (may be null) is
/// accumulated on sampling steps. With `threads` > 1 (and no stress bins, and a law that is safe
/// to call concurrently for different particles) the narrow phase and the laws run in parallel
/// over particle ranges, the history lookups too (only particles new to the history map are added
/// serially, in slot order). Each
/// particle's forces are summed in the same order either way (bit-identical particle results);
/// the mesh loads are summed per range and added in range order (deterministic for a thread
/// count, equal to the serial sum to rounding).
template <class History, class Law>
WallContactStats evaluate_wall_contacts(MeshWall& mesh, const WallCandidates& candidates, particles::ParticleStore& p,
                                        WallContactHistory<History>& history, Law& law, std::uint64_t step,
                                        WallStressBins* stress = nullptr, const ContactMergeOptions& merge = {},
                                        int threads = 1) {
    WallContactStats stats;
    const RigidPose& pose = mesh.pose();
    WallLoads& loads = mesh.loads();
    const std::size_t n = std::min(p.size(), candidates.size());
#ifdef SCREWDEM_HAVE_OPENMP
    if (threads > 1 && stress == nullptr) {
        // Per-range buffers kept between steps. Bound to a plain reference: inside the parallel
        // region every thread must see the calling thread's buffers, not its own thread_local copy.
        thread_local std::vector<detail::FoundContacts<History>> found_storage;
        std::vector<detail::FoundContacts<History>>& found = found_storage;
        found.resize(static_cast<std::size_t>(threads));
        // Ranges of equal candidate count (the narrow phase's work), contiguous in slot order.
        std::vector<std::size_t> bounds(threads + 1, n);
        bounds[0] = 0;
        std::uint64_t total = 0;
        for (std::size_t i = 0; i < n; ++i) total += candidates.count[i];
        std::uint64_t sum = 0;
        for (std::size_t i = 0, t = 1; i < n && t < static_cast<std::size_t>(threads); ++i) {
            while (t < static_cast<std::size_t>(threads) && sum >= total * t / threads) bounds[t++] = i;
            sum += candidates.count[i];
        }
#pragma omp parallel num_threads(threads)
        {
            const int nt = omp_get_num_threads();
            for (int r = omp_get_thread_num(); r < threads; r += nt) {
                detail::FoundContacts<History>& fc = found[r];
                fc.slot.clear();
                fc.end.clear();
                fc.contacts.clear();
                for (std::size_t i = bounds[r]; i < bounds[r + 1]; ++i) {
                    const auto cand = candidates.of(i);
                    if (cand.empty()) continue;
                    find_contacts(mesh, pose.to_body(p.position[i]), p.radius[i], cand, fc.scratch, merge);
                    if (fc.scratch.empty()) continue;
                    fc.slot.push_back(static_cast<std::uint32_t>(i));
                    fc.contacts.insert(fc.contacts.end(), fc.scratch.begin(), fc.scratch.end());
                    fc.end.push_back(static_cast<std::uint32_t>(fc.contacts.size()));
                }
            }
#pragma omp barrier
            // History: each range finds its particles' lists in the shared map (concurrent reads),
            // one thread adds the missing ones in slot order, then each range takes its entries
            // from its own particles' lists (no shared state).
            for (int r = omp_get_thread_num(); r < threads; r += nt) {
                detail::FoundContacts<History>& fc = found[r];
                fc.lists.resize(fc.slot.size());
                for (std::size_t g = 0; g < fc.slot.size(); ++g) fc.lists[g] = history.find(p.id[fc.slot[g]]);
            }
#pragma omp barrier
#pragma omp single
            {
                for (auto& fc : found)
                    for (std::size_t g = 0; g < fc.slot.size(); ++g)
                        if (!fc.lists[g]) fc.lists[g] = &history.list_of(p.id[fc.slot[g]]);
            }  // implicit barrier
            for (int r = omp_get_thread_num(); r < threads; r += nt) {
                detail::FoundContacts<History>& fc = found[r];
                fc.loads = {};
                fc.stats = {};
                std::uint32_t begin = 0;
                for (std::size_t g = 0; g < fc.slot.size(); ++g) {
                    const std::size_t i = fc.slot[g];
                    const std::span<const WallContact> group(fc.contacts.data() + begin, fc.end[g] - begin);
                    WallContactHistory<History>::acquire_in(*fc.lists[g], group, step, fc.scratch_history,
                                                            &mesh.triangles());
                    for (std::uint32_t k = begin; k < fc.end[g]; ++k) {
                        const double delta = detail::apply_wall_contact(mesh, fc.contacts[k], i, p,
                                                                        *fc.scratch_history[k - begin], law, fc.loads,
                                                                        nullptr);
                        ++fc.stats.contacts;
                        fc.stats.max_relative_overlap = std::max(fc.stats.max_relative_overlap, delta / p.radius[i]);
                    }
                    begin = fc.end[g];
                }
            }
        }
        for (const auto& fc : found) {
            loads.force += fc.loads.force;
            loads.torque += fc.loads.torque;
            stats.contacts += fc.stats.contacts;
            stats.max_relative_overlap = std::max(stats.max_relative_overlap, fc.stats.max_relative_overlap);
        }
        return stats;
    }
#else
    (void)threads;
#endif
    thread_local WallScratch<History> scratch;
    for (std::size_t i = 0; i < n; ++i) {
        const auto cand = candidates.of(i);
        if (cand.empty()) continue;
        find_contacts(mesh, pose.to_body(p.position[i]), p.radius[i], cand, scratch.contacts, merge);
        if (scratch.contacts.empty()) continue;
        history.acquire(p.id[i], scratch.contacts, step, scratch.history, &mesh.triangles());
        for (std::size_t k = 0; k < scratch.contacts.size(); ++k) {
            const double delta = detail::apply_wall_contact(mesh, scratch.contacts[k], i, p, *scratch.history[k], law,
                                                            loads, stress);
            ++stats.contacts;
            stats.max_relative_overlap = std::max(stats.max_relative_overlap, delta / p.radius[i]);
        }
    }
    return stats;
}

}  // namespace screwdem::walls
