"""The FMU's public interface: every variable with its type, unit and description (SI).

Used by the FMU adapter (to register variables) and by build_fmu.py (to write units, unit
definitions and the model structure into modelDescription.xml). Names here are public: keep them.
"""
from dataclasses import dataclass

from . import films
from .loads import GasCycle
from .model import OUTPUT_NAMES
from .parameters import load_parameters


@dataclass(frozen=True)
class Variable:
    """One FMU variable: name, kind ('input' | 'parameter' | 'output'), type ('Real' | 'Boolean' | 'String'),
    unit (Real only), description, start value, for parameters the parameter-set key it stands for
    (and the keys it also sets),
    for outputs the inputs it depends on directly in step mode (feedthrough), and the inputs its
    value after initialisation depends on (besides every parameter)."""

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


def inputs(base):
    """The FMU inputs; start values from the table1 `Parameters` base: its preload, its suction
    pressure, and the mean torque its gas cycle needs (indicated work per revolution / 2 pi)."""
    mean_torque = GasCycle.from_parameters(base).mean_torque()
    return (
        Variable("crank_torque", "input", "Real", "N.m",
                 "Motor torque on the shaft; drives the crank when use_torque_input is true", mean_torque),
        Variable("gas_pressure", "input", "Real", "Pa",
                 "Absolute cylinder pressure on the piston; used when use_pressure_input is true",
                 base.gas.suction_pressure),
        Variable("preload_x", "input", "Real", "N", "Static preload on each journal along X", base.operation.preload_x),
        Variable("preload_y", "input", "Real", "N", "Static preload on each journal along Y", base.operation.preload_y),
    )


# FMU parameter -> parameter-set key; the start value is the bundled table1 value
_PARAMETER_KEYS = (
    ("bearing_model", "String", "", "bearings.model", None),   # description: _film_texts()
    ("film_region", "String", "", "bearings.region", None),
    ("upper_clearance", "Real", "m", "bearings.upper_clearance", "Radial clearance of the upper bearing"),
    ("lower_clearance", "Real", "m", "bearings.lower_clearance", "Radial clearance of the lower bearing"),
    ("oil_viscosity", "Real", "Pa.s", "bearings.viscosity", "Dynamic viscosity of the oil"),
    ("surface_roughness", "Real", "m", "bearings.upper_surface_roughness",
     "Combined rms roughness of journal and bore (both bearings): asperity contact below ~6 times it"),
    ("boundary_friction", "Real", "1", "bearings.upper_boundary_friction",
     "Boundary friction coefficient of the asperity contacts (both bearings)"),
    ("initial_speed", "Real", "rad/s", "operation.initial_speed",
     "Crank speed at the start time (0: at rest, the journals on their asperities)"),
    ("rod_length", "Real", "m", "mechanism.rod_length", "Connecting-rod length between pin centres"),
    ("piston_mass", "Real", "kg", "mechanism.piston_mass", "Piston mass with wrist pin"),
    ("rod_mass", "Real", "kg", "mechanism.rod_mass", "Connecting-rod mass"),
    ("crank_mass", "Real", "kg", "mechanism.crank_mass", "Crank mass (eccentric, web and counterweight)"),
    ("unbalance", "Real", "kg.m", "motor_rotor.unbalance", "Residual unbalance of the motor rotor (mass x eccentricity)"),
    ("suction_pressure", "Real", "Pa", "gas.suction_pressure", "Suction pressure of the internal gas cycle"),
    ("discharge_pressure", "Real", "Pa", "gas.discharge_pressure", "Discharge pressure of the internal gas cycle"),
    ("max_step", "Real", "s", "integrator.max_step", "Largest internal Newmark step"),
    ("error_tolerance", "Real", "1", "integrator.error_tolerance",
     "Local error bound of an internal step, relative to the clearance (0: steps set by max_step alone)"),
    ("piston_clearance", "Real", "m", "gas.piston_clearance",
     "Radial gap of the piston in its bore: the gas trapped between the valves leaks through it (0: no leak)"),
)


# FMU parameters that set both bearings: their lower-bearing keys
_ALSO = {"bearings.upper_surface_roughness": ("bearings.lower_surface_roughness",),
         "bearings.upper_boundary_friction": ("bearings.lower_boundary_friction",)}


def _choices(items):
    """'a', 'b' or 'c'."""
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


def _and(items):
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _film_texts():
    """Descriptions of bearing_model and film_region from the films registry as it is now."""
    theories = [films.get(n) for n in films.names()]
    model = "Fluid-film theory: " + _choices(f"'{t.name}' ({t.description})" if t.description else f"'{t.name}'"
                                             for t in theories)
    region = "Cavitation condition: " + _choices(
        f"'{r}' ({films.REGION_TEXT[r]}; {_and(t.name for t in theories if r in t.regions)})"
        for r in films.regions())
    return {"bearings.model": model, "bearings.region": region}


