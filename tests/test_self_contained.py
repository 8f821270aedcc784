"""A self-contained compressor.fmu (build_fmu.py --self-contained) runs where no Python is.

It carries a Python 3.11 runtime with numpy for each platform (resources/python/<platform>/),
which its binary prefers. On Linux: in the repository's C host, from a clean environment, with
the build's Python made unreachable (its prefix covered by an empty folder in a private mount
namespace), it runs and equals the lean FMU bit for bit, while the lean FMU there returns NULL
from fmi2Instantiate with the reason. Under wine: a C host cross-compiled for win64 runs it with
no Python on the search path and exits 0, with the linux64 outputs within 1e-8.
"""
import os
from pathlib import Path
import shutil
import subprocess
import sys
import sysconfig
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description

from compressor_build import fmus, platforms, runtimes
from conftest import requires

HOST_SOURCE = Path(__file__).resolve().parents[1] / "examples" / "c_host" / "fmi2_host.c"
CLEAN_ENV = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/root")}
NAMES = ["crank_speed", "upper_x", "upper_h_min_step"]
PREFIX = Path(sysconfig.get_config_var("prefix")).resolve()   # the build's Python, to be hidden


@pytest.fixture(scope="module")
def self_contained(tmp_path_factory):
    """compressor.fmu built with --self-contained (only this FMU: the runtimes make it ~1 min)."""
    return fmus.build_one("compressor", tmp_path_factory.mktemp("self_contained"), self_contained=True)


def _unzip(fmu, folder):
    zipfile.ZipFile(fmu).extractall(folder)
    md = read_model_description(str(fmu))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    return md.coSimulation.modelIdentifier, md.guid, [str(vrs[n]) for n in NAMES]


def _rows(stdout):
    return np.array([[float(v) for v in line.split(",")] for line in stdout.split()])


def test_the_fmu_carries_a_runtime_per_platform(self_contained):
    names = set(zipfile.ZipFile(self_contained).namelist())
    for platform in platforms.platforms():
        program, library = runtimes.CARRIED[platform]
        folder = f"{runtimes.RUNTIME_FOLDER}/{platform}"
        assert f"{folder}/{program}" in names and f"{folder}/{library.format(nodot='311')}" in names
        assert any(n.startswith(folder) and "/numpy/" in n for n in names)
        assert any(n.startswith(folder) and "/pythonfmu/" in n for n in names)
        assert not any(n.startswith(folder) and ("/idlelib/" in n or "/tkinter/" in n) for n in names)


def _hidden_python(command):
    """`command` in a private mount namespace where the build's Python prefix is an empty folder."""
    return ["unshare", "--mount", "sh", "-c", f'mount --bind "$0" "{PREFIX}" && exec "$@"', "/var/empty", *command]


@pytest.mark.skipif(sys.platform != "linux" or os.geteuid() != 0 or not shutil.which("unshare"),
                    reason="needs Linux, root and unshare to hide the build's Python in a mount namespace")
def test_self_contained_runs_in_a_c_host_without_the_build_python(self_contained, fmu_path, tmp_path):
    os.makedirs("/var/empty", exist_ok=True)
    host = tmp_path / "fmi2_host"
    subprocess.run(["cc", "-O1", "-o", str(host), str(HOST_SOURCE), "-ldl"], check=True)
    hidden = subprocess.run(_hidden_python(["ls", "-A", str(PREFIX)]), capture_output=True, text=True, timeout=60)
    if hidden.returncode != 0:
        pytest.skip(f"cannot make a private mount namespace here: {hidden.stderr.strip()[:300]}")
    assert hidden.stdout == ""   # the prefix really is empty there

    ident, guid, vrs = _unzip(self_contained, tmp_path / "sc")
    run = subprocess.run(_hidden_python([str(host), str(tmp_path / "sc"), ident, guid, "0.05", "0.001", *vrs]),
                         capture_output=True, text=True, timeout=300, env=CLEAN_ENV)
    assert run.returncode == 0, run.stderr[-3000:]

    ident, guid, vrs = _unzip(fmu_path, tmp_path / "lean")
    lean = subprocess.run([str(host), str(tmp_path / "lean"), ident, guid, "0.05", "0.001", *vrs],
                          capture_output=True, text=True, timeout=300, env=CLEAN_ENV)
    assert lean.returncode == 0, lean.stderr[-3000:]
    np.testing.assert_array_equal(_rows(run.stdout), _rows(lean.stdout))   # bit for bit
    assert _rows(run.stdout).shape == (50, 1 + len(NAMES))

    # the lean FMU, where the build's Python is hidden: fmi2Instantiate returns NULL with the reason
    refused = subprocess.run(_hidden_python([str(host), str(tmp_path / "lean"), ident, guid, "0.05", "0.001", *vrs]),
                             capture_output=True, text=True, timeout=300, env=CLEAN_ENV)
    assert refused.returncode == 4, refused.stderr   # the host's "fmi2Instantiate failed"
    assert "fmi2Instantiate:" in refused.stderr, refused.stderr   # here: /usr/bin/python3.11 has no numpy


def _wine():
    from test_windows import wine_program
    return wine_program()


windows_only = requires(platforms.cross_compiler() is not None and _wine() is not None,
                        "needs the mingw-w64 cross compiler and wine (apt-get install gcc-mingw-w64-x86-64 wine wine64)")


@pytest.fixture(scope="module")
def windows_host(tmp_path_factory):
    path = tmp_path_factory.mktemp("winhost") / "fmi2_host.exe"
    subprocess.run([*platforms.cross_compiler(), "-O1", "-o", str(path), str(HOST_SOURCE)], check=True)
    return path


def _in_wine(host, folder, ident, guid, vrs):
    from test_windows import run_wine, windows_path
    return run_wine([host, windows_path(folder).replace("\\", "/"), ident, guid, "0.05", "0.001", *vrs], timeout=300)


@windows_only
def test_self_contained_runs_in_a_win64_c_host_without_python(self_contained, windows_host, tmp_path):
    ident, guid, vrs = _unzip(self_contained, tmp_path / "sc")
    run = _in_wine(windows_host, tmp_path / "sc", ident, guid, vrs)
    assert run.returncode == 0, run.stderr[-3000:]
    from fmpy import simulate_fmu
    ref = simulate_fmu(str(self_contained), stop_time=0.05, output_interval=0.001)
    rows = _rows(run.stdout)
    assert rows.shape == (50, 1 + len(NAMES))
    for k, name in enumerate(NAMES, start=1):
        scale = np.abs(ref[name]).max()
        assert np.abs(rows[:, k] - ref[name][1:]).max() <= 1e-8 * scale, name


@windows_only
def test_lean_win64_fmu_without_python_is_refused_with_the_reason(fmu_path, windows_host, tmp_path):
    ident, guid, vrs = _unzip(fmu_path, tmp_path / "lean")
    run = _in_wine(windows_host, tmp_path / "lean", ident, guid, vrs)
    assert run.returncode == 4, run.stderr[-3000:]
    assert "no python.exe is on PATH" in run.stderr and "--self-contained" in run.stderr, run.stderr
