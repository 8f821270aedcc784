"""Build compressor.fmu: pythonfmu packs the adapter, the library and models/; then the
modelDescription.xml is completed so that it validates (units, unit definitions, model structure,
generation tool), which pythonfmu's own XML does not.

    python build_fmu.py [--dest DIR]
"""
import argparse
from pathlib import Path
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT / "fmu_src"))

from pythonfmu import FmuBuilder  # noqa: E402
from pythonfmu import __version__ as pythonfmu_version  # noqa: E402

from compressor import __version__  # noqa: E402
from compressor.interface import UNITS, all_variables  # noqa: E402

FMU_NAME = "compressor.fmu"


def _complete_model_description(xml_bytes):
    """Units, descriptions, variabilities and model structure for pythonfmu's XML."""
    root = ET.fromstring(xml_bytes)
    root.set("generationTool", f"compressor-fmu {__version__} (pythonfmu {pythonfmu_version})")
    by_name = {v.name: v for v in all_variables()}
    used_units = set()
    outputs = []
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
            outputs.append(index)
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
    for index in outputs:  # no direct feedthrough: outputs change only through doStep
        ET.SubElement(outs, "Unknown", index=str(index), dependencies="")
    initial = ET.SubElement(structure, "InitialUnknowns")
    for index in outputs:
        ET.SubElement(initial, "Unknown", index=str(index))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def build(dest=ROOT):
    """Build compressor.fmu into `dest` and return its path."""
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    target = dest / FMU_NAME
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / FMU_NAME
        package = Path(tmp) / "compressor"
        shutil.copytree(ROOT / "fmu_src" / "compressor", package,
                        ignore=shutil.ignore_patterns("__pycache__"))
        FmuBuilder.build_FMU(ROOT / "fmu_src" / "compressor_fmu.py", dest=raw,
                             project_files=[package, ROOT / "models"],
                             canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                             needsExecutionTool=True, canHandleVariableCommunicationStepSize=True)
        with zipfile.ZipFile(raw) as zin, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zout:
            for item in zin.infolist():
                data = zin.read(item.filename)
                if item.filename == "modelDescription.xml":
                    data = _complete_model_description(data)
                zout.writestr(item, data)
    return target


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dest", default=str(ROOT), help="folder for compressor.fmu (default: repository root)")
    args = parser.parse_args(argv)
    print(build(args.dest))


if __name__ == "__main__":
    main()
