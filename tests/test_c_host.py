"""compressor.fmu in a non-Python host (a C program standing for OMSimulator, Dymola, Simulink).

The FMU's own binary finds and starts the Python recorded at build time, so a C host needs no
preparation: from a clean environment (no LD_PRELOAD, no PYTHONPATH, no virtual environment) it
loads, runs, frees and exits 0, and its outputs equal fmpy's bit for bit.
"""
import os
from pathlib import Path
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

HOST_SOURCE = Path(__file__).resolve().parents[1] / "examples" / "c_host" / "fmi2_host.c"
CLEAN_ENV = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/root")}
NAMES = ["crank_speed", "upper_x", "upper_h_min_step"]


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    path = tmp_path_factory.mktemp("host") / "fmi2_host"
    subprocess.run(["cc", "-O1", "-o", str(path), str(HOST_SOURCE), "-ldl"], check=True)
    return path


def _command(host, fmu_path, folder, stop="0.05", step="0.001", guid=None):
    zipfile.ZipFile(fmu_path).extractall(folder)
    md = read_model_description(fmu_path)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    return [str(host), str(folder), md.coSimulation.modelIdentifier, guid or md.guid, stop, step] + \
        [str(vrs[n]) for n in NAMES]


def test_c_host_from_a_clean_environment_matches_fmpy(host, fmu_path, tmp_path):
    done = subprocess.run(_command(host, fmu_path, tmp_path / "fmu"), capture_output=True, text=True,
                          timeout=300, env=CLEAN_ENV)
    assert done.returncode == 0, done.stderr[-3000:]
    rows = np.array([[float(v) for v in line.split(",")] for line in done.stdout.split()])
    ref = simulate_fmu(fmu_path, stop_time=0.05, output_interval=0.001)
    assert rows.shape == (50, 1 + len(NAMES))
    for k, name in enumerate(NAMES, start=1):
        np.testing.assert_array_equal(rows[:, k], ref[name][1:])


def test_c_host_is_told_what_python_is_missing(host, fmu_path, tmp_path):
    """A Python that is not there: fmi2Instantiate returns NULL after saying how to point the FMU at one."""
    env = dict(CLEAN_ENV, COMPRESSOR_FMU_PYTHON=str(tmp_path / "no-python"))
    done = subprocess.run(_command(host, fmu_path, tmp_path / "fmu"), capture_output=True, text=True,
                          timeout=60, env=env)
    assert done.returncode == 4, done.stderr   # the host's "fmi2Instantiate failed"
    assert "does not run as a Python interpreter" in done.stderr and "COMPRESSOR_FMU_PYTHON" in done.stderr


def test_c_host_gets_a_python_without_numpy_refused(host, fmu_path, tmp_path):
    """A Python of the right version without numpy (a fresh virtual environment without its
    site-packages): refused at instantiation with the reason, no crash."""
    venv = tmp_path / "bare"
    subprocess.run([os.environ.get("PYTHON", "python"), "-m", "venv", "--without-pip", str(venv)], check=True)
    env = dict(CLEAN_ENV, COMPRESSOR_FMU_PYTHON=str(venv / "bin" / "python"))
    done = subprocess.run(_command(host, fmu_path, tmp_path / "fmu"), capture_output=True, text=True,
                          timeout=60, env=env)
    assert done.returncode == 4, done.stderr
    assert "has no numpy" in done.stderr


def test_c_host_with_a_wrong_guid_is_refused(host, fmu_path, tmp_path):
    done = subprocess.run(_command(host, fmu_path, tmp_path / "fmu", guid="{not-this-fmu}"), capture_output=True,
                          text=True, timeout=60, env=CLEAN_ENV)
    assert done.returncode == 4 and "does not match this FMU's" in done.stderr, done.stderr


def test_a_host_running_another_python_version_is_refused(host, fmu_path, tmp_path):
    """A process that already runs another Python (here a stand-in exporting Py_IsInitialized and
    Py_GetVersion of a 3.12): one process cannot hold two Pythons, so fmi2Instantiate refuses."""
    other = tmp_path / "other_python.c"
    other.write_text('int Py_IsInitialized(void) { return 1; }\n'
                     'const char *Py_GetVersion(void) { return "3.12.1 (main) [GCC]"; }\n')
    library = tmp_path / "libother_python.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(library), str(other)], check=True)
    env = dict(CLEAN_ENV, LD_PRELOAD=str(library))
    done = subprocess.run(_command(host, fmu_path, tmp_path / "fmu"), capture_output=True, text=True,
                          timeout=60, env=env)
    assert done.returncode == 4, done.stderr
    assert "already runs Python 3.12.1" in done.stderr
    assert f"built for Python {sys.version_info.major}.{sys.version_info.minor}" in done.stderr


def test_a_moved_python_is_found_again_on_path(host, fmu_path, tmp_path, monkeypatch):
    """The recorded interpreter is gone (another machine): the FMU takes python3.X from PATH."""
    from compressor_build import binaries
    real = binaries.python_runtime()
    monkeypatch.setattr(binaries, "python_runtime", lambda: dict(
        real, PYTHON_EXECUTABLE=str(tmp_path / "gone" / "python"), PYTHON_LIBRARY=str(tmp_path / "gone" / "libpython.so")))
    command = _command(host, fmu_path, tmp_path / "fmu")
    guid = read_model_description(fmu_path).guid
    entry, _ = binaries.build_native_binaries(guid, tmp_path)
    os.replace(entry, tmp_path / "fmu" / "binaries" / "linux64" / "compressor.so")
    env = dict(CLEAN_ENV, PATH=f"{Path(sys.executable).parent}:{CLEAN_ENV['PATH']}")
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    assert len(done.stdout.split()) == 50
