// `screwdem theory ...` commands without a CLI library; see theory_cli.hpp.
#include "screwdem/theory/theory_cli.hpp"

#include "command_output.hpp"

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/core/suggest.hpp"
#include "screwdem/theory/janssen_fit.hpp"
#include "screwdem/theory/nonlocal_couette.hpp"
#include "screwdem/theory/nonlocal_couette_unsteady.hpp"
#include "screwdem/theory/nonlocal_plane_shear.hpp"
#include "screwdem/theory/parameter_table.hpp"
#include "screwdem/theory/plug_flow.hpp"
#include "screwdem/theory/screw_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace screwdem::theory {
namespace {

/// Extra knobs of the plug-flow command: the x range of the CSV sweep.
struct PlugFlowCommand {
    PlugFlowParams flow;
    double x_min = 0.1;
    double x_max = 10.0;
    int points = 100;
};

/// The janssen-fit command reads zeta,sigma[,weight] rows from a CSV with one header line.
struct JanssenCommand {
    /// ln-linear fit (multiplicative scatter) or nonlinear fit on sigma (additive scatter).
    enum class Method { log_linear, nonlinear };
    std::string input;
    WeightMeaning meaning = WeightMeaning::relative;
    Method method = Method::log_linear;
};

/// The couette-unsteady command: the unsteady parameters (seed values where the seed gives them)
/// plus the initial profile and the output times as text.
struct UnsteadyCommand {
    UnsteadyCouetteParams p;
    std::string output_times = "0,0.1,0.3,1,3,10";
    double initial_amplitude = 0.0;
    int initial_modes = 3;
    UnsteadyCommand() {
        p.end_time = 10.0;
        p.time_step = 0.01;
    }
};

void bind(ParameterTable& t, PlugFlowCommand& c) {
    auto& s = c.flow.screw;
    t.add_real("barrel_radius", s.barrel_radius, "m", "barrel inner radius R_b", 0.0);
    t.add_real("shaft_radius", s.shaft_radius, "m", "shaft radius R_s", 0.0);
    t.add_real("pitch", s.pitch, "m", "lead p (axial advance per revolution)", 0.0);
    t.add_real("flight_thickness", s.flight_thickness, "m", "flight thickness normal to the flight", 0.0);
    t.add_integer("starts", s.starts, "number of flight starts", 1);
    t.add_real("omega", c.flow.omega, "rad/s", "screw angular speed");
    t.add_real("phi", c.flow.phi, "-", "bulk solids volume fraction", 0.0, 1.0);
    t.add_real("rho_p", c.flow.rho_p, "kg/m^3", "particle density", 0.0);
    t.add_real("x_min", c.x_min, "-", "smallest p/(2 R_b) in the CSV sweep", 1e-6);
    t.add_real("x_max", c.x_max, "-", "largest p/(2 R_b) in the CSV sweep", 1e-6);
    t.add_integer("points", c.points, "points in the CSV sweep", 2);
}

void bind(ParameterTable& t, CouetteParams& p) {
    t.add_real("r_i", p.r_i, "m", "inner (rotating) cylinder radius", 0.0);
    t.add_real("r_o", p.r_o, "m", "outer (fixed) cylinder radius", 0.0);
    bind_material(t, p.d_p, p.ell_over_dp, p.law, "mean particle diameter");
    t.add_real("phi_mean", p.phi_mean, "-", "area-weighted mean packing fraction, eq. 3.6a", 0.0, 1.0);
    t.add_real("phi_inner", p.phi_inner, "-", "phi at r_i, eq. 3.6b", 0.0, 1.0);
    t.add_real("phi_outer", p.phi_outer, "-", "phi at r_o, eq. 3.6c", 0.0, 1.0);
    t.add_real("mu_w_over_mu", p.mu_w_over_mu, "-", "inner-wall / internal friction", 0.0);
    t.add_real("mu_base_over_mu", p.mu_base_over_mu, "-", "base / internal friction", 0.0);
    t.add_real("slip_coefficient", p.slip_coefficient, "-", "K of the slip condition 3.4a", 0.0);
    t.add_real("rho_p", p.rho_p, "kg/m^3", "particle density", 0.0);
    t.add_real("g", p.g, "m/s^2", "gravitational acceleration (base friction)", 0.0);
    t.add_real("u_w", p.u_w, "m/s", "inner wall speed r_i Omega");
    t.add_choice("shear_operator", p.shear_operator,
                 {{"printed", ShearOperator::printed}, {"tensor_laplacian", ShearOperator::tensor_laplacian}},
                 "non-local operator: as printed in eq. 3.3b or (lap D')_rtheta");
    t.add_choice("phi_model", p.phi_model,
                 {{"nonlocal", PhiProfileModel::nonlocal}, {"uniform", PhiProfileModel::uniform}},
                 "phi(r) from eq. 3.3a or uniform phi_mean");
    t.add_integer("intervals", p.intervals, "grid intervals N", 4);
}

void bind(ParameterTable& t, PlaneShearParams& p) {
    t.add_real("height", p.height, "m", "wall separation H", 0.0);
    bind_material(t, p.d_p, p.ell_over_dp, p.law, "particle diameter");
    t.add_real("phi_bottom", p.phi_bottom, "-", "phi at y = 0", 0.0, 1.0);
    t.add_real("phi_top", p.phi_top, "-", "phi at y = H", 0.0, 1.0);
    t.add_choice("closure", p.closure,
                 {{"mean", PhiClosure::mean_packing_fraction}, {"pressure", PhiClosure::critical_pressure}},
                 "third phi condition: mean phi or p_c given");
    t.add_real("phi_mean", p.phi_mean, "-", "mean phi (closure=mean)", 0.0, 1.0);
    t.add_real("p_c", p.critical_pressure, "Pa", "critical-state pressure (closure=pressure)", 0.0);
    t.add_real("mu_w_over_mu", p.mu_w_over_mu, "-", "wall / internal friction", 0.0);
    t.add_real("slip_coefficient", p.slip_coefficient, "-", "K of the slip condition", 0.0);
    t.add_real("u_w", p.u_w, "m/s", "wall speed (walls at -u_w and +u_w)");
    t.add_integer("intervals", p.intervals, "grid intervals N", 4);
}

void bind(ParameterTable& t, UnsteadyCommand& c) {
    bind(t, c.p.steady);
    t.add_real("mu", c.p.mu, "-", "internal friction coefficient (not given in the seed)", 0.0);
    t.add_real("mu_b", c.p.mu_b, "-", "bulk friction coefficient of eq. 3.1b (not given in the seed)", 0.0);
    t.add_real("beta", c.p.beta, "-", "dilatancy coefficient of the wall condition 4.4", 0.0);
    t.add_real("sliding_regularisation", c.p.sliding_regularisation, "-",
               "eps: base friction along (u_r, u_theta + eps u_w)", 0.0);
    t.add_choice("scheme", c.p.scheme, {{"bdf2", TimeScheme::bdf2}, {"euler", TimeScheme::backward_euler}},
                 "implicit time integrator");
    t.add_real("time_step", c.p.time_step, "-", "time step in t_hat = t u_w/(r_o - r_i)", 0.0);
    t.add_real("end_time", c.p.end_time, "-", "final t_hat", 0.0);
    t.add_text("output_times", c.output_times, "comma-separated t_hat of the CSV snapshots");
    t.add_real("initial_amplitude", c.initial_amplitude, "-", "a of phi_0 = phi_mean + a sin(m pi y) (mean kept)");
    t.add_integer("initial_modes", c.initial_modes, "m of the initial perturbation", 0);
}

void bind(ParameterTable& t, JanssenCommand& c) {
    t.add_text("input", c.input, "CSV file: header line, then zeta[m],sigma[Pa][,weight] rows");
    t.add_choice("weights", c.meaning,
                 {{"relative", WeightMeaning::relative}, {"inverse_variance", WeightMeaning::inverse_variance}},
                 "meaning of the optional third column");
    t.add_choice("method", c.method,
                 {{"log", JanssenCommand::Method::log_linear}, {"nonlinear", JanssenCommand::Method::nonlinear}},
                 "least squares on ln sigma (multiplicative scatter) or on sigma (additive scatter)");
}

int run_plug_flow(PlugFlowCommand& c, const std::string& csv, std::ostream& out) {
    const auto r = plug_flow(c.flow);
    kv(out, "x", r.x);
    kv(out, "helix_angle_deg", r.helix_angle * 180.0 / pi);
    kv(out, "axial_velocity", r.axial_velocity);
    kv(out, "axial_velocity_over_omega_Rb", r.axial_velocity / (c.flow.omega * c.flow.screw.barrel_radius));
    kv(out, "plug_angular_velocity", r.plug_angular_velocity);
    kv(out, "open_area", r.open_area);
    kv(out, "volumetric_feed_rate", r.volumetric_feed_rate);
    kv(out, "mass_feed_rate", r.mass_feed_rate);
    kv(out, "optimum_x_axial_velocity", optimum_x_axial_velocity());
    kv(out, "optimum_x_feed_rate", optimum_x_feed_rate(c.flow));
    if (csv.empty()) return 0;
    if (!(c.x_max > c.x_min)) throw InputError(SourceLocation{"--set", 0, 0}, "x_max", "x_max must exceed x_min");
    auto f = open_csv(csv, "out");
    f << "x[-],pitch[m],v_z[m/s],v_z/(omega*R_b)[-],omega_plug/omega[-],open_area[m^2],Q[m^3/s],mdot[kg/s]\n";
    for (int i = 0; i < c.points; ++i) {
        const double x = c.x_min + (c.x_max - c.x_min) * i / (c.points - 1);
        PlugFlowParams p = c.flow;
        p.screw.pitch = 2.0 * x * p.screw.barrel_radius;
        PlugFlowResult q;
        try {
            q = plug_flow(p);
        } catch (const std::invalid_argument&) {
            continue;  // flights fill the channel at this pitch: no row
        }
        f << x << ',' << p.screw.pitch << ',' << q.axial_velocity << ',' << plug_axial_velocity_ratio(x) << ','
          << plug_angular_velocity_ratio(x) << ',' << q.open_area << ',' << q.volumetric_feed_rate << ','
          << q.mass_feed_rate << '\n';
    }
    return 0;
}

// Largest change of phi and u/u_w at the shared nodes between the N and 4N solutions.
template <class Sol>
std::pair<double, double> grid_change(const Sol& a, const Sol& b, double uw) {
    double dphi = 0.0, du = 0.0;
    for (std::size_t j = 0; j < a.phi.size(); ++j) {
        dphi = std::max(dphi, std::abs(a.phi[j] - b.phi[4 * j]));
        du = std::max(du, std::abs(a.u[j] - b.u[4 * j]) / std::abs(uw));
    }
    return {dphi, du};
}

// grid_change against a second solve of `params` on 4N intervals.
template <class Params, class Sol, class Solve>
std::pair<double, double> refined_change(const Params& params, const Sol& s, Solve&& solve) {
    Params fine = params;
    fine.intervals = 4 * params.intervals;
    return grid_change(s, solve(fine, NewtonOptions{}), params.u_w);
}

// Newton figures of the phi and velocity solves, and the change from N to 4N intervals.
template <class Sol>
void print_newton_and_grid(const Sol& s, std::pair<double, double> change, std::ostream& out) {
    const auto [dphi, du] = change;
    kv(out, {{"newton_residual_phi", s.newton_phi.residual_norm},
             {"newton_iterations_phi", s.newton_phi.iterations},
             {"newton_residual_u", s.newton_u.residual_norm},
             {"newton_iterations_u", s.newton_u.iterations},
             {"max_change_phi_N_vs_4N", dphi},
             {"max_change_u_over_u_w_N_vs_4N", du}});
}

int run_couette(CouetteParams& p, const std::string& csv, std::ostream& out) {
    const auto s = solve_couette(p);
    const auto change = refined_change(p, s, solve_couette);
    kv(out, {{"p_c", s.p_c},
             {"slip_velocity", s.slip_velocity},
             {"u_inner_over_u_w", s.u.front() / p.u_w},
             {"sigma_rtheta_over_mu_inner", s.sigma_rtheta_over_mu.front()},
             {"shear_band_width", s.shear_band_width},
             {"mean_phi", s.mean_phi},
             {"phi_max_profile", *std::max_element(s.phi.begin(), s.phi.end())},
             {"min_u_over_u_w", s.min_u / p.u_w}});
    print_newton_and_grid(s, change, out);
    if (csv.empty()) return 0;
    auto f = open_csv(csv, "out");
    f << "r[m],y=(r-r_i)/(r_o-r_i)[-],phi[-],u_theta[m/s],u_theta/u_w[-],shear_rate[1/s],sigma_rtheta/mu[Pa]\n";
    for (std::size_t j = 0; j < s.r.size(); ++j)
        f << s.r[j] << ',' << (s.r[j] - p.r_i) / (p.r_o - p.r_i) << ',' << s.phi[j] << ',' << s.u[j] << ','
          << s.u[j] / p.u_w << ',' << s.shear_rate[j] << ',' << s.sigma_rtheta_over_mu[j] << '\n';
    return 0;
}

int run_plane_shear(PlaneShearParams& p, const std::string& csv, std::ostream& out) {
    const auto s = solve_plane_shear(p);
    const auto change = refined_change(p, s, solve_plane_shear);
    kv(out, {{"p_c", s.p_c},
             {"sigma_xy_over_mu", s.sigma_xy_over_mu},
             {"slip_velocity_bottom", s.slip_velocity_bottom},
             {"slip_velocity_top", s.slip_velocity_top},
             {"mean_phi", s.mean_phi},
             {"phi_wall_min", std::min(s.phi.front(), s.phi.back())},
             {"phi_profile_max", *std::max_element(s.phi.begin(), s.phi.end())},
             {"shear_rate_wall", s.shear_rate.front()},
             {"shear_rate_mid", s.shear_rate[s.shear_rate.size() / 2]}});
    print_newton_and_grid(s, change, out);
    if (csv.empty()) return 0;
    auto f = open_csv(csv, "out");
    f << "y[m],y/H[-],phi[-],u[m/s],u/u_w[-],shear_rate[1/s]\n";
    for (std::size_t j = 0; j < s.y.size(); ++j)
        f << s.y[j] << ',' << s.y[j] / p.height << ',' << s.phi[j] << ',' << s.u[j] << ',' << s.u[j] / p.u_w << ','
          << s.shear_rate[j] << '\n';
    return 0;
}

int run_couette_unsteady(UnsteadyCommand& c, const std::string& csv, std::ostream& out) {
    auto& p = c.p;
    p.output_times = parse_number_list(c.output_times, "output_times", true, "a time >= 0",
                                       "give comma-separated t_hat values, e.g. 0,1,10");
    p.phi_initial.clear();
    if (c.initial_amplitude != 0.0) p.phi_initial = perturbed_profile(p.steady, c.initial_amplitude, c.initial_modes);
    const auto s = solve_couette_unsteady(p);
    // The state it tends to: the steady solver with phi_outer = phi_0(r_o), phi_mean = mean phi_0.
    const auto st = solve_couette(steady_limit_params(p));
    const auto& last = s.snapshots.empty() ? UnsteadyCouetteSnapshot{} : s.snapshots.back();
    kv(out, "steps", s.steps);
    kv(out, "step_halvings", s.step_halvings);
    kv(out, "mass_initial", s.mass.front());
    kv(out, "mass_final", s.mass.back());
    kv(out, "max_relative_mass_drift", s.max_relative_mass_drift);
    kv(out, "phi_inner_final", s.phi_inner.back());
    kv(out, "max_u_r_initial", s.max_abs_u_r.front());
    kv(out, "max_u_r_final", s.max_abs_u_r.back());
    kv(out, "max_newton_residual", s.max_newton_residual);
    kv(out, "max_newton_iterations", s.max_newton_iterations);
    kv(out, "steady_p_c", st.p_c);
    if (!s.snapshots.empty()) {
        double dphi = 0.0, du = 0.0;
        for (std::size_t j = 0; j < last.phi.size(); ++j) {
            dphi = std::max(dphi, std::abs(last.phi[j] - st.phi[j]));
            du = std::max(du, std::abs(last.u_theta[j] - st.u[j]) / std::abs(p.steady.u_w));
        }
        kv(out, "last_snapshot_t_hat", last.t_hat);
        kv(out, "last_snapshot_max_change_phi_vs_steady", dphi);
        kv(out, "last_snapshot_max_change_u_over_u_w_vs_steady", du);
    }
    if (csv.empty()) return 0;
    auto f = open_csv(csv, "out");
    f << "t_hat[-],t[s],r[m],y=(r-r_i)/(r_o-r_i)[-],phi[-],u_theta[m/s],u_r[m/s],shear_rate[1/s],p_c[Pa],"
         "normal_stress=-sigma_rr[Pa],sigma_rtheta/mu[Pa],mass=int_phi_r_dr[m^2],phi_steady[-],u_theta_steady[m/s]\n";
    for (const auto& sn : s.snapshots)
        for (std::size_t j = 0; j < s.r.size(); ++j)
            f << sn.t_hat << ',' << sn.t << ',' << s.r[j] << ','
              << (s.r[j] - p.steady.r_i) / (p.steady.r_o - p.steady.r_i) << ',' << sn.phi[j] << ',' << sn.u_theta[j]
              << ',' << sn.u_r[j] << ',' << sn.shear_rate[j] << ',' << sn.p_c[j] << ',' << sn.normal_stress[j] << ','
              << sn.sigma_rtheta_over_mu[j] << ',' << sn.mass << ',' << st.phi[j] << ',' << st.u[j] << '\n';
    return 0;
}

int run_janssen(JanssenCommand& c, const std::string& csv, std::ostream& out) {
    const SourceLocation where{c.input, 0, 0};
    if (c.input.empty())
        throw InputError(SourceLocation{"--set", 0, 0}, "input", "no data file given",
                         "pass --set input=FILE.csv with rows zeta,sigma[,weight]");
    std::ifstream in(c.input);
    if (!in) throw InputError(where, "input", "cannot open the data file");
    std::vector<double> z, s, w;
    std::string line;
    std::getline(in, line);  // header
    int lineno = 1;
    while (std::getline(in, line)) {
        ++lineno;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream ls(line);
        double a = 0.0, b = 0.0, wt = 0.0;
        if (!(ls >> a >> b))
            throw InputError(SourceLocation{c.input, lineno, 1}, "input", "expected zeta,sigma[,weight]");
        z.push_back(a);
        s.push_back(b);
        if (ls >> wt) w.push_back(wt);
    }
    if (!w.empty() && w.size() != z.size())
        throw InputError(where, "input", "weights given on some rows only", "give a weight on every row or none");
    JanssenFit f;
    try {
        f = c.method == JanssenCommand::Method::log_linear ? fit_janssen(z, s, w, c.meaning)
                                                           : fit_janssen_nonlinear(z, s, w, c.meaning);
    } catch (const std::invalid_argument& e) {
        throw InputError(where, "input", e.what());
    }
    kv(out, {{"sigma0", f.sigma0},
             {"sigma0_error", f.sigma0_error},
             {"decay_rate", f.decay_rate},
             {"decay_rate_error", f.decay_rate_error},
             {"decay_length", f.decay_length},
             {"correlation", f.correlation},
             {"chi2", f.chi2},
             {"dof", static_cast<double>(f.dof)}});
    if (csv.empty()) return 0;
    auto o = open_csv(csv, "out");
    o << "zeta[m],sigma[Pa],sigma_fit[Pa]\n";
    for (std::size_t i = 0; i < z.size(); ++i)
        o << z[i] << ',' << s[i] << ',' << f.sigma0 * std::exp(-f.decay_rate * z[i]) << '\n';
    return 0;
}

// Binds the struct of `which` into a table and runs `body(table, params)`; false if unknown.
template <class Body>
bool with_command(const std::string& which, Body&& body) {
    if (which == "plug-flow") {
        PlugFlowCommand c;
        ParameterTable t;
        bind(t, c);
        body(t, c);
        return true;
    }
    if (which == "couette") {
        CouetteParams c;
        ParameterTable t;
        bind(t, c);
        body(t, c);
        return true;
    }
    if (which == "couette-unsteady") {
        UnsteadyCommand c;
        ParameterTable t;
        bind(t, c);
        body(t, c);
        return true;
    }
    if (which == "plane-shear") {
        PlaneShearParams c;
        ParameterTable t;
        bind(t, c);
        body(t, c);
        return true;
    }
    if (which == "janssen-fit") {
        JanssenCommand c;
        ParameterTable t;
        bind(t, c);
        body(t, c);
        return true;
    }
    if (which == "screw") {
        ScrewCommand c;
        ParameterTable t;
        bind(t, c);
        body(t, c);
        return true;
    }
    return false;
}

int run(PlugFlowCommand& c, const std::string& csv, std::ostream& out) { return run_plug_flow(c, csv, out); }
int run(CouetteParams& c, const std::string& csv, std::ostream& out) { return run_couette(c, csv, out); }
int run(UnsteadyCommand& c, const std::string& csv, std::ostream& out) { return run_couette_unsteady(c, csv, out); }
int run(PlaneShearParams& c, const std::string& csv, std::ostream& out) { return run_plane_shear(c, csv, out); }
int run(JanssenCommand& c, const std::string& csv, std::ostream& out) { return run_janssen(c, csv, out); }

}  // namespace

