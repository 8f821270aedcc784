"""Per-revolution reductions: of every accepted integration step (`RevolutionTracker`, the model's
summary rows) and of sampled output series (revolution index per sample, extremes and mean speed
per revolution, means over a window). Angles in rad, times in s, SI values.

A revolution is counted from an origin angle: the run's first crank angle (revolutions of the run)
or bottom dead centre, `BDC` = pi (crank angle 0 is top dead centre), for figures that must not
split the load peak near TDC.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
import math
from typing import Any

import numpy as np

from .declarations import SUMMARY_NAMES, TOTAL_FIELDS, slots

BDC = math.pi
# Newton iterations for a passage time on the cubic Hermite (quadratic convergence from the
# chord's estimate, a few percent of a sample interval off: 4 reach the rounding)
HERMITE_ITERATIONS = 4
TRACKED = slots("tracker")   # the tracker's attributes: declarations.SLOTS of owner "tracker"
NO_TOTALS = (0.0,) * len(TOTAL_FIELDS)


def _json(value: float) -> float | None:
    return None if math.isinf(value) else value   # strict JSON has no Infinity


class RevolutionTracker:
    """Per-revolution extremes from every accepted integration step (not only output samples):
    per bearing the minimum film, peak pressure and largest orbit radius, the largest asperity
    contact force, the smallest film parameter h_min / sigma and the asperity friction work (J,
    from the accumulated work, interpolated to the revolution's ends), and what the cylinder and the
    shaft exchanged over it (declarations.TOTAL_FIELDS, from their totals since the start,
    interpolated the same way). Its attributes are the
    declarations.SLOTS of owner "tracker" (the revolution in progress) and `rows`, the completed
    revolutions (declarations.SUMMARY_NAMES): all of them, or with `keep` the last `keep` only,
    so that a long run (an FMU's) holds a fixed amount of memory."""

    def __init__(self, theta0: float, t0: float, keep: int | None = None) -> None:
        self.theta0 = theta0
        self.keep = keep
        self.rows: list[tuple] = []
        self.last_t, self.last_theta = t0, theta0
        self.last_work = [0.0, 0.0]
        self.last_totals = list(NO_TOTALS)
        self._start(0, t0, [0.0, 0.0], NO_TOTALS)

    def _start(self, index: int, t: float, work: list[float], totals: Sequence[float]) -> None:
        self.rev_index, self.rev_t_start = index, t
        self.rev_h_min = [math.inf, math.inf]
        self.rev_p_max = [0.0, 0.0]
        self.rev_radius = [0.0, 0.0]
        self.rev_contact_force = [0.0, 0.0]
        self.rev_film_parameter = [math.inf, math.inf]
        self.rev_work_start = list(work)
        self.rev_totals_start = list(totals)

    def update(self, t: float, theta: float, extremes: Sequence[tuple[float, float]], orbits: Sequence[float],
               contact: Sequence[tuple[float, float, float]] = ((0.0, math.inf, 0.0), (0.0, math.inf, 0.0)),
               totals: Sequence[float] = NO_TOTALS) -> None:
        """Add an accepted step: extremes = [(h_min m, p_max Pa)], orbit radii (m) and contact =
        [(contact force N, film parameter, accumulated contact work J)] per bearing, and the cylinder's
        and shaft's totals since the start (declarations.TOTAL_FIELDS)."""
        index = int(math.floor((theta - self.theta0) / (2.0 * math.pi)))
        if index > self.rev_index:
            # crossing time by linear interpolation of theta between the two steps
            t_prev, theta_prev = self.last_t, self.last_theta
            fraction = (self.theta0 + 2.0 * math.pi * index - theta_prev) / (theta - theta_prev)
            t_cross = t_prev + (t - t_prev) * fraction
            work = [w0 + (c[2] - w0) * fraction for w0, c in zip(self.last_work, contact)]
            crossed = [a + (b - a) * fraction for a, b in zip(self.last_totals, totals)]
            self.add_rows([(self.rev_index, self.rev_t_start, t_cross, 2.0 * math.pi / (t_cross - self.rev_t_start),
                            *[v for k in range(2) for v in (self.rev_h_min[k], self.rev_p_max[k], self.rev_radius[k])],
                            *[v for k in range(2) for v in (self.rev_contact_force[k], self.rev_film_parameter[k],
                                                            work[k] - self.rev_work_start[k])],
                            *[b - a for a, b in zip(self.rev_totals_start, crossed)])])
            self._start(index, t_cross, work, crossed)
        self.last_t, self.last_theta = t, theta
        for k, ((h_min, p_max), r, (force, film_parameter, work)) in enumerate(zip(extremes, orbits, contact)):
            self.rev_h_min[k] = min(self.rev_h_min[k], h_min)
            self.rev_p_max[k] = max(self.rev_p_max[k], p_max)
            self.rev_radius[k] = max(self.rev_radius[k], r)
            self.rev_contact_force[k] = max(self.rev_contact_force[k], force)
            self.rev_film_parameter[k] = min(self.rev_film_parameter[k], film_parameter)
            self.last_work[k] = work
        self.last_totals[:] = totals

    def add_rows(self, rows: list[tuple]) -> None:
        """Append completed revolutions, keeping the last `keep` where it is set."""
        self.rows.extend(rows)
        if self.keep is not None and len(self.rows) > self.keep:
            del self.rows[:len(self.rows) - self.keep]

    def mark(self) -> int | tuple:
        """What `back_to` needs to drop the rows added after now: their count, or the kept rows themselves
        (a bounded list also loses rows at its start)."""
        return len(self.rows) if self.keep is None else tuple(self.rows)

    def back_to(self, mark: int | tuple) -> None:
        """The rows as they were at `mark` (of `mark`)."""
        if isinstance(mark, tuple):
            self.rows[:] = mark
        else:
            del self.rows[mark:]

    def to_dict(self, with_rows: bool = True) -> dict[str, Any]:
        """Plain JSON types (+inf as None); without the completed rows, the size does not grow with the run."""
        out: dict[str, Any] = {"rows": [list(r) for r in self.rows] if with_rows else []}
        for slot in TRACKED:
            value = getattr(self, slot.name)
            out[slot.name] = [_json(v) for v in value] if slot.size > 1 else _json(value)
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any], keep: int | None = None) -> RevolutionTracker:
        """The tracker of `to_dict`, keeping `keep` rows (KeyError naming a slot it lacks)."""
        tr = cls(d["theta0"], d["rev_t_start"], keep)
        tr.add_rows([tuple(r) for r in d["rows"]])
        for slot in TRACKED:
            value = d[slot.name]
            if slot.size > 1:
                setattr(tr, slot.name, [math.inf if v is None else v for v in value])
            else:
                setattr(tr, slot.name, math.inf if value is None else value)
        return tr


