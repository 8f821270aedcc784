"""The compiled Newmark kernel (newmark_kernel.c): build, load and drive it through ctypes.

The kernel integrates the same equations with the same algorithm as the Python modules (see the
C file's header); `CompressorModel` uses it when `integrator.engine = "native"` and falls back to
the Python integrator, with a warning, when it cannot be built or loaded. It is a plain shared
library (no Python API), compiled with the system C compiler: by build_fmu.py into the package
before it is packed into the FMU, otherwise on first use. The library's file name carries a hash
of the source and flags, so a stale binary is never loaded.
"""
import ctypes
import hashlib
import os
from pathlib import Path
import shutil
import subprocess
import tempfile

import numpy as np

from .errors import ConvergenceError, InputError, MetalContactError
from .integrator import NewmarkState

SOURCE = Path(__file__).with_name("newmark_kernel.c")
CFLAGS = ("-O2", "-std=c99", "-fPIC", "-shared")   # no -ffast-math: IEEE results and NaN checks

# the C file's configuration, input and state layouts (enums there), in the same order
CONFIG_KEYS = (
    "ndof", "crank_radius", "rod_length", "pin_offset", "piston_area", "piston_mass", "rod_mass",
    "rod_cm_from_crank_pin", "rod_inertia", "crank_mass", "crank_cm_offset", "polar_inertia",
    "synchronous_speed", "breakdown_torque", "breakdown_slip", "suction_pressure", "discharge_pressure",
    "shell_pressure", "polytropic_exponent", "clearance_volume", "max_volume", "unbalance", "unbalance_phase",
    *[f"{b}_{k}" for b in ("upper", "lower")
      for k in ("radius", "length", "clearance", "viscosity", "contact", "is_long", "is_fixed")],
    "upper_x_dof", "upper_y_dof", "lower_x_dof", "lower_y_dof",
    "crank_x_dof", "crank_y_dof", "crank_rot_x_dof", "crank_rot_y_dof", "motor_x_dof", "motor_y_dof",
    "newmark_gamma", "newmark_beta", "min_step", "max_step", "tolerance", "max_iterations", "heun",
    "tangent_refresh", "step_growth",
)
INPUT_KEYS = ("crank_torque", "gas_pressure", "preload_x", "preload_y", "use_torque_input", "use_pressure_input")
S_T, S_H, S_STEPS, S_REJECTED, S_ITER, S_TAN_STEP, S_HAS_TAN, S_T_TAN = range(8)
S_THETA0, S_REV_INDEX, S_REV_T_START, S_REV_HMIN, S_REV_PMAX, S_REV_RADIUS = 8, 9, 10, 11, 13, 15
S_LAST_T, S_LAST_THETA, S_STEP_HMIN, S_STEP_PMAX = 17, 18, 19, 21
DONE, ROWS_FULL, FAILED = 0, 1, 2
FAILURES = {1: "eccentricity", 2: "contact", 3: "not converged", 4: "non-finite solution of the system",
            5: "singular matrix", 6: "crank pin out of reach of the connecting rod",
            7: "journal state is not finite", 8: "out of memory"}
MAX_ROWS = 64


class KernelUnavailable(RuntimeError):
    """The compiled kernel could not be built or loaded here (the Python integrator still works)."""


def library_name():
    """File name of the compiled kernel for this source and these flags."""
    digest = hashlib.sha256(SOURCE.read_bytes() + " ".join(CFLAGS).encode()).hexdigest()[:16]
    return f"newmark_kernel-{digest}.so"


def _candidates():
    """Where the library may be: beside the source (build_fmu.py puts it there), then a user cache."""
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "compressor-fmu"
    return [SOURCE.parent / library_name(), cache / library_name()]


def build_kernel(dest_dir=None):
    """Compile the kernel with the system C compiler into dest_dir (default: the package) and return
    its path; binaries of earlier sources there are removed. The file is written under a temporary
    name and renamed, so parallel builds are safe."""
    dest = Path(dest_dir) if dest_dir is not None else SOURCE.parent
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        raise KernelUnavailable("no C compiler (cc or gcc) found to build the native kernel")
    dest.mkdir(parents=True, exist_ok=True)
    target = dest / library_name()
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=dest)
    os.close(fd)
    try:
        run = subprocess.run([compiler, *CFLAGS, "-o", tmp, str(SOURCE), "-lm"], capture_output=True, text=True)
        if run.returncode != 0:
            raise KernelUnavailable(f"compiling {SOURCE.name} failed: {run.stderr.strip()[:2000]}")
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    for stale in dest.glob("newmark_kernel-*.so"):   # binaries of earlier sources (unlinking a loaded one is safe)
        if stale != target:
            stale.unlink(missing_ok=True)
    return target


_LIBRARY = None


