"""Benchmarks of the compressor model: speed, accuracy, FMU overhead, start-up, memory.

    python benchmarks/run.py [--t-end 1.0] [--python-t-end 0.2] [--scipy-t-end 0.1] [--memory-long 10]
                             [--skip-scipy] [--write-docs]

Prints, side by side from one run on this machine:
- real-time factor (wall s per simulated s) of the library `simulate` with the native kernel (the
  default engine) and with the Python integrator (the reference, over --python-t-end), and of
  compressor.fmu driven by fmpy, for the short (default) and the long bearing, best of --repeats
  runs taken alternately; FMU overhead = FMU time / library time (both native), through fmpy's
  simulate_fmu and through a bare FMI loop (doStep only; doStep + getReal of all outputs); the FMU's
  RTF of the bearing models alternated in each repeat, for their ratios;
- accuracy: per-revolution minimum film thickness and maximum film pressure of both bearings
  against a tight reference run (steps <= 2 us, corrector tolerance 1e-10, full shaft);
- the configurations side by side (CONFIGURATIONS: the 50 us cap with the full shaft, error-
  controlled steps with the full shaft, and the default: error-controlled steps with the
  Craig-Bampton shaft), library and FMU;
- the same equations by scipy.integrate.solve_ivp (Radau, BDF, LSODA), evaluated by the same
  compiled kernel (its assembly and LU: only the integrator differs): steps per simulated second,
  evaluations a step, both bearings' errors against Radau at rtol 1e-9 on the same right-hand side,
  and the time ratio to ours over the same interval;
- start-up: fmi2Instantiate to the end of fmi2ExitInitializationMode (finite bearing: with a cold and
  a warm table cache);
- one film evaluation with its tangents (force, stiffness, damping, h_min, p_max) in the kernel, per
  bearing model, and the finite model's table memory and build time per L/D;
- peak resident memory of a process simulating 1 s and --memory-long s through the FMU.
Needs compressor.fmu built (python build_fmu.py).
"""
import argparse
import functools
import json
import math
import os
from pathlib import Path
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np

import performance_page
from compressor.interface import choice
from compressor.simulation import TIGHT_REFERENCE

ROOT = Path(__file__).resolve().parents[1]
FMU = ROOT / "compressor.fmu"


def machine():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import scipy
    return (f"{platform.node()} | {cpu} | {os.cpu_count()} cores | Python {platform.python_version()} | "
            f"numpy {np.__version__} | scipy {scipy.__version__}")


def python_loop_s(repeats=3):
    """Best wall time (s) of a pure-Python loop of 1e7 additions: the machine's speed this run, so
    that figures of runs on different days (or a throttled machine) can be compared."""
    best = math.inf
    for _ in range(repeats):
        start, total = time.perf_counter(), 0
        for i in range(10 ** 7):
            total += i
        best = min(best, time.perf_counter() - start)
    return best


def params_for(model, **changes):
    from compressor.parameters import load_parameters
    return load_parameters("table1").replace(bearings__model=model, **changes)


def timed(fn, *args, **kwargs):
    start = time.perf_counter()
    out = fn(*args, **kwargs)
    return time.perf_counter() - start, out


# the per-revolution extremes compared with the tight reference, both bearings
EXTREMES = ("upper_h_min", "upper_p_max", "lower_h_min", "lower_p_max")


def revolution_extremes(revs):
    return np.array([[r[k] for k in EXTREMES] for r in revs])


def library_run(model, t_end, engine="native", **changes):
    from compressor.simulation import simulate
    wall, result = timed(simulate, params_for(model, integrator__engine=engine, **changes), t_end=t_end,
                         output_interval=1e-3)
    return wall, result


def fmu_run(model, t_end, **start_values):
    from fmpy import simulate_fmu
    wall, _ = timed(simulate_fmu, str(FMU), stop_time=t_end, output_interval=1e-3,
                    start_values={"bearing_model": choice("bearing_model", model), **start_values})
    return wall


@functools.cache
def full_shaft_set():
    """The path of a parameter set: table1 with the full FE shaft (the FMU has no parameter for the
    shaft reduction; its parameter_set takes a file), written once into a temporary folder."""
    path = Path(tempfile.gettempdir()) / "compressor_benchmark_full_shaft.toml"
    path.write_text('[meta]\nname = "full_shaft"\nbase = "table1"\ndescription = "table1, full FE shaft"\n\n'
                    '[shaft]\nreduction = "full"\n')
    return str(path)


