#pragma once
/// \file
/// The simulation: state + the pipeline of stages a scene needs (docs/architecture.md):
///   half kick + drift -> move walls -> remove (outlets) / insert -> rebuild neighbours when the
///   displacement criterion says so -> forces (pairs, box walls, meshes) -> half kick -> health.
/// The contact law is chosen once, at construction (contact::dispatch_contact_law), and the whole
/// force stage is compiled for it; stages for effects the scene lacks are not in the pipeline.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "screwdem/contact/effects.hpp"
#include "screwdem/contact/pair_forces.hpp"
#include "screwdem/core/triangle_mesh.hpp"
#include "screwdem/io/checkpoint.hpp"
#include "screwdem/particles/particle_store.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/sim/outlet.hpp"
#include "screwdem/sim/stage_times.hpp"

namespace screwdem::sim {

struct SimState;

/// Whole-system quantities at the current step.
struct Diagnostics {
    double kinetic_energy = 0.0;      ///< Σ ½ m v² [J]
    double rotational_energy = 0.0;   ///< Σ ½ I ω² [J]
    double elastic_energy = 0.0;      ///< energy stored in contact springs [J]
    std::uint64_t contacts = 0;       ///< particle-particle + particle-wall contacts
    std::uint64_t wall_contacts = 0;  ///< particle-wall contacts
    double max_overlap_ratio = 0.0;   ///< max δ / R over all contacts [-]
    Vec3 box_wall_force;              ///< force of the particles on the box's plane walls [N]
    Vec3 momentum;                    ///< Σ m v [kg m/s]
    Vec3 angular_momentum;            ///< Σ (x × m v + I ω) about the origin [kg m²/s]
};

/// Time-averaged wall stress of one mesh, binned along (slow index) and around its axis.
struct WallStressProfile {
    std::uint32_t axial_bins = 0, angular_bins = 0;
    double axial_min = 0.0, axial_max = 0.0;  ///< [m]
    std::vector<double> area;                 ///< bin area [m^2]
    std::vector<double> normal_stress;        ///< [Pa], compressive positive
    std::vector<double> shear_stress;         ///< [Pa]
    std::uint64_t samples = 0;
};

/// What a dense fill ([[insertion]] method = "dense") reached at set-up.
struct FillSummary {
    std::size_t insertion = 0;       ///< index of the [[insertion]] block
    std::uint64_t particles = 0;     ///< particles it placed
    double volume_fraction = 0.0;    ///< their volume / the region's free volume [-]
    double max_overlap_ratio = 0.0;  ///< largest overlap / radius left [-]
    double free_volume = 0.0;        ///< region volume outside solid meshes [m^3]
};

/// Time scales derived from the scene (for `screwdem check` and the time-step limit).
struct TimeScales {
    double rayleigh_time = 0.0;    ///< smallest Rayleigh time over particles present [s]
    double contact_time = 0.0;     ///< shortest pair contact time at time.max_impact_speed [s]
    double dt = 0.0;               ///< the time step in use [s]
    double stability_limit = 0.0;  ///< largest stable dt [s] (see time_scales())
};

/// The resolved case text (Scene::resolved_toml) followed by a [content_hashes] table of the
/// particle and mesh files it reads (FNV-1a 64 of their bytes): what a checkpoint records and a
/// restart compares key by key (scene::first_case_difference).
std::string case_identity(const scene::Scene& scene);

/// The case hash of such a text: FNV-1a 64 of its scene::physics_text (every key a restart may not
/// change, the mesh files' content hashes included; not those of particle imports, which a restart
/// does not read), as 16 hexadecimal digits.
std::string case_hash_of(const std::string& identity);

/// A running simulation of one scene.
class Simulation {
public:
    /// Builds the pipeline, reads meshes and imports, and fills the fill-insertions. `threads` = 0
    /// uses all cores. Throws InputError for problems of the case (dt above the stability limit,
    /// particles that cannot fit or lie outside the domain, a missing material pair, ...).
    explicit Simulation(const scene::Scene& scene, int threads = 0);
    /// For a restart: as above, but the particles will come from `restart` (pass the same
    /// checkpoint to restore() next), so the imports are not read and the fills not generated —
    /// at 10^6 particles that halves the restart's time to first step and its peak memory. The
    /// radii that set dt, skin and cell size are those the original run recorded in the checkpoint;
    /// a checkpoint without them (older files) falls back to reading the imports.
    Simulation(const scene::Scene& scene, int threads, const io::Checkpoint& restart);
    ~Simulation();
    Simulation(const Simulation&) = delete;
    Simulation& operator=(const Simulation&) = delete;

    /// Advances one time step.
    void step();
    /// Advances n time steps.
    void advance(std::uint64_t n);

