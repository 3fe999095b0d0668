#pragma once
/// \file
/// Particle-particle force loop over the half neighbour list, templated on the composed law
/// (HOOMD's generic loop with an inlined evaluator). Threads split the particles into ranges of
/// equal pair count; thread 0 writes straight into the store, threads t >= 1 into their own
/// buffers, which are then added in thread order: results are bit-identical for a given thread
/// count (issue 7), and one thread has no buffers and no extra pass.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <vector>

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

#include "screwdem/contact/contact_law.hpp"
#include "screwdem/contact/hertz_mindlin_batch.hpp"
#include "screwdem/contact/history.hpp"
#include "screwdem/contact/interaction_table.hpp"
#include "screwdem/domain/box.hpp"
#include "screwdem/neighbour/neighbour_list.hpp"
#include "screwdem/particles/particle_store.hpp"

namespace screwdem::contact {

/// Route BatchedHertzMindlinLaw through the vectorised batch kernel (true by default; the tests
/// switch it off to compare with the scalar loop).
inline bool use_batched_kernel = true;

/// Below this many particles the loops run on one thread: a parallel region's fork and barrier
/// cost more than the work (and on a loaded machine much more).
inline constexpr std::size_t parallel_min_particles = 256;

/// One contact as applied in a force evaluation, recorded on sampling steps for coarse-graining
/// (contact stress needs each contact's force and branch).
struct RecordedContact {
    std::uint32_t i = 0;     ///< slot of the particle
    std::int64_t j = -1;     ///< slot of the partner, -1 for a wall
    Vec3 point;              ///< contact point [m] (for walls: on the wall surface)
    Vec3 force_on_i;         ///< force on particle i [N]
};

/// Contact statistics of one force evaluation.
struct ContactStats {
    /// Where to record every contact of a sampling evaluation (null: no recording). Not merged.
    std::vector<RecordedContact>* record = nullptr;
    std::size_t contacts = 0;        ///< contacts with δ > 0
    double max_overlap = 0.0;        ///< largest δ [m]
    double max_overlap_ratio = 0.0;  ///< largest δ / min(R_i, R_j) [-]
    double elastic_energy = 0.0;     ///< Σ elastic energy (normal + tangential spring) [J], when asked
    Vec3 wall_force;                 ///< Σ force the particles exert on the box's plane walls [N]

    /// Adds another evaluation's statistics (sums and maxima).
    void merge(const ContactStats& o) {
        contacts += o.contacts;
        max_overlap = std::max(max_overlap, o.max_overlap);
        max_overlap_ratio = std::max(max_overlap_ratio, o.max_overlap_ratio);
        elastic_energy += o.elastic_energy;
        wall_force += o.wall_force;
    }
};

/// Per-thread force/torque buffers, kept between steps (zero between uses).
struct ForceScratch {
    std::vector<std::vector<Vec3>> force;   ///< force[t] for threads t >= 1
    std::vector<std::vector<Vec3>> torque;  ///< torque[t] for threads t >= 1 (when the law has torque)
    std::vector<ContactStats> stats;        ///< per-thread statistics

