/// \file
/// The extension module screwdem._core; python/screwdem/__init__.py re-exports it with the run.h5
/// readers (docs/library.md).
#include <pybind11/pybind11.h>

namespace py = pybind11;

void bind_sim(py::module_& m);
void bind_theory(py::module_& m);

PYBIND11_MODULE(_core, m) {
    m.doc() = "screwdem: cases, simulations and continuum theory (SI units throughout)";
    m.attr("__version__") = SCREWDEM_VERSION;
    bind_sim(m);
    bind_theory(m);
}
