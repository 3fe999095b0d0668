#pragma once
/// \file
/// Particle-particle force loop over the half neighbour list, templated on the composed law
/// (HOOMD's generic loop with an inlined evaluator). Threads split the particles into ranges of
/// equal pair count. The half list holds each pair under its smaller slot (partner j > i), so a
/// range writes only to its own slots and to slots above it; a thread writes its own slots in the
/// store directly and the few partners above its range (the next range's first cell layers, since
/// slots are cell ordered) into a halo buffer, which the owning thread adds in thread order after
/// one barrier. Results are bit-identical for a given thread count (issue 7); no pass over all
/// particles is added, and one thread has no buffers at all.

#include <algorithm>
#include <cmath>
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

/// Route BatchedHertzMindlinLaw through the vectorised batch kernel on every step, sampling steps
/// included (true by default; only the tests switch it off, to compare with the scalar loop).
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
    double overlap = 0.0;    ///< overlap δ [m]
    /// Which wall (j = -1): box face 2·axis + side (0..5; side 0 is the face at domain.lo), or
    /// box_face_count + mesh index; -1 for a particle pair.
    std::int32_t wall = -1;
};

/// Number of box-face indices before the mesh indices in RecordedContact::wall.
inline constexpr std::int32_t box_face_count = 6;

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
    Vec3* force = nullptr;        ///< the store's forces
    Vec3* torque = nullptr;       ///< the store's torques (null when the law has none)
    Vec3* halo_force = nullptr;   ///< halo of this range (null with one range)
    Vec3* halo_torque = nullptr;
    std::uint32_t own_end = 0;    ///< first slot not owned by this range
    std::uint32_t halo_end = 0;   ///< 1 + largest slot written to the halo
    bool one_material = false;    ///< every particle has the same material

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
/// and 1/min(R_i, R_j) for the statistics (set_pair_geometry: one square root, one division).
template <class Law>
[[gnu::always_inline]] inline ContactState pair_contact_state(const particles::ParticleStore& s, std::uint32_t i,
                                                              std::uint32_t j, const Vec3& d, double dist2,
                                                              const Vec3& vi, double& inv_min_radius) {
    const double ri = s.radius[i], rj = s.radius[j];
    ContactState cs;
    inv_min_radius = set_pair_geometry(cs, d, dist2, ri, rj, s.inverse_mass[i] + s.inverse_mass[j]);
    cs.relative_velocity = vi - s.velocity[j];
    if constexpr (Law::exerts_torque) {
        cs.omega_i = s.angular_velocity[i];
        cs.omega_j = s.angular_velocity[j];
    }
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
                std::uint32_t i_begin, std::uint32_t i_end, ForceTarget& target, ContactStats& st) {
    ForceTarget out = target;  // a local copy: its pointers stay in registers
    Vec3* force = out.force;
    Vec3* torque = out.torque;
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
            if constexpr (Law::exerts_torque) {
                ti += r.torque_i;
                out.partner(j, r.force, r.torque_j);
            } else {
                out.partner(j, r.force);
            }
            ++contacts;
            max_overlap = std::max(max_overlap, cs.overlap);
            max_ratio = std::max(max_ratio, cs.overlap * inv_min_radius);
            if constexpr (WantEnergy) {
                energy += r.energy;
                if (st.record) st.record->push_back({i, j, xi - cs.normal * (ri - 0.5 * cs.overlap), r.force, cs.overlap, -1});
            }
        }
        force[i] += fi;
        if constexpr (Law::exerts_torque) torque[i] += ti;
    }
    target.halo_end = out.halo_end;
    st.contacts += contacts;
    st.max_overlap = max_overlap;
    st.max_overlap_ratio = max_ratio;
    st.elastic_energy += energy;
}

/// The law the batch kernel implements (hertz_mindlin_batch.hpp).
using BatchedHertzMindlinLaw = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, NoRolling, NoCohesion>;

/// The batch kernel's constants for one material pair.
inline HertzMindlinConstants batch_constants(const PairCoefficients& c0, const LawParams& p) { return {c0, p}; }