def load_library():
    """The loaded kernel (ctypes.CDLL), built on first use if no current binary exists."""
    global _LIBRARY
    if _LIBRARY is not None:
        return _LIBRARY
    path = next((p for p in _candidates() if p.is_file()), None)
    if path is None:
        for dest in (SOURCE.parent, _candidates()[1].parent):
            try:
                path = build_kernel(dest)
                break
            except OSError:   # the package folder may be read-only: try the user cache
                continue
        else:
            raise KernelUnavailable("no writable folder to build the native kernel in")
    try:
        lib = ctypes.CDLL(str(path))
    except OSError as exc:
        raise KernelUnavailable(f"cannot load {path}: {exc}") from exc
    ptr, dbl, i32 = ctypes.c_void_p, ctypes.c_double, ctypes.c_int
    lib.cf_new.restype = ptr
    lib.cf_new.argtypes = [ptr, i32, ptr, ptr, ptr, ptr, ptr]
    lib.cf_free.argtypes = [ptr]
    lib.cf_bearing.argtypes = [ptr, dbl, dbl, dbl, dbl, dbl, ptr, ptr]
    lib.cf_equations.argtypes = [ptr, ptr, ptr, ptr, ptr, ptr, ptr]
    lib.cf_solve.argtypes = [ptr, ptr, ptr, ptr, ptr, ptr]
    lib.cf_state_size.argtypes = [ptr]
    lib.cf_refresh_tangent.argtypes = [ptr, ptr, ptr, ptr]
    lib.cf_advance.argtypes = [ptr, ptr, ptr, dbl, ptr, i32, ptr, ptr]
    lib.cf_outputs.argtypes = [ptr, ptr, ptr, ptr, ptr, ptr]
    layout = (lib.cf_config_count(), lib.cf_input_count(), lib.cf_state_header(), lib.cf_row_size(),
              lib.cf_output_size())
    if layout != (len(CONFIG_KEYS), len(INPUT_KEYS), S_STEP_PMAX + 2 + 18, 10, 15):
        raise KernelUnavailable(f"kernel layout {layout} does not match native.py")
    _LIBRARY = lib
    return lib


def _ptr(array):
    return array.ctypes.data


def bearing_config(bearing):
    """The 7 configuration values of a `JournalBearing`."""
    return [bearing.radius, bearing.length, bearing.clearance, bearing.viscosity, bearing.contact_thickness,
            float(bearing.model == "long"), float(bearing.region == "fixed")]


def bearing_values(bearing, x, y, vx, vy, omega):
    """(fx, fy, K 2x2, C 2x2, h_min, p_max) of a `JournalBearing` by the kernel (for tests)."""
    lib = load_library()
    cfg = np.array(bearing_config(bearing), float)
    out, fail = np.zeros(12), np.zeros(8)
    kind = lib.cf_bearing(_ptr(cfg), x, y, vx, vy, omega, _ptr(out), _ptr(fail))
    if kind:
        raise _failure(fail, (bearing.name, bearing.name))
    return out[0], out[1], out[2:6].reshape(2, 2), out[6:10].reshape(2, 2), out[10], out[11]


def _failure(fail, names, control=None):
    """The exception the Python integrator raises for the kernel's failure record."""
    kind, bearing, eps, film, contact, change, t, h = fail[:8]
    kind = int(kind)
    name = names[int(bearing)]
    if kind == 1:
        return MetalContactError(eps, name)
    if kind == 2:
        return MetalContactError(eps, name, film, contact)
    if kind == 7:
        return InputError(f"{name}: {FAILURES[kind]}")
    if kind == 3:
        iterations = f" in {control.max_iterations} iterations" if control else ""
        what = f"corrector did not converge{iterations} (last change {change:.3g} x scale) at t = {t:.6g} s, h = {h:.3g} s"
    else:
        what = f"{FAILURES.get(kind, f'failure {kind}')} at t = {t:.6g} s, h = {h:.3g} s"
    if control is None:
        return ConvergenceError(what)
    return ConvergenceError(f"step rejected down to {0.5 * h:.3g} s < min_step {control.min_step:.3g} s: {what}")


