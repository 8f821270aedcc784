"""The cases whose outputs a restructuring must leave bit-identical (tests/test_identity.py).

Each case runs the model through a public entry point: the library's `simulate` with each engine
and each film theory, in the contact regime (a start from rest, a stall, a thin oil) and with the
real-gas cylinder (reeds, ideal valves), compressor.fmu through fmpy for each film theory, from rest
and with the real gas, and the three FMUs coupled by the Gauss-Seidel master. `run_all` returns {case: {column: float64 array}}; the store,
tests/data/identity.npz, holds each case's columns under "case/column" and is written by
`python tests/regenerate_identity.py --confirm`, on purpose only. A column the store does not
hold (a new output) is not compared; every stored one is.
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
# the contact regime (parameter set, changes): from rest with equalized pressures, a stall against
# the full pressure difference, and a thin oil on which the journals ride their asperities at speed
CONTACT = {"startup": ("startup", {}), "stall": ("stall", {}), "thin_oil": ("table1", {"bearings.viscosity": 5e-5})}
# the real-gas cylinder (parameter set, changes): R134a with its reeds, R600a with ideal valves
REAL_GAS = {"lbp_r134a": ("lbp_r134a", {}), "lbp_r600a_ideal_valves": ("lbp_r600a", {"valves.model": "ideal"})}

Columns = dict[str, np.ndarray]


def _library(engine: str, name: str = "table1", changes: dict | None = None) -> Columns:
    params = load_parameters(name).with_values({"integrator.engine": engine, **(changes or {})})
    result = simulate(params, t_end=LIBRARY_END[engine], output_interval=1e-3)
    columns = {"time": result.time, **result.series}
    for key in result.revolutions[0] if result.revolutions else ():
        columns[f"revolution.{key}"] = np.array([r[key] for r in result.revolutions], dtype=float)
    columns["steps"], columns["rejected"] = np.array([result.steps, result.rejected], dtype=float).reshape(2, 1)
    return columns


def _structured(result: np.ndarray) -> Columns:
    """A structured result's columns."""
    return {name: np.asarray(result[name], dtype=float) for name in result.dtype.names}


def _fmu(fmu_dir: str | Path, **start_values) -> Columns:
    return _structured(simulate_fmu(str(Path(fmu_dir) / "compressor.fmu"), stop_time=FMU_END, output_interval=1e-3,
                                    start_values=start_values))


def _system(fmu_dir: str | Path) -> Columns:
    system = GaussSeidelMaster(*(str(Path(fmu_dir) / f"{n}.fmu") for n in ("compressor", "motor", "cylinder")))
    try:
        result = system.run(SYSTEM_END, 1e-4)
    finally:
        system.free()
    return _structured(result)


def run_all(fmu_dir: str | Path) -> dict[str, Columns]:
    """{case name: {column: values}} for the library, the FMU and the system."""
    cases = {f"library_{engine}_{theory}": _library(engine, changes={"bearings.model": theory})
             for engine in LIBRARY_END for theory in THEORIES}
    cases.update({f"library_native_{case}": _library("native", *setting) for case, setting in CONTACT.items()})
    cases["library_python_startup"] = _library("python", *CONTACT["startup"])
    cases.update({f"library_native_{case}": _library("native", *setting) for case, setting in REAL_GAS.items()})
    cases["library_python_lbp_r134a"] = _library("python", *REAL_GAS["lbp_r134a"])
    cases.update({f"fmu_{theory}": _fmu(fmu_dir, bearing_model=choice("bearing_model", theory)) for theory in THEORIES})
    cases["fmu_startup"] = _fmu(fmu_dir, parameter_set="startup")
    cases["fmu_lbp_r134a"] = _fmu(fmu_dir, parameter_set="lbp_r134a")
    cases["system"] = _system(fmu_dir)
    return cases


def stored() -> dict[str, Columns]:
    """The store as {case: {column: values}}."""
    found: dict[str, Columns] = {}
    with np.load(STORE) as data:
        for key in data.files:
            case, _, column = key.partition("/")
            found.setdefault(case, {})[column] = data[key]
    return found


def store(cases: dict[str, Columns]) -> None:
    """Write `cases` as the store."""
    np.savez_compressed(STORE, **{f"{case}/{column}": values for case, columns in cases.items()
                                  for column, values in columns.items()})
