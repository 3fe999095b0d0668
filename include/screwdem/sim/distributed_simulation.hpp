#pragma once
/// \file
/// A simulation split over the ranks of a Communicator by domain decomposition into a grid of
/// rank boxes (parallel/grid_decomposition.hpp, docs/parallel.md). Each rank owns the particles
/// of its box and holds ghost copies of the particles of other ranks within the cut-off
/// 2 R_max + skin of its box; ghosts' positions and velocities are exchanged every step, owned
/// particles migrate (with their contact history) at neighbour rebuilds, when the cuts are also
/// moved to balance the measured work (particles plus contacts plus mesh candidate triangles).
/// Each pair is evaluated on exactly one rank, the owner of its particle of lower id (as LAMMPS'
/// "newton on": the force on the ghost partner is sent back to its owner), so a pair straddling a
/// cut gets the serial force to rounding and its tangential history exists once.
///
/// Mesh walls are replicated: every rank moves every mesh and evaluates the contacts of its owned
/// particles only (their candidate rows and contact history live with the owner and migrate with
/// the particle); the mesh loads are summed over the ranks (diagnostics()).
///
/// Scope: box cases (box walls, gravity, periodic axes including the decomposed one) and mesh
/// walls, particles from fills and imports at set-up; check_distributed_support() names what is
/// not supported yet.
/// Set-up is the serial Simulation's, done on every rank (deterministic), then cut to the rank's box.

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "screwdem/parallel/communicator.hpp"
#include "screwdem/parallel/grid_decomposition.hpp"
#include "screwdem/particles/particle_store.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/sim/run.hpp"
#include "screwdem/sim/simulation.hpp"

namespace screwdem::sim {

/// How the decomposition is made (not physics; nothing here is in the case file).
struct DistributedOptions {
    int threads = 1;  ///< OpenMP threads per rank (0: as Simulation chooses)
    /// >= 0: slabs along this axis only; -1: the grid of px × py × pz boxes with the smallest cut
    /// area for the particles' extent (parallel::grid_dims: slabs along a long feeder, a 2-D or
    /// 3-D grid for a box-like bed).
    int axis = -1;
    /// Fixed cut positions [m] (ranks + 1 values, from lo to hi) of slabs along `axis` (or the
    /// box's longest axis), for tests; empty: cuts balanced on the measured work at set-up and at
    /// every neighbour rebuild.
    std::vector<double> fixed_cuts;
};

/// Point-to-point traffic of a decomposed run (messages to other ranks and their payload), for
/// the scaling model of docs/parallel.md. Per rank in DistributedSimulation, summed over the ranks
/// in DistributedDiagnostics; the all-to-all of message sizes before a migration and the
/// reductions (one per step: the rebuild vote) are not in the bytes.
struct Traffic {
    std::uint64_t steps = 0;             ///< steps counted
    std::uint64_t rebuilds = 0;          ///< repartitions (migration + new ghosts) among them
    std::uint64_t halo_bytes = 0;        ///< ghost updates + ghost forces returned, every step [B]
    std::uint64_t halo_messages = 0;     ///< their non-empty messages
    std::uint64_t rebuild_bytes = 0;     ///< migrations + new ghost sets, at repartitions [B]
    std::uint64_t rebuild_messages = 0;  ///< their non-empty messages
};

/// Sums over all ranks at the current full step.
struct DistributedDiagnostics {
    std::uint64_t particles = 0;      ///< particles present
    double kinetic_energy = 0.0;      ///< Σ ½ m v² [J]
    double rotational_energy = 0.0;   ///< Σ ½ I ω² [J]
    std::uint64_t contacts = 0;       ///< particle-pair + box-wall contacts of the last step
    std::uint64_t wall_contacts = 0;  ///< box-wall and mesh-wall contacts of the last step
    double max_overlap_ratio = 0.0;   ///< max δ / R [-]
    Vec3 momentum;                    ///< Σ m v [kg m/s]
    double imbalance = 1.0;           ///< largest rank work / mean rank work at the last rebuild [-]
    std::uint64_t ghosts = 0;         ///< ghost copies held, summed over ranks
    std::uint64_t migrated = 0;       ///< particles that changed rank so far, summed over ranks
    /// Per mesh wall, the force [N] and torque about its axis point [N m] the particles exert on
    /// it at the last step, summed over the ranks.
    std::vector<std::pair<Vec3, Vec3>> mesh_loads;
    Traffic traffic;  ///< messages and bytes so far, summed over the ranks
};

/// Throws InputError naming the first case feature (or run option) that the distributed run does
/// not support yet, with the fix "run with 1 rank".
void check_distributed_support(const scene::Scene& scene);

/// One rank's part of a decomposed simulation. Every member function marked collective must be
/// called by all ranks in the same order.
class DistributedSimulation {
public:
    /// Sets the case up (the serial set-up, on every rank) and keeps this rank's box. Collective.
    DistributedSimulation(const scene::Scene& scene, parallel::Communicator& comm,
                          const DistributedOptions& options = {});
    ~DistributedSimulation();
    DistributedSimulation(const DistributedSimulation&) = delete;
    DistributedSimulation& operator=(const DistributedSimulation&) = delete;

    /// Advances one time step. Collective.
    void step();
    /// Advances n steps. Collective.
    void advance(std::uint64_t n);

    double time() const;                          ///< simulated time [s]
    std::uint64_t step_count() const;             ///< steps done
    double dt() const;                            ///< time step [s]
    std::size_t owned_count() const;              ///< particles this rank owns
    std::size_t ghost_count() const;              ///< ghost copies this rank holds
    std::size_t rebuild_count() const;            ///< neighbour rebuilds (= repartitions) so far
    const parallel::Grid& grid() const;           ///< the current rank boxes (cuts per axis)
    std::string law_description() const;          ///< the composed contact law
    std::vector<std::string> mesh_names() const;  ///< names of the mesh walls, in case order
    int threads() const;                          ///< OpenMP threads of this rank
    parallel::Communicator& communicator() const;

    /// The per-rank state; defined in the sources (opaque here), named so that the stages of a
    /// repartition can be functions of their own.
    struct State;

    /// Energies, counts and balance over all ranks. Collective.
    DistributedDiagnostics diagnostics() const;
    /// All particles at the full step on rank 0, sorted by id (empty on other ranks), with the
    /// forces and torques of the last step. Collective.
    particles::ParticleStore gather() const;
    /// Throws SimulationError on a non-finite position or velocity of an owned particle.
    void check_health() const;

private:
    void repartition(bool initial);
    void update_ghosts();
    void return_ghost_forces();
    particles::ParticleStore owned_at_full_step() const;
    std::unique_ptr<State> st_;
};

/// `screwdem run` on the ranks of `comm` (docs/parallel.md): runs the case to its end time,
/// printing thermo lines and writing <out>/summary.json from rank 0 (no run.h5 yet). Returns the
/// exit code: 0 done; a numerical failure on any rank ends all ranks with exit code 1. Throws
/// InputError (on every rank alike) for a feature or option not supported on several ranks.
int run_case_distributed(const scene::Scene& scene, const RunOptions& options, parallel::Communicator& comm,
                         std::ostream& out, std::ostream& err);

}  // namespace screwdem::sim