    double time() const;               ///< simulated time [s]
    std::uint64_t step_count() const;  ///< steps done
    double dt() const;                 ///< time step [s]
    double skin() const;               ///< Verlet skin in use [m] (neighbour.skin, or 0.1 x mean diameter)
    double mean_radius() const;        ///< mean particle radius of the case at set-up [m]
    const TimeScales& time_scales() const;
    const contact::Effects& effects() const;
    std::string law_description() const;  ///< the composed contact law, e.g. "hertz + ..."
    const scene::Scene& scene() const;
    /// The particles at the current full step. Between steps the integrator keeps v and ω at the
    /// half step (SimState::closing_kick_pending); the first call after a step brings them to the
    /// full step — an O(N) pass that does not change the trajectory — so ask for the count with
    /// particle_count(), not particles().size(), in per-step code.
    const particles::ParticleStore& particles() const;
    /// Number of particles present (no synchronisation pass).
    std::size_t particle_count() const;
    /// Mutable access for tests and importers (call invalidate_neighbours() after moving particles).
    particles::ParticleStore& mutable_particles();
    void invalidate_neighbours();
    const Remover& remover() const;
    /// Records of particles removed since the last call (for run.h5).
    std::vector<RemovedParticle> take_removed();
    /// Neighbour-list rebuilds so far.
    std::size_t rebuild_count() const;
    /// Sorts of the particles by cell so far, after the one before the first build (each when the
    /// locality check every [neighbour] sort_every steps found it decayed: neighbour/locality.hpp).
    std::uint64_t sort_count() const;
    /// The dense fills' results (also after a restart: they are kept in the checkpoint).
    const std::vector<FillSummary>& fill_summaries() const;
    /// Total particles inserted (fills, rates, imports) so far.
    std::uint64_t inserted_count() const;
    /// Number of triangle-mesh walls.
    std::size_t mesh_count() const;
    /// Name of mesh wall k.
    std::string mesh_name(std::size_t k) const;
    /// Force [N] and torque about its axis point [N m] the particles exerted on mesh k this step.
    std::pair<Vec3, Vec3> mesh_load(std::size_t k) const;
    /// Binned wall stress of mesh k (axial_bins = 0 when the case asks for none).
    WallStressProfile mesh_stress(std::size_t k) const;
    /// Mesh k at its current pose (world frame), for output.
    TriangleMesh mesh_in_world(std::size_t k) const;
    /// Estimated heap memory in use [bytes].
    std::size_t memory_bytes() const;
    /// Wall time spent so far in each stage of step() [s] (output and cg are the caller's: 0 here).
    const StageTimes& stage_times() const;

    /// Asks the next step's force stage to also sum the elastic energy (sampling steps only, so
    /// other steps do not pay for it).
    void request_energy();
    /// Asks the next step to record every contact it applies (and the elastic energy), for
    /// coarse-graining; read them with recorded_contacts() after that step.
    void request_contacts();
    /// Contacts of the last recording step (pairs, box walls, meshes; j = -1 for walls).
    const std::vector<contact::RecordedContact>& recorded_contacts() const;
    /// Rotation angle of mesh k since its start [rad] and its axis direction.
    double mesh_angle(std::size_t k) const;
    Vec3 mesh_axis(std::size_t k) const;
    /// Energies, contacts, momenta at the current state. The elastic energy is that of the last
    /// step and is only valid when request_energy() was called before it (else 0).
    Diagnostics diagnostics() const;

    /// Complete state for a bit-exact restart, taken without changing the run: the integration
    /// state as the next step finds it (half-step velocities while the closing kick is pending) and
    /// the last neighbour build, which restore() repeats, so the restarted run continues bit for bit.
    io::Checkpoint checkpoint();
    /// Restores a checkpoint written by the same case (case hash checked).
    void restore(const io::Checkpoint& c);
    /// As above, taking the particle arrays over instead of copying them.
    void restore(io::Checkpoint&& c);
    /// Hash of the physics-relevant resolved case: case_hash_of(case_identity(scene())), taken
    /// once (guards restarts; recorded in run.h5 and summary.json).
    std::string case_hash() const;

    /// Health check: throws SimulationError naming particle, step and likely cause on NaN/Inf or a
    /// runaway overlap (δ/R above `max_overlap_ratio`).
    void check_health(double max_overlap_ratio = 0.5) const;

    struct Impl;

private:
    friend class DistributedSimulation;  // works on the state of its rank's part (distributed_simulation.hpp)
    /// The state the pipeline works on (for DistributedSimulation).
    SimState& state();
    void setup(const scene::Scene& scene, int threads, const io::Checkpoint* restart);
    /// restore() with the particle arrays given separately (copied or moved out of the checkpoint).
    void restore_from(const io::Checkpoint& c, particles::ParticleStore&& particles);
    std::unique_ptr<Impl> impl_;
};

}  // namespace screwdem::sim
