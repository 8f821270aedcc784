"""Shared fixtures: the FMUs are built once per test session, fresh, by compressor_build.fmus.

`requires(available, reason)` marks a test that needs a tool the machine may lack (mingw-w64, wine):
it is skipped where the tool is missing, except in CI (CI=true), where a missing tool fails it, so
that a green CI always includes those tests.
"""
import os

import pytest

from compressor_build.fmus import build_system

IN_CI = os.environ.get("CI") == "true"


def requires(available: bool, reason: str) -> pytest.MarkDecorator:
    """Skip where `available` is false; in CI, fail instead (the missing_in_ci mark, below)."""
    if available:
        return pytest.mark.skipif(False, reason=reason)
    return pytest.mark.missing_in_ci(reason=reason) if IN_CI else pytest.mark.skip(reason=reason)


def skip_or_fail(reason: str) -> None:
    """pytest.skip, or in CI pytest.fail: what a test needs (a download) is not there."""
    (pytest.fail if IN_CI else pytest.skip)(reason)


def pytest_runtest_setup(item):
    mark = item.get_closest_marker("missing_in_ci")
    if mark is not None:
        pytest.fail(f"CI (CI=true) must run this test, but: {mark.kwargs['reason']}")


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
