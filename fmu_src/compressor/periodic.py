"""Operating points: the compressor run revolution by revolution until its revolutions repeat.

`operating_point` advances the model from its initial conditions (or from an earlier point's
state: a warm start, as a sweep over neighbouring points can take) in steps of `output_interval`,
its outputs sampled as `simulate` samples them. After each completed revolution it compares the
revolution with the preceding one: the relative change of the mean speed, the mass flow (real gas),
the shaft power and each bearing's h_min and p_max. Once every change is below its `Periodicity`
tolerance the point has converged, and its figures are that last revolution's.

Why these tolerances: a periodic state repeats only to the step control's noise, since the
error-controlled steps fall differently in each revolution. Measured revolution to revolution
once settled (table1 / lbp_r134a): mean speed 2e-7 / 2e-6, shaft power 1e-4 / 2e-4, mass flow - /
7e-4, h_min 1e-4 / 2e-4, p_max 1.7e-3 / 6e-3. The defaults sit above that noise, at the
integrator's own accuracy targets for the films (h_min 1e-3, p_max 1e-2, docs/model.md), and
table1 converges in 5 revolutions of its start from the guessed orbit (a 1 s run has ~50).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from .declarations import BEARINGS
from .parameters import Parameters
from .simulation import SimulationResult, model_at

if TYPE_CHECKING:
    from os import PathLike

    from .model import CompressorModel


@dataclass(frozen=True)
class Periodicity:
    """When revolutions repeat: the largest relative change from one revolution to the next of the
    mean speed, the mass flow, the shaft power and each bearing's h_min and p_max (1); and the caps,
    the most revolutions and the most simulated time (s) to run (a crank that stalls completes
    none), past which the point is returned unconverged."""

    mean_speed: float = 1e-5
    mass_flow: float = 2e-3
    shaft_power: float = 1e-3
    h_min: float = 1e-3
    p_max: float = 1e-2
    max_revolutions: int = 60
    max_time: float = 5.0

    def changes(self, previous: dict[str, float], last: dict[str, float]) -> dict[str, float]:
        """The relative change of each compared quantity between two revolutions' figures (0 where
        both are 0: the polytropic cylinder's mass flow)."""
        return {name: _relative(previous[name], last[name]) for name in self.compared()}

    def compared(self) -> tuple[str, ...]:
        """The compared quantities' names, as in `revolution_values`."""
        return ("mean_speed", "mass_flow", "shaft_power",
                *(f"{b}_{k}" for b in BEARINGS for k in ("h_min", "p_max")))

    def tolerance(self, name: str) -> float:
        """The tolerance of a compared quantity."""
        return getattr(self, name.split("_", 1)[1] if name.startswith(BEARINGS) else name)


def _relative(a: float, b: float) -> float:
    scale = max(abs(a), abs(b))
    return abs(b - a) / scale if scale > 0.0 else 0.0


@dataclass
class OperatingPoint:
    """A computed operating point: whether it converged, the completed revolutions it took, the
    last revolution's summary row (declarations.SUMMARY_FIELDS' names) and performance figures
    (declarations.RevolutionFigures' names), the last changes (relative, `Periodicity.compared`),
    the run's samples and revolutions (`SimulationResult`), and the model's state at the end (for a
    warm start of the next point)."""

    converged: bool
    revolutions: int
    row: dict[str, float]
    figures: dict[str, float]
    changes: dict[str, float]
    result: SimulationResult
    state: dict[str, Any] = field(repr=False)


def revolution_values(model: CompressorModel) -> dict[str, float]:
    """The compared quantities of the model's last completed revolution."""
    row = model.revolutions()[-1]
    figures = model.revolution_figures()
    return {"mean_speed": row["mean_speed"], "mass_flow": figures.mass_flow, "shaft_power": figures.shaft_power,
            **{f"{b}_{k}": row[f"{b}_{k}"] for b in BEARINGS for k in ("h_min", "p_max")}}


def operating_point(params: Parameters | str | PathLike, periodicity: Periodicity = Periodicity(),
                    output_interval: float = 1e-4, start: OperatingPoint | None = None,
                    inputs: dict[str, Any] | None = None) -> OperatingPoint:
    """The periodic state of the compressor of `params` (a `Parameters` set or a set's name or path)
    with its inputs held (`inputs`: {name: value} on the parameter set's own), from its initial
    conditions or from `start`'s end state (the same shaft; other parameters or inputs allowed)."""
    model = model_at(params, inputs)
    if start is not None:
        held = dict(vars(model.inputs))
        model.set_state(start.state)
        for key, value in held.items():   # this point's inputs, not the state's
            setattr(model.inputs, key, value)
    times, rows = [model.time], [model.outputs()]
    completed = len(model.tracker.rows)
    previous, changes, converged, counted = None, {}, False, 0
    t_cap = times[0] + periodicity.max_time
    while counted < periodicity.max_revolutions and times[-1] < t_cap - 1e-12:
        t = times[-1] + output_interval
        model.advance_to(t)
        times.append(t)
        rows.append(model.outputs())
        if len(model.tracker.rows) == completed:
            continue
        completed = len(model.tracker.rows)
        counted += 1
        last = revolution_values(model)
        if previous is not None:
            changes = periodicity.changes(previous, last)
            if all(changes[name] <= periodicity.tolerance(name) for name in changes):
                converged = True
                break
        previous = last
    result = SimulationResult.from_samples(times, rows, model)
    return OperatingPoint(converged, counted, model.revolutions()[-1], model.revolution_figures()._asdict(),
                          changes, result, model.get_state(with_history=False))
