#include "screwdem/measure/feed_rate.hpp"

#include "screwdem/core/constants.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace screwdem::measure {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// Index of the half-open bin (t0 + iΔ, t0 + (i+1)Δ] holding t, so that an event exactly at a bin
/// edge belongs to the bin it closes — the same convention as the (t0, t1] of the mean.
long bin_index(double t, double t0, double width) { return static_cast<long>(std::ceil((t - t0) / width)) - 1; }

std::string number_label(double v, const char* unit) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%g%s", v, unit);
    return buffer;
}

/// In-place iterative radix-2 FFT (Cooley & Tukey 1965); size must be a power of two.
void fft(std::vector<std::complex<double>>& a) {
    const std::size_t n = a.size();
    for (std::size_t i = 1, j = 0; i < n; ++i) {
        std::size_t bit = n >> 1;
        for (; j & bit; bit >>= 1) j ^= bit;
        j ^= bit;
        if (i < j) std::swap(a[i], a[j]);
    }
    for (std::size_t len = 2; len <= n; len <<= 1) {
        const double angle = -2.0 * pi / static_cast<double>(len);
        const std::complex<double> step(std::cos(angle), std::sin(angle));
        for (std::size_t i = 0; i < n; i += len) {
            std::complex<double> w(1.0, 0.0);
            for (std::size_t k = 0; k < len / 2; ++k) {
                const auto u = a[i + k];
                const auto v = a[i + k + len / 2] * w;
                a[i + k] = u + v;
                a[i + k + len / 2] = u - v;
                w *= step;
            }
        }
    }
}

}  // namespace

/// Rates M_j / W of the n = ⌊(t1 − t0)/W⌋ windows tiling (t0, t1].
std::vector<double> window_rates(std::span<const double> times, std::span<const double> masses, double start_time,
                                 double end_time, double window) {
    if (!(window > 0.0) || !(end_time > start_time)) return {};
    // A tiny tolerance so that (t1 - t0) / W = 4 - 1e-15 from rounding still gives 4 windows.
    const long n = static_cast<long>(std::floor((end_time - start_time) / window * (1.0 + 1e-12)));
    if (n < 1) return {};
    std::vector<double> rate(static_cast<std::size_t>(n), 0.0);
    for (std::size_t k = 0; k < times.size(); ++k) {
        const long i = bin_index(times[k], start_time, window);
        if (i >= 0 && i < n) rate[static_cast<std::size_t>(i)] += masses[k] / window;
    }
    return rate;
}

WindowStatistics window_statistics(std::span<const double> times, std::span<const double> masses, double start_time,
                                   double end_time, double window) {
    WindowStatistics s;
    s.window = window;
    s.std_dev = s.cv = nan;
    s.cv_interval.value = s.cv_interval.low = s.cv_interval.high = s.cv_interval.half_width = nan;
    const std::vector<double> rate = window_rates(times, masses, start_time, end_time, window);
    const long n = static_cast<long>(rate.size());
    s.windows = static_cast<int>(n);
    if (n < 1) {
        s.mean = nan;
        return s;
    }
    double sum = 0.0;
    for (double r : rate) sum += r;
    s.mean = sum / static_cast<double>(n);
    if (n >= 2) {
        double ss = 0.0;
        for (double r : rate) ss += (r - s.mean) * (r - s.mean);
        s.std_dev = std::sqrt(ss / static_cast<double>(n - 1));
        if (s.mean != 0.0) s.cv = s.std_dev / std::abs(s.mean);
    }
    return s;
}

