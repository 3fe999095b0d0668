#pragma once
/// \file
/// What one particle-pair force evaluation is asked for (PairRequest), what it returns
/// (ContactStats, RecordedContact), and the tag types the request is mapped to once per range,
/// so the pair loops take types, not bools (Cabana's tag arguments): energy or not, minimum image
/// or not, halo writes or not, one material or several.

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "screwdem/core/vec3.hpp"

namespace screwdem::contact {

/// One contact as applied in a force evaluation, recorded on sampling steps for coarse-graining
/// (contact stress needs each contact's force and branch).
struct RecordedContact {
    std::uint32_t i = 0;   ///< slot of the particle
    std::int64_t j = -1;   ///< slot of the partner, -1 for a wall
    Vec3 point;            ///< contact point [m] (for walls: on the wall surface)
    Vec3 force_on_i;       ///< force on particle i [N]
    double overlap = 0.0;  ///< overlap δ [m]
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

/// Work that the traversal's rows_done callback adds per slot (the box walls' candidates), so that
/// the ranges balance pairs and this work together: each of the `count` sorted `slots` costs as
/// much as `weight` candidate pairs.
struct RowWork {
    const std::uint32_t* slots = nullptr;
    std::size_t count = 0;
    double weight = 0.0;
};

/// Which evaluator serves the pairs of a law that has a vectorised batch kernel besides the
/// composed law (today BatchedHertzMindlinLaw; pair_evaluators.hpp).
enum class PairEvaluator {
    fastest,   ///< the batch kernel where the law has one (every production step)
    composed,  ///< the composed law one contact at a time (the reference the tests compare with)
};

/// What one pair-force evaluation is asked to do besides the forces.
struct PairRequest {
    bool energy = false;  ///< add the elastic energy to ContactStats::elastic_energy
    /// Where to append every contact (null: none); a record implies `energy`.
    std::vector<RecordedContact>* record = nullptr;
    /// Set the forces (and torques) to the pair forces instead of adding to them: the zeroing is
    /// done inside the threads' own ranges instead of a separate pass.
    bool zero_first = false;
    PairEvaluator evaluator = PairEvaluator::fastest;  ///< which evaluator (for tests)
    RowWork row_work{};  ///< the rows_done callback's extra work per slot, for the split into ranges

    /// Energy is computed (asked for, or implied by a record).
    bool wants_energy() const { return energy || record != nullptr; }
};

/// Tag: the evaluation adds elastic energies and records contacts.
struct WithEnergy : std::true_type {};
/// Tag: forces only (every step that nobody samples).
struct WithoutEnergy : std::false_type {};
/// Tag: some axis is periodic, separations take the minimum image.
struct MinimumImage : std::true_type {};
/// Tag: no periodic axis.
struct PlainImage : std::false_type {};
/// Tag: the range has partners above its end (several ranges), written through the halo buffers.
struct HaloWrites : std::true_type {};
/// Tag: one range owns every slot (no compare in the hottest loop).
struct OwnedWrites : std::false_type {};
/// Tag: every particle has one material (uniform coefficients, no material test).
struct OneMaterial : std::true_type {};
/// Tag: particles of several materials.
struct MixedMaterials : std::false_type {};

/// Calls f(On{}) when `on`, else f(Off{}): a run-time choice mapped to a tag type, once.
template <class On, class Off, class F>
[[gnu::always_inline]] inline void with_tag(bool on, F&& f) {
    if (on) f(On{});
    else f(Off{});
}

}  // namespace screwdem::contact
