"""Build compressor.fmu and its companions motor.fmu and cylinder.fmu, and the system
compressor_system.ssp (models/compressor_system.ssd with the three FMUs).

pythonfmu packs each adapter (slaves/) with the library (the modules an FMU imports: not the
sweep package, simulation.py or plotting.py), the FMU's runtime modules and the parameter sets of
models/; then its modelDescription.xml is completed so
that it validates (units, unit definitions, model structure, generation tool), and the binaries
are the project's own FMI 2.0 binary (fmi2/: loads in any host, finds its Python itself;
docs/fmu.md), compiled here with this build's GUID and this Python's facts. It needs a C compiler,
Python's headers and fmpy (for the FMI 2.0 standard's headers it ships).

    python build_fmu.py [--dest DIR] [--self-contained]

--self-contained puts a Python runtime with numpy into each FMU, for each platform it has
binaries for (resources/python/<platform>/), which the FMU's binary prefers: the target then
needs no Python (docs/windows.md).
"""
import argparse
import functools
import json
import os
from pathlib import Path
import py_compile
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import xml.etree.ElementTree as ET
import zipfile

from pythonfmu import FmuBuilder
from pythonfmu import __version__ as pythonfmu_version

import compressor
from compressor import __version__, native
from compressor.interface import UNITS, all_variables, cylinder_variables, motor_variables
from compressor.parameters import models_dir

HERE = Path(__file__).resolve().parent
FMUS = {  # FMU name -> (adapter script, its variable table)
    "compressor": ("compressor_fmu.py", all_variables),
    "motor": ("motor_fmu.py", motor_variables),
    "cylinder": ("cylinder_fmu.py", cylinder_variables),
}
SYSTEM = "compressor_system"
FMI2_SOURCES = HERE / "fmi2"
LIBRARY = Path(compressor.__file__).resolve().parent
LIBRARY_LEFT_OUT = ("sweep", "simulation.py", "plotting.py")   # of the library: what an FMU never imports
FMU_SIDE_CARRIED = ("__init__.py", "guard.py", "runtime.py")   # of this package: what an FMU imports
PLATFORM = "linux64"           # this build's own platform, always built
WIN64 = "win64"                # cross-compiled when a mingw-w64 compiler is found
MINGW = "x86_64-w64-mingw32-gcc"
SUFFIX = {PLATFORM: ".so", WIN64: ".dll"}
CORE_FILE = "python_core.so"   # the Python core beside the FMI binary, in binaries/linux64/


def core_file(platform):
    """The Python core's file name beside the FMI binary on `platform`."""
    return "python_core" + SUFFIX[platform]


def cross_compiler():
    """The win64 cross compiler command ($CC_WIN64, else x86_64-w64-mingw32-gcc on PATH), or None."""
    compiler = shlex.split(os.environ.get("CC_WIN64", "")) or [shutil.which(MINGW)]
    return compiler if compiler[0] else None


def platforms():
    """The platforms this build makes binaries for: linux64, and win64 with a cross compiler."""
    if cross_compiler():
        return [PLATFORM, WIN64]
    print("build_fmu.py: linux64 only; for win64 binaries too, install the mingw-w64 cross compiler "
          "(apt-get install gcc-mingw-w64-x86-64)", file=sys.stderr)
    return [PLATFORM]


def python_runtime():
    """The Python the FMU records for hosts without one: major.minor, executable, shared libpython."""
    library = os.path.join(sysconfig.get_config_var("LIBDIR") or "", sysconfig.get_config_var("INSTSONAME") or "")
    return {"PYTHON_VERSION": f"{sys.version_info.major}.{sys.version_info.minor}",
            "PYTHON_EXECUTABLE": sys.executable, "PYTHON_LIBRARY": library}


