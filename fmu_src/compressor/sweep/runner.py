"""Run a study's cases as tasks on Dask (dask.distributed), storing each result as it finishes.

By default an in-process `LocalCluster` with one worker process per core (processes, one thread
each: the model holds the GIL); `scheduler="tcp://host:8786"` uses an existing cluster, whose
workers must be able to import this package (checked before any case is sent). Results are taken
in completion order (`as_completed`) and written by this client only, so a task that Dask runs
again after losing a worker is still stored once. A case the model refuses is a `failed` row; an
exception of any other kind (a bug, or a case that killed its workers three times) is reported
as an error and not stored, so the next run tries it again.
"""
from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
import importlib.util
import os
from pathlib import Path
import sys
from typing import TYPE_CHECKING, Any, TextIO
import uuid

from .case_run import code_fingerprint, run_case
from .cases import generate_cases
from .progress import Progress
from .store import ResultStore
from .study import load_study

if TYPE_CHECKING:
    from distributed import Client

    from .study import Study


class WorkerSetupError(RuntimeError):
    """The cluster's workers cannot run the model (the package is not importable there)."""


@dataclass
class StudyRun:
    """What one call of `run_study` did: case counts, and the errors of cases not stored."""

    out: Path
    total: int
    skipped: int
    ok: int = 0
    failed: int = 0
    errors: list = field(default_factory=list)   # (task key, message)
    run_id: str = ""

    @property
    def ran(self) -> int:
        return self.ok + self.failed + len(self.errors)


def default_workers() -> int | None:
    """One worker per core this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def prepare_worker() -> tuple[int, str, str]:
    """On a worker: import the model and load its compiled kernel once; (pid, kernel problem or "",
    code fingerprint)."""
    from ..native import KernelUnavailable, load_library
    try:
        load_library()
        problem = ""
    except KernelUnavailable as exc:
        problem = str(exc)
    return os.getpid(), problem, code_fingerprint()


@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None) -> Iterator[Client]:
    """A distributed Client: of the cluster at `scheduler`, waiting for `workers` of them if given,
    or of a LocalCluster of `workers` processes (default one per core), closed on exit."""
    from distributed import Client, LocalCluster
    if scheduler:
        with Client(scheduler) as client:
            if workers and len(client.scheduler_info()["workers"]) < workers:
                print(f"  waiting for {workers} Dask workers at {scheduler}", file=sys.stderr, flush=True)
                client.wait_for_workers(workers)
            yield client
        return
    # dashboard on a free port (":8787" may be another study's)
    with LocalCluster(n_workers=workers or default_workers(), threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster, Client(cluster) as client:
        yield client


def check_workers(client: Client) -> dict[str, tuple[int, str, str]]:
    """Every connected worker imports the package, of the same source as here, and loads the
    kernel; else WorkerSetupError. {worker address: prepare_worker's answer}."""
    try:
        answers = client.run(prepare_worker)
    except Exception as exc:   # unpickling prepare_worker fails where `compressor` is not installed
        raise WorkerSetupError(f"the Dask workers cannot run the model ({type(exc).__name__}: {exc}); "
                               "install this project on every worker (pip install -e .) with the "
                               "same Python and package versions as the client") from exc
    here = code_fingerprint()
    other = sorted(f"{address} (code {code})" for address, (_, _, code) in answers.items() if code != here)
    if other:
        raise WorkerSetupError(f"Dask workers run another version of the compressor package than this client "
                               f"(code {here}): {', '.join(other)}; install the same version on every worker")
    return answers


def _note(text, stream):
    print(text, file=stream, flush=True)


def run_study(study: str | os.PathLike[str] | dict[str, Any] | Study, out: str | os.PathLike[str],
              scheduler: str | None = None, workers: int | None = None, progress: bool = True,
              stream: TextIO | None = None) -> StudyRun:
    """Run every case of `study` (a path, a mapping as TOML gives it, or a `Study`) not yet in the
    folder `out`, on Dask; returns a `StudyRun`. See the module and store docstrings."""
    stream = stream if stream is not None else sys.stderr
    study = load_study(study)
    cases = generate_cases(study)
    store = ResultStore(out, study, cases)
    todo = [c for c in cases if not store.has(c.case_id)]
    run = StudyRun(Path(out), len(cases), len(cases) - len(todo), run_id=uuid.uuid4().hex[:12])
    _note(f"{study.name}: {len(cases)} cases, {run.skipped} already in {out}, {len(todo)} to run", stream)
    older = sum(r.get("code") != code_fingerprint() for r in store.records.values())
    if older:
        _note(f"  {older} of the finished cases were computed by another version of the model code "
              f"(the record's 'code'); delete their files in {out}/cases to recompute them", stream)
    if store.foreign:
        _note(f"  {store.foreign} case files in {out}/cases are of values no longer in the study "
              "(kept, not in the summary)", stream)
    bar = Progress(len(cases), run.skipped, stream, enabled=progress)
    try:
        if todo:
            _run_cases(study, todo, store, run, bar, scheduler, workers, stream)
    finally:
        store.write_tables()
        bar.show(final=True)
    for key, message in run.errors:
        _note(f"  error, not stored (a re-run tries it again): {key}: {message}", stream)
    return run


def _prepare_film_tables(study, todo):
    """What the film theories precompute (`FilmTheory.table_for`: the finite theory's tables) for
    every (theory, L/D, region) among the cases, into the user cache (a Reynolds-condition table
    takes ~70 s; a case whose parameters are refused is left to fail in its own row)."""
    from .. import films
    from ..errors import CompressorError
    wanted = set()
    for case in todo:
        try:
            b = study.base.with_values(case.values).bearings
        except CompressorError:
            continue
        wanted |= {(b.model, getattr(b, f"{side}_length") / (2.0 * getattr(b, f"{side}_radius")), b.region)
                   for side in ("upper", "lower")}
    for model, ratio, region in sorted(wanted):
        films.get(model).table_for(ratio, region)


def _run_cases(study, todo, store, run, bar, scheduler, workers, stream):
    from distributed import as_completed
    if scheduler is None:   # build here once what every worker would build at the same time:
        from ..native import KernelUnavailable, load_library
        try:
            load_library()   # the kernel
        except KernelUnavailable:
            pass             # each worker then warns and runs the Python engine
        _prepare_film_tables(study, todo)
    with dask_client(scheduler, workers) as client:
        answers = check_workers(client)
        where = scheduler or "a local cluster"
        _note(f"  {len(answers)} Dask workers on {where}", stream)
        if "dashboard" in client.scheduler_info().get("services", {}):
            plots = "" if importlib.util.find_spec("bokeh") else " (its plots need bokeh: pip install bokeh)"
            _note(f"  Dask dashboard: {client.dashboard_link}{plots}", stream)
        for address, (_, problem, _) in answers.items():
            if problem:
                _note(f"  worker {address}: {problem}", stream)
        futures = [client.submit(run_case, study, case, key=f"case-{case.case_id}", pure=False) for case in todo]
        for future in as_completed(futures):
            try:
                record = future.result()
            except Exception as exc:   # noqa: BLE001 - any failure of the task is reported, the study goes on
                run.errors.append((future.key, f"{type(exc).__name__}: {exc}"))
                bar.update("error")
            else:
                record["run_id"] = run.run_id
                store.add(record)
                if record["status"] == "ok":
                    run.ok += 1
                else:
                    run.failed += 1
                bar.update(record["status"])
            future.release()
