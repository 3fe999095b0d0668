#pragma once
// Private to the sim module: the set-up of a Simulation as named stages, run in this order by
// Simulation's constructor (docs/architecture.md, "Set-up"). Each stage has one job and reads or
// writes the SimState fields named in its comment; tests/sim/setup_stages_test.cpp tests each.
//   scene_stage       the scene, its materials and effects     -> scene, box, table, effects, rng, box walls
//   import_stage      [[import]] particles                     -> store, next_id, inserted
//   radii_stage       radii that set dt, skin and cell size    -> setup_{min,max,mean}_radius, skin
//   time_step_stage   time scales, dt and its limits           -> (returned: the caller sets scales, params)
//   walls_stage       [[mesh]] walls, solids, stress bins      -> meshes, mesh_solids
//   insertion_stage   fills now, rate inserters for later      -> store, fill_summaries, rate_inserters
//   threads_stage     thread count, insertion and outlet cadence -> threads, insert_every, remover
//   first_build_stage neighbour lists, law, step-0 forces      -> neighbours, list, dynamics, last_stats

#include <cstdint>
#include <vector>

#include "checkpoint_state.hpp"
#include "screwdem/contact/interaction_table.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/sim/insertion.hpp"
#include "screwdem/sim/simulation.hpp"
#include "screwdem/walls/closest_point.hpp"

namespace screwdem::sim {

struct SimState;

/// Takes the scene: the domain, the material-pair table, the effects, the insertion generator's
/// seed and the box walls' material (InputError for a wall_material the case does not define).
void scene_stage(SimState& s, const scene::Scene& scene);

/// Reads the particles of every [[import]] block into s.store (ids from s.next_id). Throws
/// InputError for a particle with a non-positive radius or outside the domain.
void import_stage(SimState& s);

/// The smallest, largest and mean radius of the case [m]: of the particles in s.store and of
/// every [[insertion]] size distribution (one mean per insertion block). A restart passes the
/// radii its checkpoint recorded, which are taken instead. Sets the Verlet skin s.skin
/// (neighbour.skin, or 0.2 × the mean radius = 0.1 mean diameter). Throws InputError when the case
/// has no particles at all.
void radii_stage(SimState& s, const SetupRadii* recorded);

/// Time scales of the scene for particles of radius r_min [m]: the smallest Rayleigh time
/// (Li et al. 2005), the shortest contact time at time.max_impact_speed (Hertz: Johnson 1985;
/// linear spring: π / ω_d), the stability limit min(0.2 t_c, 0.5 t_R (Hertz only)) and the time
/// step dt (time.dt, or time.rayleigh_fraction × t_R). `wall_material`: the box walls' material
/// index, or a negative value without box walls. Throws InputError naming the key when dt is above
/// the stability limit or below 1e-12 t_R.
TimeScales time_step_stage(const scene::Scene& scene, const contact::InteractionTable& table, double r_min,
                           std::int64_t wall_material);

/// Reads or generates every [[mesh]] wall into s.meshes (candidate margin 2 (r_max + skin)), with
/// its stress binning, and the inside test of each closed mesh into s.mesh_solids when particles
/// are to be inserted (`restart`: the fills are not generated again). Needs radii_stage's radii and
/// skin. Throws InputError for an unreadable or unusable mesh.
void walls_stage(SimState& s, bool restart);

/// True when a sphere (x, r) [m] touches no mesh wall of s and its centre is inside no closed mesh.
bool clear_of_meshes(const SimState& s, const Vec3& x, double r);

/// clear_of_meshes as an insertion predicate (empty without meshes: everything is clear).
ClearancePredicate mesh_clearance(const SimState& s);

/// The mesh walls' triangles in the world frame at their current pose (for the dense fill).
std::vector<walls::TriangleGeometry> mesh_world_triangles(const SimState& s);

/// Fills the fill regions (random or dense; not on a restart) and makes a RateInserter for each
/// rate insertion. Throws InputError for a rate region that can place no particle and for a
/// level_mass its level_region cannot hold.
void insertion_stage(SimState& s, bool restart);

/// The OpenMP thread count of the run (`threads` > 0: as given, made current by the caller before
/// the first stage; 0: serial below 5000 expected particles, else every core), the steps between
/// rate insertions (~1 ms) and the outlets' remover. `present`: the particles the run starts with.
void threads_stage(SimState& s, int threads, std::size_t present);

/// Sorts the particles by cell (when [neighbour] sort_every > 0), builds the neighbour list and
/// the mesh candidate rows, makes the contact law's Dynamics and evaluates the step-0 forces
/// without advancing any history (recording the contacts when `record_contacts`).
void first_build_stage(SimState& s, bool record_contacts);

/// The forces of the current state without advancing any contact history (Dynamics::forces_at_rest;
/// the mesh-contact entries are put back as they were, new contacts are created by the next step).
contact::ContactStats evaluate_at_rest(SimState& s);

}  // namespace screwdem::sim
