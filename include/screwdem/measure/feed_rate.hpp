#pragma once
/// \file
/// Discharged mass flow rate of an outlet (or net flow through an axial plane) from its event
/// history, and the statistics of its fluctuations. Pure functions on arrays: no I/O, no HDF5.
///
/// Estimators (definitions and derivations in docs/feed-rate.md):
/// - mean rate: Q = M(t0, t1] / (t1 - t0), M the mass of the events with t0 < t_k <= t1 — the
///   start-up transient t <= t0 is excluded.
/// - rate series: events binned at width Δ from t0, rate_i = M_i / Δ (incomplete last bin dropped).
/// - fluctuations at averaging window W: (t0, t1] is tiled with n = floor((t1 - t0) / W)
///   non-overlapping windows, Q_j = M_j / W; sd is the sample standard deviation (n - 1 divisor)
///   of the Q_j and CV = sd / Q. This is the "blend uniformity over a sampling time" measure of
///   feeder studies; for a sinusoid of amplitude A it gives A |sinc(π f W)| / √2 and for Poisson
///   (shot-noise) removals of particles of mass m it gives CV = 1 / √(Q W / m).
/// - dominant frequency: Schuster periodogram (Schuster 1898; Press et al., Numerical Recipes
///   3rd ed. §13.4, eq. 13.4.5) |Σ_i w_i (r_i − r̄) e^{−2πi f t_i}|² of the mean-removed binned
///   rate with a Hann taper w_i (Harris 1978, Proc. IEEE 66, eq. 27) against leakage, evaluated by
///   FFT on the series zero-padded to a power of two ≥ 4 n (a finer grid than the native
///   resolution 1 / (n Δ), which is what `resolution_hz` reports). The zero frequency is skipped.
///   Welch averaging (Welch 1967) is not used: it widens the bins, and a run holds few rotations.
/// - steady-state start: given (output.startup_time) or detected by MSER-5 on the discharge rate
///   and the hold-up (feed_rate_steady.hpp).
/// - uncertainty (feed_rate_interval.hpp): the mean by batch means over batches of whole
///   revolutions, L_b = τ · max(1, ⌈T / (30 τ)⌉) (T / 20 without rotation), so the flight pulsation
///   cancels inside each batch; CV(W) by a block jackknife over blocks of ⌊L_b / W⌋ windows (at
///   least one); the hold-up drift dH/dt by a straight line through the hold-up's batch means.
///   Inflow into the barrel is Q + dH/dt by conservation; the mass balance agrees when the drift's
///   interval contains 0. Undefined numbers (too few windows, batches or blocks) are NaN, which
///   summary.json writes as null — never 0.

#include "screwdem/measure/feed_rate_interval.hpp"
#include "screwdem/measure/feed_rate_steady.hpp"

#include <span>
#include <string>
#include <utility>
#include <vector>

