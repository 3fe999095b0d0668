#pragma once
/// \file
/// Particle-particle contact forces over the half neighbour list: compute_pair_forces maps the
/// request to tag types once per range and runs the one traversal (pair_traversal.hpp) with the
/// law's evaluator (pair_evaluators.hpp).

#include <algorithm>
#include <stdexcept>
#include <type_traits>

#include "screwdem/contact/pair_evaluators.hpp"
#include "screwdem/contact/pair_request.hpp"
#include "screwdem/contact/pair_traversal.hpp"

namespace screwdem::contact {

/// The law has a vectorised batch kernel (HertzMindlinBatchEvaluator).
template <class Law>
inline constexpr bool has_batch_kernel = std::is_same_v<Law, BatchedHertzMindlinLaw>;

namespace detail {

/// Runs evaluator `ev` over the candidates of slots [b, e) with the image tag of the box.
template <class Image, class Evaluator>
[[gnu::always_inline]] inline void run_evaluator(const PairSystem& sys, std::uint32_t b, std::uint32_t e, Evaluator& ev) {
    for_each_candidate<Image>(sys.store, sys.list, PeriodicShift(sys.box), b, e, ev);
}

/// The composed law on slots [b, e).
template <class Law, class Energy, class Image>
void composed_range(const PairSystem& sys, std::uint32_t b, std::uint32_t e, ForceTarget& target, ContactStats& st) {
    ForceTarget out = target;  // a local copy: its pointers stay in registers
    ComposedPairEvaluator<Law, Energy> ev{sys, out, st};
    run_evaluator<Image>(sys, b, e, ev);
    target.halo_end = out.halo_end;
}

/// The batch kernel on slots [b, e).
template <class Energy, class Image, class Writes, class Materials>
void batched_range(const PairSystem& sys, std::uint32_t b, std::uint32_t e, ForceTarget& target, ContactStats& st) {
    if (b >= e) return;
    ForceTarget out = target;  // a local copy: its pointers stay in registers
    const std::uint32_t m0 = sys.store.material[b];
    HertzMindlinBatch batch;
    const HertzMindlinConstants constants{sys.table.pair(m0, m0), sys.params};
    HertzMindlinBatchEvaluator<Energy, Writes, Materials> ev{sys, out, st, batch, constants, m0};
    run_evaluator<Image>(sys, b, e, ev);
    target.halo_end = out.halo_end;
}

}  // namespace detail

/// Adds the contact forces (and torques, if the law has any) of all touching pairs of the
/// system's list to store.force / store.torque (or sets them, with request.zero_first), updates
/// the history (zeroing pairs not touching) and returns the statistics (elastic energy and the
/// contact record only when the request asks). The history must have been prepared for this list
/// and law. Uses all OpenMP threads (omp_get_max_threads()) from parallel_min_particles particles
/// on.
///
/// `rows_done(range, b, e)` is called once per range, inside the same parallel region, as soon as
/// the pair forces on slots [b, e) are complete: a caller adds per-particle forces there (the box
/// walls) without a parallel region of its own. Ranges are numbered 0 .. omp_get_max_threads() − 1
/// (one range, 0, on the serial path); it must write only to slots [b, e). request.row_work says
/// how much it adds where, for the split into ranges.
template <class Law, class RowsDone = NoRowsDone>
ContactStats compute_pair_forces(const PairSystem& sys, ForceScratch& scratch, const PairRequest& request = {},
                                 RowsDone&& rows_done = {}) {
    if ((Law::needs_tangential_history && sys.history.tangential.size() != sys.list.pair_count()) ||
        (Law::needs_rolling_history && sys.history.rolling.size() != sys.list.pair_count()))
        throw std::logic_error("compute_pair_forces: PairHistory not prepared for this list and law");
    const auto& material = sys.store.material;
    const bool batched = has_batch_kernel<Law> && request.evaluator == PairEvaluator::fastest;
    // Only the batch kernel has a one-material variant; other laws skip the scan.
    const bool one_material = batched && !material.empty() &&
                              std::all_of(material.begin(), material.end(),
                                          [m0 = material[0]](std::uint32_t m) { return m == m0; });
    auto run_range = [&](std::uint32_t b, std::uint32_t e, ForceTarget& out, ContactStats& st) {
        with_tag<WithEnergy, WithoutEnergy>(request.wants_energy(), [&](auto energy) {
            with_tag<MinimumImage, PlainImage>(sys.box.any_periodic(), [&](auto image) {
                using Energy = decltype(energy);
                using Image = decltype(image);
                if constexpr (has_batch_kernel<Law>) {
                    if (batched) {
                        with_tag<HaloWrites, OwnedWrites>(out.halo_force != nullptr, [&](auto writes) {
                            with_tag<OneMaterial, MixedMaterials>(one_material, [&](auto materials) {
                                detail::batched_range<Energy, Image, decltype(writes), decltype(materials)>(sys, b, e,
                                                                                                            out, st);
                            });
                        });
                        return;
                    }
                }
                detail::composed_range<Law, Energy, Image>(sys, b, e, out, st);
            });
        });
    };
    return traverse_ranges<Law::exerts_torque>(sys.store, sys.list, scratch, request, run_range, rows_done);
}

}  // namespace screwdem::contact