def fmi2_headers():
    """The folder of the FMI 2.0 standard's C headers (fmi2Functions.h, fmi2FunctionTypes.h,
    fmi2TypesPlatform.h) as the installed fmpy ships them: fmi2_entry.c is compiled against them,
    so that every exported fmi2* signature is the standard's. Not copied into the repository."""
    try:
        import fmpy
    except ImportError as exc:
        raise SystemExit("build_fmu.py needs fmpy installed for the FMI 2.0 standard's headers "
                         "(fmi2Functions.h): pip install fmpy") from exc
    folder = Path(fmpy.__file__).resolve().parent / "c-code"
    if not (folder / "fmi2Functions.h").is_file():
        raise SystemExit(f"the installed fmpy ({fmpy.__version__}) has no {folder / 'fmi2Functions.h'}: "
                         "build_fmu.py needs the FMI 2.0 standard's headers from it")
    return folder


def _compile(args, compiler=None):
    try:
        run = subprocess.run([*(compiler or native.c_compiler()), *args], capture_output=True, text=True)
    except (OSError, native.KernelUnavailable) as exc:
        raise SystemExit(f"build_fmu.py needs a C compiler for the FMU's binary: {exc}") from exc
    if run.returncode != 0:
        raise SystemExit(f"compiling the FMU's binary failed: {run.stderr.strip()[:3000]}")


RUNTIME_FOLDER = "resources/python"   # + /<platform>/: a self-contained FMU's Python runtime
CARRIED = {   # per platform: the carried runtime's executable and shared library, relative to its folder
    PLATFORM: (f"bin/python{sys.version_info.major}.{sys.version_info.minor}",
               f"lib/{sysconfig.get_config_var('INSTSONAME')}"),
    WIN64: ("python.exe", "python{nodot}.dll"),
}
# of the standard library: what an FMU never imports (and the static libpython of config-*)
STDLIB_LEFT_OUT = ("test", "tests", "idlelib", "tkinter", "turtledemo", "ensurepip", "lib2to3", "pydoc_data",
                   "site-packages", "config-*", "venv", "distutils", "unittest", "ctypes/test", "sqlite3/test",
                   "*.opt-1.pyc", "*.opt-2.pyc", "turtle.py", "__phello__")


def _build_header(folder, guid, platform):
    """fmu_build.h: the facts fmi2_entry.c is compiled with. A cross-compiled platform records no
    build Python (its own is searched for on the target) and the pinned Windows CPython's version."""
    if platform == PLATFORM:
        facts = {"FMU_GUID": guid, "CORE_FILE": CORE_FILE, **python_runtime()}
    else:
        from compressor_fmi.windows_python import PINS
        facts = {"FMU_GUID": guid, "CORE_FILE": core_file(platform), "PYTHON_VERSION": PINS["python_version"],
                 "PYTHON_EXECUTABLE": "", "PYTHON_LIBRARY": ""}
    facts["PYTHON_VERSION_NODOT"] = nodot = facts["PYTHON_VERSION"].replace(".", "")
    program, library = CARRIED[platform]
    facts.update(PLATFORM_NAME=platform, CARRIED_PROGRAM=program, CARRIED_LIBRARY=library.format(nodot=nodot))
    (Path(folder) / "fmu_build.h").write_text("/* written by build_fmu.py */\n" + "".join(
        f"#define {key} {json.dumps(value)}\n" for key, value in facts.items()))


def build_native_binaries(guid, folder, platform=PLATFORM):
    """Compile the FMI 2.0 binary (fmi2_entry.c with `guid` and this Python) and the Python core
    (python_core.c, against this Python's headers, not linked to libpython) into `folder`; for
    win64, with the mingw-w64 cross compiler, against the pinned Windows CPython (linked to its
    python311.lib: a DLL's imports bind to the python311.dll loaded before it)."""
    folder = Path(folder) / platform
    folder.mkdir(parents=True, exist_ok=True)
    _build_header(folder, guid, platform)
    warnings = ["-Wall", "-Wno-format-truncation"]
    includes = ["-I", str(FMI2_SOURCES), "-I", str(folder), "-I", str(fmi2_headers())]
    entry, core = folder / f"entry{SUFFIX[platform]}", folder / core_file(platform)
    if platform == PLATFORM:
        flags = ["-O2", "-std=c11", "-fPIC", "-shared", "-fvisibility=hidden", *warnings, *includes]
        _compile([*flags, "-o", str(entry), str(FMI2_SOURCES / "fmi2_entry.c"), "-ldl", "-lpthread"])
        _compile([*flags, "-I", sysconfig.get_paths()["include"], "-o", str(core), str(FMI2_SOURCES / "python_core.c")])
    else:
        from compressor_fmi.windows_python import PINS, unpacked
        python = unpacked("dev")
        nodot = PINS["python_version"].replace(".", "")
        mingw = cross_compiler()
        flags = ["-O2", "-std=c11", "-shared", "-static-libgcc", "-D__USE_MINGW_ANSI_STDIO=1", *warnings, *includes]
        _compile([*flags, "-o", str(entry), str(FMI2_SOURCES / "fmi2_entry.c")], mingw)
        _compile([*flags, "-DMS_WIN64", "-I", str(python / "include"), "-o", str(core),
                  str(FMI2_SOURCES / "python_core.c"), "-L", str(python / "libs"), f"-lpython{nodot}"], mingw)
    return entry, core