SpectrumPeak dominant_frequency(std::span<const double> series, double dt, double rotation_period) {
    SpectrumPeak peak;
    const std::size_t n = series.size();
    if (n < 4 || !(dt > 0.0)) return peak;
    peak.resolution_hz = 1.0 / (static_cast<double>(n) * dt);
    double mean = 0.0;
    for (double r : series) mean += r;
    mean /= static_cast<double>(n);
    std::size_t padded = 1;
    while (padded < 4 * n) padded <<= 1;
    std::vector<std::complex<double>> a(padded, {0.0, 0.0});
    for (std::size_t i = 0; i < n; ++i) {
        // Hann taper, Harris (1978) eq. 27, normalised over the n samples.
        const double w = 0.5 - 0.5 * std::cos(2.0 * pi * (static_cast<double>(i) + 0.5) / static_cast<double>(n));
        a[i] = w * (series[i] - mean);
    }
    fft(a);
    // Skip the first native bin: the taper's main lobe spreads the (removed) mean over |f| < 2/(nΔ)
    // and a residual trend would otherwise win.
    const std::size_t first = std::max<std::size_t>(1, padded / n);
    double best = 0.0, total = 0.0;
    std::size_t best_k = 0;
    for (std::size_t k = 1; k <= padded / 2; ++k) {
        const double p = std::norm(a[k]);
        total += p;
        if (k >= first && p > best) {
            best = p;
            best_k = k;
        }
    }
    if (best_k == 0 || !(best > 0.0)) return peak;
    peak.frequency_hz = static_cast<double>(best_k) / (static_cast<double>(padded) * dt);
    peak.per_rotation = rotation_period > 0.0 ? peak.frequency_hz * rotation_period : 0.0;
    // Per native bin: the grid is `padded / n` times finer than 1/(nΔ).
    peak.relative_power = total > 0.0 ? best * static_cast<double>(padded) / static_cast<double>(n) / total : 0.0;
    return peak;
}

