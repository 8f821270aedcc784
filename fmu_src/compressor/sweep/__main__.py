"""Command line: run a study, or plot its results.

    python -m compressor.sweep STUDY.toml --out DIR [--scheduler tcp://host:8786] [--workers N] [--quiet]
    python -m compressor.sweep plot DIR

Exit status: 0 when every case is stored (ok or failed), 1 when some case raised an unexpected
error (not stored: run again), 2 for a study file or result folder that is not valid.
"""
from __future__ import annotations

import argparse
from collections.abc import Sequence
import sys

from ..errors import ParameterError


def _run(argv):
    parser = argparse.ArgumentParser(prog="python -m compressor.sweep",
                                     description="Run a parameter study of the compressor model on Dask "
                                                 "(resumes: finished cases in DIR are not run again). "
                                                 "'python -m compressor.sweep plot DIR' draws its maps.")
    parser.add_argument("study", help="study file (TOML): base, duration, settle or until = \"periodic\", [vary], optional [sample]")
    parser.add_argument("--out", required=True, help="result folder (created; a re-run resumes there)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://host:8786 "
                                            "(default: a local cluster on this machine)")
    parser.add_argument("--workers", type=int, help="local worker processes (default: one per core); "
                                                    "with --scheduler, wait until this many have joined")
    parser.add_argument("--quiet", action="store_true", help="no progress line")
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error("--workers must be >= 1")
    from .runner import WorkerSetupError, run_study
    try:
        run = run_study(args.study, args.out, scheduler=args.scheduler, workers=args.workers,
                        progress=not args.quiet)
    except ParameterError as exc:
        print(f"{exc.source}: not valid:", *(f"  {p}" for p in exc.problems), sep="\n", file=sys.stderr)
        return 2
    except WorkerSetupError as exc:
        print(exc, file=sys.stderr)
        return 1
    print(f"ran {run.ran} cases ({run.ok} ok, {run.failed} failed, {len(run.errors)} errors), "
          f"skipped {run.skipped} finished earlier; summary: {run.out / 'summary.parquet'}")
    return 1 if run.errors else 0


def _plot(argv):
    parser = argparse.ArgumentParser(prog="python -m compressor.sweep plot",
                                     description="Maps of minimum film and peak pressure, and a one-page summary")
    parser.add_argument("out", help="result folder of a study")
    args = parser.parse_args(argv)
    from .plots import plot_study
    try:
        written = plot_study(args.out)
    except ParameterError as exc:
        print(f"{exc.source}: ", *exc.problems, sep="\n  ", file=sys.stderr)
        return 2
    for path in written:
        print(path)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "plot":
        return _plot(argv[1:])
    return _run(argv)


if __name__ == "__main__":   # guarded: Dask's spawned worker processes import this module too
    sys.exit(main())
