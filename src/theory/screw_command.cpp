// `screwdem theory screw`; see screw_command.hpp and docs/theory.md section 5.
#include "screwdem/theory/screw_command.hpp"

#include "command_output.hpp"

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace screwdem::theory {
namespace {

void bind_wall(ParameterTable& t, const std::string& name, ScrewWall& w) {
    t.add_real("mu_" + name, w.mu_w, "-", "Coulomb friction coefficient of the " + name, 0.0);
    t.add_choice("slip_" + name, w.slip, {{"law", WallSlip::slip_law}, {"free", WallSlip::free}},
                 "kinematic condition at the " + name + ": slip = K d_p shear rate, or free (shear rate 0)");
    t.add_real("K_" + name, w.slip_coefficient, "-", "slip coefficient K at the " + name + " (slip_" + name + "=law)",
               0.0);
}

}  // namespace

void bind(ParameterTable& t, ScrewCommand& c) {
    auto& p = c.p;
    t.add_real("barrel_radius", p.barrel_radius, "m", "barrel inner radius R_b", 0.0);
    t.add_real("shaft_radius", p.shaft_radius, "m", "shaft radius R_s", 0.0);
    t.add_real("pitch", p.pitch, "m", "lead p (axial advance per revolution)", 0.0);
    t.add_real("flight_thickness", p.flight_thickness, "m", "axial flight thickness", 0.0);
    t.add_integer("starts", p.starts, "number of flight starts", 1);
    t.add_real("omega", p.omega, "rad/s", "screw angular speed", 0.0);
    bind_material(t, p.d_p, p.ell_over_dp, p.law, "particle diameter");
    t.add_real("mu", p.mu, "-", "internal friction coefficient", 0.0);
    bind_wall(t, "flight", p.flight);
    bind_wall(t, "shaft", p.shaft);
    bind_wall(t, "barrel", p.barrel);
    t.add_real("flight_pressure", p.flight_pressure, "Pa",
               "r-weighted mean normal stress on the pushing flight face, P(0)", 0.0);
    t.add_choice("pressure_closure", p.pressure_closure,
                 {{"radial", ScrewPressureClosure::radial}, {"uniform", ScrewPressureClosure::uniform}},
                 "p(r, zeta) with the r balance dp/dr = 2 c tau_eta / s^2, or p = P(zeta) uniform over r");
    t.add_choice("phi_model", p.phi_model, {{"nonlocal", ScrewPhiModel::nonlocal}, {"local", ScrewPhiModel::local}},
                 "phi from p_c = Pi - l^2 Pi' lap(phi) (eq. 3.1c) or Pi(phi) = p");
    t.add_real("wall_dilation", p.wall_dilation, "-", "phi_wall = Pi^-1(p) - wall_dilation (phi_model=nonlocal)", 0.0);
    t.add_real("rho_p", p.rho_p, "kg/m^3", "particle density (mass feed rate)", 0.0);
    t.add_real("regularisation", p.regularisation, "-", "eps of gamma_dot -> sqrt(gamma_dot^2 + (eps omega)^2)", 0.0);
    t.add_integer("intervals_r", p.intervals_r, "grid intervals shaft to barrel", 4);
    t.add_integer("intervals_zeta", p.intervals_zeta, "grid intervals across the channel", 4);
    t.add_text("sweep_x", c.sweep_x, "comma-separated x = p/(2 R_b) values for a feed-rate sweep");
    t.add_text("sweep_out", c.sweep_out, "CSV file of the sweep (x, feed ratio, plug formula, K, torque)");
    t.add_text("barrel_out", c.barrel_out, "CSV file of the barrel normal stress along zeta");
}

namespace {

void print_scalars(const ScrewChannelParams& p, const ScrewChannelSolution& s, const ScrewChannelSolution& s2,
                   std::ostream& out) {
    kv(out, {{"x", p.pitch / (2.0 * p.barrel_radius)},
             {"channel_width", s.channel_width},
             {"feed_ratio", s.feed_ratio},
             {"plug_feed_ratio", s.plug_feed_ratio},
             {"mean_axial_velocity", s.mean_axial_velocity},
             {"volumetric_feed_rate", s.volumetric_feed_rate},
             {"mass_feed_rate", s.mass_feed_rate},
             {"mean_phi", s.mean_phi},
             {"barrel_stress_pushing_face", s.pressure.front()},
             {"barrel_stress_trailing_face", s.pressure.back()},
             {"decay_rate", s.decay_rate},
             {"plug_decay_rate", plug_decay_rate(p)},
             {"drive_torque_per_length", s.drive_torque_per_length},
             {"drive_power_per_length", s.drive_power_per_length},
             {"radial_pressure_variation", s.radial_pressure_variation},
             {"outer_iterations", s.outer_iterations},
             {"newton_residual_u", s.velocity.newton.residual_norm},
             {"feed_ratio_change_N_vs_2N", std::abs(s2.feed_ratio - s.feed_ratio)},
             {"decay_rate_change_N_vs_2N", std::abs(s2.decay_rate - s.decay_rate)}});
}

// Feed ratio against x; outside the range where the model has a solution the line says so.
void run_sweep(const ScrewCommand& c, std::ostream& out) {
    const auto& p = c.p;
    const auto xs = parse_number_list(c.sweep_x, "sweep_x", false, "a positive number",
                                      "give comma-separated values, e.g. 0.5,1,2,4");
    std::ofstream f;
    if (!c.sweep_out.empty()) {
        f = open_csv(c.sweep_out, "sweep_out");
        f << "x[-],pitch[m],feed_ratio=v_z/(omega*R_b)[-],plug_feed_ratio[-],mass_feed_rate[kg/s],"
             "decay_rate[1/m],drive_torque_per_length[N*m/m],mean_phi[-]\n";
    }
    for (const double x : xs) {
        ScrewChannelParams q = p;
        q.pitch = 2.0 * x * p.barrel_radius;
        std::ostringstream key;
        key << "sweep_feed_ratio_x" << x;
        ScrewChannelSolution r;
        try {
            r = solve_screw_channel(q);
        } catch (const std::runtime_error& e) {
            out << key.str() << "=nan\n"
                << "sweep_failed_x" << x << '=' << e.what() << '\n';
            if (f.is_open()) f << x << ',' << q.pitch << ",nan," << pi * x / (pi * pi + x * x) << ",nan,nan,nan,nan\n";
            continue;
        }
        kv(out, key.str(), r.feed_ratio);
        if (f.is_open())
            f << x << ',' << q.pitch << ',' << r.feed_ratio << ',' << r.plug_feed_ratio << ',' << r.mass_feed_rate
              << ',' << r.decay_rate << ',' << r.drive_torque_per_length << ',' << r.mean_phi << '\n';
    }
}

void write_barrel(const ScrewChannelSolution& s, const std::string& path) {
    auto f = open_csv(path, "barrel_out");
    f << "zeta[m],zeta/W[-],sigma_rr_barrel=-P[Pa],fit=-P0*exp(-K*zeta)[Pa]\n";
    for (std::size_t j = 0; j < s.zeta.size(); ++j)
        f << s.zeta[j] << ',' << s.zeta[j] / s.channel_width << ',' << -s.pressure[j] << ','
          << -s.pressure.front() * std::exp(-s.decay_rate * s.zeta[j]) << '\n';
}

void write_profiles(const ScrewChannelParams& p, const ScrewChannelSolution& s, const std::string& path) {
    auto f = open_csv(path, "out");
    f << "r[m],zeta[m],U=u^phi_rel_screw[1/s],u_helical_rel_screw[m/s],u_z[m/s],u_theta_lab[m/s],phi[-],p[Pa],"
         "shear_rate[1/s],tau_r/mu[Pa],tau_eta/mu[Pa]\n";
    const std::size_t nz = s.zeta.size();
    for (std::size_t i = 0; i < s.r.size(); ++i)
        for (std::size_t j = 0; j < nz; ++j) {
            const std::size_t k = i * nz + j;
            const auto& v = s.velocity;
            const double r = s.r[i], sh = std::sqrt(r * r + s.c * s.c);
            const double gd = std::hypot(v.w_r[k], v.w_eta[k]);
            f << r << ',' << s.zeta[j] << ',' << v.U[k] << ',' << sh * v.U[k] << ',' << s.c * v.U[k] << ','
              << r * (v.U[k] - p.omega) << ',' << s.phi[k] << ',' << s.pressure_field[k] << ',' << gd << ','
              << v.tau_r[k] << ',' << v.tau_eta[k] << '\n';
        }
}

}  // namespace

int run(ScrewCommand& c, const std::string& csv, std::ostream& out) {
    const auto& p = c.p;
    const auto s = solve_screw_channel(p);
    ScrewChannelParams fine = p;
    fine.intervals_r *= 2;
    fine.intervals_zeta *= 2;
    print_scalars(p, s, solve_screw_channel(fine), out);
    if (!c.sweep_x.empty()) run_sweep(c, out);
    if (!c.barrel_out.empty()) write_barrel(s, c.barrel_out);
    if (!csv.empty()) write_profiles(p, s, csv);
    return 0;
}

}  // namespace screwdem::theory
