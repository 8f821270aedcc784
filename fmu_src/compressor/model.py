"""A stateful compressor model: the coupled system, its integrator, and the outputs an engineer reads.

`CompressorModel` is what the FMU adapter and `simulate` both drive: set inputs, `advance_to(t)`,
read `outputs()`. Output names are the FMU's output variable names (SI units):

    crank_angle (rad, in [0, 2 pi), 0 = top dead centre), crank_angle_total (rad, continuous),
    crank_speed (rad/s), piston_position (m, from the crank axis), piston_velocity (m/s),
    rod_angle (rad), crank_center_x/_y (m), crank_tilt_x/_y (rad, about X and Y),
    {upper,lower}_x/_y (m, journal centre in its bearing: the orbit), _eccentricity (1),
    _force_x/_y (N, film force on the journal), _h_min (m), _p_max (Pa),
    _h_min_step/_p_max_step (extremes over the last advance), gas_force (N, on the piston along X),
    piston_side_force (N, cylinder wall on piston along Y), crank_pin_force_x/_y (N, rod on crank
    pin), applied_torque (N m), cylinder_pressure (Pa), {upper,lower}_friction_torque (N m, film +
    asperity friction torque on the journal, against the rotation), {upper,lower}_contact_force (N,
    asperity contact force on the journal), _contact_pressure_max (Pa, largest nominal contact
    pressure over the last advance), _film_parameter (h_min / sigma, smallest over the last
    advance), _contact_friction_torque (N m, the asperities' share), _contact_work (J, asperity
    friction work since the start: an Archard-type wear indicator).
"""
from __future__ import annotations

import math
from typing import Any
import warnings

import numpy as np

from .errors import InputError
from .integrator import NewmarkIntegrator, NewmarkState, StepControl
from .mechanism import I_FA, I_N
from .native import KernelUnavailable, NativeKernel
from .parameters import Parameters
from .results import SUMMARY_NAMES, RevolutionTracker
from .system import BEARING_NAMES, CompressorSystem, Inputs

BEARING_OUTPUTS = ("x", "y", "eccentricity", "force_x", "force_y", "h_min", "p_max", "h_min_step", "p_max_step")
CONTACT_OUTPUTS = ("contact_force", "contact_pressure_max", "film_parameter", "contact_friction_torque", "contact_work")
OUTPUT_NAMES = (
    "crank_angle", "crank_angle_total", "crank_speed", "piston_position", "piston_velocity", "rod_angle",
    "crank_center_x", "crank_center_y", "crank_tilt_x", "crank_tilt_y",
    *[f"{b}_{o}" for b in BEARING_NAMES for o in BEARING_OUTPUTS],
    "gas_force", "piston_side_force", "crank_pin_force_x", "crank_pin_force_y",
    "applied_torque", "cylinder_pressure",
    *[f"{b}_friction_torque" for b in BEARING_NAMES],
    *[f"{b}_{o}" for b in BEARING_NAMES for o in CONTACT_OUTPUTS],
)   # public: the FMU's output order; a new output goes at the end


def _check_finite(values, may_be_infinite=()):
    """InputError naming each saved-state entry ({name: number or sequence}) that is not finite (NaN
    for the names of `may_be_infinite`, whose +inf means no film seen yet)."""
    def bad_value(name, value):
        array = np.asarray(value, dtype=float)
        return np.any(np.isnan(array) | (array == -np.inf)) if name in may_be_infinite else not np.all(np.isfinite(array))
    bad = [name for name, value in values.items() if bad_value(name, value)]
    if bad:
        raise InputError(f"the saved state is not finite in {', '.join(bad)}: it is not a state of this model")


