"""Resident memory of compressor.fmu over a long run: RSS after 1, 60 and 600 simulated seconds.

A bare FMI loop (fmpy's FMU2Slave, 1 ms communication steps, two outputs read each step) on the
default parameter set, in a fresh process per FMU; RSS read from /proc/self/status. The FMU keeps
one completed revolution (compressor_fmu.py), so its memory stays flat; give --other FMU to
measure another build side by side in the same run.

    python benchmarks/memory.py [--fmu compressor.fmu] [--other OLD.fmu] [--stop 600]
"""
import argparse
import json
from pathlib import Path
import subprocess
import sys
import tempfile

ROOT = Path(__file__).resolve().parents[1]
MARKS = (1.0, 60.0, 600.0)   # simulated seconds

LOOP = """
import json, sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

def rss():
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0   # MiB
path, marks = sys.argv[1], [float(m) for m in sys.argv[2:]]
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="memory")
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
reads = [vr["crank_speed"], vr["upper_h_min_step"]]
found, step, k = {}, 1e-3, 0
for mark in marks:
    while k * step < mark - 1e-9:
        fmu.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
        fmu.getReal(reads)
        k += 1
    found[mark] = rss()
fmu.terminate()
fmu.freeInstance()
print(json.dumps(found))
"""


def measure(fmu: Path, marks: list[float]) -> dict[float, float]:
    """RSS (MiB) at each of `marks` (simulated s) of one run of `fmu` in a fresh process."""
    done = subprocess.run([sys.executable, "-c", LOOP, str(fmu), *map(str, marks)], capture_output=True, text=True,
                          check=True)
    return {float(k): v for k, v in json.loads(done.stdout.splitlines()[-1]).items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=Path, help="the FMU to measure (default: a fresh build)")
    parser.add_argument("--other", type=Path, help="another build's compressor.fmu, measured in the same run")
    parser.add_argument("--stop", type=float, default=MARKS[-1], help="the last mark (simulated s)")
    args = parser.parse_args()
    marks = [m for m in MARKS if m < args.stop] + [args.stop]
    with tempfile.TemporaryDirectory() as tmp:
        fmu = args.fmu
        if fmu is None:
            from compressor_build.fmus import build_one
            fmu = build_one("compressor", tmp)
        runs = {"this build": measure(fmu, marks)}
        if args.other:
            runs["other"] = measure(args.other, marks)
    print("| FMU | " + " | ".join(f"RSS at {m:g} s (MiB)" for m in marks) + " | growth per simulated minute |")
    print("|---|" + "---|" * (len(marks) + 1))
    for name, found in runs.items():
        growth = (found[marks[-1]] - found[marks[0]]) / (marks[-1] - marks[0]) * 60.0
        print(f"| {name} | " + " | ".join(f"{found[m]:.1f}" for m in marks) + f" | {growth * 1024:.1f} kB |")


if __name__ == "__main__":
    main()