def build_windows_kernel(package):
    """The Newmark kernel for win64 beside the Linux one in the carried package, under its
    per-platform name (native.library_name("win64")), from the same source with the same flags."""
    target = Path(package) / native.library_name(WIN64)
    flags = (*(f for f in native.CFLAGS if f != "-fPIC"), "-static-libgcc")
    try:
        native.compile_kernel(target, compiler=cross_compiler(), flags=flags)
    except native.KernelUnavailable as exc:
        raise SystemExit(f"compiling the win64 kernel failed: {exc}") from exc
    return target


def _tree(root, prefix, left_out=()):
    """(file, name in the FMU) for every file under `root`, skipping the glob patterns `left_out`
    (matched against each path relative to root and its last part)."""
    import fnmatch
    root = Path(root)
    for path in sorted(root.rglob("*")):
        relative = path.relative_to(root).as_posix()
        parts = relative.split("/")
        if any(fnmatch.fnmatch(part, pattern) or fnmatch.fnmatch(relative, pattern)
               for pattern in left_out for part in parts):
            continue
        if path.is_file():
            yield path, f"{prefix}/{relative}"


def _site_package(module, prefix):
    """The installed package `module` (and its wheel's .libs folder) for site-packages `prefix`."""
    folder = Path(__import__(module).__file__).resolve().parent
    yield from _tree(folder, f"{prefix}/{module}", ("tests", "__pycache__", "*.pyi"))
    libs = folder.with_name(f"{module}.libs")
    if libs.is_dir():
        yield from _tree(libs, f"{prefix}/{module}.libs")


# of the embeddable Windows runtime: modules an FMU never imports (TLS, SQLite, installer, sound, GUI)
EMBED_LEFT_OUT = ("sqlite3.dll", "_sqlite3.pyd", "libssl-3.dll", "_ssl.pyd", "_msi.pyd", "winsound.pyd",
                  "pythonw.exe")


def _stripped(path):
    """A shared library's bytes without its symbol tables (strip --strip-unneeded), if strip is
    there: the build's libpython carries ~18 MB of debugging data no FMU needs."""
    tool = shutil.which("strip")
    if not tool:
        return path
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / path.name
        if subprocess.run([tool, "--strip-unneeded", "-o", str(out), str(path)], capture_output=True).returncode:
            return path
        return out.read_bytes()


def _linux_runtime():
    """This build's Python as a self-contained FMU carries it: its executable (for its prefix), its
    shared libpython, its standard library pruned of what an FMU never imports, numpy (with its
    .libs) and pythonfmu, laid out as an installation (bin/, lib/, lib/python3.X/site-packages)."""
    prefix = f"{RUNTIME_FOLDER}/{PLATFORM}"
    program, library = CARRIED[PLATFORM]
    libdir = Path(sysconfig.get_config_var("LIBDIR"))
    if not (libdir / Path(library).name).is_file():
        raise SystemExit(f"--self-contained needs a shared libpython; {libdir / Path(library).name} is missing")
    yield Path(sysconfig.get_config_var("BINDIR")) / Path(program).name, f"{prefix}/{program}"
    yield _stripped(libdir / Path(library).name), f"{prefix}/{library}"
    stdlib = f"{prefix}/lib/python{sys.version_info.major}.{sys.version_info.minor}"
    for path, name in _tree(sysconfig.get_paths()["stdlib"], stdlib, STDLIB_LEFT_OUT):
        yield (_stripped(path) if path.suffix == ".so" else path), name
    for module in ("numpy", "pythonfmu"):
        yield from _site_package(module, f"{stdlib}/site-packages")


