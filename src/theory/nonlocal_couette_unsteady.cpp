// Unsteady Couette flow of the non-local model, seed eqs. (4.2)-(4.5); see nonlocal_couette_unsteady.hpp.
#include "screwdem/theory/nonlocal_couette_unsteady.hpp"

#include "couette_unsteady_problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <limits>
#include <string>

namespace screwdem::theory {

std::vector<double> initial_profile(const UnsteadyCouetteParams& U) {
    if (!U.phi_initial.empty()) return U.phi_initial;
    return std::vector<double>(U.steady.intervals + 1, U.steady.phi_mean);
}

std::vector<double> perturbed_profile(const CouetteParams& P, double amplitude, int modes) {
    const int N = P.intervals;
    std::vector<double> r(N + 1), phi(N + 1);
    for (int j = 0; j <= N; ++j) {
        r[j] = P.r_i + (P.r_o - P.r_i) * j / N;
        phi[j] = P.phi_mean + amplitude * std::sin(modes * 3.14159265358979323846 * j / N);
    }
    const double shift = P.phi_mean - weighted_mean(r, phi, Geometry::cylindrical);
    for (auto& f : phi) f += shift;
    return phi;
}

CouetteParams steady_limit_params(const UnsteadyCouetteParams& U) {
    CouetteParams s = U.steady;
    const auto phi0 = initial_profile(U);
    std::vector<double> r(phi0.size());
    for (std::size_t j = 0; j < r.size(); ++j) r[j] = s.r_i + (s.r_o - s.r_i) * j / (r.size() - 1.0);
    s.phi_model = PhiProfileModel::nonlocal;
    s.phi_outer = phi0.back();
    s.phi_mean = weighted_mean(r, phi0, Geometry::cylindrical);
    return s;
}

namespace {

using namespace unsteady;

/// The implicit time integration of the unsteady problem from its consistent initial state,
/// recording mass, u_r and Newton figures per step and the snapshots at the output times.
class Stepper {
public:
    Stepper(const UnsteadyCouetteParams& U, const NewtonOptions& options)
        : U_(U),
          P_(U.steady),
          options_(options),
          L_(P_.r_o - P_.r_i),
          uw_(std::abs(P_.u_w)),
          sgn_w_(P_.u_w > 0.0 ? 1.0 : -1.0),
          phi0_(initial_profile(U)),
          pb_(make_problem(U, phi0_, r_)),
          N_(pb_.g.N) {}

    UnsteadyCouetteSolution run() {
        initial_guess();
        S_.r = r_;
        consistent_initial_state();
        std::vector<double> outs = U_.output_times;
        std::sort(outs.begin(), outs.end());
        std::size_t next_out = 0;
        const double dt = U_.time_step;
        auto emit_outputs = [&](double th) {
            while (next_out < outs.size() && outs[next_out] <= th + 0.5 * dt) {
                snapshot(th);
                ++next_out;
            }
        };
        emit_outputs(0.0);
        const int steps = static_cast<int>(std::ceil(U_.end_time / dt - 1e-9));
        phi_n_ = phi0_;
        for (int s = 1; s <= steps; ++s) {
            advance((s - 1) * dt, s * dt, 0);
            emit_outputs(s * dt);
        }
        return S_;
    }

private:
    const UnsteadyCouetteParams& U_;
    const CouetteParams& P_;
    NewtonOptions options_;
    double L_, uw_, sgn_w_;  // u_w < 0 mirrors u_theta and sigma_rtheta
    std::vector<double> phi0_, r_;
    Problem pb_;
    int N_;
    Eigen::VectorXd X_;
    UnsteadyCouetteSolution S_;
    std::vector<double> phi_n_, phi_nm1_;
    double k_prev_ = 0.0;  // 0: no history yet

    NewtonReport newton() {
        auto admissible = [&](const Eigen::VectorXd& Y) {
            for (int j = 0; j <= N_; ++j) {
                const double f = Y[Problem::ix(j, PHI)];
                if (!(f > P_.law.phi_min && f < P_.law.phi_max)) return false;
            }
            return true;
        };
        auto assemble = [&](const Eigen::VectorXd& Y, Eigen::VectorXd& F, Eigen::SparseMatrix<double>& J) {
            pb_.assemble(Y, F, J);
        };
        return solve_newton(assemble, X_, options_, admissible);
    }

    // Guess for the consistent initial state: the steady u_theta for uniform phi = mean phi_0.
    void initial_guess() {
        CouetteParams guess = P_;
        guess.u_w = uw_;
        guess.phi_model = PhiProfileModel::uniform;
        guess.phi_mean = weighted_mean(r_, phi0_, Geometry::cylindrical);
        const auto gs = solve_couette(guess, options_);
        X_ = Eigen::VectorXd::Zero(NVAR * (N_ + 1));
        for (int j = 0; j <= N_; ++j) {
            X_[Problem::ix(j, PHI)] = phi0_[j];
            X_[Problem::ix(j, UT)] = gs.u[j] / uw_;
            X_[Problem::ix(j, WT)] = -gs.shear_rate[j] * L_ / uw_;  // w = u' - u/r < 0 for a driving wall
            X_[Problem::ix(j, SRT)] = gs.sigma_rtheta_over_mu[j] / pb_.p_ref;
            X_[Problem::ix(j, PRS)] = gs.p_c / pb_.p_ref;
        }
    }