/// Adds the batch's results to the particles (in batch order) and writes back its histories.
template <bool Halo>
[[gnu::always_inline]] inline void scatter_batch(const HertzMindlinBatch& b, int nb, ForceTarget& out, Vec3* ht,
                                                 double& max_overlap, double& max_ratio) {
    Vec3* force = out.force;
    Vec3* torque = out.torque;
    for (int q = 0; q < nb; ++q) {
        const std::uint32_t i = b.i[q], j = b.j[q];
        const Vec3 f{b.fx[q], b.fy[q], b.fz[q]};
        force[i] += f;
        torque[i] += Vec3{b.tix[q], b.tiy[q], b.tiz[q]};
        if constexpr (Halo) {
            out.partner(j, f, Vec3{b.tjx[q], b.tjy[q], b.tjz[q]});
        } else {  // one range: every partner is owned (no compare in the hottest loop)
            force[j] -= f;
            torque[j] += Vec3{b.tjx[q], b.tjy[q], b.tjz[q]};
        }
        ht[b.k[q]] = Vec3{b.hx[q], b.hy[q], b.hz[q]};
        max_overlap = std::max(max_overlap, b.overlap[q]);
        max_ratio = std::max(max_ratio, b.overlap_ratio[q]);
    }
}

/// Appends the batch's contacts to `record` (sampling steps): contact point x_i − n (R_i − δ/2)
/// and the force on i, as pair_range records them.
inline void record_batch(const HertzMindlinBatch& b, int nb, const Vec3* x, std::vector<RecordedContact>& record) {
    for (int q = 0; q < nb; ++q) {
        const Vec3 d{b.dx[q], b.dy[q], b.dz[q]};
        const double lever = (b.ri[q] - 0.5 * b.overlap[q]) / std::sqrt(b.dist2[q]);
        record.push_back({b.i[q], b.j[q], x[b.i[q]] - d * lever, Vec3{b.fx[q], b.fy[q], b.fz[q]}, b.overlap[q], -1});
    }
}

/// Fills the batch's velocity inputs (1/m_i + 1/m_j, v_i − v_j, ω_i, ω_j) of pairs [0, nb) from
/// their slots: one loop of independent loads, run only for the kept (touching) pairs.
[[gnu::always_inline]] inline void gather_batch_velocities(HertzMindlinBatch& b, int nb, const Vec3* v, const Vec3* w,
                                                           const double* inv_m) {
    for (int q = 0; q < nb; ++q) {
        const std::uint32_t i = b.i[q], j = b.j[q];
        b.inv_mass_sum[q] = inv_m[i] + inv_m[j];
        const Vec3 vr = v[i] - v[j];
        b.vx[q] = vr.x;
        b.vy[q] = vr.y;
        b.vz[q] = vr.z;
        b.wix[q] = w[i].x;
        b.wiy[q] = w[i].y;
        b.wiz[q] = w[i].z;
        b.wjx[q] = w[j].x;
        b.wjy[q] = w[j].y;
        b.wjz[q] = w[j].z;
    }
}

