#pragma once
/// \file
/// The particle counts from which a loop runs on several OpenMP threads, in one place. Below
/// them a parallel region's fork and barrier cost more than the loop's work (a step of a few
/// thousand particles lasts a fraction of a millisecond; on a shared machine a waiting thread
/// costs far more, docs/performance.md "Threads and the OpenMP wait policy"). None of them changes
/// a result: every loop they guard gives the same bits on any thread count (per-particle work, or
/// sums in a fixed order). They were set when each loop was made parallel, by A/B runs of the
/// box, screw and feeder benchmarks on the 2-core development machine.
///
/// bench/parallel_thresholds measures them: a settling dense bed of N beads (r = 1 mm, outlet
/// region above it), 300 steps with --threads 1 and --threads 2 side by side (3 pairs, median of
/// the per-pair ratio t2/t1 of each stage of summary.json's timing table, N = 128 ... 16384).
/// Measured on the shared 2-core machine at a load average of 7.3 at start and end (other builds
/// and runs on both cores), so a second thread mostly waits for a core; an idle machine was not
/// measured. Below a threshold both runs are serial, and their ratios (0.75 to 1.35) show the
/// noise. Under that load 2 threads were faster only at 8192 particles and up (pair forces 0.83,
/// whole step 0.88 at 8192; outlet 0.89 at 16384) and the kick/drift was slower even there. The
/// values are kept: the load, not the loops, sets those ratios, and the automatic thread count
/// keeps scenes below 5000 particles on one thread, so the thresholds below 5000 only act when
/// --threads asks for more.

#include <cstddef>

namespace screwdem::core {

/// Pair forces and box walls (contact/pair_traversal.hpp): the heaviest per-particle work.
/// bench/parallel_thresholds, stage pair_forces, t2/t1 (load 7.3): 0.99 at N = 128 (serial), 3.1 at
/// 256, 2.1 at 512 and 1024, 1.6 at 2048, 1.1 at 4096, 0.83 at 8192, 1.07 at 16384.
inline constexpr std::size_t parallel_min_pair_particles = 256;
/// Mesh candidate rows refreshed (walls/wall_candidates.cpp): a row is a grid scan, cheaper.
/// Not measured by bench/parallel_thresholds (its bed has no mesh wall).
inline constexpr std::size_t parallel_min_mesh_rows = 512;
/// The outlet's region test (sim/outlet.cpp): a few flops per particle.
/// bench/parallel_thresholds, stage insertion_outlet, t2/t1 (load 7.3): 0.8 to 1.3 below 1024
/// (serial), 16 at 1024, 5.4 at 2048, 5.9 at 4096, 1.4 at 8192, 0.89 at 16384.
inline constexpr std::size_t parallel_min_outlet_particles = 1024;
/// Neighbour-list rows and the pair-history transfer (neighbour/verlet_neighbours.cpp,
/// contact/history.cpp): memory-bound passes over the list.
/// bench/parallel_thresholds, stage neighbour: under 0.2 us per step at every N (the settling bed
/// rebuilds its list hardly ever in 300 steps), so not resolved by it.
inline constexpr std::size_t parallel_min_list_particles = 4096;
/// Velocity-Verlet kicks and drifts, and the displacement check (integrate/velocity_verlet.cpp,
/// neighbour/verlet_neighbours.cpp): a few loads and stores per particle.
/// bench/parallel_thresholds, stage integration, t2/t1 (load 7.3): 0.75 to 1.24 below 8192
/// (serial), 1.34 at 8192, 1.63 at 16384.
inline constexpr std::size_t parallel_min_integration_particles = 8192;
/// Automatic thread count (sim/setup_stages.cpp): scenes with fewer particles run on one thread
/// unless --threads asks for more. bench/parallel_thresholds, whole step (loop less output),
/// t2/t1 (load 7.3): 0.98 at 128, 2.6 at 256, 1.9 at 512, 3.1 at 1024, 1.7 at 2048, 1.25 at
/// 4096, 0.88 at 8192, 1.11 at 16384.
inline constexpr std::size_t parallel_min_scene_particles = 5000;

}  // namespace screwdem::core
