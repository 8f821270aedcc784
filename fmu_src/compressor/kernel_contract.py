"""The contract between native.py and the C kernel (kernel/), written once, here.

Every flat array the two sides exchange (configuration, a bearing's block, inputs, state buffer,
revolution rows, outputs, a film's values, failure record, tangent data) is a `Record` of named
fields with their sizes; the codes they exchange (failure kinds, cf_advance's results, film
theories, film regions) are tables of names with their values. The records of the model's own
fields are made from compressor.declarations (the parameters marked `kernel`, the inputs, the
slots, the summary row, the evaluation and the film values); the kernel's own (its derived
configuration, the failure record, the tangents) are declared here. Each configuration field
names its `source`, where native.py takes its value from (`native.source_value`). From these:

- `header()` writes the C header `contract.h` that the kernel's sources include: an enum per
  record (``CFG_PIN_OFFSET``, ``ST_REV_H_MIN``, ``FAILURE_CONTACT``, ... and ``CFG_SIZE``-style
  sizes), whose offsets the C compiler computes from the order of the lines; for a record that C
  unpacks into a struct (`Record.struct`: the configuration, a bearing, the film values) an X-macro
  list of its members (``CONFIG_FIELDS(X, XA)``), from which kernel.h declares the struct and its
  unpacking, so that no member is written or read by hand; and the table ``CONTRACT`` of every
  field's name, offset and size as compiled. native.py writes the header into the build folder at
  every build (it is never committed, so it cannot drift) and the library's file name carries a
  hash of it;
- `expected()` gives the same fields as Python computes them, and `first_difference` compares them
  with what a loaded kernel reports (`cf_contract`), field by field: native.py refuses a kernel
  whose contract differs, naming the first field that does.

Offsets count float64 values (codes: their integer values).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import enum

from . import cylinder, refrigerants
from . import declarations as decl
from . import films


@dataclass(frozen=True)
class KernelField:
    """One field of a record: its name (C: the enumerator PREFIX_NAME and the struct member),
    values (size), C type ("double"; "int" for a count, an index, a code or a flag; the group of a
    nested record for a block of it), where native.py takes its value from (`source`, a path of
    `native.source_value`), unit and description."""

    name: str
    size: int = 1
    ctype: str = "double"
    source: str = ""
    unit: str = ""
    description: str = ""


@dataclass(frozen=True)
class Record:
    """A flat array of float64 the two sides exchange: group name, C enum prefix, fields, and the C
    struct its fields are unpacked into ("" for a record C reads by offset)."""

    group: str
    prefix: str
    fields: tuple[KernelField, ...]
    struct: str = ""

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fields)


def _parameters(where: str) -> tuple[KernelField, ...]:
    """The fields of the parameters the kernel takes from `where` ("config", "bearing", "contact")."""
    ctype = {"int": "int"}
    prefix = {"config": "key:", "bearing": "bearing.", "contact": "contact."}[where]
    return tuple(KernelField(p.name, 1, ctype.get(p.dimension, "double"),
                             prefix + (p.key if where == "config" else p.name), p.unit, p.description)
                 for p in decl.PARAMETERS if p.kernel == where)


# one bearing (bearings.JournalBearing, with its asperity.AsperityContact; a bearing without a
# contact model gives 0 for the contact's fields: surface_roughness 0 means smooth surfaces)
BEARING = Record("bearing", "BEARING", (
    *_parameters("bearing"),
    *_parameters("contact"),
    KernelField("eccentricity_limit", source="bearing.eccentricity_limit", unit="1",
                description="largest eccentricity ratio the film is evaluated at (its theory's)"),
    KernelField("theory", ctype="int", source="bearing.theory.kernel_code", description="THEORY_* code of its film theory"),
    KernelField("region", ctype="int", source="bearing.region_code", description="REGION_* code of its cavitation condition"),
    KernelField("pressure_scale", source="contact.pressure_scale", unit="Pa",
                description="K E' of the Greenwood-Tripp contact pressure K E' F_5/2(h / sigma)"),
    KernelField("area_scale", source="contact.area_scale", unit="1",
                description="pi^2 (eta beta sigma)^2 of the real contact area fraction"),
    KernelField("stiffness_step", source="bearing.STIFFNESS_STEP", unit="1",
                description="forward-difference step of the film stiffness, over the clearance"),
), struct="Bearing")

# one reed valve (valves.ReedValve; zeros for ideal valves): what its motion and its flow need
VALVE = Record("valve", "VALVE", tuple(KernelField(name, source=f"valve.{name}", unit=unit, description=text) for name, unit, text in (
    ("stiffness", "N/m", "the reed's stiffness at the port's centre"), ("mass", "kg", "its effective mass"),
    ("damping", "N.s/m", "its damping"), ("port_area", "m^2", "the port's area"),
    ("port_diameter", "m", "the port's diameter"), ("max_lift", "m", "the stopper's lift"),
    ("flow_coefficient", "1", "C_d of the effective flow area"),
    ("force_coefficient", "1", "C_f: the force area over the port's area"),
    ("restitution", "1", "coefficient of restitution at the seat and the stopper"),
    ("error_scale", "m", "the lift its motion's local error is measured in by the error-controlled steps"))),
    struct="Valve")

CONFIG = Record("config", "CFG", (
    KernelField("ndof", ctype="int", source="system.ndof", description="shaft coordinates"),
    *_parameters("config"),
    KernelField("piston_area", source="system.mechanism.piston_area", unit="m^2", description="piston area A_p"),
    KernelField("polar_inertia", source="system.polar_inertia", unit="kg.m2",
                description="polar inertia of motor rotor, crank and shaft about the shaft axis"),
    KernelField("clearance_volume", source="system.gas.v_clear", unit="m^3", description="the cylinder's dead volume"),
    KernelField("leak_conductance", source="system.gas.leak_conductance", unit="m^3/(Pa s)",
                description="conductance G of the piston's gap (loads.GasCycle)"),
    *(KernelField(f"{b}_bearing", len(BEARING.fields), "bearing", f"system.bearings.{k}",
                  description=f"the {b} bearing's block") for k, b in enumerate(decl.BEARINGS)),
    KernelField("journal_dofs", 4, "int", "system.journal_dof_list", description="upper x, y, lower x, y: shaft DOF indices"),
    KernelField("crank_dofs", 4, "int", "system.crank_dofs", description="crank node x, y, rot_x, rot_y"),
    KernelField("motor_dofs", 2, "int", "system.motor_dofs", description="motor node x, y"),
    KernelField("heun", ctype="int", source="control.heun", description="1: the paper's Heun predictor"),
    KernelField("easy_iterations", ctype="int", source="control.EASY_ITERATIONS",
                description="a step that converged within this many iterations may grow"),
    KernelField("refresh_ratio", source="control.REFRESH_RATIO", unit="1",
                description="on the asperities, an iterate change above this fraction of the last takes a new tangent"),
    KernelField("short_step_floor", source="control.SHORT_STEP_FLOOR", unit="1",
                description="the corrector's bound is tolerance h / max_step down to this fraction of max_step"),
    KernelField("motor_slope_step", source="system.MOTOR_SLOPE_STEP", unit="1",
                description="central-difference step of the motor torque slope, over the synchronous speed"),
    KernelField("safety", source="control.SAFETY", unit="1", description="factor of the error-controlled step"),
    KernelField("shrink_limit", source="control.SHRINK_LIMIT", unit="1", description="smallest factor a step shrinks by"),
    KernelField("factor_levels", ctype="int", source="control.FACTOR_LEVELS",
                description="step factors are powers of 2^(1 / factor_levels)"),
    KernelField("contact_gamma", source="control.contact_gamma", unit="1", description="Newmark's gamma on the asperities"),
    KernelField("contact_beta", source="control.contact_beta", unit="1", description="Newmark's beta on the asperities"),
    # the real-gas cylinder (cylinder.RealGasCylinder; zeros with the polytropic one)
    KernelField("real_gas", ctype="int", source="system.real_gas", description="1: the real-gas cylinder (gas.model 'real')"),
    KernelField("reeds", ctype="int", source="system.cylinder_model.reeds",
                description="1: reed valves; 0: ideal valves (valves.model)"),
    KernelField("adiabatic", ctype="int", source="system.cylinder_model.adiabatic",
                description="1: no heat from the wall (gas.heat_transfer 'adiabatic')"),
    KernelField("ideal_gas", ctype="int", source="system.cylinder_model.ideal_gas",
                description="1: the ideal gas (refrigerant 'ideal'); 0: the refrigerant's table (cf_set_gas_table)"),
    KernelField("bore", source="system.cylinder_model.bore", unit="m", description="the cylinder's bore"),
    KernelField("ideal_cv", source="system.ideal_gas.cv", unit="J/(kg.K)", description="the ideal gas's c_v"),
    KernelField("ideal_kappa", source="system.ideal_gas.kappa", unit="1", description="the ideal gas's c_p / c_v"),
    KernelField("ideal_gas_constant", source="system.ideal_gas.gas_constant", unit="J/(kg.K)",
                description="the ideal gas's R"),
    KernelField("ideal_viscosity", source="system.ideal_gas.viscosity", unit="Pa.s",
                description="the ideal gas's viscosity"),
    KernelField("ideal_conductivity", source="system.ideal_gas.conductivity", unit="W/(m.K)",
                description="the ideal gas's thermal conductivity"),
    KernelField("nozzle_linear_range", source="valves.NOZZLE_LINEAR_RANGE", unit="1",
                description="below this dp / p_up the nozzle flow is linear in dp"),
    KernelField("valve_gamma", source="valves.ReedValve.GAMMA", unit="1", description="Newmark's gamma of the reeds"),
    KernelField("valve_beta", source="valves.ReedValve.BETA", unit="1", description="Newmark's beta of the reeds"),
    KernelField("gas_tolerance", source="cylinder.RealGasCylinder.TOLERANCE", unit="1",
                description="the cylinder's Newton: scaled residual of convergence"),
    KernelField("gas_difference_step", source="cylinder.RealGasCylinder.DIFFERENCE_STEP", unit="1",
                description="its forward-difference step, scaled"),
    KernelField("gas_contraction", source="cylinder.RealGasCylinder.CONTRACTION", unit="1",
                description="a residual above this fraction of the last one's takes a new Jacobian"),
    KernelField("gas_iterations", ctype="int", source="cylinder.RealGasCylinder.ITERATIONS",
                description="its iterations before the step is rejected"),
    *(KernelField(f"{v}_valve", len(VALVE.fields), "valve", f"system.cylinder_model.valves.{k}",
                  description=f"the {v} reed's block") for k, v in enumerate(decl.VALVES)),
), struct="Config")

# the refrigerant table's layout (refrigerants.RefrigerantTable): its grid, then the padded values
# ((n_rho + PAD) x (n_x + PAD) x QUANTITIES, row-major), u_g and u_top (n_rho + PAD each)
GAS_TABLE = Record("gas_table", "GAS_TABLE", tuple(KernelField(name) for name in (
    "n_rho", "n_x", "pad", "xi_min", "dxi", "x_tol", "xi_tol")))

# the real-gas cylinder's gas (declarations.CylinderGas): unpacked from and packed into the C struct CylinderGas
CYLINDER = Record("cylinder", "CYL", tuple(KernelField(f.name, unit=f.unit, description=f.description)
                                           for f in decl.CYLINDER_FIELDS), struct="CylinderGas")

# the Greenwood-Tripp table's layout (asperity.py): its sizes and grid, then the Gauss-Legendre
# nodes and weights on [0, 1], then ln F_5/2 and its slope at each of the `count` grid points
CONTACT_TABLE = Record("contact_table", "CONTACT_TABLE", (
    KernelField("count"), KernelField("points"), KernelField("t_low"), KernelField("t_step"), KernelField("t_high")))

# the model's inputs in declarations.INPUTS' order (switches 0 or 1), then the polytropic cylinder's
# gas pressure (Pa) and volume (m^3) at the last accepted step (system.CompressorSystem.cylinder_gas),
# the real-gas cylinder's gas there (system.CompressorSystem.cylinder: CYL_*), both carried from step
# to step and passed with the inputs to every call (cf_advance takes them from the state), and each
# line's gas density (kg/m^3), enthalpy (J/kg) and isentropic exponent (1) (cylinder.Lines; zeros
# with the polytropic cylinder)
INPUT = Record("input", "IN", (*(KernelField(i.name) for i in decl.INPUTS), KernelField("cylinder_gas", 2),
                               KernelField("cylinder", len(CYLINDER.fields)),
                               *(KernelField(f"{line}_line", 3) for line in ("suction", "discharge"))))

# the state buffer's fixed part: the integrator's counters (integrator.NewmarkState), then the
# model's slots (declarations.SLOTS); the arrays X, V, a (1 + ndof each) and z (ndof + 12) follow it
STATE = Record("state", "ST", (
    KernelField("t"), KernelField("h"), KernelField("steps"), KernelField("rejected"), KernelField("iterations"),
    *(KernelField(s.name, s.size, unit=s.unit, description=s.description) for s in decl.SLOTS)))

# what the cylinder and the shaft exchanged over an interval (declarations.TOTAL_FIELDS): the layout of
# the state's cylinder_totals, rev_totals_start and last_totals, and of the row's totals from its suction_mass on
TOTALS = Record("totals", "TOTAL", tuple(KernelField(f.name, unit=f.unit, description=f.description)
                                         for f in decl.TOTAL_FIELDS))

# a completed revolution: the tracker's row (declarations.SUMMARY_FIELDS)
ROW = Record("row", "ROW", tuple(KernelField(f.name, unit=f.unit, description=f.description)
                                 for f in decl.SUMMARY_FIELDS))

# a journal's film values (declarations.FilmValues): unpacked from and packed into the C struct FilmValues
FILM = Record("film", "FILM", tuple(KernelField(f.name, unit=f.unit, description=f.description)
                                    for f in decl.FILM_FIELDS), struct="FilmValues")

# cf_outputs: an evaluation at a state (declarations.Evaluation), each bearing's film values a block
OUTPUT = Record("output", "OUTPUT", (
    *(KernelField(f.name, unit=f.unit, description=f.description) for f in decl.EVALUATION_FIELDS),
    *(KernelField(f"{b}_film", len(FILM.fields), "film") for b in decl.BEARINGS)))

# the failure record: what failed and where (a bearing's film, or the cylinder gas's state: its density
# (kg/m^3) and internal energy (J/kg)); time, step and after_step from cf_advance only
FAIL = Record("fail", "FAIL", tuple(KernelField(n) for n in (
    "kind", "bearing", "eps", "film_parameter", "pressure", "limit", "change", "gas_density", "gas_energy",
    "t", "h", "after_step")))

# the corrector's tangent data: omega, torque slope -d(T - T_friction)/domega (motor and asperity
# friction), per bearing K and C (2x2, row-major) and the asperity friction torque's slope in the
# journal position d T_friction / d(x, y)
TAN = Record("tangent", "TAN", (KernelField("omega"), KernelField("motor_slope"),
                                *(KernelField(f"{b}_{k}", 4) for b in decl.BEARINGS for k in ("k", "c")),
                                *(KernelField(f"{b}_friction_xy", 2) for b in decl.BEARINGS)))

# one bearing's values (cf_bearing_many): its film values, K and C (row-major), and the asperity
# friction torque's slopes in omega and in the journal position x, y (the tangent's)
BEARING_VALUE = Record("bearing_value", "BEARING_VALUE", (
    KernelField("film", len(FILM.fields), "film"), KernelField("k", 4), KernelField("c", 4),
    KernelField("friction_slopes", 3)))

RECORDS = {r.group: r for r in (CONFIG, BEARING, VALVE, CONTACT_TABLE, GAS_TABLE, CYLINDER, INPUT, STATE, TOTALS, ROW,
                                FILM, OUTPUT, FAIL, TAN, BEARING_VALUE)}


class Failure(enum.IntEnum):
    """What stopped a kernel call (the failure record's kind; 0: nothing)."""
    ECCENTRICITY = 1   # smooth surfaces (no contact model) at eccentricity 1
    SEIZURE = 2
    NOT_CONVERGED = 3
    NONFINITE_SOLUTION = 4
    SINGULAR = 5
    PIN_OUT_OF_REACH = 6
    NONFINITE_JOURNAL = 7
    GAS_RANGE = 8          # the cylinder gas's state outside its table (or not a gas)
    GAS_NOT_CONVERGED = 9  # the cylinder gas's Newton solve did not converge

    @property
    def message(self) -> str:
        return {Failure.ECCENTRICITY: "eccentricity", Failure.SEIZURE: "seizure",
                Failure.NOT_CONVERGED: "not converged",
                Failure.NONFINITE_SOLUTION: "non-finite solution of the system",
                Failure.SINGULAR: "singular matrix",
                Failure.PIN_OUT_OF_REACH: "crank pin out of reach of the connecting rod",
                Failure.NONFINITE_JOURNAL: "journal state is not finite",
                Failure.GAS_RANGE: "cylinder gas state outside its table",
                Failure.GAS_NOT_CONVERGED: "the cylinder's gas did not converge"}[self]


class Advance(enum.IntEnum):
    """What cf_advance returns."""
    DONE = 0        # at t_end
    ROWS_FULL = 1   # the rows buffer is full after a whole step: call again
    FAILED = 2      # no step >= min_step converged: the failure record says why


# the film theories the kernel has (the bundled ones, with their registry's kernel codes: each a
# C file in kernel/, selected by its code) and the cavitation regions, numbered as the registry does
THEORY_CODES = {theory.name: theory.kernel_code for theory in films.bundled() if theory.kernel_code is not None}
REGION_CODES = films.REGION_CODES

# group name -> (C prefix, {name: value})
CODES = {
    "failure": ("FAILURE", {f.name.lower(): f.value for f in Failure}),
    "advance": ("ADVANCE", {a.name.lower(): a.value for a in Advance}),
    "theory": ("THEORY", THEORY_CODES), "region": ("REGION", REGION_CODES),
    "gas_quantity": ("GAS_QUANTITY", {name.lower(): k for k, name in enumerate(refrigerants.QUANTITIES)}),
    "gas_quantities": ("GAS", {"quantities": len(refrigerants.QUANTITIES)}),
    "valve_mode": ("VALVES", {"closed": cylinder.CLOSED, "suction_open": cylinder.SUCTION_OPEN,
                              "discharge_open": cylinder.DISCHARGE_OPEN}),
}

MAX_ROWS = 64   # revolution rows per cf_advance call (native.py's buffer; a call argument for C)


class Layout:
    """Offsets of one record: `layout.name` is an index (size 1) or a slice (size > 1);
    `layout.size` the record's length."""

    def __init__(self, record: Record) -> None:
        offset = 0
        for f in record.fields:
            setattr(self, f.name, offset if f.size == 1 else slice(offset, offset + f.size))
            offset += f.size
        self.size = offset


def layout(group: str) -> Layout:
    """The `Layout` of record `group` (a key of RECORDS)."""
    return Layout(RECORDS[group])


def expected() -> list[tuple[str, str, int, int]]:
    """Every field of the contract as (group, name, offset, size): each record's fields and its
    size (name "SIZE"), each code table's names with their values (size 0)."""
    out = []
    for group, record in RECORDS.items():
        offset = 0
        for f in record.fields:
            out.append((group, f.name, offset, f.size))
            offset += f.size
        out.append((group, "SIZE", offset, 0))
    for group, (_, codes) in CODES.items():
        out += [(group, name, value, 0) for name, value in codes.items()]
    return out


def first_difference(reported: Sequence[Sequence[str | int]],
                     wanted: Sequence[Sequence[str | int]] | None = None) -> str | None:
    """A sentence naming the first field where the kernel's `reported` contract (a sequence of
    (group, name, offset, size)) differs from `wanted` (default: `expected()`), else None."""
    wanted = expected() if wanted is None else wanted
    for index, (got, want) in enumerate(zip(reported, wanted)):
        if tuple(got) != tuple(want):
            return (f"contract field {index}: the kernel has {got[0]}.{got[1]} at offset {got[2]} (size {got[3]}), "
                    f"kernel_contract.py {want[0]}.{want[1]} at offset {want[2]} (size {want[3]})")
    if len(reported) != len(wanted):
        longer, side = (reported, "the kernel") if len(reported) > len(wanted) else (wanted, "kernel_contract.py")
        extra = longer[min(len(reported), len(wanted))]
        return f"{side} has more contract fields, from {extra[0]}.{extra[1]} on"
    return None


def _member_list(record: Record) -> list[str]:
    """The X-macro of a struct record's members: X(type, name, index) for a value, XA(type, name,
    index, count) for an array; nested blocks are not members (C unpacks them on their own)."""
    members = []
    for f in record.fields:
        if f.ctype not in ("double", "int"):
            continue
        index = f"{record.prefix}_{f.name.upper()}"
        members.append(f"X({f.ctype}, {f.name}, {index})" if f.size == 1 else
                       f"XA({f.ctype}, {f.name}, {index}, {f.size})")
    name = {"Config": "CONFIG", "Bearing": "BEARING", "FilmValues": "FILM", "Valve": "VALVE",
            "CylinderGas": "CYLINDER"}[record.struct]
    return [f"/* the members of {record.struct}, unpacked from the {record.group} record (kernel.h) */",
            f"#define {name}_FIELDS(X, XA) \\", *(f"    {m} \\" for m in members), "", ""]


def header() -> str:
    """The text of the C header contract.h (written into the kernel's build folder)."""
    lines = ["/* contract.h: the kernel's side of the contract with native.py, generated by",
             " * compressor/kernel_contract.py into the build folder at every build. Do not edit: change",
             " * kernel_contract.py or compressor/declarations.py. Offsets count doubles; the compiler computes",
             " * them from the line order. */",
             "#ifndef KERNEL_CONTRACT_H", "#define KERNEL_CONTRACT_H", ""]
    for group, record in RECORDS.items():
        lines.append(f"enum {{   /* {group} */")
        for f in record.fields:
            c_name = f"{record.prefix}_{f.name.upper()}"
            note = f"   /* {f.unit}: {f.description} */" if f.description else ""
            lines.append((f"    {c_name}," if f.size == 1 else
                          f"    {c_name}, {c_name}_LAST_ = {c_name} + {f.size - 1},") + note)
        lines += [f"    {record.prefix}_SIZE", "};", ""]
        if record.struct:
            lines += _member_list(record)
    for group, (prefix, codes) in CODES.items():
        body = ", ".join(f"{prefix}_{name.upper()} = {value}" for name, value in codes.items())
        lines += [f"enum {{ {body} }};   /* {group} */", ""]
    lines += ["typedef struct {", "    const char *group, *name;", "    int offset, size;", "} ContractField;", "",
              "/* every field as compiled, in kernel_contract.expected()'s order (cf_contract) */",
              "static const ContractField CONTRACT[] = {"]
    for group, record in RECORDS.items():
        for f in record.fields:
            lines.append(f'    {{"{group}", "{f.name}", {record.prefix}_{f.name.upper()}, {f.size}}},')
        lines.append(f'    {{"{group}", "SIZE", {record.prefix}_SIZE, 0}},')
    for group, (prefix, codes) in CODES.items():
        for name in codes:
            lines.append(f'    {{"{group}", "{name}", {prefix}_{name.upper()}, 0}},')
    lines += ["};", "", "#endif", ""]
    return "\n".join(lines)