    /// Makes room for `threads` threads and n particles (buffers zero).
    void prepare(int threads, std::size_t n, bool with_torque) {
        force.resize(threads);
        torque.resize(threads);
        stats.assign(threads, {});
        for (int t = 1; t < threads; ++t) {
            if (force[t].size() != n) force[t].assign(n, Vec3{});
            if (with_torque && torque[t].size() != n) torque[t].assign(n, Vec3{});
        }
    }
};

namespace detail {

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

/// The ContactState of the touching pair (i, j) with separation d (minimum image) and |d|² = dist2,
/// and 1/min(R_i, R_j) for the statistics. One square root (the distance) and one division: with
/// P = R_i R_j, S = R_i + R_j, M = 1/m_i + 1/m_j and q = 1/(P S M |d|),
///   1/|d| = P S M q,   R* = P/S = P² M |d| q,   m* = 1/M = P S |d| q,   1/min(R) = max(R) S M |d| q,
/// instead of four divisions (the divider is the scarce unit of the pair loop).
template <class Law>
[[gnu::always_inline]] inline ContactState pair_contact_state(const particles::ParticleStore& s, std::uint32_t i,
                                                              std::uint32_t j, const Vec3& d, double dist2,
                                                              const Vec3& vi, double& inv_min_radius) {
    const double ri = s.radius[i], rj = s.radius[j];
    const double rsum = ri + rj;
    const double dist = std::sqrt(dist2);
    const double P = ri * rj;
    const double M = s.inverse_mass[i] + s.inverse_mass[j];
    const double q = 1.0 / (P * rsum * M * dist);
    ContactState cs;
    cs.distance = dist;
    cs.normal = d * (P * rsum * M * q);
    cs.overlap = rsum - dist;
    cs.relative_velocity = vi - s.velocity[j];
    if constexpr (Law::exerts_torque) {
        cs.omega_i = s.angular_velocity[i];
        cs.omega_j = s.angular_velocity[j];
    }
    cs.radius_i = ri;
    cs.radius_j = rj;
    const double dq = dist * q;
    cs.effective_radius = P * P * M * dq;
    cs.effective_mass = P * rsum * dq;
    inv_min_radius = std::max(ri, rj) * rsum * M * dq;
    if constexpr (Law::needs_rolling_inertia) {
        const double ai = s.inertia[i] + s.mass[i] * ri * ri;
        const double aj = s.inertia[j] + s.mass[j] * rj * rj;
        cs.rolling_inertia = 1.0 / (1.0 / ai + 1.0 / aj);
    }
    return cs;
}

/// Pairs of slots [i_begin, i_end): the hot loop.
///
/// Per touching pair one square root and one division (pair_contact_state). Statistics accumulate
/// in registers and are written once per range.
template <class Law, bool WantEnergy, bool Periodic>
void pair_range(const particles::ParticleStore& s, const neighbour::NeighbourList& list, PairHistory& h,
                const InteractionTable& table, const domain::Box& box, const LawParams& p,
                std::uint32_t i_begin, std::uint32_t i_end, Vec3* force, Vec3* torque, ContactStats& st) {
    const Vec3* x = s.position.data();
    const Vec3* v = s.velocity.data();
    const double* rad = s.radius.data();
    const std::uint32_t* mat = s.material.data();
    const std::uint32_t* off = list.offset.data();
    const std::uint32_t* partner = list.partner.data();
    Vec3* ht = Law::needs_tangential_history ? h.tangential.data() : nullptr;
    Vec3* hr = Law::needs_rolling_history ? h.rolling.data() : nullptr;
    const PeriodicShift shift(box);
    std::size_t contacts = 0;
    double max_overlap = st.max_overlap, max_ratio = st.max_overlap_ratio, energy = 0.0;
    for (std::uint32_t i = i_begin; i < i_end; ++i) {
        const Vec3 xi = x[i];
        const Vec3 vi = v[i];
        const double ri = rad[i];
        const std::uint32_t mi = mat[i];
        Vec3 fi, ti;
        for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
            const std::uint32_t j = partner[k];
            Vec3 d = xi - x[j];
            if constexpr (Periodic) d = shift.apply(d);
            const double rj = rad[j];
            const double rsum = ri + rj;
            const double dist2 = norm2(d);
            if (dist2 >= rsum * rsum) {
                if constexpr (Law::needs_tangential_history) ht[k] = Vec3{};
                if constexpr (Law::needs_rolling_history) hr[k] = Vec3{};
                continue;
            }
            double inv_min_radius;
            const ContactState cs = pair_contact_state<Law>(s, i, j, d, dist2, vi, inv_min_radius);
            const ContactResult r = Law::template evaluate<WantEnergy>(
                cs, table.pair(mi, mat[j]), p, Law::needs_tangential_history ? ht + k : nullptr,
                Law::needs_rolling_history ? hr + k : nullptr);
            fi += r.force;
            force[j] -= r.force;
            if constexpr (Law::exerts_torque) {
                ti += r.torque_i;
                torque[j] += r.torque_j;
            }
            ++contacts;
            max_overlap = std::max(max_overlap, cs.overlap);
            max_ratio = std::max(max_ratio, cs.overlap * inv_min_radius);
            if constexpr (WantEnergy) {
                energy += r.energy;
                if (st.record) st.record->push_back({i, j, xi - cs.normal * (ri - 0.5 * cs.overlap), r.force});
            }
        }
        force[i] += fi;
        if constexpr (Law::exerts_torque) torque[i] += ti;
    }
    st.contacts += contacts;
    st.max_overlap = max_overlap;
    st.max_overlap_ratio = max_ratio;
    st.elastic_energy += energy;
}

/// The law the batch kernel implements (hertz_mindlin_batch.hpp).
using BatchedHertzMindlinLaw = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, NoRolling, NoCohesion>;

/// pair_range for BatchedHertzMindlinLaw without energies: touching pairs whose two particles have
/// the material of slot i_begin are gathered into a batch and evaluated vectorised; pairs of other
/// materials take the composed law one by one. Forces are scattered in batch order, so the result
/// equals the scalar loop's to rounding (not bit for bit) and is deterministic for a thread count.
template <bool Periodic>
void pair_range_batched(const particles::ParticleStore& s, const neighbour::NeighbourList& list, PairHistory& h,
                        const InteractionTable& table, const domain::Box& box, const LawParams& p,
                        std::uint32_t i_begin, std::uint32_t i_end, Vec3* force, Vec3* torque, ContactStats& st) {
    using Law = BatchedHertzMindlinLaw;
    if (i_begin >= i_end) return;
    const Vec3* x = s.position.data();
    const Vec3* v = s.velocity.data();
    const Vec3* w = s.angular_velocity.data();
    const double* rad = s.radius.data();
    const double* inv_m = s.inverse_mass.data();
    const std::uint32_t* mat = s.material.data();
    const std::uint32_t* off = list.offset.data();
    const std::uint32_t* partner = list.partner.data();
    Vec3* ht = h.tangential.data();
    const PeriodicShift shift(box);
    const std::uint32_t m0 = mat[i_begin];
    const PairCoefficients& c0 = table.pair(m0, m0);
    HertzMindlinConstants hc;
    hc.youngs_eff = c0.youngs_eff;
    hc.shear_eff = c0.shear_eff;
    hc.normal_damping = c0.hertz_normal_damping;
    hc.tangential_damping = c0.hertz_tangential_damping;
    hc.friction = c0.friction;
    hc.dt = p.dt;
    hc.half_overlap_lever = p.half_overlap_lever;
    hc.tangential_damping_on = p.tangential_damping;
    hc.clamp_normal_force = p.clamp_normal_force;
    HertzMindlinBatch b;
    int nb = 0;
    std::size_t contacts = 0;
    double max_overlap = st.max_overlap, max_ratio = st.max_overlap_ratio;
    auto flush = [&] {
        evaluate_hertz_mindlin_batch(b, nb, hc);
        for (int q = 0; q < nb; ++q) {
            const std::uint32_t i = b.i[q], j = b.j[q];
            const Vec3 f{b.fx[q], b.fy[q], b.fz[q]};
            force[i] += f;
            force[j] -= f;
            torque[i] += Vec3{b.tix[q], b.tiy[q], b.tiz[q]};
            torque[j] += Vec3{b.tjx[q], b.tjy[q], b.tjz[q]};
            ht[b.k[q]] = Vec3{b.hx[q], b.hy[q], b.hz[q]};
            max_overlap = std::max(max_overlap, b.overlap[q]);
            max_ratio = std::max(max_ratio, b.overlap_ratio[q]);
        }
        contacts += static_cast<std::size_t>(nb);
        nb = 0;
    };
    for (std::uint32_t i = i_begin; i < i_end; ++i) {
        const Vec3 xi = x[i];
        const double ri = rad[i];
        const std::uint32_t mi = mat[i];
        for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
            const std::uint32_t j = partner[k];
            Vec3 d = xi - x[j];
            if constexpr (Periodic) d = shift.apply(d);
            const double rj = rad[j];
            const double rsum = ri + rj;
            const double dist2 = norm2(d);
            if (dist2 >= rsum * rsum) {
                ht[k] = Vec3{};
                continue;
            }
            if (mi != m0 || mat[j] != m0) {
                // Another material pair: the composed law, as in pair_range.
                double inv_min_radius;
                const ContactState cs = pair_contact_state<Law>(s, i, j, d, dist2, v[i], inv_min_radius);
                const ContactResult r = Law::template evaluate<false>(cs, table.pair(mi, mat[j]), p, ht + k, nullptr);
                force[i] += r.force;
                force[j] -= r.force;
                torque[i] += r.torque_i;
                torque[j] += r.torque_j;
                ++contacts;
                max_overlap = std::max(max_overlap, cs.overlap);
                max_ratio = std::max(max_ratio, cs.overlap * inv_min_radius);
                continue;
            }
            b.dx[nb] = d.x;
            b.dy[nb] = d.y;
            b.dz[nb] = d.z;
            b.dist2[nb] = dist2;
            b.ri[nb] = ri;
            b.rj[nb] = rj;
            b.inv_mass_sum[nb] = inv_m[i] + inv_m[j];
            const Vec3 vr = v[i] - v[j];
            b.vx[nb] = vr.x;
            b.vy[nb] = vr.y;
            b.vz[nb] = vr.z;
            b.wix[nb] = w[i].x;
            b.wiy[nb] = w[i].y;
            b.wiz[nb] = w[i].z;
            b.wjx[nb] = w[j].x;
            b.wjy[nb] = w[j].y;
            b.wjz[nb] = w[j].z;
            b.hx[nb] = ht[k].x;
            b.hy[nb] = ht[k].y;
            b.hz[nb] = ht[k].z;
            b.i[nb] = i;
            b.j[nb] = j;
            b.k[nb] = k;
            if (++nb == HertzMindlinBatch::capacity) flush();
        }
    }
    if (nb > 0) flush();
    st.contacts += contacts;
    st.max_overlap = max_overlap;
    st.max_overlap_ratio = max_ratio;
}

