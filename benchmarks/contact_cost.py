"""What the asperity contact costs: the library (native engine) on table1's default experiment with
a 1 mPa.s oil, once on smooth surfaces (sigma = 1e-12 m: the asperities never touch, the
smooth-film run) and once in mixed lubrication on sigma = 1.5 um surfaces (the upper journal on
its asperities over part of every revolution, ~12 % of the motor's work); table1 itself for
scale; and the bundled `startup` set (from rest) through compressor.fmu with fmpy's
simulate_fmu, 1 ms steps.

Runs are taken alternately, best of --repeats each; printed as RTF (wall time / simulated time),
steps per simulated second and the ratios to the smooth run. Machines are noisy: compare the
ratios of one run, not absolute times across runs.

    python build_fmu.py && python benchmarks/contact_cost.py [--repeats 3] [--t-end 0.2]
"""
import argparse
from pathlib import Path
import time

from fmpy import simulate_fmu

from compressor.model import CompressorModel
from compressor.parameters import load_parameters

ROOT = Path(__file__).resolve().parent.parent


def both(key, value):
    return {f"bearings.upper_{key}": value, f"bearings.lower_{key}": value}


TABLE1 = load_parameters("table1")
THIN_OIL = TABLE1.with_values({"bearings.viscosity": 1e-3})
CASES = {
    "1 mPa.s, smooth (sigma 1e-12 m)": THIN_OIL.with_values(both("surface_roughness", 1e-12)),
    "1 mPa.s, mixed (sigma 1.5 um)": THIN_OIL.with_values(both("surface_roughness", 1.5e-6)),
    "table1 (15 mPa.s, sigma 0.2 um)": TABLE1,
}


def library_run(params, t_end):
    """(wall time s, steps) of one run of the library from t = 0 to t_end (s)."""
    model = CompressorModel(params)
    start = time.perf_counter()
    model.advance_to(t_end)
    return time.perf_counter() - start, model.state.steps


def fmu_run(fmu, t_end):
    start = time.perf_counter()
    simulate_fmu(str(fmu), stop_time=t_end, output_interval=1e-3, start_values={"parameter_set": "startup"})
    return time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--t-end", type=float, default=0.2, help="simulated time of the library runs (s)")
    parser.add_argument("--startup-time", type=float, default=0.6, help="simulated time of the FMU start-up (s)")
    parser.add_argument("--fmu", default=str(ROOT / "compressor.fmu"))
    args = parser.parse_args(argv)
    best = {name: (float("inf"), 0) for name in CASES}
    for name, params in CASES.items():
        library_run(params, 0.01)   # warm-up: the kernel, caches
    for _ in range(args.repeats):
        for name, params in CASES.items():
            wall, steps = library_run(params, args.t_end)
            best[name] = min(best[name], (wall, steps))
    smooth = best[next(iter(CASES))][0]
    print(f"library, native engine, table1's default experiment over {args.t_end:g} s (best of {args.repeats}):")
    for name, (wall, steps) in best.items():
        print(f"  {name:38s} RTF {wall / args.t_end:6.3f}  steps/s {steps / args.t_end:8.0f}  "
              f"x smooth {wall / smooth:5.2f}")
    fmu = Path(args.fmu)
    if not fmu.exists():
        print(f"no {fmu}: build it with `python build_fmu.py` for the start-up figure")
        return
    fmu_run(fmu, 0.01)
    wall = min(fmu_run(fmu, args.startup_time) for _ in range(args.repeats))
    print(f"start-up from rest (parameter set startup) through {fmu.name}, simulate_fmu, 1 ms steps, "
          f"{args.startup_time:g} s: RTF {wall / args.startup_time:.3f}")


if __name__ == "__main__":
    main()
