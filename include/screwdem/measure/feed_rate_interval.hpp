#pragma once
/// \file
/// Confidence intervals for statistics of a correlated, stationary series (the feed rate of a
/// screw feeder pulses once per flight passage, so neighbouring samples are not independent).
///
/// - Student-t quantile: exact two-sided quantile from the closed-form t distribution for integer
///   degrees of freedom (Abramowitz & Stegun 1964, eqs. 26.7.3 and 26.7.4), inverted by bisection.
/// - Batch means (Conway 1963; Schmeiser 1982, Oper. Res. 30, 556): the series is cut into B
///   consecutive batches much longer than its correlation time; the batch means are then nearly
///   independent and the mean's interval is x̄ ± t_{B−1} s_B / √B, s_B the sample standard
///   deviation of the batch means. B is the number of independent samples behind the mean.
/// - Block (delete-a-group) jackknife (Künsch 1989, Ann. Stat. 17, 1217; Efron & Stein 1981):
///   for a statistic θ of the whole series that is not a mean (a standard deviation, a CV), θ_(g)
///   is recomputed with block g left out, var(θ) = (G−1)/G Σ_g (θ_(g) − θ̄_(·))², and the interval
///   is θ ± t_{G−1} √var. Blocks longer than the correlation time keep it valid for dependent data.

#include <cstddef>
#include <span>

namespace screwdem::measure {

/// Two-sided Student-t quantile: the t with P(|T_ν| ≤ t) = confidence for ν = dof ≥ 1 degrees of
/// freedom (e.g. 12.706 for ν = 1, 2.228 for ν = 10 at 0.95). Returns NaN for dof < 1 or a
/// confidence outside (0, 1).
double student_t_quantile(double confidence, int dof);

/// An estimate with its two-sided confidence interval [low, high]; NaN where undefined.
struct Interval {
    double value = 0.0;       ///< point estimate (unit of the statistic)
    double low = 0.0;         ///< lower end of the interval
    double high = 0.0;        ///< upper end of the interval
    double half_width = 0.0;  ///< t · standard error (high − low)/2; NaN when samples < 2
    int samples = 0;          ///< independent samples behind it: batches or blocks
};

/// Batch-means interval of the mean of `values` in consecutive batches of `batch_size` values (an
/// incomplete last batch is dropped from the interval but kept in the point estimate, the plain
/// mean of all values). Needs ≥ 2 complete batches, else half_width, low and high are NaN.
Interval batch_means_interval(std::span<const double> values, std::size_t batch_size, double confidence = 0.95);

/// Coefficient of variation sd/mean of `values` (sample sd, n − 1 divisor) with a block-jackknife
/// interval over blocks of `block_size` consecutive values (values after the last complete block
/// stay in every subsample). NaN value for fewer than 2 values or a zero mean; NaN interval for
/// fewer than 2 blocks. The interval is clipped at 0 from below.
Interval cv_jackknife_interval(std::span<const double> values, std::size_t block_size, double confidence = 0.95);

/// Least-squares slope of y against x with its interval from the residual scatter (t_{n−2});
/// used on batch means of the hold-up, whose residuals are nearly independent. NaN interval for
/// fewer than 3 points; NaN slope for fewer than 2 or all x equal.
Interval slope_interval(std::span<const double> x, std::span<const double> y, double confidence = 0.95);

}  // namespace screwdem::measure
