#pragma once
/// \file
/// Where a feed-rate record becomes stationary, found from the data rather than assumed.
///
/// MSER-5 (White 1997, Simulation 69, 323; White, Cobb & Spratt 2000, Proc. Winter Simulation
/// Conf., 755): the series is averaged in batches of 5 values Z_1 … Z_m, and the truncation d* (in
/// batches) is the d minimising the marginal standard error
///
///   MSER(d) = Σ_{j>d} (Z_j − Z̄_d)² / (m − d)²,   Z̄_d the mean of the batches after d,
///
/// i.e. the start-up deletion that best trades the bias of the transient against the variance of a
/// shorter record. A minimum in the second half of the record (d* > m/2) means the run is too short
/// to have reached steady state (White 1997); d is searched up to m − 5 so that the statistic never
/// rests on a handful of batches.
///
/// For a feeder the rule is applied to the discharge-rate series, to the hold-up (the mass inside
/// the barrel) and, when given, to the feeder's whole hold-up (hopper + barrel: the mass present),
/// and steady state starts at the latest of them: a discharge that looks level while the barrel
/// or the hopper still fills or drains is not steady.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace screwdem::measure {

/// MSER truncation of a series.
struct MserResult {
    std::size_t truncation = 0;  ///< values to delete from the start: d* · batch
    std::size_t samples = 0;     ///< values in the series
    double statistic = 0.0;      ///< MSER(d*) [unit of the series, squared]; NaN when too short
    bool steady = false;         ///< d* ≤ m/2: the record holds a stationary part (White 1997)
};

/// MSER-`batch` truncation (MSER-5 for batch = 5). Needs ≥ 10 batches, else steady = false and
/// truncation = 0. d is searched while at least `min_tail` batches (≥ 5) remain after it.
MserResult mser_truncation(std::span<const double> series, std::size_t batch = 5, std::size_t min_tail = 5);

/// Mass held inside the feeder (the barrel), sampled: times [s] increasing, mass [kg].
struct HoldUpSeries {
    std::vector<double> times;  ///< sample times [s]
    std::vector<double> mass;   ///< hold-up at each time [kg]
    /// True when no samples are given (then only the discharge rate decides).
    bool empty() const { return times.empty(); }
};

/// Steady-state start found by MSER-5 on the discharge rate and on the hold-up.
struct SteadyStart {
    double start_time = 0.0;      ///< later of the two starts [s]
    double rate_start = 0.0;      ///< MSER-5 start of the discharge rate [s]
    double holdup_start = 0.0;    ///< MSER-5 start of the hold-up [s]; NaN without a hold-up series
    double rate_bin_width = 0.0;  ///< bin width of the rate series MSER ran on [s]
    bool rate_steady = false;     ///< MSER found a stationary part of the discharge rate
    bool holdup_steady = false;   ///< the same for the hold-up (true without a hold-up series)
    double feeder_start = 0.0;    ///< MSER-5 start of the feeder's whole hold-up [s]; NaN without one
    bool feeder_steady = true;    ///< the same for the feeder's hold-up (true without that series)
};

/// Runs MSER-5 on the discharge rate — events (times [s], masses [kg]) binned from `origin` to
/// `end_time` at τ/16 (a batch of 5 bins spans 5/16 of a revolution, and 10 batches, the least
/// MSER judges, fit in 3.2 revolutions), or (end − origin)/200 without rotation (τ = 0) — and on
/// the hold-up samples in (origin, end_time], and on the samples of the feeder's whole hold-up
/// (`feeder`, may be empty) in the same interval. With a rotation, the hold-ups' truncation is
/// searched only while two revolutions of samples remain after it: a hold-up oscillates once per
/// revolution (the flight passing the slot), and the last few batches of 5 samples, taken near a
/// crest, look stationary — MSER's minimum fell at the end of the record of a hold-up stationary
/// after 2 τ (a 9-s feeder run) until this limit.
SteadyStart detect_steady_start(std::span<const double> times, std::span<const double> masses,
                                const HoldUpSeries& holdup, double origin, double end_time, double rotation_period,
                                const HoldUpSeries& feeder = HoldUpSeries{});

}  // namespace screwdem::measure