std::vector<std::string> theory_command_names() {
    return {"plug-flow", "couette", "couette-unsteady", "plane-shear", "janssen-fit", "screw"};
}

std::vector<TheoryParameterInfo> theory_parameters(const std::string& which) {
    std::vector<TheoryParameterInfo> info;
    with_command(which, [&](ParameterTable& t, auto&) { info = t.info(); });
    return info;
}

int run_theory_command(const std::string& which, const std::vector<std::pair<std::string, std::string>>& sets,
                       const std::string& out_csv, std::ostream& out, std::ostream& err) {
    int rc = 0;
    const bool known = with_command(which, [&](ParameterTable& t, auto& params) {
        try {
            for (const auto& [k, v] : sets) t.set(k, v);
            rc = run(params, out_csv, out);
        } catch (const InputError& e) {
            err << e.what() << '\n';
            rc = 2;
        } catch (const std::invalid_argument& e) {
            err << "--set: error: inconsistent parameters: " << e.what() << '\n';
            rc = 2;
        } catch (const std::runtime_error& e) {
            err << "theory " << which << ": " << e.what() << '\n';
            rc = 1;
        }
    });
    if (!known) {
        std::string list;
        for (const auto& n : theory_command_names()) list += (list.empty() ? "" : ", ") + n;
        const std::string guess = core::closest_match(which, theory_command_names()).value_or("");
        err << "theory: error: unknown command '" << which
            << "'\n  fix: " << (guess.empty() ? std::string() : "did you mean '" + guess + "'? ")
            << "valid commands: " << list << '\n';
        return 2;
    }
    return rc;
}

}  // namespace screwdem::theory
