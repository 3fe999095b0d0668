#pragma once
// Private to the sim module: the plain state every stage reads and writes.

#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "screwdem/contact/effects.hpp"
#include "screwdem/contact/interaction_table.hpp"
#include "screwdem/domain/box.hpp"
#include "screwdem/geometry/solid_inside.hpp"
#include "screwdem/neighbour/neighbour_list.hpp"
#include "screwdem/neighbour/verlet_neighbours.hpp"
#include "screwdem/particles/particle_store.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/sim/insertion.hpp"
#include "screwdem/sim/outlet.hpp"
#include "screwdem/sim/simulation.hpp"
#include "screwdem/sim/stage_times.hpp"
#include "screwdem/walls/mesh_contact_law.hpp"
#include "screwdem/walls/wall_set.hpp"

namespace screwdem::sim {

class Dynamics;

struct SimState {
    scene::Scene scene;
    domain::Box box;
    particles::ParticleStore store;
    contact::InteractionTable table;
    contact::Effects effects;
    contact::LawParams params;
    TimeScales scales;  ///< dt is held here only (time_step_stage)
    /// The time step [s].
    double dt() const { return scales.dt; }
    double time = 0.0;
    std::uint64_t step = 0;
    std::uint64_t next_id = 1;
    std::uint64_t inserted = 0;
    std::vector<FillSummary> fill_summaries;  ///< what each dense fill reached (kept in checkpoints)
    std::mt19937_64 rng;
    std::unique_ptr<neighbour::VerletNeighbours> neighbours;
    neighbour::NeighbourList list;
    std::uint64_t next_sort_step = 0;  ///< check locality (and sort if it decayed) at the first rebuild at/after this step
    std::uint64_t sort_count = 0;      ///< sorts by cell so far (after the initial one)
    std::uint64_t insert_every = 1;  ///< steps between calls of the rate inserters
    int threads = 1;                 ///< OpenMP threads of this simulation (made current by each step)
    Remover remover{{}};
    std::vector<RateInserter> rate_inserters;
    std::uint32_t wall_material = 0;
    bool has_box_walls = false;
    walls::WallSet<walls::MeshContactHistory> meshes;  ///< triangle-mesh walls ([[mesh]])
    /// Inside tests of the closed meshes, same order (empty for open surfaces, or when nothing is
    /// inserted): insertion rejects a bead whose centre is inside a solid part.
    std::vector<std::optional<geometry::SolidInsideTest>> mesh_solids;
    double skin = 0.0;  ///< Verlet skin [m]
    /// Radii of the initial particles and fill size distributions that set dt, the skin and the
    /// cell size [m]; saved in checkpoints so that a restart needs no re-import to reproduce them.
    double setup_min_radius = 0.0, setup_max_radius = 0.0, setup_mean_radius = 0.0;
    /// Σ max|v| Δt since the last neighbour build [m]: an upper bound of every particle's
    /// displacement; while 2 × this (+ the wall motion) stays below the skin no rebuild is possible
    /// and the exact displacement check is skipped.
    double displacement_bound = 0.0;
    /// Leapfrog form of velocity Verlet: the closing half kick of a step is not applied at its end
    /// but merged into the next step's opening half kick (v_{n+1/2} = v_{n-1/2} + a_n dt: the same
    /// trajectory to rounding, one pass over all particles fewer per step). While it is pending,
    /// the store holds v and ω at the half step.
    bool closing_kick_pending = false;
    /// The store was brought to the full step for someone to look at (Simulation::particles(),
    /// diagnostics()); the half-step v and ω are kept here and put back before the next step, so
    /// looking does not change the trajectory, not even in the last bit.
    bool observed_at_full_step = false;
    std::vector<Vec3> half_step_velocity, half_step_angular_velocity;
    bool sampling = false;         ///< this step's forces feed the wall stress bins
    bool record_contacts = false;  ///< this step's force stage records every contact (CG, snapshot contact lists)
    std::vector<contact::RecordedContact> recorded;  ///< contacts of the last recording step
    std::unique_ptr<Dynamics> dynamics;
    /// Slots from here on are ghost copies of particles owned by other ranks
    /// (DistributedSimulation): they take no box-wall contacts. Serial runs have none.
    std::size_t ghost_begin = static_cast<std::size_t>(-1);
    contact::ContactStats last_stats, last_wall_stats;
    StageTimes timing;  ///< wall time per stage of step() (not checkpointed)
};

/// The state behind a Simulation, with what only its own requests set.
struct Simulation::Impl : SimState {
    bool want_energy = false;  ///< the next step sums the elastic energy (a sampling step)
    std::string case_hash;     ///< case_hash_of(case_identity(scene)), once asked for
};

}  // namespace screwdem::sim
