#pragma once
// Internal to the decomposed simulation (distributed_simulation.cpp, distributed_queries.cpp): its
// per-rank state and the records its messages carry. Not installed.

#include <bit>
#include <cstdint>
#include <memory>
#include <vector>

#include "screwdem/neighbour/neighbour_list.hpp"
#include "screwdem/particles/particle_store.hpp"
#include "screwdem/sim/distributed_simulation.hpp"
#include "screwdem/io/checkpoint.hpp"
#include "particle_fields.hpp"
#include "sim_state.hpp"

namespace screwdem::sim {

namespace distributed {

/// Histogram bins per rank of the work along the decomposed axis (the cut resolution is the
/// domain length / (bins_per_rank × ranks)).
inline constexpr std::size_t bins_per_rank = 128;

inline double as_double(std::uint64_t u) { return std::bit_cast<double>(u); }
inline std::uint64_t as_id(double d) { return std::bit_cast<std::uint64_t>(d); }

/// Doubles per particle in a migration or new-ghost message: id, x, v, ω, R, m, 1/m, I, 1/I, material.
inline constexpr std::size_t particle_record = 16;

inline void pack_particle(const particles::ParticleStore& p, std::size_t i, std::vector<double>& out) {
    const Vec3 &x = p.position[i], &v = p.velocity[i], &w = p.angular_velocity[i];
    out.insert(out.end(), {as_double(p.id[i]), x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z, p.radius[i], p.mass[i],
                           p.inverse_mass[i], p.inertia[i], p.inverse_inertia[i], static_cast<double>(p.material[i])});
}

/// Appends the particle of record `r` (particle_record doubles); force and torque zero.
inline void unpack_particle(const double* r, particles::ParticleStore& p) {
    p.id.push_back(as_id(r[0]));
    p.position.push_back({r[1], r[2], r[3]});
    p.velocity.push_back({r[4], r[5], r[6]});
    p.angular_velocity.push_back({r[7], r[8], r[9]});
    p.force.push_back({});
    p.torque.push_back({});
    p.radius.push_back(r[10]);
    p.mass.push_back(r[11]);
    p.inverse_mass.push_back(r[12]);
    p.inertia.push_back(r[13]);
    p.inverse_inertia.push_back(r[14]);
    p.material.push_back(static_cast<std::uint32_t>(r[15]));
}

/// Copies slot i of `from` onto the end of `to` (all arrays, force and torque included).
inline void append_slot(const particles::ParticleStore& from, std::size_t i, particles::ParticleStore& to) {
    for_each_field(from, to, [i](const auto& src, auto& dst) { dst.push_back(src[i]); });
}

/// Keeps slots [0, n) of every array.
inline void truncate(particles::ParticleStore& p, std::size_t n) {
    for_each_field(p, [n](auto& a) { a.resize(n); });
}

inline bool all_zero(const double* v, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k)
        if (v[k] != 0.0) return false;
    return true;
}

/// Keeps the pairs this rank evaluates: those whose particle of lower id is owned here (slot < owned).
inline neighbour::NeighbourList owned_pairs(const neighbour::NeighbourList& list, const std::vector<std::uint64_t>& id,
                                            std::size_t owned) {
    neighbour::NeighbourList out;
    out.offset.assign(list.offset.size(), 0);
    out.partner.reserve(list.partner.size());
    for (std::size_t i = 0; i + 1 < list.offset.size(); ++i) {
        for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
            const std::uint32_t j = list.partner[k];
            const std::size_t lower = id[i] < id[j] ? i : j;
            if (lower < owned) out.partner.push_back(j);
        }
        out.offset[i + 1] = static_cast<std::uint32_t>(out.partner.size());
    }
    return out;
}

/// Doubles per mesh-contact record in a migration message before its law values: particle id,
/// mesh, triangle, patch, stamp, normal (3); then io::MeshHistory::values_per_record values.
inline constexpr std::size_t mesh_record_head = 8;

/// Appends record k of `h` to a message.
inline void pack_mesh_record(const io::MeshHistory& h, std::size_t k, std::vector<double>& out) {
    out.insert(out.end(), {as_double(h.particle_id[k]), static_cast<double>(h.mesh[k]),
                           static_cast<double>(h.triangle[k]), static_cast<double>(h.patch[k]), as_double(h.stamp[k]),
                           h.normal[3 * k], h.normal[3 * k + 1], h.normal[3 * k + 2]});
    const double* v = h.values.data() + h.values_per_record * k;
    out.insert(out.end(), v, v + h.values_per_record);
}

/// Appends record k of `from` to `to` (same values_per_record).
inline void copy_mesh_record(const io::MeshHistory& from, std::size_t k, io::MeshHistory& to) {
    to.particle_id.push_back(from.particle_id[k]);
    to.mesh.push_back(from.mesh[k]);
    to.triangle.push_back(from.triangle[k]);
    to.patch.push_back(from.patch[k]);
    to.stamp.push_back(from.stamp[k]);
    to.normal.insert(to.normal.end(), from.normal.begin() + 3 * k, from.normal.begin() + 3 * k + 3);
    const auto v = from.values.begin() + static_cast<std::ptrdiff_t>(from.values_per_record * k);
    to.values.insert(to.values.end(), v, v + from.values_per_record);
}

/// Appends the message record at m (mesh_record_head + h.values_per_record doubles) to `h`.
inline void unpack_mesh_record(const double* m, io::MeshHistory& h) {
    h.particle_id.push_back(as_id(m[0]));
    h.mesh.push_back(static_cast<std::uint32_t>(m[1]));
    h.triangle.push_back(static_cast<std::uint32_t>(m[2]));
    h.patch.push_back(static_cast<std::uint32_t>(m[3]));
    h.stamp.push_back(as_id(m[4]));
    h.normal.insert(h.normal.end(), m + 5, m + 8);
    h.values.insert(h.values.end(), m + mesh_record_head, m + mesh_record_head + h.values_per_record);
}

/// Adds the point-to-point part of one exchange (what this rank sends to the others) to a tally.
inline void count_traffic(const std::vector<std::vector<double>>& send, int me, std::uint64_t& bytes,
                          std::uint64_t& messages) {
    for (std::size_t r = 0; r < send.size(); ++r) {
        if (static_cast<int>(r) == me || send[r].empty()) continue;
        bytes += sizeof(double) * send[r].size();
        ++messages;
    }
}

}  // namespace distributed

struct DistributedSimulation::State {
    parallel::Communicator* comm = nullptr;
    std::unique_ptr<Simulation> sim;  ///< the serial machinery; its state holds owned + ghosts
    SimState* s = nullptr;
    DistributedOptions options;
    parallel::Grid grid;                                 ///< rank boxes
    int fixed_axis = 0;                                  ///< the axis of DistributedOptions::fixed_cuts (or of `axis`)
    double ghost_width = 0.0;                            ///< 2 R_max + skin [m]
    std::size_t owned = 0;                               ///< slots [0, owned) are owned, [owned, size) ghosts
    std::vector<std::vector<std::uint32_t>> ghost_send;  ///< owned slots copied to rank r each step
    std::vector<std::size_t> ghost_begin;                ///< first ghost slot received from rank r
    std::vector<std::size_t> ghost_count;                ///< ghosts received from rank r
    std::vector<std::vector<double>> send, received;     ///< message buffers (kept between steps)
    std::size_t rebuilds = 0;
    std::uint64_t migrated = 0;  ///< particles this rank sent away
    double imbalance = 1.0;
    bool rotation = false;
    Traffic traffic;  ///< this rank's messages and bytes so far
};

}  // namespace screwdem::sim
