"""Build compressor.fmu and its companions motor.fmu and cylinder.fmu, and the system
compressor_system.ssp (models/compressor_system.ssd with the three FMUs).

What an FMU carries follows from the source layout: the library package `compressor` and the
package of what runs inside an FMU, `compressor_fmi` (its pythonfmu slaves, their failure guard
and the binary's Python runtime), each whole (sources only), the refrigerants' property tables
(refrigerants.py: built here by CoolProp, or read from its cache) and the parameter sets of models/.
pythonfmu packs them with the slave; then the modelDescription is completed so that it validates
(model_description.py), and the binaries are the project's own FMI 2.0 binary (binaries.py:
loads in any host, finds its Python itself; docs/fmu.md). It needs a C compiler, Python's headers,
fmpy (for the FMI 2.0 standard's headers it ships) and CoolProp (for the property tables).

    python build_fmu.py [--dest DIR] [--self-contained]

--self-contained puts a Python runtime with numpy into each FMU, for each platform it has
binaries for (runtimes.py), which the FMU's binary prefers: the target then needs no Python
(docs/windows.md).
"""
from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path
import py_compile
import shutil
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import zipfile

from pythonfmu import FmuBuilder

import compressor
import compressor_fmi
from compressor import native, refrigerants
from compressor.interface import Variable, all_variables, cylinder_variables, motor_variables
from compressor.parameters import models_dir
from compressor_build import model_description
from compressor_build.binaries import build_native_binaries, build_windows_kernel
from compressor_build.platforms import SUFFIX, WIN64, platforms
from compressor_build.runtimes import carried_runtime

SLAVES = Path(compressor_fmi.__file__).resolve().parent / "slaves"
FMUS: dict[str, tuple[str, Callable[[], Sequence[Variable]]]] = {   # FMU name -> (slave script, variable table)
    "compressor": ("compressor_fmu.py", all_variables),
    "motor": ("motor_fmu.py", motor_variables),
    "cylinder": ("cylinder_fmu.py", cylinder_variables),
}
SYSTEM = "compressor_system"
CARRIED_PACKAGES = (compressor, compressor_fmi)   # the library, and what runs inside an FMU
SOURCE_SUFFIXES = (".py", ".c", ".h")             # a package's sources: no build products or caches


def _sources_only(folder: str, names: list[str]) -> list[str]:
    """shutil.copytree's ignore: of a carried package, its subpackages and source files."""
    def carried(name: str) -> bool:
        if name == "__pycache__":
            return False
        return (Path(folder) / name).is_dir() or name.endswith(SOURCE_SUFFIXES)
    return [name for name in names if not carried(name)]


def _carried_code(tmp: str | Path) -> list[Path]:
    """The carried packages' sources, copied into folder `tmp`."""
    copies = []
    for package in CARRIED_PACKAGES:
        source = Path(package.__file__).resolve().parent
        copies.append(Path(tmp) / source.name)
        shutil.copytree(source, copies[-1], ignore=_sources_only)
    return copies


EXECUTABLE = (".so", ".dll", ".exe", ".pyd")   # shared libraries and programs: mode 0755 in the archive


def _put(zout: zipfile.ZipFile, name: str, source: Path | bytes) -> None:
    """Write `source` (a file, or bytes) as entry `name` with ordinary permissions: a regular file,
    0755 for a program or shared library (or a file with an execute bit), 0644 otherwise, so that
    every user can read an unzipped FMU (a writestr of bytes, or pythonfmu's temporary files, would
    give 0600)."""
    data = source if isinstance(source, bytes) else source.read_bytes()
    executable = name.endswith(EXECUTABLE) or name.startswith("binaries/") or (
        not isinstance(source, bytes) and source.stat().st_mode & 0o111)
    info = zipfile.ZipInfo(name, date_time=time.localtime()[:6])
    info.external_attr = ((0o100755 if executable else 0o100644) & 0xFFFF) << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    zout.writestr(info, data)


