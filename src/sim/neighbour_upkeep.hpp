#pragma once
// Private to the sim module: keeping the neighbour list and the mesh candidate rows up to date
// between steps (rebuilds, sorts by cell, following changed slots), with the contact history.

#include <cstdint>
#include <vector>

#include "screwdem/neighbour/neighbour_list.hpp"

namespace screwdem::sim {

struct SimState;

/// Full rebuild; with allow_sort the particles are sorted by cell first when a locality check is
/// due and finds locality decayed (sort_now), or by `sort_order` when the caller already decided.
void rebuild(SimState& s, bool allow_sort, std::vector<std::uint32_t>* sort_order = nullptr);

/// At the first rebuild at or after next_sort_step: whether the particles are to be sorted by cell
/// now (neighbour/locality.hpp: far pairs of `list` beyond what the sorted order gives). `order`
/// receives the cell order when they are. The next check is sort_every steps later either way.
/// A list that no longer numbers the current slots (`list_ids`, the ids by slot it was made for,
/// differ from the store's: slots changed since) cannot be measured: the check stays due. Every
/// input is state a restart reproduces (the list's pairs, the positions, next_sort_step), so a
/// restarted run sorts at the same steps.
bool sort_now(SimState& s, const neighbour::NeighbourList& list, const std::vector<std::uint64_t>& list_ids,
              std::vector<std::uint32_t>& order);

/// After insertions or removals: the lists follow the slots without a rebuild when they can
/// (VerletNeighbours::follow_slots: the list a build at the reference positions would give, so a
/// restart, which repeats that build, continues exactly). Box walls keep their full rebuild: their
/// candidates are taken at the build positions.
void follow_slots(SimState& s);

}  // namespace screwdem::sim
