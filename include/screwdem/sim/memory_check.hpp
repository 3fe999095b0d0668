#pragma once
/// \file
/// The memory a case will need, estimated from the Scene before any particle is allocated, and
/// the refusal of a case that needs more than the machine has available (unless forced): a case
/// of 10^9 particles used to run out of memory (std::bad_alloc) only after a minute of filling.

#include <cstdint>
#include <string>

#include "screwdem/scene/scene.hpp"

namespace screwdem::sim {

/// Bytes per particle of a running simulation: the particle arrays (5 vectors of 3 doubles,
/// 5 doubles, a material index and an id: 172 B), the neighbour list and the contact history.
/// Simulation::memory_bytes() (what `check` prints) measured at the start: 340 B per particle in
/// cases/demo_settle.toml (2000), 477 B in cases/bench/box.toml (20000), 193 B in
/// cases/feeder_demo.toml; about 2× that covers a bed whose contacts grow as it settles.
inline constexpr double bytes_per_particle = 1024.0;

/// Particles a case will hold at most, and the block that contributes most.
struct ParticleEstimate {
    double particles = 0.0;        ///< expected largest particle count
    std::string largest_key;       ///< key of the block contributing most ("insertion.0.count", ...)
    SourceLocation largest_where;  ///< where that block is
};

/// Fills: their count (or volume fraction × region volume / mean particle volume); rate
/// insertions: their mass over the run, at most what the domain holds at a solid fraction of
/// 0.64; imports: not counted (their file is read before anything else is allocated).
ParticleEstimate estimate_particles(const scene::Scene& scene);

/// MemAvailable of /proc/meminfo [bytes], or 0 when it cannot be read.
double available_memory_bytes();

/// Throws InputError (at the largest block, with the numbers) when the estimate exceeds the
/// available memory and `force` is false; returns the estimate in bytes.
double check_memory(const scene::Scene& scene, bool force);

}  // namespace screwdem::sim
