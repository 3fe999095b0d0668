#include "screwdem/measure/feed_rate_steady.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace screwdem::measure {

MserResult mser_truncation(std::span<const double> series, std::size_t batch) {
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
    for (std::size_t d = 0; d + 5 <= m; ++d)
        if (stat[d] < best) {
            best = stat[d];
            best_d = d;
        }
    r.truncation = best_d * batch;
    r.statistic = best;
    r.steady = 2 * best_d <= m;
    return r;
}

SteadyStart detect_steady_start(std::span<const double> times, std::span<const double> masses,
                                const HoldUpSeries& holdup, double origin, double end_time,
                                double rotation_period) {
    SteadyStart s;
    s.start_time = s.rate_start = origin;
    s.holdup_start = std::numeric_limits<double>::quiet_NaN();
    s.holdup_steady = holdup.empty();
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
        std::vector<double> t, h;
        for (std::size_t i = 0; i < holdup.times.size() && i < holdup.mass.size(); ++i)
            if (holdup.times[i] > origin && holdup.times[i] <= end_time) {
                t.push_back(holdup.times[i]);
                h.push_back(holdup.mass[i]);
            }
        const MserResult mh = mser_truncation(h, 5);
        s.holdup_steady = mh.steady;
        // The first kept sample opens the stationary part; without a truncation it starts at origin.
        s.holdup_start = mh.truncation > 0 && mh.truncation < t.size() ? t[mh.truncation - 1] : origin;
        s.start_time = std::max(s.start_time, s.holdup_start);
    }
    return s;
}

}  // namespace screwdem::measure
