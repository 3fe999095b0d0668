"""Imports the screwdem Python module for the scripts in tools/ (not an executable).

The module is built with the C++ code (tools/build) into BUILD/python; BUILD is $SCREWDEM_BUILD_DIR
or the repository's build/. The run.h5 readers (screwdem.RunFile) need only numpy and h5py; the
theory functions and simulations need the compiled part, screwdem._core, and raise ImportError
naming what is missing when it was not built.
"""
import os
import sys

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def screwdem_module():
    """The screwdem package, from this repository's build; SystemExit with the fix if absent."""
    build = os.environ.get("SCREWDEM_BUILD_DIR", os.path.join(_ROOT, "build"))
    for path in (os.path.join(build, "python"), os.path.join(_ROOT, "python")):
        if os.path.isfile(os.path.join(path, "screwdem", "__init__.py")):
            if path not in sys.path:  # already there (PYTHONPATH): keep it first, add no fallback
                sys.path.insert(0, path)
            break
    try:
        import screwdem
    except ImportError as e:
        raise SystemExit(f"error: cannot import the screwdem Python module ({e}).\n"
                         f"  fix: run tools/build (it builds {build}/python/screwdem), or set SCREWDEM_BUILD_DIR")
    return screwdem


def require_core(screwdem):
    """SystemExit with the fix when the compiled part (theory, simulations) was not built."""
    if not getattr(screwdem, "HAVE_CORE", False):
        raise SystemExit("error: this tool needs screwdem's compiled module (screwdem._core), which is not built.\n"
                         "  fix: install pybind11-dev and python3-dev (tools/setup does) and run tools/build "
                         "(CMake option SCREWDEM_PYTHON=ON)")
    return screwdem


def save_figure(fig, path):
    """Writes a figure as PNG (300 dpi) and PDF next to it (screwdem.plotting.save_figure)."""
    screwdem_module()
    from screwdem.plotting import save_figure as save

    return save(fig, path)


def read_summary(path):
    """RUN_DIR/summary.json by flat key, either layout (screwdem.summary_keys.read_summary)."""
    screwdem_module()
    from screwdem.summary_keys import read_summary as read

    return read(path)
