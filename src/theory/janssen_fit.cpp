// Weighted least-squares fit of sigma0 exp(-K zeta); see janssen_fit.hpp.
#include "screwdem/theory/janssen_fit.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace screwdem::theory {

namespace {

/// Number of points; std::invalid_argument unless the sizes agree and there are at least 3.
std::size_t checked_size(const std::vector<double>& z, const std::vector<double>& s, const std::vector<double>& w) {
    const std::size_t n = z.size();
    if (s.size() != n || (!w.empty() && w.size() != n))
        throw std::invalid_argument("janssen fit: zeta, sigma and weights must have equal sizes");
    if (n < 3) throw std::invalid_argument("janssen fit: need at least 3 points");
    return n;
}

}  // namespace

JanssenFit fit_janssen(const std::vector<double>& z, const std::vector<double>& s, const std::vector<double>& w,
                       WeightMeaning meaning) {
    const std::size_t n = checked_size(z, s, w);
    // Centre zeta at its weighted mean so the 2x2 normal equations are well conditioned.
    double sw = 0.0, swz = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double wi = w.empty() ? 1.0 : w[i];
        if (!(wi > 0.0)) throw std::invalid_argument("janssen fit: weights must be positive");
        if (!(s[i] > 0.0)) throw std::invalid_argument("janssen fit: sigma must be positive");
        sw += wi;
        swz += wi * z[i];
    }
    const double zbar = swz / sw;
    double szz = 0.0, sy = 0.0, szy = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double wi = w.empty() ? 1.0 : w[i];
        const double dz = z[i] - zbar;
        const double y = std::log(s[i]);
        szz += wi * dz * dz;
        sy += wi * y;
        szy += wi * dz * y;
    }
    if (!(szz > 0.0)) throw std::invalid_argument("janssen fit: zeta values must not all be equal");
    // ln sigma = a + b (zeta - zbar), b = -K.
    const double b = szy / szz;
    const double a = sy / sw;
    double chi2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double wi = w.empty() ? 1.0 : w[i];
        const double r = std::log(s[i]) - a - b * (z[i] - zbar);
        chi2 += wi * r * r;
    }
    JanssenFit f;
    f.dof = static_cast<int>(n) - 2;
    f.chi2 = chi2;
    const double scale = meaning == WeightMeaning::relative ? chi2 / f.dof : 1.0;
    const double var_a = scale / sw;
    const double var_b = scale / szz;
    // ln sigma0 = a - b zbar: var = var_a + zbar^2 var_b (a and b are uncorrelated after centring).
    const double var_ln0 = var_a + zbar * zbar * var_b;
    const double cov_ln0_K = zbar * var_b;  // cov(a - b zbar, -b) = zbar var_b
    f.decay_rate = -b;
    f.sigma0 = std::exp(a - b * zbar);
    f.decay_rate_error = std::sqrt(var_b);
    f.sigma0_error = f.sigma0 * std::sqrt(var_ln0);
    f.correlation = var_ln0 > 0.0 && var_b > 0.0 ? cov_ln0_K / std::sqrt(var_ln0 * var_b) : 0.0;
    f.decay_length = f.decay_rate != 0.0 ? 1.0 / f.decay_rate : 0.0;
    return f;
}

namespace {

/// The fit at the minimum of the least squares: σ0 = a, K = k, their errors from the inverse of
/// the normal matrix (jaa, jak; jak, jkk), scaled by χ²/dof when the weights are relative.
JanssenFit nonlinear_fit_result(std::size_t n, double chi2, double a, double k, double jaa, double jak, double jkk,
                                WeightMeaning meaning) {
    JanssenFit f;
    f.dof = static_cast<int>(n) - 2;
    f.chi2 = chi2;
    const double scale = meaning == WeightMeaning::relative ? chi2 / f.dof : 1.0;
    const double det = jaa * jkk - jak * jak;
    const double var_a = scale * jkk / det, var_k = scale * jaa / det, cov = -scale * jak / det;
    f.sigma0 = a;
    f.decay_rate = k;
    f.sigma0_error = std::sqrt(var_a);
    f.decay_rate_error = std::sqrt(var_k);
    // Correlation of ln sigma0 and K (as in fit_janssen): same as that of sigma0 and K.
    f.correlation = cov / std::sqrt(var_a * var_k);
    f.decay_length = k != 0.0 ? 1.0 / k : 0.0;
    return f;
}

}  // namespace

JanssenFit fit_janssen_nonlinear(const std::vector<double>& z, const std::vector<double>& s,
                                 const std::vector<double>& w, WeightMeaning meaning) {
    const std::size_t n = checked_size(z, s, w);
    auto wt = [&](std::size_t i) { return w.empty() ? 1.0 : w[i]; };
    for (std::size_t i = 0; i < n; ++i)
        if (!(wt(i) > 0.0)) throw std::invalid_argument("janssen fit: weights must be positive");
    // Start from the unweighted log-linear fit of the positive points.
    std::vector<double> zp, sp;
    for (std::size_t i = 0; i < n; ++i)
        if (s[i] > 0.0) {
            zp.push_back(z[i]);
            sp.push_back(s[i]);
        }
    const JanssenFit start = fit_janssen(zp, sp);
    double a = start.sigma0, k = start.decay_rate;
    auto chi2_at = [&](double aa, double kk) {
        double c = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double r = s[i] - aa * std::exp(-kk * z[i]);
            c += wt(i) * r * r;
        }
        return c;
    };
    double chi2 = chi2_at(a, k);
    double lambda = 1e-3;
    double jaa = 0.0, jak = 0.0, jkk = 0.0;
    bool converged = false;
    for (int it = 0; it < 200; ++it) {
        // Normal equations of the linearised model; J = (e, -zeta a e).
        double ga = 0.0, gk = 0.0;
        jaa = jak = jkk = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double e = std::exp(-k * z[i]);
            const double r = s[i] - a * e;
            const double da = e, dk = -z[i] * a * e;
            jaa += wt(i) * da * da;
            jak += wt(i) * da * dk;
            jkk += wt(i) * dk * dk;
            ga += wt(i) * da * r;
            gk += wt(i) * dk * r;
        }
        bool improved = false;
        while (lambda < 1e12) {
            const double m11 = jaa * (1.0 + lambda), m22 = jkk * (1.0 + lambda);
            const double det = m11 * m22 - jak * jak;
            const double dA = (m22 * ga - jak * gk) / det;
            const double dK = (m11 * gk - jak * ga) / det;
            const double c = chi2_at(a + dA, k + dK);
            if (c <= chi2) {
                const bool small = std::abs(dA) <= 1e-13 * std::abs(a) && std::abs(dK) <= 1e-13 * (1.0 + std::abs(k));
                a += dA;
                k += dK;
                const double drop = chi2 - c;
                chi2 = c;
                lambda = std::max(lambda * 0.1, 1e-12);
                improved = true;
                converged = small || drop <= 1e-15 * chi2;
                break;
            }
            lambda *= 10.0;
        }
        if (!improved) {
            converged = true;
            break;
        }  // no downhill step left: at the minimum
        if (converged) break;
    }
    if (!converged) throw std::runtime_error("janssen fit: Levenberg-Marquardt did not converge");
    return nonlinear_fit_result(n, chi2, a, k, jaa, jak, jkk, meaning);
}

}  // namespace screwdem::theory
