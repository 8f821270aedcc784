"""The compiled Newmark kernel (newmark_kernel.c): build, load and drive it through ctypes.

The kernel integrates the same equations with the same algorithm as the Python modules (see the
C file's header); `CompressorModel` uses it when `integrator.engine = "native"` and falls back to
the Python integrator, with a warning, when it cannot be built or loaded. It is a plain shared
library (no Python API), compiled with the system C compiler: by build_fmu.py into the package
before it is packed into the FMU, otherwise on first use. The library's file name carries a hash
of the source and flags, so a stale binary is never loaded.
"""
import ctypes
from dataclasses import fields
import functools
import hashlib
import os
from pathlib import Path
import shlex
import shutil
import subprocess
import sys
import tempfile

import numpy as np

from .cache import user_cache
from .errors import ConvergenceError, InputError, MetalContactError
from .bearings import STIFFNESS_STEP
from .integrator import EASY_ITERATIONS, NewmarkState
from .system import MOTOR_SLOPE_STEP, Inputs

SOURCE = Path(__file__).with_name("newmark_kernel.c")
CFLAGS = ("-O2", "-std=c99", "-fPIC", "-shared")   # no -ffast-math: IEEE results and NaN checks

# the C file's configuration, input and state layouts (enums there), in the same order
CONFIG_KEYS = (
    "ndof", "crank_radius", "rod_length", "pin_offset", "piston_area", "piston_mass", "rod_mass",
    "rod_cm_from_crank_pin", "rod_inertia", "crank_mass", "crank_cm_offset", "polar_inertia",
    "synchronous_speed", "breakdown_torque", "breakdown_slip", "suction_pressure", "discharge_pressure",
    "shell_pressure", "polytropic_exponent", "clearance_volume", "max_volume", "unbalance", "unbalance_phase",
    *[f"{b}_{k}" for b in ("upper", "lower")
      for k in ("radius", "length", "clearance", "viscosity", "contact", "is_long", "is_fixed", "is_finite")],
    "upper_x_dof", "upper_y_dof", "lower_x_dof", "lower_y_dof",
    "crank_x_dof", "crank_y_dof", "crank_rot_x_dof", "crank_rot_y_dof", "motor_x_dof", "motor_y_dof",
    "newmark_gamma", "newmark_beta", "min_step", "max_step", "tolerance", "max_iterations", "heun",
    "tangent_refresh", "step_growth", "easy_iterations", "stiffness_step", "motor_slope_step",
)
INPUT_KEYS = tuple(f.name for f in fields(Inputs))   # crank_torque .. use_pressure_input, the C order
S_T, S_H, S_STEPS, S_REJECTED, S_ITER, S_TAN_STEP, S_HAS_TAN, S_T_TAN = range(8)
S_THETA0, S_REV_INDEX, S_REV_T_START, S_REV_HMIN, S_REV_PMAX, S_REV_RADIUS = 8, 9, 10, 11, 13, 15
S_LAST_T, S_LAST_THETA, S_STEP_HMIN, S_STEP_PMAX = 17, 18, 19, 21
S_TAN_DATA, HEADER = 23, 41   # tangent data (18 values), then the arrays X, V, a, z, X_tan, V_tan
ROW_SIZE, OUTPUT_SIZE, FAIL_SIZE = 10, 17, 9
LAYOUT = (len(CONFIG_KEYS), CONFIG_KEYS.index("upper_radius"), CONFIG_KEYS.index("lower_radius"),
          CONFIG_KEYS.index("upper_x_dof"), CONFIG_KEYS.index("newmark_gamma"), len(INPUT_KEYS),
          S_THETA0, S_REV_INDEX, S_REV_T_START, S_REV_HMIN, S_REV_PMAX, S_REV_RADIUS, S_LAST_T, S_LAST_THETA,
          S_STEP_HMIN, S_STEP_PMAX, S_TAN_DATA, HEADER, ROW_SIZE, OUTPUT_SIZE, FAIL_SIZE)
