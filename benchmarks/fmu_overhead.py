"""The FMU's cost per communication step over the library's, with and without the binary's output
cache, side by side in one run.

    python benchmarks/fmu_overhead.py [--fmu compressor.fmu] [--repeats 5] [--baseline COMMIT]

Each figure is the best of `repeats` runs taken alternately, each in a fresh process that first
runs the same thing over 0.01 s (imports, the kernel, caches) and then times it:
- fmpy's `simulate_fmu` of the default experiment (0..1 s, 1000 steps of 1 ms, every output
  recorded after every step) on the extracted FMU, start-up included;
- the library's `simulate` of the same experiment (the same outputs at the same times);
- a bare stepping loop: 1000 x (doStep + getReal of every output) through fmpy's FMU2Slave,
  against the library's advance_to + outputs on the same steps.
Overhead per step = (FMU time - library time) / 1000. The FMU runs as built (the output cache) and
with COMPRESSOR_FMU_NO_OUTPUT_CACHE=1 (every getReal enters Python, as before the cache); with
--baseline, also the FMU of that commit (built in a temporary folder: about 30 s more).
"""
import argparse
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile

ROOT = Path(__file__).resolve().parents[1]
STEPS, STEP = 1000, 1e-3

FMU_RUN = r"""
import sys, time
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy import simulate_fmu
folder, steps, h = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
simulate_fmu(folder, stop_time=0.01, output_interval=h)            # warm-up
start = time.perf_counter()
simulate_fmu(folder, stop_time=steps * h, output_interval=h)
whole = time.perf_counter() - start
md = read_model_description(folder)
outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier)
fmu.instantiate()
fmu.setupExperiment(tolerance=md.defaultExperiment.tolerance, startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
start = time.perf_counter()
for k in range(steps):
    fmu.doStep(k * h, h)
    fmu.getReal(outs)
loop = time.perf_counter() - start
fmu.terminate()
fmu.freeInstance()
print(whole, loop)
"""

LIBRARY_RUN = r"""
import sys, time
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor.simulation import simulate
steps, h = int(sys.argv[1]), float(sys.argv[2])
simulate("table1", t_end=0.01, output_interval=h)                  # warm-up
start = time.perf_counter()
simulate("table1", t_end=steps * h, output_interval=h)
whole = time.perf_counter() - start
model = CompressorModel(load_parameters("table1"))
start = time.perf_counter()
for k in range(steps):
    model.advance_to(k * h + h)
    model.outputs()
loop = time.perf_counter() - start
print(whole, loop)
"""


def extracted(fmu, folder):
    from fmpy import extract
    return extract(str(fmu), unzipdir=str(folder))


def build_commit(commit, folder):
    """compressor.fmu of `commit`, built by that commit's build_fmu.py in `folder`."""
    source = Path(folder) / "source"
    source.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit], capture_output=True, check=True)
    subprocess.run(["tar", "-x", "-C", str(source)], input=archive.stdout, check=True)
    env = {**os.environ, "PYTHONPATH": str(source / "fmu_src")}
    done = subprocess.run([sys.executable, str(source / "build_fmu.py"), "--dest", str(Path(folder) / "fmu")],
                          env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"building {commit} failed: {done.stderr[-2000:]}")
    return Path(folder) / "fmu" / "compressor.fmu"


def measure(code, args, env):
    done = subprocess.run([sys.executable, "-c", code, *map(str, args)], env=env, capture_output=True,
                          text=True, timeout=900)
    if done.returncode != 0:
        raise SystemExit(done.stderr[-3000:])
    return [float(v) for v in done.stdout.split()[-2:]]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default=str(ROOT / "compressor.fmu"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--baseline", metavar="COMMIT", help="also the FMU of this commit (e.g. 3d143b3)")
    args = parser.parse_args(argv)
    base = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "COMPRESSOR_FMU_NO_OUTPUT_CACHE")}
    tmp = tempfile.mkdtemp(prefix="fmu_overhead_")
    try:
        cases = {"library": (LIBRARY_RUN, [STEPS, STEP], {**base, "PYTHONPATH": str(ROOT / "fmu_src")})}
        folder = extracted(args.fmu, Path(tmp) / "new")
        cases["FMU, output cache"] = (FMU_RUN, [folder, STEPS, STEP], base)
        cases["FMU, cache off"] = (FMU_RUN, [folder, STEPS, STEP], {**base, "COMPRESSOR_FMU_NO_OUTPUT_CACHE": "1"})
        if args.baseline:
            old = extracted(build_commit(args.baseline, Path(tmp) / "baseline"), Path(tmp) / "old")
            cases[f"FMU of {args.baseline}"] = (FMU_RUN, [old, STEPS, STEP], base)
        best = {name: [float("inf")] * 2 for name in cases}
        for _ in range(args.repeats):   # alternating, so that drifts of the machine hit all alike
            for name, (code, case_args, env) in cases.items():
                best[name] = [min(b, m) for b, m in zip(best[name], measure(code, case_args, env))]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    lib = best["library"]
    print(f"default experiment: {STEPS} communication steps of {STEP * 1e3:g} ms, every output after every step; "
          f"best of {args.repeats}")
    print(f"{'':24s} {'simulate_fmu s':>15s} {'overhead us/step':>17s} {'loop s':>8s} {'loop overhead us/step':>22s}")
    print(f"{'library':24s} {lib[0]:15.3f} {'':>17s} {lib[1]:8.3f}")
    overhead = {}
    for name, (whole, loop) in best.items():
        if name == "library":
            continue
        overhead[name] = ((whole - lib[0]) / STEPS * 1e6, (loop - lib[1]) / STEPS * 1e6)
        print(f"{name:24s} {whole:15.3f} {overhead[name][0]:17.1f} {loop:8.3f} {overhead[name][1]:22.1f}")
    new = overhead["FMU, output cache"]
    for name, old in overhead.items():
        if name != "FMU, output cache":
            print(f"{name} / output cache, overhead per step: simulate_fmu {old[0] / new[0]:.2f}, "
                  f"loop {old[1] / new[1]:.2f}")


if __name__ == "__main__":
    main()