namespace {

MassBalance mass_balance(const HoldUpSeries& h, double t0, double t1, double batch_length, std::size_t nb,
                         double mean_rate, double mean_half_width, double confidence) {
    // Batch means of the hold-up over the batches of the mean; a line through them gives dH/dt.
    MassBalance m;
    m.measured = true;
    std::vector<double> sum(nb, 0.0), count(nb, 0.0);
    double all = 0.0, all_n = 0.0;
    for (std::size_t i = 0; i < h.times.size() && i < h.mass.size(); ++i) {
        const double t = h.times[i];
        if (!(t > t0 && t <= t1)) continue;
        all += h.mass[i];
        all_n += 1.0;
        const long b = bin_index(t, t0, batch_length);
        if (b >= 0 && b < static_cast<long>(nb)) {
            sum[static_cast<std::size_t>(b)] += h.mass[i];
            count[static_cast<std::size_t>(b)] += 1.0;
        }
    }
    std::vector<double> centre, mean;
    for (std::size_t b = 0; b < nb; ++b)
        if (count[b] > 0.0) {
            centre.push_back(t0 + (static_cast<double>(b) + 0.5) * batch_length);
            mean.push_back(sum[b] / count[b]);
        }
    m.holdup_mean = all_n > 0.0 ? all / all_n : nan;
    m.drift = slope_interval(centre, mean, confidence);
    m.inflow = mean_rate + m.drift.value;
    // Inflow = outflow when the drift's interval holds 0, or when the whole interval is within the
    // mean feed rate's own half-width: such a drift cannot move the mean by more than its
    // uncertainty. Long, precise records otherwise flag drifts of 0.06 % of Q (a 14-s
    // level-controlled feeder run: dH/dt = -1.1e-5 +- 1.1e-5 kg/s at Q = 0.0188 +- 9.4e-5 kg/s).
    const double largest = std::max(std::abs(m.drift.low), std::abs(m.drift.high));
    m.agrees = (m.drift.low <= 0.0 && m.drift.high >= 0.0) || largest <= mean_half_width;
    return m;
}

/// A summary with every statistic NaN, filled in as far as the record allows.
FeedRateSummary empty_summary(const FeedRateOptions& options) {
    FeedRateSummary s;
    s.confidence = options.confidence;
    s.mean_rate = nan;
    s.mean_interval = {nan, nan, nan, nan, 0};
    s.balance.holdup_mean = s.balance.inflow = nan;
    s.balance.drift = {nan, nan, nan, nan, 0};
    s.feeder_balance = s.balance;
    s.trend.slope = {nan, nan, nan, nan, 0};
    s.trend.change_fraction = nan;
    s.peak.frequency_hz = s.peak.per_rotation = s.peak.resolution_hz = s.peak.relative_power = nan;
    return s;
}

/// Marks the record not steady and adds `why` to the reasons.
void not_steady(FeedRateSummary& s, const std::string& why) {
    s.steady = false;
    if (!s.steady_note.empty()) s.steady_note += "; ";
    s.steady_note += why;
}

/// The windows asked for, labelled, before their statistics are known.
void label_windows(FeedRateSummary& s, const FeedRateOptions& options, double tau) {
    for (double f : options.windows_in_periods) {
        if (!(tau > 0.0)) break;
        s.windows.push_back(window_statistics({}, {}, 0.0, 0.0, f * tau));
        s.windows.back().label = number_label(f, "tau");
    }
    for (double w : options.windows_in_seconds) {
        s.windows.push_back(window_statistics({}, {}, 0.0, 0.0, w));
        s.windows.back().label = number_label(w, "s");
    }
}

/// The windowed statistics, the binned rate series and its dominant frequency over (t0, t1].
void window_and_series_statistics(FeedRateSummary& s, std::span<const double> times, std::span<const double> masses,
                                  const FeedRateOptions& options, double tau) {
    const double t0 = s.start_time, t1 = s.end_time, span = t1 - t0;
    for (auto& w : s.windows) {
        const std::string label = w.label;
        w = window_statistics(times, masses, t0, t1, w.window);
        w.label = label;
        // Blocks of whole batches (whole revolutions), at least one window each.
        const auto per_block = static_cast<std::size_t>(
            std::max(1.0, std::floor(s.batch_length / w.window * (1.0 + 1e-12))));
        w.cv_interval = cv_jackknife_interval(window_rates(times, masses, t0, t1, w.window), per_block,
                                              options.confidence);
    }
    double width = options.bin_width;
    if (!(width > 0.0)) width = tau > 0.0 ? tau / 32.0 : span / 512.0;
    s.series.bin_width = width;
    s.series.rate = window_rates(times, masses, t0, t1, width);
    for (std::size_t i = 0; i < s.series.rate.size(); ++i)
        s.series.bin_centre.push_back(t0 + (static_cast<double>(i) + 0.5) * width);
    if (s.valid) s.peak = dominant_frequency(s.series.rate, width, tau);
    if (!(s.peak.frequency_hz > 0.0)) s.peak.frequency_hz = s.peak.per_rotation = nan;
}

/// Trend of the complete batches' rates (the same batches as the mean's interval).
void batch_trend(FeedRateSummary& s, const std::vector<double>& batch, std::size_t nb, double confidence) {
    const double t0 = s.start_time, span = s.end_time - s.start_time;
    std::vector<double> centre, rate;
    for (std::size_t b = 0; b < batch.size() && b < nb; ++b) {
        centre.push_back(t0 + (static_cast<double>(b) + 0.5) * s.batch_length);
        rate.push_back(batch[b]);
    }
    s.trend.slope = slope_interval(centre, rate, confidence);
    s.trend.tested = std::isfinite(s.trend.slope.half_width);
    s.trend.agrees = s.trend.tested && s.trend.slope.low <= 0.0 && s.trend.slope.high >= 0.0;
    s.trend.change_fraction = s.mean_rate != 0.0 ? s.trend.slope.value * span / s.mean_rate : nan;
}

/// The mass balances' part of the verdict: each untestable or failed balance with its reason.
void judge_balances(FeedRateSummary& s) {
    if (s.balance.measured) {
        if (!std::isfinite(s.balance.drift.half_width))
            not_steady(s, "fewer than 3 hold-up batches: the mass balance cannot be tested");
        else if (!s.balance.agrees) {
            char b[200];
            std::snprintf(b, sizeof b, "the hold-up still changes: dH/dt = %.3g +- %.2g kg/s (inflow != outflow)",
                          s.balance.drift.value, s.balance.drift.half_width);
            not_steady(s, b);
        }
    }
    if (s.feeder_balance.measured) {
        if (!std::isfinite(s.feeder_balance.drift.half_width))
            not_steady(s, "fewer than 3 batches: the feeder's mass balance cannot be tested");
        else if (!s.feeder_balance.agrees) {
            char b[240];
            std::snprintf(b, sizeof b,
                          "the feeder's hold-up (hopper + barrel) still changes: dM/dt = %.3g +- %.2g kg/s (supply %.4g "
                          "kg/s != discharge %.4g kg/s)",
                          s.feeder_balance.drift.value, s.feeder_balance.drift.half_width, s.feeder_balance.inflow,
                          s.mean_rate);
            not_steady(s, b);
        }
    }
}

/// The verdict: steady unless a test below says not, each failure with its reason in steady_note.
void judge_steadiness(FeedRateSummary& s) {
    const double t0 = s.start_time;
    s.steady = true;
    if (!s.valid) not_steady(s, s.note);
    if (!s.detection.rate_steady)
        not_steady(
            s,
            "the discharge rate has no stationary part (MSER-5 truncation in the second half of the record): run longer");
    if (!s.detection.holdup_steady)
        not_steady(s,
                   "the hold-up has no stationary part (MSER-5 truncation in the second half of the record): run longer");
    if (!s.detection.feeder_steady)
        not_steady(s,
                   "the feeder's hold-up (hopper + barrel) has no stationary part (MSER-5 truncation in the second half "
                   "of the record): the supply does not match the discharge (a level-controlled insertion holds it), "
                   "or run longer");
    if (t0 < s.detection.start_time - 1e-12) {
        char b[160];
        std::snprintf(b, sizeof b, "the given start-up time %.4g s is before the detected steady-state start %.4g s",
                      t0, s.detection.start_time);
        not_steady(s, b);
    }
    if (s.mean_interval.samples < 2) not_steady(s, "fewer than 2 batches after the start-up: no interval for the mean");
    judge_balances(s);
    if (s.mean_interval.samples >= 2 && !s.trend.tested)
        not_steady(s, "fewer than 3 batches: the trend of the feed rate cannot be tested");
    else if (s.trend.tested && !s.trend.agrees) {
        char b[240];
        std::snprintf(b, sizeof b,
                      "the feed rate drifts: its batch means change by %.3g +- %.2g kg/s per s (%+.1f %% of the mean over "
                      "the interval)",
                      s.trend.slope.value, s.trend.slope.half_width, 100.0 * s.trend.change_fraction);
        not_steady(s, b);
    }
}

}  // namespace