DONE, ROWS_FULL, FAILED = 0, 1, 2
FAILURES = {1: "eccentricity", 2: "contact", 3: "not converged", 4: "non-finite solution of the system",
            5: "singular matrix", 6: "crank pin out of reach of the connecting rod",
            7: "journal state is not finite"}
MAX_ROWS = 64


class KernelUnavailable(RuntimeError):
    """The compiled kernel could not be built or loaded here (the Python integrator still works)."""


@functools.cache
def library_name(platform=None):
    """File name of the compiled kernel for this source and these flags, on `platform` ("linux64",
    "win64", "darwin64"; default: this process's), which the name carries, since an FMU holds the
    kernel of each of its platforms side by side (read once, at import: the package's folder may
    be an FMU's that the host deletes while the module stays imported)."""
    if platform is None:
        platform = {"win32": "win64", "darwin": "darwin64"}.get(sys.platform, "linux64")
    digest = hashlib.sha256(SOURCE.read_bytes() + " ".join(CFLAGS).encode()).hexdigest()[:16]
    return f"newmark_kernel-{digest}-{platform}" + (".dll" if platform.startswith("win") else ".so")


library_name()   # now, while the source is surely there


def c_compiler():
    """The C compiler command: $CC (may carry arguments), else cc or gcc."""
    compiler = shlex.split(os.environ.get("CC", "")) or [shutil.which("cc") or shutil.which("gcc")]
    if compiler[0] is None:
        raise KernelUnavailable("no C compiler (cc or gcc) found to build the native kernel")
    return compiler


def build_kernel(dest_dir=None, prune=True):
    """Compile the kernel with the system C compiler ($CC, else cc or gcc) into dest_dir (default:
    the package) and return its path; with prune, binaries of earlier sources there are removed
    (not in the user cache, which several installed versions may share). The file is written under
    a temporary name and renamed, so parallel builds are safe."""
    dest = Path(dest_dir) if dest_dir is not None else SOURCE.parent
    compiler = c_compiler()
    dest.mkdir(parents=True, exist_ok=True)
    target = dest / library_name()
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=dest)
    os.close(fd)
    try:
        try:
            run = subprocess.run([*compiler, *CFLAGS, "-o", tmp, str(SOURCE), "-lm"], capture_output=True, text=True)
        except OSError as exc:   # CC names no program
            raise KernelUnavailable(f"cannot run the C compiler {compiler[0]!r}: {exc}") from exc
        if run.returncode != 0:
            raise KernelUnavailable(f"compiling {SOURCE.name} failed: {run.stderr.strip()[:2000]}")
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    if prune:
        for stale in dest.glob("newmark_kernel-*.so"):   # earlier sources' (unlinking a loaded one is safe)
            if stale != target:
                stale.unlink(missing_ok=True)
    return target


def _open(path):
    try:
        return ctypes.CDLL(str(path))
    except OSError as exc:
        raise KernelUnavailable(f"cannot load {path}: {exc}") from exc


def _find_or_build():
    """The kernel loaded from beside the source (build_fmu.py puts it there) or the user cache, else
    built into the first of them that is writable; a binary that does not load here (another
    platform) is rebuilt in the user cache."""
    problems = []
    for path in (SOURCE.parent / library_name(), user_cache() / library_name()):
        if path.is_file():
            try:
                return _open(path)
            except KernelUnavailable as exc:
                problems.append(str(exc))
    for dest, prune in ((SOURCE.parent, True), (user_cache(), False)):
        try:
            return _open(build_kernel(dest, prune))
        except OSError as exc:   # a read-only package folder: the user cache next
            problems.append(str(exc))
        except KernelUnavailable as exc:
            raise KernelUnavailable("; ".join(problems + [str(exc)])) from exc
    raise KernelUnavailable("; ".join(problems))


_LIBRARY = None