# configurations compared side by side: name -> (library parameter changes, FMU start values; the
# FMU takes a library change of the shaft reduction from full_shaft_set, see fmu_starts)
FULL_SHAFT = {"shaft__reduction": "full"}
CONFIGURATIONS = {
    "50 us cap, full shaft": ({"integrator__error_tolerance": 0.0, "integrator__max_step": 5e-5, **FULL_SHAFT},
                              {"error_tolerance": 0.0, "max_step": 5e-5}),
    "error-controlled, full shaft": (FULL_SHAFT, {}),
    "error-controlled, reduced (default)": ({}, {}),
}


def fmu_starts(changes, starts):
    """The FMU start values of a configuration: its own, and the full-shaft parameter set where
    the library changes name the full shaft (the FMU has no parameter for the reduction)."""
    return {**starts, "parameter_set": full_shaft_set()} if changes.get("shaft__reduction") == "full" else starts


def configurations_side_by_side(models, t_end, repeats, reference_revs):
    """Library and FMU RTF, steps, rejections, us per step and errors of each CONFIGURATIONS entry
    per bearing model, the configurations alternated in every repeat; prints and returns them."""
    print(f"\nstep control side by side over {t_end:g} s (best of {repeats}, configurations alternated):")
    print(f"{'configuration':<38}{'model':<8}{'RTF lib':>8}{'RTF fmu':>8}{'steps/s':>9}{'rej/s':>7}{'us/step':>8}"
          "   errors: upper h_min / p_max, lower h_min / p_max")
    figures = {}
    for model in models:
        walls = {name: ([], []) for name in CONFIGURATIONS}
        runs = {}
        for _ in range(repeats):
            for name, (changes, starts) in CONFIGURATIONS.items():
                wall, runs[name] = library_run(model, t_end, **changes)
                walls[name][0].append(wall)
                walls[name][1].append(fmu_run(model, t_end, **fmu_starts(changes, starts)))
        for name, (lib_walls, fmu_walls) in walls.items():
            run = runs[name]
            rtf_lib = min(lib_walls) / t_end
            rtf_fmu = min(fmu_walls) / t_end
            e = errors(revolution_extremes(run.revolutions), reference_revs[model])
            figures[f"{name} {model}"] = {"library_rtf": rtf_lib, "fmu_rtf": rtf_fmu, "steps_per_s": run.steps / t_end,
                                          "rejected_per_s": run.rejected / t_end,
                                          "us_per_step": min(lib_walls) / run.steps * 1e6, "errors": e}
            print(f"{name:<38}{model:<8}{rtf_lib:>8.3f}{rtf_fmu:>8.3f}{run.steps / t_end:>9.0f}{run.rejected / t_end:>7.0f}"
                  f"{min(lib_walls) / run.steps * 1e6:>8.1f}   " + " / ".join(f"{x:.1e}" for x in e))
    return figures