FeedRateSummary summarize_feed_rate(std::span<const double> times, std::span<const double> masses,
                                    const FeedRateOptions& options) {
    if (times.size() != masses.size())
        throw std::invalid_argument("summarize_feed_rate: times and masses differ in length");
    FeedRateSummary s = empty_summary(options);
    double t1 = options.end_time;
    const double tau = options.rotation_period;
    if (!(t1 > options.start_time) && !(options.start_up == FeedRateOptions::StartUp::detect && t1 > options.origin)) {
        t1 = options.start_time;
        for (double t : times) t1 = std::max(t1, t);
    }
    // The detection runs in both modes: with a given t0 it still says whether t0 is in steady state.
    s.detection = detect_steady_start(times, masses, options.holdup, options.origin, t1, tau, options.feeder_holdup);
    s.start_detected = options.start_up == FeedRateOptions::StartUp::detect;
    const double t0 = s.start_detected ? s.detection.start_time : options.start_time;
    s.start_time = t0;
    s.end_time = t1;
    for (std::size_t k = 0; k < times.size(); ++k) {
        if (times[k] > t0 && times[k] <= t1) {
            ++s.events;
            s.total_mass += masses[k];
        }
    }
    label_windows(s, options, tau);
    if (!(t1 > t0)) {
        s.note = "end time not after the start-up time: no measurement interval";
        not_steady(s, s.note);
        return s;
    }
    const double span = t1 - t0;
    s.mean_rate = s.total_mass / span;
    s.valid = s.events > 0;
    if (!s.valid) s.note = "no removals in the measurement interval (t0, t1]";

    // Batches of whole revolutions, at most 30 (Schmeiser 1982: 10 to 30 batches).
    s.batch_length = tau > 0.0 ? tau * std::max(1.0, std::ceil(span / (30.0 * tau) - 1e-9)) : span / 20.0;
    const std::vector<double> batch = window_rates(times, masses, t0, t1, s.batch_length);
    s.mean_interval = batch_means_interval(batch, 1, options.confidence);
    s.mean_interval.value = s.mean_rate;
    s.mean_interval.low = s.mean_rate - s.mean_interval.half_width;
    s.mean_interval.high = s.mean_rate + s.mean_interval.half_width;
    window_and_series_statistics(s, times, masses, options, tau);

    const auto nb = static_cast<std::size_t>(std::floor(span / s.batch_length * (1.0 + 1e-12)));
    if (!options.holdup.empty())
        s.balance = mass_balance(options.holdup, t0, t1, s.batch_length, nb, s.mean_rate, s.mean_interval.half_width,
                                 options.confidence);
    if (!options.feeder_holdup.empty())
        s.feeder_balance = mass_balance(options.feeder_holdup, t0, t1, s.batch_length, nb, s.mean_rate,
                                        s.mean_interval.half_width, options.confidence);
    batch_trend(s, batch, nb, options.confidence);
    judge_steadiness(s);
    return s;
}