/// pair_range for BatchedHertzMindlinLaw, on every step (with WantEnergy on sampling steps, whose
/// energies and contact records are read off the evaluated batch: the forces are the same bits as
/// on any other step). Touching pairs whose two particles have
/// the material of slot i_begin are gathered into a batch and evaluated vectorised; pairs of other
/// materials take the composed law one by one. Forces are scattered in batch order, so the result
/// equals the scalar loop's to rounding (not bit for bit) and is deterministic for a thread count.
///
/// OneMaterial (every particle has the same material: the common case, and the reference
/// benchmarks): no material test, and no branch on "touching" either. Every candidate pair is
/// written into the next batch slot and the slot is kept only if the pair touches
/// (nb += touching); on a dense bed about a fifth of the candidates are apart, in no pattern a
/// branch predictor can learn (removing the branch: 1.30x on the box). In both variants a slot's
/// history is copied in and zeroed in the list (a touching pair gets its new value back from the
/// batch), and velocities are gathered only for the kept pairs, in a loop of independent loads
/// before the kernel.
template <bool Periodic, bool Halo, bool OneMaterial, bool WantEnergy>
void pair_range_batched(const particles::ParticleStore& s, const neighbour::NeighbourList& list, PairHistory& h,
                        const InteractionTable& table, const domain::Box& box, const LawParams& p,
                        std::uint32_t i_begin, std::uint32_t i_end, ForceTarget& target, ContactStats& st) {
    using Law = BatchedHertzMindlinLaw;
    ForceTarget out = target;  // a local copy: its pointers stay in registers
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
    const HertzMindlinConstants hc = batch_constants(table.pair(m0, m0), p);
    HertzMindlinBatch b;
    int nb = 0;
    std::size_t contacts = 0;
    double max_overlap = st.max_overlap, max_ratio = st.max_overlap_ratio, energy = 0.0;
    auto flush = [&] {
        gather_batch_velocities(b, nb, v, w, inv_m);
        evaluate_hertz_mindlin_batch(b, nb, hc);
        if constexpr (WantEnergy) {
            energy += hertz_mindlin_batch_energy(b, nb, hc);
            if (st.record) record_batch(b, nb, x, *st.record);
        }
        scatter_batch<Halo>(b, nb, out, ht, max_overlap, max_ratio);
        contacts += static_cast<std::size_t>(nb);
        nb = 0;
    };
    constexpr std::uint32_t prefetch_distance = 16;
    const std::uint32_t last_pair = off[i_end] > 0 ? off[i_end] - 1 : 0;
    for (std::uint32_t i = i_begin; i < i_end; ++i) {
        const Vec3 xi = x[i];
        const double ri = rad[i];
        const std::uint32_t mi = mat[i];
        for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
            const std::uint32_t j = partner[k];
            // Position and radius of the partner a few pairs ahead (large beds: outside the cache).
            const std::uint32_t ahead = partner[std::min(k + prefetch_distance, last_pair)];
            __builtin_prefetch(x + ahead);
            __builtin_prefetch(rad + ahead);
            Vec3 d = xi - x[j];
            if constexpr (Periodic) d = shift.apply(d);
            const double rj = rad[j];
            const double rsum = ri + rj;
            const double dist2 = norm2(d);
            const bool touching = dist2 < rsum * rsum;
            if constexpr (!OneMaterial) {
                if (!touching) {
                    ht[k] = Vec3{};
                    continue;
                }
                if (mi != m0 || mat[j] != m0) {
                    // Another material pair: the composed law, as in pair_range.
                    double inv_min_radius;
                    const ContactState cs = pair_contact_state<Law>(s, i, j, d, dist2, v[i], inv_min_radius);
                    const ContactResult r =
                        Law::template evaluate<WantEnergy>(cs, table.pair(mi, mat[j]), p, ht + k, nullptr);
                    out.force[i] += r.force;
                    out.torque[i] += r.torque_i;
                    out.partner(j, r.force, r.torque_j);
                    ++contacts;
                    max_overlap = std::max(max_overlap, cs.overlap);
                    max_ratio = std::max(max_ratio, cs.overlap * inv_min_radius);
                    if constexpr (WantEnergy) {
                        energy += r.energy;
                        if (st.record) st.record->push_back({i, j, xi - cs.normal * (ri - 0.5 * cs.overlap), r.force, cs.overlap, -1});
                    }
                    continue;
                }
            }
            b.dx[nb] = d.x;
            b.dy[nb] = d.y;
            b.dz[nb] = d.z;
            b.dist2[nb] = dist2;
            b.ri[nb] = ri;
            b.rj[nb] = rj;
            const Vec3 hk = ht[k];
            b.hx[nb] = hk.x;
            b.hy[nb] = hk.y;
            b.hz[nb] = hk.z;
            ht[k] = Vec3{};
            b.i[nb] = i;
            b.j[nb] = j;
            b.k[nb] = k;
            // The flush reads v, ω of j and updates its force and torque; on large beds these
            // lines are outside the core's cache, so ask for them now, a batch ahead.
            __builtin_prefetch(v + j);
            __builtin_prefetch(w + j);
            __builtin_prefetch(out.force + j, 1);
            __builtin_prefetch(out.torque + j, 1);
            nb += OneMaterial ? static_cast<int>(touching) : 1;
            if (nb == HertzMindlinBatch::capacity) flush();
        }
    }
    if (nb > 0) flush();
    target.halo_end = out.halo_end;
    st.contacts += contacts;
    st.max_overlap = max_overlap;
    st.max_overlap_ratio = max_ratio;
    st.elastic_energy += energy;
}

