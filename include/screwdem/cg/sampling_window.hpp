#pragma once
/// \file
/// When coarse-graining samples are taken: a time window [start, end] and a stride in steps.

#include <cstdint>
#include <limits>

namespace screwdem::cg {

/// Sampling schedule of a coarse-grainer, set in the case file (`cg.start`, `cg.end`, `cg.every`).
struct SamplingWindow {
    double start = 0.0;                                    ///< first sampling time [s]
    double end = std::numeric_limits<double>::infinity();  ///< last sampling time [s]
    std::uint64_t every = 1;                               ///< sample every N-th step (N >= 1)

    /// True if step `step` at time `time` [s] is a sampling step.
    bool due(std::uint64_t step, double time) const {
        return every > 0 && time >= start && time <= end && step % every == 0;
    }
};

}  // namespace screwdem::cg
