"""Convergence and speed of the Craig-Bampton reduced shaft (shaft.reduction = "craig_bampton")
against the full finite-element shaft, on the default experiment (models/table1.toml).

Prints, as markdown (docs/model.md, "Reduced shaft (Craig-Bampton)"):

1. the shaft's natural frequencies below 5 kHz at rest (rotor.natural_frequencies at Omega = 0),
   with both journals held in x and y (the film's damping holds them at these frequencies) and
   with 5e7 N/m springs at the journals (the film's direct stiffness at the preload), for each
   number of fixed-interface modes, and their largest error against the full shaft;
2. per bearing model (short, long, finite), per number of modes: the largest relative error over
   the revolutions after `--settle` s of each bearing's per-revolution h_min and p_max and journal
   orbit radius (the model's revolution rows: every accepted step), against the full shaft; and
   the crank-overhang ripple: frequency and amplitude of the largest spectral peak above 2 kHz of
   the upper film force F_x from the discharge-valve opening to TDC, mean over those revolutions;
3. library RTF (wall s per simulated s, native engine, 1 ms output interval as docs/performance.md),
   full against reduced with `--modes` modes, runs alternated, best of `--repeats`.

    PYTHONPATH=fmu_src python benchmarks/shaft_reduction.py [--t-end 1.0] [--modes 4]
"""
import argparse
import math
import time
from unittest import mock

import numpy as np

from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor import rotor as rotor_module
from compressor.rotor import shaft_from_parameters
from compressor.simulation import simulate
from compressor.system import CompressorSystem

MODELS = ("short", "long", "finite")
MODE_COUNTS = (0, 2, 4, 6, 8, 28)   # 28: all interior DOFs, the full model in other coordinates
F_LIMIT = 5000.0          # Hz: the frequencies compared
SPRING = 5e7              # N/m: the films' direct stiffness at the 85 N preload (tests/test_rotor.py)
SAMPLE = 2e-5             # s: output interval of the convergence runs (15 samples per 3.3 kHz period)
RIPPLE_MIN = 2000.0       # Hz: the ripple is the largest peak above this
# fixed steps: every case takes the same steps, so the differences are the reduction's alone (with
# adaptive steps, rounding changes the step sequence, which moves a revolution's extremes)
FIXED = {"integrator.initial_step": 1e-5, "integrator.max_step": 1e-5, "integrator.step_growth": 1.0}


def overrides(modes, model="short"):
    """Parameter changes of a case: modes None = the full shaft."""
    if modes is None:
        return {"bearings.model": model, "shaft.reduction": "full"}
    return {"bearings.model": model, "shaft.reduction": "craig_bampton", "shaft.fixed_interface_modes": modes}


def label(modes):
    return "full" if modes is None else (f"{modes} = all" if modes == MODE_COUNTS[-1] else str(modes))


def frequencies(modes):
    """Natural frequencies (Hz) below F_LIMIT at rest: (journals held, journals on springs)."""
    shaft = shaft_from_parameters(load_parameters("table1", overrides=overrides(modes)))
    rotor = shaft.rotor
    journals = [rotor.dof(n, d) for n in (shaft.lower_node, shaft.upper_node) for d in (0, 1)]
    held, _ = rotor.natural_frequencies(0.0, fixed_dofs=journals)
    sprung, _ = rotor.natural_frequencies(0.0, support_stiffness={dof: SPRING for dof in journals})
    return held[held < F_LIMIT], sprung[sprung < F_LIMIT]


def peak(t, y):
    """(frequency Hz, amplitude) of the largest spectral peak of y(t) above RIPPLE_MIN: cubic trend
    removed, Hann window (amplitude corrected for it), FFT zero-padded 64x."""
    y = y - np.polyval(np.polyfit(t - t[0], y, 3), t - t[0])
    window = np.hanning(len(y))
    n = 64 * len(y)
    freq = np.fft.rfftfreq(n, t[1] - t[0])
    amp = 2.0 * np.abs(np.fft.rfft(y * window, n)) / window.sum()
    amp[freq < RIPPLE_MIN] = 0.0
    k = int(np.argmax(amp))
    return float(freq[k]), float(amp[k])