namespace screwdem::measure {

/// Settings of summarize_feed_rate.
struct FeedRateOptions {
    double start_time = 0.0;       ///< t0: events at t <= t0 are start-up and excluded [s]
    double end_time = 0.0;         ///< t1: end of the record [s]; <= t0 means "the last event time"
    double rotation_period = 0.0;  ///< τ = 2π/ω of the screw [s]; 0 = no rotation
    double bin_width = 0.0;        ///< Δ of the rate series [s]; 0 = τ/32, or (t1 − t0)/512 without τ
    /// Averaging windows in units of τ (used only when τ > 0) [-].
    std::vector<double> windows_in_periods = {0.125, 0.25, 0.5, 1.0, 2.0};
    /// Further averaging windows in seconds [s].
    std::vector<double> windows_in_seconds = {};
    /// Where the statistics start: at start_time as given, or where detect_steady_start finds
    /// steady state (start_time is then ignored).
    enum class StartUp { given, detect };
    StartUp start_up = StartUp::given;  ///< given start_time or detected steady state
    double origin = 0.0;                ///< start of the record, for the detection [s]
    HoldUpSeries holdup;                ///< hold-up inside the barrel (may be empty) [s, kg]
    /// The feeder's whole hold-up, hopper + barrel (the mass present: inserted minus removed), may
    /// be empty [s, kg]. A hopper that fills or drains shows here, not in the barrel.
    HoldUpSeries feeder_holdup;
    double confidence = 0.95;  ///< level of every interval [-]
};

/// Rate averaged over non-overlapping windows of one length.
struct WindowStatistics {
    std::string label;     ///< key suffix: "0.25tau" or "0.01s"
    double window = 0.0;   ///< W [s]
    int windows = 0;       ///< number of complete windows n in (t0, t1]; sd needs n >= 2
    double mean = 0.0;     ///< mean of the window rates [kg/s]
    double std_dev = 0.0;  ///< sample standard deviation of the window rates [kg/s]; NaN if n < 2
    double cv = 0.0;       ///< std_dev / mean [-]; NaN if n < 2 or the mean is 0
    /// CV with its block-jackknife interval; samples = blocks (independent samples) [-].
    Interval cv_interval;
};

/// Hold-up balance over the measurement interval: inflow into the barrel minus its outflow (the
/// discharge) equals dH/dt, so steady state is where dH/dt = 0 within its interval.
struct MassBalance {
    bool measured = false;     ///< a hold-up series was given
    double holdup_mean = 0.0;  ///< mean hold-up over (t0, t1] [kg]; NaN without samples
    Interval drift;            ///< dH/dt: slope through the batch means of the hold-up [kg/s]
    double inflow = 0.0;       ///< Q + dH/dt: mass entering the barrel per second [kg/s]
    bool agrees = false;  ///< inflow = outflow: the drift's interval contains 0, or lies within ± the mean's half-width
};

/// Trend of the feed rate over (t0, t1]: the least-squares slope of the batch rates (batches of
/// whole revolutions, in which the flight pulsation cancels, so their residuals are nearly
/// independent) against the batch centres, with its interval (t_{B−2}). A stationary feed has no
/// trend; a hopper that fills or drains makes one that MSER and a level hold-up do not see.
struct RateTrend {
    bool tested = false;           ///< at least 3 batches (else the interval is NaN)
    Interval slope;                ///< dQ/dt [kg/s per s]; samples = batches
    double change_fraction = 0.0;  ///< slope (t1 − t0) / Q: relative change over the interval [-]
    bool agrees = false;           ///< the slope's interval contains 0 (no trend)
};

/// Strongest non-zero frequency of the rate fluctuations.
struct SpectrumPeak {
    double frequency_hz = 0.0;   ///< f [Hz]; 0 when the series is too short or flat
    double per_rotation = 0.0;   ///< f τ: frequency in units of the rotation frequency [-]; 0 if τ = 0
    double resolution_hz = 0.0;  ///< native bin width 1 / (n Δ) [Hz]
    /// Peak power over the total fluctuation power per native bin [-]: 1/ENBW = 1/1.5 for a pure
    /// tone under the Hann taper (Harris 1978, Table 1); for white noise each bin holds about
    /// 2/n and the largest of the n/2 bins about ln(n/2) 2/n.
    double relative_power = 0.0;
};

/// Binned rate series.
struct RateSeries {
    double bin_width = 0.0;          ///< Δ [s]
    std::vector<double> bin_centre;  ///< t0 + (i + ½) Δ [s]
    std::vector<double> rate;        ///< M_i / Δ [kg/s]
};

/// Everything summarize_feed_rate measures.
struct FeedRateSummary {
    bool valid = false;       ///< false when no events fall in (t0, t1] or t1 <= t0; undefined numbers are then NaN
    std::string note;         ///< why not valid ("" when valid)
    double start_time = 0.0;  ///< t0 used [s]
    double end_time = 0.0;    ///< t1 used [s]
    int events = 0;           ///< events in (t0, t1]
    double total_mass = 0.0;  ///< their summed (signed) mass [kg]
    double mean_rate = 0.0;   ///< total_mass / (t1 − t0) [kg/s]
    RateSeries series;        ///< binned rate
    std::vector<WindowStatistics> windows;  ///< one per requested window, τ-windows first
    SpectrumPeak peak;                      ///< dominant fluctuation frequency
    bool start_detected = false;            ///< t0 came from detect_steady_start, not from the options
    SteadyStart detection;                  ///< what the detection found (run also when t0 is given)
    /// Statistics describe a steady state: the detection found one in every series, t0 is not
    /// before it, the barrel's and the feeder's mass balances agree (when their hold-ups are given),
    /// the batch rates have no trend and the mean has ≥ 3 batches.
    bool steady = false;
    std::string steady_note;    ///< why not steady ("" when steady)
    double batch_length = 0.0;  ///< L_b of the batch means [s]
    Interval mean_interval;     ///< mean rate with its batch-means interval; samples = batches [kg/s]
    MassBalance balance;        ///< barrel hold-up drift, inflow against outflow
    /// The feeder's whole hold-up (hopper + barrel): its drift dM/dt, and `inflow` = Q + dM/dt, the
    /// supply (insertion) rate by conservation; agrees when supply = discharge.
    MassBalance feeder_balance;
    RateTrend trend;  ///< trend of the batch rates