def load_library():
    """The loaded kernel (ctypes.CDLL), built on first use if no current binary exists."""
    global _LIBRARY
    if _LIBRARY is not None:
        return _LIBRARY
    lib = _find_or_build()
    ptr, dbl, i32 = ctypes.c_void_p, ctypes.c_double, ctypes.c_int
    lib.cf_new.restype = ptr
    lib.cf_new.argtypes = [ptr, i32, ptr, ptr, ptr, ptr, ptr]
    lib.cf_free.argtypes = [ptr]
    lib.cf_bearing_many.argtypes = [ptr, ptr, ptr, ptr, i32, ptr, ptr]
    lib.cf_set_table.argtypes = [ptr, i32, ptr, ptr]
    lib.cf_equations.argtypes = [ptr, ptr, ptr, ptr, ptr, ptr, ptr]
    lib.cf_solve.argtypes = [ptr, ptr, ptr, ptr, ptr, ptr]
    lib.cf_state_size.argtypes = [ptr]
    lib.cf_refresh_tangent.argtypes = [ptr, ptr, ptr, ptr]
    lib.cf_advance.argtypes = [ptr, ptr, ptr, dbl, ptr, i32, ptr, ptr]
    lib.cf_outputs.argtypes = [ptr, ptr, ptr, ptr, ptr, ptr]
    lib.cf_layout.argtypes = [ptr]
    layout = np.zeros(lib.cf_layout(None), dtype=np.intc)
    lib.cf_layout(layout.ctypes.data)
    if tuple(layout) != LAYOUT:
        raise KernelUnavailable(f"kernel layout {tuple(layout)} does not match native.py's {LAYOUT}")
    _LIBRARY = lib
    return lib


def _ptr(array):
    return array.ctypes.data


def bearing_config(bearing):
    """The 8 configuration values of a `JournalBearing`."""
    return [bearing.radius, bearing.length, bearing.clearance, bearing.viscosity, bearing.contact_thickness,
            float(bearing.model == "long"), float(bearing.region == "fixed"), float(bearing.model == "finite")]


def table_arrays(bearing):
    """(values, dims) of a finite bearing's impedance table as the kernel reads them (contiguous
    float64; dims = n_u, n_alpha, du, dalpha), else (None, None)."""
    table = bearing.table
    if table is None:
        return None, None
    values = np.ascontiguousarray(table.values, float)
    return values, np.array([table.n_u, table.n_alpha, table.du, table.dalpha], float)


def bearing_values(bearing, x, y, vx, vy, omega):
    """(fx, fy, K 2x2, C 2x2, h_min, p_max) of a `JournalBearing` by the kernel (for tests)."""
    out = bearing_values_many(bearing, [(x, y, vx, vy, omega)])[0]
    return out[0], out[1], out[2:6].reshape(2, 2), out[6:10].reshape(2, 2), out[10], out[11]


def bearing_values_many(bearing, states):
    """bearing_values at each row (x, y, vx, vy, omega) of `states` in one kernel call: an array of
    12 values per state (fx, fy, K row-major, C row-major, h_min, p_max)."""
    lib = load_library()
    cfg = np.array(bearing_config(bearing) + [STIFFNESS_STEP], float)
    states = np.ascontiguousarray(states, float).reshape(-1, 5)
    out, fail = np.zeros((len(states), 12)), np.zeros(FAIL_SIZE)
    values, dims = table_arrays(bearing)
    if lib.cf_bearing_many(_ptr(cfg), None if values is None else _ptr(values), None if dims is None else _ptr(dims),
                           _ptr(states), len(states), _ptr(out), _ptr(fail)):
        raise _failure(fail, (bearing.name, bearing.name))
    return out