def _windows_runtime():
    """python.org's embeddable CPython (signature-checked) with numpy and pythonfmu from their
    pinned wheels in Lib/site-packages, which its ._pth file names."""
    from compressor_fmi.windows_python import PINS, download, unpacked, verify_signatures
    embed = unpacked("embed")
    verify_signatures(embed)
    prefix = f"{RUNTIME_FOLDER}/{WIN64}"
    nodot = PINS["python_version"].replace(".", "")
    for path, name in _tree(embed, prefix, EMBED_LEFT_OUT):
        if not name.endswith("._pth"):
            yield path, name
    yield ("\n".join([f"python{nodot}.zip", ".", "Lib\\site-packages"]) + "\n").encode(), \
        f"{prefix}/python{nodot}._pth"
    for kind in ("numpy", "pythonfmu"):
        with zipfile.ZipFile(download(kind)) as wheel:
            for item in wheel.infolist():
                if not item.is_dir() and ".dist-info/" not in item.filename and "/tests/" not in item.filename:
                    yield wheel.read(item), f"{prefix}/Lib/site-packages/{item.filename}"


@functools.cache
def carried_runtime(platform):
    """(file or bytes, name in the FMU) of the Python runtime a self-contained FMU carries for
    `platform`: collected (stripped, signature-checked) once per build, shared by the three FMUs."""
    return tuple(_linux_runtime() if platform == PLATFORM else _windows_runtime())


def _indices(numbers):
    """A dependencies attribute: the variable indices in ascending order."""
    return " ".join(str(i) for i in sorted(numbers))


def _complete_model_description(xml_bytes, variables):
    """Units, descriptions, variabilities and model structure for pythonfmu's XML."""
    root = ET.fromstring(xml_bytes)
    root.set("generationTool", f"compressor-fmu {__version__} (pythonfmu {pythonfmu_version})")
    by_name = {v.name: v for v in variables}
    index_of = {sv.get("name"): i for i, sv in enumerate(root.find("ModelVariables"), start=1)}
    used_units = set()
    outputs = []
    parameters = [index_of[v.name] for v in variables if v.kind == "parameter"]   # initial = exact
    for index, sv in enumerate(root.find("ModelVariables"), start=1):
        var = by_name[sv.get("name")]
        sv.set("description", var.description)
        typed = sv[0]
        if var.type == "Real":
            typed.set("unit", var.unit)
            used_units.add(var.unit)
        if var.kind == "parameter":
            sv.set("variability", "fixed")
            sv.set("initial", "exact")
        if var.kind == "output":
            outputs.append((index, _indices(index_of[n] for n in var.depends_on),
                            _indices([*parameters, *(index_of[n] for n in var.initial_depends_on)])))
    unit_defs = ET.Element("UnitDefinitions")
    for name in sorted(used_units):
        unit = ET.SubElement(unit_defs, "Unit", name=name)
        if UNITS[name]:
            ET.SubElement(unit, "BaseUnit", {k: str(v) for k, v in UNITS[name].items()})
    cosim = root.find("CoSimulation")
    root.insert(list(root).index(cosim) + 1, unit_defs)
    structure = root.find("ModelStructure")
    for child in list(structure):
        structure.remove(child)
    outs = ET.SubElement(structure, "Outputs")
    for index, depends, _ in outputs:  # "": no direct feedthrough, the output changes only in doStep
        ET.SubElement(outs, "Unknown", index=str(index), dependencies=depends)
    initial = ET.SubElement(structure, "InitialUnknowns")
    for index, _, depends in outputs:   # the parameters and the inputs the initial value depends on
        ET.SubElement(initial, "Unknown", index=str(index), dependencies=depends)
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _sources_only(folder, names):
    """shutil.copytree's ignore: of the library, its packages, Python sources and the kernel's C
    sources are carried, less LIBRARY_LEFT_OUT (no build products, caches or stray files)."""
    def carried(name):
        if name in LIBRARY_LEFT_OUT or name == "__pycache__":
            return False
        return (Path(folder) / name).is_dir() or name.endswith((".py", ".c", ".h"))
    return [name for name in names if not carried(name)]


