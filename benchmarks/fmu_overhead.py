"""The FMU's cost per communication step over the library's, with and without the binary's output
cache, side by side in one run.

    python benchmarks/fmu_overhead.py [--fmu compressor.fmu] [--repeats 5] [--baseline COMMIT|FMU]

One worker process runs the library and the FMU as built, with its output cache and with
COMPRESSOR_FMU_NO_OUTPUT_CACHE=1 (every getReal enters Python, as before the cache), alternated
after a warm-up of each over 0.01 s (imports, the kernel, caches). With --baseline, a second
worker does the same for the library and the FMU of that commit (built in a temporary folder:
about a minute more) or that compressor.fmu: one process runs one build of the FMU.
- simulate_fmu: fmpy's `simulate_fmu` of the default experiment (0..1 s, 1000 steps of 1 ms,
  every output recorded after every step) on the extracted FMU, start-up included, against the
  library's `simulate` of the same experiment (the same outputs at the same times), best of
  `repeats`: overhead per step = (FMU time - library time) / 1000, in wall time and in the
  worker's CPU time (on a shared machine the wall time includes waiting for a core); and, robust
  to the machine's load, the 10th percentile over the steps of all repeats of the time from one
  step's CompressorModel.advance_to to the next, outside the model's own work (advance_to and
  outputs, timed inside the FMU too: it shares the worker's library), less the library's: what
  simulate_fmu, fmpy's recorder, the binary and the adapter add to a step.
- loop: 1000 x (doStep + getReal of every output) through fmpy's FMU2Slave against the library's
  advance_to + outputs, in chunks of 10 steps that every case takes in turn at the same simulated
  time. Per step, its time outside the model's own work (CompressorModel.advance_to and outputs,
  timed inside the FMU too: it shares the worker's library), less the library's: fmpy's calls,
  the binary, the adapter; and its parts: doStep outside the model, fmpy's getReal (which makes
  two ctypes arrays and a list per call), and, after it, the same fmi2GetReal called with arrays
  made once (what a C host pays). Each the 10th percentile of the 1000 steps: the cost itself,
  with few of the machine's interruptions. The figures to trust on a shared machine: the physics,
  whose time varies most with the load, is taken out.
"""
import argparse
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile

ROOT = Path(__file__).resolve().parents[1]
STEPS, STEP, CHUNK = 1000, 1e-3, 10

WORKER = r"""
import ctypes, json, os, statistics, sys, time
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor.simulation import simulate
spec = json.loads(sys.argv[1])
steps, h, chunk = spec["steps"], spec["step"], spec["chunk"]
NO_CACHE = "COMPRESSOR_FMU_NO_OUTPUT_CACHE"

def cache(case):
    os.environ.pop(NO_CACHE, None)
    if case.get("no_cache"):
        os.environ[NO_CACHE] = "1"

def whole(case, t_end):
    if case["name"] == "library":
        return lambda: simulate("table1", t_end=t_end, output_interval=h)
    cache(case)
    return lambda: simulate_fmu(case["folder"], stop_time=t_end, output_interval=h)

# the model's own work (advance_to, outputs) is timed inside every case: the FMU shares this
# process's library, so its model calls these same functions; each advance_to marks a step
inside, marks = [0.0], []
pc = time.perf_counter
def timed(method, mark=False):
    def run(*args):
        start = pc()
        if mark:
            marks.append((start, inside[0]))
        try:
            return method(*args)
        finally:
            inside[0] += pc() - start
    return run
CompressorModel.advance_to = timed(CompressorModel.advance_to, mark=True)
CompressorModel.outputs = timed(CompressorModel.outputs)

def low(values):   # the 10th percentile: the cost itself, little of the machine's interruptions
    return statistics.quantiles(values, n=10)[0]

cases = [{"name": "library"}] + spec["fmus"]
for case in cases:
    whole(case, 0.01)()                       # warm-up: imports, the kernel, caches
best = {case["name"]: float("inf") for case in cases}
cpu = {case["name"]: float("inf") for case in cases}
between = {case["name"]: [] for case in cases}  # time from one step to the next outside the model
for r in range(spec["repeats"]):              # alternating, so that drifts of the machine hit all alike
    for case in cases[r % len(cases):] + cases[:r % len(cases)]:
        run = whole(case, steps * h)
        marks.clear()
        start, start_cpu = time.perf_counter(), time.process_time()
        run()
        best[case["name"]] = min(best[case["name"]], time.perf_counter() - start)
        cpu[case["name"]] = min(cpu[case["name"]], time.process_time() - start_cpu)
        between[case["name"]] += [(t1 - t0) - (m1 - m0) for (t0, m0), (t1, m1) in zip(marks, marks[1:])]
between = {name: low(values) - low(between["library"]) for name, values in between.items() if name != "library"}

# the stepping loop, in chunks taken in turn by every case at the same simulated time; per step,
# its time outside the model's own work, and its parts
model = CompressorModel(load_parameters("table1"))
def library_step(k):
    inside[0] = 0.0
    start = pc()
    model.advance_to(k * h + h)
    model.outputs()
    return pc() - start - inside[0], 0.0, 0.0, 0.0
loops = {"library": library_step}
for case in spec["fmus"]:
    cache(case)
    md = read_model_description(case["folder"])
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=case["folder"], modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=case["name"])
    fmu.instantiate()
    fmu.setupExperiment(tolerance=float(md.defaultExperiment.tolerance), startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    raw = (fmu.dll.fmi2GetReal, fmu.component, (ctypes.c_uint * len(outs))(*outs), len(outs),
           (ctypes.c_double * len(outs))())
    def fmu_step(k, fmu=fmu, outs=outs, raw=raw):
        inside[0] = 0.0
        t0 = pc()
        fmu.doStep(k * h, h)
        t1 = pc()
        fmu.getReal(outs)
        t2 = pc()
        raw[0](*raw[1:])            # the same read with the arrays made once: what a C host pays
        t3 = pc()
        return t2 - t0 - inside[0], t1 - t0 - inside[0], t2 - t1, t3 - t2
    loops[case["name"]] = fmu_step
names = list(loops)
outside = {name: [] for name in names}
for n, k0 in enumerate(range(0, steps, chunk)):
    for name in names[n % len(names):] + names[:n % len(names)]:
        step = loops[name]
        for k in range(k0, k0 + chunk):
            outside[name].append(step(k))
base = low([row[0] for row in outside["library"]])
loop = {name: [low([row[0] for row in outside[name]]) - base,
               *(low([row[i] for row in outside[name]]) for i in (1, 2, 3))]
        for name in names if name != "library"}
print(json.dumps({"whole": best, "cpu": cpu, "between": between, "loop": loop}))
"""


