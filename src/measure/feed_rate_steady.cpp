#include "screwdem/measure/feed_rate_steady.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

namespace screwdem::measure {

MserResult mser_truncation(std::span<const double> series, std::size_t batch, std::size_t min_tail) {
    MserResult r;
    r.samples = series.size();
    r.statistic = std::numeric_limits<double>::quiet_NaN();
    if (batch == 0) return r;
    const std::size_t m = series.size() / batch;  // an incomplete last batch is dropped
    if (m < 10) return r;
    std::vector<double> z(m, 0.0);
    for (std::size_t j = 0; j < m; ++j) {
        for (std::size_t i = 0; i < batch; ++i) z[j] += series[j * batch + i];
        z[j] /= static_cast<double>(batch);
    }
    // Suffix sums give Σ_{j>d} (Z_j − Z̄_d)² = S2 − S1²/(m − d) for every d in one pass.
    // Values are shifted by their mean first so the difference does not cancel catastrophically.
    double shift = 0.0;
    for (double v : z) shift += v / static_cast<double>(m);
    double s1 = 0.0, s2 = 0.0, best = std::numeric_limits<double>::infinity();
    std::size_t best_d = 0;
    std::vector<double> stat(m, 0.0);
    for (std::size_t k = m; k-- > 0;) {
        const double v = z[k] - shift;
        s1 += v;
        s2 += v * v;
        const double left = static_cast<double>(m - k);
        stat[k] = std::max(0.0, s2 - s1 * s1 / left) / (left * left);
    }
    const std::size_t tail = std::max<std::size_t>(5, min_tail);
    for (std::size_t d = 0; d + tail <= m; ++d)
        if (stat[d] < best) {
            best = stat[d];
            best_d = d;
        }
    r.truncation = best_d * batch;
    r.statistic = best;
    r.steady = 2 * best_d <= m;
    return r;
}

namespace {

/// MSER-5 on the samples of `h` in (origin, end]: (steady, start time); with a rotation the
/// truncation leaves at least two revolutions of samples (see detect_steady_start).
std::pair<bool, double> holdup_start(const HoldUpSeries& h, double origin, double end, double rotation_period) {
    std::vector<double> t, m;
    for (std::size_t i = 0; i < h.times.size() && i < h.mass.size(); ++i)
        if (h.times[i] > origin && h.times[i] <= end) {
            t.push_back(h.times[i]);
            m.push_back(h.mass[i]);
        }
    std::size_t tail = 5;
    if (rotation_period > 0.0 && t.size() >= 2) {
        const double sample = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
        if (sample > 0.0) tail = static_cast<std::size_t>(std::ceil(2.0 * rotation_period / (5.0 * sample)));
    }
    const MserResult r = mser_truncation(m, 5, tail);
    // The first kept sample opens the stationary part; without a truncation it starts at origin.
    return {r.steady, r.truncation > 0 && r.truncation < t.size() ? t[r.truncation - 1] : origin};
}

}  // namespace

SteadyStart detect_steady_start(std::span<const double> times, std::span<const double> masses, const HoldUpSeries& holdup,
                                double origin, double end_time, double rotation_period, const HoldUpSeries& feeder) {
    SteadyStart s;
    s.start_time = s.rate_start = origin;
    s.holdup_start = std::numeric_limits<double>::quiet_NaN();
    s.holdup_steady = holdup.empty();
    s.feeder_start = std::numeric_limits<double>::quiet_NaN();
    s.feeder_steady = true;
    if (!(end_time > origin)) return s;
    const double width = rotation_period > 0.0 ? rotation_period / 16.0 : (end_time - origin) / 200.0;
    s.rate_bin_width = width;
    const auto bins = static_cast<std::size_t>(std::floor((end_time - origin) / width * (1.0 + 1e-12)));
    std::vector<double> rate(bins, 0.0);
    for (std::size_t k = 0; k < times.size() && k < masses.size(); ++k) {
        // Half-open bins (origin + iΔ, origin + (i+1)Δ], as everywhere in the feed-rate code.
        const double i = std::ceil((times[k] - origin) / width) - 1.0;
        if (i >= 0.0 && i < static_cast<double>(bins)) rate[static_cast<std::size_t>(i)] += masses[k] / width;
    }
    const MserResult mr = mser_truncation(rate, 5);
    s.rate_steady = mr.steady;
    s.rate_start = origin + static_cast<double>(mr.truncation) * width;
    s.start_time = s.rate_start;
    if (!holdup.empty()) {
        std::tie(s.holdup_steady, s.holdup_start) = holdup_start(holdup, origin, end_time, rotation_period);
        s.start_time = std::max(s.start_time, s.holdup_start);
    }
    if (!feeder.empty()) {
        std::tie(s.feeder_steady, s.feeder_start) = holdup_start(feeder, origin, end_time, rotation_period);
        s.start_time = std::max(s.start_time, s.feeder_start);
    }
    return s;
}

}  // namespace screwdem::measure
