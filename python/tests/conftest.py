"""Shared set-up of the pytest suite of the screwdem Python module (run by ctest: python_pytest)."""
import os
import sys

import pytest

SOURCE_DIR = os.environ.get("SCREWDEM_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
BINARY_DIR = os.environ.get("SCREWDEM_BINARY_DIR", os.path.join(SOURCE_DIR, "build"))
if os.path.join(BINARY_DIR, "python") not in sys.path:
    sys.path.insert(0, os.path.join(BINARY_DIR, "python"))

G = 9.81  # m/s^2, the gravity of examples/free_fall.toml


@pytest.fixture
def free_fall_case():
    return os.path.join(SOURCE_DIR, "examples", "free_fall.toml")