def extracted(fmu, folder):
    from fmpy import extract
    return str(extract(str(fmu), unzipdir=str(folder)))


def build_commit(commit, folder):
    """compressor.fmu of `commit`, built by that commit's build_fmu.py in `folder`."""
    source = Path(folder) / "source"
    source.mkdir(parents=True)
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit], capture_output=True, check=True)
    subprocess.run(["tar", "-x", "-C", str(source)], input=archive.stdout, check=True)
    env = {**os.environ, "PYTHONPATH": str(source / "fmu_src")}
    done = subprocess.run([sys.executable, str(source / "build_fmu.py"), "--dest", str(Path(folder) / "fmu")],
                          env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"building {commit} failed: {done.stderr[-2000:]}")
    return Path(folder) / "fmu" / "compressor.fmu"


def measure(fmus, args, env):
    """One worker process: the library and `fmus` ([{name, folder, no_cache}]) alternated."""
    spec = {"fmus": fmus, "steps": STEPS, "step": STEP, "chunk": CHUNK, "repeats": args.repeats}
    done = subprocess.run([sys.executable, "-c", WORKER, json.dumps(spec)], env=env, capture_output=True,
                          text=True, timeout=3600)
    if done.returncode != 0:
        raise SystemExit(done.stderr[-3000:])
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default=str(ROOT / "compressor.fmu"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--baseline", metavar="COMMIT|FMU",
                        help="also the FMU of this commit (e.g. 3d143b3), or this compressor.fmu")
    args = parser.parse_args(argv)
    env = {k: v for k, v in os.environ.items() if k != "COMPRESSOR_FMU_NO_OUTPUT_CACHE"}
    env["PYTHONPATH"] = str(ROOT / "fmu_src")   # the library; the FMUs run their own copy of the rest
    tmp = tempfile.mkdtemp(prefix="fmu_overhead_")
    try:
        folder = extracted(args.fmu, Path(tmp) / "new")
        results = [measure([{"name": "FMU, output cache", "folder": folder},
                            {"name": "FMU, cache off", "folder": folder, "no_cache": True}], args, env)]
        if args.baseline:   # another build: its own process (one process runs one build of the FMU)
            fmu = Path(args.baseline)
            fmu = fmu if fmu.is_file() else build_commit(args.baseline, Path(tmp) / "baseline")
            old = extracted(fmu, Path(tmp) / "old")
            results.append(measure([{"name": f"FMU of {args.baseline}", "folder": old}], args, env))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"default experiment: {STEPS} communication steps of {STEP * 1e3:g} ms, every output read after every "
          f"step. Overhead per step over the library (us): simulate_fmu best of {args.repeats}, wall and CPU time "
          f"of the process, and the 10th percentile of a step's time outside the model's own work; loop: the "
          f"same for doStep + getReal alone, and its parts")
    header = ("simulate_fmu wall", "simulate_fmu CPU", "simulate_fmu p10", "loop", "doStep", "fmpy getReal",
              "raw fmi2GetReal")
    print(f"{'':30s}" + "".join(f"{h:>17s}" for h in header))
    overhead = {}
    for result in results:
        whole, cpu = result["whole"]["library"], result["cpu"]["library"]
        print(f"{'library (s, this worker)':30s}{whole:17.3f}{cpu:17.3f}")
        for name, loop in result["loop"].items():
            overhead[name] = ((result["whole"][name] - whole) / STEPS * 1e6, (result["cpu"][name] - cpu) / STEPS * 1e6,
                              result["between"][name] * 1e6, *(v * 1e6 for v in loop))
            print(f"{name:30s}" + "".join(f"{v:17.1f}" for v in overhead[name]))
    new = overhead["FMU, output cache"]
    for name, old in overhead.items():
        if name != "FMU, output cache":
            print(f"{name[:15] + ' / output cache':30s}" + "".join(f"{o / n:16.2f}x" for o, n in zip(old, new)))


if __name__ == "__main__":
    main()