def fmu_loop(model, t_end, read_outputs, step=1e-3):
    """Wall time of a bare FMI loop over compressor.fmu (no fmpy simulate_fmu): doStep at `step`,
    and getReal of all outputs after each step when read_outputs."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(FMU))
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    model_vr = next(v.valueReference for v in md.modelVariables if v.name == "bearing_model")
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(FMU)), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="loop")
    fmu.instantiate()
    fmu.setInteger([model_vr], [choice("bearing_model", model)])   # a fixed parameter: before initialization mode
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    start = time.perf_counter()
    for k in range(int(round(t_end / step))):
        fmu.doStep(k * step, step)
        if read_outputs:
            fmu.getReal(outs)
    wall = time.perf_counter() - start
    fmu.terminate()
    fmu.freeInstance()
    return wall


def startup(repeats=3):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(FMU))
    folder = extract(str(FMU))
    times = []
    for k in range(repeats):
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName=f"s{k}")
        start = time.perf_counter()
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        times.append(time.perf_counter() - start)
        fmu.terminate()
        fmu.freeInstance()
    return min(times), max(times)


def startup_fresh(model="short", cache=None):
    """Start-up in a fresh process: the first instantiation also imports numpy and the library (and,
    for the finite bearing, reads its tables from the cache folder `cache`, or computes them there)."""
    code = ("import time; from fmpy import extract, read_model_description; from fmpy.fmi2 import FMU2Slave; "
            f"md = read_model_description({str(FMU)!r}); d = extract({str(FMU)!r}); "
            "f = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, "
            "instanceName='s'); vr = next(v.valueReference for v in md.modelVariables if v.name == 'bearing_model'); "
            f"t0 = time.perf_counter(); f.instantiate(); f.setInteger([vr], [{choice('bearing_model', model)}]); f.setupExperiment(startTime=0.0); "
            "f.enterInitializationMode(); f.exitInitializationMode(); print(time.perf_counter() - t0)")
    env = dict(os.environ, **({"XDG_CACHE_HOME": str(cache)} if cache else {}))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    return float(done.stdout.strip().splitlines()[-1])


def native_theories():
    """The film theories of the registry that the kernel has (a kernel code)."""
    from compressor import films
    return tuple(n for n in films.names() if films.get(n).kernel_code is not None)


def film_evaluation_us(model, count=20000, repeats=5):
    """Best us per film evaluation with tangents in the kernel over `count` random journal states."""
    from compressor import native
    from compressor.parameters import load_parameters
    from compressor.system import bearing_from_parameters
    rng = np.random.default_rng(1)
    eps, att = rng.uniform(0.02, 0.97, count), rng.uniform(0.0, 2 * math.pi, count)
    states = np.column_stack((eps * 15e-6 * np.cos(att), eps * 15e-6 * np.sin(att),
                              rng.normal(0.0, 5e-3, (count, 2)), rng.uniform(0.0, 330.0, count)))
    bearing = bearing_from_parameters(load_parameters("table1").with_values({"bearings.model": model}), "upper")
    return min(timed(native.bearing_values_many, bearing, states)[0] for _ in range(repeats)) / count * 1e6


def table_figures(ratio=0.5):
    """Per L/D: table memory (MiB) and build time (s) of the dynamic table; memory of the Reynolds one."""
    from compressor import film_tables
    build, table = timed(film_tables.build_table, ratio, "dynamic")
    n_u, n_alpha = film_tables.TABLE_NODES["reynolds"]
    reynolds_bytes = (n_u + film_tables.PAD) * (n_alpha + film_tables.PAD) * len(film_tables.QUANTITIES) * 8
    return table.nbytes / 2 ** 20, build, reynolds_bytes / 2 ** 20


def peak_memory(t_end):
    """Peak RSS (MiB) of a fresh process simulating t_end s through the FMU, fmpy recording one
    output (with all recorded, fmpy's own result lists grow by ~15 MiB per 10 s).

    VmHWM of the child's own address space: getrusage's ru_maxrss would inherit the parent's peak
    through vfork + exec on Linux (measured: 178 MiB reported after the scipy runs, 45 MiB true).
    """
    code = ("from fmpy import simulate_fmu; "
            f"simulate_fmu({str(FMU)!r}, stop_time={t_end}, output_interval=1e-3, output=['upper_h_min_step']); "
            "print([l for l in open('/proc/self/status') if l.startswith('VmHWM')][0].split()[1])")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return int(done.stdout.strip().splitlines()[-1]) / 1024.0


class OutOfTime(Exception):
    pass


def scipy_run(method, rtol, t_end, budget):
    """The same equations (paper eq. 13) as a first-order ODE for solve_ivp; per-revolution extremes
    of both bearings. The right-hand side is the native kernel's assembly and solve, as in our
    integrator. solve_ivp has no accepted steps to carry the cylinder's gas from, so each evaluation
    takes the gas of the ideal cycle on the piston's direction at its state (GasCycle.start): its
    errors are taken against Radau at SCIPY_REFERENCE_RTOL on the same right-hand side.

    Returns (wall s, extremes or None, evaluations, accepted steps, finished); a run is stopped
    after `budget` s.
    """
    from scipy.integrate import solve_ivp
    from compressor.integrator import StepControl
    from compressor.native import NativeKernel
    from compressor.system import CompressorSystem
    params = params_for("short")
    system = CompressorSystem(params)
    kernel = NativeKernel(system, StepControl.from_parameters(params))
    x0, v0 = system.initial_conditions()
    n = len(x0)
    start = time.perf_counter()
    count = [0]

    def rhs(t, y):
        count[0] += 1
        if time.perf_counter() - start > budget:
            raise OutOfTime
        system.start_gas(t, y[:n], y[n:])
        return np.concatenate((y[n:], kernel.solve(y[:n], y[n:])[system.accel_index]))

    try:
        sol = solve_ivp(rhs, (0.0, t_end), np.concatenate((x0, v0)), method=method, rtol=rtol,
                        atol=np.concatenate((system.scale, system.scale * 1e3)) * rtol, dense_output=True)
    except OutOfTime:
        return time.perf_counter() - start, None, count[0], 0, False
    except Exception:  # a film state outside the clearance, a singular system: the method failed
        return time.perf_counter() - start, None, count[0], 0, True
    wall = time.perf_counter() - start
    if not sol.success:
        return wall, None, sol.nfev, len(sol.t) - 1, True
    return wall, extremes_from_dense(system, sol.sol, t_end, x0[0]), sol.nfev, len(sol.t) - 1, True


def extremes_from_dense(system, sol, t_end, theta0, dt=2e-6):
    """Per revolution, both bearings' minimum film and maximum pressure (EXTREMES' order) from a
    dense solution sampled every dt."""
    n = system.ndof + 1
    rows, k_rev = [], 0
    current = [math.inf, 0.0, math.inf, 0.0]
    for t in np.arange(0.0, t_end, dt):
        y = sol(t)
        x, v = y[:n], y[n:]
        k = int((x[0] - theta0) // (2 * math.pi))
        if k > k_rev:
            rows.append(tuple(current))
            current, k_rev = [math.inf, 0.0, math.inf, 0.0], k
        for b, (bearing, (i, j)) in enumerate(zip(system.bearings, system.journal_dofs)):
            h_min, p_max = bearing.extremes(x[1 + i], x[1 + j], v[1 + i], v[1 + j], v[0])
            current[2 * b] = min(current[2 * b], h_min)
            current[2 * b + 1] = max(current[2 * b + 1], p_max)
    return np.array(rows)


def errors(values, reference):
    """Largest relative error per column of `values` (the first columns of EXTREMES) against the
    reference, the first (start-up) revolution skipped."""
    m, n = min(len(values), len(reference)), values.shape[1] if values.ndim == 2 else len(EXTREMES)
    if m < 2:
        return (math.nan,) * n   # no revolution after the first
    rel = np.abs(values[1:m] / reference[1:m, :n] - 1.0)
    return tuple(float(e) for e in rel.max(axis=0))


# solve_ivp's runs: (method, rtol); its reference: Radau at this rtol on the same right-hand side
SCIPY_RUNS = (("Radau", 1e-2), ("Radau", 3e-3), ("Radau", 1e-3), ("BDF", 1e-3), ("BDF", 1e-4), ("LSODA", 1e-4))
SCIPY_REFERENCE_RTOL = 1e-9


def scipy_comparison(args, reference_revs):
    """solve_ivp against ours on the short bearing over --scipy-t-end: steps and evaluations per
    simulated second, wall time against ours, per-revolution errors of both bearings (ours against
    the tight Newmark reference, solve_ivp's against its own tight Radau run)."""
    t_s = args.scipy_t_end
    wall_ours, ours = min((library_run("short", t_s) for _ in range(3)), key=lambda r: r[0])
    e_ours = errors(revolution_extremes(ours.revolutions), reference_revs)
    figures = {"ours_wall": wall_ours, "ours_errors": e_ours, "ours_steps": ours.steps / t_s}
    print(f"\nsolve_ivp on the same equations, 0..{t_s:g} s, short bearing; per-revolution errors, upper h_min / "
          f"p_max, lower h_min / p_max, first revolution skipped; ours against the tight reference: "
          f"{wall_ours:.2f} s, {ours.steps / t_s:.0f} steps/s, " + " / ".join(f"{e:.1e}" for e in e_ours))
    _, reference, nfev, steps, finished = scipy_run("Radau", SCIPY_REFERENCE_RTOL, t_s, 20 * args.scipy_budget)
    if reference is None:
        print(f"  its reference, Radau rtol {SCIPY_REFERENCE_RTOL:g}, did not finish: no solve_ivp comparison")
        return figures
    print(f"  against Radau rtol {SCIPY_REFERENCE_RTOL:g} on the same right-hand side ({steps / t_s:.0f} steps/s):")
    for method, rtol in SCIPY_RUNS:
        wall, ext, nfev, steps, finished = scipy_run(method, rtol, t_s, args.scipy_budget)
        key = f"{method}_{rtol:g}"
        if not finished:
            figures[key] = {"wall_at_least": wall, "nfev": nfev}
            print(f"  {method:<6} rtol {rtol:g}: not done after {wall:.0f} s (>= {wall / wall_ours:.0f}x ours), "
                  f"{nfev} evaluations")
            continue
        if ext is None or len(ext) < 2:
            print(f"  {method:<6} rtol {rtol:g}: failed after {wall:.1f} s ({nfev} evaluations)")
            continue
        e = errors(ext, reference)
        figures[key] = {"wall": wall, "errors": e, "nfev": nfev, "steps": steps / t_s}
        print(f"  {method:<6} rtol {rtol:g}: {wall:8.2f} s ({wall / wall_ours:6.1f}x ours), {steps / t_s:.0f} steps/s, "
              f"{nfev / steps:.1f} evaluations a step, errors " + " / ".join(f"{x:.1e}" for x in e))
    return figures


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=1.0)
    parser.add_argument("--python-t-end", type=float, default=0.2, help="simulated s for the Python engine")
    parser.add_argument("--scipy-t-end", type=float, default=0.1)
    parser.add_argument("--memory-long", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=5, help="runs of library and FMU, best taken")
    parser.add_argument("--skip-scipy", action="store_true")
    parser.add_argument("--models", nargs="+", default=list(native_theories()), help="bearing models to run")
    parser.add_argument("--scipy-budget", type=float, default=120.0, help="wall seconds per solve_ivp run")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    parser.add_argument("--write-docs", action="store_true", help="write docs/performance.md from this run")
    args = parser.parse_args(argv)
    figures = {"machine": machine(), "python_loop_s": python_loop_s()}
    print(f"machine: {figures['machine']}; a Python loop of 1e7 additions takes {figures['python_loop_s']:.2f} s")
    print(f"\n{'case':<28}{'wall (s)':>10}{'RTF':>8}   per-revolution errors: upper h_min / p_max, lower h_min / p_max")
    reference_revs = {}
    for model in args.models:
        wall_ref, ref = library_run(model, min(args.t_end, 0.2), **TIGHT_REFERENCE)
        reference_revs[model] = revolution_extremes(ref.revolutions)
        # library and FMU alternately, best of `repeats` each: the ratio is taken side by side
        walls_lib, walls_fmu, walls_step, walls_read = [], [], [], []
        for _ in range(args.repeats):
            w, lib = library_run(model, args.t_end)
            walls_lib.append(w)
            walls_fmu.append(fmu_run(model, args.t_end))
            walls_step.append(fmu_loop(model, args.t_end, read_outputs=False))
            walls_read.append(fmu_loop(model, args.t_end, read_outputs=True))
        wall_lib, wall_fmu = min(walls_lib), min(walls_fmu)
        wall_step, wall_read = min(walls_step), min(walls_read)
        wall_py, py = min((library_run(model, args.python_t_end, engine="python") for _ in range(args.repeats)),
                          key=lambda r: r[0])
        e_lib = errors(revolution_extremes(lib.revolutions), reference_revs[model])
        e_py = errors(revolution_extremes(py.revolutions), reference_revs[model])
        rtf_lib, rtf_py = wall_lib / args.t_end, wall_py / args.python_t_end
        figures[model] = {"library_rtf": rtf_lib, "python_engine_rtf": rtf_py, "fmu_rtf": wall_fmu / args.t_end,
                          "fmu_overhead": wall_fmu / wall_lib, "fmu_dostep_overhead": wall_step / wall_lib,
                          "fmu_dostep_getreal_overhead": wall_read / wall_lib,
                          **dict(zip(("h_min_error", "p_max_error", "lower_h_min_error", "lower_p_max_error"), e_lib)),
                          "steps_per_s": lib.steps / args.t_end, "rejected": lib.rejected,
                          "us_per_step": wall_lib / lib.steps * 1e6, "python_us_per_step": wall_py / py.steps * 1e6}
        print(f"{'library native ' + model:<28}{wall_lib:>10.2f}{rtf_lib:>8.2f}   " + " / ".join(f"{e:.2e}" for e in e_lib))
        print(f"{'library python ' + model:<28}{wall_py:>10.2f}{rtf_py:>8.2f}   " + " / ".join(f"{e:.2e}" for e in e_py)
              + f"   over {args.python_t_end:g} s: native is {rtf_py / rtf_lib:.1f}x faster")
        print(f"{'fmu (fmpy) ' + model:<28}{wall_fmu:>10.2f}{wall_fmu / args.t_end:>8.2f}"
              f"{'':>11}{'':>11}   overhead {wall_fmu / wall_lib - 1:+.1%}, "
              f"{lib.steps / args.t_end:.0f} steps/s, {lib.rejected} rejected")
        print(f"{'  fmi loop: doStep':<28}{wall_step:>10.2f}{wall_step / args.t_end:>8.2f}{'':>22}"
              f"   overhead {wall_step / wall_lib - 1:+.1%}")
        print(f"{'  fmi loop: + getReal(all)':<28}{wall_read:>10.2f}{wall_read / args.t_end:>8.2f}{'':>22}"
              f"   overhead {wall_read / wall_lib - 1:+.1%}")
    figures["configurations"] = configurations_side_by_side(args.models, min(args.t_end, 0.2), args.repeats,
                                                            reference_revs)
    # the models one after the other in each repeat: the load of this shared machine changes between
    # the blocks above, so their ratios are taken here, side by side
    side = {m: [] for m in args.models}
    for _ in range(args.repeats):
        for m in args.models:
            side[m].append(fmu_run(m, args.t_end))
    best = {m: min(w) / args.t_end for m, w in side.items()}
    figures["fmu_rtf_side_by_side"] = best
    print("\nRTF through the FMU, models alternated: " + ", ".join(f"{m} {r:.2f}" for m, r in best.items())
          + "".join(f"; {m} / short {best[m] / best['short']:.2f}" for m in best if m != "short" and "short" in best))
    evaluation = {m: film_evaluation_us(m) for m in native_theories()}
    figures["film_evaluation_us"] = evaluation
    print("\none film evaluation with tangents in the kernel (us): "
          + ", ".join(f"{m} {t:.2f}" for m, t in evaluation.items()))
    mib, build, reynolds_mib = table_figures()
    figures["finite_tables"] = {"dynamic_mib": mib, "dynamic_build_s": build, "reynolds_mib": reynolds_mib}
    print(f"finite tables per L/D: dynamic {mib:.2f} MiB (built in {build:.2f} s), reynolds {reynolds_mib:.2f} MiB")
    if not args.skip_scipy:
        figures["scipy"], figures["scipy_t_end"] = scipy_comparison(args, reference_revs["short"]), args.scipy_t_end
    fast, slow = startup()
    fresh = startup_fresh()
    figures["startup"] = [fast, slow, fresh]
    print(f"\nstart-up (instantiate .. exitInitializationMode): {fresh:.3f} s in a fresh process (imports "
          f"numpy and the library), {fast:.3f}..{slow:.3f} s for further instances in the same process")
    with tempfile.TemporaryDirectory() as cache:
        cold, warm = startup_fresh("finite", cache), startup_fresh("finite", cache)
    figures["startup_finite"] = [cold, warm]
    print(f"start-up with finite bearings, fresh process: {cold:.3f} s with a cold table cache, {warm:.3f} s warm")
    m1, mlong = peak_memory(1.0), peak_memory(args.memory_long)
    figures["memory_mib"], figures["memory_long_s"] = [m1, mlong], args.memory_long
    print(f"peak RSS through the FMU: {m1:.0f} MiB for 1 s, {mlong:.0f} MiB for {args.memory_long:g} s")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2, default=float))
    if args.write_docs:
        command = "python benchmarks/run.py " + " ".join(argv if argv is not None else sys.argv[1:])
        print(f"wrote {performance_page.write(figures, command.strip())}")


if __name__ == "__main__":
    main()