def ripple(run, params, settle):
    """Mean (frequency Hz, amplitude N) of the upper F_x ripple from the discharge-valve opening to
    TDC, over the revolutions that start after `settle` s."""
    t = run["time"]
    deg = np.degrees((run["crank_angle"] + math.pi) % (2.0 * math.pi) - math.pi)   # -180..180, 0 = TDC
    opened = (run["cylinder_pressure"] >= params.gas.discharge_pressure * (1.0 - 1e-9)) & (deg < 0.0) & (t > settle)
    # one window per revolution: contiguous runs of `opened`
    edges = np.flatnonzero(np.diff(np.concatenate(([0], opened.astype(int), [0]))))
    found = [peak(t[a:b], run["upper_force_x"][a:b]) for a, b in zip(edges[::2], edges[1::2]) if b - a >= 16]
    return tuple(np.mean(found, axis=0)) if found else (math.nan, math.nan)


def per_revolution(revolutions, settle):
    """{quantity: array over the revolutions that start after settle} from the revolution rows."""
    rows = [r for r in revolutions if r["t_start"] >= settle]
    keys = [f"{b}_{k}" for b in ("upper", "lower") for k in ("h_min", "p_max", "max_orbit_radius")]
    return {k: np.array([r[k] for r in rows]) for k in keys}


def errors(revs, ref):
    """Largest relative error of each per-revolution quantity against the full shaft's, and the
    number of revolutions compared."""
    n = min(len(revs["upper_h_min"]), len(ref["upper_h_min"]))
    return {k: float(np.max(np.abs(revs[k][:n] / ref[k][:n] - 1.0))) for k in ref}, n


def convergence(model, t_end, settle):
    """For one bearing model, per mode count (None = full): (unknowns, errors and count of the
    default experiment, its ripple (kHz, N), errors with fixed FIXED_STEP steps)."""
    default, fixed = {}, {}
    for modes in (None, *MODE_COUNTS):
        params = load_parameters("table1", overrides=overrides(modes, model))
        run = simulate(params, t_end=t_end, output_interval=SAMPLE)
        default[modes] = (per_revolution(run.revolutions, settle), ripple(run, params, settle),
                          CompressorSystem(params).size)
        steady = CompressorModel(params.with_values(FIXED))
        steady.advance_to(t_end)
        fixed[modes] = per_revolution(steady.revolutions(), settle)
    return {modes: (size, *errors(revs, default[None][0]), rip, errors(fixed[modes], fixed[None])[0])
            for modes, (revs, rip, size) in default.items()}


class _ModesLast(rotor_module.ReducedRotor):
    """The reduced shaft with its modal coordinates after all boundary DOFs (for the timing)."""

    def __init__(self, rotor, boundary_nodes, modes):
        super().__init__(rotor, boundary_nodes, modes, order="modes_last")


def rtf(model, modes, modes_last, t_end):
    params = load_parameters("table1", overrides=overrides(modes, model))
    with mock.patch.object(rotor_module, "ReducedRotor", _ModesLast if modes_last else rotor_module.ReducedRotor):
        start = time.perf_counter()
        simulate(params, t_end=t_end, output_interval=1e-3)
        return (time.perf_counter() - start) / t_end


def frequency_table():
    full_held, full_sprung = frequencies(None)
    print("Natural frequencies below 5 kHz at rest (Hz; each is an x/y pair, listed once), largest error "
          "against the full shaft:\n")
    print("| modes | journals held | error | journals on 5e7 N/m springs | error |")
    print("|---|---|---|---|---|")
    for modes in (*MODE_COUNTS, None):
        held, sprung = frequencies(modes)
        cells = []
        for got, ref in ((held, full_held), (sprung, full_sprung)):
            n = min(len(got), len(ref))
            err = np.max(np.abs(got[:n] / ref[:n] - 1.0))
            cells += [", ".join(f"{f:.1f}" for f in got[::2]), "-" if modes is None else f"{err:.1e}"]
        print(f"| {label(modes)} | " + " | ".join(cells) + " |")



