#pragma once
// Private to the sim module: the stepping loop of `screwdem run` over its observers, with the
// thermo lines, the ETA and the stops (signals, wall-time limit).

#include <chrono>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "screwdem/sim/observer.hpp"
#include "screwdem/sim/run.hpp"
#include "screwdem/sim/stage_times.hpp"

namespace screwdem::sim {

/// CPU time of the process, all threads [s] (for the ETA: independent of other jobs' load; for the
/// CPU times of summary.json).
double process_cpu_seconds();

/// How the stepping loop ended, and what it measured.
struct LoopResult {
    std::string status = "finished";  ///< "finished", "failed" or the stop's reason
    std::string failure;              ///< the error of a failed run
    int code = 0;                     ///< the process exit code
    bool output_failed = false;       ///< a write to run.h5 or a checkpoint failed (disk full)
    StageTimes stages;                ///< the simulation's stages of this loop, output and cg
    double wall = 0.0;                ///< wall time of the loop [s]
    double setup_seconds = 0.0;       ///< wall time from the start of the run to the loop [s]
    double particle_steps = 0.0;      ///< Σ particles present over the steps
};

/// Steps `ctx.sim` to ctx.total_steps: before each step every observer's prepare(), after it every
/// observer's sample() (observers[0], the coarse-graining, timed as the cg stage, the others as
/// output). Stops on a signal or the wall-time limit (`wall_start`: the start of the run) with the
/// status and exit code of the stop; a SimulationError or OutputError ends the loop as "failed".
LoopResult run_steps(RunContext& ctx, const std::vector<std::unique_ptr<Observer>>& observers, const RunOptions& opt,
                     std::chrono::steady_clock::time_point wall_start, std::ostream& out);

/// The observers' finish() (skipped when output already failed), then closes run.h5; an
/// OutputError on the way turns the result into a failed one.
void finish_observers(RunContext& ctx, const std::vector<std::unique_ptr<Observer>>& observers, LoopResult& r);

}  // namespace screwdem::sim
