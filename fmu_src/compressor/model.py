"""A stateful compressor model: the coupled system, its integrator, and the outputs an engineer reads.

`CompressorModel` is what the FMU adapter and `simulate` both drive: set inputs, `advance_to(t)`,
read `outputs()`. The outputs are declared in compressor.declarations (OUTPUTS: name, unit,
description and where each is computed); their names are the FMU's output variables (SI units).
`output_values` gathers them in that order from three places: the integrator's state (read here,
`state_outputs`, the same for both engines), the engine's evaluation at the state (the kernel's
cf_outputs, or system.evaluate: the mechanism's and the gas's values and each bearing's
`FilmValues`), the model's per-step slots (declarations.SLOTS of owner "model": the extremes over
the last advance, the asperity friction work), and the last completed revolution's performance
(performance.py: mass flow, powers, efficiencies).
"""
from __future__ import annotations

from itertools import chain
import math
from operator import itemgetter
from typing import Any
import warnings

import numpy as np

from .declarations import (BEARINGS, OUTPUT_NAMES, OUTPUTS, SUMMARY_NAMES, CylinderGas, Evaluation, FilmValues,
                           RevolutionFigures, SLOTS, slots)
from .errors import InputError
from .integrator import NewmarkIntegrator, NewmarkState, StepControl
from .mechanism import I_FA, I_N
from .native import KernelUnavailable, NativeKernel
from .parameters import Parameters
from .performance import revolution_figures
from .results import TRACKED, RevolutionTracker
from .system import CompressorSystem, Inputs

__all__ = ["CompressorModel", "OUTPUT_NAMES", "SUMMARY_NAMES"]

TWO_PI = 2.0 * math.pi
PER_STEP = slots("model")   # the model's per-step slots, in the state buffer's order

# the outputs read off the state, in the order `CompressorModel.state_outputs` returns them
STATE_OUTPUTS = ("crank_angle", "crank_angle_total", "crank_speed", "crank_center_x", "crank_center_y", "crank_tilt_x",
                 "crank_tilt_y", *(f"{b}_{k}" for b in BEARINGS for k in ("x", "y")), "piston_side_force",
                 "crank_pin_force_x", "crank_pin_force_y")


def _output_plan() -> itemgetter:
    """The getter that takes the FMU's outputs, in OUTPUT_NAMES order, from the list state outputs +
    evaluation values (engine fields, then each bearing's film values) + per-step slot values;
    ImportError naming the outputs whose place is not found (a declaration without its computation)."""
    engine = [f for f in Evaluation._fields if f != "films"]
    places, at = {}, 0
    for name in STATE_OUTPUTS:
        places[("state", name, None)], at = at, at + 1
    for name in engine:
        places[("engine", name, None)], at = at, at + 1
    for k in range(len(BEARINGS)):
        for name in FilmValues._fields:
            places[("film", name, k)], at = at, at + 1
    for slot in PER_STEP:
        for k in range(slot.size):
            places[("slot", slot.name, k)], at = at, at + 1
    for name in RevolutionFigures._fields:
        places[("revolution", name, None)], at = at, at + 1
    wanted, missing = [], []
    for out in OUTPUTS:
        kind, field = out.declaration.computed, out.declaration.field or out.declaration.name
        key = (kind, out.name, None) if kind in ("state", "engine", "revolution") else (kind, field, out.bearing)
        if key not in places:
            missing.append(f"{out.name} ({kind} {field})")
        wanted.append(places.get(key))
    computed = {n for kind, n, _ in places if kind == "state"}
    declared = {o.name for o in OUTPUTS if o.declaration.computed == "state"}
    if missing or computed != declared:
        raise ImportError(f"model.py has no computation of the declared outputs {missing}; state outputs computed "
                          f"but not declared: {sorted(computed - declared)}")
    return itemgetter(*wanted)


_OUTPUT_ORDER = _output_plan()


