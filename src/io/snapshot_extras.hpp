#pragma once
/// \file
/// Writing and describing the optional content of a snapshot (forces, torques, the contact list;
/// include/screwdem/io/contact_output.hpp), private to the io module: RunFile calls these for
/// each snapshot and, when a run file is resumed, to rebuild run.xmf from what the file holds.

#include <cstddef>
#include <string>

#include "screwdem/io/contact_output.hpp"
#include "screwdem/io/hdf5_support.hpp"
#include "screwdem/io/xdmf.hpp"
#include "screwdem/particles/particle_store.hpp"

namespace screwdem::io::detail {

/// Bytes the extras of a snapshot of n particles add to run.h5 (for the free-space check).
double snapshot_extras_bytes(std::size_t n, const SnapshotExtras& extras);

/// Writes the extras into the open snapshot group `group`; returns the number of HDF5 objects
/// created (for RunFile's periodic reopen).
std::size_t write_snapshot_extras(hid_t group, const particles::ParticleStore& p, const SnapshotExtras& extras);

/// What an existing snapshot group holds beyond the standard arrays (for a resumed file).
struct ExistingExtras {
    bool force = false, torque = false;
    bool contacts = false;
    std::size_t contact_count = 0;
};
/// Looks at the snapshot group `group` of `file`.
ExistingExtras existing_extras(hid_t file, const std::string& group);

/// Adds the point arrays `force` and `torque` of snapshot group `group` to its particle grid.
void add_particle_arrays(XdmfGrid& grid, const std::string& group, bool force, bool torque);

/// The XDMF grid "contacts" of snapshot group `group` holding n contacts: a Polyvertex at the
/// contact points with the force, branch, overlap and ids as point attributes.
XdmfGrid contact_grid(const std::string& group, std::size_t n);

}  // namespace screwdem::io::detail