/// The pair_range_batched instance for this range: minimum image, halo and material variant.
template <bool Periodic, bool Halo, bool WantEnergy>
void pair_range_batched_any(const particles::ParticleStore& s, const neighbour::NeighbourList& list, PairHistory& h,
                            const InteractionTable& table, const domain::Box& box, const LawParams& p,
                            std::uint32_t b, std::uint32_t e, ForceTarget& f, ContactStats& st) {
    if (f.one_material)
        pair_range_batched<Periodic, Halo, true, WantEnergy>(s, list, h, table, box, p, b, e, f, st);
    else
        pair_range_batched<Periodic, Halo, false, WantEnergy>(s, list, h, table, box, p, b, e, f, st);
}

template <class Law, bool WantEnergy>
void pair_range_any(const particles::ParticleStore& s, const neighbour::NeighbourList& list, PairHistory& h,
                    const InteractionTable& table, const domain::Box& box, const LawParams& p,
                    std::uint32_t b, std::uint32_t e, ForceTarget& f, ContactStats& st) {
    if constexpr (std::is_same_v<Law, BatchedHertzMindlinLaw>) {
        if (use_batched_kernel) {
            const bool halo = f.halo_force != nullptr;
            if (box.any_periodic())
                halo ? pair_range_batched_any<true, true, WantEnergy>(s, list, h, table, box, p, b, e, f, st)
                     : pair_range_batched_any<true, false, WantEnergy>(s, list, h, table, box, p, b, e, f, st);
            else
                halo ? pair_range_batched_any<false, true, WantEnergy>(s, list, h, table, box, p, b, e, f, st)
                     : pair_range_batched_any<false, false, WantEnergy>(s, list, h, table, box, p, b, e, f, st);
            return;
        }
    }
    if (box.any_periodic())
        pair_range<Law, WantEnergy, true>(s, list, h, table, box, p, b, e, f, st);
    else
        pair_range<Law, WantEnergy, false>(s, list, h, table, box, p, b, e, f, st);
}

}  // namespace detail

/// Does nothing: the default "rows done" step of compute_pair_forces.
struct NoRowsDone {
    void operator()(int, std::uint32_t, std::uint32_t) const {}
};

/// Work that compute_pair_forces' rows_done adds per slot (the box walls' candidates), so that the
/// ranges balance pairs and this work together: each of the `count` sorted `slots` costs as much
/// as `weight` candidate pairs.
struct RowWork {
    const std::uint32_t* slots = nullptr;
    std::size_t count = 0;
    double weight = 0.0;
};