template <class Law, bool WantEnergy>
void pair_range_any(const particles::ParticleStore& s, const neighbour::NeighbourList& list, PairHistory& h,
                    const InteractionTable& table, const domain::Box& box, const LawParams& p,
                    std::uint32_t b, std::uint32_t e, Vec3* f, Vec3* t, ContactStats& st) {
    if constexpr (std::is_same_v<Law, BatchedHertzMindlinLaw> && !WantEnergy) {
        if (use_batched_kernel) {
            if (box.any_periodic())
                pair_range_batched<true>(s, list, h, table, box, p, b, e, f, t, st);
            else
                pair_range_batched<false>(s, list, h, table, box, p, b, e, f, t, st);
            return;
        }
    }
    if (box.any_periodic())
        pair_range<Law, WantEnergy, true>(s, list, h, table, box, p, b, e, f, t, st);
    else
        pair_range<Law, WantEnergy, false>(s, list, h, table, box, p, b, e, f, t, st);
}

}  // namespace detail

/// Adds the contact forces (and torques, if the law has any) of all touching pairs of `list` to
/// store.force / store.torque, updates the history (zeroing pairs not touching) and returns the
/// statistics (elastic energy only when want_energy). `history` must have been prepared for this
/// list and law. Uses all OpenMP threads (omp_get_max_threads()) from parallel_min_particles particles on.
template <class Law>
ContactStats compute_pair_forces(particles::ParticleStore& store, const neighbour::NeighbourList& list,
                                 PairHistory& history, const InteractionTable& table, const domain::Box& box,
                                 const LawParams& p, ForceScratch& scratch, bool want_energy = false,
                                 std::vector<RecordedContact>* record = nullptr) {
    const std::uint32_t n = static_cast<std::uint32_t>(store.size());
    ContactStats total;
    if ((Law::needs_tangential_history && history.tangential.size() != list.pair_count()) ||
        (Law::needs_rolling_history && history.rolling.size() != list.pair_count()))
        throw std::logic_error("compute_pair_forces: PairHistory not prepared for this list and law");
    if (n == 0) return total;
#ifdef SCREWDEM_HAVE_OPENMP
    const int threads = std::min<int>(omp_get_max_threads(), static_cast<int>(n));
#else
    const int threads = 1;
#endif
    auto run = [&](std::uint32_t b, std::uint32_t e, Vec3* f, Vec3* t, ContactStats& st) {
        if (want_energy)
            detail::pair_range_any<Law, true>(store, list, history, table, box, p, b, e, f, t, st);
        else
            detail::pair_range_any<Law, false>(store, list, history, table, box, p, b, e, f, t, st);
    };
    if (threads <= 1 || n < parallel_min_particles) {
        total.record = want_energy ? record : nullptr;
        run(0, n, store.force.data(), store.torque.data(), total);
        total.record = nullptr;
        return total;
    }
#ifdef SCREWDEM_HAVE_OPENMP
    scratch.prepare(threads, n, Law::exerts_torque);
    // Ranges of equal pair count: thread t starts at the first slot whose offset reaches t P / T.
    std::vector<std::uint32_t> bounds(threads + 1, n);
    bounds[0] = 0;
    const std::uint64_t pairs = list.pair_count();
    for (int t = 1; t < threads; ++t) {
        const std::uint64_t target = pairs * static_cast<std::uint64_t>(t) / threads;
        bounds[t] = static_cast<std::uint32_t>(
            std::lower_bound(list.offset.begin(), list.offset.begin() + n, target) - list.offset.begin());
    }
    std::vector<std::vector<RecordedContact>> per_thread(want_energy && record ? threads : 0);
    for (std::size_t t = 0; t < per_thread.size(); ++t) scratch.stats[t].record = &per_thread[t];
#pragma omp parallel num_threads(threads)
    {
        const int nt = omp_get_num_threads();
        const int me = omp_get_thread_num();
        Vec3* f = me == 0 ? store.force.data() : scratch.force[me].data();
        Vec3* tq = me == 0 ? store.torque.data() : (Law::exerts_torque ? scratch.torque[me].data() : nullptr);
        for (int chunk = me; chunk < threads; chunk += nt)
            run(bounds[chunk], bounds[chunk + 1], f, tq, scratch.stats[me]);
    }
    // Deterministic reduction: for every particle, add thread buffers in thread order.
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::int64_t k = 0; k < static_cast<std::int64_t>(n); ++k) {
        for (int t = 1; t < threads; ++t) {
            store.force[k] += scratch.force[t][k];
            scratch.force[t][k] = Vec3{};
            if constexpr (Law::exerts_torque) {
                store.torque[k] += scratch.torque[t][k];
                scratch.torque[t][k] = Vec3{};
            }
        }
    }
    for (int t = 0; t < threads; ++t) total.merge(scratch.stats[t]);
    for (auto& v : per_thread) record->insert(record->end(), v.begin(), v.end());  // thread order: deterministic
    for (auto& st : scratch.stats) st.record = nullptr;
#else
    (void)scratch;
#endif
    return total;
}

}  // namespace screwdem::contact
