"""Parameter sweeps of the compressor model on Dask: study files, cases, runs, results and plots.

    python -m compressor.sweep STUDY.toml --out DIR [--scheduler tcp://host:8786] [--workers N]
    python -m compressor.sweep plot DIR

or, from Python, `run_study(study, out, scheduler=None, workers=None)` and `plot_study(out)`.
Dask and matplotlib are imported only when a study runs or is plotted.
"""
from .case_run import case_summary, run_case
from .cases import generate_cases
from .study import load_study, parse_study


def run_study(study, out, scheduler=None, workers=None, progress=True, stream=None):
    """Run a study (path, mapping or `Study`) into the folder `out`; see `runner.run_study`."""
    from .runner import run_study as run
    return run(study, out, scheduler=scheduler, workers=workers, progress=progress, stream=stream)


def plot_study(out):
    """Write the maps and the one-page summary of the study in `out`; see `plots.plot_study`."""
    from .plots import plot_study as plot
    return plot(out)


__all__ = ["case_summary", "generate_cases", "load_study", "parse_study", "plot_study", "run_case", "run_study"]
