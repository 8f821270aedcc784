"""The contract between native.py and the C kernel (kernel/), written once, here.

Every flat array the two sides exchange (configuration, inputs, state buffer, revolution rows,
outputs, failure record, tangent data, one bearing's values) is a table of named fields with their
sizes; the codes they exchange (failure kinds, cf_advance's results, film theories, film regions)
are tables of names with their values. From these tables:

- `header()` writes the C header `contract.h` that the kernel's sources include: an enum per
  table (``CFG_PIN_OFFSET``, ``ST_REV_H_MIN``, ``FAILURE_CONTACT``, ... and ``CFG_COUNT``,
  ``OUTPUT_SIZE``-style sizes), whose offsets the C compiler computes from the order of the lines,
  and the table ``CONTRACT`` of every field's name, offset and size as compiled. native.py writes
  the header into the build folder at every build (it is never committed, so it cannot drift) and
  the library's file name carries a hash of it;
- `expected()` gives the same fields as Python computes them, and `first_difference` compares them
  with what a loaded kernel reports (`cf_contract`), field by field: native.py refuses a kernel
  whose contract differs, naming the first field that does.

Offsets count float64 values (codes: their integer values).
"""
from dataclasses import fields as dataclass_fields
import enum

from . import films
from .system import Inputs

BEARINGS = ("upper", "lower")

# one bearing's configuration: a block of the kernel's configuration, and cf_bearing_many's
BEARING = (
    ("radius", 1), ("length", 1), ("clearance", 1), ("viscosity", 1), ("eccentricity_limit", 1),
    ("theory", 1),   # THEORY_CODES
    ("region", 1),   # REGION_CODES
    # the asperity contact (asperity.AsperityContact); roughness 0: none (smooth surfaces)
    ("roughness", 1), ("pressure_scale", 1), ("area_scale", 1), ("boundary_friction", 1),
    ("shear_strength", 1), ("seizure_pressure", 1), ("slip_speed", 1),
)

# the Greenwood-Tripp table's layout (asperity.py): its sizes and grid, then the Gauss-Legendre
# nodes and weights on [0, 1], then ln F_5/2 and its slope at each of the `count` grid points
CONTACT_TABLE = (("count", 1), ("points", 1), ("t_low", 1), ("t_step", 1), ("t_high", 1))

CONFIG = (
    ("ndof", 1), ("crank_radius", 1), ("rod_length", 1), ("pin_offset", 1), ("piston_area", 1),
    ("piston_mass", 1), ("rod_mass", 1), ("rod_cm_from_crank_pin", 1), ("rod_inertia", 1), ("crank_mass", 1),
    ("crank_cm_offset", 1), ("polar_inertia", 1), ("synchronous_speed", 1), ("breakdown_torque", 1),
    ("breakdown_slip", 1), ("locked_rotor_torque", 1), ("start_breakdown_slip", 1), ("start_cutout_speed", 1),
    ("suction_pressure", 1), ("discharge_pressure", 1), ("shell_pressure", 1),
    ("polytropic_exponent", 1), ("clearance_volume", 1), ("leak_conductance", 1), ("unbalance", 1),
    ("unbalance_phase", 1),
    *((f"{b}_bearing", len(BEARING)) for b in BEARINGS),
    ("journal_dofs", 4),   # upper x, y, lower x, y: shaft DOF indices
    ("crank_dofs", 4),     # crank node x, y, rot_x, rot_y
    ("motor_dofs", 2),     # motor node x, y
    ("newmark_gamma", 1), ("newmark_beta", 1), ("min_step", 1), ("max_step", 1), ("tolerance", 1),
    ("max_iterations", 1), ("heun", 1), ("step_growth", 1), ("easy_iterations", 1), ("refresh_ratio", 1), ("short_step_floor", 1), ("stiffness_step", 1),
    ("motor_slope_step", 1), ("error_tolerance", 1), ("safety", 1), ("shrink_limit", 1), ("factor_levels", 1),
    ("contact_gamma", 1), ("contact_beta", 1),   # StepControl.contact_parameters
)

# system.Inputs in its order, then the cylinder's gas pressure (Pa) and volume (m^3) at the last
# accepted step (system.CompressorSystem.cylinder_gas: carried from step to step, passed with the
# inputs to every call; cf_advance takes it from the state)
INPUT = (*((f.name, 1) for f in dataclass_fields(Inputs)), ("cylinder_gas", 2))

