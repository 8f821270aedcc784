"""The FMU's own FMI binary against pythonfmu's, side by side in one run: start-up and per-step cost.

    python benchmarks/fmi_binary.py [--fmu compressor.fmu] [--repeats 5]

The same compressor.fmu is run twice: as built (fmi2/fmi2_entry.c + python_core.c) and with
pythonfmu 0.7.0's binary put back in its place (same resources, same Python code). Each figure is
the best of `repeats` alternating runs, each in a fresh process:
- start-up: fmi2Instantiate .. fmi2ExitInitializationMode, the first instance of the process;
- step: one 1 ms communication step (doStep, then getReal of every output), over 0.2 s;
- the library alone (CompressorModel.advance_to + outputs) on the same steps, for the FMU overhead;
- the saved state (own binary): its serialized size and the cost of getFMUstate + serialize at
  0.05 s and at 30 s of simulated time (about 12 s of wall time).
pythonfmu's binary needs libpython preloaded in a process without Python; here the host is Python.
"""
import argparse
from pathlib import Path
import subprocess
import sys
import tempfile
import zipfile

ROOT = Path(__file__).resolve().parents[1]

RUN = r"""
import shutil, sys, tempfile, time
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, steps = sys.argv[1], int(sys.argv[2])
md = read_model_description(path)
folder = extract(path, tempfile.mkdtemp())
outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier)
t0 = time.perf_counter()
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
t1 = time.perf_counter()
for k in range(steps):
    fmu.doStep(k * 1e-3, 1e-3)
    fmu.getReal(outs)
t2 = time.perf_counter()
fmu.terminate()
fmu.freeInstance()
shutil.rmtree(folder)
print(t1 - t0, (t2 - t1) / steps)
"""

STATE = r"""
import shutil, sys, tempfile, time
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path = sys.argv[1]
md = read_model_description(path)
folder = extract(path, tempfile.mkdtemp())
fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier)
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
t, out = 0.0, []
for stop in (0.05, 30.0):
    while t < stop - 1e-9:
        fmu.doStep(t, 0.01)
        t += 0.01
    best = float("inf")
    for _ in range(20):
        start = time.perf_counter()
        state = fmu.getFMUstate()
        size = len(fmu.serializeFMUstate(state))
        best = min(best, time.perf_counter() - start)
        fmu.freeFMUstate(state)
    out += [size, best]
fmu.terminate()
fmu.freeInstance()
shutil.rmtree(folder)
print(*out)
"""

LIBRARY = r"""
import sys, time
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
steps = int(sys.argv[1])
model = CompressorModel(load_parameters("table1"))
model.reset()
t0 = time.perf_counter()
for k in range(steps):
    model.advance_to((k + 1) * 1e-3)
    model.outputs()
print(0.0, (time.perf_counter() - t0) / steps)
"""


def with_pythonfmu_binary(fmu, folder):
    """A copy of `fmu` whose binaries/linux64/<id>.so is pythonfmu's own."""
    import pythonfmu
    theirs = Path(pythonfmu.__file__).parent / "resources" / "binaries" / "linux64" / "libpythonfmu-export.so"
    target = Path(folder) / "compressor_pythonfmu.fmu"
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            if item.filename.startswith("binaries/"):
                continue
            zout.writestr(item, zin.read(item.filename))
        zout.write(theirs, "binaries/linux64/compressor.so")
    return target


def measure(args):
    done = subprocess.run([sys.executable, "-c", *args], capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise SystemExit(done.stderr[-2000:])
    start, step = (float(v) for v in done.stdout.split()[-2:])
    return start, step


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default=str(ROOT / "compressor.fmu"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        cases = {"own binary": [RUN, args.fmu, str(args.steps)],
                 "pythonfmu binary": [RUN, str(with_pythonfmu_binary(args.fmu, tmp)), str(args.steps)],
                 "library alone": [LIBRARY, str(args.steps)]}
        best = {name: [float("inf"), float("inf")] for name in cases}
        for _ in range(args.repeats):   # alternating, so that drifts of the machine hit all alike
            for name, case in cases.items():
                start, step = measure(case)
                best[name] = [min(best[name][0], start), min(best[name][1], step)]
    own, theirs, alone = best["own binary"], best["pythonfmu binary"], best["library alone"]
    done = subprocess.run([sys.executable, "-c", STATE, args.fmu], capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        raise SystemExit(done.stderr[-2000:])
    size_a, cost_a, size_b, cost_b = (float(v) for v in done.stdout.split()[-4:])
    print(f"start-up, fresh process (instantiate .. exitInitializationMode): own {own[0] * 1e3:.0f} ms, "
          f"pythonfmu's {theirs[0] * 1e3:.0f} ms (ratio {own[0] / theirs[0]:.2f})")
    print(f"communication step of 1 ms (doStep + getReal of all outputs): own {own[1] * 1e6:.0f} us, "
          f"pythonfmu's {theirs[1] * 1e6:.0f} us, library alone {alone[1] * 1e6:.0f} us")
    print(f"own binary vs pythonfmu's per step: {(own[1] - theirs[1]) * 1e6:+.1f} us = "
          f"{(own[1] / theirs[1] - 1) * 100:+.2f} % of a step's cost; FMU (own binary) vs library alone "
          f"{(own[1] / alone[1] - 1) * 100:+.1f} %, ({own[1] - alone[1]:.2e} s a step)")
    print(f"saved state at 0.05 s / 30 s: {size_a:.0f} / {size_b:.0f} bytes; getFMUstate + serialize "
          f"{cost_a * 1e3:.3f} / {cost_b * 1e3:.3f} ms (ratio {cost_b / cost_a:.2f})")


if __name__ == "__main__":
    main()
