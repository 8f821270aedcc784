"""The compiled Newmark kernel (kernel/, built as one unit from kernel/newmark_kernel.c): build,
load and drive it through ctypes.

The kernel integrates the same equations with the same algorithm as the Python modules (see
kernel/kernel.h); `CompressorModel` uses it when `integrator.engine = "native"` and falls back to
the Python integrator, with a warning, when it cannot be built or loaded. It is a plain shared
library (no Python API), compiled with the system C compiler: by build_fmu.py into the package
before it is packed into the FMU, otherwise on first use. Every array exchanged with it is laid out
by kernel_contract.py, which also generates the kernel's header contract.h at each build; a loaded
kernel reports its contract as compiled and is refused if any field differs. The library's file
name carries a hash of the sources, the generated header and the flags, so a stale binary is never
loaded.
"""
from __future__ import annotations

import ctypes
import functools
import hashlib
import math
from operator import attrgetter
import os
from pathlib import Path
import shlex
import shutil
import subprocess
import sys
import tempfile
from typing import TYPE_CHECKING

import numpy as np

from . import films
from . import kernel_contract as contract
from .cache import user_cache
from . import asperity, cylinder, refrigerants, valves
from .declarations import SLOTS, Evaluation, FilmValues
from .errors import ConvergenceError, InputError, MetalContactError, SeizureError
from .integrator import NewmarkState
from .kernel_contract import Advance, Failure, Record

if TYPE_CHECKING:
    from .bearings import JournalBearing
    from .integrator import StepControl
    from .results import RevolutionTracker
    from .system import CompressorSystem

PACKAGE = Path(__file__).parent              # where the compiled library goes
KERNEL_DIR = PACKAGE / "kernel"
SOURCE = KERNEL_DIR / "newmark_kernel.c"     # the unity file: includes the other parts in order
CONTRACT_HEADER = "contract.h"               # generated into the build folder, never committed
# -O3 vectorizes the element-wise loops (the LU's row operations): 6 % fewer instructions, the
# same results (no -ffast-math: IEEE results and NaN checks; ISO C: no contraction into FMA)
CFLAGS = ("-O3", "-std=c99", "-fPIC", "-shared")

CONFIG, STATE, FAIL, OUTPUT, ROW, BEARING_VALUE, INPUT = (contract.layout(g) for g in
                                                           ("config", "state", "fail", "output", "row",
                                                            "bearing_value", "input"))
INPUT_KEYS = tuple(i.name for i in contract.decl.INPUTS)   # system.Inputs' fields, the kernel's order
MAX_ROWS = contract.MAX_ROWS


def theory_code(bearing: JournalBearing) -> int:
    """The kernel code of a `JournalBearing`'s film theory (its registry line): the C file that
    computes it is chosen by this code. KernelUnavailable for a theory the kernel does not have."""
    code = bearing.theory.kernel_code
    if code is None:
        raise KernelUnavailable(f"{bearing.name}: the film theory {bearing.model!r} has no kernel code in the "
                                "compressor.films registry (the C kernel has no film functions for it)")
    if bearing.theory not in films.bundled():   # the kernel has the bundled theories' files only
        raise KernelUnavailable(f"{bearing.name}: the kernel has no film theory {bearing.model!r} "
                                f"(kernel code {code}; it has {contract.THEORY_CODES})")
    return code


class KernelUnavailable(RuntimeError):
    """The compiled kernel could not be built or loaded here (the Python integrator still works)."""


def kernel_sources() -> list[Path]:
    """The kernel's source files (kernel/*.c, kernel/*.h), sorted by name."""
    return sorted(p for p in KERNEL_DIR.iterdir() if p.suffix in (".c", ".h"))


@functools.cache
def library_name(platform: str | None = None) -> str:
    """File name of the compiled kernel for these sources, this contract and these flags, on
    `platform` ("linux64", "win64", "darwin64"; default: this process's), which the name carries,
    since an FMU holds the kernel of each of its platforms side by side (read once, at import: the
    package's folder may be an FMU's that the host deletes while the module stays imported)."""
    if platform is None:
        platform = {"win32": "win64", "darwin": "darwin64"}.get(sys.platform, "linux64")
    digest = hashlib.sha256()
    for path in kernel_sources():
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    digest.update(contract.header().encode() + b"\0" + " ".join(CFLAGS).encode())
    return f"newmark_kernel-{digest.hexdigest()[:16]}-{platform}" + (".dll" if platform.startswith("win") else ".so")


