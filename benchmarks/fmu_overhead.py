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
  worker's CPU time (on a shared machine the wall time includes waiting for a core).
- loop: 1000 x (doStep + getReal of every output) through fmpy's FMU2Slave against the library's
  advance_to + outputs, in CPU time of the thread, in chunks of 10 steps that every case takes in turn at the same simulated
  time (the machine's drifts hit all alike): overhead per step = the median over the chunks of
  (FMU chunk - library chunk) / 10.
- outside the model: the same chunks' time outside the model's own work (CompressorModel.advance_to
  and outputs, timed inside the FMU too: it shares the worker's library), less the library chunk's,
  median per step: fmpy's calls, the binary, the adapter. The figure to trust on a noisy machine: the
  physics, whose time varies most, is taken out of both.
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
import json, os, statistics, sys, time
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

cases = [{"name": "library"}] + spec["fmus"]
for case in cases:
    whole(case, 0.01)()                       # warm-up: imports, the kernel, caches
best = {case["name"]: float("inf") for case in cases}
cpu = {case["name"]: float("inf") for case in cases}
for r in range(spec["repeats"]):              # alternating, so that drifts of the machine hit all alike
    for case in cases[r % len(cases):] + cases[:r % len(cases)]:
        run = whole(case, steps * h)
        start, start_cpu = time.perf_counter(), time.process_time()
        run()
        best[case["name"]] = min(best[case["name"]], time.perf_counter() - start)
        cpu[case["name"]] = min(cpu[case["name"]], time.process_time() - start_cpu)

# the stepping loop, in chunks taken in turn by every case at the same simulated time
model = CompressorModel(load_parameters("table1"))
def library_chunk(k0):
    for k in range(k0, k0 + chunk):
        model.advance_to(k * h + h)
        model.outputs()
loops = {"library": library_chunk}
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
    def fmu_chunk(k0, fmu=fmu, outs=outs):
        for k in range(k0, k0 + chunk):
            fmu.doStep(k * h, h)
            fmu.getReal(outs)
    loops[case["name"]] = fmu_chunk
# the model's own work (advance_to, outputs), timed inside every case: the FMU shares this
# process's library, so its model calls these same functions
inside = [0.0]
def timed(method):
    def run(*args):
        start = time.thread_time()
        try:
            return method(*args)
        finally:
            inside[0] += time.thread_time() - start
    return run
CompressorModel.advance_to = timed(CompressorModel.advance_to)
CompressorModel.outputs = timed(CompressorModel.outputs)
names = list(loops)
times = {name: [] for name in names}
rest = {name: [] for name in names}
for n, k0 in enumerate(range(0, steps, chunk)):
    for name in names[n % len(names):] + names[:n % len(names)]:
        inside[0] = 0.0
        start = time.thread_time()
        loops[name](k0)
        times[name].append(time.thread_time() - start)
        rest[name].append(times[name][-1] - inside[0])
loop = {name: statistics.median(a - b for a, b in zip(times[name], times["library"])) / chunk
        for name in names if name != "library"}
rest = {name: statistics.median(a - b for a, b in zip(rest[name], rest["library"])) / chunk
        for name in names if name != "library"}
print(json.dumps({"whole": best, "cpu": cpu, "loop": loop, "rest": rest, "library_loop": min(times["library"]) / chunk}))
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
          f"step. Overhead per step over the library (us): simulate_fmu best of {args.repeats} (wall; CPU time of "
          f"the process), loop and outside the model medians of {STEPS // CHUNK} paired chunks (CPU time)")
    header = ("simulate_fmu wall", "simulate_fmu CPU", "loop", "outside the model")
    print(f"{'':30s}" + "".join(f"{h:>19s}" for h in header))
    overhead = {}
    for result in results:
        whole, cpu = result["whole"]["library"], result["cpu"]["library"]
        print(f"{'library: s in this worker':30s}{whole:19.3f}{cpu:19.3f}{result['library_loop'] * STEPS:19.3f}")
        for name, loop in result["loop"].items():
            overhead[name] = ((result["whole"][name] - whole) / STEPS * 1e6, (result["cpu"][name] - cpu) / STEPS * 1e6,
                              loop * 1e6, result["rest"][name] * 1e6)
            print(f"{name:30s}" + "".join(f"{v:19.1f}" for v in overhead[name]))
    new = overhead["FMU, output cache"]
    for name, old in overhead.items():
        if name != "FMU, output cache":
            print(f"{name + ' / output cache':30s}" + "".join(f"{o / n:18.2f}x" for o, n in zip(old, new)))


if __name__ == "__main__":
    main()
