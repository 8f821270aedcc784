"""The cases whose outputs a restructuring must leave bit-identical (tests/test_identity.py).

Each case runs the model through a public entry point: the library's `simulate` with each engine
and each film theory, compressor.fmu through fmpy for each film theory, and the three FMUs coupled
by the Gauss-Seidel master. `run_all` returns {case: float64 array}; the arrays are stored in
tests/data/identity.npz by `python tests/regenerate_identity.py --confirm`, on purpose only.
"""
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

from compressor import films
from compressor.interface import choice
from compressor.parameters import load_parameters
from compressor.simulation import simulate
from compressor_hosts.cosim_master import GaussSeidelMaster

STORE = Path(__file__).resolve().parent / "data" / "identity.npz"
THEORIES = films.names()   # the registry's theories when this module is imported: every bundled one
LIBRARY_END = {"native": 0.1, "python": 0.01}   # s; the Python engine is ~20x slower
FMU_END, SYSTEM_END = 0.1, 0.02                  # s


def _library(engine, theory):
    params = load_parameters("table1").with_values({"bearings.model": theory, "integrator.engine": engine})
    result = simulate(params, t_end=LIBRARY_END[engine], output_interval=1e-3)
    series = np.column_stack([result.time] + [result.series[n] for n in sorted(result.series)])
    summary = np.array([[r[k] for k in sorted(r)] for r in result.revolutions], dtype=float).ravel()
    return np.concatenate([series.ravel(), summary, [result.steps, result.rejected]])


def _flat(result):
    """A structured result's every value, column after column, as one float64 array."""
    return np.column_stack([result[n] for n in result.dtype.names]).ravel()


def _fmu(fmu_dir, theory):
    result = simulate_fmu(str(Path(fmu_dir) / "compressor.fmu"), stop_time=FMU_END, output_interval=1e-3,
                          start_values={"bearing_model": choice("bearing_model", theory)})
    return _flat(result)


def _system(fmu_dir):
    system = GaussSeidelMaster(*(str(Path(fmu_dir) / f"{n}.fmu") for n in ("compressor", "motor", "cylinder")))
    try:
        result = system.run(SYSTEM_END, 1e-4)
    finally:
        system.free()
    return _flat(result)


def run_all(fmu_dir):
    """{case name: float64 array of every output sample} for the library, the FMU and the system."""
    cases = {f"library_{engine}_{theory}": _library(engine, theory) for engine in LIBRARY_END for theory in THEORIES}
    cases.update({f"fmu_{theory}": _fmu(fmu_dir, theory) for theory in THEORIES})
    cases["system"] = _system(fmu_dir)
    return cases