library_name()   # now, while the sources are surely there


def c_compiler() -> list[str]:
    """The C compiler command: $CC (may carry arguments), else cc or gcc."""
    compiler = shlex.split(os.environ.get("CC", "")) or [shutil.which("cc") or shutil.which("gcc")]
    if compiler[0] is None:
        raise KernelUnavailable("no C compiler (cc or gcc) found to build the native kernel")
    return compiler


def compile_kernel(target: str | os.PathLike, header: str | None = None, compiler: list[str] | None = None,
                   flags: tuple[str, ...] = CFLAGS) -> None:
    """Compile the kernel into the file `target` with `header` (default: `contract.header()`) as its
    contract.h, written into a temporary build folder the compiler searches; `compiler` (default:
    `c_compiler()`) and `flags` are a cross compiler's for another platform's kernel."""
    compiler = compiler or c_compiler()
    with tempfile.TemporaryDirectory() as build:
        (Path(build) / CONTRACT_HEADER).write_text(contract.header() if header is None else header)
        try:
            run = subprocess.run([*compiler, *flags, "-I", build, "-o", str(target), str(SOURCE), "-lm"],
                                 capture_output=True, text=True)
        except OSError as exc:   # CC names no program
            raise KernelUnavailable(f"cannot run the C compiler {compiler[0]!r}: {exc}") from exc
    if run.returncode != 0:
        raise KernelUnavailable(f"compiling {SOURCE.name} failed: {run.stderr.strip()[:2000]}")


def build_kernel(dest_dir: str | os.PathLike | None = None, prune: bool = True) -> Path:
    """Compile the kernel with the system C compiler ($CC, else cc or gcc) into dest_dir (default:
    the package) and return its path; with prune, binaries of earlier sources there are removed
    (not in the user cache, which several installed versions may share). The file is written under
    a temporary name and renamed, so parallel builds are safe."""
    dest = Path(dest_dir) if dest_dir is not None else PACKAGE
    dest.mkdir(parents=True, exist_ok=True)
    target = dest / library_name()
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=dest)
    os.close(fd)
    try:
        compile_kernel(tmp)
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    if prune:
        for stale in dest.glob("newmark_kernel-*.so"):   # earlier sources' (unlinking a loaded one is safe)
            if stale != target:
                stale.unlink(missing_ok=True)
    return target


# ------------------------------------------------------------------ the ctypes boundary
class ContractField(ctypes.Structure):
    """One field of the kernel's contract as compiled (contract.h's ContractField)."""
    _fields_ = [("group", ctypes.c_char_p), ("name", ctypes.c_char_p), ("offset", ctypes.c_int),
                ("size", ctypes.c_int)]


_ptr_t, _dbl, _int = ctypes.c_void_p, ctypes.c_double, ctypes.c_int
_SIGNATURES = {   # name: (restype, argtypes), as in kernel/api.c; pointers are to double unless named
    "cf_contract": (ctypes.POINTER(ContractField), [ctypes.POINTER(_int)]),
    "cf_new": (_ptr_t, [_ptr_t, _int, _ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t]),   # config, count, M, K, D, G, rigid,
                                                                                          # scale, contact table
    "cf_free": (None, [_ptr_t]),                                                   # kernel
    "cf_set_table": (None, [_ptr_t, _int, _ptr_t, _ptr_t]),                        # kernel, bearing, values, dims
    "cf_set_gas_table": (None, [_ptr_t, _ptr_t]),                                  # kernel, gas table
    "cf_state_size": (_int, [_ptr_t]),                                             # kernel
    "cf_bearing_many": (_int, [_ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t, _int, _ptr_t, _ptr_t]),
    "cf_equations": (_int, [_ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t]),
    "cf_solve": (_int, [_ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t]),
    "cf_advance": (_int, [_ptr_t, _ptr_t, _ptr_t, _dbl, _ptr_t, _int, ctypes.POINTER(_int), _ptr_t]),
    "cf_outputs": (_int, [_ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t, _ptr_t]),
}


def reported_contract(lib: ctypes.CDLL) -> list[tuple[str, str, int, int]]:
    """The contract a loaded kernel was compiled with: (group, name, offset, size) per field."""
    count = _int(0)
    table = lib.cf_contract(ctypes.byref(count))
    return [(f.group.decode(), f.name.decode(), f.offset, f.size) for f in table[:count.value]]


