#pragma once
// Private to the sim module: when particle snapshots are written and what they hold
// ([output] snapshot_interval, snapshot_every_steps, snapshot_times, snapshot_fields,
// snapshot_contacts; docs/case-format.md and docs/output.md).

#include <cstdint>
#include <vector>

#include "schedule.hpp"
#include "screwdem/io/contact_output.hpp"
#include "screwdem/io/run_file.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/sim/simulation.hpp"

namespace screwdem::sim {

/// The contact records of the last recording step of `sim` as a contact list (ids, wall names,
/// branch vectors from the particle centres).
io::ContactList contact_list(const Simulation& sim);

/// The snapshot schedule of a run — the union of the time grid k·snapshot_interval, the step grid
/// k·snapshot_every_steps and the steps nearest to snapshot_times, all absolute (a restart writes
/// at the steps the uninterrupted run would) — and the writer of each snapshot with the fields
/// and contact list the case asks for.
class SnapshotOutput {
public:
    /// `restarted`: the run continues a checkpoint at the current step, whose snapshot (if one
    /// was due) the run that wrote the checkpoint has written.
    SnapshotOutput(const scene::Scene& scene, const Simulation& sim, bool restarted);
    /// Call before each step: asks the simulation to record the contacts of the next step when a
    /// snapshot with a contact list will be written after it (a scheduled one, or the last step
    /// `final_step` of the run).
    void prepare(Simulation& sim, std::uint64_t final_step);
    /// True when a snapshot is due at the current step.
    bool due(const Simulation& sim) const;
    /// Moves every schedule past the current step (after writing its snapshot).
    void advance(const Simulation& sim);
    /// Writes the snapshot of the current step. Its contact list is written when the case asks
    /// for one and the step recorded its contacts (a snapshot of a step that did not — after a
    /// stop request or a failure, or the first one of a restart into a new folder — has none).
    void write(io::RunFile& file, const Simulation& sim);

private:
    bool due_at(std::uint64_t step, double dt) const;

    Schedule interval_;
    std::uint64_t every_steps_ = 0;
    std::vector<std::uint64_t> listed_steps_;  ///< steps nearest to snapshot_times, increasing
    std::size_t next_listed_ = 0;              ///< first listed step not yet written
    io::SnapshotExtras extras_;
    bool contacts_ = false;
    std::uint64_t recorded_step_ = ~std::uint64_t{0};  ///< step whose contacts the simulation recorded
};

}  // namespace screwdem::sim
