"""Shared fixtures: the FMUs are built once per test session, fresh, by compressor_build.fmus."""
import pytest

from compressor_build.fmus import build_system


@pytest.fixture(scope="session")
def system_dir(tmp_path_factory):
    """Folder with compressor.fmu, motor.fmu, cylinder.fmu and compressor_system.ssp, built fresh."""
    folder = tmp_path_factory.mktemp("system")
    build_system(folder)
    return folder


@pytest.fixture(scope="session")
def fmu_path(system_dir):
    """compressor.fmu of that build (built once per session)."""
    return str(system_dir / "compressor.fmu")
