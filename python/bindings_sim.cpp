/// \file
/// Python bindings of cases and simulations (module screwdem._core; the Python-side API with the
/// run.h5 readers is python/screwdem/__init__.py, documented in docs/library.md).
///
/// Particle arrays are NumPy views of the simulation's own storage, not copies: a (N, 3) float64
/// array over the std::vector<Vec3> (three packed doubles per particle) whose base object is the
/// Python Simulation, so the simulation outlives every view. A view is valid until the simulation
/// next steps (steps insert, remove and re-sort particles, which moves the storage); take .copy()
/// to keep values across steps. Views are read-only: writing would bypass the neighbour bookkeeping.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "screwdem/core/error.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/run.hpp"
#include "screwdem/sim/simulation.hpp"

namespace py = pybind11;
using namespace screwdem;

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles for NumPy views");

/// Read-only (N, 3) view of a Vec3 array, kept alive by `owner`.
py::array vec3_view(const std::vector<Vec3>& v, py::handle owner) {
    py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(v.size()), py::ssize_t{3}},
                {py::ssize_t{sizeof(Vec3)}, py::ssize_t{sizeof(double)}}, v.empty() ? nullptr : &v.front().x, owner);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
}

/// Read-only (N,) view of a scalar array, kept alive by `owner`.
template <class T>
py::array scalar_view(const std::vector<T>& v, py::handle owner) {
    py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size())}, {py::ssize_t{sizeof(T)}},
                v.empty() ? nullptr : v.data(), owner);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
}

py::dict diagnostics_dict(const sim::Diagnostics& d) {
    py::dict out;
    out["kinetic_energy"] = d.kinetic_energy;
    out["rotational_energy"] = d.rotational_energy;
    out["elastic_energy"] = d.elastic_energy;
    out["contacts"] = d.contacts;
    out["wall_contacts"] = d.wall_contacts;
    out["max_overlap_ratio"] = d.max_overlap_ratio;
    out["box_wall_force"] = std::vector<double>{d.box_wall_force.x, d.box_wall_force.y, d.box_wall_force.z};
    out["momentum"] = std::vector<double>{d.momentum.x, d.momentum.y, d.momentum.z};
    out["angular_momentum"] = std::vector<double>{d.angular_momentum.x, d.angular_momentum.y, d.angular_momentum.z};
    return out;
}

}  // namespace

