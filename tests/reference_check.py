"""Comparison of a simulation result with a committed reference (FMI Cross-Check layout).

`compare` returns a list of problems, each naming the signal and by how much it is off: empty
means the result matches. Two levels: fmpy.util.validate_result (the cross-check band around the
reference curve) on the continuous signals, and tighter per-revolution checks of the quantities an
engineer reads (minimum film, maximum film pressure, mean speed). The *_step extremes jump from
sample to sample, which the band (re-sampled on 1000 points) cannot follow: they are checked per
revolution only.
"""
import csv
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu
from fmpy.util import read_csv, validate_result, validate_signal

from compressor.interface import choice
from compressor.results import per_revolution
from compressor_hosts.cosim_master import GaussSeidelMaster

REFERENCES = Path(__file__).resolve().parents[1] / "models" / "crosscheck"
# per-revolution quantity -> (signal, reduction, relative tolerance)
SUMMARY = {
    "upper minimum film": ("upper_h_min_step", np.min, 2e-3),
    "lower minimum film": ("lower_h_min_step", np.min, 2e-3),
    "upper maximum film pressure": ("upper_p_max_step", np.max, 1e-2),
}
SPEED_TOLERANCE = 2e-4
# a case that starts at rest on the asperities (contact force > 0 at the start): its minimum films
# there are a static equilibrium of the asperity contact alone, deterministic to rounding, and move
# by ~1 % for 1 % in Greenwood and Tripp's K: checked to this relative tolerance
RESTING_TOLERANCE = 1e-6


def read_options(path):
    """The .opt file of a cross-check case as {key: float}."""
    with open(path) as fh:
        return {row[0].strip(): float(row[1]) for row in csv.reader(fh) if row}


def case_files(case):
    """(options, input array or None) of a case in models/crosscheck/<case>/."""
    folder = REFERENCES / case
    inputs = folder / f"{case}_in.csv"
    return read_options(folder / f"{case}_ref.opt"), (read_csv(str(inputs)) if inputs.exists() else None)


def reference(case):
    """The committed reference result of a case."""
    return read_csv(str(REFERENCES / case / f"{case}_ref.csv"))


def revolutions(result):
    """Per complete revolution (from crank_angle_total): {quantity: value} for SUMMARY and mean speed."""
    return per_revolution(result, {name: (signal, reduce) for name, (signal, reduce, _) in SUMMARY.items()})


def compare(result, ref, stop_time=None, skip_revolutions=1):
    """Problems of `result` against `ref` (both structured arrays, time first), up to stop_time."""
    if stop_time is not None:
        ref = ref[ref["time"] <= stop_time + 1e-12]
        result = result[result["time"] <= stop_time + 1e-12]
    problems = []
    continuous = [n for n in ref.dtype.names[1:] if not n.endswith("_step")]
    missing = [n for n in ref.dtype.names[1:] if n not in result.dtype.names]
    problems += [f"{n}: missing from the result" for n in missing]
    names = ["time"] + [n for n in continuous if n not in missing]
    if validate_result(result[names], ref[names]) == 0:
        continuous = []   # all inside the band: nothing to name
    for name in continuous:
        if name in missing:
            continue
        _, _, _, outliers = validate_signal(t=result["time"], y=result[name], t_ref=ref["time"], y_ref=ref[name])
        if np.any(outliers):
            worst = np.argmax(np.abs(np.interp(result["time"], ref["time"], ref[name]) - result[name]))
            span = np.ptp(ref[name]) or 1.0
            problems.append(f"{name}: {np.mean(outliers) * 100:.1f} % of samples outside the reference band; "
                            f"worst at t = {result['time'][worst]:.4g} s, off by "
                            f"{(result[name][worst] - np.interp(result['time'][worst], ref['time'], ref[name])) / span * 100:+.2f} % "
                            "of the reference range")
    if "upper_contact_force" in ref.dtype.names and ref["upper_contact_force"][0] > 0.0:   # resting on the asperities
        for name in (n for n in ref.dtype.names if n.endswith("h_min_step") and n in result.dtype.names):
            a, b = result[name][0], ref[name][0]
            if abs(a / b - 1.0) > RESTING_TOLERANCE:
                problems.append(f"{name}: at rest {a:.9g} vs reference {b:.9g} ({(a / b - 1) * 100:+.4f} %, "
                                f"tolerance {RESTING_TOLERANCE:g})")
    got, want = revolutions(result), revolutions(ref)
    for k, (a, b) in enumerate(zip(got, want)):
        if k < skip_revolutions:
            continue
        for name, (sig, _, tol) in SUMMARY.items():
            if name in b and abs(a[name] / b[name] - 1) > tol:
                problems.append(f"{sig}: revolution {k} {name} {a[name]:.6g} vs reference {b[name]:.6g} "
                                f"({(a[name] / b[name] - 1) * 100:+.3f} %, tolerance {tol * 100:g} %)")
        if abs(a["mean speed"] / b["mean speed"] - 1) > SPEED_TOLERANCE:
            problems.append(f"crank_speed: revolution {k} mean speed {a['mean speed']:.6g} vs reference "
                            f"{b['mean speed']:.6g} rad/s ({(a['mean speed'] / b['mean speed'] - 1) * 100:+.4f} %)")
    if len(got) < len(want):
        problems.append(f"crank_angle_total: {len(got)} complete revolutions vs {len(want)} in the reference")
    return problems


COMPRESSOR_SIGNALS = ("crank_angle_total", "crank_speed", "upper_x", "upper_y", "lower_x", "lower_y",
                      "upper_force_x", "upper_h_min_step", "upper_p_max_step", "lower_h_min_step")
CASES = {  # case -> signals kept in its reference (time first, at most 10)
    "compressor": COMPRESSOR_SIGNALS,
    "finite": COMPRESSOR_SIGNALS,
    "system": ("crank_angle_total", "crank_speed", "upper_x", "upper_y", "upper_h_min_step", "upper_p_max_step",
               "gas_force", "applied_torque", "cylinder_pressure"),
    "startup": ("crank_angle_total", "crank_speed", "upper_x", "upper_y", "upper_contact_force", "upper_contact_work",
                "upper_h_min_step", "upper_p_max_step", "lower_contact_force", "lower_h_min_step"),
}


# compressor.fmu cases: parameters that differ from the FMU's start values
CASE_PARAMETERS = {"compressor": {}, "finite": {"bearing_model": choice("bearing_model", "finite")},
                   "startup": {"parameter_set": "startup"}}


def run_case(case, fmu_dir, opts, inputs=None, start_values=None, stop_time=None):
    """Simulate a cross-check case with the FMUs in fmu_dir, as its .opt says (stop_time may shorten it)."""
    stop = opts["StopTime"] if stop_time is None else stop_time
    names = CASES[case]
    if case in CASE_PARAMETERS:
        return simulate_fmu(str(Path(fmu_dir) / "compressor.fmu"), start_time=opts["StartTime"], stop_time=stop,
                            output_interval=opts["StepSize"], relative_tolerance=opts["RelTol"], input=inputs,
                            output=list(names), start_values={**CASE_PARAMETERS[case], **(start_values or {})})
    system = GaussSeidelMaster(*(str(Path(fmu_dir) / f"{n}.fmu") for n in ("compressor", "motor", "cylinder")))
    try:
        return system.run(stop, opts["StepSize"], names=names)
    finally:
        system.free()
