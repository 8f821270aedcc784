"""Shared fixtures: the FMU is built once per test session, fresh, by build_fmu.py."""
from pathlib import Path
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "examples"))
import build_fmu  # noqa: E402


@pytest.fixture(scope="session")
def system_dir(tmp_path_factory):
    """Folder with compressor.fmu, motor.fmu, cylinder.fmu and compressor_system.ssp, built fresh."""
    folder = tmp_path_factory.mktemp("system")
    build_fmu.build_system(folder)
    return folder


@pytest.fixture(scope="session")
def fmu_path(system_dir):
    """compressor.fmu of that build (built once per session)."""
    return str(system_dir / "compressor.fmu")
