"""The platforms side by side: FMU sizes, start-up of the self-contained FMU against the lean one
on Linux, and the win64 binaries' per-step cost under wine against linux64.

    python benchmarks/platforms.py [--repeats 3] [--keep DIR]

It builds compressor.fmu twice (lean, and --self-contained) for every platform this machine can
build, and runs each in the repository's C host (examples/c_host/fmi2_host.c), compiled for
linux64 and, with mingw-w64, for win64 (run by wine). Every figure is the best of `repeats` runs,
each a fresh process (wall time of the whole process, from a clean environment):
- start-up: a run of one 1 ms step (loading, starting Python, instantiation, initialisation);
- per step: (run of 0.5 s - run of 0.05 s) / 450 steps of 1 ms, start-up cancelled out.
Under wine the win64 start-up includes wine's own start; its per-step figure is the FMU's. Printed as a Markdown table, with the machine.
"""
import argparse
import os
from pathlib import Path
import platform
import subprocess
import sys
import tempfile
import time
import zipfile

ROOT = Path(__file__).resolve().parents[1]
HOST = ROOT / "examples" / "c_host" / "fmi2_host.c"
CLEAN = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/root"), "WINEDEBUG": "-all"}


def build(dest):
    from compressor_build import fmus as fmu_build, platforms as fmu_platforms
    lean = fmu_build.build_one("compressor", dest / "lean")
    contained = fmu_build.build_one("compressor", dest / "self_contained", self_contained=True)
    return lean, contained, fmu_build


def prepare(fmu, folder):
    from fmpy import read_model_description
    zipfile.ZipFile(fmu).extractall(folder)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}["crank_speed"]
    return md.coSimulation.modelIdentifier, md.guid, str(vr)


def timed(command, repeats):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        run = subprocess.run(command, capture_output=True, text=True, env=CLEAN, stdin=subprocess.DEVNULL,
                             timeout=600)
        elapsed = time.perf_counter() - t0
        if run.returncode != 0:
            raise SystemExit(f"{command[:3]} failed ({run.returncode}): {run.stderr[-1500:]}")
        best = min(best, elapsed)
    return best


def measure(host_command, folder, ident, guid, vr, repeats):
    def run(stop):
        return timed([*host_command, folder, ident, guid, stop, "0.001", vr], repeats)
    start = run("0.001")
    step = (run("0.5") - run("0.05")) / 450
    return start, step


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--keep", help="build into this folder (default: a temporary one)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        dest = Path(args.keep or tmp)
        lean, contained, fmu_build = build(dest)
        cc_host = dest / "fmi2_host"
        subprocess.run(["cc", "-O1", "-o", str(cc_host), str(HOST), "-ldl"], check=True)
        rows = [("compressor.fmu size, lean (MB)", f"{lean.stat().st_size / 1e6:.2f}"),
                ("compressor.fmu size, self-contained (MB)", f"{contained.stat().st_size / 1e6:.1f}")]
        figures = {}
        for kind, fmu in (("lean", lean), ("self-contained", contained)):
            ident, guid, vr = prepare(fmu, dest / f"x-{kind}")
            figures["linux64", kind] = measure([str(cc_host)], str(dest / f"x-{kind}"), ident, guid, vr, args.repeats)
        wine = "/usr/lib/wine/wine64"
        if fmu_platforms.cross_compiler() and os.path.exists(wine):
            win_host = dest / "fmi2_host.exe"
            subprocess.run([*fmu_platforms.cross_compiler(), "-O1", "-o", str(win_host), str(HOST)], check=True)
            ident, guid, vr = prepare(contained, dest / "x-self-contained")
            folder = "Z:" + str((dest / "x-self-contained").resolve())
            figures["win64 (wine)", "self-contained"] = measure([wine, str(win_host)], folder, ident, guid, vr,
                                                                args.repeats)
        print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
              f"Python {sys.version.split()[0]}, {platform.platform()}\n")
        print("| figure | value |\n|---|---|")
        for name, value in rows:
            print(f"| {name} | {value} |")
        for (plat, kind), (start, step) in figures.items():
            print(f"| {plat} {kind}: start-up (s) | {start:.2f} |")
            print(f"| {plat} {kind}: per 1 ms step (ms) | {step * 1e3:.3f} |")
        lean_start, lean_step = figures["linux64", "lean"]
        sc_start, sc_step = figures["linux64", "self-contained"]
        print(f"| start-up ratio, self-contained / lean (linux64) | {sc_start / lean_start:.2f} |")
        if ("win64 (wine)", "self-contained") in figures:
            win_step = figures["win64 (wine)", "self-contained"][1]
            print(f"| per-step ratio, win64 under wine / linux64 (self-contained) | {win_step / sc_step:.2f} |")


if __name__ == "__main__":
    main()
