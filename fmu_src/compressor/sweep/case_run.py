"""One case of a study: simulate it and reduce the run to its summary row (SI units).

The summary is taken over the complete revolutions that start at or after the study's `settle`
time: per bearing the minimum film thickness h_min (m), the maximum film pressure p_max (Pa) and
the largest orbit radius (m), all three from every accepted integration step (the revolution
tracker); the largest film force magnitude (N) from the output samples; the mean speed (rad/s,
revolutions counted over their exact crossing times) and the mean shaft power (W, applied torque
times speed, trapezoidal over the samples, cut at the first and last crossing time).
With the study's `until = "periodic"` a case runs until its revolutions repeat
(compressor.operating_point, its default tolerances, at most the study's duration) and the summary is
the periodic revolution's alone; `periodic` says whether it was reached (1) or the duration ran out
first (0: the summary then covers the revolutions of the run's second half), and `revolutions_run`
how many revolutions the case completed either way; the summary adds the periodic (or last)
revolution's performance (mass flow, discharge state, powers, efficiencies) and each bearing's
friction power over it.
A case the model refuses (metal contact, no convergence, a bad value) is a `failed` record with
the model's message; any other exception is a bug and propagates.
"""
from __future__ import annotations

from functools import lru_cache
import hashlib
import math
import os
from pathlib import Path
import socket
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from ..declarations import REVOLUTION_FIELDS
from ..errors import CompressorError
from ..periodic import Periodicity, operating_point
from ..results import SUMMARY_NAMES, window_mean
from ..simulation import simulate
from ..system import BEARING_NAMES

if TYPE_CHECKING:
    from ..periodic import OperatingPoint
    from ..simulation import SimulationResult
    from .cases import Case
    from .study import Study

REVOLUTION_NAMES = tuple(f.name for f in REVOLUTION_FIELDS)
SUMMARY_COLUMNS = (
    *[f"{b}_{k}" for b in BEARING_NAMES for k in ("h_min", "p_max", "max_orbit_radius", "max_film_force")],
    "mean_speed", "mean_shaft_power", "revolutions",
    *[f"{b}_{k}" for b in BEARING_NAMES
      for k in ("max_contact_force", "min_film_parameter", "contact_work_per_revolution")],
    "revolutions_run", "periodic",
    # with until = "periodic": the periodic revolution's performance (declarations.REVOLUTION_FIELDS)
    # and each bearing's friction power over it (film + asperities, W)
    *REVOLUTION_NAMES, *[f"{b}_friction_power" for b in BEARING_NAMES],
)


class NoSteadyWindow(CompressorError):
    """No complete revolution starts after the settling time: the case ran too short."""


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """12 hex digits of SHA-256 over the code a result depends on (the model's modules, its C
    kernel and this summary; not the sweep's files, plots and progress): which code computed a
    result, and whether a cluster's workers run the client's."""
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    model = sorted(p for p in package.rglob("*") if p.suffix in (".py", ".c", ".h") and "__pycache__" not in p.parts
                   and p.relative_to(package).parts[0] not in ("sweep", "plotting.py"))
    for path in model + [Path(__file__).resolve()]:
        digest.update(path.relative_to(package).as_posix().encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:12]


def case_summary(result: SimulationResult, settle: float) -> tuple[dict[str, float], list[list[float]]]:
    """(summary {SUMMARY_COLUMNS: SI value}, revolution rows) of a `SimulationResult` after `settle` (s)."""
    revs = [r for r in result.revolutions if r["t_start"] >= settle]
    if not revs:
        raise NoSteadyWindow(f"no complete revolution starts after settle = {settle} s "
                             f"(run ends at {float(result.time[-1])} s): lengthen duration")
    t_a, t_b = revs[0]["t_start"], revs[-1]["t_end"]
    summary = {}
    window = (result.time >= t_a) & (result.time <= t_b)
    for b in BEARING_NAMES:
        summary[f"{b}_h_min"] = min(r[f"{b}_h_min"] for r in revs)
        summary[f"{b}_p_max"] = max(r[f"{b}_p_max"] for r in revs)
        summary[f"{b}_max_orbit_radius"] = max(r[f"{b}_max_orbit_radius"] for r in revs)
        force = np.hypot(result[f"{b}_force_x"][window], result[f"{b}_force_y"][window])
        summary[f"{b}_max_film_force"] = float(force.max()) if force.size else math.nan
    summary["mean_speed"] = 2.0 * math.pi * len(revs) / (t_b - t_a)
    power = result["applied_torque"] * result["crank_speed"]
    summary["mean_shaft_power"] = window_mean(result.time, power, t_a, t_b)
    summary["revolutions"] = len(revs)
    for b in BEARING_NAMES:   # asperity contact: its severity and the wear indicator
        summary[f"{b}_max_contact_force"] = max(r[f"{b}_contact_force_max"] for r in revs)
        summary[f"{b}_min_film_parameter"] = min(r[f"{b}_film_parameter_min"] for r in revs)
        summary[f"{b}_contact_work_per_revolution"] = sum(r[f"{b}_contact_work"] for r in revs) / len(revs)
    return summary, [[r[k] for k in SUMMARY_NAMES] for r in revs]


def periodic_friction(point: OperatingPoint) -> dict[str, float]:
    """Each bearing's mean friction power (film + asperities, W) over an operating point's periodic
    revolution, from its samples."""
    r, t_a, t_b = point.result, point.row["t_start"], point.row["t_end"]
    return {f"{b}_friction_power": window_mean(r.time, r[f"{b}_friction_torque"] * r["crank_speed"], t_a, t_b)
            for b in BEARING_NAMES}


def run_case(study: Study, case: Case) -> dict[str, Any]:
    """The record of one case (plain JSON types): id, values, status, message, summary (empty when
    failed), revolution rows, where, with which code and how long it ran."""
    record = {"case_id": case.case_id, "values": dict(case.values), "status": "ok", "message": "",
              "summary": {}, "revolutions": [],
              "host": socket.gethostname(), "pid": os.getpid(), "code": code_fingerprint()}
    start, cpu_start = time.perf_counter(), time.thread_time()
    try:
        params = study.base.with_values(case.values)
        if study.until == "periodic":
            point = operating_point(params, Periodicity(max_time=study.duration), study.output_interval)
            result, periodic = point.result, float(point.converged)
            # not periodic within the duration (a journal on its asperities, revolutions that do not
            # repeat): the revolutions of the run's second half, as a run of that duration gives them
            settle = point.row["t_start"] if point.converged else 0.5 * (result.time[0] + result.time[-1])
        else:
            result = simulate(params, t_end=study.duration, output_interval=study.output_interval)
            settle, periodic = study.settle, None
        record["summary"], record["revolutions"] = case_summary(result, settle)
        record["summary"].update(revolutions_run=len(result.revolutions), periodic=periodic)
        if study.until == "periodic":
            record["summary"].update(point.figures, **periodic_friction(point))
    except CompressorError as exc:
        record.update(status="failed", message=f"{type(exc).__name__}: {exc}")
    record["elapsed"] = time.perf_counter() - start
    record["cpu_time"] = time.thread_time() - cpu_start   # this thread's CPU: what a free core takes
    return record