class NativeKernel:
    """The kernel set up for one `CompressorSystem` and `StepControl`."""

    def __init__(self, system, control):
        self.lib = load_library()
        self.system = system
        self.control = control
        p, sysm = system.params, system
        mech, gas, shaft = sysm.mechanism, sysm.gas, sysm.shaft.rotor
        cfg = [sysm.ndof, mech.rc, mech.l, mech.hp, mech.area, mech.mp, mech.mcr, mech.la, mech.icr, mech.mc,
               mech.ec, sysm.polar_inertia, sysm.motor.synchronous_speed, sysm.motor.breakdown_torque,
               sysm.motor.breakdown_slip, gas.ps, gas.pd, gas.p_shell, gas.n, gas.v_clear, gas.v_max,
               p.motor_rotor.unbalance, p.motor_rotor.unbalance_phase,
               *bearing_config(sysm.bearings[0]), *bearing_config(sysm.bearings[1]),
               *sysm.journal_dofs[0], *sysm.journal_dofs[1], *sysm.crank_dofs, *sysm.motor_dofs,
               control.gamma, control.beta, control.min_step, control.max_step, control.tolerance,
               control.max_iterations, float(control.predictor == "heun"), control.tangent_refresh,
               control.growth]
        self._cfg = np.array(cfg, float)
        self._matrices = [np.ascontiguousarray(m, float) for m in
                          (shaft.mass, shaft.stiffness, shaft.damping, shaft.gyroscopic)]
        self._scale = np.ascontiguousarray(sysm.scale, float)
        ctx = self.lib.cf_new(_ptr(self._cfg), len(cfg), *[_ptr(m) for m in self._matrices], _ptr(self._scale))
        if not ctx:
            raise KernelUnavailable("the kernel refused the configuration")
        self._ctx = ctypes.c_void_p(ctx)
        self._free = self.lib.cf_free
        self.n = 1 + sysm.ndof
        self.nz = sysm.size
        self.size = self.lib.cf_state_size(self._ctx)
        self._rows = np.zeros((MAX_ROWS, 10))
        self._fail = np.zeros(8)
        self._in = np.zeros(len(INPUT_KEYS))
        self._out = np.zeros(15)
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

    # ------------------------------------------------------------------ for tests
    def equations(self, x, v):
        """(A, rhs) at X = x, V = v in system.py's order of unknowns and equations."""
        a, rhs = np.zeros((self.nz, self.nz)), np.zeros(self.nz)
        x, v = np.ascontiguousarray(x, float), np.ascontiguousarray(v, float)
        kind = self.lib.cf_equations(self._ctx, self._inputs(), _ptr(x), _ptr(v), _ptr(a), _ptr(rhs), self._p_fail)
        if kind:
            raise _failure(self._fail, self._names)
        nd = self.system.ndof   # kernel order: shaft first, then mechanism
        order = np.concatenate((nd + np.arange(12), np.arange(nd)))
        return a[np.ix_(order, order)], rhs[order]

    def solve(self, x, v):
        """Solution z of the system at (x, v), system.py's order."""
        z = np.zeros(self.nz)
        x, v = np.ascontiguousarray(x, float), np.ascontiguousarray(v, float)
        if self.lib.cf_solve(self._ctx, self._inputs(), _ptr(x), _ptr(v), _ptr(z), self._p_fail):
            raise _failure(self._fail, self._names)
        return z

    def outputs(self, state):
        """(piston position m, velocity m/s, rod angle rad, cylinder pressure Pa, shaft torque N m,
        [(fx N, fy N, eccentricity, h_min m, p_max Pa) per bearing]) at a `NewmarkState`."""
        x, v = np.ascontiguousarray(state.x, float), np.ascontiguousarray(state.v, float)
        if self.lib.cf_outputs(self._ctx, self._inputs(), _ptr(x), _ptr(v), self._p_out, self._p_fail):
            raise _failure(self._fail, self._names)
        values = self._out.tolist()
        return (*values[:5], [tuple(values[5:10]), tuple(values[10:15])])

    # ------------------------------------------------------------------ state buffer
    def _pack(self, s, inputs):
        """The kernel's state buffer for a `NewmarkState` (tangent data recomputed from tangent_at);
        inputs: the address from `_inputs`."""
        n, nz = self.n, self.nz
        buf = np.zeros(self.size)
        head = S_STEP_PMAX + 2 + 18
        buf[:S_THETA0] = (s.t, s.h, s.steps, s.rejected, s.iterations, s.tangent_step,
                          float(s.tangent_at is not None), s.tangent_at[0] if s.tangent_at else 0.0)
        buf[head:head + n], buf[head + n:head + 2 * n], buf[head + 2 * n:head + 3 * n] = s.x, s.v, s.a
        buf[head + 3 * n:head + 3 * n + nz] = s.z
        if s.tangent_at is not None:
            buf[head + 3 * n + nz:head + 4 * n + nz] = s.tangent_at[1]
            buf[head + 4 * n + nz:head + 5 * n + nz] = s.tangent_at[2]
            if self.lib.cf_refresh_tangent(self._ctx, inputs, _ptr(buf), self._p_fail):
                raise _failure(self._fail, self._names)
        return buf

    def _unpack(self, buf):
        n, nz = self.n, self.nz
        head = S_STEP_PMAX + 2 + 18
        x, v, a = buf[head:head + n], buf[head + n:head + 2 * n], buf[head + 2 * n:head + 3 * n]
        z = buf[head + 3 * n:head + 3 * n + nz]
        at = None
        if buf[S_HAS_TAN]:
            at = (float(buf[S_T_TAN]), buf[head + 3 * n + nz:head + 4 * n + nz],
                  buf[head + 4 * n + nz:head + 5 * n + nz])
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
