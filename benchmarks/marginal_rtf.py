"""The FMU's marginal cost per simulated second: a bare FMI loop (fmpy's FMU2Slave, 1 ms
communication steps, two outputs read after each), timed after a warm-up, for the short, long and
finite bearings and the real-gas cylinder; side by side with a baseline FMU where one is given, each
case's runs alternated between the two in fresh processes. Ratios are what to read.

    python benchmarks/marginal_rtf.py [--fmu compressor.fmu] [--baseline OTHER.fmu] [--seconds 1] [--repeats 3]
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]
CASES = {   # name -> start values (an Enumeration by its item's name)
    "short": {"bearing_model": "short"},
    "long": {"bearing_model": "long"},
    "finite": {"bearing_model": "finite"},
    "real gas (lbp_r134a)": {"parameter_set": "lbp_r134a"},
}
LOOP = r"""
import json, sys, time
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, starts, seconds = sys.argv[1], json.loads(sys.argv[2]), float(sys.argv[3])
md = read_model_description(path)
variables = {v.name: v for v in md.modelVariables}
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="loop")
fmu.instantiate()
for name, value in starts.items():
    v = variables[name]
    if v.type == "Enumeration":
        fmu.setInteger([v.valueReference], [next(int(i.value) for i in v.declaredType.items if i.name == value)])
    else:
        fmu.setString([v.valueReference], [value])
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
read = [variables["upper_h_min_step"].valueReference, variables["crank_speed"].valueReference]
step, t = 1e-3, 0.0
for _ in range(100):   # warm-up: 0.1 s
    fmu.doStep(t, step); fmu.getReal(read); t += step
start = time.perf_counter()
for _ in range(int(round(seconds / step))):
    fmu.doStep(t, step); fmu.getReal(read); t += step
print(json.dumps(time.perf_counter() - start))
fmu.terminate(); fmu.freeInstance()
"""


def marginal(path: str, starts: dict, seconds: float) -> float:
    """Wall seconds per simulated second of the loop, in a fresh process."""
    done = subprocess.run([sys.executable, "-c", LOOP, path, json.dumps(starts), str(seconds)],
                          capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1]) / seconds


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default=str(ROOT / "compressor.fmu"))
    parser.add_argument("--baseline", help="another compressor.fmu, run alternately with --fmu")
    parser.add_argument("--seconds", type=float, default=1.0, help="simulated s timed per run")
    parser.add_argument("--repeats", type=int, default=3, help="runs per case and FMU; the best taken")
    args = parser.parse_args(argv)
    fmus = {"this": args.fmu, **({"baseline": args.baseline} if args.baseline else {})}
    best = {}
    for name, starts in CASES.items():
        for _ in range(args.repeats):
            for label, path in fmus.items():
                rtf = marginal(path, starts, args.seconds)
                best[(name, label)] = min(best.get((name, label), rtf), rtf)
    print(f"marginal RTF (wall s per simulated s), 1 ms steps, two outputs read, best of {args.repeats}")
    print(f"{'case':<24}" + "".join(f"{label:>12}" for label in fmus) + ("       ratio" if args.baseline else ""))
    for name in CASES:
        row = f"{name:<24}" + "".join(f"{best[(name, label)]:>12.3f}" for label in fmus)
        if args.baseline:
            row += f"{best[(name, 'this')] / best[(name, 'baseline')]:>12.2f}"
        print(row)


if __name__ == "__main__":
    main()
