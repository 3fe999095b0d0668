#pragma once
/// \file
/// The contact history component: per-contact law state (tangential spring ξ, rolling spring
/// torque M_k) in one array per ingredient, one entry per contact key. Particle pairs key it by
/// position in NeighbourList::partner (history[k] belongs to the pair (i, partner[k])), the box's
/// plane walls by box_faces · slot + 2 · axis + (0 lower, 1 upper). Only the arrays the composed
/// law asks for are allocated (DEM-Engine "ingredients"). A key that is not touching has zero
/// history. Keys change at rebuilds, sorts, insertion, removal and restarts; one transfer,
/// ContactHistory::transfer with a neighbour::HistoryRemap, carries the values by stable ids.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "screwdem/contact/pair_request.hpp"
#include "screwdem/core/vec3.hpp"
#include "screwdem/neighbour/pair_history.hpp"

namespace screwdem::contact {

/// Entries of the box-wall history per particle: one per face of the box.
inline constexpr std::size_t box_faces = static_cast<std::size_t>(box_face_count);

/// History of one kind of contact (see the file comment); both ξ and M_k are antisymmetric.
struct ContactHistory {
    std::vector<Vec3> tangential;  ///< ξ [m], accumulated tangential displacement of i relative to j
    std::vector<Vec3> rolling;     ///< M_k [N m], EPSD spring torque on i

    /// Sizes the arrays the law needs to `entries` (zeroing new ones) and frees the others.
    template <class Law>
    void prepare(std::size_t entries) {
        prepare(entries, Law::needs_tangential_history, Law::needs_rolling_history);
    }
    /// Same with explicit needs.
    void prepare(std::size_t entries, bool need_tangential, bool need_rolling);

    /// Moves every allocated array from the source keys of `remap` to its target keys: a value
    /// follows its key (negated when the pair's orientation flipped), new keys start at zero. On
    /// the remap's id-lookup path a key whose values are all zero is not carried (stays +0).
    void transfer(const neighbour::HistoryRemap& remap);

    /// Doubles per record in a checkpoint: 3 per allocated ingredient of `Law` (ξ, then M_k).
    template <class Law>
    static constexpr std::uint32_t values_per_record() {
        return 3 * (Law::needs_tangential_history + Law::needs_rolling_history);
    }
    /// Appends the values of entry k (ξ, then M_k, those allocated) to `out`.
    void append_record(std::size_t k, std::vector<double>& out) const;
    /// `records` entries read from `values` (`per` doubles each, ξ then M_k, per at least 3 per
    /// need) into the arrays the needs name.
    static ContactHistory of_records(const std::vector<double>& values, std::size_t per, std::size_t records,
                                     bool need_tangential, bool need_rolling);

    /// Heap bytes of the arrays.
    std::size_t memory_bytes() const { return sizeof(Vec3) * (tangential.capacity() + rolling.capacity()); }
};

/// History of particle-particle contacts, keyed by position in NeighbourList::partner.
using PairHistory = ContactHistory;
/// History of contacts with the box's plane faces, keyed by box_faces · slot + face. The
/// simulation transfers it with HistoryRemap::particles when the slots change.
using WallHistory = ContactHistory;

}  // namespace screwdem::contact