# the state buffer's fixed part; the arrays X, V, a (1 + ndof each) and z (ndof + 12) follow it
STATE = (
    ("t", 1), ("h", 1), ("steps", 1), ("rejected", 1), ("iterations", 1),
    # the revolution tracker (results.RevolutionTracker) and the per-step film extremes
    ("theta0", 1), ("rev_index", 1), ("rev_t_start", 1), ("rev_h_min", 2), ("rev_p_max", 2),
    ("rev_radius", 2), ("last_t", 1), ("last_theta", 1), ("step_h_min", 2), ("step_p_max", 2),
    # asperity contact: per-revolution extremes and work at the revolution's start, the work and
    # friction power at the last step, the per-step extremes (model.CompressorModel._per_step)
    ("rev_contact_force", 2), ("rev_film_parameter", 2), ("rev_work_start", 2), ("last_work", 2),
    ("contact_work", 2), ("contact_power", 2), ("step_contact_pressure", 2), ("step_film_parameter", 2),
    # the cylinder's gas at the last accepted step: pressure, volume, volume rate
    # (system.CompressorSystem.cylinder_gas)
    ("cylinder_gas", 3),
)

# a completed revolution: the tracker's row
ROW = (("index", 1), ("t_start", 1), ("t_end", 1), ("mean_speed", 1),
       *((f"{b}_{k}", 1) for b in BEARINGS for k in ("h_min", "p_max", "radius")),
       *((f"{b}_{k}", 1) for b in BEARINGS for k in ("contact_force", "film_parameter", "contact_work")))

# cf_outputs
OUTPUT = (("piston_position", 1), ("piston_velocity", 1), ("rod_angle", 1), ("cylinder_pressure", 1),
          ("shaft_torque", 1),
          *((f"{b}_{k}", 1) for b in BEARINGS for k in ("fx", "fy", "eccentricity", "h_min", "p_max")),
          *((f"{b}_friction_torque", 1) for b in BEARINGS),
          *((f"{b}_{k}", 1) for b in BEARINGS
            for k in ("contact_force", "contact_pressure", "film_parameter", "contact_friction_torque")))

# the failure record: what failed and where; time, step and after_step from cf_advance only
FAIL = (("kind", 1), ("bearing", 1), ("eps", 1), ("film_parameter", 1), ("pressure", 1), ("limit", 1),
        ("change", 1), ("t", 1), ("h", 1), ("after_step", 1))

# the corrector's tangent data: omega, torque slope -d(T - T_friction)/domega (motor and asperity
# friction), per bearing K and C (2x2, row-major) and the asperity friction torque's slope in the
# journal position d T_friction / d(x, y)
TAN = (("omega", 1), ("motor_slope", 1), *((f"{b}_{k}", 4) for b in BEARINGS for k in ("k", "c")),
       *((f"{b}_friction_xy", 2) for b in BEARINGS))

# one bearing's values (cf_bearing_many): force, K and C (row-major), h_min, p_max
BEARING_VALUE = (("fx", 1), ("fy", 1), ("k", 4), ("c", 4), ("h_min", 1), ("p_max", 1))

# group name -> (C prefix, fields); the C enum's last member is PREFIX_SIZE
RECORDS = {
    "config": ("CFG", CONFIG), "bearing": ("BEARING", BEARING), "contact_table": ("CONTACT_TABLE", CONTACT_TABLE),
    "input": ("IN", INPUT),
    "state": ("ST", STATE), "row": ("ROW", ROW), "output": ("OUTPUT", OUTPUT), "fail": ("FAIL", FAIL),
    "tangent": ("TAN", TAN), "bearing_value": ("BEARING_VALUE", BEARING_VALUE),
}


class Failure(enum.IntEnum):
    """What stopped a kernel call (the failure record's kind; 0: nothing)."""
    ECCENTRICITY = 1   # smooth surfaces (no contact model) at eccentricity 1
    SEIZURE = 2
    NOT_CONVERGED = 3
    NONFINITE_SOLUTION = 4
    SINGULAR = 5
    PIN_OUT_OF_REACH = 6
    NONFINITE_JOURNAL = 7

    @property
    def message(self):
        return {Failure.ECCENTRICITY: "eccentricity", Failure.SEIZURE: "seizure",
                Failure.NOT_CONVERGED: "not converged",
                Failure.NONFINITE_SOLUTION: "non-finite solution of the system",
                Failure.SINGULAR: "singular matrix",
                Failure.PIN_OUT_OF_REACH: "crank pin out of reach of the connecting rod",
                Failure.NONFINITE_JOURNAL: "journal state is not finite"}[self]