void bind_sim(py::module_& m) {
    // C++ exceptions become Python ones: InputError is a ValueError, SimulationError a RuntimeError.
    py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
    py::register_exception<SimulationError>(m, "SimulationError", PyExc_RuntimeError);

    py::class_<scene::Scene>(m, "Scene", "A validated case (read with load_case); immutable.")
        .def_readonly("source_file", &scene::Scene::source_file, "path of the case file")
        .def_readonly("title", &scene::Scene::title, "the case's title")
        .def_readonly("resolved_toml", &scene::Scene::resolved_toml, "the case with the overrides applied (TOML)")
        .def_property_readonly(
            "end_time", [](const scene::Scene& s) { return s.time.end_time; }, "simulated end time [s]")
        .def_property_readonly(
            "gravity",
            [](const scene::Scene& s) {
                return std::vector<double>{s.gravity.x, s.gravity.y, s.gravity.z};
            },
            "gravitational acceleration [m/s^2]")
        .def_property_readonly(
            "material_names",
            [](const scene::Scene& s) {
                std::vector<std::string> n;
                for (const auto& mat : s.materials) n.push_back(mat.name);
                return n;
            },
            "material names, in table order (the index stored per particle)");

    m.def("load_case", &scene::load_case, py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
          "Reads and validates a case file. overrides: ['time.end_time=0.2', ...] as `--set`.\n"
          "Raises screwdem.InputError naming file:line:column, the key and the fix.");
    m.def("load_case_from_string", &scene::load_case_from_string, py::arg("text"), py::arg("virtual_name"),
          py::arg("overrides") = std::vector<std::string>{},
          "As load_case, from TOML text; virtual_name is used in messages and for relative paths.");
    m.def(
        "check_case",
        [](const scene::Scene& s) {
            std::ostringstream out;
            sim::check_case(s, out);
            return out.str();
        },
        py::arg("scene"),
        "Sets the case up (inserting particles, reading meshes) and returns the report of "
        "`screwdem check --no-estimate`. Raises InputError for problems found at set-up.");
    m.def(
        "run_case",
        [](const scene::Scene& s, const std::string& out_dir, int threads, const std::string& restart_dir) {
            sim::RunOptions o;
            o.out_dir = out_dir;
            o.threads = threads;
            o.restart_dir = restart_dir;
            std::ostringstream out, err;
            int code = 0;
            {
                py::gil_scoped_release release;
                code = sim::run_case(s, o, out, err);
            }
            if (code != 0) throw SimulationError(err.str());
            return out.str();
        },
        py::arg("scene"), py::arg("out_dir"), py::arg("threads") = 1, py::arg("restart_dir") = "",
        "Runs the case to its end as `screwdem run` does, writing run.h5, run.xmf, summary.json and\n"
        "checkpoints into out_dir; returns the log text. Raises SimulationError if the run fails.");

    py::class_<sim::Simulation>(m, "Simulation",
                                "A simulation of a Scene, stepped from Python. Particle arrays are read-only\n"
                                "NumPy views of its storage, valid until the next step (take .copy() to keep).")
        .def(py::init<const scene::Scene&, int>(), py::arg("scene"), py::arg("threads") = 1, py::keep_alive<1, 2>(),
             "Builds the pipeline, reads meshes and imports, fills the insertions.")
        .def(
            "step",
            [](sim::Simulation& s) {
                py::gil_scoped_release r;
                s.step();
            },
            "Advances one time step.")
        .def(
            "advance",
            [](sim::Simulation& s, std::uint64_t n) {
                py::gil_scoped_release r;
                s.advance(n);
            },
            py::arg("steps"), "Advances n time steps.")
        .def(
            "advance_to",
            [](sim::Simulation& s, double t) {
                py::gil_scoped_release r;
                // Half a step of tolerance: stop on the step nearest to t, not one past it.
                while (s.time() + 0.5 * s.dt() < t) s.step();
            },
            py::arg("time"), "Steps until the simulated time is within half a step of `time` [s].")
        .def_property_readonly("time", &sim::Simulation::time, "simulated time [s]")
        .def_property_readonly("step_count", &sim::Simulation::step_count, "steps done")
        .def_property_readonly("dt", &sim::Simulation::dt, "time step [s]")
        .def_property_readonly("particle_count", &sim::Simulation::particle_count, "particles present")
        .def_property_readonly("inserted_count", &sim::Simulation::inserted_count, "particles inserted so far")
        .def_property_readonly("law", &sim::Simulation::law_description, "the composed contact law")
        .def_property_readonly(
            "time_scales",
            [](const sim::Simulation& s) {
                const auto& t = s.time_scales();
                py::dict d;
                d["rayleigh_time"] = t.rayleigh_time;
                d["contact_time"] = t.contact_time;
                d["dt"] = t.dt;
                d["stability_limit"] = t.stability_limit;
                return d;
            },
            "rayleigh_time, contact_time, dt, stability_limit [s]")
        .def(
            "diagnostics", [](const sim::Simulation& s) { return diagnostics_dict(s.diagnostics()); },
            "Energies [J], contact counts, max overlap/R, box-wall force [N], momenta at the current state.")
        .def(
            "mesh_names",
            [](const sim::Simulation& s) {
                std::vector<std::string> n;
                for (std::size_t k = 0; k < s.mesh_count(); ++k) n.push_back(s.mesh_name(k));
                return n;
            },
            "names of the mesh walls")
        .def(
            "mesh_load",
            [](const sim::Simulation& s, std::size_t k) {
                if (k >= s.mesh_count()) throw py::index_error("no mesh " + std::to_string(k));
                const auto [f, t] = s.mesh_load(k);
                return py::make_tuple(std::vector<double>{f.x, f.y, f.z}, std::vector<double>{t.x, t.y, t.z});
            },
            py::arg("mesh"), "(force [N], torque about its axis point [N m]) on mesh k in the last step")
        .def_property_readonly(
            "position",
            [](py::object self) { return vec3_view(self.cast<const sim::Simulation&>().particles().position, self); },
            "(N, 3) centre positions [m] (read-only view)")
        .def_property_readonly(
            "velocity",
            [](py::object self) { return vec3_view(self.cast<const sim::Simulation&>().particles().velocity, self); },
            "(N, 3) velocities at the full step [m/s] (read-only view)")
        .def_property_readonly(
            "angular_velocity",
            [](py::object self) {
                return vec3_view(self.cast<const sim::Simulation&>().particles().angular_velocity, self);
            },
            "(N, 3) angular velocities [rad/s] (read-only view)")
        .def_property_readonly(
            "force",
            [](py::object self) { return vec3_view(self.cast<const sim::Simulation&>().particles().force, self); },
            "(N, 3) total force of the last step [N] (read-only view)")
        .def_property_readonly(
            "torque",
            [](py::object self) { return vec3_view(self.cast<const sim::Simulation&>().particles().torque, self); },
            "(N, 3) total torque about the centre of the last step [N m] (read-only view)")
        .def_property_readonly(
            "radius",
            [](py::object self) { return scalar_view(self.cast<const sim::Simulation&>().particles().radius, self); },
            "(N,) radii [m] (read-only view)")
        .def_property_readonly(
            "mass",
            [](py::object self) { return scalar_view(self.cast<const sim::Simulation&>().particles().mass, self); },
            "(N,) masses [kg] (read-only view)")
        .def_property_readonly(
            "material",
            [](py::object self) { return scalar_view(self.cast<const sim::Simulation&>().particles().material, self); },
            "(N,) material indices (read-only view)")
        .def_property_readonly(
            "id", [](py::object self) { return scalar_view(self.cast<const sim::Simulation&>().particles().id, self); },
            "(N,) stable particle ids (read-only view)")
        .def("check_health", &sim::Simulation::check_health, py::arg("max_overlap_ratio") = 0.5,
             "Raises SimulationError on NaN/Inf or an overlap above max_overlap_ratio x R.");
}
