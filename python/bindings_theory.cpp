/// \file
/// Python bindings of the continuum theory (include/screwdem/theory/) and of the particle time
/// scales (contact/interaction_table.hpp): the same functions `screwdem theory` and `screwdem check`
/// use, so scripts need not re-implement them. Scalar functions accept NumPy arrays element-wise.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "screwdem/contact/interaction_table.hpp"
#include "screwdem/theory/critical_state.hpp"
#include "screwdem/theory/janssen_fit.hpp"
#include "screwdem/theory/nonlocal_couette.hpp"
#include "screwdem/theory/nonlocal_plane_shear.hpp"
#include "screwdem/theory/plug_flow.hpp"
#include "screwdem/theory/theory_cli.hpp"

namespace py = pybind11;
using namespace screwdem;

namespace {

py::dict newton_dict(const theory::NewtonReport& r) {
    py::dict d;
    d["residual_norm"] = r.residual_norm;
    d["iterations"] = r.iterations;
    d["converged"] = r.converged;
    return d;
}

theory::CriticalStateLaw law_of(double alpha, double phi_min, double phi_max, double n1, double n2) {
    return theory::CriticalStateLaw{alpha, phi_min, phi_max, n1, n2};
}

}  // namespace

void bind_theory(py::module_& m) {
    const theory::CriticalStateLaw dl;
    const theory::PlugFlowParams dp;

    m.def("rayleigh_time", py::vectorize([](double radius, double youngs_modulus, double poisson_ratio, double density) {
              contact::Material mat;
              mat.youngs_modulus = youngs_modulus;
              mat.poisson_ratio = poisson_ratio;
              mat.density = density;
              return contact::rayleigh_time(mat, radius);
          }),
          py::arg("radius"), py::arg("youngs_modulus"), py::arg("poisson_ratio"), py::arg("density"),
          "Rayleigh time pi R sqrt(rho/G) / (0.1631 nu + 0.8766) [s], G = E / (2(1+nu))\n"
          "(Li, Xu & Thornton 2005, eq. 3). radius [m], youngs_modulus [Pa], density [kg/m^3].");
    m.def("hertz_contact_time", py::vectorize(&contact::hertz_contact_time), py::arg("effective_mass"),
          py::arg("effective_radius"), py::arg("youngs_eff"), py::arg("impact_speed"),
          "Hertz contact duration 2.868266 (m*^2 / (R* Y*^2 v))^(1/5) [s] (Johnson 1985, 11.4).");

    m.def("plug_axial_velocity_ratio", py::vectorize(&theory::plug_axial_velocity_ratio), py::arg("x"),
          "v_z / (omega R_b) = pi x / (pi^2 + x^2), x = p / (2 R_b) (plug flow, docs/theory.md).");
    m.def("plug_angular_velocity_ratio", py::vectorize(&theory::plug_angular_velocity_ratio), py::arg("x"),
          "Omega_plug / omega = x^2 / (pi^2 + x^2).");
    m.def(
        "plug_flow",
        [](double barrel_radius, double shaft_radius, double pitch, double flight_thickness, int starts, double omega,
           double phi, double rho_p) {
            theory::PlugFlowParams p;
            p.screw = {barrel_radius, shaft_radius, pitch, flight_thickness, starts};
            p.omega = omega;
            p.phi = phi;
            p.rho_p = rho_p;
            const theory::PlugFlowResult r = theory::plug_flow(p);
            py::dict d;
            d["x"] = r.x;
            d["helix_angle"] = r.helix_angle;
            d["axial_velocity"] = r.axial_velocity;
            d["plug_angular_velocity"] = r.plug_angular_velocity;
            d["open_area"] = r.open_area;
            d["volumetric_feed_rate"] = r.volumetric_feed_rate;
            d["mass_feed_rate"] = r.mass_feed_rate;
            return d;
        },
        py::arg("barrel_radius") = dp.screw.barrel_radius, py::arg("shaft_radius") = dp.screw.shaft_radius,
        py::arg("pitch") = dp.screw.pitch, py::arg("flight_thickness") = dp.screw.flight_thickness,
        py::arg("starts") = dp.screw.starts, py::arg("omega") = dp.omega, py::arg("phi") = dp.phi,
        py::arg("rho_p") = dp.rho_p,
        "Plug flow in a filled screw feeder (docs/theory.md): dict with x [-], helix_angle [rad],\n"
        "axial_velocity [m/s], plug_angular_velocity [rad/s], open_area [m^2],\n"
        "volumetric_feed_rate [m^3/s], mass_feed_rate [kg/s]. Lengths [m], omega [rad/s],\n"
        "phi [-], rho_p [kg/m^3]. Raises ValueError for impossible geometry.");

    m.def("critical_pressure",
          py::vectorize([](double phi, double alpha, double phi_min, double phi_max, double n1, double n2) {
              return theory::critical_pressure(law_of(alpha, phi_min, phi_max, n1, n2), phi);
          }),
          py::arg("phi"), py::arg("alpha") = dl.alpha, py::arg("phi_min") = dl.phi_min, py::arg("phi_max") = dl.phi_max,
          py::arg("n1") = dl.n1, py::arg("n2") = dl.n2,
          "Pi(phi) = alpha (phi - phi_min)^n1 / (phi_max - phi)^n2 [Pa], 0 below phi_min\n"
          "(Nott & Jackson 1992; Dsouza & Nott 2020). alpha [Pa].");
    m.def("critical_pressure_d1",
          py::vectorize([](double phi, double alpha, double phi_min, double phi_max, double n1, double n2) {
              return theory::critical_pressure_d1(law_of(alpha, phi_min, phi_max, n1, n2), phi);
          }),
          py::arg("phi"), py::arg("alpha") = dl.alpha, py::arg("phi_min") = dl.phi_min, py::arg("phi_max") = dl.phi_max,
          py::arg("n1") = dl.n1, py::arg("n2") = dl.n2, "dPi/dphi [Pa].");
    m.def("critical_packing_fraction",
          py::vectorize([](double p, double alpha, double phi_min, double phi_max, double n1, double n2) {
              return theory::critical_packing_fraction(law_of(alpha, phi_min, phi_max, n1, n2), p);
          }),
          py::arg("p"), py::arg("alpha") = dl.alpha, py::arg("phi_min") = dl.phi_min, py::arg("phi_max") = dl.phi_max,
          py::arg("n1") = dl.n1, py::arg("n2") = dl.n2, "Inverse of Pi: the packing fraction at pressure p [Pa].");

    m.def(
        "fit_janssen",
        [](const std::vector<double>& zeta, const std::vector<double>& sigma, const std::vector<double>& weights,
           bool nonlinear) {
            const theory::JanssenFit f = nonlinear ? theory::fit_janssen_nonlinear(zeta, sigma, weights)
                                                   : theory::fit_janssen(zeta, sigma, weights);
            py::dict d;
            d["sigma0"] = f.sigma0;
            d["decay_rate"] = f.decay_rate;
            d["sigma0_error"] = f.sigma0_error;
            d["decay_rate_error"] = f.decay_rate_error;
            d["correlation"] = f.correlation;
            d["decay_length"] = f.decay_length;
            d["chi2"] = f.chi2;
            d["dof"] = f.dof;
            return d;
        },
        py::arg("zeta"), py::arg("sigma"), py::arg("weights") = std::vector<double>{}, py::arg("nonlinear") = false,
        "Fits sigma = sigma0 exp(-K zeta) (log-linear, or nonlinear least squares on sigma);\n"
        "relative weights. Returns sigma0, decay_rate K and their standard errors.");

    py::class_<theory::CriticalStateLaw>(m, "CriticalStateLaw", "Parameters of Pi(phi) (seed eq. 4.1).")
        .def(py::init<>())
        .def_readwrite("alpha", &theory::CriticalStateLaw::alpha, "[Pa]")
        .def_readwrite("phi_min", &theory::CriticalStateLaw::phi_min, "[-]")
        .def_readwrite("phi_max", &theory::CriticalStateLaw::phi_max, "[-]")
        .def_readwrite("n1", &theory::CriticalStateLaw::n1, "[-]")
        .def_readwrite("n2", &theory::CriticalStateLaw::n2, "[-]");

    using CP = theory::CouetteParams;
    py::class_<CP>(m, "CouetteParams", "Steady Couette cell of the nonlocal model; defaults: the seed paper's.")
        .def(py::init<>())
        .def_readwrite("r_i", &CP::r_i, "[m]")
        .def_readwrite("r_o", &CP::r_o, "[m]")
        .def_readwrite("d_p", &CP::d_p, "[m]")
        .def_readwrite("ell_over_dp", &CP::ell_over_dp, "[-]")
        .def_readwrite("law", &CP::law)
        .def_readwrite("phi_mean", &CP::phi_mean, "[-]")
        .def_readwrite("phi_inner", &CP::phi_inner, "[-]")
        .def_readwrite("phi_outer", &CP::phi_outer, "[-]")
        .def_readwrite("mu_w_over_mu", &CP::mu_w_over_mu, "[-]")
        .def_readwrite("mu_base_over_mu", &CP::mu_base_over_mu, "[-]")
        .def_readwrite("slip_coefficient", &CP::slip_coefficient, "[-]")
        .def_readwrite("rho_p", &CP::rho_p, "[kg/m^3]")
        .def_readwrite("g", &CP::g, "[m/s^2]")
        .def_readwrite("u_w", &CP::u_w, "[m/s]")
        .def_readwrite("intervals", &CP::intervals);
    m.def(
        "solve_couette",
        [](const CP& p) {
            const theory::CouetteSolution s = theory::solve_couette(p);
            py::dict d;
            d["r"] = py::array(py::cast(s.r));
            d["phi"] = py::array(py::cast(s.phi));
            d["u"] = py::array(py::cast(s.u));
            d["shear_rate"] = py::array(py::cast(s.shear_rate));
            d["sigma_rtheta_over_mu"] = py::array(py::cast(s.sigma_rtheta_over_mu));
            d["p_c"] = s.p_c;
            d["slip_velocity"] = s.slip_velocity;
            d["mean_phi"] = s.mean_phi;
            d["shear_band_width"] = s.shear_band_width;
            d["newton_phi"] = newton_dict(s.newton_phi);
            d["newton_u"] = newton_dict(s.newton_u);
            return d;
        },
        py::arg("params") = CP{},
        "Steady Couette profiles r [m], phi [-], u [m/s], shear_rate [1/s], p_c [Pa] (seed eqs. 3.3-3.6).");

    using PP = theory::PlaneShearParams;
    py::class_<PP>(m, "PlaneShearParams", "Plane shear between two walls in the nonlocal model.")
        .def(py::init<>())
        .def_readwrite("height", &PP::height, "[m]")
        .def_readwrite("d_p", &PP::d_p, "[m]")
        .def_readwrite("ell_over_dp", &PP::ell_over_dp, "[-]")
        .def_readwrite("law", &PP::law)
        .def_readwrite("phi_bottom", &PP::phi_bottom, "[-]")
        .def_readwrite("phi_top", &PP::phi_top, "[-]")
        .def_readwrite("phi_mean", &PP::phi_mean, "[-]")
        .def_readwrite("critical_pressure", &PP::critical_pressure, "[Pa]")
        .def_property(
            "closure",
            [](const PP& p) {
                return p.closure == theory::PhiClosure::critical_pressure ? "critical_pressure" : "mean_packing_fraction";
            },
            [](PP& p, const std::string& v) {
                if (v == "critical_pressure") p.closure = theory::PhiClosure::critical_pressure;
                else if (v == "mean_packing_fraction") p.closure = theory::PhiClosure::mean_packing_fraction;
                else throw py::value_error("closure: 'mean_packing_fraction' or 'critical_pressure', got '" + v + "'");
            },
            "third condition: 'mean_packing_fraction' (phi_mean imposed) or 'critical_pressure' (p_c imposed)")
        .def_readwrite("mu_w_over_mu", &PP::mu_w_over_mu, "[-]")
        .def_readwrite("slip_coefficient", &PP::slip_coefficient, "[-]")
        .def_readwrite("u_w", &PP::u_w, "[m/s]")
        .def_readwrite("intervals", &PP::intervals);
    m.def(
        "solve_plane_shear",
        [](const PP& p) {
            const theory::PlaneShearSolution s = theory::solve_plane_shear(p);
            py::dict d;
            d["y"] = py::array(py::cast(s.y));
            d["phi"] = py::array(py::cast(s.phi));
            d["u"] = py::array(py::cast(s.u));
            d["shear_rate"] = py::array(py::cast(s.shear_rate));
            d["p_c"] = s.p_c;
            d["sigma_xy_over_mu"] = s.sigma_xy_over_mu;
            d["mean_phi"] = s.mean_phi;
            return d;
        },
        py::arg("params") = PP{}, "Plane-shear profiles y [m], phi [-], u [m/s], shear_rate [1/s], p_c [Pa].");

    m.def(
        "theory_parameters",
        [](const std::string& which) {
            py::list out;
            for (const auto& p : theory::theory_parameters(which)) {
                py::dict d;
                d["key"] = p.key;
                d["unit"] = p.unit;
                d["description"] = p.description;
                d["default"] = p.default_value;
                out.append(d);
            }
            return out;
        },
        py::arg("command"), "Parameters of a `screwdem theory` command (key, unit, description, default).");
}