class Advance(enum.IntEnum):
    """What cf_advance returns."""
    DONE = 0        # at t_end
    ROWS_FULL = 1   # the rows buffer is full after a whole step: call again
    FAILED = 2      # no step >= min_step converged: the failure record says why


# the film theories the kernel has (the bundled ones, with their registry's kernel codes: each a
# C file in kernel/, selected by its code) and the cavitation regions, numbered in REGION_TEXT's order
THEORY_CODES = {theory.name: theory.kernel_code for theory in films.bundled() if theory.kernel_code is not None}
REGION_CODES = {name: code for code, name in enumerate(films.REGION_TEXT)}

# group name -> (C prefix, {name: value})
CODES = {
    "failure": ("FAILURE", {f.name.lower(): f.value for f in Failure}),
    "advance": ("ADVANCE", {a.name.lower(): a.value for a in Advance}),
    "theory": ("THEORY", THEORY_CODES), "region": ("REGION", REGION_CODES),
}

MAX_ROWS = 64   # revolution rows per cf_advance call (native.py's buffer; a call argument for C)


class Layout:
    """Offsets of one record: `layout.name` is an index (size 1) or a slice (size > 1);
    `layout.size` the record's length."""

    def __init__(self, table):
        offset = 0
        for name, size in table:
            setattr(self, name, offset if size == 1 else slice(offset, offset + size))
            offset += size
        self.size = offset


def layout(group):
    """The `Layout` of record `group` (a key of RECORDS)."""
    return Layout(RECORDS[group][1])


def expected():
    """Every field of the contract as (group, name, offset, size): each record's fields and its
    size (name "SIZE"), each code table's names with their values (size 0)."""
    out = []
    for group, (_, table) in RECORDS.items():
        offset = 0
        for name, size in table:
            out.append((group, name, offset, size))
            offset += size
        out.append((group, "SIZE", offset, 0))
    for group, (_, codes) in CODES.items():
        out += [(group, name, value, 0) for name, value in codes.items()]
    return out


def first_difference(reported, wanted=None):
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


def header():
    """The text of the C header contract.h (written into the kernel's build folder)."""
    lines = ["/* contract.h: the kernel's side of the contract with native.py, generated by",
             " * compressor/kernel_contract.py into the build folder at every build. Do not edit: change",
             " * kernel_contract.py. Offsets count doubles; the compiler computes them from the line order. */",
             "#ifndef KERNEL_CONTRACT_H", "#define KERNEL_CONTRACT_H", ""]
    for group, (prefix, table) in RECORDS.items():
        lines.append(f"enum {{   /* {group} */")
        for name, size in table:
            c_name = f"{prefix}_{name.upper()}"
            lines.append(f"    {c_name}," if size == 1 else f"    {c_name}, {c_name}_LAST_ = {c_name} + {size - 1},")
        lines += [f"    {prefix}_SIZE", "};", ""]
    for group, (prefix, codes) in CODES.items():
        body = ", ".join(f"{prefix}_{name.upper()} = {value}" for name, value in codes.items())
        lines += [f"enum {{ {body} }};   /* {group} */", ""]
    lines += ["typedef struct {", "    const char *group, *name;", "    int offset, size;", "} ContractField;", "",
              "/* every field as compiled, in kernel_contract.expected()'s order (cf_contract) */",
              "static const ContractField CONTRACT[] = {"]
    for group, (prefix, table) in RECORDS.items():
        for name, size in table:
            lines.append(f'    {{"{group}", "{name}", {prefix}_{name.upper()}, {size}}},')
        lines.append(f'    {{"{group}", "SIZE", {prefix}_SIZE, 0}},')
    for group, (prefix, codes) in CODES.items():
        for name in codes:
            lines.append(f'    {{"{group}", "{name}", {prefix}_{name.upper()}, 0}},')
    lines += ["};", "", "#endif", ""]
    return "\n".join(lines)
