#pragma once
/// \file
/// What `screwdem run` prints while it runs and when it ends (docs/output.md, "Terminal"):
/// LIGGGHTS-like thermo columns (step, simulated time, particles, kinetic energy, contacts,
/// largest overlap δ/R, particle-steps per second, progress, ETA), the ETA from the particle-count
/// model of `screwdem check` (wall_time_estimate.hpp) scaled by the measured cost of a
/// particle-step, and at the end the timing breakdown per stage and the feed rate.

#include <cstdint>
#include <deque>
#include <ostream>
#include <string>

#include "screwdem/measure/feed_rate.hpp"
#include "screwdem/sim/stage_times.hpp"
#include "screwdem/sim/wall_time_estimate.hpp"

namespace screwdem::sim {

class Simulation;

/// Values of one thermo line.
struct ThermoRow {
    std::uint64_t step = 0;                  ///< steps done
    double time = 0.0;                       ///< simulated time [s]
    std::uint64_t particles = 0;             ///< particles present
    double kinetic_energy = 0.0;             ///< Σ ½ m v² + ½ I ω² (translation and rotation) [J]
    std::uint64_t contacts = 0;              ///< particle–particle and particle–wall contacts of the last step
    double max_overlap_ratio = 0.0;          ///< largest δ/R of the last step [-]
    double particle_steps_per_second = 0.0;  ///< since the start of the loop [1/s]
    double done = 0.0;                       ///< fraction of the run's steps done [-]
    double eta_seconds = 0.0;                ///< remaining wall time [s]; NaN while unknown
};

/// The thermo values of the simulation's current state (kinetic energy summed here: an O(N) pass
/// that leaves the trajectory unchanged, see Simulation::diagnostics()).
ThermoRow thermo_row(const Simulation& sim, double particle_steps_per_second, double done, double eta_seconds);

/// Column titles (with units) matching thermo_line.
std::string thermo_header();
/// One line of fixed-width columns.
std::string thermo_line(const ThermoRow& row);

/// Remaining wall time of a run. N(t) ahead follows the case's rate insertions
/// (ParticleCountModel) from the particles present now, scaled by the fraction of the nominal
/// insertion rate actually inserted recently (a full hopper takes fewer) and reduced at the
/// removal rate measured recently; the cost of a particle-step is the one measured over the same
/// recent part of the run (the later half of the elapsed wall time), so the estimate follows the
/// run's own speed, contacts included, rather than a calibration run. As in `screwdem check`, the
/// cost is taken in CPU time of the process and turned into wall time with the wall/CPU ratio of
/// the whole loop, so a burst of other load on the machine does not swing the estimate.
class EtaEstimate {
public:
    /// `model`: N(t) of the case; `dt` [s]; `end_time` [s].
    EtaEstimate(ParticleCountModel model, double dt, double end_time);
    /// Progress of the run, counted from the start of the stepping loop.
    struct Progress {
        double wall = 0.0;            ///< wall time [s]
        double cpu = 0.0;             ///< CPU time of the process, all threads [s]
        double t = 0.0;               ///< simulated time [s]
        double particles = 0.0;       ///< particles present
        double inserted = 0.0;        ///< particles inserted so far (total)
        double removed = 0.0;         ///< particles removed so far (outlets and lost)
        double particle_steps = 0.0;  ///< Σ N over the steps done
        double steps = 0.0;           ///< steps done
    };
    /// Records the progress now.
    void record(const Progress& p);
    /// Remaining wall time [s]; NaN before two records a wall time apart.
    double remaining() const;

private:
    ParticleCountModel model_;
    double dt_, end_time_;
    std::deque<Progress> records_;
};

/// The timing breakdown as a table: stage, seconds, % of the stepping loop; a total line.
void print_timing_table(const StageTimes& stages, double loop_seconds, std::ostream& out);

/// "feed rate Q kg/s +- h (95 % CI, n batches of L s) over t0 .. t1 s (...)" of the outlets.
std::string feed_rate_line(const measure::FeedRateSummary& summary);

}  // namespace screwdem::sim
