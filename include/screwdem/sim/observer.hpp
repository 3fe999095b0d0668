#pragma once
/// \file
/// Observers of a run: everything that watches a Simulation and writes what it sees (time series,
/// snapshots, coarse-grained fields, wall stress, the feed-rate record, checkpoints). `run_case`
/// is a loop over its observers: each is told before and after every step, at the start and at
/// the end, and writes its running state into checkpoints and reads it back on a restart. An
/// observer may ask the next step to also compute what it needs (Simulation::request_energy,
/// request_contacts) and may look at the simulation between steps; neither changes the
/// trajectory (docs/output.md, "Reproducibility").

#include <cstdint>
#include <string>

#include "screwdem/io/checkpoint.hpp"
#include "screwdem/io/run_file.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/sim/simulation.hpp"

namespace screwdem::sim {

/// What every observer of one run works with.
struct RunContext {
    const scene::Scene& scene;      ///< the case
    Simulation& sim;                ///< the run (observers only look and request)
    io::RunFile& file;              ///< run.h5
    std::string out_dir;            ///< the output folder
    std::uint64_t total_steps = 0;  ///< the step the run ends at
    bool restarted = false;         ///< the run continues a checkpoint at its first step
    bool resume = false;            ///< ... into the folder that already holds its run.h5
};

/// One observer: the life cycle initialise → (prepare, step, sample)* → finish, with save/load of
/// its running state in checkpoints. Every hook does nothing unless overridden.
class Observer {
public:
    virtual ~Observer() = default;
    /// Once before the first step (on a restart after load()): the outputs of the start state.
    virtual void initialise(RunContext& ctx) { (void)ctx; }
    /// Before each step: request what the coming step must record for this observer.
    virtual void prepare(RunContext& ctx) { (void)ctx; }
    /// After each step.
    virtual void sample(RunContext& ctx) { (void)ctx; }
    /// Writes what is pending to run.h5 (before a checkpoint, so that run.h5 holds everything up
    /// to the checkpoint before the checkpoint exists).
    virtual void flush(RunContext& ctx) { (void)ctx; }
    /// Once after the last step, also after a stop or a numerical failure (`failed`).
    virtual void finish(RunContext& ctx, bool failed) {
        (void)ctx;
        (void)failed;
    }
    /// Adds this observer's running state (sums, records) to a checkpoint.
    virtual void save(io::Checkpoint& c) const { (void)c; }
    /// Continues from the state a checkpoint of the same case holds (missing parts: start anew,
    /// with a warning where an average then covers the time after the restart only).
    virtual void load(const io::Checkpoint& c) { (void)c; }
};

}  // namespace screwdem::sim