def _open(path: str | os.PathLike) -> ctypes.CDLL:
    """The kernel at `path`, its functions declared, refused if its contract differs from
    kernel_contract.py's (the message names the first field that differs)."""
    try:
        lib = ctypes.CDLL(str(path))
        for name, (restype, argtypes) in _SIGNATURES.items():
            function = getattr(lib, name)
            function.restype, function.argtypes = restype, argtypes
    except (OSError, AttributeError) as exc:
        raise KernelUnavailable(f"cannot load {path}: {exc}") from exc
    problem = contract.first_difference(reported_contract(lib))
    if problem:
        raise KernelUnavailable(f"{path}: its contract does not match kernel_contract.py: {problem}")
    return lib


def _find_or_build() -> ctypes.CDLL:
    """The kernel loaded from the package (build_fmu.py puts it there) or the user cache, else
    built into the first of them that is writable; a binary that does not load here (another
    platform) is rebuilt in the user cache."""
    problems = []
    for path in (PACKAGE / library_name(), user_cache() / library_name()):
        if path.is_file():
            try:
                return _open(path)
            except KernelUnavailable as exc:
                problems.append(str(exc))
    for dest, prune in ((PACKAGE, True), (user_cache(), False)):
        try:
            return _open(build_kernel(dest, prune))
        except OSError as exc:   # a read-only package folder: the user cache next
            problems.append(str(exc))
        except KernelUnavailable as exc:
            raise KernelUnavailable("; ".join(problems + [str(exc)])) from exc
    raise KernelUnavailable("; ".join(problems))


_LIBRARY = None


def load_library() -> ctypes.CDLL:
    """The loaded kernel (ctypes.CDLL), built on first use if no current binary exists."""
    global _LIBRARY
    if _LIBRARY is None:
        _LIBRARY = _find_or_build()
    return _LIBRARY


def _span(field):
    """A state buffer field (an index or a slice) as a slice."""
    return field if isinstance(field, slice) else slice(field, field + 1)


def _ptr(array: np.ndarray) -> int:
    return array.ctypes.data


def source_value(path: str, sources: dict[str, object]) -> object:
    """The value a record field's `source` names (kernel_contract.KernelField): "key:section.name"
    is the parameter set's value (sources["system"].params); otherwise a dotted path of attributes
    (an integer part: an index) from one of `sources`, where an attribute that is None gives 0 (a
    bearing without a contact model: its contact's fields are 0)."""
    if path.startswith("key:"):
        return sources["system"].params.values[path[4:]]
    first, *rest = path.split(".")
    value = sources[first]
    for part in rest:
        if value is None:
            return 0.0
        value = value[int(part)] if part.isdigit() else getattr(value, part)
    return 0.0 if value is None else value


def record_values(record: Record, sources: dict[str, object]) -> list[float]:
    """A record's values from its fields' sources: a nested block is its record's values (a bearing:
    `bearing_config`); KernelUnavailable naming a field whose source does not resolve."""
    values = []
    for f in record.fields:
        try:
            value = source_value(f.source, sources)
        except (AttributeError, KeyError, IndexError, TypeError) as exc:
            raise KernelUnavailable(f"{record.group}.{f.name}: its source {f.source!r} gives nothing ({exc!r})") from exc
        if f.ctype == "bearing":
            values += bearing_config(value)
        elif f.ctype == "valve":   # a reed valve's block, zeros for an ideal valve
            values += record_values(contract.VALVE, {"valve": value}) if value else [0.0] * len(contract.VALVE.fields)
        elif f.size > 1:
            values += [float(v) for v in value]
            if len(value) != f.size:
                raise KernelUnavailable(f"{record.group}.{f.name}: {len(value)} values from {f.source!r}, the record has {f.size}")
        else:
            values.append(float(value))
    return values


def bearing_config(bearing: JournalBearing) -> list[float]:
    """The configuration block of a `JournalBearing` (kernel_contract.BEARING); KernelUnavailable
    for a film theory the kernel does not have."""
    theory_code(bearing)
    return record_values(contract.BEARING, {"bearing": bearing, "contact": bearing.contact})


