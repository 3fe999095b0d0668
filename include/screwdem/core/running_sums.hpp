#pragma once
/// \file
/// Running sums of an average over samples (coarse-graining fields, wall-stress bins), and putting
/// the sums of a checkpoint back into them.

#include <cstdint>
#include <vector>

namespace screwdem::core {

/// Puts saved running sums back into two accumulators and their sample count when both sizes fit
/// (a checkpoint of the same grid or binning); false, and nothing changed, when either size differs.
inline bool restore_sums_if_sized(std::uint64_t& samples, std::uint64_t saved_samples, std::vector<double>& a,
                                  const std::vector<double>& saved_a, std::vector<double>& b,
                                  const std::vector<double>& saved_b) {
    if (saved_a.size() != a.size() || saved_b.size() != b.size()) return false;
    a = saved_a;
    b = saved_b;
    samples = saved_samples;
    return true;
}

}  // namespace screwdem::core
