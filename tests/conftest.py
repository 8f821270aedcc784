"""Shared fixtures: the FMU is built once per test session, fresh, by build_fmu.py."""
from pathlib import Path
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "examples"))
import build_fmu  # noqa: E402
from fmpy_host import keep_fmu_libraries_loaded  # noqa: E402

# a pythonfmu binary once unloaded can make the interpreter abort at exit (fmpy_host): keep them
# loaded for the session, so that a passing run also exits cleanly
keep_fmu_libraries_loaded()


@pytest.fixture(scope="session")
def fmu_path(tmp_path_factory):
    return str(build_fmu.build(tmp_path_factory.mktemp("fmu")))


@pytest.fixture(scope="session")
def system_dir(tmp_path_factory):
    """Folder with compressor.fmu, motor.fmu, cylinder.fmu and compressor_system.ssp, built fresh."""
    folder = tmp_path_factory.mktemp("system")
    build_fmu.build_system(folder)
    return folder
