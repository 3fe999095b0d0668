// The parts of the Verlet list that change it without a full build: the movers' own wider
// search (kinematic skins), the partial renewal of the few particles past their allowance, and
// the list following renumbered, removed and appended slots.
#include <algorithm>
#include <cmath>
#include <span>
#include <unordered_map>
#include <utility>

#include "screwdem/neighbour/verlet_neighbours.hpp"

namespace screwdem::neighbour {

namespace {

using SlotPair = std::pair<std::uint32_t, std::uint32_t>;

/// Merges extra (row, partner) pairs, none already in `list`, into its ascending rows.
void merge_pairs(NeighbourList& list, std::vector<SlotPair>& extra) {
    if (extra.empty()) return;
    std::sort(extra.begin(), extra.end());
    const std::size_t n = list.offset.size() - 1;
    std::vector<std::uint32_t> offset(n + 1, 0), partner;
    partner.reserve(list.partner.size() + extra.size());
    std::size_t e = 0;
    for (std::size_t i = 0; i < n; ++i) {
        auto p = list.partner.begin() + list.offset[i], pe = list.partner.begin() + list.offset[i + 1];
        // Both runs ascending and disjoint: a plain merge keeps the row ascending.
        while (p != pe || (e < extra.size() && extra[e].first == i)) {
            if (e < extra.size() && extra[e].first == i && (p == pe || extra[e].second < *p))
                partner.push_back(extra[e++].second);
            else partner.push_back(*p++);
        }
        offset[i + 1] = static_cast<std::uint32_t>(partner.size());
    }
    list.offset.swap(offset);
    list.partner.swap(partner);
}

/// Appends the pairs (smaller slot, larger slot) of each particle k of `added` with every other
/// particle j within (R_k + a_k) + (R_j + a_j) of it, x and a the reference positions and
/// allowances by slot (minimum image): the build's criterion, so the list stays what a build
/// at the reference positions gives. A pair of two added particles (`is_added`) is taken once.
void pairs_with_all(std::span<const std::uint32_t> added, std::span<const char> is_added,
                    std::span<const double> radius, std::span<const Vec3> x, std::span<const double> a,
                    const domain::Box& box, std::vector<SlotPair>& out) {
    const std::size_t n = radius.size();
    for (const std::uint32_t k : added) {
        const double rk = radius[k] + a[k];
        const Vec3 xk = x[k];
        for (std::size_t j = 0; j < n; ++j) {
            if (j == k || (is_added[j] && j < k)) continue;
            const Vec3 d = box.minimum_image(x[j], xk);
            const double rc = rk + (radius[j] + a[j]);
            if (d.x * d.x + d.y * d.y + d.z * d.z < rc * rc)
                out.emplace_back(std::min<std::uint32_t>(k, static_cast<std::uint32_t>(j)),
                                 std::max<std::uint32_t>(k, static_cast<std::uint32_t>(j)));
        }
    }
}

}  // namespace

void VerletNeighbours::collect_movers() {
    movers_.clear();
    for (std::size_t i = 0; i < allowance_.size(); ++i)
        if (allowance_[i] > 0.5 * skin_) movers_.push_back(static_cast<std::uint32_t>(i));
}

void VerletNeighbours::add_mover_pairs(const particles::ParticleStore& store, NeighbourList& list) const {
    // Each mover m scans the cells within (R_m + a_m) + max_j (R_j + a_j) of it (no periodic axes:
    // kinematic skins are off there). Cell coordinates are clamped and monotone, so every partner
    // within that distance lies in the scanned range. A pair of two movers is taken by the mover
    // of the smaller slot.
    const double half = 0.5 * skin_;
    double reach_other = 0.0;
    for (const Sphere& q : sorted_) reach_other = std::max(reach_other, q.r);
    const int nx = grid_.counts()[0], ny = grid_.counts()[1];
    std::vector<SlotPair> extra;
    for (const std::uint32_t m : movers_) {
        const Vec3 w = store.position[m];
        const double rm = store.radius[m] + allowance_[m];
        const double reach = rm + reach_other;
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = grid_.coordinate(a, w[a] - reach);
            hi[a] = grid_.coordinate(a, w[a] + reach);
        }
        for (int cz = lo[2]; cz <= hi[2]; ++cz)
            for (int cy = lo[1]; cy <= hi[1]; ++cy) {
                const std::size_t base = (static_cast<std::size_t>(cz) * ny + cy) * nx;
                const std::uint32_t k1 = cell_start_[base + hi[0] + 1];
                for (std::uint32_t k = cell_start_[base + lo[0]]; k < k1; ++k) {
                    const std::uint32_t j = sorted_slot_[k];
                    if (j == m || (j < m && allowance_[j] > half)) continue;
                    const Sphere& q = sorted_[k];
                    const double dx = q.x - w.x, dy = q.y - w.y, dz = q.z - w.z;
                    const double rc = rm + q.r;
                    if (dx * dx + dy * dy + dz * dz < rc * rc) extra.emplace_back(std::min(m, j), std::max(m, j));
                }
            }
    }
    merge_pairs(list, extra);
}