class CompressorModel:
    """Coupled compressor model with state; inputs in `self.system.inputs` (see `Inputs`)."""

    def __init__(self, params: Parameters, t0: float = 0.0) -> None:
        self.params = params
        self.system = CompressorSystem(params)
        self.integrator = NewmarkIntegrator(self.system, StepControl.from_parameters(params))
        self.kernel = None   # the compiled integrator, when integrator.engine = "native"
        self.kernel_problem = None   # why the native kernel asked for is not in use
        self._films_at = (None, None)   # (state, its film values) of the last outputs
        if params.integrator.engine == "native":
            try:
                self.kernel = NativeKernel(self.system, self.integrator.control)
            except KernelUnavailable as exc:
                self.kernel_problem = f"native kernel unavailable, using the Python integrator (~20x slower, benchmarks/run.py): {exc}"
                warnings.warn(self.kernel_problem, RuntimeWarning)
        self.t0 = t0
        self.reset()

    @property
    def inputs(self) -> Inputs:
        return self.system.inputs

    @property
    def time(self) -> float:
        return self.state.t

    def reset(self, t0: float | None = None) -> None:
        """Back to the initial conditions of the parameter set at time t0 (s)."""
        if t0 is not None:
            self.t0 = t0
        x0, v0 = self.system.initial_conditions()
        self.system.start_gas(x0, v0)
        self.state = self.integrator.initial_state(self.t0, x0, v0)
        self.tracker = RevolutionTracker(x0[0], self.t0)
        self._contact_work = [0.0, 0.0]
        self._contact_power = [f[9] * v0[0] for f in self._state_values(self.state)[5]]
        self._start_step_extremes()

    def _state_values(self, state):
        """(piston position, velocity, rod angle, cylinder pressure, shaft torque, per bearing
        (fx, fy, eccentricity, h_min, p_max, friction torque, contact force, contact pressure, film
        parameter, contact friction torque)) at `state` with the current inputs, SI units."""
        if self.kernel is not None:
            values = self.kernel.outputs(state)
        else:
            sysm = self.system
            kin = sysm.mechanism.kinematics(sysm.crank_state(state.x, state.v))
            q, dq, omega = state.x[1:], state.v[1:], state.v[0]
            films = [brg.film(q[i], q[j], dq[i], dq[j], omega)
                     for brg, (i, j) in zip(sysm.bearings, sysm.journal_dofs)]
            values = (kin.xb, kin.dxb, kin.alpha, sysm.cylinder_pressure(kin), sysm.torque(omega),
                      [(f.fx, f.fy, f.eccentricity, f.h_min, f.p_max, f.friction_torque, f.contact_force,
                        f.contact_pressure, f.film_parameter, f.contact_friction_torque) for f in films])
        self._films_at = (state, values[5])
        return values

    def _start_step_extremes(self):
        # films depend on the state only (not the inputs): those of the last outputs() if current
        at, films = self._films_at
        if at is not self.state:
            films = self._state_values(self.state)[5]
        self._step_h_min = [f[3] for f in films]
        self._step_p_max = [f[4] for f in films]
        self._step_contact_pressure = [f[7] for f in films]
        self._step_film_parameter = [f[8] for f in films]

    def _on_step(self, state):
        h = state.t - self.tracker.last[0]
        self.system.update_gas(state.x, state.v, h)
        q, dq, omega = state.x[1:], state.v[1:], state.v[0]
        extremes, orbits, contact = [], [], []
        for k, (brg, (i, j)) in enumerate(zip(self.system.bearings, self.system.journal_dofs)):
            h_min, p_max = brg.extremes(q[i], q[j], dq[i], dq[j], omega)
            force, pressure, film_parameter, torque = brg.contact_figures(q[i], q[j], omega)
            power = torque * omega   # trapezoidal rule over the step
            self._contact_work[k] += 0.5 * h * (self._contact_power[k] + power)
            self._contact_power[k] = power
            self._step_h_min[k] = min(self._step_h_min[k], h_min)
            self._step_p_max[k] = max(self._step_p_max[k], p_max)
            self._step_contact_pressure[k] = max(self._step_contact_pressure[k], pressure)
            self._step_film_parameter[k] = min(self._step_film_parameter[k], film_parameter)
            extremes.append((h_min, p_max))
            orbits.append(math.hypot(q[i], q[j]))
            contact.append((force, film_parameter, self._contact_work[k]))
        self.tracker.update(state.t, state.x[0], extremes, orbits, contact)

    def advance_to(self, t_end: float) -> None:
        """Integrate to t_end (s) with the current inputs held constant."""
        self.inputs.check()
        self._start_step_extremes()
        if self.kernel is not None:
            self.state = self.kernel.advance(self.state, t_end, self.tracker, self._per_step())
        else:
            self.state = self.integrator.advance(self.state, t_end, self._on_step)

    def _per_step(self) -> dict[str, list]:
        """The per-step quantities besides the tracker, by name (lists of 2, changed in place)."""
        return {"step_h_min": self._step_h_min, "step_p_max": self._step_p_max,
                "step_contact_pressure": self._step_contact_pressure,
                "step_film_parameter": self._step_film_parameter,
                "contact_work": self._contact_work, "contact_power": self._contact_power,
                "cylinder_gas": self.system.cylinder_gas}

    @property
    def engine(self) -> str:
        """The integrator in use: "native" (compiled kernel) or "python"."""
        return "native" if self.kernel is not None else "python"

    def output_values(self) -> list[float]:
        """All outputs at the current time in OUTPUT_NAMES order, SI units."""
        s, sysm = self.state, self.system
        xb, dxb, alpha, pressure, torque, films = self._state_values(s)
        x, v, z = s.x.tolist(), s.v.tolist(), s.z.tolist()   # Python floats: ~20x cheaper to index than numpy's
        q = x[1:]
        theta, (xc, yc, beta, gamma) = x[0], (q[k] for k in sysm.crank_dofs)   # as system.crank_state
        values = [theta % (2.0 * math.pi), theta, v[0], xb, dxb, alpha, xc, yc, beta, gamma]
        for k, ((fx, fy, eps, h_min, p_max, *_), (i, j)) in enumerate(zip(films, sysm.journal_dofs)):
            values += (q[i], q[j], eps, fx, fy, h_min, p_max, self._step_h_min[k], self._step_p_max[k])
        values += (sysm.gas.force(pressure), z[I_N], -z[I_FA], -z[I_FA + 1], torque, pressure)
        values += [film[5] for film in films]   # friction torques, film + asperities
        for k, film in enumerate(films):
            values += (film[6], self._step_contact_pressure[k], self._step_film_parameter[k], film[9],
                       self._contact_work[k])
        return [float(v) for v in values]

    def outputs(self) -> dict[str, float]:
        """All outputs at the current time as {name: SI value}."""
        return dict(zip(OUTPUT_NAMES, self.output_values(), strict=True))

    def revolutions(self) -> list[dict[str, float]]:
        """Completed revolutions as a list of dicts with the SUMMARY_NAMES keys."""
        return [dict(zip(SUMMARY_NAMES, r)) for r in self.tracker.rows]

    # ------------------------------------------------------------------ whole-state save/restore
    def snapshot(self) -> tuple:
        """A cheap in-memory copy of the whole state, for undoing a failed advance. Integrator states
        are never changed in place (each step makes a new one), so the current one is kept as is;
        revolution rows are only ever appended: their count is kept, not a copy."""
        tr = self.tracker
        return (self.state, len(tr.rows), {k: list(v) if isinstance(v, list) else v
                                           for k, v in vars(tr).items() if k != "rows"},
                {k: list(v) for k, v in self._per_step().items()}, dict(vars(self.inputs)))

    def restore(self, snap: tuple) -> None:
        """Back to a `snapshot` taken earlier in this run."""
        tr = self.tracker
        self.state, rows, tracked, per_step, inputs = snap
        vars(tr).update({k: list(v) if isinstance(v, list) else v for k, v in tracked.items()})
        del tr.rows[rows:]
        current = self._per_step()
        for key, values in per_step.items():
            current[key][:] = values
        for key, value in inputs.items():
            setattr(self.inputs, key, value)

    def get_state(self, with_history: bool = True) -> dict[str, Any]:
        """The whole internal state (integrator, step size, revolution tracker, inputs) as plain JSON
        types; with_history adds the completed revolutions, whose number grows with the run."""
        inp = self.inputs
        return {"integrator": self.state.to_dict(), "tracker": self.tracker.to_dict(with_history),
                **{k: [None if math.isinf(x) else x for x in v] for k, v in self._per_step().items()},
                "inputs": dict(vars(inp)), "t0": self.t0, "shaft": self._shaft_signature()}

    def _shaft_signature(self) -> list[int]:
        """[FE DOFs of the mesh, shaft coordinates]: a reduced shaft has as many coordinates on
        any mesh, so the size of X alone does not tell the mesh a state was saved with."""
        rotor = self.system.shaft.rotor
        return [rotor.full.ndof, rotor.ndof]

    def set_state(self, d: dict[str, Any]) -> None:
        """Restore a `get_state`; a state that does not fit (another mesh, a value that is not
        finite where the run has only finite values) raises and changes nothing."""
        state = NewmarkState.from_dict(d["integrator"])
        saved, own = list(d.get("shaft", ())), self._shaft_signature()
        if saved != own or len(state.x) != 1 + self.system.ndof:
            mesh, coordinates = own
            raise InputError(f"the saved state's shaft ({saved}: FE DOFs, coordinates) is not this model's "
                             f"({mesh} FE DOFs in {coordinates} coordinates): it was saved with another "
                             "shaft mesh or reduction")
        tracker = RevolutionTracker.from_dict(d["tracker"])
        current = self._per_step()
        per_step = {k: [math.inf if x is None else float(x) for x in d[k]] for k in current}
        for key, values in per_step.items():
            if len(values) != len(current[key]):
                raise InputError(f"the saved state's {key} has {len(values)} values, this model's "
                                 f"{len(current[key])}")
        gas = self.system.gas
        pressure, volume = per_step["cylinder_gas"][:2]
        if not (gas.suction_pressure <= pressure <= gas.discharge_pressure and volume > 0.0):
            raise InputError(f"the saved state's cylinder gas ({pressure!r} Pa, {volume!r} m^3) lies outside "
                             f"the valves' [{gas.suction_pressure}, {gas.discharge_pressure}] Pa or has no volume")
        inputs, t0 = dict(d["inputs"]), float(d["t0"])
        _check_finite({"integrator.t": state.t, "integrator.h": state.h, "integrator.x": state.x,
                       "integrator.v": state.v, "integrator.a": state.a, "integrator.z": state.z,
                       "tracker.theta0": tracker.theta0, "tracker.t_start": tracker.t_start,
                       "tracker.last": tracker.last, "tracker.p_max": tracker.p_max, "tracker.radius": tracker.radius,
                       "tracker.contact_force": tracker.contact_force, "tracker.work_start": tracker.work_start,
                       "tracker.last_work": tracker.last_work, "t0": t0, "tracker.h_min": tracker.h_min,
                       "tracker.film_parameter": tracker.film_parameter, **per_step},
                      may_be_infinite=("tracker.h_min", "tracker.film_parameter", "step_h_min", "step_film_parameter"))
        if set(inputs) != set(vars(self.inputs)):
            raise InputError(f"the saved state's inputs {sorted(inputs)} are not this model's")
        self.state, self.tracker, self.t0 = state, tracker, t0
        for key, values in per_step.items():
            current[key][:] = values
        for key, value in inputs.items():
            setattr(self.inputs, key, value)