    /// Flat (key, value) pairs for summary.json; keys start with `prefix` (e.g. "" or "plane_0_"):
    /// feed_rate_valid, feed_rate_events, feed_rate_total_mass_kg, feed_rate_start_time_s,
    /// feed_rate_end_time_s, feed_rate_mean_kg_per_s, feed_rate_bin_width_s, per window
    /// feed_rate_windows_window_<l>, feed_rate_std_kg_per_s_window_<l>, feed_rate_cv_window_<l>,
    /// then dominant_frequency_hz, dominant_frequency_per_rotation, dominant_frequency_resolution_hz.
    /// The steady-state, interval and mass-balance keys follow (all ending in their unit, or a
    /// count / flag / ratio): feed_rate_steady, feed_rate_start_detected,
    /// feed_rate_steady_start_rate_s, feed_rate_steady_start_holdup_s,
    /// feed_rate_mean_ci95_{low,high,half_width}_kg_per_s, feed_rate_mean_batches,
    /// feed_rate_batch_length_s, per window feed_rate_cv_ci95_{low,high}_window_<l> and
    /// feed_rate_cv_blocks_window_<l>, and with a hold-up holdup_mean_kg, holdup_drift_kg_per_s,
    /// holdup_drift_ci95_half_width_kg_per_s, feed_inflow_kg_per_s, mass_balance_agrees,
    /// mass_balance_imbalance_fraction; the trend feed_rate_steady_start_feeder_s,
    /// feed_rate_trend_kg_per_s2, feed_rate_trend_ci95_half_width_kg_per_s2,
    /// feed_rate_trend_change_fraction, feed_rate_trend_agrees; with a feeder hold-up
    /// feeder_holdup_mean_kg, feeder_holdup_drift_kg_per_s,
    /// feeder_holdup_drift_ci95_half_width_kg_per_s, feeder_supply_kg_per_s, feeder_balance_agrees.
    /// "ci95" follows the confidence (ci90 at 0.9). NaN = undefined.
    std::vector<std::pair<std::string, double>> key_values(const std::string& prefix = "") const;
    /// Text keys: feed_rate_start_method, feed_rate_note (when not valid), feed_rate_steady_note
    /// (when not steady).
    std::vector<std::pair<std::string, std::string>> text_values(const std::string& prefix = "") const;
    /// How t0 was found: "given: output.startup_time" or "detected: MSER-5 on …" naming the series.
    std::string start_method() const;
    double confidence = 0.95;  ///< level of the intervals [-]
};

/// Summary of an event history: `times` [s] (any order) and `masses` [kg] of equal length.
/// Masses may be negative (net crossings). Throws std::invalid_argument on unequal lengths.
FeedRateSummary summarize_feed_rate(std::span<const double> times, std::span<const double> masses,
                                    const FeedRateOptions& options);

/// Rate averaged over windows of length `window` tiling (t0, t1] (see the file comment).
WindowStatistics window_statistics(std::span<const double> times, std::span<const double> masses, double start_time,
                                   double end_time, double window);

/// Dominant frequency of a uniformly sampled series (spacing `dt` [s]); see the file comment.
SpectrumPeak dominant_frequency(std::span<const double> series, double dt, double rotation_period);

/// Net mass that crossed axial planes, sampled over consecutive intervals: interval i is
/// (times[i−1], times[i]] with times[−1] = start; net_mass[i * planes() + p] is the mass that
/// crossed plane p in +z minus the mass that crossed in −z during interval i [kg].
struct PlaneCrossingSeries {
    double start = 0.0;            ///< start of the first interval [s]
    std::vector<double> plane_z;   ///< axial positions of the planes [m]
    std::vector<double> times;     ///< end of each interval [s], increasing
    std::vector<double> net_mass;  ///< row-major [interval][plane] [kg]
    /// Number of planes.
    std::size_t planes() const { return plane_z.size(); }
};

/// One summary per plane: the net mass of each interval is an event at the interval's end, so
/// windows and bins should be multiples of the sampling interval. Throws std::invalid_argument
/// when net_mass.size() != times.size() * planes().
std::vector<FeedRateSummary> summarize_plane_crossings(const PlaneCrossingSeries& series, const FeedRateOptions& options);

}  // namespace screwdem::measure
