#pragma once
/// \file
/// Where the wall time of a run goes, stage by stage, as LIGGGHTS' Pair/Neigh/Comm/Output/Modify
/// table shows it. The stages of a step are timed with std::chrono::steady_clock (two clock reads
/// per stage and step, ~50 ns against a step of ≥ 10 µs); the timers only read the clock, so the
/// trajectory is the same with or without them. Timings are not part of a checkpoint: after a
/// restart they cover the steps of that process only.

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace screwdem::sim {

/// Accumulated wall time per stage [s].
struct StageTimes {
    double pair_forces = 0.0;       ///< particle–particle forces, including the box's plane walls (one pass)
    double walls = 0.0;             ///< mesh walls: motion and particle–mesh contacts
    double neighbour = 0.0;         ///< neighbour search: the rebuild test, cell sort, Verlet rows, wall candidates
    double integration = 0.0;       ///< velocity-Verlet kicks and drift
    double insertion_outlet = 0.0;  ///< rate insertion and outlet removal
    double output = 0.0;            ///< time series, snapshots, checkpoints, removal records, terminal lines
    double cg = 0.0;                ///< coarse-graining samples

    /// Sum of the stages above [s].
    double sum() const { return pair_forces + walls + neighbour + integration + insertion_outlet + output + cg; }
};

/// Lap timer of the stages (steady_clock).
struct StageClock {
    std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();  ///< previous lap
    /// Seconds since the previous lap (or the construction) [s].
    double lap() {
        const auto now = std::chrono::steady_clock::now();
        const double dt = std::chrono::duration<double>(now - last).count();
        last = now;
        return dt;
    }
};

/// One row of the timing breakdown: stage name and seconds [s].
struct StageRow {
    std::string name;  ///< "pair_forces", "walls", "neighbour", "integration", "insertion_outlet", "output", "cg", "other"
    double seconds = 0.0;  ///< [s]
};

/// The stages as rows, in the order above, plus "other" = total − Σ stages (the health check, loop
/// and bookkeeping; never below 0). `total` is the wall time of the stepping loop [s].
std::vector<StageRow> stage_rows(const StageTimes& t, double total);

}  // namespace screwdem::sim
