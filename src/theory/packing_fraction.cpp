// Steady phi(x) of the non-local model, seed eqs. (3.3a) and (3.6); see packing_fraction.hpp.
#include "screwdem/theory/packing_fraction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace screwdem::theory {

double weighted_mean(const std::vector<double>& x, const std::vector<double>& v, Geometry g) {
    double num = 0.0;
    double den = 0.0;
    for (std::size_t j = 0; j + 1 < x.size(); ++j) {
        const double h = x[j + 1] - x[j];
        const double w0 = g == Geometry::cylindrical ? x[j] : 1.0;
        const double w1 = g == Geometry::cylindrical ? x[j + 1] : 1.0;
        num += 0.5 * h * (w0 * v[j] + w1 * v[j + 1]);
        den += 0.5 * h * (w0 + w1);
    }
    return num / den;
}

namespace {

void check_problem(const PackingFractionProblem& pb) {
    const auto& law = pb.law;
    if (pb.intervals < 4) throw std::invalid_argument("packing fraction: need at least 4 grid intervals");
    if (!(pb.x_end > pb.x_begin)) throw std::invalid_argument("packing fraction: x_end must exceed x_begin");
    if (pb.geometry == Geometry::cylindrical && pb.x_begin <= 0.0)
        throw std::invalid_argument("packing fraction: inner radius must be positive");
    if (!(law.phi_max > law.phi_min)) throw std::invalid_argument("packing fraction: phi_max must exceed phi_min");
    auto inside = [&](double p) { return p > law.phi_min && p < law.phi_max; };
    if (!inside(pb.phi_begin) || !inside(pb.phi_end))
        throw std::invalid_argument("packing fraction: wall values must lie in (phi_min, phi_max)");
    if (pb.closure == PhiClosure::mean_packing_fraction && !inside(pb.phi_mean))
        throw std::invalid_argument("packing fraction: phi_mean must lie in (phi_min, phi_max)");
    if (pb.closure == PhiClosure::critical_pressure && !(pb.critical_pressure > 0.0))
        throw std::invalid_argument("packing fraction: imposed p_c must be positive");
}

/// Trapezoidal weights of the mean, normalised to sum 1 (exact for the weight r as well).
std::vector<double> mean_weights(const std::vector<double>& x, double h, bool cyl) {
    const int N = static_cast<int>(x.size()) - 1;
    std::vector<double> wq(N + 1);
    double wsum = 0.0;
    for (int j = 0; j <= N; ++j) {
        wq[j] = (j == 0 || j == N ? 0.5 : 1.0) * h * (cyl ? x[j] : 1.0);
        wsum += wq[j];
    }
    for (auto& w : wq) w /= wsum;
    return wq;
}

/// Residual and Jacobian of (3.1c) for phi_0..phi_N and c = p_c / alpha (index N+1); rows are
/// scaled by 1/alpha.
struct PhiAssembler {
    const PackingFractionProblem& pb;
    const std::vector<double>& x;
    const std::vector<double>& wq;
    double h;