    // t = 0: the quasi-static velocity field consistent with phi_0 (4.3). Strong base friction
    // defeats Newton from the steady guess, so the base friction is switched on by continuation
    // (the fraction s grows by up to 2x per solve and is halved back after a failure).
    void consistent_initial_state() {
        pb_.frozen = true;
        pb_.rhs = phi0_;
        const double bt = pb_.base_t, br = pb_.base_r;
        double s_ok = 0.0, ds = 1.0, s = 1.0;
        NewtonReport rep;
        Eigen::VectorXd X_ok = X_;
        for (int tries = 0; tries < 60; ++tries) {
            pb_.base_t = s * bt;
            pb_.base_r = s * br;
            rep = newton();
            if (rep.converged) {
                X_ok = X_;
                s_ok = s;
                if (s_ok == 1.0) break;
                ds *= 2.0;
            } else {
                X_ = X_ok;
                ds *= 0.5;
            }
            s = std::min(1.0, s_ok + ds);
        }
        pb_.base_t = bt;
        pb_.base_r = br;
        if (s_ok != 1.0)
            throw std::runtime_error(
                "couette-unsteady: no consistent initial state (base friction continuation "
                "stopped at " +
                std::to_string(s_ok) + " of the full value)");
        record_step(0.0, rep);
    }

    void record_step(double th, const NewtonReport& rep) {
        S_.t_hat.push_back(th);
        S_.mass.push_back(trapezoid_mass(pb_.g, X_, L_));
        S_.phi_inner.push_back(X_[Problem::ix(0, PHI)]);
        double m = 0.0;
        for (int j = 0; j <= N_; ++j) m = std::max(m, std::abs(X_[Problem::ix(j, UR)]) * uw_);
        S_.max_abs_u_r.push_back(m);
        S_.max_relative_mass_drift = std::max(S_.max_relative_mass_drift,
                                              std::abs(S_.mass.back() / S_.mass.front() - 1.0));
        S_.max_newton_residual = std::max(S_.max_newton_residual, rep.residual_norm);
        S_.max_newton_iterations = std::max(S_.max_newton_iterations, rep.iterations);
    }

    void snapshot(double th) {
        UnsteadyCouetteSnapshot s;
        s.t_hat = th;
        s.t = th * L_ / uw_;
        s.mass = trapezoid_mass(pb_.g, X_, L_);
        for (int j = 0; j <= N_; ++j) {
            auto x = [&](int k) { return X_[Problem::ix(j, k)]; };
            s.phi.push_back(x(PHI));
            s.u_theta.push_back(sgn_w_ * x(UT) * uw_);
            s.u_r.push_back(x(UR) * uw_);
            s.shear_rate.push_back(std::sqrt(x(WR) * x(WR) + x(WT) * x(WT)) * uw_ / L_);
            s.normal_stress.push_back((x(PRS) - U_.mu * x(TRR)) * pb_.p_ref);
            s.sigma_rtheta_over_mu.push_back(sgn_w_ * x(SRT) * pb_.p_ref);
        }
        // p_c from (3.1c) at interior nodes; no equation involves it at the walls (NaN there).
        s.p_c.assign(N_ + 1, std::numeric_limits<double>::quiet_NaN());
        for (int j = 1; j < N_; ++j) {
            const double f = s.phi[j];
            const double lap = (pb_.g.dm[j] * s.phi[j - 1] - 2.0 * f + pb_.g.dp[j] * s.phi[j + 1]) /
                               (pb_.g.hh * pb_.g.hh);
            s.p_c[j] = critical_pressure(P_.law, f) - pb_.l2 * critical_pressure_d1(P_.law, f) * lap;
        }
        S_.snapshots.push_back(std::move(s));
    }

    // A step whose Newton fails is split in two (recursively, up to 2^-12 of dt). Variable-step
    // BDF2 with w = k_n / k_{n-1}:
    //   (1 + 2w)/(1 + w) phi^{n+1} - (1 + w) phi^n + w^2/(1 + w) phi^{n-1} = k_n d phi/dt |^{n+1},
    // which is the usual (3, -4, 1)/2 for w = 1; backward Euler for the first step.
    void advance(double t0, double t1, int depth) {
        const double k = t1 - t0;
        const Eigen::VectorXd X_start = X_;
        const bool bdf2 = U_.scheme == TimeScheme::bdf2 && k_prev_ > 0.0;  // Euler first step
        const double w = bdf2 ? k / k_prev_ : 0.0;
        std::vector<double> rhs(N_ + 1);
        for (int j = 0; j <= N_; ++j)
            rhs[j] = bdf2 ? (1.0 + w) * phi_n_[j] - w * w / (1.0 + w) * phi_nm1_[j] : phi_n_[j];
        // One implicit solve of a phi_{n+1} - rhs = -k (flux)/wq from the current X.
        pb_.frozen = false;
        pb_.rhs = rhs;
        pb_.a = bdf2 ? (1.0 + 2.0 * w) / (1.0 + w) : 1.0;
        pb_.dt = k;
        const NewtonReport rep = newton();
        if (!rep.converged) {
            X_ = X_start;
            if (depth >= 12)
                throw std::runtime_error("couette-unsteady: Newton did not converge at t_hat = " + std::to_string(t1) +
                                         " even with time step " + std::to_string(k) + " (residual " +
                                         std::to_string(rep.residual_norm) + ")");
            ++S_.step_halvings;
            const double tm = 0.5 * (t0 + t1);
            advance(t0, tm, depth + 1);
            advance(tm, t1, depth + 1);
            return;
        }
        record_step(t1, rep);
        ++S_.steps;
        phi_nm1_ = phi_n_;
        phi_n_.resize(N_ + 1);
        for (int j = 0; j <= N_; ++j) phi_n_[j] = X_[Problem::ix(j, PHI)];
        k_prev_ = k;
    }
};

}  // namespace

UnsteadyCouetteSolution solve_couette_unsteady(const UnsteadyCouetteParams& U, const NewtonOptions& options) {
    validate(U);
    return Stepper(U, options).run();
}

}  // namespace screwdem::theory