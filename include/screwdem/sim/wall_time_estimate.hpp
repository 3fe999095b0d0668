#pragma once
/// \file
/// Wall-time estimate of a case for `screwdem check` (issue 7). Nothing here is a hard-coded speed:
/// the cost coefficients are measured on the running binary each time, so the estimate follows
/// the engine as it gets faster.
///
/// Costs are measured in CPU time of the process (clock_gettime(CLOCK_PROCESS_CPUTIME_ID)), which
/// does not depend on other jobs sharing the machine; the wall time is the CPU estimate times the
/// wall/CPU ratio seen during the trial (so it assumes the machine stays as loaded as it was).
///
/// How: the case itself is run from its start for a timed trial that lasts until it has developed
/// (1.5 × the particles' free-fall time under gravity, half a turn of a rotating mesh, the start of
/// a rate insertion plus that fall time, and the case's output.startup_time — its own statement of
/// when the flow is steady; 1–60 s of CPU time, at most half the run), and the rest
/// of the run is extrapolated from the last third of the trial with the cost model
/// t_step = a·N + b·C (N particles present, C contacts: particle pairs plus walls). b, the extra
/// cost of a contact, comes from a built-in micro-run on two static periodic lattices of the
/// case's particles (512 spheres; one without contacts, one compressed so that each sphere touches
/// its 6 neighbours, C = 3 N); a, the cost of a particle with everything else the case has (meshes
/// and their candidate triangles, neighbour rebuilds, insertion, outlets), is what remains of the
/// late trial: a = (t_late − b·C_late) / N_late. N(t) after the trial follows the case's rate
/// insertions, shifted by what the trial saw leave, minus removal at the rate the trial saw over its
/// last third and at least one revolution of a rotating mesh (a feeder's discharge is periodic);
/// contacts per particle stay as at the end of the trial, or rise to a settled bed's (2.5 with
/// friction, 3 without) by the end of the fall when the trial ended sooner. [[cg]] sampling and
/// output writing are not in the trial.

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "screwdem/scene/scene.hpp"

namespace screwdem::sim {

class Simulation;

/// Particles present over time as the case's insertions imply: N(t) = N0 + Σ_k r_k·clamp(t − s_k,
/// 0, e_k − s_k), with r_k = mass rate / mean particle mass of rate insertion k.
struct ParticleCountModel {
    /// One rate insertion: particles per second from `start` to `end` [s].
    struct Ramp {
        double start = 0.0, end = 0.0, rate = 0.0;
    };
    double initial = 0.0;  ///< particles present at t = 0 (fills and imports)
    std::vector<Ramp> ramps;

    /// N(t).
    double count_at(double t) const;
    /// ∫_0^T N(t) dt [s] (exact: N is piecewise linear).
    double integral(double end_time) const;
    /// Σ_{k=1}^{n} N(k·dt), n = round(T/dt): the particle-steps of a run (exact for a constant rate
    /// once the ramps start and end on steps).
    double particle_steps(double dt, double end_time) const;
};

/// N(t) of a scene, given the particles present once the simulation is built.
ParticleCountModel particle_count_model(const scene::Scene& scene, double particles_at_start);

/// Measured cost coefficients [s].
struct CostCoefficients {
    double per_particle_step = 0.0;  ///< a [s per particle per step]
    double per_contact_step = 0.0;   ///< b [s per contact per step]
};

/// The estimate and how it was obtained.
struct WallTimeEstimate {
    double seconds = 0.0;             ///< stepping-loop wall time (summary.json timing.loop_wall_time) [s]
    double cpu_seconds = 0.0;         ///< stepping-loop CPU time, all threads [s]
    double wall_per_cpu = 1.0;        ///< wall / CPU time during the trial [-]
    double trial_wall_seconds = 0.0;  ///< wall time of the trial [s]
    double steps = 0.0;
    double particle_steps = 0.0;  ///< Σ N over the steps after the trial
    double contact_steps = 0.0;   ///< Σ C over the steps after the trial (predicted)
    CostCoefficients cost;
    double lattice_particle_step = 0.0;          ///< micro-run: cost of a particle without contacts [s]
    std::uint64_t trial_steps = 0;               ///< steps of the timed trial of the case
    double trial_seconds = 0.0;                  ///< its CPU time [s]
    double trial_particles = 0.0;                ///< mean N in the last third of the trial
    double trial_contacts = 0.0;                 ///< mean C in the last third of the trial
    double trial_end_time = 0.0;                 ///< simulated time reached by the trial [s]
    double develop_time = 0.0;                   ///< simulated time the trial aimed for (the case developed) [s]
    double removal_rate = 0.0;                   ///< particles leaving per second at the end of the trial [1/s]
    double removal_window = 0.0;                 ///< simulated time over which that rate was measured [s]
    double remaining_steps = 0.0;                ///< steps after the trial
    double settled_contacts_per_particle = 0.0;  ///< c at the end (gravity cases) [-]
    double settle_time = 0.0;                    ///< time over which c rises to it [s]
    double calibration_seconds = 0.0;            ///< wall time of trial + micro-run [s]
    int threads = 1;
    std::string note;  ///< caveats (outlets, CG blocks, ...)
};

/// Options of the estimate.
struct EstimateOptions {
    int threads = 0;                  ///< as `screwdem run --threads` (0: its default)
    double trial_seconds = 1.0;       ///< least CPU time of the timed trial of the case [s]
    double max_trial_seconds = 60.0;  ///< most CPU time of the trial [s] (it stops earlier once the case has developed)
    double micro_seconds = 0.4;       ///< wall budget of each lattice micro-run [s]
};

/// Calibrates on this binary and estimates the wall time of `screwdem run` for the scene.
WallTimeEstimate estimate_wall_time(const scene::Scene& scene, const EstimateOptions& options = {});
/// As above, on a simulation of `scene` already set up (it is advanced by the trial runs), so a
/// caller that also reports the set-up (`screwdem check`) builds it once; options.threads unused.
WallTimeEstimate estimate_wall_time(Simulation& sim, const scene::Scene& scene, const EstimateOptions& options = {});

/// Prints the estimate as `key=value` lines plus one line on how it was obtained.
void print_wall_time_estimate(const WallTimeEstimate& e, std::ostream& out);

}  // namespace screwdem::sim
