#pragma once
/// \file
/// summary.json of a run (layout and units: docs/output.md, "summary.json"). Every number is a
/// quantity object {"value": v, "unit": "u"} — unit "1" for counts and ratios — so that no number
/// is without its unit; an undefined statistic (fewer than two windows for a standard deviation,
/// an empty measurement window, ...) has "value": null, never 0. Flags are JSON booleans (null
/// when the test could not be made) and texts are strings. Groups: program, case, run, particles,
/// feed_rate (outlets), flow_planes, walls, cg, timing.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "screwdem/core/vec3.hpp"
#include "screwdem/io/json.hpp"
#include "screwdem/measure/feed_rate.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/sim/simulation.hpp"
#include "screwdem/sim/stage_times.hpp"

namespace screwdem::sim {

/// {"value": value, "unit": unit}; a non-finite value becomes null (undefined).
io::JsonObject quantity(double value, std::string_view unit);
/// {"value": count, "unit": "1"} (written exactly).
io::JsonObject count(std::uint64_t value);
/// {"value": [x, y, z], "unit": unit}.
io::JsonObject quantity(const Vec3& value, std::string_view unit);

/// The feed-rate group of one outlet summary or flow plane: flags, texts, start and end of the
/// measurement window, mean with its interval, window statistics, spectrum, mass balance.
/// `rotation_period` τ [s] is recorded (null without rotation).
io::JsonObject feed_rate_json(const measure::FeedRateSummary& summary, double rotation_period);

/// The timing group: wall time of the stepping loop and of the set-up, particle-steps per second
/// and per stage its seconds and fraction of the loop (stage_rows).
io::JsonObject timing_json(const StageTimes& stages, double loop_seconds, double setup_seconds, double particle_steps);

/// Loads of one mesh wall at the end of the run.
struct WallLoad {
    std::string name;    ///< mesh name
    std::string motion;  ///< "fixed", "rotate" or "translate"
    Vec3 force;          ///< force of the particles on the mesh [N]
    Vec3 torque;         ///< torque about its axis point [N m]
};

/// Everything in summary.json besides the feed-rate statistics.
struct RunFacts {
    std::string status;        ///< "running", "finished", "failed", "interrupted (SIGINT)", ...
    std::string failure;       ///< why it failed ("" otherwise)
    std::string command_line;  ///< how the program was called ("" from the library)
    std::string start_date;    ///< ISO 8601 UTC of the start
    std::string case_file, case_title, case_hash, contact_law, effects;
    std::string restarted_from;  ///< checkpoint file of a restart ("" for a fresh run)
    std::uint64_t steps = 0, first_step = 0, threads = 1, neighbour_rebuilds = 0;
    std::uint64_t particle_sorts = 0;  ///< sorts by cell (Simulation::sort_count)
    double dt = 0.0, end_time = 0.0, simulated_time = 0.0, rayleigh_time = 0.0, contact_time = 0.0;  ///< [s]
    std::uint64_t particles_present = 0, particles_inserted = 0, particles_removed = 0, particles_lost = 0;
    std::vector<FillSummary> fills;                        ///< what each dense fill reached (docs/case-format.md)
    double max_overlap_ratio = 0.0;                        ///< largest δ/R seen at the samples [-]
    double kinetic_energy = 0.0, rotational_energy = 0.0;  ///< at the end [J]
    std::vector<WallLoad> walls;                           ///< mesh walls
    bool box_walls = false;                                ///< the box has plane walls on some axis
    Vec3 box_force;                                        ///< force on them at the end [N]
    bool cg = false;                                       ///< the case has [[cg]] blocks
    std::uint64_t cg_samples = 0;
    double cg_seconds = 0.0;  ///< [s]
    StageTimes stages;        ///< of this process's stepping loop
    double loop_seconds = 0.0, setup_seconds = 0.0, particle_steps = 0.0;
};

/// The outlets' feed rate and the flow planes, when the case has them.
struct FeedRateFacts {
    bool outlets = false;                          ///< the case has outlets (then `outlet` is set)
    measure::FeedRateSummary outlet;               ///< discharge through all outlets
    double rotation_period = 0.0;                  ///< τ [s]; 0 without rotation
    std::string restart_note;                      ///< set when the record covers part of the run only
    std::vector<double> plane_positions;           ///< [m]
    std::vector<measure::FeedRateSummary> planes;  ///< one per flow plane (may be empty: too few samples)
};

/// The whole summary.json object.
io::JsonObject run_summary_json(const RunFacts& run, const FeedRateFacts& feed);

/// Warnings of `screwdem check` and `screwdem run` about the feed-rate statistics of a case: its
/// measurement window is empty (time.end_time ≤ output.startup_time), or nothing can be
/// discharged (outlets without particles or rate insertion). `particles_at_start`: particles
/// present once the simulation is set up. Each line starts with "warning: ".
std::vector<std::string> feed_rate_window_warnings(const scene::Scene& scene, std::size_t particles_at_start);

}  // namespace screwdem::sim
