"""`simulate`: run the compressor model over time and collect its outputs and revolution summary."""
from __future__ import annotations

from dataclasses import dataclass
import csv
import math
from os import PathLike
from typing import Any

import numpy as np

from .model import OUTPUT_NAMES, SUMMARY_NAMES, CompressorModel
from .parameters import Parameters, load_parameters


# The tight reference the integrator's accuracy is measured against (docs/model.md, "Step size"):
# steps <= 2 us, the corrector to 1e-10, the full FE shaft; as Parameters.replace changes
TIGHT_REFERENCE = {"integrator__max_step": 2e-6, "integrator__initial_step": 1e-6, "integrator__tolerance": 1e-10,
                   "integrator__error_tolerance": 0.0, "shaft__reduction": "full"}


@dataclass
class SimulationResult:
    """Time series (name -> array, SI) at the output instants, and one summary row per revolution."""

    time: np.ndarray
    series: dict[str, np.ndarray]
    revolutions: list[dict[str, float]]
    steps: int
    rejected: int

    def __getitem__(self, name: str) -> np.ndarray:
        return self.time if name == "time" else self.series[name]

    @classmethod
    def from_samples(cls, times: list[float], rows: list[dict[str, float]], model: CompressorModel) -> SimulationResult:
        """The result of a run of `model` sampled at `times` (s), `rows` its outputs there."""
        series = {n: np.array([r[n] for r in rows]) for n in OUTPUT_NAMES} if rows else {}
        return cls(np.array(times), series, model.revolutions(), model.state.steps, model.state.rejected)


def _write_row(writer, t, out):
    writer.writerow([repr(t)] + [repr(float(out[n])) for n in OUTPUT_NAMES])


def model_at(params: Parameters | str | PathLike, inputs: dict[str, Any] | None = None) -> CompressorModel:
    """A `CompressorModel` of `params` (a set, or a set's name or path) at its initial conditions
    with `inputs` ({name: value}) set on its own inputs; KeyError naming an unknown input."""
    if not isinstance(params, Parameters):
        params = load_parameters(params)
    model = CompressorModel(params)
    for key, value in (inputs or {}).items():
        if not hasattr(model.inputs, key):
            raise KeyError(f"unknown input {key!r}")
        setattr(model.inputs, key, value)
    model.reset()
    return model


def simulate(params: Parameters | str | PathLike = "table1", t_end: float = 1.0, output_interval: float = 1e-4,
             csv_path: str | PathLike | None = None, summary_csv_path: str | PathLike | None = None,
             inputs: dict[str, Any] | None = None, keep_series: bool = True) -> SimulationResult:
    """Simulate the compressor from its initial conditions to t_end (s).

    params : a `Parameters` set or the name/path of one.
    output_interval : spacing of output samples (s); the integrator steps independently of it.
    csv_path : stream every output sample to this CSV (time first, then OUTPUT_NAMES) as it is made,
        so long runs need no memory; keep_series=False then keeps none in memory.
    summary_csv_path : write the per-revolution summary (SUMMARY_NAMES) there.
    inputs : {name: value} set on `Inputs` before the run (e.g. use_pressure_input=True).
    """
    model = model_at(params, inputs)
    n_out = int(math.floor(t_end / output_interval + 1e-9))
    samples = [k * output_interval for k in range(1, n_out + 1)]
    if not samples or samples[-1] < t_end - 1e-12:
        samples.append(t_end)            # the last sample lands on t_end even off the grid
    times, rows = [], []
    handle = open(csv_path, "w", newline="") if csv_path else None
    try:
        writer = csv.writer(handle) if handle else None
        if writer:
            writer.writerow(["time"] + list(OUTPUT_NAMES))
        for t in [model.time] + samples:
            if t > model.time:
                model.advance_to(t)
            out = model.outputs()
            if keep_series:
                times.append(t)
                rows.append(out)
            if writer:
                _write_row(writer, t, out)
    finally:
        if handle:
            handle.close()
    revs = model.revolutions()
    if summary_csv_path:
        with open(summary_csv_path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(SUMMARY_NAMES)
            for r in revs:
                w.writerow([r[k] for k in SUMMARY_NAMES])
    return SimulationResult.from_samples(times, rows, model)