    void operator()(const Eigen::VectorXd& X, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) const {
        const auto& law = pb.law;
        const int N = pb.intervals;
        const int n = N + 2;
        const double l2 = pb.ell * pb.ell;
        const double a = law.alpha;
        const bool cyl = pb.geometry == Geometry::cylindrical;
        // Interior rows carry l^2/h^2 times the stencil; scaling them by h^2/(h^2 + l^2) keeps every
        // row O(1) so the residual norm measures relative, not grid-amplified, error.
        const double rs = h * h / (h * h + l2);
        std::vector<Eigen::Triplet<double>> t;
        t.reserve(4 * n + N);
        F.resize(n);
        F[0] = X[0] - pb.phi_begin;
        t.emplace_back(0, 0, 1.0);
        F[N] = X[N] - pb.phi_end;
        t.emplace_back(N, N, 1.0);
        for (int j = 1; j < N; ++j) {
            const double p = X[j];
            const double curv = 1.0 / (h * h);
            const double grad = cyl ? 1.0 / (2.0 * h * x[j]) : 0.0;
            // Seed eq. (3.1c): lap(phi) by central differences, second order.
            const double lap = curv * (X[j + 1] - 2.0 * p + X[j - 1]) + grad * (X[j + 1] - X[j - 1]);
            const double d1 = critical_pressure_d1(law, p) / a;
            F[j] = rs * (critical_pressure(law, p) / a - l2 * d1 * lap - X[N + 1]);
            t.emplace_back(j, j, rs * (d1 - l2 * critical_pressure_d2(law, p) / a * lap + 2.0 * l2 * d1 * curv));
            t.emplace_back(j, j + 1, -rs * l2 * d1 * (curv + grad));
            t.emplace_back(j, j - 1, -rs * l2 * d1 * (curv - grad));
            t.emplace_back(j, N + 1, -rs);
        }
        const int last = N + 1;
        if (pb.closure == PhiClosure::mean_packing_fraction) {
            double m = 0.0;
            for (int j = 0; j <= N; ++j) {
                m += wq[j] * X[j];
                t.emplace_back(last, j, wq[j]);
            }
            F[last] = m - pb.phi_mean;
        } else {
            F[last] = X[last] - pb.critical_pressure / a;
            t.emplace_back(last, last, 1.0);
        }
        J.resize(n, n);
        J.setFromTriplets(t.begin(), t.end());
    }
};

/// Initial guess: linear between the walls plus a parabolic bump that meets the closure.
Eigen::VectorXd initial_guess(const PackingFractionProblem& pb, const std::vector<double>& wq) {
    const auto& law = pb.law;
    const int N = pb.intervals;
    Eigen::VectorXd X(N + 2);
    std::vector<double> lin(N + 1), bump(N + 1);
    for (int j = 0; j <= N; ++j) {
        const double s = static_cast<double>(j) / N;
        lin[j] = pb.phi_begin + (pb.phi_end - pb.phi_begin) * s;
        bump[j] = 4.0 * s * (1.0 - s);
    }
    double amp = 0.0;
    if (pb.closure == PhiClosure::mean_packing_fraction) {
        double ml = 0.0, mb = 0.0;
        for (int j = 0; j <= N; ++j) {
            ml += wq[j] * lin[j];
            mb += wq[j] * bump[j];
        }
        amp = (pb.phi_mean - ml) / mb;
    } else {
        amp = critical_packing_fraction(law, pb.critical_pressure) - 0.5 * (pb.phi_begin + pb.phi_end);
    }
    for (int j = 0; j <= N; ++j) {
        X[j] = lin[j] + amp * bump[j];
        // Keep the guess admissible; Newton restores the closure.
        X[j] = std::min(std::max(X[j], law.phi_min + 1e-3 * (law.phi_max - law.phi_min)),
                        law.phi_max - 1e-3 * (law.phi_max - law.phi_min));
    }
    X[N + 1] = critical_pressure(law, X[N / 2]) / law.alpha;
    return X;
}

}  // namespace

PackingFractionProfile solve_packing_fraction(const PackingFractionProblem& pb, const NewtonOptions& options) {
    check_problem(pb);
    const auto& law = pb.law;
    const int N = pb.intervals;
    PackingFractionProfile out;
    const double h = (pb.x_end - pb.x_begin) / N;
    out.x.resize(N + 1);
    for (int j = 0; j <= N; ++j) out.x[j] = pb.x_begin + h * j;
    const auto wq = mean_weights(out.x, h, pb.geometry == Geometry::cylindrical);
    Eigen::VectorXd X = initial_guess(pb, wq);
    auto admissible = [&](const Eigen::VectorXd& Y) {
        for (int j = 0; j <= N; ++j)
            if (!(Y[j] > law.phi_min && Y[j] < law.phi_max)) return false;
        return true;
    };
    out.newton = solve_newton(PhiAssembler{pb, out.x, wq, h}, X, options, admissible);
    require_converged(out.newton, "packing fraction: Newton", true);
    out.phi.assign(X.data(), X.data() + N + 1);
    out.p_c = X[N + 1] * law.alpha;
    out.mean_phi = weighted_mean(out.x, out.phi, pb.geometry);
    return out;
}

}  // namespace screwdem::theory
