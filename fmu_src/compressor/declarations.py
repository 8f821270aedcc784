"""Every field that crosses a boundary of the model, declared once: the parameter-set keys, the
model's inputs and outputs (the FMU's variables), the film values and the evaluation both engines
compute, the revolution summary and the state the model carries between steps.

Everything else is made from these tables: the parameter files' schema and checks of single
values (parameters.py), the FMU's variables (interface.py), the model's output order and its
getters (model.py), the kernel's records and its C header (kernel_contract.py: its configuration
takes the parameters marked `kernel`), the saved state's entries and the reference page
docs/variables.md (`python -m compressor.variables_page`). A record's names are its Python
attributes and its C members: one concept, one name.

This module is the bottom layer: it imports nothing of the model.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import chain
import math
from typing import Any, NamedTuple

BEARINGS = ("upper", "lower")        # the two journal bearings, in the order of every per-bearing field
SIDE = "{side}"                      # in a per-bearing parameter key: upper or lower
VALVES = ("suction", "discharge")    # the cylinder's two valves, in the order of every per-valve field
VALVE = "{valve}"                    # in a per-valve parameter key: suction or discharge
TEMPLATES = {SIDE: BEARINGS, VALVE: VALVES}   # a key's template -> what it stands for
BEARING = "{b}"                      # in a per-bearing output name: upper or lower
REQUIRED = None                      # a parameter without a default: every file must give it

# the SI unit of each dimension of units.py, as the FMU writes it
SI_UNITS = {"length": "m", "mass": "kg", "inertia": "kg.m2", "unbalance": "kg.m", "pressure": "Pa",
            "viscosity": "Pa.s", "density": "kg/m3", "angular_speed": "rad/s", "speed": "m/s", "force": "N",
            "torque": "N.m", "time": "s", "angle": "rad", "temperature": "K", "gas_constant": "J/(kg.K)",
            "1": "1", "int": "1"}


# ---------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class Parameter:
    """One key of a parameter set (models/*.toml).

    key : "section.name"; a per-bearing key holds SIDE ("bearings.{side}_clearance") and stands
        for one key per bearing, a per-valve key VALVE ("valves.{valve}_port_diameter") one per valve.
    dimension : a dimension of units.py (the file writes "number unit"), "1" (a plain number),
        "int" or "text".
    rule : the values the model is defined for: ">0", ">=0", "(0,1)", "[0,1)" or "any"; for text
        a tuple of the allowed strings, or None where a physics module checks the choice.
    plausible : (low, high) in SI, the range of the compressors this model is for: a value outside
        it is refused as implausible, naming the key (docs/variables.md lists the ranges).
    description : what it is, in a few words (the FMU's description where it is an FMU parameter).
    default : the value a file may leave out (REQUIRED: none).
    fmu : the compressor.fmu parameter that sets it: its name, or for a per-bearing key either a
        name with SIDE (one parameter per bearing) or without (one parameter for both bearings).
    companions : the companion FMUs ("motor", "cylinder") that have it as a parameter of its name (its
        compressor.fmu name where it has one).
    kernel : where the C kernel takes it from: "config" (its configuration, from the parameter
        set), "bearing" or "contact" (each bearing's block, from the `JournalBearing`'s or its
        `AsperityContact`'s attribute of the key's name); "" for a value the kernel does not read.
    needed_when : ("section.key", value): a key without a default that a file must give only where
        that key has that value; elsewhere it may be left out, and is then None (not in use).
    """

    key: str
    dimension: str
    rule: Any
    plausible: tuple[float, float] | None
    description: str
    default: Any = REQUIRED
    fmu: str = ""
    companions: tuple[str, ...] = ()
    kernel: str = ""
    needed_when: tuple[str, str] | None = None

    @property
    def section(self) -> str:
        return self.key.partition(".")[0]

    @property
    def name(self) -> str:
        """The key's name in its section, without the bearing or valve ("clearance" of bearings.{side}_clearance)."""
        name = self.key.partition(".")[2]
        for template in TEMPLATES:
            name = name.replace(template + "_", "")
        return name

    @property
    def per_bearing(self) -> bool:
        return SIDE in self.key

    def keys(self) -> tuple[str, ...]:
        """The parameter-set keys it stands for: one per bearing (or valve) for a per-bearing (per-valve) key."""
        for template, names in TEMPLATES.items():
            if template in self.key:
                return tuple(self.key.replace(template, name) for name in names)
        return (self.key,)

    @property
    def unit(self) -> str:
        """Its SI unit ("" for text)."""
        return SI_UNITS.get(self.dimension, "")


PI = math.pi
REEDS = ("valves.model", "reed")   # the valve keys are needed with reed valves only
PARAMETERS = (
    # --- mechanism: piston, connecting rod and crank (paper Table 1 and Fig. 2)
    Parameter("mechanism.crank_radius", "length", ">0", (1e-3, 0.1), "Crank radius r_c (half the stroke)",
              companions=("cylinder",), kernel="config"),
    Parameter("mechanism.rod_length", "length", ">0", (5e-3, 0.5), "Connecting-rod length between pin centres",
              fmu="rod_length", companions=("cylinder",), kernel="config"),
    Parameter("mechanism.pin_offset", "length", "any", (-0.1, 0.1),
              "Axial distance h_p from the crank-centre node to the rod's plane", kernel="config"),
    Parameter("mechanism.piston_diameter", "length", ">0", (5e-3, 0.2), "Piston diameter", companions=("cylinder",)),
    Parameter("mechanism.piston_mass", "mass", ">0", (1e-3, 10.0), "Piston mass with wrist pin", fmu="piston_mass",
              kernel="config"),
    Parameter("mechanism.rod_mass", "mass", ">0", (1e-3, 10.0), "Connecting-rod mass", fmu="rod_mass", kernel="config"),
    Parameter("mechanism.rod_cm_from_crank_pin", "length", ">=0", (0.0, 0.5),
              "Distance of the rod's centre of mass from the crank pin", kernel="config"),
    Parameter("mechanism.rod_inertia", "inertia", ">0", (1e-9, 0.1), "Rod's inertia about its centre of mass",
              kernel="config"),
    Parameter("mechanism.crank_mass", "mass", ">0", (1e-3, 20.0), "Crank mass (eccentric, web and counterweight)",
              fmu="crank_mass", kernel="config"),
    Parameter("mechanism.crank_cm_offset", "length", "any", (-0.1, 0.1),
              "Crank's centre of mass from the shaft axis along the crank (negative: the counterweight's side)",
              kernel="config"),
    Parameter("mechanism.crank_polar_inertia", "inertia", ">0", (1e-8, 1.0), "Crank's inertia about the shaft axis"),
    Parameter("mechanism.crank_transverse_inertia", "inertia", ">0", (1e-8, 1.0),
              "Crank's inertia about a diameter through the crank node"),
    # --- shaft: beam finite elements (paper eq. 11)
    Parameter("shaft.youngs_modulus", "pressure", ">0", (1e9, 1e12), "Young's modulus of the shaft"),
    Parameter("shaft.density", "density", ">0", (500.0, 25000.0), "Density of the shaft"),
    Parameter("shaft.diameter", "length", ">0", (2e-3, 0.2), "Shaft diameter"),
    Parameter("shaft.length", "length", ">0", (0.01, 2.0), "Shaft length"),
    Parameter("shaft.stiffness_damping", "time", ">=0", (0.0, 1e-3),
              "Stiffness-proportional (Rayleigh) material damping b, D = b K"),
    Parameter("shaft.max_element_length", "length", ">0", (1e-4, 1.0), "Longest beam element of the mesh"),
    Parameter("shaft.motor_z", "length", ">=0", (0.0, 2.0), "Axial position of the motor rotor's node"),
    Parameter("shaft.lower_bearing_z", "length", ">=0", (0.0, 2.0), "Axial position of the lower journal"),
    Parameter("shaft.upper_bearing_z", "length", ">=0", (0.0, 2.0), "Axial position of the upper journal"),
    Parameter("shaft.crank_z", "length", ">=0", (0.0, 2.0), "Axial position of the crank-centre node"),
    Parameter("shaft.reduction", "text", None, None,
              "Shaft coordinates: every finite-element DOF, or Craig-Bampton's reduced shaft", default="full"),
    Parameter("shaft.fixed_interface_modes", "int", ">=0", (0, 200),
              "Fixed-interface normal modes the Craig-Bampton shaft keeps (an even number)", default=6),
    # --- motor rotor: a rigid disk at its node
    Parameter("motor_rotor.mass", "mass", ">0", (0.05, 50.0), "Motor rotor mass"),
    Parameter("motor_rotor.transverse_inertia", "inertia", ">0", (1e-7, 1.0), "Motor rotor's diametral inertia"),
    Parameter("motor_rotor.polar_inertia", "inertia", ">0", (1e-7, 1.0), "Motor rotor's polar inertia"),
    Parameter("motor_rotor.unbalance", "unbalance", ">=0", (0.0, 1e-3),
              "Residual unbalance of the motor rotor (mass x eccentricity)", fmu="unbalance", kernel="config"),
    Parameter("motor_rotor.unbalance_phase", "angle", "any", (-2.0 * PI, 2.0 * PI),
              "Angle of the unbalance from the crank pin, in the direction of rotation", kernel="config"),
    # --- bearings: the two journal bearings' films and asperity contact
    Parameter("bearings.model", "text", None, None, "Fluid-film theory (the films registry's)", fmu="bearing_model"),
    Parameter("bearings.region", "text", None, None, "Cavitation condition of the film", fmu="film_region"),
    Parameter("bearings.viscosity", "viscosity", ">0", (1e-6, 1.0), "Dynamic viscosity of the oil",
              fmu="oil_viscosity", kernel="bearing"),
    Parameter("bearings.{side}_radius", "length", ">0", (1e-3, 0.1), "Journal radius", kernel="bearing"),
    Parameter("bearings.{side}_length", "length", ">0", (1e-3, 0.2), "Bearing width", kernel="bearing"),
    Parameter("bearings.{side}_clearance", "length", ">0", (1e-7, 1e-3), "Radial clearance",
              fmu="{side}_clearance", kernel="bearing"),
    Parameter("bearings.{side}_surface_roughness", "length", ">0", (1e-12, 1e-5),   # down to the smooth-film limit
              "Combined rms roughness sigma of journal and bore: asperity contact below ~6 times it",
              fmu="surface_roughness", kernel="contact"),
    Parameter("bearings.{side}_eta_beta_sigma", "1", ">0", (1e-3, 1.0),
              "Asperity density x asperity radius x roughness (Greenwood-Williamson)"),
    Parameter("bearings.{side}_sigma_over_beta", "1", ">0", (1e-6, 0.1), "Roughness over asperity radius"),
    Parameter("bearings.{side}_composite_modulus", "pressure", ">0", (1e9, 1e12),
              "Composite (Hertz) modulus E' of journal and bore"),
    Parameter("bearings.{side}_boundary_friction", "1", ">=0", (0.0, 1.0),
              "Boundary friction coefficient of the asperity contacts", fmu="boundary_friction", kernel="contact"),
    Parameter("bearings.{side}_boundary_shear_strength", "pressure", ">=0", (0.0, 1e9),
              "Shear strength of the boundary film on the real contact area", kernel="contact"),
    Parameter("bearings.{side}_seizure_pressure", "pressure", ">0", (1e6, 1e11),
              "Nominal contact pressure at which the surfaces seize (the softer one's hardness)", kernel="contact"),
    Parameter("bearings.friction_slip_speed", "speed", ">0", (1e-9, 1.0),
              "Sliding speed below which the asperity friction is regularised toward zero", kernel="contact"),
    # --- motor: single-phase induction motor, run and start winding
    Parameter("motor.synchronous_speed", "angular_speed", ">0", (10.0, 2000.0), "Synchronous speed (2 poles, grid frequency)",
              companions=("motor",), kernel="config"),
    Parameter("motor.breakdown_torque", "torque", ">0", (1e-3, 100.0), "Breakdown (pull-out) torque of the run winding",
              companions=("motor",), kernel="config"),
    Parameter("motor.breakdown_slip", "1", "(0,1)", (1e-3, 0.9), "Slip at the run winding's breakdown torque",
              companions=("motor",), kernel="config"),
    Parameter("motor.locked_rotor_torque", "torque", ">0", (1e-4, 100.0), "Torque at standstill, on the start winding",
              companions=("motor",), kernel="config"),
    Parameter("motor.start_breakdown_slip", "1", "(0,1)", (1e-3, 0.99), "Slip at the start winding's breakdown torque",
              companions=("motor",), kernel="config"),
    Parameter("motor.start_cutout_speed", "angular_speed", ">0", (1.0, 2000.0),
              "Speed below which the start winding is in circuit (current relay)", companions=("motor",), kernel="config"),
    # --- gas in the cylinder
    Parameter("gas.model", "text", ("polytropic", "real"), None, "The cylinder's gas", default="polytropic",
              fmu="gas_model", companions=("cylinder",)),
    Parameter("gas.refrigerant", "text", None, None, "The real-gas cylinder's refrigerant", default="R134a",
              fmu="refrigerant", companions=("cylinder",)),
    Parameter("gas.suction_pressure", "pressure", ">0", (1e3, 1e7),
              "Suction-line pressure (the suction valve opens below it): the input's start value"),
    Parameter("gas.discharge_pressure", "pressure", ">0", (1e3, 2e7),
              "Discharge-line pressure (the discharge valve opens above it): the input's start value"),
    Parameter("gas.suction_temperature", "temperature", ">0", (150.0, 450.0),
              "Suction-line gas temperature (superheated vapour; the real-gas cylinder's): the input's start value",
              default=305.35),
    Parameter("gas.shell_pressure", "pressure", ">=0", (0.0, 2e7),
              "Pressure in the hermetic shell, behind the piston (the polytropic cylinder's; the real-gas cylinder's "
              "shell is at the suction pressure)", kernel="config"),
    Parameter("gas.polytropic_exponent", "1", ">0", (0.9, 1.8), "Polytropic exponent of compression and re-expansion",
              companions=("cylinder",), kernel="config"),
    Parameter("gas.clearance_volume_ratio", "1", "(0,1)", (1e-3, 0.5), "Dead volume over swept volume",
              companions=("cylinder",)),
    Parameter("gas.piston_clearance", "length", ">=0", (0.0, 1e-4),
              "Radial gap of the piston in its bore: the gas trapped between the valves leaks through it (0: no leak)",
              fmu="piston_clearance", companions=("cylinder",)),
    Parameter("gas.piston_seal_length", "length", ">0", (1e-3, 0.2), "Length of the piston's gap along the bore"),
    Parameter("gas.gas_viscosity", "viscosity", ">0", (1e-6, 1e-4), "Dynamic viscosity of the gas in the piston's gap"),
    Parameter("gas.heat_transfer", "text", ("annand", "adiabatic"), None,
              "Heat exchanged between the real gas and the cylinder wall: Annand's correlation, or none",
              default="annand"),
    Parameter("gas.wall_temperature", "temperature", ">0", (200.0, 500.0), "Cylinder wall temperature",
              default=358.15, kernel="config"),
    Parameter("gas.annand_a", "1", ">=0", (0.0, 10.0), "Annand's a: Nu = a Re^b", default=0.7, kernel="config"),
    Parameter("gas.annand_b", "1", ">0", (0.3, 1.2), "Annand's b: Nu = a Re^b", default=0.7, kernel="config"),
    Parameter("gas.ideal_gas_constant", "gas_constant", ">0", (10.0, 5000.0),
              "Specific gas constant R of the ideal gas (refrigerant 'ideal'; its kappa is the polytropic exponent)",
              default=81.49),
    # --- the cylinder's valves (gas.model "real")
    Parameter("valves.model", "text", ("ideal", "reed"), None, "The real-gas cylinder's valves", default="ideal",
              fmu="valves", companions=("cylinder",)),
    Parameter("valves.{valve}_port_diameter", "length", ">0", (1e-3, 0.05), "Diameter of the valve's port",
              needed_when=REEDS),
    Parameter("valves.{valve}_reed_length", "length", ">0", (2e-3, 0.1),
              "Free length of the reed, root to the port's centre (a cantilever)", needed_when=REEDS),
    Parameter("valves.{valve}_reed_width", "length", ">0", (1e-3, 0.05), "Width of the reed", needed_when=REEDS),
    Parameter("valves.{valve}_reed_thickness", "length", ">0", (5e-5, 2e-3), "Thickness of the reed",
              needed_when=REEDS),
    Parameter("valves.{valve}_max_lift", "length", ">0", (5e-5, 1e-2), "Lift at which the reed meets its stopper",
              needed_when=REEDS),
    Parameter("valves.{valve}_flow_coefficient", "1", ">0", (0.1, 1.0),
              "Flow coefficient C_d of the effective flow area", needed_when=REEDS),
    Parameter("valves.{valve}_force_coefficient", "1", ">0", (0.1, 3.0),
              "Force coefficient C_f: the force area of the pressure difference on the reed over the port's area",
              needed_when=REEDS),
    Parameter("valves.{valve}_damping_ratio", "1", ">=0", (0.0, 0.5), "Damping ratio of the reed's first mode",
              needed_when=REEDS),
    Parameter("valves.{valve}_restitution", "1", "[0,1)", (0.0, 0.95),
              "Coefficient of restitution of the reed's impact on its seat and stopper", needed_when=REEDS),
    Parameter("valves.reed_youngs_modulus", "pressure", ">0", (1e9, 1e12), "Young's modulus of the reeds' steel",
              needed_when=REEDS),
    Parameter("valves.reed_density", "density", ">0", (1000.0, 20000.0), "Density of the reeds' steel",
              needed_when=REEDS),
    Parameter("valves.reed_error_scale", "1", ">0", (1e-3, 1.0),
              "The lift, as a fraction of each reed's stopper lift, its motion's local error is measured in by "
              "the error-controlled steps", needed_when=REEDS),
    # --- the operating point at the start
    Parameter("operation.initial_speed", "angular_speed", ">=0", (0.0, 2000.0),
              "Crank speed at the start time (0: at rest, the journals on their asperities)", fmu="initial_speed"),
    Parameter("operation.initial_crank_angle", "angle", "any", (-2.0 * PI, 2.0 * PI),
              "Crank angle at the start time (0: top dead centre)"),
    Parameter("operation.preload_x", "force", "any", (-1e4, 1e4), "Static preload on each journal along X"),
    Parameter("operation.preload_y", "force", "any", (-1e4, 1e4), "Static preload on each journal along Y"),
    # --- the integrator: Newmark predictor-corrector with step control
    Parameter("integrator.newmark_gamma", "1", ">0", (0.5, 1.0), "Newmark's gamma", kernel="config"),
    Parameter("integrator.newmark_beta", "1", ">0", (0.25, 1.0), "Newmark's beta", kernel="config"),
    Parameter("integrator.initial_step", "time", ">0", (1e-9, 1e-2),
              "First internal step (at most max_step: a smaller cap shortens it)"),
    Parameter("integrator.min_step", "time", ">0", (1e-12, 1e-3),
              "Smallest internal step: a step that does not converge above it is an error", kernel="config"),
    Parameter("integrator.max_step", "time", ">0", (1e-8, 1e-2), "Largest internal Newmark step", fmu="max_step",
              kernel="config"),
    Parameter("integrator.tolerance", "1", ">0", (1e-14, 1e-2),
              "Corrector tolerance: change of the journal positions between iterates over the clearance",
              kernel="config"),
    Parameter("integrator.max_iterations", "int", ">0", (1, 100), "Corrector iterations before a step is rejected",
              kernel="config"),
    Parameter("integrator.predictor", "text", ("taylor", "heun"), None, "Predictor of the corrector's first iterate"),
    Parameter("integrator.step_growth", "1", ">0", (1.0, 4.0), "Largest factor a step grows by", kernel="config"),
    Parameter("integrator.error_tolerance", "1", ">=0", (0.0, 1.0),
              "Local error bound of an internal step, relative to the clearance (0: steps set by max_step alone)",
              default=0.0, fmu="error_tolerance", kernel="config"),
    Parameter("integrator.contact_damping", "1", "[0,1)", (0.0, 0.5),
              "Newmark's numerical damping on the steps that start on the asperities", default=0.0),
    Parameter("integrator.engine", "text", ("native", "python"), None,
              "The engine: the compiled kernel or the Python reference", default="native"),
)
SECTIONS = tuple(dict.fromkeys(p.section for p in PARAMETERS))

# what each choice of a text key stands for (the FMU's Enumeration items; the film theories' and regions'
# are the films registry's own)
CHOICE_TEXT = {
    "gas.model": {"polytropic": "the paper's polytrope between the line pressures, ideal valves",
                  "real": "the real-gas control volume: refrigerant table, valves, leak and heat"},
    "gas.refrigerant": {"ideal": "an ideal gas of gas.ideal_gas_constant and gas.polytropic_exponent",
                        "R134a": "R134a (1,1,1,2-tetrafluoroethane), CoolProp's table",
                        "R600a": "R600a (isobutane), CoolProp's table", "R290": "R290 (propane), CoolProp's table"},
    "valves.model": {"ideal": "ideal valves: the line's pressure while open",
                     "reed": "reed valves: spring-mass-damper reeds with seat and stopper, nozzle flow"},
}


def parameter(key: str) -> Parameter:
    """The declaration of a parameter-set key ("bearings.upper_clearance" or its template)."""
    for p in PARAMETERS:
        if key == p.key or key in p.keys():
            return p
    raise KeyError(f"no parameter {key!r} is declared")


# ---------------------------------------------------------------------------- inputs
@dataclass(frozen=True)
class Input:
    """One input of the model (and of compressor.fmu): what a host may change at any communication point.

    kind : "real" (a value in `unit`, SI) or "switch" (a Boolean parameter of the FMU that chooses
        which inputs drive the model).
    plausible : (low, high) of a compressor's inputs (SI): outside it the FMU logs a warning once
        per input and keeps running.
    used_when : the switch that puts a real input in use ("": always in use).
    """

    name: str
    kind: str
    unit: str
    description: str
    plausible: tuple[float, float] | None = None
    used_when: str = ""


INPUTS = (
    Input("crank_torque", "real", "N.m", "Motor torque on the shaft; drives the crank when use_torque_input is true",
          (-50.0, 50.0), "use_torque_input"),
    Input("gas_pressure", "real", "Pa", "Absolute cylinder pressure on the piston; used when use_pressure_input is true",
          (0.0, 1e7), "use_pressure_input"),
    Input("preload_x", "real", "N", "Static preload on each journal along X", (-5e3, 5e3)),
    Input("preload_y", "real", "N", "Static preload on each journal along Y", (-5e3, 5e3)),
    Input("suction_pressure", "real", "Pa", "Suction-line pressure (the suction valve opens below it; the shell's "
          "with the real gas)", (1e3, 1e7)),
    Input("discharge_pressure", "real", "Pa", "Discharge-line pressure (the discharge valve opens above it)",
          (1e3, 2e7)),
    Input("suction_temperature", "real", "K", "Suction-line gas temperature (superheated vapour; the real-gas "
          "cylinder's)", (150.0, 450.0)),
    Input("use_torque_input", "switch", "", "true: crank_torque drives the shaft; false: the internal motor torque-speed curve"),
    Input("use_pressure_input", "switch", "",
          "true: gas_pressure acts on the piston; false: the internal cylinder gas (valves, leak)"),
)
INPUT_NAMES = tuple(i.name for i in INPUTS)


# ---------------------------------------------------------------------------- records both engines compute
@dataclass(frozen=True)
class Field:
    """One value of a record both engines fill: name (the Python attribute and the C member), unit
    (SI), description."""

    name: str
    unit: str
    description: str


def _record(name: str, fields: tuple[Field, ...], doc: str) -> type:
    """A NamedTuple class of `fields`' names (floats), with the fields' units in its docstring."""
    record = NamedTuple(name, [(f.name, float) for f in fields])
    record.__doc__ = doc + "\n\n" + "\n".join(f"{f.name} ({f.unit}): {f.description}" for f in fields)
    return record


FILM_FIELDS = (
    Field("force_x", "N", "film and asperity contact force on the journal along X"),
    Field("force_y", "N", "film and asperity contact force on the journal along Y"),
    Field("eccentricity", "1", "eccentricity ratio e/c of the journal"),
    Field("h_min", "m", "minimum film thickness (separation of the mean planes)"),
    Field("p_max", "Pa", "maximum film pressure"),
    Field("friction_torque", "N.m", "friction torque of film and asperities on the journal, against the rotation"),
    Field("contact_force", "N", "asperity contact force on the journal (magnitude)"),
    Field("contact_pressure", "Pa", "nominal asperity contact pressure at the minimum film"),
    Field("film_parameter", "1", "film parameter h_min/sigma (+inf without a contact model)"),
    Field("contact_friction_torque", "N.m", "asperity friction torque on the journal, against the rotation"),
)
FilmValues = _record("FilmValues", FILM_FIELDS, "The film and asperity contact of one journal at a state.")

# what an engine evaluates at a state besides the films (the kernel's cf_outputs, system.evaluate)
EVALUATION_FIELDS = (
    Field("piston_position", "m", "piston (wrist-pin) position along X from the crank axis"),
    Field("piston_velocity", "m/s", "piston velocity along X"),
    Field("rod_angle", "rad", "connecting-rod angle alpha"),
    Field("gas_force", "N", "net gas force on the piston along X (negative: toward the crank)"),
    Field("cylinder_pressure", "Pa", "cylinder pressure in effect (input or gas cycle)"),
    Field("applied_torque", "N.m", "shaft torque in effect (input or motor curve)"),
    Field("suction_mass_flow", "kg/s", "mass flow through the suction valve into the cylinder (real gas; else 0)"),
    Field("discharge_mass_flow", "kg/s", "mass flow through the discharge valve out of the cylinder (real gas; else 0)"),
    Field("leak_mass_flow", "kg/s", "mass flow past the piston out of the cylinder into the shell (real gas; else 0)"),
    Field("cylinder_temperature", "K", "temperature of the cylinder's gas (real gas; else 0)"),
    Field("suction_valve_lift", "m", "lift of the suction reed (reed valves; else 0)"),
    Field("discharge_valve_lift", "m", "lift of the discharge reed (reed valves; else 0)"),
)


class Evaluation(NamedTuple("Evaluation", [*((f.name, float) for f in EVALUATION_FIELDS), ("films", tuple)])):
    """What an engine computes at a state (SI): the EVALUATION_FIELDS and `films`, one `FilmValues`
    per bearing (BEARINGS order)."""

    __slots__ = ()

    def flat(self) -> list[float]:
        """Its values as one list, as the kernel's cf_outputs gives them: the EVALUATION_FIELDS,
        then each bearing's film values."""
        return [*self[:-1], *chain.from_iterable(self.films)]

    @classmethod
    def from_flat(cls, values: Sequence[float]) -> Evaluation:
        """The evaluation of a list of `flat`'s layout."""
        n, m = len(EVALUATION_FIELDS), len(FILM_FIELDS)
        return cls(*values[:n], tuple(FilmValues(*values[n + k * m:n + (k + 1) * m]) for k in range(len(BEARINGS))))


# the real-gas cylinder's gas at the end of a step (cylinder.RealGasCylinder; the kernel's cylinder record):
# its state, the reeds' motion, an ideal valve's state and the flows at that instant
CYLINDER_FIELDS = (
    Field("time", "s", "the instant"),
    Field("mass", "kg", "mass of the gas in the cylinder"),
    Field("energy", "J", "its internal energy"),
    Field("volume", "m^3", "the cylinder's volume"),
    Field("pressure", "Pa", "the gas's pressure"),
    Field("temperature", "K", "its temperature"),
    Field("enthalpy", "J/kg", "its specific enthalpy"),
    *(Field(f"{v}_{name}", unit, f"{text} of the {v} reed") for v in VALVES
      for name, unit, text in (("lift", "m", "lift"), ("lift_rate", "m/s", "lift rate"),
                               ("lift_acceleration", "m/s^2", "lift acceleration"))),
    Field("valve_mode", "1", "ideal valves: 0 both closed, 1 suction open, 2 discharge open"),
    Field("suction_flow", "kg/s", "mass flow in through the suction valve"),
    Field("discharge_flow", "kg/s", "mass flow out through the discharge valve"),
    Field("leak_flow", "kg/s", "mass flow out past the piston into the shell"),
    Field("suction_enthalpy_flow", "W", "enthalpy flow in through the suction valve"),
    Field("discharge_enthalpy_flow", "W", "enthalpy flow out through the discharge valve"),
    Field("leak_enthalpy_flow", "W", "enthalpy flow out past the piston"),
    Field("heat_flow", "W", "heat from the wall into the gas"),
    *(Field(f"{v}_step_{name}", unit, f"{text} through the {v} valve over the step that ended here")
      for name, unit, text in (("mass", "kg", "mass"), ("energy", "J", "enthalpy")) for v in VALVES),
)
CylinderGas = _record("CylinderGas", CYLINDER_FIELDS, "The real-gas cylinder's gas at an instant (SI).")

# what the cylinder exchanges over time, integrated from the start (the model's slot cylinder_totals)
# and over each revolution (its summary row): masses (kg), energies (J)
TOTAL_FIELDS = (
    Field("suction_mass", "kg", "mass in through the suction valve"),
    Field("discharge_mass", "kg", "mass out through the discharge valve"),
    Field("leak_mass", "kg", "mass out past the piston"),
    Field("suction_energy", "J", "enthalpy carried in through the suction valve"),
    Field("discharge_energy", "J", "enthalpy carried out through the discharge valve"),
    Field("leak_energy", "J", "enthalpy carried out past the piston"),
    Field("heat", "J", "heat from the wall into the gas"),
    Field("indicated_work", "J", "work of the piston on the gas, -integral of p dV"),
    Field("shaft_work", "J", "work of the shaft torque in effect (motor or input), integral of T omega dt"),
    # the lines the figures of a revolution are of (the inputs may move within it): their integrals over time
    Field("isentropic_work", "J", "the discharged mass times its isentropic enthalpy rise h(p_d, s_s) - h_s at the lines"),
    Field("suction_density_time", "kg.s/m^3", "integral of the suction gas's density over time"),
    Field("discharge_pressure_time", "Pa.s", "integral of the discharge pressure over time"),
)

# a completed revolution's performance (performance.py): the outputs of kind "revolution"
REVOLUTION_FIELDS = (
    Field("mass_flow", "kg/s", "mean discharge mass flow"),
    Field("discharge_temperature", "K", "temperature of the mass-flow-weighted mean discharge enthalpy at the discharge pressure"),
    Field("discharge_enthalpy", "J/kg", "mass-flow-weighted mean discharge enthalpy"),
    Field("indicated_power", "W", "mean indicated power"),
    Field("shaft_power", "W", "mean shaft power"),
    Field("volumetric_efficiency", "1", "discharged mass over the swept volume's mass of suction gas"),
    Field("isentropic_efficiency", "1", "isentropic enthalpy rise of the discharged mass over the indicated work"),
)
RevolutionFigures = _record("RevolutionFigures", REVOLUTION_FIELDS, "A completed revolution's performance (SI).")


# ---------------------------------------------------------------------------- outputs
@dataclass(frozen=True)
class Output:
    """One output of the model (the FMU's output variable of the same name).

    name : a per-bearing output holds BEARING ("{b}_h_min") and stands for one per bearing.
    computed : where its value comes from at a state:
        "state": model.py reads it off the integrator's state (the same for both engines);
        "engine": an EVALUATION_FIELDS value of the engine (the kernel's cf_outputs, or
            system.evaluate in Python), of the output's name;
        "film": the bearing's `FilmValues` field `field` (the engine's film);
        "slot": the bearing's value in the model's per-step slot `field` (STATE);
        "revolution": the last completed revolution's RevolutionFigures field of its name (0
            before the first; the mass flows and what follows from them are the real gas's, 0
            with the polytropic one).
    initial_depends_on : the inputs its value after initialisation depends on (besides every parameter).
    """

    name: str
    unit: str
    description: str
    computed: str
    field: str = ""
    initial_depends_on: tuple[str, ...] = ("preload_x", "preload_y")

    def names(self) -> tuple[str, ...]:
        return tuple(self.name.format(b=b) for b in BEARINGS) if BEARING in self.name else (self.name,)


def per_bearing(*outputs: Output) -> tuple[Output, ...]:
    """A group of per-bearing outputs: the FMU lists the group's outputs bearing by bearing."""
    return outputs


_LINES = ("suction_pressure", "discharge_pressure", "suction_temperature")   # the start's gas and the shell
_ALL_INPUTS = ("crank_torque", "gas_pressure", "preload_x", "preload_y", *_LINES)
_GAS_INPUTS = _LINES
OUTPUT_GROUPS = (   # public: the FMU's output order; a new output goes at the end
    Output("crank_angle", "rad", "Crank angle in [0, 2 pi), 0 at top dead centre, turning from X to Y", "state",
           initial_depends_on=()),
    Output("crank_angle_total", "rad", "Crank angle, continuous (not wrapped)", "state", initial_depends_on=()),
    Output("crank_speed", "rad/s", "Crank angular speed", "state", initial_depends_on=()),
    Output("piston_position", "m", "Piston (wrist-pin) position along X from the crank axis", "engine"),
    Output("piston_velocity", "m/s", "Piston velocity along X", "engine"),
    Output("rod_angle", "rad", "Connecting-rod angle alpha", "engine"),
    Output("crank_center_x", "m", "Lateral displacement of the crank centre along X", "state"),
    Output("crank_center_y", "m", "Lateral displacement of the crank centre along Y", "state"),
    Output("crank_tilt_x", "rad", "Tilt of the crank about X (beta)", "state"),
    Output("crank_tilt_y", "rad", "Tilt of the crank about Y (Gamma)", "state"),
    per_bearing(
        Output("{b}_x", "m", "Journal centre X in the {b} bearing (orbit)", "state"),
        Output("{b}_y", "m", "Journal centre Y in the {b} bearing (orbit)", "state"),
        Output("{b}_eccentricity", "1", "Eccentricity ratio e/c of the {b} journal", "film", "eccentricity"),
        Output("{b}_force_x", "N", "Film force on the {b} journal along X", "film", "force_x"),
        Output("{b}_force_y", "N", "Film force on the {b} journal along Y", "film", "force_y"),
        Output("{b}_h_min", "m", "Minimum film thickness in the {b} bearing", "film", "h_min"),
        Output("{b}_p_max", "Pa", "Maximum film pressure in the {b} bearing", "film", "p_max"),
        Output("{b}_h_min_step", "m", "Smallest {b} film thickness over the last communication step", "slot",
               "step_h_min"),
        Output("{b}_p_max_step", "Pa", "Largest {b} film pressure over the last communication step", "slot",
               "step_p_max"),
    ),
    Output("gas_force", "N", "Net gas force on the piston along X (negative: toward the crank)", "engine",
           initial_depends_on=("gas_pressure", *_LINES)),
    Output("piston_side_force", "N", "Cylinder-wall force on the piston along Y", "state", initial_depends_on=_ALL_INPUTS),
    Output("crank_pin_force_x", "N", "Force of the connecting rod on the crank pin along X", "state",
           initial_depends_on=_ALL_INPUTS),
    Output("crank_pin_force_y", "N", "Force of the connecting rod on the crank pin along Y", "state",
           initial_depends_on=_ALL_INPUTS),
    Output("applied_torque", "N.m", "Shaft torque in effect (input or motor curve)", "engine",
           initial_depends_on=("crank_torque",)),
    Output("cylinder_pressure", "Pa", "Cylinder pressure in effect (input or gas cycle)", "engine",
           initial_depends_on=("gas_pressure", *_LINES)),
    per_bearing(
        Output("{b}_friction_torque", "N.m",
               "Friction torque of the {b} film and asperities on the journal, against the rotation", "film",
               "friction_torque"),
    ),
    per_bearing(
        Output("{b}_contact_force", "N", "Asperity contact force on the {b} journal (magnitude)", "film", "contact_force"),
        Output("{b}_contact_pressure_max", "Pa",
               "Largest nominal asperity contact pressure in the {b} bearing over the last communication step", "slot",
               "step_contact_pressure"),
        Output("{b}_film_parameter", "1",
               "Smallest film parameter h_min/sigma of the {b} bearing over the last communication step", "slot",
               "step_film_parameter"),
        Output("{b}_contact_friction_torque", "N.m", "Asperity friction torque on the {b} journal, against the rotation",
               "film", "contact_friction_torque"),
        Output("{b}_contact_work", "J", "Asperity friction work in the {b} bearing since the start (wear indicator)",
               "slot", "contact_work", initial_depends_on=()),
    ),
    Output("suction_mass_flow", "kg/s", "Mass flow through the suction valve into the cylinder (real gas; else 0)",
           "engine", initial_depends_on=_GAS_INPUTS),
    Output("discharge_mass_flow", "kg/s", "Mass flow through the discharge valve out of the cylinder (real gas; else 0)",
           "engine", initial_depends_on=_GAS_INPUTS),
    Output("leak_mass_flow", "kg/s", "Mass flow past the piston out of the cylinder into the shell (real gas; else 0)",
           "engine", initial_depends_on=_GAS_INPUTS),
    Output("mass_flow", "kg/s", "Mean discharge mass flow over the last completed revolution (real gas; else 0)",
           "revolution", initial_depends_on=()),
    Output("discharge_temperature", "K",
           "Discharge temperature: of the mass-flow-weighted discharge enthalpy of the last revolution at the "
           "discharge pressure (real gas; else 0)", "revolution", initial_depends_on=()),
    Output("discharge_enthalpy", "J/kg", "Mass-flow-weighted discharge enthalpy over the last revolution (real gas; else 0)",
           "revolution", initial_depends_on=()),
    Output("cylinder_temperature", "K", "Temperature of the cylinder's gas (real gas; else 0)", "engine",
           initial_depends_on=_GAS_INPUTS),
    Output("suction_valve_lift", "m", "Lift of the suction reed (reed valves; else 0)", "engine", initial_depends_on=()),
    Output("discharge_valve_lift", "m", "Lift of the discharge reed (reed valves; else 0)", "engine",
           initial_depends_on=()),
    Output("indicated_power", "W", "Mean indicated power (-integral of p dV per time) over the last revolution",
           "revolution", initial_depends_on=()),
    Output("shaft_power", "W", "Mean shaft power (torque in effect times speed) over the last revolution", "revolution",
           initial_depends_on=()),
    Output("volumetric_efficiency", "1",
           "Discharged mass of the last revolution over the swept volume's mass of suction gas (real gas; else 0)",
           "revolution", initial_depends_on=()),
    Output("isentropic_efficiency", "1",
           "Isentropic enthalpy rise of the last revolution's discharged mass over its indicated work (real gas; else 0)",
           "revolution", initial_depends_on=()),
)


@dataclass(frozen=True)
class OutputVariable:
    """One output as the FMU lists it: its declaration and, for a per-bearing one, the bearing's index."""

    name: str
    declaration: Output
    bearing: int | None

    @property
    def unit(self) -> str:
        return self.declaration.unit

    @property
    def description(self) -> str:
        d = self.declaration.description
        return d.format(b=BEARINGS[self.bearing]) if self.bearing is not None else d


def _expand(groups) -> tuple[OutputVariable, ...]:
    found = []
    for item in groups:
        if isinstance(item, Output):
            found.append(OutputVariable(item.name, item, None))
        else:   # a per-bearing group: its outputs for the upper bearing, then for the lower one
            found += [OutputVariable(o.name.format(b=b), o, k) for k, b in enumerate(BEARINGS) for o in item]
    return tuple(found)


OUTPUTS = _expand(OUTPUT_GROUPS)
OUTPUT_NAMES = tuple(o.name for o in OUTPUTS)


# ---------------------------------------------------------------------------- revolutions and state
# a completed revolution (results.RevolutionTracker's row, the kernel's revolution row): public,
# the columns of a run's revolution summary
SUMMARY_FIELDS = (
    Field("revolution", "1", "the revolution's index from the run's start"),
    Field("t_start", "s", "time of its start"),
    Field("t_end", "s", "time of its end"),
    Field("mean_speed", "rad/s", "2 pi over its duration"),
    *(Field(f"{b}_{name}", unit, f"{text} of the {b} bearing over the revolution") for b in BEARINGS
      for name, unit, text in (("h_min", "m", "smallest film thickness"), ("p_max", "Pa", "largest film pressure"),
                               ("max_orbit_radius", "m", "largest orbit radius"))),
    *(Field(f"{b}_{name}", unit, f"{text} of the {b} bearing over the revolution") for b in BEARINGS
      for name, unit, text in (("contact_force_max", "N", "largest asperity contact force"),
                               ("film_parameter_min", "1", "smallest film parameter"),
                               ("contact_work", "J", "asperity friction work"))),
    *(Field(f.name, f.unit, f"{f.description} over the revolution") for f in TOTAL_FIELDS),
)
SUMMARY_NAMES = tuple(f.name for f in SUMMARY_FIELDS)


@dataclass(frozen=True)
class Slot:
    """One value the model carries from step to step besides the integrator's state (a field of
    the kernel's state buffer, an entry of the saved state).

    owner : "tracker" (results.RevolutionTracker's attribute of the slot's name) or "model" (the
        model's per-step list of the slot's name, model.CompressorModel.per_step).
    size : values (2: one per bearing).
    unbounded : may be +inf (an extreme of nothing yet): a saved state may hold +inf there, not NaN.
    integer : an int on the Python side (a count); the kernel's buffer holds it as a float.
    """

    name: str
    size: int
    owner: str
    unit: str
    description: str
    unbounded: bool = False
    integer: bool = False


SLOTS = (
    # the revolution tracker: the revolution in progress
    Slot("theta0", 1, "tracker", "rad", "crank angle the revolutions are counted from"),
    Slot("rev_index", 1, "tracker", "1", "index of the revolution in progress", integer=True),
    Slot("rev_t_start", 1, "tracker", "s", "its start"),
    Slot("rev_h_min", 2, "tracker", "m", "smallest film thickness so far in it", unbounded=True),
    Slot("rev_p_max", 2, "tracker", "Pa", "largest film pressure so far in it"),
    Slot("rev_radius", 2, "tracker", "m", "largest orbit radius so far in it"),
    Slot("last_t", 1, "tracker", "s", "time of the last accepted step"),
    Slot("last_theta", 1, "tracker", "rad", "crank angle at the last accepted step"),
    # the extremes over the communication step in progress (the *_step outputs)
    Slot("step_h_min", 2, "model", "m", "smallest film thickness since the last communication point", unbounded=True),
    Slot("step_p_max", 2, "model", "Pa", "largest film pressure since the last communication point"),
    Slot("rev_contact_force", 2, "tracker", "N", "largest asperity contact force so far in the revolution"),
    Slot("rev_film_parameter", 2, "tracker", "1", "smallest film parameter so far in the revolution", unbounded=True),
    Slot("rev_work_start", 2, "tracker", "J", "asperity friction work at the revolution's start"),
    Slot("last_work", 2, "tracker", "J", "asperity friction work at the last accepted step"),
    Slot("contact_work", 2, "model", "J", "asperity friction work since the start (trapezoidal over the steps)"),
    Slot("contact_power", 2, "model", "W", "asperity friction power at the last accepted step"),
    Slot("step_contact_pressure", 2, "model", "Pa", "largest nominal contact pressure since the last communication point"),
    Slot("step_film_parameter", 2, "model", "1", "smallest film parameter since the last communication point",
         unbounded=True),
    Slot("cylinder_gas", 3, "model", "Pa, m^3, m^3/s",
         "the polytropic cylinder's gas at the last accepted step: pressure, volume, volume rate "
         "(system.CompressorSystem.cylinder_gas)"),
    Slot("cylinder", len(CYLINDER_FIELDS), "model", "SI",
         "the real-gas cylinder's gas at the last accepted step (CYLINDER_FIELDS; system.CompressorSystem.cylinder)"),
    Slot("cylinder_totals", len(TOTAL_FIELDS), "model", "kg, J", "TOTAL_FIELDS since the start (trapezoidal over the steps)"),
    Slot("shaft_power", 1, "model", "W", "shaft torque in effect times speed at the last accepted step"),
    Slot("rev_totals_start", len(TOTAL_FIELDS), "tracker", "kg, J", "cylinder_totals at the revolution's start"),
    Slot("last_totals", len(TOTAL_FIELDS), "tracker", "kg, J", "cylinder_totals at the last accepted step"),
)


def slots(owner: str) -> tuple[Slot, ...]:
    """The slots of `owner` ("tracker" or "model"), in declaration order."""
    return tuple(s for s in SLOTS if s.owner == owner)