def _bytecode(name: str, source: bytes, tmp: str | Path) -> tuple[str, bytes]:
    """(name, bytes) of the compiled module of the source file `name` in the FMU (bytes `source`),
    for this Python, in its __pycache__ beside it. Checked by the source's hash, not its time: a
    host unpacks an FMU with new file times, so that a time-checked .pyc would be compiled again at
    every instantiation (the FMU's modules: ~0.08 s). Another Python version compiles the sources
    as usual."""
    folder, file = name.rsplit("/", 1)
    source_file, compiled = Path(tmp) / "source.py", Path(tmp) / "compiled.pyc"
    source_file.write_bytes(source)
    py_compile.compile(str(source_file), cfile=str(compiled), dfile=name, doraise=True,
                       invalidation_mode=py_compile.PycInvalidationMode.CHECKED_HASH)
    return f"{folder}/__pycache__/{file[:-3]}.{sys.implementation.cache_tag}.pyc", compiled.read_bytes()


def build_one(name: str, dest: str | Path, targets: Sequence[str] | None = None,
              self_contained: bool = False) -> Path:
    """Build FMU `name` (a key of FMUS) into `dest` for the platforms `targets` (default: all this
    machine can build, platforms()), with a Python runtime for each if self_contained, and return
    its path."""
    targets = targets or platforms()
    script, variables = FMUS[name]
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    target = dest / f"{name}.fmu"
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / f"{name}.fmu"
        packages = _carried_code(tmp)
        library = packages[0]
        # compiled here, so that the FMU never compiles at instantiation; in every FMU, since one
        # process shares the library among FMUs of the same code, imported from the first one
        try:
            native.build_kernel(library)
        except native.KernelUnavailable as exc:
            print(f"WARNING: {name}.fmu without the native kernel, it will run the Python "
                  f"integrator (~20x slower, benchmarks/run.py): {exc}", file=sys.stderr)
        if WIN64 in targets:
            build_windows_kernel(library)
        tables = library / refrigerants.PACKAGE_TABLES.name   # the refrigerants' property tables, as data
        tables.mkdir(exist_ok=True)
        for refrigerant in refrigerants.bundled():
            refrigerants.save(refrigerants.table(refrigerant), tables)
        models = Path(tmp) / "models"   # the parameter sets only, not the test references
        models.mkdir()
        for toml in models_dir().glob("*.toml"):
            shutil.copy2(toml, models)
        FmuBuilder.build_FMU(SLAVES / script, dest=raw, project_files=[*packages, models],
                             canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                             needsExecutionTool=True, canHandleVariableCommunicationStepSize=True)
        with zipfile.ZipFile(raw) as zin, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zout:
            guid = ET.fromstring(zin.read("modelDescription.xml")).get("guid")
            binaries = {platform: build_native_binaries(guid, tmp, platform) for platform in targets}
            for item in zin.infolist():
                if item.filename.startswith("binaries/"):   # pythonfmu's binaries: replaced by ours
                    continue
                data = zin.read(item.filename)
                if item.filename == "modelDescription.xml":
                    data = model_description.complete(data, variables())
                _put(zout, item.filename, data)
                if item.filename.startswith("resources/") and item.filename.endswith(".py"):
                    _put(zout, *_bytecode(item.filename, data, tmp))
            for platform, (entry, core) in binaries.items():
                _put(zout, f"binaries/{platform}/{name}{SUFFIX[platform]}", entry)
                _put(zout, f"binaries/{platform}/{core.name}", core)
                if self_contained:
                    for source, arcname in carried_runtime(platform):
                        _put(zout, arcname, source)
    return target


def build_system(dest: str | Path, self_contained: bool = False) -> tuple[dict[str, Path], Path]:
    """Pack models/compressor_system.ssd and the three FMUs into compressor_system.ssp."""
    dest = Path(dest)
    targets = platforms()
    fmus = {name: build_one(name, dest, targets, self_contained) for name in FMUS}
    target = dest / f"{SYSTEM}.ssp"
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as z:
        _put(z, "SystemStructure.ssd", models_dir() / f"{SYSTEM}.ssd")
        for name, path in fmus.items():
            _put(z, f"resources/{name}.fmu", path)
    return fmus, target


def main(argv: Sequence[str] | None = None, default_dest: str | Path = ".") -> None:
    """The command line of build_fmu.py: build the FMUs and the SSP into --dest."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dest", default=str(default_dest), help=f"folder for the FMUs and the SSP (default: {default_dest})")
    parser.add_argument("--self-contained", action="store_true",
                        help="carry a Python runtime with numpy in each FMU for each platform (no Python needed on the target)")
    args = parser.parse_args(argv)
    fmus, ssp = build_system(args.dest, args.self_contained)
    for path in (*fmus.values(), ssp):
        print(path)
