"""The win64 binaries of the FMUs, cross-compiled on Linux, run in a Windows host under wine.

The host is Windows fmpy 0.3.32 (simulate_fmu, and simulate_ssp for the system) in the pinned
Windows CPython 3.11 (compressor_build.windows_python)
started by wine; its FMUs are the session's build, which has binaries/win64 when the mingw-w64
cross compiler is installed. The win64 outputs equal the linux64 FMU's (fmpy on Linux) within
1e-8 of each output's scale: the same C sources, compiled by another compiler for another C
runtime, may differ in rounding only. Skipped, with the reason, without wine or mingw-w64.
"""
import os
from pathlib import Path
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from compressor_build import fmus, platforms
from conftest import requires, skip_or_fail

WHEELS = Path(__file__).with_name("data") / "windows_test_wheels.txt"
RTOL = 1e-8


def wine_program():
    """wine's 64-bit loader, or None."""
    for candidate in ("/usr/lib/wine/wine64", shutil.which("wine64"), shutil.which("wine")):
        if candidate and os.path.exists(candidate):
            return candidate
    return None


pytestmark = [
    requires(platforms.cross_compiler() is not None,
             "no mingw-w64 cross compiler (apt-get install gcc-mingw-w64-x86-64): no win64 build"),
    requires(wine_program() is not None, "no wine (apt-get install wine wine64) to run win64 binaries"),
]


def windows_path(path):
    """A Linux path as wine's Windows sees it (drive Z: is /)."""
    return "Z:" + str(Path(path).resolve()).replace("/", "\\")


def wine_env(**extra):
    env = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/root"), "WINEDEBUG": "-all",
           "DISPLAY": "", **extra}
    for key in ("WINEPREFIX", "XDG_CACHE_HOME"):
        if key in os.environ:
            env[key] = os.environ[key]
    return env


def run_wine(args, timeout=600, **extra):
    """Run a Windows program under wine with pipes for its standard streams (CPython under wine
    cannot start with a regular file as stdout or stderr)."""
    return subprocess.run([wine_program(), *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL, env=wine_env(**extra))


@pytest.fixture(scope="session")
def windows_python():
    """python.exe of the pinned full Windows CPython 3.11 and a site folder with Windows fmpy."""
    from compressor_build.windows_python import cache_dir, unpacked
    python = unpacked("dev") / "python.exe"
    site = cache_dir() / "test-site"
    done = site / ".complete"
    if not (done.is_file() and done.read_text() == WHEELS.read_text()):
        shutil.rmtree(site, ignore_errors=True)
        wheels = cache_dir() / "test-wheels"
        got = subprocess.run([sys.executable, "-m", "pip", "download", "--no-deps", "--platform", "win_amd64",
                              "--only-binary=:all:", "--python-version", "3.11", "--implementation", "cp",
                              "--timeout", "30", "--retries", "2", "-q", "--require-hashes", "-d", str(wheels),
                              "-r", str(WHEELS)], capture_output=True, text=True, timeout=600)
        if got.returncode != 0:
            skip_or_fail(f"cannot fetch the Windows test wheels: {got.stderr[-500:]}")
        site.mkdir(parents=True)
        for line in WHEELS.read_text().splitlines():
            if line and not line.startswith("#"):
                name, version = line.split()[0].split("==")
                wheel, = wheels.glob(f"{name}-{version}-*.whl")
                zipfile.ZipFile(wheel).extractall(site)
        done.write_text(WHEELS.read_text())
    return python, site


SIMULATE = r'''
import sys
import numpy as np
from fmpy import simulate_fmu
fmu, stop, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
result = simulate_fmu(fmu, stop_time=stop, output_interval=1e-3)
np.save(out, result)
'''


def simulate_in_wine(windows_python, fmu, stop, tmp_path):
    python, site = windows_python
    script = tmp_path / "simulate.py"
    script.write_text(SIMULATE)
    out = tmp_path / "result.npy"
    done = run_wine([python, windows_path(script), windows_path(fmu), stop, windows_path(out)],
                    PYTHONPATH=windows_path(site))
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    return np.load(out)


def assert_close(linux, windows):
    assert linux.dtype.names == windows.dtype.names and len(linux) == len(windows)
    for name in linux.dtype.names:
        a, b = linux[name].astype(float), windows[name].astype(float)
        scale = max(np.abs(a).max(), 1e-300)
        assert np.abs(a - b).max() <= RTOL * scale, (name, np.abs(a - b).max() / scale)


def test_every_fmu_has_win64_binaries_and_the_kernel_for_each_platform(system_dir):
    from compressor import native
    for name in fmus.FMUS:
        names = zipfile.ZipFile(system_dir / f"{name}.fmu").namelist()
        assert f"binaries/win64/{name}.dll" in names and "binaries/win64/python_core.dll" in names
        assert f"binaries/linux64/{name}.so" in names
        assert f"resources/compressor/{native.library_name('win64')}" in names


@pytest.mark.parametrize("name, stop", [("compressor", 0.5), ("motor", 0.1), ("cylinder", 0.1)])
def test_win64_fmu_in_windows_fmpy_equals_linux64(windows_python, system_dir, tmp_path, name, stop):
    fmu = system_dir / f"{name}.fmu"
    windows = simulate_in_wine(windows_python, fmu, stop, tmp_path)
    linux = simulate_fmu(str(fmu), stop_time=stop, output_interval=1e-3)
    assert len(linux) == round(stop / 1e-3) + 1
    assert_close(linux, windows)


def test_an_fmu_with_both_platforms_validates(system_dir):
    for name in fmus.FMUS:
        assert validate_fmu(str(system_dir / f"{name}.fmu")) == [], name


SIMULATE_SSP = r'''
import sys
import numpy as np
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd
ssp, stop, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
parameters = read_ssd(ssp).system.parameterBindings[0].parameterValues[0]
np.save(out, simulate_ssp(ssp, stop_time=stop, step_size=1e-4, parameter_set=parameters))
'''


def test_the_system_in_windows_fmpys_ssp_runner_equals_linux64(windows_python, system_dir, tmp_path):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd
    ssp = system_dir / "compressor_system.ssp"
    python, site = windows_python
    script = tmp_path / "simulate_ssp.py"
    script.write_text(SIMULATE_SSP)
    out = tmp_path / "system.npy"
    done = run_wine([python, windows_path(script), windows_path(ssp), 0.02, windows_path(out)],
                    PYTHONPATH=windows_path(site))
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    parameters = read_ssd(str(ssp)).system.parameterBindings[0].parameterValues[0]
    linux = simulate_ssp(str(ssp), stop_time=0.02, step_size=1e-4, parameter_set=parameters)
    assert len(linux) == 201
    assert_close(linux, np.load(out))
