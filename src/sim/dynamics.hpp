#pragma once
// Private to the sim module: the law-dependent part of the pipeline (force stage and contact
// history), compiled once per contact-law type chosen by contact::dispatch_contact_law.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "screwdem/contact/pair_forces.hpp"
#include "screwdem/io/checkpoint.hpp"
#include "screwdem/neighbour/neighbour_list.hpp"

namespace screwdem::sim {

struct SimState;

/// Law-dependent stages. One virtual call per stage per step; the loops inside are templated.
class Dynamics {
public:
    virtual ~Dynamics() = default;
    /// Clears forces (unless `forces_cleared`: the caller zeroed forces and torques already) and
    /// adds all contact forces; returns the statistics of pairs and walls.
    virtual contact::ContactStats forces(SimState& s, bool want_energy, contact::ContactStats& wall_stats,
                                         bool forces_cleared = false) = 0;
    /// The forces of the current state (and its elastic energy) without advancing any contact
    /// history: the set-up evaluation and re-evaluations after particles were changed by hand. As
    /// LAMMPS' setup (shearupdate = 0), a contact's tangential force is that of its stored ξ, not of
    /// ξ + v_t dt; the particle-pair and box-wall histories are left exactly as they were (the
    /// caller keeps the mesh-contact history, see Simulation).
    virtual contact::ContactStats forces_at_rest(SimState& s, contact::ContactStats& wall_stats) = 0;
    /// Moves history from the old list (ids by old slot) to the freshly built s.list.
    /// `old_slot_of_new`: when the slots were only permuted since the old build (a sort), the old
    /// slot of each particle (lets the transfer skip hashing); null otherwise.
    virtual void after_rebuild(SimState& s, const neighbour::NeighbourList& old_list,
                               const std::vector<std::uint64_t>& old_ids,
                               const std::vector<std::uint32_t>* old_slot_of_new = nullptr) = 0;
    /// Writes contact history into the checkpoint (keyed by stable ids).
    virtual void export_history(const SimState& s, io::Checkpoint& c) const = 0;
    /// Restores contact history for the freshly built s.list from the checkpoint.
    virtual void import_history(SimState& s, const io::Checkpoint& c) = 0;
    /// True when the law exerts torques (rotation is integrated).
    virtual bool exerts_torque() const = 0;
    /// Description of the composed law.
    virtual std::string describe() const = 0;
    /// Heap bytes of history and scratch buffers.
    virtual std::size_t memory_bytes() const = 0;
};

/// Makes the Dynamics for the scene's contact law and effects (the single dispatch point).
std::unique_ptr<Dynamics> make_dynamics(const SimState& s);

}  // namespace screwdem::sim
