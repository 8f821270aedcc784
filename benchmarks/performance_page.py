"""docs/performance.md from the figures of one run of benchmarks/run.py (`--write-docs`): the
machine, the default experiment per bearing model, the step-control configurations side by side, FMU
overhead, start-up, memory, the kernel's film evaluation, and solve_ivp on the same equations when it ran."""
from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "docs" / "performance.md"


def _row(label, figures, models, fmt):
    return f"| {label} | " + " | ".join(fmt(figures[m]) if m in figures else "" for m in models) + " |"


def render(figures, command):
    """The page as markdown text."""
    models = [m for m in ("short", "long", "finite") if m in figures]
    head = "| figure | " + " | ".join(models) + " |\n|---|" + "---|" * len(models)
    rows = [
        _row("RTF, library `simulate`", figures, models, lambda f: f"{f['library_rtf']:.2f}"),
        _row("RTF, through the FMU (fmpy `simulate_fmu`)", figures, models, lambda f: f"{f['fmu_rtf']:.2f}"),
        _row("RTF through the FMU, models alternated in each repeat", figures["fmu_rtf_side_by_side"], models,
             lambda r: f"{r:.2f}"),
        _row("native engine against the Python engine (same run)", figures, models,
             lambda f: f"{f['python_engine_rtf'] / f['library_rtf']:.1f}x"),
        _row("FMU overhead, fmpy `simulate_fmu`", figures, models, lambda f: f"{f['fmu_overhead'] - 1:+.1%}"),
        _row("FMU overhead, bare FMI loop: doStep / doStep + getReal of all outputs", figures, models,
             lambda f: f"{f['fmu_dostep_overhead'] - 1:+.1%} / {f['fmu_dostep_getreal_overhead'] - 1:+.1%}"),
        _row("h_min / p_max error per revolution, upper bearing", figures, models,
             lambda f: f"{f['h_min_error']:.1e} / {f['p_max_error']:.1e}"),
        _row("h_min / p_max error per revolution, lower bearing", figures, models,
             lambda f: f"{f['lower_h_min_error']:.1e} / {f['lower_p_max_error']:.1e}"),
        _row("steps per simulated second", figures, models, lambda f: f"{f['steps_per_s']:.0f}"),
        _row("us per step: native / Python engine", figures, models,
             lambda f: f"{f['us_per_step']:.1f} / {f['python_us_per_step']:.0f}"),
        _row("one film evaluation with tangents in the kernel (us)", figures["film_evaluation_us"], models,
             lambda t: f"{t:.2f}"),
    ]
    fast, slow, fresh = figures["startup"]
    cold, warm = figures["startup_finite"]
    tables = figures["finite_tables"]
    m1, mlong = figures["memory_mib"]
    text = [
        "# Performance",
        "",
        f"*Written by `{command}` on the machine below; every figure on this page comes from that one run.*",
        "",
        f"Machine: {figures['machine']}. Its speed in this run: a pure-Python loop of 10^7 additions took "
        f"{figures['python_loop_s']:.2f} s (compare pages of different runs through it).",
        "",
        "RTF = wall seconds per simulated second of the default experiment (1 ms communication steps, all",
        "outputs recorded), best of the repeats, library and FMU runs alternated so that their ratio is",
        "taken side by side. Errors are the largest per-revolution relative error of each bearing's",
        "minimum film and maximum pressure against a tight reference (steps <= 2 us, corrector tolerance",
        "1e-10, full shaft), the first revolution skipped. The engine is the native kernel unless said.",
        "",
        "## The default experiment, per bearing model",
        "",
        head, *rows,
        "",
        "## Configurations side by side",
        "",
        "The configurations of `benchmarks/run.py` (CONFIGURATIONS), alternated in every repeat over the",
        "reference's interval: the 50 us cap with the full FE shaft, error-controlled steps with the full",
        "shaft, and the default, error-controlled steps with the Craig-Bampton shaft (6 modes). The FMU",
        "runs the full shaft from a parameter set (`parameter_set` = a .toml on table1 with",
        "`shaft.reduction = \"full\"`).",
        "",
        "| configuration | model | RTF library | RTF FMU | steps / s | rejected / s | us / step | "
        "errors: upper h_min / p_max, lower h_min / p_max |",
        "|---|---|---|---|---|---|---|---|",
        *(f"| {name.rsplit(' ', 1)[0]} | {name.rsplit(' ', 1)[1]} | {f['library_rtf']:.2f} | "
          + f"{f['fmu_rtf']:.2f}"
          + f" | {f['steps_per_s']:.0f} | {f['rejected_per_s']:.0f} | {f['us_per_step']:.1f} | "
          + " / ".join(f"{e:.1e}" for e in f["errors"]) + " |"
          for name, f in figures["configurations"].items()),
        "",
        "## Start-up, memory, tables",
        "",
        f"- start-up, fmi2Instantiate to the end of fmi2ExitInitializationMode: {fresh:.3f} s in a fresh process "
        f"(imports numpy and the library), {fast * 1e3:.0f}..{slow * 1e3:.0f} ms for a further instance in the same process;",
        f"- with finite bearings, fresh process: {cold:.2f} s with a cold table cache (the table is computed), "
        f"{warm:.3f} s warm;",
        f"- finite-bearing tables per L/D: dynamic {tables['dynamic_mib']:.2f} MiB (built in {tables['dynamic_build_s']:.1f} s), "
        f"Reynolds {tables['reynolds_mib']:.2f} MiB;",
        f"- peak resident memory of a process simulating through the FMU: {m1:.0f} MiB for 1 s, {mlong:.0f} MiB "
        f"for {figures['memory_long_s']:g} s (the child's own VmHWM; fmpy recording one output).",
        "",
        "## Where the FMU's overhead comes from",
        "",
        "- doStep alone costs the FMU's binary and the Python adapter per communication step;",
        "- reading the outputs after a step enters no Python: the binary answers getReal from the values",
        "  the slave handed over at the end of the step (docs/fmu.md, the output cache;",
        "  `benchmarks/fmu_overhead.py` measures it against the cache off);",
        "- fmpy's `simulate_fmu` adds its own recording loop, which any FMU pays.",
    ]
    scipy = figures.get("scipy")
    if scipy:
        err = lambda e: " / ".join(f"{x:.1e}" for x in e)
        text += ["", "## Against scipy's stiff solvers", "",
                 "`solve_ivp` on the same equations (paper eq. 13 as a first-order ODE), evaluated by the same "
                 f"compiled kernel (assembly and LU: only the integrator differs), 0..{figures['scipy_t_end']:g} s "
                 "from the same initial state, short bearing. Errors per revolution (upper h_min / p_max, lower "
                 "h_min / p_max, the first revolution skipped): ours against the tight reference, solve_ivp's "
                 "against Radau at rtol 1e-9 on the same right-hand side (it takes the ideal cycle's gas at "
                 "each evaluation, having no steps to carry the gas state).", "",
                 "| method | rtol | steps / s | evaluations a step | wall / ours | errors |", "|---|---|---|---|---|---|",
                 f"| ours (Newmark, default) | | {scipy['ours_steps']:.0f} | | 1 ({scipy['ours_wall']:.2f} s) | "
                 f"{err(scipy['ours_errors'])} |"]
        for key, value in scipy.items():
            if key.startswith("ours_"):
                continue
            method, rtol = key.split("_")
            if "wall" in value:
                text.append(f"| {method} | {rtol} | {value['steps']:.0f} | {value['nfev'] / (value['steps'] * figures['scipy_t_end']):.1f} | "
                            f"{value['wall'] / scipy['ours_wall']:.0f}x | {err(value['errors'])} |")
            else:
                text.append(f"| {method} | {rtol} | | | > {value['wall_at_least'] / scipy['ours_wall']:.0f}x (stopped) | |")
    text += ["", "The speed of design studies is in [studies.md](studies.md#speed-of-a-sweep)."]
    return "\n".join(text) + "\n"


def write(figures, command):
    """Write docs/performance.md; returns its path."""
    PAGE.write_text(render(figures, command))
    return PAGE
