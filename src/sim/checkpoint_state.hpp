#pragma once
// Private to the sim module: the checkpoint as the sum of its components. Each component (the
// integrator, the neighbour reference, the mesh candidate rows, insertion, fills, outlets, rate
// inserters, wall stress sums, contact histories) has one typed save and one load, and the names
// it uses in io::Checkpoint are written once, in its field list (checkpoint_state.cpp): the file
// layout of format version 3 (docs/output.md) is unchanged, so checkpoints of earlier binaries
// are read as before.

#include <optional>
#include <string>

#include "screwdem/io/checkpoint.hpp"
#include "screwdem/walls/mesh_contact_law.hpp"
#include "screwdem/walls/wall_set.hpp"

namespace screwdem::sim {

struct SimState;

/// The radii that set dt, skin and cell size [m], as the run that wrote a checkpoint had them.
struct SetupRadii {
    double min = 0.0, max = 0.0, mean = 0.0;
};

/// The radii recorded in `c`; none in checkpoints of binaries that did not record them.
std::optional<SetupRadii> recorded_setup_radii(const io::Checkpoint& c);

/// Every live mesh-contact entry, particles in increasing id, each particle's entries in list order.
io::MeshHistory export_mesh_history(const walls::WallSet<walls::MeshContactHistory>& meshes);

/// Puts the entries back (after the candidate rebuild of restore(), whose purge would drop them).
/// Indices are checked against this case's meshes; a mismatch is an InputError naming `case_file`.
void import_mesh_history(walls::WallSet<walls::MeshContactHistory>& meshes, const io::MeshHistory& h,
                         const std::string& case_file);

/// Writes every component of `s` into `c` except the particle arrays and the case hash. The state
/// is taken as the next step finds it and nothing in `s` changes.
void save_components(const SimState& s, io::Checkpoint& c);

/// Reads every component back into `s`, whose particles are already the checkpoint's, and repeats
/// the checkpointed neighbour build (positions, allowances, mesh rows), so that the restarted run
/// continues bit for bit. Components an older checkpoint lacks take their start values (with a
/// warning on `std::cerr` where averages lose their past).
void load_components(SimState& s, const io::Checkpoint& c);

}  // namespace screwdem::sim
