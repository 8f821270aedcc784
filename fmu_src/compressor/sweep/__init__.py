"""Parameter sweeps of the compressor model on Dask: study files, cases, runs, results and plots.

    python -m compressor.sweep STUDY.toml --out DIR [--scheduler tcp://host:8786] [--workers N]
    python -m compressor.sweep plot DIR

or, from Python, `run_study(study, out, scheduler=None, workers=None)` and `plot_study(out)`.
Dask and matplotlib are imported only when a study runs or is plotted.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, TextIO

from .case_run import case_summary, run_case
from .cases import generate_cases
from .study import load_study, parse_study

if TYPE_CHECKING:
    from os import PathLike
    from pathlib import Path

    from .runner import StudyRun
    from .study import Study


def run_study(study: str | PathLike[str] | dict[str, Any] | Study, out: str | PathLike[str],
              scheduler: str | None = None, workers: int | None = None, progress: bool = True,
              stream: TextIO | None = None) -> StudyRun:
    """Run a study (path, mapping or `Study`) into the folder `out`; see `runner.run_study`."""
    from .runner import run_study as run
    return run(study, out, scheduler=scheduler, workers=workers, progress=progress, stream=stream)


def plot_study(out: str | PathLike[str]) -> list[Path]:
    """Write the maps and the one-page summary of the study in `out`; see `plots.plot_study`."""
    from .plots import plot_study as plot
    return plot(out)


__all__ = ["case_summary", "generate_cases", "load_study", "parse_study", "plot_study", "run_case", "run_study"]