std::vector<std::pair<std::string, double>> FeedRateSummary::key_values(const std::string& prefix) const {
    std::vector<std::pair<std::string, double>> kv;
    const std::string p = prefix + "feed_rate_";
    char level[16];
    std::snprintf(level, sizeof level, "ci%.0f_", 100.0 * confidence);
    const std::string ci = level;
    kv.emplace_back(p + "valid", valid ? 1.0 : 0.0);
    kv.emplace_back(p + "steady", steady ? 1.0 : 0.0);
    kv.emplace_back(p + "start_detected", start_detected ? 1.0 : 0.0);
    kv.emplace_back(p + "steady_start_rate_s", detection.rate_start);
    kv.emplace_back(p + "steady_start_holdup_s", detection.holdup_start);
    kv.emplace_back(p + "events", events);
    kv.emplace_back(p + "total_mass_kg", total_mass);
    kv.emplace_back(p + "start_time_s", start_time);
    kv.emplace_back(p + "end_time_s", end_time);
    kv.emplace_back(p + "mean_kg_per_s", mean_rate);
    kv.emplace_back(p + "mean_" + ci + "low_kg_per_s", mean_interval.low);
    kv.emplace_back(p + "mean_" + ci + "high_kg_per_s", mean_interval.high);
    kv.emplace_back(p + "mean_" + ci + "half_width_kg_per_s", mean_interval.half_width);
    kv.emplace_back(p + "mean_batches", mean_interval.samples);
    kv.emplace_back(p + "batch_length_s", batch_length);
    kv.emplace_back(p + "bin_width_s", series.bin_width);
    for (const auto& w : windows) {
        kv.emplace_back(p + "windows_window_" + w.label, w.windows);
        kv.emplace_back(p + "std_kg_per_s_window_" + w.label, w.std_dev);
        kv.emplace_back(p + "cv_window_" + w.label, w.cv);
        kv.emplace_back(p + "cv_" + ci + "low_window_" + w.label, w.cv_interval.low);
        kv.emplace_back(p + "cv_" + ci + "high_window_" + w.label, w.cv_interval.high);
        kv.emplace_back(p + "cv_blocks_window_" + w.label, w.cv_interval.samples);
    }
    kv.emplace_back(prefix + "dominant_frequency_hz", peak.frequency_hz);
    kv.emplace_back(prefix + "dominant_frequency_per_rotation", peak.per_rotation);
    kv.emplace_back(prefix + "dominant_frequency_resolution_hz", peak.resolution_hz);
    if (balance.measured) {
        kv.emplace_back(prefix + "holdup_mean_kg", balance.holdup_mean);
        kv.emplace_back(prefix + "holdup_drift_kg_per_s", balance.drift.value);
        kv.emplace_back(prefix + "holdup_drift_" + ci + "half_width_kg_per_s", balance.drift.half_width);
        kv.emplace_back(prefix + "feed_inflow_kg_per_s", balance.inflow);
        kv.emplace_back(prefix + "mass_balance_agrees", balance.agrees ? 1.0 : 0.0);
        kv.emplace_back(prefix + "mass_balance_imbalance_fraction",
                        mean_rate != 0.0 ? balance.drift.value / mean_rate : nan);
    }
    kv.emplace_back(p + "steady_start_feeder_s", detection.feeder_start);
    kv.emplace_back(p + "trend_kg_per_s2", trend.slope.value);
    kv.emplace_back(p + "trend_" + ci + "half_width_kg_per_s2", trend.slope.half_width);
    kv.emplace_back(p + "trend_change_fraction", trend.change_fraction);
    kv.emplace_back(p + "trend_agrees", trend.tested ? (trend.agrees ? 1.0 : 0.0) : nan);
    if (feeder_balance.measured) {
        kv.emplace_back(prefix + "feeder_holdup_mean_kg", feeder_balance.holdup_mean);
        kv.emplace_back(prefix + "feeder_holdup_drift_kg_per_s", feeder_balance.drift.value);
        kv.emplace_back(prefix + "feeder_holdup_drift_" + ci + "half_width_kg_per_s", feeder_balance.drift.half_width);
        kv.emplace_back(prefix + "feeder_supply_kg_per_s", feeder_balance.inflow);
        kv.emplace_back(prefix + "feeder_balance_agrees", feeder_balance.agrees ? 1.0 : 0.0);
    }
    return kv;
}

