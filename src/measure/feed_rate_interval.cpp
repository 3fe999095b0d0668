#include "screwdem/measure/feed_rate_interval.hpp"

#include "screwdem/core/constants.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace screwdem::measure {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// P(|T_ν| ≤ t) for integer ν ≥ 1: Abramowitz & Stegun (1964) eq. 26.7.3 (ν odd) and 26.7.4
/// (ν even), with θ = atan(t / √ν).
double student_t_two_sided(double t, int dof) {
    const double theta = std::atan(t / std::sqrt(static_cast<double>(dof)));
    const double s = std::sin(theta), c = std::cos(theta), c2 = c * c;
    if (dof % 2 == 1) {
        if (dof == 1) return 2.0 * theta / pi;
        double term = c, sum = c;  // cos θ + (2/3) cos³ θ + (2·4)/(3·5) cos⁵ θ + … up to cos^{ν−2} θ
        for (int k = 1; 2 * k + 1 <= dof - 2; ++k) {
            term *= c2 * (2.0 * k) / (2.0 * k + 1.0);
            sum += term;
        }
        return 2.0 / pi * (theta + s * sum);
    }
    double term = 1.0, sum = 1.0;  // 1 + (1/2) cos² θ + (1·3)/(2·4) cos⁴ θ + … up to cos^{ν−2} θ
    for (int k = 1; 2 * k <= dof - 2; ++k) {
        term *= c2 * (2.0 * k - 1.0) / (2.0 * k);
        sum += term;
    }
    return s * sum;
}

double mean_of(std::span<const double> v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
}

/// Sample standard deviation over the values whose index is outside [skip_begin, skip_end).
double cv_without(std::span<const double> v, std::size_t skip_begin, std::size_t skip_end) {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
        if (i < skip_begin || i >= skip_end) {
            sum += v[i];
            ++n;
        }
    if (n < 2) return nan;
    const double mean = sum / static_cast<double>(n);
    if (mean == 0.0) return nan;
    double ss = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i)
        if (i < skip_begin || i >= skip_end) ss += (v[i] - mean) * (v[i] - mean);
    return std::sqrt(ss / static_cast<double>(n - 1)) / std::abs(mean);
}

}  // namespace

double student_t_quantile(double confidence, int dof) {
    if (dof < 1 || !(confidence > 0.0) || !(confidence < 1.0)) return nan;
    // A is increasing in t: bisection to the last bit on [0, hi].
    double lo = 0.0, hi = 1.0;
    while (student_t_two_sided(hi, dof) < confidence) hi *= 2.0;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (student_t_two_sided(mid, dof) < confidence ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

Interval batch_means_interval(std::span<const double> values, std::size_t batch_size, double confidence) {
    Interval r;
    r.low = r.high = r.half_width = nan;
    if (values.empty()) {
        r.value = nan;
        return r;
    }
    r.value = mean_of(values);
    if (batch_size == 0) return r;
    const std::size_t batches = values.size() / batch_size;
    r.samples = static_cast<int>(batches);
    if (batches < 2) return r;
    std::vector<double> means(batches);
    for (std::size_t b = 0; b < batches; ++b) means[b] = mean_of(values.subspan(b * batch_size, batch_size));
    const double m = mean_of(means);
    double ss = 0.0;
    for (double x : means) ss += (x - m) * (x - m);
    const double se = std::sqrt(ss / static_cast<double>(batches - 1) / static_cast<double>(batches));
    r.half_width = student_t_quantile(confidence, static_cast<int>(batches) - 1) * se;
    r.low = r.value - r.half_width;
    r.high = r.value + r.half_width;
    return r;
}

Interval cv_jackknife_interval(std::span<const double> values, std::size_t block_size, double confidence) {
    Interval r;
    r.low = r.high = r.half_width = nan;
    r.value = cv_without(values, 0, 0);
    if (block_size == 0 || !std::isfinite(r.value)) return r;
    const std::size_t blocks = values.size() / block_size;
    r.samples = static_cast<int>(blocks);
    if (blocks < 2) return r;
    std::vector<double> leave_out(blocks);
    for (std::size_t g = 0; g < blocks; ++g) {
        leave_out[g] = cv_without(values, g * block_size, (g + 1) * block_size);
        if (!std::isfinite(leave_out[g])) return r;
    }
    const double m = mean_of(leave_out);
    double ss = 0.0;
    for (double x : leave_out) ss += (x - m) * (x - m);
    const double g = static_cast<double>(blocks);
    const double se = std::sqrt((g - 1.0) / g * ss);
    r.half_width = student_t_quantile(confidence, static_cast<int>(blocks) - 1) * se;
    r.low = std::max(0.0, r.value - r.half_width);
    r.high = r.value + r.half_width;
    return r;
}

Interval slope_interval(std::span<const double> x, std::span<const double> y, double confidence) {
    Interval r;
    r.low = r.high = r.half_width = r.value = nan;
    const std::size_t n = std::min(x.size(), y.size());
    r.samples = static_cast<int>(n);
    if (n < 2) return r;
    const double mx = mean_of(x.first(n)), my = mean_of(y.first(n));
    double sxx = 0.0, sxy = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        sxx += (x[i] - mx) * (x[i] - mx);
        sxy += (x[i] - mx) * (y[i] - my);
    }
    if (!(sxx > 0.0)) return r;
    r.value = sxy / sxx;
    if (n < 3) return r;
    double ss = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double e = y[i] - my - r.value * (x[i] - mx);
        ss += e * e;
    }
    const double se = std::sqrt(ss / static_cast<double>(n - 2) / sxx);
    r.half_width = student_t_quantile(confidence, static_cast<int>(n) - 2) * se;
    r.low = r.value - r.half_width;
    r.high = r.value + r.half_width;
    return r;
}

}  // namespace screwdem::measure