def parameters(base):
    """The FMU parameters with start values from the table1 `Parameters` base."""
    found = [
        Variable("parameter_set", "parameter", "String", "",
                 "Bundled models/ parameter set (e.g. table1), or the path of a .toml parameter file; "
                 "the other parameters modify it", "table1"),
        Variable("use_torque_input", "parameter", "Boolean", "",
                 "true: crank_torque drives the shaft; false: the internal motor torque-speed curve", False),
        Variable("use_pressure_input", "parameter", "Boolean", "",
                 "true: gas_pressure acts on the piston; false: the internal cylinder gas (valves, leak)", False),
    ]
    film_texts = _film_texts()
    for name, vtype, unit, key, text in _PARAMETER_KEYS:
        found.append(Variable(name, "parameter", vtype, unit, text or film_texts[key], base.values[key], key,
                              also=_ALSO.get(key, ())))
    return tuple(found)


_BEARING_TEXT = {
    "x": ("m", "journal centre X in the {b} bearing (orbit)"),
    "y": ("m", "journal centre Y in the {b} bearing (orbit)"),
    "eccentricity": ("1", "eccentricity ratio e/c of the {b} journal"),
    "force_x": ("N", "film force on the {b} journal along X"),
    "force_y": ("N", "film force on the {b} journal along Y"),
    "h_min": ("m", "minimum film thickness in the {b} bearing"),
    "p_max": ("Pa", "maximum film pressure in the {b} bearing"),
    "h_min_step": ("m", "smallest {b} film thickness over the last communication step"),
    "p_max_step": ("Pa", "largest {b} film pressure over the last communication step"),
    "friction_torque": ("N.m", "friction torque of the {b} film and asperities on the journal, against the rotation"),
    "contact_force": ("N", "asperity contact force on the {b} journal (magnitude)"),
    "contact_pressure_max": ("Pa", "largest nominal asperity contact pressure in the {b} bearing over the last "
                             "communication step"),
    "film_parameter": ("1", "smallest film parameter h_min/sigma of the {b} bearing over the last communication step"),
    "contact_friction_torque": ("N.m", "asperity friction torque on the {b} journal, against the rotation"),
    "contact_work": ("J", "asperity friction work in the {b} bearing since the start (wear indicator)"),
}
_OUTPUT_TEXT = {
    "crank_angle": ("rad", "Crank angle in [0, 2 pi), 0 at top dead centre, turning from X to Y"),
    "crank_angle_total": ("rad", "Crank angle, continuous (not wrapped)"),
    "crank_speed": ("rad/s", "Crank angular speed"),
    "piston_position": ("m", "Piston (wrist-pin) position along X from the crank axis"),
    "piston_velocity": ("m/s", "Piston velocity along X"),
    "rod_angle": ("rad", "Connecting-rod angle alpha"),
    "crank_center_x": ("m", "Lateral displacement of the crank centre along X"),
    "crank_center_y": ("m", "Lateral displacement of the crank centre along Y"),
    "crank_tilt_x": ("rad", "Tilt of the crank about X (beta)"),
    "crank_tilt_y": ("rad", "Tilt of the crank about Y (Gamma)"),
    "gas_force": ("N", "Net gas force on the piston along X (negative: toward the crank)"),
    "piston_side_force": ("N", "Cylinder-wall force on the piston along Y"),
    "crank_pin_force_x": ("N", "Force of the connecting rod on the crank pin along X"),
    "crank_pin_force_y": ("N", "Force of the connecting rod on the crank pin along Y"),
    "applied_torque": ("N.m", "Shaft torque in effect (input or motor curve)"),
    "cylinder_pressure": ("Pa", "Cylinder pressure in effect (input or gas cycle)"),
}


# The inputs each output's initial value depends on: the initial state puts the journals at their
# preload equilibrium (`CompressorSystem.initial_conditions`), crank angle and speed are parameters,
# and the initial accelerations and reactions solve the system with every input in use.
_ALL_INPUTS = ("crank_torque", "gas_pressure", "preload_x", "preload_y")
_INITIAL_INPUTS = {
    "crank_angle": (), "crank_angle_total": (), "crank_speed": (),
    "gas_force": ("gas_pressure",), "cylinder_pressure": ("gas_pressure",), "applied_torque": ("crank_torque",),
    "piston_side_force": _ALL_INPUTS, "crank_pin_force_x": _ALL_INPUTS, "crank_pin_force_y": _ALL_INPUTS,
    "upper_contact_work": (), "lower_contact_work": (),   # 0 at the start
}