@functools.cache
def contact_table() -> np.ndarray:
    """The Greenwood-Tripp table as the kernel reads it (kernel_contract.CONTACT_TABLE)."""
    table = asperity.table()
    head = {"count": table.count, "points": asperity.CONTACT_POINTS, "t_low": asperity.T_LOW,
            "t_step": asperity.T_STEP, "t_high": asperity.T_HIGH}
    return np.ascontiguousarray(np.concatenate((
        [head[name] for name in contract.CONTACT_TABLE.names], asperity.UNIT_NODES, asperity.UNIT_WEIGHTS,
        table.log_value, table.log_slope)), float)


def gas_table(table: refrigerants.RefrigerantTable) -> np.ndarray:
    """A refrigerant table as the kernel reads it (kernel_contract.GAS_TABLE, then its arrays)."""
    head = {"n_rho": table.n_rho, "n_x": table.n_x, "pad": refrigerants.PAD, "xi_min": table.xi_min, "dxi": table.dxi,
            "x_tol": refrigerants.X_TOL, "xi_tol": refrigerants.XI_TOL}
    return np.ascontiguousarray(np.concatenate(([head[name] for name in contract.GAS_TABLE.names],
                                                table.values.ravel(), table.u_g, table.u_top)), float)


def table_arrays(bearing: JournalBearing) -> tuple[np.ndarray | None, np.ndarray | None]:
    """(values, dims) of a finite bearing's impedance table as the kernel reads them (contiguous
    float64; dims = n_u, n_alpha, du, dalpha), else (None, None)."""
    table = bearing.table
    if table is None:
        return None, None
    values = np.ascontiguousarray(table.values, float)
    return values, np.array([table.n_u, table.n_alpha, table.du, table.dalpha], float)


def bearing_values(bearing: JournalBearing, x: float, y: float, vx: float, vy: float, omega: float) -> tuple:
    """(`FilmValues`, K 2x2, C 2x2, the asperity friction torque's slopes in omega, x, y) of a
    `JournalBearing` by the kernel (for tests)."""
    out = bearing_values_many(bearing, [(x, y, vx, vy, omega)])[0]
    v = BEARING_VALUE
    return (FilmValues(*out[v.film].tolist()), out[v.k].reshape(2, 2), out[v.c].reshape(2, 2),
            tuple(out[v.friction_slopes].tolist()))


def bearing_values_many(bearing: JournalBearing, states: np.ndarray) -> np.ndarray:
    """bearing_values at each row (x, y, vx, vy, omega) of `states` in one kernel call: a row of
    kernel_contract.BEARING_VALUE per state (the film values, K row-major, C row-major, the friction slopes)."""
    lib = load_library()
    config = np.array(bearing_config(bearing), float)
    states = np.ascontiguousarray(states, float).reshape(-1, 5)
    out, fail = np.zeros((len(states), BEARING_VALUE.size)), np.zeros(FAIL.size)
    values, dims = table_arrays(bearing)
    if lib.cf_bearing_many(_ptr(config), None if values is None else _ptr(values),
                           None if dims is None else _ptr(dims), _ptr(contact_table()), _ptr(states), len(states),
                           _ptr(out), _ptr(fail)):
        raise _failure(fail, (bearing.name, bearing.name))
    return out