bool VerletNeighbours::renew_movers(const particles::ParticleStore& store, NeighbourList& list) {
    // Partial rebuild. When e1 + e2 > 0 because a few particles used up their allowance, only the
    // particles with e_i > θ = -skin/4 are renewed: reference = now,
    // allowance from the speed now, pairs found against every other particle's reference (the
    // build's criterion, so the list is what a build at the reference positions gives: restarts
    // stay exact). Afterwards every e_i ≤ θ < 0 and the renewed e_i ≤ -skin/2, so e1 + e2 < 0 and
    // the criterion holds again. More than max(16, N/64) particles at once (each costs O(N)) or
    // walls relying on the skin: false, a full build.
    const std::size_t n = store.size();
    if (!built_ || track_wall_margin_ || n != reference_position_.size() || list.offset.size() != n + 1) return false;
    const double half = 0.5 * skin_;
    const std::size_t most = std::max<std::size_t>(16, n / 64);
    // The threshold θ = -skin/4 leaves room before the next renewal (θ = 0, the least that
    // restores the criterion, renewed at nearly every step on the screw benchmark: a build is
    // cheaper then).
    std::vector<double> excess(n);
    std::size_t above_early = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 d = box_.minimum_image(store.position[i], reference_position_[i]);
        const double e = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z) - allowance_[i];
        if (!std::isfinite(e)) return false;
        excess[i] = e;
        above_early += e > -0.5 * half;
    }
    const double theta = -0.5 * half;
    if (above_early > most) return false;
    std::vector<std::uint32_t> renew;
    for (std::size_t i = 0; i < n; ++i)
        if (excess[i] > theta) renew.push_back(static_cast<std::uint32_t>(i));
    if (renew.empty()) return true;
    std::vector<char> renewed(n, 0);
    for (const std::uint32_t i : renew) {
        renewed[i] = 1;
        reference_position_[i] = box_.wrap(store.position[i]);
        allowance_[i] = allowance_of_speed(norm(store.velocity[i]));
    }
    // The rows without the renewed particles' pairs, then their new pairs merged in.
    std::size_t kept = 0;
    std::vector<std::uint32_t> offset(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t b = list.offset[i], e = list.offset[i + 1];
        if (!renewed[i])
            for (std::uint32_t k = b; k < e; ++k)
                if (!renewed[list.partner[k]]) list.partner[kept++] = list.partner[k];
        offset[i + 1] = static_cast<std::uint32_t>(kept);
    }
    list.partner.resize(kept);
    list.offset.swap(offset);
    std::vector<SlotPair> extra;
    pairs_with_all(renew, renewed, store.radius, reference_position_, allowance_, box_, extra);
    merge_pairs(list, extra);
    collect_movers();
    ++renew_count_;
    renewed_particles_ += renew.size();
    return true;
}

bool VerletNeighbours::follow_slots(const particles::ParticleStore& store, NeighbourList& list) {
    if (!built_) return false;
    const std::size_t n = store.size(), n0 = reference_id_.size();
    if (list.offset.size() != n0 + 1) return false;
    std::unordered_map<std::uint64_t, std::uint32_t> old_slot;
    old_slot.reserve(n0);
    for (std::size_t s = 0; s < n0; ++s) old_slot.emplace(reference_id_[s], static_cast<std::uint32_t>(s));
    constexpr std::uint32_t none = UINT32_MAX;
    std::vector<std::uint32_t> new_of_old(n0, none), appended;
    std::vector<Vec3> position(n);
    std::vector<double> allowance(n, 0.5 * skin_);
    for (std::size_t s = 0; s < n; ++s) {
        const auto it = old_slot.find(store.id[s]);
        if (it == old_slot.end()) {
            // Appended particles cost O(N) each (below); many at once are cheaper in a build.
            if (appended.size() >= 64 || !(store.radius[s] <= max_radius_)) return false;
            appended.push_back(static_cast<std::uint32_t>(s));
            position[s] = box_.wrap(store.position[s]);
        } else {
            new_of_old[it->second] = static_cast<std::uint32_t>(s);
            position[s] = reference_position_[it->second];
            allowance[s] = allowance_[it->second];
        }
    }
    std::vector<SlotPair> pairs;
    pairs.reserve(list.partner.size() + 16 * appended.size());
    for (std::size_t a = 0; a < n0; ++a) {
        const std::uint32_t na = new_of_old[a];
        if (na == none) continue;
        for (std::uint32_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
            const std::uint32_t nb = new_of_old[list.partner[k]];
            if (nb != none) pairs.emplace_back(std::min(na, nb), std::max(na, nb));
        }
    }
    // An appended particle pairs with every particle within (R_k + a_k) + (R_j + a_j) of it, all
    // at their build positions (its own: now): the build's criterion, so the list stays what a
    // build at the reference positions gives, and the displacement criterion covers the new pairs.
    std::vector<char> is_new(n, 0);
    for (const std::uint32_t k : appended) is_new[k] = 1;
    pairs_with_all(appended, is_new, store.radius, position, allowance, box_, pairs);
    // Rows by counting, then each (short) row sorted: O(P), not a sort of all P pairs.
    list.offset.assign(n + 1, 0);
    for (const auto& pr : pairs) ++list.offset[pr.first + 1];
    for (std::size_t i = 0; i < n; ++i) list.offset[i + 1] += list.offset[i];
    list.partner.resize(pairs.size());
    {
        std::vector<std::uint32_t> cursor(list.offset.begin(), list.offset.end() - 1);
        for (const auto& pr : pairs) list.partner[cursor[pr.first]++] = pr.second;
    }
    for (std::size_t i = 0; i < n; ++i)
        std::sort(list.partner.begin() + list.offset[i], list.partner.begin() + list.offset[i + 1]);

    reference_position_.swap(position);
    reference_id_ = store.id;
    allowance_.swap(allowance);
    collect_movers();
    ++follow_count_;
    return true;
}

}  // namespace screwdem::neighbour