def _check_finite(values: dict[str, Any], may_be_infinite: tuple[str, ...] = ()) -> None:
    """InputError naming each saved-state entry ({name: number or sequence}) that is not finite (NaN
    for the names of `may_be_infinite`, whose +inf means no film seen yet)."""
    def bad_value(name, value):
        array = np.asarray(value, dtype=float)
        return np.any(np.isnan(array) | (array == -np.inf)) if name in may_be_infinite else not np.all(np.isfinite(array))
    bad = [name for name, value in values.items() if bad_value(name, value)]
    if bad:
        raise InputError(f"the saved state is not finite in {', '.join(bad)}: it is not a state of this model")


class CompressorModel:
    """Coupled compressor model with state; inputs in `self.system.inputs` (see `Inputs`). It keeps
    the completed revolutions' summary rows (`revolutions`): all of them, or the last
    `keep_revolutions` (an FMU keeps one: its memory stays flat however long it runs)."""

    def __init__(self, params: Parameters, t0: float = 0.0, keep_revolutions: int | None = None) -> None:
        self.params = params
        self.keep_revolutions = keep_revolutions
        self.system = CompressorSystem(params)
        self.integrator = NewmarkIntegrator(self.system, StepControl.from_parameters(params))
        self.kernel = None   # the compiled integrator, when integrator.engine = "native"
        self.kernel_problem = None   # why the native kernel asked for is not in use
        self._evaluated = (None, None)   # (state, its evaluation values) of the last evaluation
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
        self.system.start_gas(self.t0, x0, v0)
        self.state = self.integrator.initial_state(self.t0, x0, v0)
        self.tracker = RevolutionTracker(x0[0], self.t0, self.keep_revolutions)
        films = self._films(self.state)
        # the per-step slots (lists changed in place; the gas is the system's)
        self.per_step = {"step_h_min": [f.h_min for f in films], "step_p_max": [f.p_max for f in films],
                         "contact_work": [0.0, 0.0], "contact_power": [f.contact_friction_torque * v0[0] for f in films],
                         "step_contact_pressure": [f.contact_pressure for f in films],
                         "step_film_parameter": [f.film_parameter for f in films],
                         "cylinder_gas": self.system.cylinder_gas, "cylinder": self.system.cylinder,
                         "cylinder_totals": self.system.cylinder_totals, "shaft_power": self.system.shaft_power}
        if list(self.per_step) != [slot.name for slot in PER_STEP]:   # declarations.SLOTS of owner "model"
            raise RuntimeError(f"model.py keeps the per-step values {list(self.per_step)}, declarations.SLOTS "
                               f"{[slot.name for slot in PER_STEP]}")
        self._slot_lists = list(self.per_step.values())
        self._figures = (None, RevolutionFigures(*[0.0] * len(RevolutionFigures._fields)))

    def evaluation_values(self, state: NewmarkState) -> list[float]:
        """The engine's evaluation at `state` with the current inputs, as one list: the
        declarations.EVALUATION_FIELDS, then each bearing's film values (the kernel's cf_outputs)."""
        if self.kernel is not None:
            values = self.kernel.evaluation_values(state)
        else:
            values = self.system.evaluate(state.x, state.v).flat()
        self._evaluated = (state, values)
        return values

    def evaluate(self, state: NewmarkState) -> Evaluation:
        """The engine's evaluation at `state` with the current inputs (declarations.Evaluation)."""
        return Evaluation.from_flat(self.evaluation_values(state))

    def _films(self, state: NewmarkState) -> tuple[FilmValues, ...]:
        """Each bearing's `FilmValues` at `state` (the films depend on the state, not the inputs:
        those of the last evaluation if it was of this state)."""
        at, values = self._evaluated
        return Evaluation.from_flat(values if at is state else self.evaluation_values(state)).films

    def _start_step_extremes(self) -> None:
        films, ps = self._films(self.state), self.per_step
        ps["step_h_min"][:] = [f.h_min for f in films]
        ps["step_p_max"][:] = [f.p_max for f in films]
        ps["step_contact_pressure"][:] = [f.contact_pressure for f in films]
        ps["step_film_parameter"][:] = [f.film_parameter for f in films]

    def _on_step(self, state: NewmarkState) -> None:
        h = state.t - self.tracker.last_t
        self.system.update_gas(state.t, state.x, state.v, h)
        q, dq, omega = state.x[1:], state.v[1:], state.v[0]
        ps = self.per_step
        extremes, orbits, contact = [], [], []
        for k, (brg, (i, j)) in enumerate(zip(self.system.bearings, self.system.journal_dofs)):
            h_min, p_max = brg.extremes(q[i], q[j], dq[i], dq[j], omega)
            force, pressure, film_parameter, torque = brg.contact_figures(q[i], q[j], omega)
            power = torque * omega   # trapezoidal rule over the step
            ps["contact_work"][k] += 0.5 * h * (ps["contact_power"][k] + power)
            ps["contact_power"][k] = power
            ps["step_h_min"][k] = min(ps["step_h_min"][k], h_min)
            ps["step_p_max"][k] = max(ps["step_p_max"][k], p_max)
            ps["step_contact_pressure"][k] = max(ps["step_contact_pressure"][k], pressure)
            ps["step_film_parameter"][k] = min(ps["step_film_parameter"][k], film_parameter)
            extremes.append((h_min, p_max))
            orbits.append(math.hypot(q[i], q[j]))
            contact.append((force, film_parameter, ps["contact_work"][k]))
        self.tracker.update(state.t, state.x[0], extremes, orbits, contact, self.system.cylinder_totals)

    def advance_to(self, t_end: float) -> None:
        """Integrate to t_end (s) with the current inputs held constant."""
        self.inputs.check()
        self.system.apply_inputs()
        self.system.forget_guess()   # each advance from its state alone: a replay after a restore is bit for bit
        self._start_step_extremes()
        if self.kernel is not None:
            self.state = self.kernel.advance(self.state, t_end, self.tracker, self.per_step)
        else:
            self.state = self.integrator.advance(self.state, t_end, self._on_step)

    @property
    def engine(self) -> str:
        """The integrator in use: "native" (compiled kernel) or "python"."""
        return "native" if self.kernel is not None else "python"

    def state_outputs(self, state: NewmarkState) -> list[float]:
        """The outputs read off the integrator's state, in STATE_OUTPUTS order (SI)."""
        sysm = self.system
        x, v, z = state.x.tolist(), state.v.tolist(), state.z.tolist()   # Python floats: ~20x cheaper to index than numpy's
        q = x[1:]
        theta, (xc, yc, beta, gamma) = x[0], (q[k] for k in sysm.crank_dofs)   # as system.crank_state
        (ux, uy), (lx, ly) = ((q[i], q[j]) for i, j in sysm.journal_dofs)
        return [theta % TWO_PI, theta, v[0], xc, yc, beta, gamma, ux, uy, lx, ly, z[I_N], -z[I_FA], -z[I_FA + 1]]

    def revolution_figures(self) -> RevolutionFigures:
        """The last completed revolution's performance (performance.py); zeros before the first."""
        rows, sysm = self.tracker.rows, self.system
        if not rows:
            return RevolutionFigures(*[0.0] * len(RevolutionFigures._fields))
        row, figures = self._figures
        if row is not rows[-1]:   # computed once per row
            gas = sysm.cylinder_model.gas if sysm.real_gas else None
            figures = revolution_figures(dict(zip(SUMMARY_NAMES, rows[-1])), gas, sysm.gas.swept)
            self._figures = (rows[-1], figures)
        return figures

    def output_values(self) -> list[float]:
        """All outputs at the current time in OUTPUT_NAMES order, SI units."""
        s = self.state
        flat = (self.state_outputs(s) + self.evaluation_values(s) + list(chain.from_iterable(self._slot_lists))
                + list(self.revolution_figures()))
        return [float(v) for v in _OUTPUT_ORDER(flat)]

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
        of the revolution rows, what the tracker needs to go back (RevolutionTracker.mark)."""
        tr = self.tracker
        return (self.state, tr.mark(), [_copied(getattr(tr, slot.name)) for slot in TRACKED],
                [list(values) for values in self._slot_lists], dict(vars(self.inputs)))

    def restore(self, snap: tuple) -> None:
        """Back to a `snapshot` taken earlier in this run."""
        tr = self.tracker
        self.state, rows, tracked, per_step, inputs = snap
        for slot, value in zip(TRACKED, tracked):
            setattr(tr, slot.name, _copied(value))
        tr.back_to(rows)
        for current, values in zip(self._slot_lists, per_step):
            current[:] = values
        for key, value in inputs.items():
            setattr(self.inputs, key, value)

    def get_state(self, with_history: bool = True) -> dict[str, Any]:
        """The whole internal state (integrator, step size, revolution tracker, per-step slots,
        inputs) as plain JSON types; with_history adds the completed revolutions, whose number grows
        with the run."""
        return {"integrator": self.state.to_dict(), "tracker": self.tracker.to_dict(with_history),
                **{k: [None if math.isinf(x) else x for x in v] for k, v in self.per_step.items()},
                "inputs": dict(vars(self.inputs)), "t0": self.t0, "shaft": self._shaft_signature()}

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
        tracker = RevolutionTracker.from_dict(d["tracker"], self.keep_revolutions)
        per_step = {slot.name: [math.inf if x is None else float(x) for x in d[slot.name]] for slot in PER_STEP}
        for slot in PER_STEP:
            if len(per_step[slot.name]) != slot.size:
                raise InputError(f"the saved state's {slot.name} has {len(per_step[slot.name])} values, this model's "
                                 f"{slot.size}")
        inputs, t0 = dict(d["inputs"]), float(d["t0"])
        if set(inputs) != set(vars(self.inputs)):
            raise InputError(f"the saved state's inputs {sorted(inputs)} are not this model's")
        if self.system.real_gas:   # the real gas's record; the polytropic slot is not in use then
            gas = CylinderGas(*per_step["cylinder"])
            if not (gas.mass > 0.0 and gas.volume > 0.0 and gas.time == state.t and gas.valve_mode in (0, 1, 2)):
                raise InputError(f"the saved state's real-gas cylinder (mass {gas.mass!r} kg, volume {gas.volume!r} m^3 "
                                 f"at {gas.time!r} s, valves {gas.valve_mode!r}) is not a gas at the state's time "
                                 f"{state.t!r} s")
        else:   # a pressure the valves hold at the lines at the next step
            pressure, volume = per_step["cylinder_gas"][:2]
            if not (pressure > 0.0 and volume > 0.0):
                raise InputError(f"the saved state's cylinder gas ({pressure!r} Pa, {volume!r} m^3) has no pressure "
                                 "or no volume")
        _check_finite({"integrator.t": state.t, "integrator.h": state.h, "integrator.x": state.x,
                       "integrator.v": state.v, "integrator.a": state.a, "integrator.z": state.z, "t0": t0,
                       **{f"tracker.{slot.name}": getattr(tracker, slot.name) for slot in TRACKED}, **per_step},
                      may_be_infinite=tuple(("tracker." if slot.owner == "tracker" else "") + slot.name
                                            for slot in SLOTS if slot.unbounded))
        self.state, self.tracker, self.t0 = state, tracker, t0
        for slot in PER_STEP:
            self.per_step[slot.name][:] = per_step[slot.name]
        for key, value in inputs.items():
            setattr(self.inputs, key, value)


def _copied(value: Any) -> Any:
    """A slot's value as a snapshot keeps it: a list copied, a number as is."""
    return list(value) if isinstance(value, list) else value
