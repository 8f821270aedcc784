"""Completing pythonfmu's modelDescription.xml from an FMU's variable table (compressor.interface):
units with their definitions in SI base units, descriptions, variabilities and the model
structure, so that the FMU validates (fmpy validate, the FMI Compliance Checker)."""
from __future__ import annotations

from collections.abc import Iterable, Sequence
import xml.etree.ElementTree as ET

from pythonfmu import __version__ as pythonfmu_version

from compressor import __version__
from compressor.interface import UNITS, Variable


def _indices(numbers: Iterable[int]) -> str:
    """A dependencies attribute: the variable indices in ascending order."""
    return " ".join(str(i) for i in sorted(numbers))


def complete(xml_bytes: bytes, variables: Sequence[Variable]) -> bytes:
    """pythonfmu's modelDescription.xml with the units, descriptions, variabilities and model
    structure of `variables` (every variable of the FMU)."""
    root = ET.fromstring(xml_bytes)
    root.set("generationTool", f"compressor-fmu {__version__} (pythonfmu {pythonfmu_version})")
    by_name = {v.name: v for v in variables}
    index_of = {sv.get("name"): i for i, sv in enumerate(root.find("ModelVariables"), start=1)}
    used_units = set()
    outputs = []
    parameters = [index_of[v.name] for v in variables if v.kind == "parameter"]   # initial = exact
    types = {}
    for index, sv in enumerate(root.find("ModelVariables"), start=1):
        var = by_name[sv.get("name")]
        sv.set("description", var.description)
        typed = sv[0]
        if var.type == "Enumeration":   # pythonfmu's Integer, declared as the Enumeration it is
            typed.tag = "Enumeration"
            typed.set("declaredType", var.declared_type)
            types[var.declared_type] = var.typed_items()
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
    if types:   # after the units (the FMI 2.0 schema's order)
        type_defs = ET.Element("TypeDefinitions")
        for name, items in types.items():
            enumeration = ET.SubElement(ET.SubElement(type_defs, "SimpleType", name=name), "Enumeration")
            for value, (item, text) in enumerate(items):
                ET.SubElement(enumeration, "Item", name=item, value=str(value), description=text)
        root.insert(list(root).index(unit_defs) + 1, type_defs)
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