def revolution_index(theta_total: Sequence[float] | np.ndarray, origin: float | None = None) -> np.ndarray:
    """The revolution (0, 1, ...) of each sample of the continuous crank angle `theta_total` (rad),
    counted from `origin` (rad; default: the first sample's angle)."""
    theta = np.asarray(theta_total, dtype=float)
    start = theta[0] if origin is None else origin
    return np.floor((theta - start) / (2.0 * math.pi) + 1e-12).astype(int)


def complete_revolutions(theta_total: Sequence[float] | np.ndarray, origin: float | None = None) -> list[np.ndarray]:
    """Masks of the samples of each complete revolution counted from `origin` (see
    `revolution_index`): a revolution is complete when a later one has begun and, for an origin
    other than the run's start, the run began at or before its start."""
    theta = np.asarray(theta_total, dtype=float)
    index = revolution_index(theta, origin)
    first = index.min()
    if origin is not None and not math.isclose((theta[0] - origin) % (2.0 * math.pi), 0.0, abs_tol=1e-9):
        first += 1   # the run began inside this revolution
    return [index == k for k in range(first, index.max())]


def last_revolution(theta_total: Sequence[float] | np.ndarray, origin: float | None = BDC) -> np.ndarray:
    """Mask of the samples of the last complete revolution (default: from BDC to BDC, crank angle
    -180..180 deg); ValueError when the run holds none."""
    revolutions = complete_revolutions(theta_total, origin)
    if not revolutions:
        raise ValueError("the run holds no complete revolution from BDC to BDC: simulate longer")
    return revolutions[-1]


