"""Benchmark (not a test): what looser step settings buy, for hosts that need speed more than peak
film pressures (plant simulations over minutes).

    python benchmarks/step_settings.py [--model short] [--t-end 0.4]

For each (error_tolerance, max_step) of SETTINGS (the corrector's tolerance scaled with the cap,
as table1's comment says), the library `simulate` at 1 ms outputs: RTF (best of 2, and as a ratio
to the default in the same run), steps per simulated second, and the largest per-revolution
relative errors against a tight reference (steps <= 2 us, corrector tolerance 1e-10, full shaft;
the first revolution skipped): h_min and p_max of both bearings, the mean speed, the orbit radius.
"""
import argparse
import time

import numpy as np

from compressor.parameters import load_parameters
from compressor.simulation import TIGHT_REFERENCE, simulate

# (error_tolerance, max_step s); the first is table1's default
SETTINGS = ((6e-4, 5e-5), (2e-3, 1e-4), (2e-3, 2e-4), (5e-3, 2e-4), (5e-3, 5e-4), (1e-2, 5e-4), (2e-2, 1e-3))
COLUMNS = ("upper_h_min", "lower_h_min", "upper_p_max", "lower_p_max", "mean_speed", "upper_max_orbit_radius",
           "lower_max_orbit_radius")


def extremes(result):
    return np.array([[r[k] for k in COLUMNS] for r in result.revolutions])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="short", help="bearing model")
    parser.add_argument("--t-end", type=float, default=0.4, help="simulated s")
    args = parser.parse_args()
    base = load_parameters("table1").replace(bearings__model=args.model)
    reference = extremes(simulate(base.replace(**TIGHT_REFERENCE), t_end=args.t_end, output_interval=1e-3))
    default_rtf = None
    print(f"{args.model} bearing, {args.t_end:g} s; errors per revolution: h_min upper / lower, p_max upper / lower, "
          "mean speed, orbit radius upper / lower")
    for tolerance, cap in SETTINGS:
        params = base.replace(integrator__error_tolerance=tolerance, integrator__max_step=cap,
                              integrator__tolerance=base.integrator.tolerance * cap / base.integrator.max_step)
        wall, result = min((_timed(params, args.t_end) for _ in range(2)), key=lambda run: run[0])
        rtf = wall / args.t_end
        default_rtf = default_rtf or rtf
        values = extremes(result)
        n = min(len(values), len(reference))
        e = np.abs(values[1:n] / reference[1:n] - 1.0).max(axis=0)
        print(f"error_tolerance {tolerance:g}, max_step {cap * 1e6:.0f} us: RTF {rtf:.3f} ({rtf / default_rtf:.2f}x), "
              f"{result.steps / args.t_end:.0f} steps/s; h_min {e[0]:.1e} / {e[1]:.1e}, p_max {e[2]:.1e} / {e[3]:.1e}, "
              f"speed {e[4]:.1e}, orbit {e[5]:.1e} / {e[6]:.1e}", flush=True)


def _timed(params, t_end):
    start = time.perf_counter()
    result = simulate(params, t_end=t_end, output_interval=1e-3)
    return time.perf_counter() - start, result


if __name__ == "__main__":
    main()