std::string FeedRateSummary::start_method() const {
    if (!start_detected) return "given: output.startup_time";
    if (balance.measured && feeder_balance.measured)
        return "detected: MSER-5 on the discharge rate, the barrel hold-up and the feeder hold-up";
    if (balance.measured) return "detected: MSER-5 on the discharge rate and the hold-up";
    if (feeder_balance.measured) return "detected: MSER-5 on the discharge rate and the feeder hold-up";
    return "detected: MSER-5 on the discharge rate";
}

std::vector<std::pair<std::string, std::string>> FeedRateSummary::text_values(const std::string& prefix) const {
    std::vector<std::pair<std::string, std::string>> kv;
    const std::string p = prefix + "feed_rate_";
    kv.emplace_back(p + "start_method", start_method());
    if (!note.empty()) kv.emplace_back(p + "note", note);
    if (!steady_note.empty()) kv.emplace_back(p + "steady_note", steady_note);
    return kv;
}

std::vector<FeedRateSummary> summarize_plane_crossings(const PlaneCrossingSeries& series, const FeedRateOptions& options) {
    const std::size_t planes = series.planes();
    if (series.net_mass.size() != series.times.size() * planes)
        throw std::invalid_argument("summarize_plane_crossings: net_mass must hold times.size() x planes values");
    std::vector<FeedRateSummary> out;
    std::vector<double> mass(series.times.size());
    for (std::size_t p = 0; p < planes; ++p) {
        for (std::size_t i = 0; i < series.times.size(); ++i) mass[i] = series.net_mass[i * planes + p];
        FeedRateOptions o = options;
        if (!(o.end_time > o.start_time) && !series.times.empty()) o.end_time = series.times.back();
        out.push_back(summarize_feed_rate(series.times, mass, o));
    }
    return out;
}

}  // namespace screwdem::measure