/// Adds the contact forces (and torques, if the law has any) of all touching pairs of `list` to
/// store.force / store.torque (or, with zero_first, sets them to those: the zeroing then happens
/// inside the threads' own ranges instead of a separate pass), updates the history (zeroing pairs
/// not touching) and returns the statistics (elastic energy only when want_energy). `history` must
/// have been prepared for this list and law. Uses all OpenMP threads (omp_get_max_threads()) from
/// parallel_min_particles particles on.
///
/// `rows_done(range, b, e)` is called once per range, inside the same parallel region, as soon as
/// the pair forces on slots [b, e) are complete (own pairs and the halos of the ranges below): a
/// caller adds per-particle forces there (the box walls) without a parallel region of its own, so a
/// step has one fork and join fewer. Ranges are numbered 0 .. omp_get_max_threads() − 1 (one range,
/// 0, on the serial path); it must write only to slots [b, e). `row_work` says how much it adds
/// where, for the split into ranges.
template <class Law, class RowsDone = NoRowsDone>
ContactStats compute_pair_forces(particles::ParticleStore& store, const neighbour::NeighbourList& list,
                                 PairHistory& history, const InteractionTable& table, const domain::Box& box,
                                 const LawParams& p, ForceScratch& scratch, bool want_energy = false,
                                 std::vector<RecordedContact>* record = nullptr, bool zero_first = false,
                                 RowsDone&& rows_done = {}, const RowWork& row_work = {}) {
    const std::uint32_t n = static_cast<std::uint32_t>(store.size());
    ContactStats total;
    if ((Law::needs_tangential_history && history.tangential.size() != list.pair_count()) ||
        (Law::needs_rolling_history && history.rolling.size() != list.pair_count()))
        throw std::logic_error("compute_pair_forces: PairHistory not prepared for this list and law");
    if (n == 0) {
        rows_done(0, 0u, 0u);
        return total;
    }
    Vec3* force = store.force.data();
    Vec3* torque = Law::exerts_torque ? store.torque.data() : nullptr;
    // Only the batch kernel has a one-material variant; other laws skip the scan.
    bool one_material = false;
    if constexpr (std::is_same_v<Law, detail::BatchedHertzMindlinLaw>) {
        const std::uint32_t m0 = store.material[0];
        one_material = use_batched_kernel && std::all_of(store.material.begin(), store.material.end(),
                                                         [m0](std::uint32_t m) { return m == m0; });
    }
    auto zero = [&](std::uint32_t b, std::uint32_t e) {
        if (!zero_first) return;
        std::fill(force + b, force + e, Vec3{});
        if (torque) std::fill(torque + b, torque + e, Vec3{});
    };
    auto run = [&](std::uint32_t b, std::uint32_t e, ForceTarget& out, ContactStats& st) {
        if (want_energy)
            detail::pair_range_any<Law, true>(store, list, history, table, box, p, b, e, out, st);
        else
            detail::pair_range_any<Law, false>(store, list, history, table, box, p, b, e, out, st);
    };
#ifdef SCREWDEM_HAVE_OPENMP
    const int ranges = std::min<int>(omp_get_max_threads(), static_cast<int>(n));
#else
    const int ranges = 1;
#endif
    if (ranges <= 1 || n < parallel_min_particles) {
        zero(0, n);
        ForceTarget out{force, torque, nullptr, nullptr, n, 0, one_material};
        total.record = want_energy ? record : nullptr;
        run(0, n, out, total);
        total.record = nullptr;
        rows_done(0, 0u, n);
        return total;
    }
#ifdef SCREWDEM_HAVE_OPENMP
    scratch.prepare(ranges, n, Law::exerts_torque);
    // Ranges of equal work: range c starts at the first slot where the work before it (candidate
    // pairs, plus the rows_done work) reaches c W / C. Depends on the list only: deterministic.
    std::vector<std::uint32_t> bounds(ranges + 1, n);
    bounds[0] = 0;
    const std::uint32_t* work_end = row_work.slots + row_work.count;
    auto work_before = [&](std::uint32_t i) {  // monotone in i
        const double extra = row_work.count == 0 ? 0.0
                                                 : static_cast<double>(std::lower_bound(row_work.slots, work_end, i) -
                                                                       row_work.slots);
        return static_cast<double>(list.offset[i]) + row_work.weight * extra;
    };
    const double work = work_before(n);
    for (int c = 1; c < ranges; ++c) {
        const double target = std::floor(work * c / ranges);  // integer for pairs alone, as before
        std::uint32_t lo = bounds[c - 1], hi = n;  // first slot with work_before >= target
        while (lo < hi) {
            const std::uint32_t mid = lo + (hi - lo) / 2;
            if (work_before(mid) < target) lo = mid + 1;
            else hi = mid;
        }
        bounds[c] = lo;
    }
    std::vector<std::vector<RecordedContact>> per_range(want_energy && record ? ranges : 0);
    for (std::size_t c = 0; c < per_range.size(); ++c) scratch.stats[c].record = &per_range[c];
#pragma omp parallel num_threads(ranges)
    {
        const int nt = omp_get_num_threads();
        const int me = omp_get_thread_num();
        for (int c = me; c < ranges; c += nt) {
            zero(bounds[c], bounds[c + 1]);
            const bool last = c + 1 == ranges;
            ForceTarget out{force, torque, last ? nullptr : scratch.force[c].data(),
                            last || !torque ? nullptr : scratch.torque[c].data(), bounds[c + 1], 0,
                            one_material};
            run(bounds[c], bounds[c + 1], out, scratch.stats[c]);
            scratch.halo_end[c] = out.halo_end;
        }
#pragma omp barrier
        // Each range adds the halos of the ranges below it, in range order (deterministic), and
        // leaves the buffers zero.
        for (int c = me; c < ranges; c += nt)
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
        for (int c = me; c < ranges; c += nt) rows_done(c, bounds[c], bounds[c + 1]);
    }
    for (int c = 0; c < ranges; ++c) total.merge(scratch.stats[c]);
    for (auto& v : per_range) record->insert(record->end(), v.begin(), v.end());  // range order: deterministic
    for (auto& st : scratch.stats) st.record = nullptr;
#else
    (void)scratch;
#endif
    return total;
}

}  // namespace screwdem::contact
