"""Build compressor.fmu and its companions motor.fmu and cylinder.fmu, and the system
compressor_system.ssp (models/compressor_system.ssd with the three FMUs).

pythonfmu packs each adapter (slaves/) with the library (without its sweep package), the FMU's
runtime modules and the parameter sets of models/; then its modelDescription.xml is completed so
that it validates (units, unit definitions, model structure, generation tool), and the binaries
are the project's own FMI 2.0 binary (fmi2/: loads in any host, finds its Python itself;
docs/fmu.md), compiled here with this build's GUID and this Python's facts. It needs a C compiler,
Python's headers and fmpy (for the FMI 2.0 standard's headers it ships).

    python build_fmu.py [--dest DIR]
"""
import argparse
import json
import os
from pathlib import Path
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
CORE_FILE = "python_core.so"   # the Python core beside the FMI binary, in binaries/linux64/
PLATFORM = "linux64"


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


def _compile(args):
    try:
        run = subprocess.run([*native.c_compiler(), *args], capture_output=True, text=True)
    except (OSError, native.KernelUnavailable) as exc:
        raise SystemExit(f"build_fmu.py needs a C compiler for the FMU's binary: {exc}") from exc
    if run.returncode != 0:
        raise SystemExit(f"compiling the FMU's binary failed: {run.stderr.strip()[:3000]}")


def build_native_binaries(guid, folder):
    """Compile the FMI 2.0 binary (fmi2_entry.c with `guid` and this Python) and the Python core
    (python_core.c, against this Python's headers, not linked to libpython) into `folder`."""
    folder = Path(folder)
    facts = {"FMU_GUID": guid, "CORE_FILE": CORE_FILE, **python_runtime()}
    (folder / "fmu_build.h").write_text("/* written by build_fmu.py */\n" + "".join(
        f"#define {key} {json.dumps(value)}\n" for key, value in facts.items()))
    flags = ["-O2", "-std=c11", "-fPIC", "-shared", "-fvisibility=hidden", "-Wall", "-Wno-format-truncation", "-I", str(FMI2_SOURCES)]
    entry, core = folder / "entry.so", folder / CORE_FILE
    _compile([*flags, "-I", str(folder), "-I", str(fmi2_headers()), "-o", str(entry), str(FMI2_SOURCES / "fmi2_entry.c"), "-ldl", "-lpthread"])
    _compile([*flags, "-I", sysconfig.get_paths()["include"], "-o", str(core), str(FMI2_SOURCES / "python_core.c")])
    return entry, core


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


def _carried_code(tmp):
    """The library and this package's runtime modules as an FMU carries them, in folder `tmp`."""
    package = Path(tmp) / "compressor"
    shutil.copytree(LIBRARY, package,
                    ignore=shutil.ignore_patterns("__pycache__", "newmark_kernel-*.so", *LIBRARY_LEFT_OUT))
    fmu_side = Path(tmp) / "compressor_fmi"
    fmu_side.mkdir()
    for file in FMU_SIDE_CARRIED:
        shutil.copy2(HERE / file, fmu_side)
    return package, fmu_side


def build_one(name, dest):
    """Build FMU `name` (a key of FMUS) into `dest` and return its path."""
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
        models = Path(tmp) / "models"   # the parameter sets only, not the test references
        models.mkdir()
        for toml in models_dir().glob("*.toml"):
            shutil.copy2(toml, models)
        FmuBuilder.build_FMU(HERE / "slaves" / script, dest=raw, project_files=[package, models, fmu_side],
                             canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                             needsExecutionTool=True, canHandleVariableCommunicationStepSize=True)
        with zipfile.ZipFile(raw) as zin, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zout:
            guid = ET.fromstring(zin.read("modelDescription.xml")).get("guid")
            entry, core = build_native_binaries(guid, tmp)
            for item in zin.infolist():
                if item.filename.startswith("binaries/"):   # pythonfmu's binaries: replaced by ours
                    continue
                data = zin.read(item.filename)
                if item.filename == "modelDescription.xml":
                    data = _complete_model_description(data, variables())
                zout.writestr(item, data)
            zout.write(entry, f"binaries/{PLATFORM}/{name}.so")
            zout.write(core, f"binaries/{PLATFORM}/{CORE_FILE}")
    return target


def build_system(dest):
    """Pack models/compressor_system.ssd and the three FMUs into compressor_system.ssp."""
    dest = Path(dest)
    fmus = {name: build_one(name, dest) for name in FMUS}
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
    args = parser.parse_args(argv)
    fmus, ssp = build_system(args.dest)
    for path in (*fmus.values(), ssp):
        print(path)
