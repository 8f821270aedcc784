"""Result folder of a study, written as cases finish and safe against a kill at any moment.

    DIR/study.json          the study's keys, units, times and fingerprint (what the plots read)
    DIR/cases/<id>.json     one record per finished case, written to a temporary file and renamed
                            into place (atomic): a case file exists completely or not at all
    DIR/summary.parquet     one row per case: case_id, the varied values (SI), status, message,
                            the summary columns (SI), elapsed and cpu_time (s), host, run_id (the run that
                            computed it); rebuilt from the records, atomically
    DIR/revolutions.parquet one row per summarised revolution of every ok case

A re-run finds the finished cases by their files and skips them. A folder holds one study: a
study with other varied keys or another fingerprint (base values, times) is refused; one that
only adds values to its axes reuses every case it shares.
"""
from __future__ import annotations

from collections.abc import Sequence
import json
import os
from pathlib import Path
import time
from typing import TYPE_CHECKING, Any

import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import ParameterError
from ..results import SUMMARY_NAMES
from .case_run import SUMMARY_COLUMNS
from .cases import study_fingerprint

if TYPE_CHECKING:
    from .cases import Case
    from .study import Study

TABLE_INTERVAL = 1.0   # s, least time between rebuilds of the parquet tables while a study runs
TABLE_SHARE = 0.05     # and at most this share of the client's time goes to rebuilding them


def _atomic_write(path, data):
    """Write bytes to `path` through a temporary file in the same folder and a rename."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _writer_alive(tmp):
    """Whether the process whose pid is in the temporary file's name (_atomic_write) still runs."""
    try:
        os.kill(int(tmp.name.rsplit(".", 2)[-2]), 0)
    except (ValueError, ProcessLookupError):
        return False
    except PermissionError:   # alive, another user's
        return True
    return True


def _flat(fingerprint):
    """{'duration': .., 'base.bearings.viscosity': ..} from a study fingerprint."""
    flat = {k: v for k, v in fingerprint.items() if k != "base"}
    flat.update({f"base.{k}": v for k, v in fingerprint.get("base", {}).items()})
    return flat


def study_description(study: Study) -> dict[str, Any]:
    """What study.json holds: keys with their dimensions, times, sampling and fingerprint."""
    return {"name": study.name, "keys": list(study.keys),
            "dimensions": {a.key: a.dimension for a in study.axes},
            "scales": {a.key: a.scale if a.values is None else "list" for a in study.axes},
            "duration": study.duration, "settle": study.settle, "until": study.until,
            "output_interval": study.output_interval,
            "sample_count": study.sample_count, "seed": study.seed, "fingerprint": study_fingerprint(study)}


class ResultStore:
    """The result folder of one study; `records` maps case id -> record of every finished case."""

    def __init__(self, out: str | os.PathLike[str], study: Study, cases: Sequence[Case]) -> None:
        self.root = Path(out)
        self.case_dir = self.root / "cases"
        self.case_dir.mkdir(parents=True, exist_ok=True)
        self.study, self.cases = study, cases
        self._check_same_study()
        _atomic_write(self.root / "study.json", json.dumps(study_description(study), indent=1).encode())
        wanted = {c.case_id for c in cases}
        self.records = {}
        self.foreign = 0   # case files of values no longer in the study (an axis was shortened)
        for path in self.case_dir.glob("*.json"):
            if path.stem in wanted:
                self.records[path.stem] = json.loads(path.read_text())
            else:
                self.foreign += 1
        for stale in self.case_dir.glob(".*.tmp"):   # a write cut short by a kill
            if not _writer_alive(stale):
                stale.unlink(missing_ok=True)
        self._written_at, self._interval = -float("inf"), TABLE_INTERVAL

    def _check_same_study(self):
        path = self.root / "study.json"
        if not path.is_file():
            return
        old, new = json.loads(path.read_text()), study_description(self.study)
        problems = [] if old.get("keys") == new["keys"] else [f"varied keys: {old.get('keys')} in {path}, {new['keys']} now"]
        before, now = _flat(old.get("fingerprint", {})), _flat(new["fingerprint"])
        problems += [f"{key}: {before.get(key)!r} in {path}, {now.get(key)!r} now"
                     for key in sorted(set(before) | set(now)) if before.get(key) != now.get(key)]
        if problems:
            raise ParameterError([f"{self.root} holds the results of another study; choose another --out "
                                  "or delete it"] + problems, source=str(self.study.name))

    def has(self, case_id: str) -> bool:
        return case_id in self.records

    def add(self, record: dict[str, Any]) -> None:
        """Store a finished case's record (atomically); rebuild the tables at most every second, and
        less often when they grow (a rebuild of 1000 cases takes ~50 ms)."""
        path = self.case_dir / f"{record['case_id']}.json"
        _atomic_write(path, json.dumps(record).encode())
        self.records[record["case_id"]] = record
        if time.monotonic() - self._written_at >= self._interval:
            self.write_tables()

    def summary_table(self) -> pa.Table:
        """The summary as a pyarrow Table, cases in the study's order (finished ones only)."""
        rows = [self.records[c.case_id] for c in self.cases if c.case_id in self.records]
        columns = {"case_id": [r["case_id"] for r in rows]}
        for key in self.study.keys:
            columns[key] = [r["values"][key] for r in rows]
        columns["status"] = [r["status"] for r in rows]
        columns["message"] = [r["message"] for r in rows]
        for name in SUMMARY_COLUMNS:
            columns[name] = pa.array([r["summary"].get(name) for r in rows],
                                     pa.int64() if name in ("revolutions", "revolutions_run") else pa.float64())
        columns["elapsed"] = [r["elapsed"] for r in rows]
        columns["cpu_time"] = [r.get("cpu_time") for r in rows]
        columns["host"] = [r["host"] for r in rows]
        columns["run_id"] = [r.get("run_id", "") for r in rows]
        return pa.table(columns)

    def revolution_table(self) -> pa.Table:
        rows = [(c.case_id, rev) for c in self.cases if c.case_id in self.records
                for rev in self.records[c.case_id]["revolutions"]]
        columns = {"case_id": [cid for cid, _ in rows]}
        for i, name in enumerate(SUMMARY_NAMES):
            columns[name] = pa.array([rev[i] for _, rev in rows],
                                     pa.int64() if name == "revolution" else pa.float64())
        return pa.table(columns)

    def write_tables(self) -> None:
        """Rebuild summary.parquet and revolutions.parquet from the records (atomic renames)."""
        start = time.monotonic()
        for name, table in (("summary.parquet", self.summary_table()), ("revolutions.parquet", self.revolution_table())):
            sink = pa.BufferOutputStream()
            pq.write_table(table, sink)
            _atomic_write(self.root / name, sink.getvalue().to_pybytes())
        self._written_at = time.monotonic()
        self._interval = max(TABLE_INTERVAL, (self._written_at - start) / TABLE_SHARE)
