#pragma once
/// \file
/// Per-contact history (e.g. the tangential spring) of particle–mesh contacts, persistent across
/// steps, candidate rebuilds, particle sorting and removal because it is keyed by the particle's
/// stable id. Each particle holds a short list of entries {owning triangle, patch, last step,
/// normal, history}. A contact this step takes
///   1. the entry of its own triangle if that was in contact last step, else
///   2. an entry in contact last step and not yet taken, of the SAME smooth patch, or (when the
///      mesh triangles are given) of a triangle sharing a vertex with the new one and with a
///      normal within 30° of the new normal (a sphere rolling over a sharp convex edge or vertex,
///      whose normal turns continuously); among those the one whose normal is closest. This is how
///      the history follows a sphere sliding from one triangle to its neighbour; the entry is
///      re-keyed to the new triangle, else
///   3. a fresh (value-initialised) history: the contact is new.
/// An entry not taken in a step is dead (a broken contact loses its history, as for pairs).

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "screwdem/walls/wall_contacts.hpp"

namespace screwdem::walls {

/// History store of one mesh; History is the law's per-contact state (default-constructible).
template <class History>
class WallContactHistory {
public:
    /// One remembered contact of a particle.
    struct Entry {
        std::uint32_t triangle = 0;  ///< owning triangle at the last step it was taken
        std::uint32_t patch = 0;     ///< smooth patch of that triangle
        std::uint64_t stamp = 0;     ///< 1 + last step it was taken (0: never)
        Vec3 normal;                 ///< contact normal then (body frame)
        History value{};             ///< the law's state
    };

    /// Finds or creates the history of every contact of particle `id` at `step` (step numbers
    /// increase by one per time step); out[k] belongs to contacts[k]. Pointers stay valid until
    /// the next call for the same particle or purge().
    void acquire(std::uint64_t id, std::span<const WallContact> contacts, std::uint64_t step,
                 std::vector<History*>& out, const std::vector<std::array<std::uint32_t, 3>>* triangles = nullptr) {
        acquire_in(map_[id], contacts, step, out, triangles);
    }

    /// The entry list of particle `id`, or null when it has none (read-only on the map: safe to
    /// call from several threads while nobody inserts).
    std::vector<Entry>* find(std::uint64_t id) {
        const auto it = map_.find(id);
        return it == map_.end() ? nullptr : &it->second;
    }
    /// The entry list of particle `id`, created empty if needed (not thread-safe). References to
    /// lists stay valid when other particles are added (node-based map).
    std::vector<Entry>& list_of(std::uint64_t id) { return map_[id]; }

    /// acquire() on a list obtained from find() or list_of(): touches that list only, so different
    /// particles can be served concurrently.
    static void acquire_in(std::vector<Entry>& list, std::span<const WallContact> contacts, std::uint64_t step,
                           std::vector<History*>& out,
                           const std::vector<std::array<std::uint32_t, 3>>* triangles = nullptr) {
        list.reserve(list.size() + contacts.size());
        out.assign(contacts.size(), nullptr);
        const std::uint64_t now = step + 1;
        const auto alive = [&](const Entry& e) { return e.stamp + 1 == now; };
        for (std::size_t k = 0; k < contacts.size(); ++k)
            for (Entry& e : list)
                if (alive(e) && e.triangle == contacts[k].triangle) {
                    claim(e, contacts[k], now, out[k]);
                    break;
                }
        for (std::size_t k = 0; k < contacts.size(); ++k) {
            if (out[k]) continue;
            Entry* best = nullptr;
            double best_dot = -2.0;
            for (Entry& e : list) {
                if (!alive(e)) continue;
                const double d = dot(e.normal, contacts[k].normal);
                const bool same_patch = e.patch == contacts[k].patch;
                const bool across_edge = triangles && d > cos_follow_ &&
                                         share_vertex((*triangles)[e.triangle], (*triangles)[contacts[k].triangle]);
                if ((same_patch || across_edge) && d > best_dot) {
                    best = &e;
                    best_dot = d;
                }
            }
            if (best) {
                claim(*best, contacts[k], now, out[k]);
                continue;
            }
            Entry* slot = nullptr;
            for (Entry& e : list)
                if (e.stamp + 1 < now) {
                    slot = &e;
                    break;
                }
            if (!slot) slot = &list.emplace_back();
            slot->value = History{};
            claim(*slot, contacts[k], now, out[k]);
        }
    }

    /// Removes entries not taken at `step` or `step - 1` (call e.g. at each candidate rebuild).
    void purge(std::uint64_t step) {
        for (auto it = map_.begin(); it != map_.end();) {
            auto& list = it->second;
            std::erase_if(list, [&](const Entry& e) { return e.stamp < step; });
            it = list.empty() ? map_.erase(it) : std::next(it);
        }
    }

    /// Live entries of particle `id` (for tests and checkpoints).
    std::span<const Entry> entries(std::uint64_t id) const {
        const auto it = map_.find(id);
        return it == map_.end() ? std::span<const Entry>{} : std::span<const Entry>(it->second);
    }
    /// Number of particles with entries.
    std::size_t particle_count() const { return map_.size(); }
    /// Ids of the particles with entries, increasing (a deterministic order for checkpoints).
    std::vector<std::uint64_t> particle_ids() const {
        std::vector<std::uint64_t> ids;
        ids.reserve(map_.size());
        for (const auto& kv : map_) ids.push_back(kv.first);
        std::sort(ids.begin(), ids.end());
        return ids;
    }
    /// Replaces the entries of particle `id` (restart from a checkpoint; keep the saved order).
    void restore(std::uint64_t id, std::vector<Entry> list) {
        if (list.empty()) map_.erase(id);
        else map_[id] = std::move(list);
    }
    /// Forgets every entry.
    void clear() { map_.clear(); }

private:
    static constexpr double cos_follow_ = 0.86602540378443865;  // cos 30°
    static bool share_vertex(const std::array<std::uint32_t, 3>& a, const std::array<std::uint32_t, 3>& b) {
        for (std::uint32_t u : a)
            if (u == b[0] || u == b[1] || u == b[2]) return true;
        return false;
    }
    static void claim(Entry& e, const WallContact& c, std::uint64_t stamp, History*& out) {
        e.triangle = c.triangle;
        e.patch = c.patch;
        e.stamp = stamp;
        e.normal = c.normal;
        out = &e.value;
    }
    std::unordered_map<std::uint64_t, std::vector<Entry>> map_;
};

}  // namespace screwdem::walls
