"""Shared fixtures: the FMU is built once per test session, fresh, by build_fmu.py."""
from pathlib import Path
import sys

import fmpy.fmi1
import pytest

# pythonfmu 0.7.0's binary, once unloaded (fmpy's freeInstance calls dlclose), can leave the
# interpreter aborting at exit ("corrupted double-linked list"; README, deployment). Keep the
# libraries loaded for the test session, so that a passing run also exits cleanly.
fmpy.fmi1._FMU.freeLibrary = lambda self: None

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import build_fmu  # noqa: E402


@pytest.fixture(scope="session")
def fmu_path(tmp_path_factory):
    return str(build_fmu.build(tmp_path_factory.mktemp("fmu")))


@pytest.fixture(scope="session")
def system_dir(tmp_path_factory):
    """Folder with compressor.fmu, motor.fmu, cylinder.fmu and compressor_system.ssp, built fresh."""
    folder = tmp_path_factory.mktemp("system")
    build_fmu.build_system(folder)
    return folder