def _failure(fail, names, control=None):
    """The exception the Python engine raises for the kernel's failure record; control is given
    for a failed advance (the record then has the time and step, and whether it came after an
    accepted step, where the Python engine raises the film's own error, or from rejected steps)."""
    kind, bearing, eps, film, contact, change, t, h, after_step = fail[:FAIL_SIZE]
    kind = int(kind)
    name = names[int(bearing)]
    if kind == 1:
        return MetalContactError(eps, name)
    if kind == 2:
        return MetalContactError(eps, name, film, contact)
    if control is None or after_step:   # not from a step: what the Python function raises
        if kind == 7:
            return InputError(f"{name}: {FAILURES[kind]}")
        return ValueError(FAILURES.get(kind, f"failure {kind}"))
    if kind == 3:
        what = (f"corrector did not converge in {control.max_iterations} iterations (last change "
                f"{change:.3g} x scale) at t = {t:.6g} s, h = {h:.3g} s")
    else:
        what = f"{name + ': ' if kind == 7 else ''}{FAILURES.get(kind, f'failure {kind}')} at t = {t:.6g} s, h = {h:.3g} s"
    return ConvergenceError(f"step rejected down to {0.5 * h:.3g} s < min_step {control.min_step:.3g} s: {what}")


class NativeKernel:
    """The kernel set up for one `CompressorSystem` and `StepControl`."""

    def __init__(self, system, control):
        self.lib = load_library()
        self.system = system
        self.control = control
        p, sysm = system.params, system
        mech, gas, shaft = sysm.mechanism, sysm.gas, sysm.shaft.rotor
        b0, b1 = (bearing_config(b) for b in sysm.bearings)
        values = {
            "ndof": sysm.ndof, "crank_radius": mech.rc, "rod_length": mech.l, "pin_offset": mech.hp,
            "piston_area": mech.area, "piston_mass": mech.mp, "rod_mass": mech.mcr, "rod_cm_from_crank_pin": mech.la,
            "rod_inertia": mech.icr, "crank_mass": mech.mc, "crank_cm_offset": mech.ec,
            "polar_inertia": sysm.polar_inertia, "synchronous_speed": sysm.motor.synchronous_speed,
            "breakdown_torque": sysm.motor.breakdown_torque, "breakdown_slip": sysm.motor.breakdown_slip,
            "suction_pressure": gas.ps, "discharge_pressure": gas.pd, "shell_pressure": gas.p_shell,
            "polytropic_exponent": gas.n, "clearance_volume": gas.v_clear, "max_volume": gas.v_max,
            "unbalance": p.motor_rotor.unbalance, "unbalance_phase": p.motor_rotor.unbalance_phase,
            **dict(zip(CONFIG_KEYS[CONFIG_KEYS.index("upper_radius"):], b0 + b1)),
            **dict(zip(CONFIG_KEYS[CONFIG_KEYS.index("upper_x_dof"):],
                       (*sysm.journal_dofs[0], *sysm.journal_dofs[1], *sysm.crank_dofs, *sysm.motor_dofs))),
            "newmark_gamma": control.gamma, "newmark_beta": control.beta, "min_step": control.min_step,
            "max_step": control.max_step, "tolerance": control.tolerance, "max_iterations": control.max_iterations,
            "heun": float(control.predictor == "heun"), "tangent_refresh": control.tangent_refresh,
            "step_growth": control.growth, "easy_iterations": EASY_ITERATIONS, "stiffness_step": STIFFNESS_STEP,
            "motor_slope_step": MOTOR_SLOPE_STEP,
        }
        cfg = [values[k] for k in CONFIG_KEYS]   # the C file's order, key by key
        self._cfg = np.array(cfg, float)
        self._matrices = [np.ascontiguousarray(m, float) for m in
                          (shaft.mass, shaft.stiffness, shaft.damping, shaft.gyroscopic)]
        self._scale = np.ascontiguousarray(sysm.scale, float)
        ctx = self.lib.cf_new(_ptr(self._cfg), len(cfg), *[_ptr(m) for m in self._matrices], _ptr(self._scale))
        if not ctx:
            raise KernelUnavailable("the kernel refused the configuration")
        self._ctx = ctypes.c_void_p(ctx)
        self._free = self.lib.cf_free
        self._tables = [table_arrays(b) for b in sysm.bearings]   # kept alive: the kernel reads them
        for which, (values, dims) in enumerate(self._tables):
            if values is not None:
                self.lib.cf_set_table(self._ctx, which, _ptr(values), _ptr(dims))
        self.n = 1 + sysm.ndof
        self.nz = sysm.size
        self.size = self.lib.cf_state_size(self._ctx)
        ends = np.cumsum([HEADER, self.n, self.n, self.n, self.nz, self.n, self.n]).tolist()   # arrays after the header
        if ends[-1] != self.size:
            raise KernelUnavailable(f"kernel state of {self.size} values, native.py expects {ends[-1]}")
        self._slots = {name: slice(a, b) for name, a, b in zip(("x", "v", "a", "z", "x_tan", "v_tan"), ends, ends[1:])}
        self._rows = np.zeros((MAX_ROWS, ROW_SIZE))
        self._fail = np.zeros(FAIL_SIZE)
        self._in = np.zeros(len(INPUT_KEYS))
        self._out = np.zeros(OUTPUT_SIZE)
        self._count = ctypes.c_int(0)
        # addresses of the buffers that live as long as the kernel (ndarray.ctypes.data costs ~2 us)
        self._p_rows, self._p_fail, self._p_in, self._p_out = map(_ptr, (self._rows, self._fail, self._in, self._out))
        self._names = tuple(b.name for b in sysm.bearings)
        self._cached = (None, None)    # (NewmarkState, its buffer with the tangent data)

    def __del__(self):
        if getattr(self, "_ctx", None):
            self._free(self._ctx)
            self._ctx = None

    def _inputs(self):
        """Address of the input buffer, filled with the system's current inputs."""
        inp = self.system.inputs
        self._in[:] = [float(getattr(inp, k)) for k in INPUT_KEYS]
        return self._p_in

    def _vectors(self, x, v):
        """x, v as contiguous float arrays of this model's size (the kernel reads n values)."""
        x, v = np.ascontiguousarray(x, float), np.ascontiguousarray(v, float)
        if x.shape != (self.n,) or v.shape != (self.n,):
            raise ValueError(f"a state of {x.size} and {v.size} DOFs given to a model of {self.n}")
        return x, v

    # ------------------------------------------------------------------ for tests
    def equations(self, x, v):
        """(A, rhs) at X = x, V = v in system.py's order of unknowns and equations."""
        a, rhs = np.zeros((self.nz, self.nz)), np.zeros(self.nz)
        x, v = self._vectors(x, v)
        kind = self.lib.cf_equations(self._ctx, self._inputs(), _ptr(x), _ptr(v), _ptr(a), _ptr(rhs), self._p_fail)
        if kind:
            raise _failure(self._fail, self._names)
        nd = self.system.ndof   # kernel order: shaft first, then mechanism
        order = np.concatenate((nd + np.arange(12), np.arange(nd)))
        return a[np.ix_(order, order)], rhs[order]

    def solve(self, x, v):
        """Solution z of the system at (x, v), system.py's order."""
        z = np.zeros(self.nz)
        x, v = self._vectors(x, v)
        if self.lib.cf_solve(self._ctx, self._inputs(), _ptr(x), _ptr(v), _ptr(z), self._p_fail):
            raise _failure(self._fail, self._names)
        return z

    def outputs(self, state):
        """(piston position m, velocity m/s, rod angle rad, cylinder pressure Pa, shaft torque N m,
        [(fx N, fy N, eccentricity, h_min m, p_max Pa, friction torque N m) per bearing]) at a `NewmarkState`."""
        x, v = self._vectors(state.x, state.v)
        if self.lib.cf_outputs(self._ctx, self._inputs(), _ptr(x), _ptr(v), self._p_out, self._p_fail):
            raise _failure(self._fail, self._names)
        values = self._out.tolist()
        return (*values[:5], [(*values[5:10], values[15]), (*values[10:15], values[16])])

    # ------------------------------------------------------------------ state buffer
    def _pack(self, s, inputs):
        """The kernel's state buffer for a `NewmarkState` (tangent data recomputed from tangent_at);
        inputs: the address from `_inputs`."""
        buf = np.zeros(self.size)
        buf[:S_THETA0] = (s.t, s.h, s.steps, s.rejected, s.iterations, s.tangent_step,
                          float(s.tangent_at is not None), s.tangent_at[0] if s.tangent_at else 0.0)
        for name, value in (("x", s.x), ("v", s.v), ("a", s.a), ("z", s.z)):
            buf[self._slots[name]] = value
        if s.tangent_at is not None:
            buf[self._slots["x_tan"]], buf[self._slots["v_tan"]] = s.tangent_at[1], s.tangent_at[2]
            if self.lib.cf_refresh_tangent(self._ctx, inputs, _ptr(buf), self._p_fail):
                raise _failure(self._fail, self._names)
        return buf

    def _unpack(self, buf):
        x, v, a, z, x_tan, v_tan = (buf[self._slots[k]] for k in ("x", "v", "a", "z", "x_tan", "v_tan"))
        at = (float(buf[S_T_TAN]), x_tan, v_tan) if buf[S_HAS_TAN] else None
        return NewmarkState(float(buf[S_T]), x, v, a, z, float(buf[S_H]), int(buf[S_STEPS]), int(buf[S_REJECTED]),
                            int(buf[S_ITER]), at, int(buf[S_TAN_STEP]))

    # ------------------------------------------------------------------ integration
    def advance(self, state, t_end, tracker, step_h_min, step_p_max):
        """Integrate `state` to t_end (s); updates the `RevolutionTracker` and the step extremes
        (lists of 2) as the Python integrator's per-step callback does; returns the new state.
        On failure nothing is changed and the Python integrator's exception is raised."""
        inputs = self._inputs()
        cached_state, cached_buf = self._cached
        buf = cached_buf.copy() if cached_state is state else self._pack(state, inputs)
        buf[S_THETA0], buf[S_REV_INDEX], buf[S_REV_T_START] = tracker.theta0, tracker.index, tracker.t_start
        buf[S_REV_HMIN:S_REV_HMIN + 2] = tracker.h_min
        buf[S_REV_PMAX:S_REV_PMAX + 2] = tracker.p_max
        buf[S_REV_RADIUS:S_REV_RADIUS + 2] = tracker.radius
        buf[S_LAST_T], buf[S_LAST_THETA] = tracker.last
        buf[S_STEP_HMIN:S_STEP_HMIN + 2] = step_h_min
        buf[S_STEP_PMAX:S_STEP_PMAX + 2] = step_p_max
        rows, p_buf = [], _ptr(buf)
        while True:
            code = self.lib.cf_advance(self._ctx, inputs, p_buf, float(t_end), self._p_rows,
                                       MAX_ROWS, ctypes.byref(self._count), self._p_fail)
            rows += [(int(r[0]), *map(float, r[1:])) for r in self._rows[:self._count.value]]
            if code == DONE:
                break
            if code == FAILED:
                raise _failure(self._fail, self._names, self.control)
        tracker.rows.extend(rows)
        tracker.index, tracker.t_start = int(buf[S_REV_INDEX]), float(buf[S_REV_T_START])
        tracker.h_min = [float(v) for v in buf[S_REV_HMIN:S_REV_HMIN + 2]]
        tracker.p_max = [float(v) for v in buf[S_REV_PMAX:S_REV_PMAX + 2]]
        tracker.radius = [float(v) for v in buf[S_REV_RADIUS:S_REV_RADIUS + 2]]
        tracker.last = (float(buf[S_LAST_T]), float(buf[S_LAST_THETA]))
        step_h_min[:] = [float(v) for v in buf[S_STEP_HMIN:S_STEP_HMIN + 2]]
        step_p_max[:] = [float(v) for v in buf[S_STEP_PMAX:S_STEP_PMAX + 2]]
        new = self._unpack(buf)
        self._cached = (new, buf)
        return new
