"""The real-gas cylinder's cost against the polytropic one, side by side in one run: the real-time
factor (wall / simulated time) of compressor.fmu through fmpy (1 ms communication steps, every output
read), the library's steps and cost per step, and the FMU's start-up in a fresh process with the
refrigerant table loaded. Ratios are what to read: the machine's noise moves the absolute times.

    python benchmarks/real_gas.py [--t-end 1.0] [--repeats 3]
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
import subprocess
import sys
import time

from compressor.interface import choice

ROOT = Path(__file__).resolve().parents[1]
FMU = ROOT / "compressor.fmu"

# name -> (parameter set, FMU start values besides it: an Enumeration's by its item's name)
CASES = {
    "polytropic (table1)": ("table1", {}),
    "R134a, reed valves (lbp_r134a)": ("lbp_r134a", {}),
    "R134a, ideal valves": ("lbp_r134a", {"valves": "ideal"}),
    "R600a, reed valves (lbp_r600a)": ("lbp_r600a", {}),
}


def fmu_wall(parameter_set: str, starts: dict, t_end: float) -> float:
    from fmpy import simulate_fmu
    start = time.perf_counter()
    values = {name: choice(name, item) for name, item in starts.items()}
    simulate_fmu(str(FMU), stop_time=t_end, output_interval=1e-3, start_values={"parameter_set": parameter_set, **values})
    return time.perf_counter() - start


def library_figures(parameter_set: str, starts: dict, t_end: float) -> tuple[float, int, int]:
    """(wall s, steps, rejected) of the library's native run, 1 ms advances with the outputs read, in a
    process of its own (this one runs the FMU's copy of the library)."""
    changes = {"valves.model": starts["valves"]} if "valves" in starts else {}
    code = ("import time, json; from compressor.model import CompressorModel; "
            "from compressor.parameters import load_parameters; "
            f"m = CompressorModel(load_parameters({parameter_set!r}, overrides={changes!r})); t = time.perf_counter()\n"
            f"for k in range(1, {int(round(t_end / 1e-3))} + 1):\n    m.advance_to(k * 1e-3); m.outputs()\n"
            "print(json.dumps([time.perf_counter() - t, m.state.steps, m.state.rejected]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    wall, steps, rejected = json.loads(done.stdout.strip().splitlines()[-1])
    return wall, steps, rejected


def startup_fresh(parameter_set: str) -> float:
    """Instantiation to the end of initialisation in a fresh process (imports, tables, the model)."""
    code = ("import time; from fmpy import extract, read_model_description; from fmpy.fmi2 import FMU2Slave; "
            f"md = read_model_description({str(FMU)!r}); d = extract({str(FMU)!r}); "
            "f = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, "
            "instanceName='s'); vr = next(v.valueReference for v in md.modelVariables if v.name == 'parameter_set'); "
            f"t0 = time.perf_counter(); f.instantiate(); f.setString([vr], [{parameter_set!r}]); "
            "f.setupExperiment(startTime=0.0); f.enterInitializationMode(); f.exitInitializationMode(); "
            "print(time.perf_counter() - t0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(done.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=1.0, help="simulated s per run")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each case, alternated; the best taken")
    args = parser.parse_args(argv)
    if not FMU.is_file():
        raise SystemExit(f"no {FMU}: python build_fmu.py first")
    fmu, lib, starts = ({name: [] for name in CASES} for _ in range(3))
    counts = {}
    for _ in range(args.repeats):
        for name, (parameter_set, start_values) in CASES.items():
            fmu[name].append(fmu_wall(parameter_set, start_values, args.t_end))
            wall, steps, rejected = library_figures(parameter_set, start_values, args.t_end)
            lib[name].append(wall)
            counts[name] = (steps, rejected)
            starts[name].append(startup_fresh(parameter_set))
    base = next(iter(CASES))
    print(f"over {args.t_end:g} s, best of {args.repeats} (cases alternated); ratios to {base}")
    print(f"{'case':<34}{'RTF fmu':>9}{'ratio':>7}{'RTF lib':>9}{'ratio':>7}{'steps/s':>9}{'us/step':>9}"
          f"{'start-up s':>12}{'ratio':>7}")
    for name in CASES:
        steps, _ = counts[name]
        rtf_fmu, rtf_lib = min(fmu[name]) / args.t_end, min(lib[name]) / args.t_end
        print(f"{name:<34}{rtf_fmu:>9.3f}{rtf_fmu / (min(fmu[base]) / args.t_end):>7.2f}{rtf_lib:>9.3f}"
              f"{rtf_lib / (min(lib[base]) / args.t_end):>7.2f}{steps / args.t_end:>9.0f}"
              f"{min(lib[name]) / steps * 1e6:>9.1f}{min(starts[name]):>12.3f}{min(starts[name]) / min(starts[base]):>7.2f}")


if __name__ == "__main__":
    main()
