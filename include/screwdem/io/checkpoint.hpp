#pragma once
/// \file
/// Restart checkpoints: everything needed to continue a run bit for bit. A versioned binary file
/// (layout in docs/output.md): magic "SDEMCKPT", format version, an endianness probe, the payload
/// length, the payload, and a 64-bit FNV-1a checksum of the payload. Doubles are stored as their
/// raw IEEE-754 bytes, so the round trip is exact. Written to a temporary file and renamed, so a
/// checkpoint on disk is always complete; corrupt, truncated or foreign files raise InputError.

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "screwdem/particles/particle_store.hpp"

namespace screwdem::io {

/// Per-contact history of particle pairs keyed by stable ids (SoA). Each record holds
/// `values_per_record` doubles, e.g. 3 for a tangential spring, 6 with a rolling spring.
struct PairHistory {
    std::uint32_t values_per_record = 0;  ///< doubles per record
    std::vector<std::uint64_t> id_a;      ///< stable id of the first particle
    std::vector<std::uint64_t> id_b;      ///< stable id of the second particle
    std::vector<double> values;           ///< id_a.size() × values_per_record, record-major
};

/// Per-contact history of particle–wall contacts (SoA), same layout as PairHistory.
struct WallHistory {
    std::uint32_t values_per_record = 0;     ///< doubles per record
    std::vector<std::uint64_t> particle_id;  ///< stable particle id
    std::vector<std::uint32_t> wall_index;   ///< index of the wall (or smooth wall patch)
    std::vector<double> values;              ///< particle_id.size() × values_per_record
};

/// Per-contact history of particle–mesh contacts (the entries of walls::WallContactHistory), SoA.
/// Records of one particle are consecutive and in that particle's list order: the order decides
/// which entry a new contact takes over, so a restart continues bit for bit only if it is kept.
struct MeshHistory {
    std::uint32_t values_per_record = 0;     ///< doubles of the law state per record
    std::vector<std::uint32_t> mesh;         ///< index of the mesh ([[mesh]] order)
    std::vector<std::uint64_t> particle_id;  ///< stable particle id
    std::vector<std::uint32_t> triangle;     ///< triangle owning the contact at its last step
    std::vector<std::uint32_t> patch;        ///< smooth patch of that triangle
    std::vector<std::uint64_t> stamp;        ///< 1 + step the entry was last taken
    std::vector<double> normal;              ///< 3 per record: contact normal then (mesh body frame)
    std::vector<double> values;              ///< particle_id.size() × values_per_record
};

/// The state of a run at the end of a step.
struct Checkpoint {
    double time = 0.0;                              ///< simulated time [s]
    std::uint64_t step = 0;                         ///< steps completed
    std::uint64_t next_id = 0;                      ///< next stable id to hand out
    particles::ParticleStore particles;             ///< every array, including force and torque of the step
    PairHistory pair_history;                       ///< particle–particle contact history
    WallHistory wall_history;                       ///< particle–wall contact history (box walls)
    MeshHistory mesh_history;                       ///< particle–mesh contact history
    std::map<std::string, std::string> rng_states;  ///< named generator states (see rng_state())
    std::map<std::string, double> accumulators;     ///< named scalar accumulators (mass removed [kg], ...)
    /// Named arrays of doubles (format 3): the positions at the last neighbour build
    /// ("neighbour.positions_at_build", 3 per particle [m]) and the running sums of the
    /// coarse-graining windows, so that a restart continues without rebuilding at the restart step.
    std::map<std::string, std::vector<double>> arrays;
    std::string case_hash;  ///< hash of the resolved case; a restart checks it matches
    /// The resolved case (case.toml as the run wrote it) followed by a [content_hashes] table of
    /// the imported particle and mesh files; a restart compares it key by key with its own case
    /// and names the first key that differs. Empty in checkpoints of format versions 1 and 2.
    std::string case_text;
};

/// Current checkpoint format version written by write_checkpoint. Version 2 added the mesh
/// history section, version 3 the named arrays and the case text; older files are still read
/// (with an empty mesh history, no arrays, an empty case text).
inline constexpr std::uint32_t checkpoint_format_version = 3;

/// Writes `c` to `path` atomically (temp + fsync + rename). Throws std::invalid_argument when the
/// arrays are inconsistent and std::runtime_error when the file cannot be written.
void write_checkpoint(const std::string& path, const Checkpoint& c);

/// Reads a checkpoint; throws InputError naming the file and the problem (missing, wrong magic,
/// unsupported version, wrong byte order, truncated, checksum mismatch, inconsistent sizes).
Checkpoint read_checkpoint(const std::string& path);

/// The state of a Mersenne twister as text (operator<< of the standard library).
std::string rng_state(const std::mt19937_64& rng);

/// Restores a state produced by rng_state(); throws std::invalid_argument on bad text.
void restore_rng(std::mt19937_64& rng, const std::string& state);

/// 64-bit FNV-1a hash of a byte range (Fowler–Noll–Vo; offset basis 14695981039346656037,
/// prime 1099511628211), used as the checkpoint checksum.
std::uint64_t fnv1a64(const void* data, std::size_t size);

}  // namespace screwdem::io