def passage_time(time: Sequence[float] | np.ndarray, theta_total: Sequence[float] | np.ndarray, level: float,
                 speed: Sequence[float] | np.ndarray | None = None) -> float:
    """Time (s) at which the sampled continuous crank angle (rad) first reaches `level` (rad): on
    the cubic Hermite of angle and speed (rad/s) between two samples where `speed` is given (error
    ~ theta^(4) dt^4), else on the chord (error ~ theta^(2) dt^2: 2e-4 of a mean speed at 1 ms
    samples with this compressor's speed ripple)."""
    t, theta = np.asarray(time, dtype=float), np.asarray(theta_total, dtype=float)
    i = int(np.argmax(theta >= level)) - 1
    if i < 0:
        return float(t[0])
    dt, d0, d1 = t[i + 1] - t[i], theta[i], theta[i + 1]
    s = (level - d0) / (d1 - d0)
    if speed is None:
        return float(t[i] + s * dt)
    w0, w1 = dt * speed[i], dt * speed[i + 1]
    for _ in range(HERMITE_ITERATIONS):   # Newton on p(s) = level, from the chord's s
        s2, s3 = s * s, s * s * s
        p = (2 * s3 - 3 * s2 + 1) * d0 + (s3 - 2 * s2 + s) * w0 + (3 * s2 - 2 * s3) * d1 + (s3 - s2) * w1
        dp = (6 * s2 - 6 * s) * (d0 - d1) + (3 * s2 - 4 * s + 1) * w0 + (3 * s2 - 2 * s) * w1
        if dp <= 0.0:
            break
        s = min(1.0, max(0.0, s - (p - level) / dp))
    return float(t[i] + s * dt)


def per_revolution(series: Mapping[str, Sequence[float] | np.ndarray] | np.ndarray,
                   reductions: Mapping[str, tuple[str, Callable[[np.ndarray], float]]],
                   origin: float | None = None) -> list[dict[str, float]]:
    """One row per complete revolution of sampled `series` (a mapping name -> array or a structured
    array, with "time" and "crank_angle_total"): {quantity: reduce(series[signal])} for reductions =
    {quantity: (signal, reduce)} whose signal the series has, and "mean speed": 2 pi over the time
    between the revolution's passages (passage_time; with crank_speed where the series has it)."""
    names = series.dtype.names if hasattr(series, "dtype") else series
    theta = np.asarray(series["crank_angle_total"], dtype=float)
    speed = np.asarray(series["crank_speed"], dtype=float) if "crank_speed" in names else None
    time = np.asarray(series["time"], dtype=float)
    start = theta[0] if origin is None else origin
    index = revolution_index(theta, origin)
    masks = complete_revolutions(theta, origin)
    first = index[masks[0]][0] if masks else 0
    # each revolution's start and end passages: a revolution ends where the next one starts
    passages = [passage_time(time, theta, start + 2.0 * math.pi * k, speed)
                for k in range(first, first + len(masks) + 1)]
    rows = []
    for k, mask in enumerate(masks):
        row = {name: float(reduce(np.asarray(series[signal])[mask]))
               for name, (signal, reduce) in reductions.items() if signal in names}
        row["mean speed"] = 2.0 * math.pi / (passages[k + 1] - passages[k])
        rows.append(row)
    return rows


def last_revolution_summary(result: Mapping[str, Sequence[float] | np.ndarray] | np.ndarray) -> dict[str, float]:
    """Minimum upper film (m), maximum upper film pressure (Pa) and mean speed (rad/s) over the last
    complete revolution of a run counted from its start: `result` a structured array (or mapping)
    with time, crank_angle_total, upper_h_min_step and upper_p_max_step."""
    last = per_revolution(result, {"upper_h_min": ("upper_h_min_step", np.min),
                                   "upper_p_max": ("upper_p_max_step", np.max)})[-1]
    return {"upper_h_min": last["upper_h_min"], "upper_p_max": last["upper_p_max"], "mean_speed": last["mean speed"]}


def window_mean(time: Sequence[float] | np.ndarray, values: Sequence[float] | np.ndarray, t_a: float,
                t_b: float) -> float:
    """Mean of a sampled signal over [t_a, t_b] (s) by the trapezoidal rule, ends interpolated."""
    time, values = np.asarray(time), np.asarray(values)
    inside = (time > t_a) & (time < t_b)
    t = np.concatenate(([t_a], time[inside], [t_b]))
    v = np.concatenate(([np.interp(t_a, time, values)], values[inside], [np.interp(t_b, time, values)]))
    return float(np.trapezoid(v, t) / (t_b - t_a))
