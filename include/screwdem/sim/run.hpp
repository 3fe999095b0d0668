#pragma once
/// \file
/// Entry points the CLI calls: validate a case and print what it implies, or run it.

#include <cstdint>
#include <ostream>
#include <string>

#include "screwdem/scene/scene.hpp"

namespace screwdem::sim {

class Simulation;

/// How a run is carried out (not physics: the physics is all in the Scene).
struct RunOptions {
    std::string out_dir;      ///< output folder (created); default "runs/<case name>"
    int threads = 0;          ///< OpenMP threads; 0 = all cores
    std::string restart_dir;  ///< continue from the newest checkpoint in this folder ("" = fresh start)
    bool quiet = false;       ///< no thermo lines while running (the start and the final report stay)
    /// A thermo line every this many steps (on the absolute step grid); 0: every
    /// output.log_interval seconds of wall time (5 s when not given).
    std::uint64_t thermo_every = 0;
    std::string command_line;       ///< how the program was called, for summary.json ("" from the library)
    double max_wall_seconds = 0.0;  ///< stop cleanly (with a checkpoint) after this wall time (0: none)
    bool overwrite = false;         ///< replace a previous run in out_dir (else an InputError refuses it)
    bool force = false;             ///< run even when the memory estimate exceeds the available memory
};

/// Builds the simulation (inserting particles, reading meshes) and prints the derived quantities:
/// particle count, Rayleigh time, dt/t_R, Hertz contact time, memory estimate, effects that are on.
/// Throws InputError for problems found only at build time (dt above the stability limit, ...).
void check_case(const scene::Scene& scene, std::ostream& out);
/// As above, for a simulation of `scene` already set up (not advanced).
void check_case(const Simulation& sim, const scene::Scene& scene, std::ostream& out);

/// Runs the case to its end time, writing outputs as it goes. Returns the process exit code:
/// 0 finished, 1 stopped by a numerical failure or a failed write (disk full; message printed to
/// err), 130 / 143 / 75 stopped by SIGINT / SIGTERM / the wall-time limit (with a checkpoint).
/// Throws InputError when out_dir holds another run (unless options.overwrite) and when the
/// checkpoint of a restart was written by a different case (naming the first differing key).
int run_case(const scene::Scene& scene, const RunOptions& options, std::ostream& out, std::ostream& err);

}  // namespace screwdem::sim