def convergence_tables(args):
    results = {model: convergence(model, args.t_end, args.settle) for model in MODELS}
    keys = ("upper_h_min", "lower_h_min", "upper_p_max", "lower_p_max")
    print(f"\nPer-revolution extremes against the full shaft: largest relative error over the revolutions "
          f"after {args.settle} s of a {args.t_end} s run (count in 'revs'), orbit = max. journal orbit radius "
          "of either bearing; ripple of the upper F_x from the discharge opening to TDC (mean over those "
          "revolutions). Default experiment (adaptive steps):\n")
    print("| bearings | modes | unknowns | revs | h_min upper | h_min lower | p_max upper | p_max lower "
          "| orbit | ripple kHz | ripple N |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for model, rows in results.items():
        for modes, (size, err, n, (f, amp), _) in rows.items():
            orbit = max(err["upper_max_orbit_radius"], err["lower_max_orbit_radius"])
            cells = ["-"] * 5 if modes is None else [f"{err[k]:.1e}" for k in keys] + [f"{orbit:.1e}"]
            print(f"| {model} | {label(modes)} | {size} | {n} | " + " | ".join(cells) + f" | {f / 1e3:.3f} | {amp:.2f} |")
    print("\nThe same with fixed 10 us steps (integrator.max_step = initial_step = 10 us, step_growth = 1): "
          "the reduction's error alone:\n")
    print("| bearings | modes | h_min upper | h_min lower | p_max upper | p_max lower | orbit |")
    print("|---|---|---|---|---|---|---|")
    for model, rows in results.items():
        for modes, (_, _, _, _, err) in rows.items():
            if modes is not None:
                orbit = max(err["upper_max_orbit_radius"], err["lower_max_orbit_radius"])
                print(f"| {model} | {label(modes)} | " + " | ".join(f"{err[k]:.1e}" for k in keys) + f" | {orbit:.1e} |")



def speed_table(args):
    print(f"\nLibrary RTF (wall s / simulated s, native engine, {args.speed_t_end} s, 1 ms outputs): full against "
          f"{args.modes} fixed-interface modes, coordinates along the shaft (the default) and modal ones last; "
          f"runs alternated, best of {args.repeats}:\n")
    print("| bearings | full: unknowns, RTF | reduced: unknowns, RTF | full / reduced | reduced, modes last: RTF |")
    print("|---|---|---|---|---|")
    sizes = {m: CompressorSystem(load_parameters("table1", overrides=overrides(m))).size for m in (None, args.modes)}
    cases = ((None, False), (args.modes, False), (args.modes, True))
    for model in MODELS:
        rtf(model, None, False, 0.05)   # a finite bearing's table, the kernel: built before timing
        best = {case: math.inf for case in cases}
        for rep in range(args.repeats):
            for case in (cases if rep % 2 == 0 else cases[::-1]):
                best[case] = min(best[case], rtf(model, *case, args.speed_t_end))
        full, cb, last = (best[c] for c in cases)
        print(f"| {model} | {sizes[None]}, {full:.3f} | {sizes[args.modes]}, {cb:.3f} | {full / cb:.2f} | {last:.3f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--t-end", type=float, default=1.0, help="simulated time of the convergence runs (s)")
    parser.add_argument("--settle", type=float, default=0.3, help="revolutions from this time on are compared (s)")
    parser.add_argument("--modes", type=int, default=6, help="fixed-interface modes of the reduced shaft timed")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--speed-t-end", type=float, default=1.0, help="simulated time of the timed runs (s)")
    parser.add_argument("--only", choices=("frequencies", "convergence", "speed"), help="print one table only")
    args = parser.parse_args()
    if args.only in (None, "frequencies"):
        frequency_table()
    if args.only in (None, "convergence"):
        convergence_tables(args)
    if args.only in (None, "speed"):
        speed_table(args)


if __name__ == "__main__":
    main()
