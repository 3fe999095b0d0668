#pragma once
/// \file
/// What a snapshot may hold beyond the standard particle arrays (docs/output.md, "Forces and
/// contacts in snapshots"): each particle's force and torque of the snapshot's step, and the list
/// of the contacts that step applied — particle pairs and particle–wall contacts, each with the
/// ids involved, the force on the first particle, its branch vector and the overlap. The run
/// (sim module) fills a ContactList from the contacts a force evaluation recorded; RunFile writes
/// it to /snapshots/NNNNNN/contacts and shows it in run.xmf as its own grid.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "screwdem/core/vec3.hpp"

namespace screwdem::io {

/// The contacts of one force evaluation, one entry per contact (structure of arrays).
struct ContactList {
    std::vector<std::uint64_t> id_i;  ///< id of the particle the force acts on
    std::vector<std::int64_t> id_j;   ///< id of the partner particle, -1 for a wall
    std::vector<std::int64_t> wall;   ///< index into wall_names for a wall contact, -1 for a pair
    std::vector<Vec3> point;          ///< contact point [m] (for walls: on the wall surface)
    std::vector<Vec3> force;          ///< force on particle id_i [N] (the partner gets −force)
    /// Lever arm of the force on id_i [m]: from its centre towards the contact, of the length
    /// the contact law uses for the torque (R_i − δ/2, or R_i with contact.lever_arm = "radius").
    std::vector<Vec3> branch;
    /// Lever arm of the reaction on the partner particle [m] (zero for a wall contact).
    std::vector<Vec3> branch_j;
    std::vector<double> overlap;  ///< overlap δ [m]
    /// Names of the walls `wall` indexes: "box_x_lo", "box_x_hi", ..., "box_z_hi", then the meshes.
    std::vector<std::string> wall_names;

    /// Number of contacts.
    std::size_t size() const { return id_i.size(); }
    /// Appends one contact.
    void push_back(std::uint64_t i, std::int64_t j, std::int64_t w, const Vec3& x, const Vec3& f, const Vec3& b,
                   const Vec3& bj, double delta) {
        id_i.push_back(i);
        id_j.push_back(j);
        wall.push_back(w);
        point.push_back(x);
        force.push_back(f);
        branch.push_back(b);
        branch_j.push_back(bj);
        overlap.push_back(delta);
    }
};

/// Optional content of a snapshot (RunFile::append_snapshot).
struct SnapshotExtras {
    bool force = false;                     ///< write the particles' `force` array as /snapshots/NNNNNN/force [N]
    bool torque = false;                    ///< write the particles' `torque` array as /snapshots/NNNNNN/torque [N m]
    const ContactList* contacts = nullptr;  ///< write /snapshots/NNNNNN/contacts (null: no list)
};

}  // namespace screwdem::io
