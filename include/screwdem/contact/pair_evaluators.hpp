#pragma once
/// \file
/// The evaluators that plug into the pair traversal (pair_traversal.hpp, for_each_candidate): what
/// a touching pair does to forces, torques, history and statistics.
///
/// - ComposedPairEvaluator<Law, Energy>: any composed law (contact_law.hpp), one contact at a time;
///   a row's forces on i accumulate in registers and are written once.
/// - HertzMindlinBatchEvaluator<Energy, Writes, Materials>: BatchedHertzMindlinLaw through the
///   vectorised batch kernel (hertz_mindlin_batch.hpp), whose lanes run the same composed-law code.
///
/// A new contact law needs no evaluator: compose it from slots (contact_law.hpp) and register it
/// where the laws are instantiated (src/sim/dynamics.cpp); ComposedPairEvaluator serves it. A law
/// with a kernel of its own gets an evaluator with the hooks of for_each_candidate, named in
/// compute_pair_forces (pair_forces.hpp).

#include <algorithm>
#include <cstdint>
#include <vector>

#include "screwdem/contact/contact_law.hpp"
#include "screwdem/contact/hertz_mindlin_batch.hpp"
#include "screwdem/contact/history.hpp"
#include "screwdem/contact/interaction_table.hpp"
#include "screwdem/contact/pair_request.hpp"
#include "screwdem/contact/pair_traversal.hpp"

namespace screwdem::contact {

/// The data one pair-force evaluation reads and writes.
struct PairSystem {
    particles::ParticleStore& store;       ///< particles (forces and torques are written)
    const neighbour::NeighbourList& list;  ///< half neighbour list
    PairHistory& history;                  ///< per-pair history, prepared for this list and law
    const InteractionTable& table;         ///< coefficients per material pair
    const domain::Box& box;                ///< domain (periodic axes)
    const LawParams& params;               ///< run options of the law
};

/// The law the batch kernel implements (hertz_mindlin_batch.hpp).
using BatchedHertzMindlinLaw = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, NoRolling, NoCohesion>;

namespace detail {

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

/// A range's statistics, kept in registers and written once.
struct RangeTally {
    std::size_t contacts = 0;
    double max_overlap = 0.0;
    double max_ratio = 0.0;
    double energy = 0.0;

    explicit RangeTally(const ContactStats& st) : max_overlap(st.max_overlap), max_ratio(st.max_overlap_ratio) {}
    void write(ContactStats& st) const {
        st.contacts += contacts;
        st.max_overlap = max_overlap;
        st.max_overlap_ratio = max_ratio;
        st.elastic_energy += energy;
    }
};

/// The composed law on the touching pair (i, j) at list position k: the result, with the
/// statistics (and, with energy, the energy and the record) added to `t` and `st`.
template <class Law, class Energy>
[[gnu::always_inline]] inline ContactResult composed_contact(const PairSystem& sys, Vec3* ht, Vec3* hr, std::uint32_t i,
                                                             std::uint32_t j, std::uint32_t k, const Vec3& d,
                                                             double dist2, const Vec3& xi, const Vec3& vi, double ri,
                                                             std::uint32_t mi, RangeTally& t, ContactStats& st) {
    double inv_min_radius;
    const ContactState cs = pair_contact_state<Law>(sys.store, i, j, d, dist2, vi, inv_min_radius);
    const ContactResult r = Law::template evaluate<Energy::value>(cs, sys.table.pair(mi, sys.store.material[j]),
                                                                  sys.params,
                                                                  Law::needs_tangential_history ? ht + k : nullptr,
                                                                  Law::needs_rolling_history ? hr + k : nullptr);
    ++t.contacts;
    t.max_overlap = std::max(t.max_overlap, cs.overlap);
    t.max_ratio = std::max(t.max_ratio, cs.overlap * inv_min_radius);
    if constexpr (Energy::value) {
        t.energy += r.energy;
        if (st.record) st.record->push_back({i, j, xi - cs.normal * (ri - 0.5 * cs.overlap), r.force, cs.overlap, -1});
    }
    return r;
}

}  // namespace detail

/// Any composed law, one contact at a time (per touching pair one square root and one division).
template <class Law, class Energy>
struct ComposedPairEvaluator {
    static constexpr std::uint32_t prefetch_distance = 0;

