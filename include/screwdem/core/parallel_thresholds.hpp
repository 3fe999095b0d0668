#pragma once
/// \file
/// The particle counts from which a loop runs on several OpenMP threads, in one place. Below
/// them a parallel region's fork and barrier cost more than the loop's work (a step of a few
/// thousand particles lasts a fraction of a millisecond; on a shared machine a waiting thread
/// costs far more, docs/performance.md "Threads and the OpenMP wait policy"). None of them changes
/// a result: every loop they guard gives the same bits on any thread count (per-particle work, or
/// sums in a fixed order). They were set when each loop was made parallel, by A/B runs of the
/// box, screw and feeder benchmarks on the 2-core development machine; they have not been
/// re-measured together since, so they are starting points for a tuning run (bench/ab_cpu with
/// --threads-b 2), not optima.

#include <cstddef>

namespace screwdem::core {

/// Pair forces and box walls (contact/pair_traversal.hpp): the heaviest per-particle work.
inline constexpr std::size_t parallel_min_pair_particles = 256;
/// Mesh candidate rows refreshed (walls/wall_candidates.cpp): a row is a grid scan, cheaper.
inline constexpr std::size_t parallel_min_mesh_rows = 512;
/// The outlet's region test (sim/outlet.cpp): a few flops per particle.
inline constexpr std::size_t parallel_min_outlet_particles = 1024;
/// Neighbour-list rows and the pair-history transfer (neighbour/verlet_neighbours.cpp,
/// contact/history.cpp): memory-bound passes over the list.
inline constexpr std::size_t parallel_min_list_particles = 4096;
/// Velocity-Verlet kicks and drifts, and the displacement check (integrate/velocity_verlet.cpp,
/// neighbour/verlet_neighbours.cpp): a few loads and stores per particle.
inline constexpr std::size_t parallel_min_integration_particles = 8192;
/// Automatic thread count (sim/setup_stages.cpp): scenes with fewer particles run on one thread
/// unless --threads asks for more.
inline constexpr std::size_t parallel_min_scene_particles = 5000;

}  // namespace screwdem::core