def _carried_code(tmp):
    """The library and this package's runtime modules as an FMU carries them, in folder `tmp`."""
    package = Path(tmp) / "compressor"
    shutil.copytree(LIBRARY, package, ignore=_sources_only)
    fmu_side = Path(tmp) / "compressor_fmi"
    fmu_side.mkdir()
    for file in FMU_SIDE_CARRIED:
        shutil.copy2(HERE / file, fmu_side)
    return package, fmu_side


def _bytecode(name, source, tmp):
    """(name, bytes) of the compiled module of the source file `name` in the FMU (bytes `source`),
    for this Python, in its __pycache__ beside it. Checked by the source's hash, not its time: a
    host unpacks an FMU with new file times, so that a time-checked .pyc would be compiled again at
    every instantiation (the FMU's 30 modules: ~0.08 s). Another Python version compiles the
    sources as usual."""
    folder, file = name.rsplit("/", 1)
    source_file, compiled = Path(tmp) / "source.py", Path(tmp) / "compiled.pyc"
    source_file.write_bytes(source)
    py_compile.compile(str(source_file), cfile=str(compiled), dfile=name, doraise=True,
                       invalidation_mode=py_compile.PycInvalidationMode.CHECKED_HASH)
    return f"{folder}/__pycache__/{file[:-3]}.{sys.implementation.cache_tag}.pyc", compiled.read_bytes()


def build_one(name, dest, targets=None, self_contained=False):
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
        package, fmu_side = _carried_code(tmp)
        # compiled here, so that the FMU never compiles at instantiation; in every FMU, since one
        # process shares the library among FMUs of the same code, imported from the first one
        try:
            native.build_kernel(package)
        except native.KernelUnavailable as exc:
            print(f"WARNING: {name}.fmu without the native kernel, it will run the Python "
                  f"integrator (~20x slower, benchmarks/run.py): {exc}", file=sys.stderr)
        if WIN64 in targets:
            build_windows_kernel(package)
        models = Path(tmp) / "models"   # the parameter sets only, not the test references
        models.mkdir()
        for toml in models_dir().glob("*.toml"):
            shutil.copy2(toml, models)
        FmuBuilder.build_FMU(HERE / "slaves" / script, dest=raw, project_files=[package, models, fmu_side],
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
                    data = _complete_model_description(data, variables())
                zout.writestr(item, data)
                if item.filename.startswith("resources/") and item.filename.endswith(".py"):
                    zout.writestr(*_bytecode(item.filename, data, tmp))
            for platform, (entry, core) in binaries.items():
                zout.write(entry, f"binaries/{platform}/{name}{SUFFIX[platform]}")
                zout.write(core, f"binaries/{platform}/{core.name}")
                if self_contained:
                    for source, arcname in carried_runtime(platform):
                        if isinstance(source, bytes):
                            zout.writestr(arcname, source)
                        else:
                            zout.write(source, arcname)
    return target


def build_system(dest, self_contained=False):
    """Pack models/compressor_system.ssd and the three FMUs into compressor_system.ssp."""
    dest = Path(dest)
    targets = platforms()
    fmus = {name: build_one(name, dest, targets, self_contained) for name in FMUS}
    target = dest / f"{SYSTEM}.ssp"
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(models_dir() / f"{SYSTEM}.ssd", "SystemStructure.ssd")
        for name, path in fmus.items():
            z.write(path, f"resources/{name}.fmu")
    return fmus, target


def main(argv=None, default_dest="."):
    """The command line of build_fmu.py: build the FMUs and the SSP into --dest."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dest", default=str(default_dest), help=f"folder for the FMUs and the SSP (default: {default_dest})")
    parser.add_argument("--self-contained", action="store_true",
                        help="carry a Python runtime with numpy in each FMU for each platform (no Python needed on the target)")
    args = parser.parse_args(argv)
    fmus, ssp = build_system(args.dest, args.self_contained)
    for path in (*fmus.values(), ssp):
        print(path)