    const PairSystem& sys;
    ForceTarget& out;
    ContactStats& st;
    const Vec3* v = sys.store.velocity.data();
    const std::uint32_t* mat = sys.store.material.data();
    Vec3* ht = Law::needs_tangential_history ? sys.history.tangential.data() : nullptr;
    Vec3* hr = Law::needs_rolling_history ? sys.history.rolling.data() : nullptr;
    detail::RangeTally tally{st};
    Vec3 xi{}, vi{}, fi{}, ti{};
    double ri = 0.0;
    std::uint32_t mi = 0;

    [[gnu::always_inline]] void begin_row(std::uint32_t i, const Vec3& x, double r) {
        xi = x;
        vi = v[i];
        ri = r;
        mi = mat[i];
        fi = ti = Vec3{};
    }
    [[gnu::always_inline]] void candidate(std::uint32_t i, std::uint32_t j, std::uint32_t k, const Vec3& d,
                                          double dist2, double rj) {
        const double rsum = ri + rj;
        if (dist2 >= rsum * rsum) {  // apart: the contact (if any) ended
            if constexpr (Law::needs_tangential_history) ht[k] = Vec3{};
            if constexpr (Law::needs_rolling_history) hr[k] = Vec3{};
            return;
        }
        const ContactResult r = detail::composed_contact<Law, Energy>(sys, ht, hr, i, j, k, d, dist2, xi, vi, ri, mi,
                                                                      tally, st);
        fi += r.force;
        if constexpr (Law::exerts_torque) {
            ti += r.torque_i;
            out.partner(j, r.force, r.torque_j);
        } else {
            out.partner(j, r.force);
        }
    }
    [[gnu::always_inline]] void end_row(std::uint32_t i) {
        out.force[i] += fi;
        if constexpr (Law::exerts_torque) out.torque[i] += ti;
    }
    [[gnu::always_inline]] void finish() { tally.write(st); }
};

namespace detail {

/// Adds the batch's results to the particles (in batch order) and writes back its histories.
template <class Writes>
[[gnu::always_inline]] inline void scatter_batch(const HertzMindlinBatch& b, int nb, ForceTarget& out, Vec3* ht,
                                                 double& max_overlap, double& max_ratio) {
    Vec3* force = out.force;
    Vec3* torque = out.torque;
    for (int q = 0; q < nb; ++q) {
        const std::uint32_t i = b.i[q], j = b.j[q];
        const Vec3 f{b.fx[q], b.fy[q], b.fz[q]};
        force[i] += f;
        torque[i] += Vec3{b.tix[q], b.tiy[q], b.tiz[q]};
        if constexpr (Writes::value) {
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

/// What one flush adds to a range's statistics.
struct BatchTally {
    std::size_t contacts = 0;
    double energy = 0.0;
    double max_overlap = 0.0;
    double max_ratio = 0.0;
};

/// Evaluates batch pairs [0, nb) and scatters them (with energy: adds their energy and appends
/// them to `record`). Not inlined: the candidate loop stays small, and the evaluator's state,
/// passed by value, stays in registers there.
template <class Energy, class Writes>
[[gnu::noinline]] BatchTally flush_batch(HertzMindlinBatch& b, int nb, const HertzMindlinConstants& hc,
                                         ForceTarget& out, Vec3* ht, const Vec3* v, const Vec3* w, const double* inv_m,
                                         const Vec3* x, std::vector<RecordedContact>* record) {
    BatchTally t;
    gather_batch_velocities(b, nb, v, w, inv_m);
    evaluate_hertz_mindlin_batch(b, nb, hc);
    if constexpr (Energy::value) {
        t.energy = hertz_mindlin_batch_energy(b, nb, hc);
        if (record) record_batch(b, nb, x, *record);
    }
    scatter_batch<Writes>(b, nb, out, ht, t.max_overlap, t.max_ratio);
    t.contacts = static_cast<std::size_t>(nb);
    return t;
}

}  // namespace detail

/// BatchedHertzMindlinLaw through the batch kernel, on every step (with energy on sampling steps,
/// whose energies and contact records are read off the evaluated batch: the forces are the same
/// bits as on any other step). Touching pairs whose two particles have the material of the
/// range's first slot are gathered into a batch and evaluated vectorised; pairs of other materials
/// take the composed law one by one. Forces are scattered in batch order; deterministic for a
/// thread count.
///
/// OneMaterial (the common case, and the reference benchmarks): no material test, and no branch
/// on "touching" either. Every candidate pair is written into the next batch slot and the slot is
/// kept only if the pair touches (nb += touching); on a dense bed about a fifth of the candidates
/// are apart, in no pattern a branch predictor can learn (removing the branch: 1.30x on the box).
/// In both variants a slot's history is copied in and zeroed in the list (a touching pair gets its
/// new value back from the batch), and velocities are gathered only for the kept pairs, in a loop
/// of independent loads before the kernel.
template <class Energy, class Writes, class Materials>
struct HertzMindlinBatchEvaluator {
    using Law = BatchedHertzMindlinLaw;
    static constexpr std::uint32_t prefetch_distance = 16;

    const PairSystem& sys;
    ForceTarget& out;
    ContactStats& st;
    HertzMindlinBatch& b;
    const HertzMindlinConstants& hc;  ///< of the material pair (m0, m0)
    const std::uint32_t m0;
    const Vec3* x = sys.store.position.data();
    const Vec3* v = sys.store.velocity.data();
    const Vec3* w = sys.store.angular_velocity.data();
    const double* inv_m = sys.store.inverse_mass.data();
    const std::uint32_t* mat = sys.store.material.data();
    Vec3* ht = sys.history.tangential.data();
    detail::RangeTally tally{st};
    int nb = 0;
    Vec3 xi{};
    double ri = 0.0;
    std::uint32_t mi = 0;

    [[gnu::always_inline]] void begin_row(std::uint32_t i, const Vec3& x_i, double r) {
        xi = x_i;
        ri = r;
        mi = mat[i];
    }
    [[gnu::always_inline]] void candidate(std::uint32_t i, std::uint32_t j, std::uint32_t k, const Vec3& d,
                                          double dist2, double rj) {
        const double rsum = ri + rj;
        const bool touching = dist2 < rsum * rsum;
        if constexpr (!Materials::value) {
            if (!touching) {
                ht[k] = Vec3{};
                return;
            }
            if (mi != m0 || mat[j] != m0) {  // another material pair: the composed law
                const ContactResult r = detail::composed_contact<Law, Energy>(sys, ht, nullptr, i, j, k, d, dist2, xi,
                                                                              v[i], ri, mi, tally, st);
                out.force[i] += r.force;
                out.torque[i] += r.torque_i;
                out.partner(j, r.force, r.torque_j);
                return;
            }
        }
        push(i, j, k, d, dist2, rj);
        nb += Materials::value ? static_cast<int>(touching) : 1;
        if (nb == HertzMindlinBatch::capacity) flush();
    }
    [[gnu::always_inline]] void end_row(std::uint32_t) {}
    [[gnu::always_inline]] void finish() {
        if (nb > 0) flush();
        tally.write(st);
    }

    /// Writes the candidate into batch slot nb (kept only if nb is then advanced).
    [[gnu::always_inline]] void push(std::uint32_t i, std::uint32_t j, std::uint32_t k, const Vec3& d, double dist2,
                                     double rj) {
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
        // The flush reads v, ω of j and updates its force and torque; on large beds these lines
        // are outside the core's cache, so ask for them now, a batch ahead.
        __builtin_prefetch(v + j);
        __builtin_prefetch(w + j);
        __builtin_prefetch(out.force + j, 1);
        __builtin_prefetch(out.torque + j, 1);
    }
    [[gnu::always_inline]] void flush() {
        const detail::BatchTally f = detail::flush_batch<Energy, Writes>(b, nb, hc, out, ht, v, w, inv_m, x, st.record);
        tally.contacts += f.contacts;
        tally.energy += f.energy;
        tally.max_overlap = std::max(tally.max_overlap, f.max_overlap);
        tally.max_ratio = std::max(tally.max_ratio, f.max_ratio);
        nb = 0;
    }
};

}  // namespace screwdem::contact