def _failure(fail: np.ndarray, names: tuple[str, str], control=None, gas=None) -> Exception:
    """The exception the Python engine raises for the kernel's failure record; control is given
    for a failed advance (the record then has the time and step, and whether it came after an
    accepted step, where the Python engine raises the film's own error, or from rejected steps); gas
    is the cylinder's gas (a refrigerant table or the ideal gas), whose own error a gas state outside
    its table gets."""
    try:
        kind = Failure(int(fail[FAIL.kind]))
    except ValueError:   # not a failure the contract names: a kernel defect, said as such
        return ConvergenceError(f"the kernel reported an unknown failure {int(fail[FAIL.kind])}")
    eps, t, h = fail[FAIL.eps], fail[FAIL.t], fail[FAIL.h]
    if kind is Failure.GAS_RANGE:   # the table's own error at that state, as the Python engine raises it
        rho, u = float(fail[FAIL.gas_density]), float(fail[FAIL.gas_energy])
        try:
            gas.state(rho, u)
        except InputError as exc:
            return exc
        return InputError(f"the cylinder's gas at rho = {rho:.6g} kg/m^3, u = {u:.6g} J/kg lies on the edge of its "
                          "table")
    name = names[int(fail[FAIL.bearing])]
    if kind is Failure.ECCENTRICITY:
        return MetalContactError(f"{name}: eccentricity ratio {eps:.6g} >= 1 with smooth surfaces "
                                 "(no asperity contact model): the film has vanished")
    if kind is Failure.SEIZURE:
        return SeizureError(name, fail[FAIL.film_parameter], fail[FAIL.pressure], fail[FAIL.limit])
    if control is None or fail[FAIL.after_step]:   # not from a step: what the Python function raises
        if kind is Failure.NONFINITE_JOURNAL:
            return InputError(f"{name}: {kind.message}")
        return ValueError(kind.message)
    if kind is Failure.NOT_CONVERGED:
        what = (f"corrector did not converge in {control.max_iterations} iterations (last change "
                f"{fail[FAIL.change]:.3g} x scale) at t = {t:.6g} s, h = {h:.3g} s")
    else:
        what = f"{name + ': ' if kind is Failure.NONFINITE_JOURNAL else ''}{kind.message} at t = {t:.6g} s, h = {h:.3g} s"
        if kind is Failure.GAS_NOT_CONVERGED:
            what = f"{kind.message} in {cylinder.RealGasCylinder.ITERATIONS} Newton iterations at t = {t:.6g} s, h = {h:.3g} s"
    return ConvergenceError(f"step rejected down to {0.5 * h:.3g} s < min_step {control.min_step:.3g} s: {what}")


_HEADER = slice(STATE.t, STATE.iterations + 1)   # t, h, steps, rejected, iterations
# The state buffer after its header holds the model's slots (declarations.SLOTS: the revolution
# tracker's attributes and the model's per-step lists); advance exchanges them with Python in one
# piece (each numpy access costs ~1 us): each slot's place in that piece
_SYNCED, _SYNCED_SIZE = slice(STATE.iterations + 1, STATE.size), STATE.size - STATE.iterations - 1
_SLOT_SPANS = [(slot, slice(span.start - _SYNCED.start, span.stop - _SYNCED.start))
               for slot, span in ((slot, _span(getattr(STATE, slot.name))) for slot in SLOTS)]
_input_values = attrgetter(*INPUT_KEYS)   # system.Inputs -> the kernel's input values, in order
_NO_LINES = (0.0,) * 6                    # the lines' values with the polytropic cylinder
# the names of cf_outputs' values: the evaluation's fields, each bearing's film values by block
_OUTPUT_NAMES = [name for f in contract.OUTPUT.fields
                 for name in ([f.name] if f.ctype == "double" else [f"{f.name}.{g}" for g in contract.FILM.names])]


