"""screwdem from Python: cases, simulations, run.h5 readers and the continuum theory.

    import screwdem
    scene = screwdem.load_case("cases/demo_settle.toml", ["time.end_time=0.1"])
    sim = screwdem.Simulation(scene, threads=1)
    sim.advance(100)
    z = sim.position[:, 2]            # read-only NumPy view [m], valid until the next step
    run = screwdem.RunFile("runs/demo_settle")   # a run's outputs (run.h5, summary.json)

All quantities are SI. Documentation: docs/library.md. The compiled part is screwdem._core (built
with the C++ code when pybind11 is found); the readers in screwdem.run_file need only numpy and
h5py and also work without it.
"""

from .run_file import RunFile, TimeSeries, Snapshot, Contacts, Table, CgField, flatten_summary, summary_units  # noqa: F401

try:
    from ._core import (  # noqa: F401
        __version__,
        InputError,
        SimulationError,
        Scene,
        Simulation,
        load_case,
        load_case_from_string,
        check_case,
        run_case,
        rayleigh_time,
        hertz_contact_time,
        plug_axial_velocity_ratio,
        plug_angular_velocity_ratio,
        plug_flow,
        critical_pressure,
        critical_pressure_d1,
        critical_packing_fraction,
        fit_janssen,
        CriticalStateLaw,
        CouetteParams,
        solve_couette,
        PlaneShearParams,
        solve_plane_shear,
        theory_parameters,
    )

    HAVE_CORE = True
except ImportError as _error:  # the readers still work; everything else explains what is missing
    HAVE_CORE = False
    _core_error = str(_error)

    def __getattr__(name):
        raise ImportError(
            f"screwdem.{name} needs the compiled module screwdem._core, which did not load "
            f"({_core_error}). Build it with tools/build (needs pybind11-dev and python3-dev, "
            "installed by tools/setup; CMake option SCREWDEM_PYTHON=ON) and put build/python on PYTHONPATH."
        )
