"""What the build puts into an FMU: the two packages of the code that runs there, whole, with the
refrigerants' property tables, and nothing of the build or the host-side tools; and the core install (`pip install -e .`, no extras)
that builds and runs it."""
import json
import os
from pathlib import Path
import subprocess
import sys
import venv
import zipfile

import pytest

from compressor import native, refrigerants

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ROOT / "fmu_src"
CARRIED = ("compressor", "compressor_fmi")       # the library, and what runs inside an FMU
NOT_CARRIED = ("compressor_build", "compressor_hosts")   # build time, host side

IMPORTS = """
import json, sys
from fmpy import simulate_fmu
folder = sys.argv[1]
imported = set()   # over the runs: a later FMU's code replaces an earlier one's that no instance uses
for fmu, start in (("compressor", {"bearing_model": 3}), ("compressor", {"bearing_model": 2}),   # finite, long
                   ("compressor", {}), ("motor", {}), ("cylinder", {})):
    simulate_fmu(f"{folder}/{fmu}.fmu", stop_time=0.003, start_values=start)
    imported |= {m for m in sys.modules if m.split(".")[0] in ("compressor", "compressor_fmi")}
print(json.dumps(sorted(imported)))
"""


def _module(path):
    """The module name of a .py file inside resources/ (package __init__ -> the package)."""
    parts = list(Path(path).with_suffix("").parts[1:])
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _package_sources(package):
    """The source files (.py, .c, .h) of `package` in the repository, relative to fmu_src/."""
    folder = SOURCES / package
    return {p.relative_to(SOURCES).as_posix() for p in folder.rglob("*")
            if p.suffix in (".py", ".c", ".h") and "__pycache__" not in p.parts}


@pytest.mark.parametrize("name", ["compressor", "motor", "cylinder"])
def test_an_fmu_carries_its_two_packages_whole_and_nothing_of_the_build_or_the_hosts(system_dir, name):
    with zipfile.ZipFile(system_dir / f"{name}.fmu") as fmu:
        resources = {n.removeprefix("resources/") for n in fmu.namelist() if n.startswith("resources/")}
    ours = {n for n in resources if n.split("/")[0] in CARRIED + NOT_CARRIED and "__pycache__" not in n}
    with zipfile.ZipFile(system_dir / f"{name}.fmu") as fmu:
        platforms = {n.split("/")[1] for n in fmu.namelist() if n.startswith("binaries/")}
    kernels = {f"compressor/{native.library_name(platform)}" for platform in platforms}   # compiled by the build
    tables = {f"compressor/refrigerant_tables/{refrigerants.file_name(name, refrigerants.table(name).coolprop_version)}"
              for name in refrigerants.bundled()}   # the refrigerants' property tables, built by CoolProp
    expected = set().union(*(_package_sources(p) for p in CARRIED)) | kernels | tables
    assert ours == expected, (f"carried, not in the packages: {sorted(ours - expected)}; "
                              f"in the packages, not carried: {sorted(expected - ours)}")


def test_what_the_fmus_import_is_carried(system_dir):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([sys.executable, "-c", IMPORTS, str(system_dir)], capture_output=True, text=True,
                          timeout=300, env=env, cwd=system_dir)
    assert done.returncode == 0, done.stderr[-3000:]
    imported = set(json.loads(done.stdout.splitlines()[-1]))
    with zipfile.ZipFile(system_dir / "compressor.fmu") as fmu:
        carried = {_module(n) for n in fmu.namelist()
                   if n.startswith("resources/") and n.endswith(".py") and Path(n).parts[1] in CARRIED}
    assert "compressor.native" in imported and "compressor_fmi.guard" in imported
    assert imported <= carried, f"imported, not carried: {sorted(imported - carried)}"


@pytest.mark.parametrize("name", ["compressor", "motor", "cylinder"])
def test_every_python_file_of_an_fmu_has_bytecode_checked_by_its_hash(system_dir, name):
    """Each resources/*.py has this Python's .pyc beside it, hash-checked (PEP 552 flags 0b11: a
    host's unpacking gives new file times) and made from that very source."""
    import importlib.util
    with zipfile.ZipFile(system_dir / f"{name}.fmu") as fmu:
        names = set(fmu.namelist())
        sources = [n for n in names if n.startswith("resources/") and n.endswith(".py")
                   and not n.startswith("resources/python/")]
        assert sources
        for source in sources:
            folder, file = source.rsplit("/", 1)
            compiled = f"{folder}/__pycache__/{file[:-3]}.{sys.implementation.cache_tag}.pyc"
            assert compiled in names, compiled
            pyc = fmu.read(compiled)
            assert pyc[:4] == importlib.util.MAGIC_NUMBER, compiled
            assert int.from_bytes(pyc[4:8], "little") == 0b11, compiled
            assert pyc[8:16] == importlib.util.source_hash(fmu.read(source)), compiled


@pytest.mark.skipif(os.environ.get("CI") != "true" and not os.environ.get("COMPRESSOR_FMU_INSTALL_TEST"),
                    reason="creates a virtual environment and installs into it: CI runs it "
                           "(or set COMPRESSOR_FMU_INSTALL_TEST=1)")
def test_the_core_install_alone_runs_the_library_and_builds_and_runs_the_fmu(tmp_path):
    env_dir = tmp_path / "env"
    venv.create(env_dir, with_pip=True)
    python = str(env_dir / "bin" / "python")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}

    def run(*args, cwd=tmp_path):
        done = subprocess.run([*args], capture_output=True, text=True, timeout=900, env=env, cwd=cwd)
        assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
        return done.stdout

    run(python, "-m", "pip", "install", "-q", "-e", str(ROOT))
    out = run(python, "-c", "from compressor.simulation import simulate; r = simulate(t_end=0.01, output_interval=1e-3); "
                            "print(min(r['upper_h_min']))")
    assert 0.0 < float(out.split()[-1]) < 15e-6
    run(python, str(ROOT / "build_fmu.py"), "--dest", str(tmp_path))
    out = run(str(env_dir / "bin" / "fmpy"), "simulate", str(tmp_path / "compressor.fmu"), "--stop-time", "0.01",
              "--output-file", str(tmp_path / "run.csv"))
    assert (tmp_path / "run.csv").read_text().count("\n") > 10
    # the extras are not in the core install
    for extra in ("matplotlib", "scipy", "dask"):
        missing = subprocess.run([python, "-c", f"import {extra}"], capture_output=True, text=True, env=env)
        assert missing.returncode != 0 and f"No module named '{extra}'" in missing.stderr


@pytest.mark.parametrize("name", ["compressor.fmu", "motor.fmu", "cylinder.fmu", "compressor_system.ssp"])
def test_every_entry_of_an_archive_is_a_regular_file_every_user_may_read(system_dir, name):
    """After unzip, another user (a CI runner, a shared simulation account) can read every file:
    0644, and 0755 for the binaries (pythonfmu's temporary files and writestr gave 0600)."""
    import stat
    with zipfile.ZipFile(system_dir / name) as archive:
        for info in archive.infolist():
            mode = info.external_attr >> 16
            assert stat.S_ISREG(mode), info.filename
            assert mode & 0o444 == 0o444 and not mode & 0o022, (info.filename, oct(mode))
            if info.filename.startswith("binaries/"):
                assert mode & 0o111 == 0o111, (info.filename, oct(mode))