def outputs():
    """The FMU outputs, in the model's OUTPUT_NAMES order."""
    found = []
    for name in OUTPUT_NAMES:
        if name in _OUTPUT_TEXT:
            unit, text = _OUTPUT_TEXT[name]
        else:
            bearing, _, what = name.partition("_")
            unit, text = _BEARING_TEXT[what]
            text = text.format(b=bearing)
            text = text[0].upper() + text[1:]
        found.append(Variable(name, "output", "Real", unit, text,
                              initial_depends_on=_INITIAL_INPUTS.get(name, ("preload_x", "preload_y"))))
    return tuple(found)


def all_variables(models=None):
    """Every compressor.fmu variable; start values from table1 in `models` (default: bundled)."""
    base = load_parameters("table1", models=models)
    return inputs(base) + parameters(base) + outputs()


# Unit definitions: name -> SI base-unit exponents
UNITS = {
    "m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1},
    "N": {"kg": 1, "m": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2},
    "Pa": {"kg": 1, "m": -1, "s": -2}, "Pa.s": {"kg": 1, "m": -1, "s": -1},
    "s": {"s": 1}, "kg": {"kg": 1}, "kg.m": {"kg": 1, "m": 1}, "1": {}, "J": {"kg": 1, "m": 2, "s": -2},
}


def _parameters_from(rows, base):
    """Parameters (name, unit, key, description) with start values from the `Parameters` base."""
    return tuple(Variable(name, "parameter", "Real", unit, text, base.values[key], key)
                 for name, unit, key, text in rows)


def motor_variables(models=None):
    """motor.fmu: the library's torque-speed curve of the single-phase induction motor (loads.py)."""
    base = load_parameters("table1", models=models)
    return (
        Variable("shaft_speed", "input", "Real", "rad/s", "Shaft speed", base.operation.initial_speed),
        *_parameters_from((
            ("synchronous_speed", "rad/s", "motor.synchronous_speed", "Synchronous speed (2 poles, grid frequency)"),
            ("breakdown_torque", "N.m", "motor.breakdown_torque", "Breakdown (pull-out) torque"),
            ("breakdown_slip", "1", "motor.breakdown_slip", "Slip at breakdown torque"),
            ("locked_rotor_torque", "N.m", "motor.locked_rotor_torque", "Torque at standstill, on the start winding"),
            ("start_breakdown_slip", "1", "motor.start_breakdown_slip", "Slip at the start winding's breakdown torque"),
            ("start_cutout_speed", "rad/s", "motor.start_cutout_speed",
             "Speed below which the start winding is in circuit (current relay)"),
        ), base),
        Variable("torque", "output", "Real", "N.m", "Motor torque on the shaft at shaft_speed",
                 depends_on=("shaft_speed",), initial_depends_on=("shaft_speed",)),
    )


def cylinder_variables(models=None):
    """cylinder.fmu: polytropic cylinder with ideal suction and discharge valves."""
    base = load_parameters("table1", models=models)
    geometry = base.mechanism
    return (
        Variable("piston_position", "input", "Real", "m", "Piston (wrist-pin) position along X from the crank axis",
                 geometry.rod_length - geometry.crank_radius),
        Variable("piston_velocity", "input", "Real", "m/s", "Piston velocity along X (positive: toward the head)", 0.0),
        *_parameters_from((
            ("suction_pressure", "Pa", "gas.suction_pressure", "Suction pressure (suction valve opens below it)"),
            ("discharge_pressure", "Pa", "gas.discharge_pressure", "Discharge pressure (discharge valve opens above it)"),
            ("polytropic_exponent", "1", "gas.polytropic_exponent", "Polytropic exponent of compression and re-expansion"),
            ("clearance_volume_ratio", "1", "gas.clearance_volume_ratio", "Dead volume over swept volume"),
            ("piston_clearance", "m", "gas.piston_clearance", "Radial gap of the piston in its bore (0: no leak)"),
            ("crank_radius", "m", "mechanism.crank_radius", "Crank radius (half stroke)"),
            ("rod_length", "m", "mechanism.rod_length", "Connecting-rod length (top dead centre at rc + l)"),
            ("piston_diameter", "m", "mechanism.piston_diameter", "Piston diameter"),
        ), base),
        Variable("gas_pressure", "output", "Real", "Pa", "Absolute cylinder pressure",
                 depends_on=("piston_position", "piston_velocity"),
                 initial_depends_on=("piston_position", "piston_velocity")),
    )
