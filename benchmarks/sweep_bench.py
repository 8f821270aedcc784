"""Benchmark of parameter sweeps on Dask (not a test): prints every figure of the README's sweep table.

    python benchmarks/sweep_bench.py [--quick]

1. throughput of 2 local workers against 1 on the same cases (target >= 1.8x), best of 3 alternating;
2. scheduling and writing overhead per case: a study on 1 worker against the same cases run by
   `run_case` in a plain loop in this process, as % of a 0.2 s case (target <= 5 %);
3. what building the model costs per case (is a model cache per parameter shape worth it?);
4. resident memory of each worker process over 500 cases (target: flat);
5. cases per hour per core of the example study models/studies/clearance_viscosity.toml.
Clusters are started and warmed (kernel loaded) before timing; the times include run_study's
client connection, worker check, result files and parquet tables.
"""
import argparse
import logging
import os
from pathlib import Path
import tempfile
import threading
import time

ROOT = Path(__file__).resolve().parents[1]

from distributed import Client, LocalCluster
import psutil  # a dependency of distributed
import pyarrow.parquet as pq

from compressor.model import CompressorModel
from compressor.sweep import generate_cases, load_study, run_case, run_study
from compressor.sweep.runner import prepare_worker

# a case of ~0.2 s of wall time here: 0.3 s simulated at 0.1 ms outputs (RTF ~0.65)
CASE_STUDY = {"base": "table1", "duration": "0.3 s", "settle": "0.1 s",
              "vary": {"bearings.upper_clearance": {"from": "10 um", "to": "16 um", "count": 4},
                       "bearings.viscosity": {"from": "4 mPa.s", "to": "8 mPa.s", "count": 4}}}


def cluster(workers):
    c = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                     silence_logs=logging.WARNING)
    with Client(c) as client:
        client.run(prepare_worker)   # import and load the kernel before timing
    return c


def timed_study(spec, address):
    """(wall time of run_study, sum of the cases' own times on the workers) of a study, in s."""
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        run = run_study(spec, out, scheduler=address, progress=False, stream=open(os.devnull, "w"))
        wall = time.perf_counter() - start
        table = pq.read_table(Path(out) / "summary.parquet", columns=["elapsed", "cpu_time"])
        inside, cpu = sum(table["elapsed"].to_pylist()), sum(table["cpu_time"].to_pylist())
    assert not run.errors and run.ran == run.total, run
    return wall, inside, cpu


def throughput_and_overhead(repeats):
    study = load_study(CASE_STUDY)
    cases = generate_cases(study)
    run_case(study, cases[0])   # this process's kernel loaded
    clusters = {n: cluster(n) for n in (1, 2)}
    best = {"serial": (float("inf"), 0.0, 0.0), 1: (float("inf"), 0.0, 0.0), 2: (float("inf"), 0.0, 0.0)}
    try:
        for _ in range(repeats):
            start = time.perf_counter()
            for case in cases:
                run_case(study, case)
            best["serial"] = min(best["serial"], (time.perf_counter() - start, 0.0, 0.0))
            for n, c in clusters.items():
                best[n] = min(best[n], timed_study(CASE_STUDY, c.scheduler_address))
    finally:
        for c in clusters.values():
            c.close()
    n = len(cases)
    per_case = best["serial"][0] / n
    (wall1, inside1, _), (wall2, inside2, _) = best[1], best[2]
    print(f"cases: {n} of {study.duration} s simulated, {per_case:.3f} s each in a plain loop (best of {repeats})")
    print(f"1 worker: {wall1:.2f} s, 2 workers: {wall2:.2f} s -> throughput ratio {wall1 / wall2:.2f}x (target >= 1.8x); "
          f"a case's own time on the workers: {inside1 / n:.3f} s (1 worker), {inside2 / n:.3f} s (2 workers)")
    print(f"  ratio the cases' own times allow (the CPU the workers got): {2 * inside1 / inside2:.2f}x; "
          f"workers busy {100 * inside1 / wall1:.0f} % (1) and {100 * inside2 / (2 * wall2):.0f} % (2) of the wall time")
    overhead = (wall1 - inside1) / n
    print(f"overhead per case, 1 worker (wall - the cases' own time): {overhead * 1e3:.1f} ms = "
          f"{100 * overhead / 0.2:.1f} % of a 0.2 s case (target <= 5 %); against the plain loop: "
          f"{(wall1 / n - per_case) * 1e3:.1f} ms")
    return study, cases, per_case


def model_build(study, cases, per_case):
    """The model of a new parameter set: what a cache per parameter shape could at most save."""
    times = []
    for case in cases:
        params = study.base.with_values(case.values)
        start = time.perf_counter()
        CompressorModel(params)
        times.append(time.perf_counter() - start)
    build = min(times)
    print(f"model build per case: {build * 1e3:.2f} ms = {100 * build / per_case:.1f} % of the case "
          "(the compiled kernel is loaded once per worker process)")


def memory_over_cases(count):
    spec = {"base": "table1", "duration": "0.05 s", "settle": "0.02 s",
            "sample": {"count": count, "seed": 3},
            "vary": {"bearings.upper_clearance": {"from": "10 um", "to": "16 um"},
                     "bearings.viscosity": {"from": "4 mPa.s", "to": "8 mPa.s"}}}
    c = cluster(2)
    samples = []
    stop = threading.Event()

    def sample_memory():
        with Client(c.scheduler_address) as client:
            pids = client.run(os.getpid)
            while not stop.is_set():
                samples.append({a: psutil.Process(p).memory_info().rss for a, p in pids.items()})
                stop.wait(0.5)

    sampler = threading.Thread(target=sample_memory)
    sampler.start()
    try:
        with tempfile.TemporaryDirectory() as out:
            run_study(spec, out, scheduler=c.scheduler_address, progress=False, stream=open(os.devnull, "w"))
            done = len(list(Path(out).glob("cases/*.json")))
    finally:
        stop.set()
        sampler.join()
        c.close()
    mib = 2.0 ** 20
    for address in samples[0]:
        series = [s[address] / mib for s in samples if address in s]
        quarters = [series[min(len(series) - 1, len(series) * q // 4)] for q in range(5)]
        print(f"worker {address}: RSS over {done} cases at 0, 1/4, 1/2, 3/4, all of the run: "
              + ", ".join(f"{v:.1f}" for v in quarters) + f" MiB (max {max(series):.1f})")


def example_study():
    path = ROOT / "models" / "studies" / "clearance_viscosity.toml"
    study = load_study(path)
    n = len(generate_cases(study))
    c = cluster(2)
    try:
        wall, inside, cpu = timed_study(path, c.scheduler_address)
    finally:
        c.close()
    print(f"example study ({path.name}): {n} cases of {study.duration} s in {wall:.1f} s on 2 workers: "
          f"{n / wall * 3600 / 2:.0f} cases per hour per core; a case's own time {inside / n:.2f} s, its CPU "
          f"time {cpu / n:.2f} s on average: {3600 * n / cpu:.0f} cases per hour per free core")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1 repeat, 100 cases for the memory")
    parser.add_argument("--memory-only", type=int, metavar="CASES", help="only the memory over CASES cases")
    parser.add_argument("--example-only", action="store_true", help="only the example study")
    args = parser.parse_args()
    if args.example_only:
        example_study()
        return
    if args.memory_only:
        memory_over_cases(args.memory_only)
        return
    logging.getLogger("distributed").setLevel(logging.WARNING)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at start")
    study, cases, per_case = throughput_and_overhead(1 if args.quick else 3)
    model_build(study, cases, per_case)
    memory_over_cases(100 if args.quick else 500)
    example_study()
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
