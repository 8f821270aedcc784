"""The FMUs' public interface: every variable with its type, unit and description (SI).

Made from compressor.declarations (the inputs, the parameters with an FMU name or a companion FMU,
the outputs); used by the FMU adapters (to register variables) and by the build (to write units,
unit definitions and the model structure into modelDescription.xml). Names here are public: keep
them.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from os import PathLike

from . import films
from .declarations import BEARINGS, CHOICE_TEXT, INPUTS, OUTPUTS, PARAMETERS, SIDE, Parameter, parameter
from .parameters import Parameters, choices_of, load_parameters
from .system import default_inputs

# cylinder.fmu's inputs and outputs besides the piston's motion and the gas pressure: compressor.fmu's of the gas
CYLINDER_INPUTS = ("suction_pressure", "discharge_pressure", "suction_temperature")
CYLINDER_OUTPUTS = ("suction_mass_flow", "discharge_mass_flow", "leak_mass_flow", "cylinder_temperature",
                    "suction_valve_lift", "discharge_valve_lift")

# the text keys an FMU sets as an Enumeration (an Integer on the wire), with the Enumeration type's name:
# the choices of the films registry, of the cylinder's gas, refrigerant and valves
ENUMERATED = {"bearings.model": "BearingModel", "bearings.region": "FilmRegion", "gas.model": "GasModel",
              "gas.refrigerant": "Refrigerant", "valves.model": "Valves"}


@dataclass(frozen=True)
class Variable:
    """One FMU variable: name, kind ('input' | 'parameter' | 'output'), type ('Real' | 'Boolean' |
    'String' | 'Enumeration'), unit (Real only), description, start value (an Enumeration's: the
    value of its item), for parameters the parameter-set key it stands for (and the keys it also
    sets), for outputs the inputs it depends on directly in step mode (feedthrough), and the inputs
    its value after initialisation depends on (besides every parameter); an Enumeration's type
    name and items (name, description), valued 1, 2, ... in their order, after the item FROM_SET
    valued 0, its start value: the parameter set's own choice (so that a host choosing an item
    explicitly is told from one echoing the start values). It travels as an Integer, which every host
    sets before instantiation (OMSimulator, for one, applies no String start value then)."""

    name: str
    kind: str
    type: str
    unit: str
    description: str
    start: object = None
    key: str = ""
    depends_on: tuple = ()
    initial_depends_on: tuple = ()
    also: tuple = ()   # further parameter-set keys a parameter sets to its value (both bearings)
    declared_type: str = ""
    items: tuple = ()

    def item_name(self, value: int) -> str | None:
        """The item an Enumeration's value stands for, None for FROM_SET (the parameter set's own);
        ValueError naming the items otherwise."""
        if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= len(self.items):
            return self.items[value - 1][0] if value else None
        raise ValueError(f"{value!r} is not one of " + ", ".join(f"{k} ({name})" for k, (name, _) in
                                                                 enumerate(self.typed_items())))

    def item_value(self, name: str) -> int:
        """An Enumeration's value of item `name` (what a host sets: `start_values={"bearing_model":
        variable.item_value("finite")}`); FROM_SET's is 0."""
        return [item for item, _ in self.typed_items()].index(name)

    def typed_items(self) -> tuple[tuple[str, str], ...]:
        """An Enumeration's items as its type declares them, valued 0, 1, 2, ...: FROM_SET first."""
        return (FROM_SET, *self.items)


# the first item of every Enumeration parameter, valued 0 and its start value
FROM_SET = ("from_set", "the parameter set's own choice")


def inputs(base: Parameters) -> tuple[Variable, ...]:
    """compressor.fmu's real inputs; start values: the `Parameters` base's own inputs (the mean
    torque its gas cycle needs, its suction pressure, its preload)."""
    own = vars(default_inputs(base))
    return tuple(Variable(i.name, "input", "Real", i.unit, i.description, own[i.name]) for i in INPUTS if i.kind == "real")


def _and(items) -> str:
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _choices(key: str) -> tuple[str, str, tuple[tuple[str, str], ...]]:
    """(its Enumeration type's name, description, items) of an ENUMERATED key: the film theories and
    regions from the films registry as it is now, the others from their declarations (CHOICE_TEXT)."""
    if key == "bearings.model":
        items = tuple((t.name, t.description or t.name) for t in (films.get(n) for n in films.names()))
        what = "Fluid-film theory"
    elif key == "bearings.region":
        theories = [films.get(n) for n in films.names()]
        items = tuple((r, f"{films.REGION_TEXT[r]}; {_and(t.name for t in theories if r in t.regions)}")
                      for r in films.regions())
        what = "Cavitation condition"
    else:
        declared = parameter(key)
        names = declared.rule if declared.rule is not None else choices_of(key)
        items = tuple((name, CHOICE_TEXT[key][name]) for name in names)
        what = declared.description
    listed = ", ".join(f"{k} {name} ({text})" for k, (name, text) in enumerate((FROM_SET, *items)))
    return ENUMERATED[key], f"{what}: {listed}", items


def _fmu_parameters(declared: Parameter, base: Parameters) -> list[Variable]:
    """compressor.fmu's parameters of one declared key: one for a key, one per bearing for a
    per-bearing key whose FMU name holds SIDE, one for both bearings otherwise."""
    if declared.key in ENUMERATED:
        type_name, text, items = _choices(declared.key)
        variable = Variable(declared.fmu, "parameter", "Enumeration", "", text, declared_type=type_name, items=items,
                            key=declared.key)
        return [replace(variable, start=variable.item_value(FROM_SET[0]))]
    vtype = "String" if declared.dimension == "text" else "Real"
    text = declared.description
    if SIDE in declared.fmu:
        return [Variable(declared.fmu.format(side=side), "parameter", vtype, declared.unit,
                         f"{text} of the {side} bearing", base.values[key], key)
                for side, key in zip(BEARINGS, declared.keys())]
    first, *others = declared.keys()
    if others:
        text += " (both bearings)"
    return [Variable(declared.fmu, "parameter", vtype, declared.unit if vtype == "Real" else "", text,
                     base.values[first], first, also=tuple(others))]


def parameters(base: Parameters) -> tuple[Variable, ...]:
    """compressor.fmu's parameters with start values from the table1 `Parameters` base."""
    found = [
        Variable("parameter_set", "parameter", "String", "",
                 "Bundled models/ parameter set (e.g. table1), or the path of a .toml parameter file; "
                 "the other parameters modify it", "table1"),
        *(Variable(i.name, "parameter", "Boolean", "", i.description, False) for i in INPUTS if i.kind == "switch"),
    ]
    for declared in PARAMETERS:
        if declared.fmu:
            found += _fmu_parameters(declared, base)
    return tuple(found)


def choice(name: str, item: str) -> int:
    """The value a host sets for item `item` of compressor.fmu's Enumeration parameter `name`:
    choice("bearing_model", "finite") (3); ValueError naming the items for another."""
    variable = next(v for v in parameters(load_parameters("table1")) if v.name == name and v.type == "Enumeration")
    if item not in (names := [n for n, _ in variable.items]):
        raise ValueError(f"{name}: no item {item!r} (it has {names})")
    return variable.item_value(item)


def outputs() -> tuple[Variable, ...]:
    """compressor.fmu's outputs, in declarations.OUTPUT_NAMES order."""
    return tuple(Variable(o.name, "output", "Real", o.unit, o.description,
                          initial_depends_on=o.declaration.initial_depends_on) for o in OUTPUTS)


def all_variables(models: str | PathLike | None = None) -> tuple[Variable, ...]:
    """Every compressor.fmu variable; start values from table1 in `models` (default: bundled)."""
    base = load_parameters("table1", models=models)
    return inputs(base) + parameters(base) + outputs()


# Unit definitions: name -> SI base-unit exponents
UNITS = {
    "m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1},
    "N": {"kg": 1, "m": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2},
    "Pa": {"kg": 1, "m": -1, "s": -2}, "Pa.s": {"kg": 1, "m": -1, "s": -1},
    "s": {"s": 1}, "kg": {"kg": 1}, "kg.m": {"kg": 1, "m": 1}, "1": {}, "J": {"kg": 1, "m": 2, "s": -2},
    "K": {"K": 1}, "kg/s": {"kg": 1, "s": -1}, "J/kg": {"m": 2, "s": -2}, "W": {"kg": 1, "m": 2, "s": -3},
    "J/(kg.K)": {"m": 2, "s": -2, "K": -1},
}


def _companion_parameters(fmu: str, base: Parameters) -> tuple[Variable, ...]:
    """The parameters of companion FMU `fmu` (declarations: `companions`), start values from base: an
    ENUMERATED key as compressor.fmu has it."""
    found = []
    for p in PARAMETERS:
        if fmu in p.companions:
            found += (_fmu_parameters(p, base) if p.key in ENUMERATED else
                      [Variable(p.fmu or p.name, "parameter", "Real", p.unit, p.description, base.values[p.key], p.key)])
    return tuple(found)


def motor_variables(models: str | PathLike | None = None) -> tuple[Variable, ...]:
    """motor.fmu: the library's torque-speed curve of the single-phase induction motor (loads.py)."""
    base = load_parameters("table1", models=models)
    return (
        Variable("shaft_speed", "input", "Real", "rad/s", "Shaft speed", base.operation.initial_speed),
        *_companion_parameters("motor", base),
        Variable("torque", "output", "Real", "N.m", "Motor torque on the shaft at shaft_speed",
                 depends_on=("shaft_speed",), initial_depends_on=("shaft_speed",)),
    )


def cylinder_variables(models: str | PathLike | None = None) -> tuple[Variable, ...]:
    """cylinder.fmu: the library's cylinder, polytropic or real gas (compressor.fmu's names where they apply)."""
    base = load_parameters("table1", models=models)
    geometry, own = base.mechanism, vars(default_inputs(base))
    moved = ("piston_position", "piston_velocity")
    gas_inputs = tuple(i.name for i in INPUTS if i.name in CYLINDER_INPUTS)
    heat_input = ("crank_speed",)
    every_input = moved + gas_inputs + heat_input
    return (
        Variable("piston_position", "input", "Real", "m", "Piston (wrist-pin) position along X from the crank axis",
                 geometry.rod_length - geometry.crank_radius),
        Variable("piston_velocity", "input", "Real", "m/s", "Piston velocity along X (positive: toward the head)", 0.0),
        *(Variable(i.name, "input", "Real", i.unit, i.description, own[i.name]) for i in INPUTS if i.name in gas_inputs),
        Variable("crank_speed", "input", "Real", "rad/s",
                 "Crank speed: the mean piston speed of the real gas's heat transfer (Annand)", base.operation.initial_speed),
        *_companion_parameters("cylinder", base),
        Variable("gas_pressure", "output", "Real", "Pa", "Absolute cylinder pressure", depends_on=every_input,
                 initial_depends_on=every_input),
        *(Variable(o.name, "output", "Real", o.unit, o.description, depends_on=every_input,
                   initial_depends_on=every_input) for o in OUTPUTS if o.name in CYLINDER_OUTPUTS),
    )