class NativeKernel:
    """The kernel set up for one `CompressorSystem` and `StepControl`."""

    def __init__(self, system: CompressorSystem, control: StepControl) -> None:
        for bearing in system.bearings:   # a theory it lacks: said before loading
            theory_code(bearing)
        self.lib = load_library()
        self.system = system
        self.control = control
        sysm, shaft = system, system.shaft.rotor
        # the configuration, field by field from the sources kernel_contract.CONFIG names
        self._config = np.array(record_values(contract.CONFIG, {"system": system, "control": control,
                                                                "cylinder": cylinder, "valves": valves}), float)
        self._matrices = [np.ascontiguousarray(m, float) for m in
                          (shaft.mass, shaft.stiffness, shaft.damping, shaft.gyroscopic)]
        self._scale = np.ascontiguousarray(sysm.scale, float)
        # the rigid-body lines of unit upper x, lower x, upper y, lower y journal motion (columns), and
        # K and D times them: the kernel sums the shaft's forces over the motion off that line
        rigid = np.column_stack([sysm.rigid_line(*shape) for shape in
                                 (((1.0, 0.0), (0.0, 0.0)), ((0.0, 0.0), (1.0, 0.0)),
                                  ((0.0, 1.0), (0.0, 0.0)), ((0.0, 0.0), (0.0, 1.0)))])
        self._rigid = np.ascontiguousarray(np.concatenate([m.ravel() for m in
                                                           (rigid, shaft.stiffness @ rigid, shaft.damping @ rigid)]))
        kernel = self.lib.cf_new(_ptr(self._config), CONFIG.size, *[_ptr(m) for m in self._matrices],
                                 _ptr(self._rigid), _ptr(self._scale), _ptr(contact_table()))
        if not kernel:
            raise KernelUnavailable("the kernel refused the configuration")
        self._kernel = ctypes.c_void_p(kernel)
        self._free = self.lib.cf_free
        self._tables = [table_arrays(b) for b in sysm.bearings]   # kept alive: the kernel reads them
        for which, (values, dims) in enumerate(self._tables):
            if values is not None:
                self.lib.cf_set_table(self._kernel, which, _ptr(values), _ptr(dims))
        self._gas_table = None
        if sysm.real_gas and not sysm.cylinder_model.ideal_gas:
            self._gas_table = gas_table(sysm.cylinder_model.gas)   # kept alive as well
            self.lib.cf_set_gas_table(self._kernel, _ptr(self._gas_table))
        self.n = 1 + sysm.ndof
        self.nz = sysm.size
        self.size = self.lib.cf_state_size(self._kernel)
        ends = np.cumsum([STATE.size, self.n, self.n, self.n, self.nz]).tolist()   # arrays after the header
        if ends[-1] != self.size:
            raise KernelUnavailable(f"kernel state of {self.size} values, native.py expects {ends[-1]}")
        self._arrays = {name: slice(a, b) for name, a, b in zip(("x", "v", "a", "z"), ends, ends[1:])}
        width = np.dtype(float).itemsize
        self._offsets = [ends[0] * width, ends[1] * width]   # bytes from the state buffer's start to x and to v
        self._rows = np.zeros((MAX_ROWS, ROW.size))
        self._fail = np.zeros(FAIL.size)
        self._in = np.zeros(INPUT.size)
        self._out = np.zeros(OUTPUT.size)
        self._state = np.zeros(self.size)   # the state buffer of advance
        self._packed = None                  # the NewmarkState it holds, if any
        self._outputs_checked = False        # whether cf_outputs was seen to write every output
        self._count = ctypes.c_int(0)
        # addresses of the buffers that live as long as the kernel (ndarray.ctypes.data costs ~2 us)
        self._p_rows, self._p_fail, self._p_in, self._p_out, self._p_state = map(
            _ptr, (self._rows, self._fail, self._in, self._out, self._state))
        self._names = tuple(b.name for b in sysm.bearings)
        self._gas = sysm.cylinder_model.gas if sysm.real_gas else None

    def __del__(self):
        if getattr(self, "_kernel", None):
            self._free(self._kernel)
            self._kernel = None

    def _inputs(self) -> int:
        """Address of the input buffer, filled with the system's current inputs (INPUT's order), the
        cylinders' gas and the lines' gas."""
        sysm = self.system
        sysm.apply_inputs()
        lines = sysm.lines
        line_values = ((lines.suction.density, lines.suction.enthalpy, lines.suction.kappa, lines.discharge.density,
                        lines.discharge.enthalpy, lines.discharge.kappa) if lines is not None else _NO_LINES)
        self._in[:] = (*_input_values(sysm.inputs), *sysm.cylinder_gas[:2], *sysm.cylinder, *line_values)
        return self._p_in

    def _vectors(self, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """x, v as contiguous float arrays of this model's size (the kernel reads n values)."""
        x, v = np.ascontiguousarray(x, float), np.ascontiguousarray(v, float)
        if x.shape != (self.n,) or v.shape != (self.n,):
            raise ValueError(f"a state of {x.size} and {v.size} DOFs given to a model of {self.n}")
        return x, v

    # ------------------------------------------------------------------ for tests
    def equations(self, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(A, rhs) at X = x, V = v in system.py's order of unknowns and equations."""
        a, rhs = np.zeros((self.nz, self.nz)), np.zeros(self.nz)
        x, v = self._vectors(x, v)
        if self.lib.cf_equations(self._kernel, self._inputs(), _ptr(x), _ptr(v), _ptr(a), _ptr(rhs), self._p_fail):
            raise _failure(self._fail, self._names, gas=self._gas)
        nd = self.system.ndof   # kernel order: shaft first, then mechanism
        order = np.concatenate((nd + np.arange(12), np.arange(nd)))
        return a[np.ix_(order, order)], rhs[order]

    def solve(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Solution z of the system at (x, v), system.py's order."""
        z = np.zeros(self.nz)
        x, v = self._vectors(x, v)
        if self.lib.cf_solve(self._kernel, self._inputs(), _ptr(x), _ptr(v), _ptr(z), self._p_fail):
            raise _failure(self._fail, self._names, gas=self._gas)
        return z

    def evaluation_values(self, state: NewmarkState) -> list[float]:
        """The evaluation at a `NewmarkState` with the current inputs, as cf_outputs gives it
        (`Evaluation.flat`'s layout: the mechanism's and the gas's values, each bearing's film values)."""
        if state is self._packed:   # x and v where the state buffer holds them
            px, pv = self._p_state + self._offsets[0], self._p_state + self._offsets[1]
        else:
            x, v = self._vectors(state.x, state.v)
            px, pv = _ptr(x), _ptr(v)
        if not self._outputs_checked:   # once: every field of the record written by the kernel
            self._out[:] = np.nan
        if self.lib.cf_outputs(self._kernel, self._inputs(), px, pv, self._p_out, self._p_fail):
            raise _failure(self._fail, self._names, gas=self._gas)
        values = self._out.tolist()
        if not self._outputs_checked:
            unwritten = [name for name, value in zip(_OUTPUT_NAMES, values) if math.isnan(value)]
            if unwritten:
                raise KernelUnavailable(f"the kernel's cf_outputs did not compute {', '.join(unwritten)}")
            self._outputs_checked = True
        return values

    def evaluate(self, state: NewmarkState) -> Evaluation:
        """The evaluation at a `NewmarkState` with the current inputs (declarations.Evaluation)."""
        return Evaluation.from_flat(self.evaluation_values(state))

    # ------------------------------------------------------------------ state buffer
    def _pack(self, s: NewmarkState) -> None:
        """The state buffer for a `NewmarkState`, unless it holds it already (advance's last result)."""
        if s is self._packed:
            return
        buf = self._state
        buf[_HEADER] = (s.t, s.h, s.steps, s.rejected, s.iterations)
        for name, value in (("x", s.x), ("v", s.v), ("a", s.a), ("z", s.z)):
            buf[self._arrays[name]] = value
        self._packed = s

    def _unpack(self) -> NewmarkState:
        """The state buffer as a new `NewmarkState` (its own arrays: states are never changed in place)."""
        buf = self._state
        x, v, a, z = (buf[self._arrays[k]].copy() for k in ("x", "v", "a", "z"))
        t, h, steps, rejected, iterations = buf[_HEADER].tolist()
        self._packed = NewmarkState(t, x, v, a, z, h, int(steps), int(rejected), int(iterations))
        return self._packed

    # ------------------------------------------------------------------ integration
    def advance(self, state: NewmarkState, t_end: float, tracker: RevolutionTracker, per_step: dict) -> NewmarkState:
        """Integrate `state` to t_end (s); updates the `RevolutionTracker` and the model's per-step
        quantities (`per_step`: name -> list, each a field of the state buffer) as the Python
        integrator's per-step callback does; returns the new state. On failure nothing is changed
        and the Python integrator's exception is raised."""
        inputs = self._inputs()
        self._pack(state)
        buf, p_buf = self._state, self._p_state
        synced = [0.0] * _SYNCED_SIZE
        for slot, span in _SLOT_SPANS:
            value = getattr(tracker, slot.name) if slot.owner == "tracker" else per_step[slot.name]
            synced[span] = value if slot.size > 1 or slot.owner == "model" else (value,)   # a model slot: a list
        buf[_SYNCED] = synced   # raises where a slot's values had another length than its field
        rows = []
        while True:
            code = self.lib.cf_advance(self._kernel, inputs, p_buf, float(t_end), self._p_rows,
                                       MAX_ROWS, ctypes.byref(self._count), self._p_fail)
            rows += [(int(r[0]), *map(float, r[1:])) for r in self._rows[:self._count.value]]
            if code == Advance.DONE:
                break
            if code == Advance.FAILED:
                self._packed = None   # the buffer moved on to the last accepted step
                raise _failure(self._fail, self._names, self.control, self._gas)
        tracker.add_rows(rows)
        synced = buf[_SYNCED].tolist()
        for slot, span in _SLOT_SPANS:
            values = synced[span]
            if slot.owner == "model":
                per_step[slot.name][:] = values
            elif slot.size > 1:
                setattr(tracker, slot.name, values)
            else:
                setattr(tracker, slot.name, int(values[0]) if slot.integer else values[0])
        return self._unpack()
