"""The cases of a study: the full grid of its axes, or a seeded Latin hypercube, each with an id.

A case is {parameter key: SI value} over the study's varied keys. Its id is a hash of those values
and of everything else the result depends on (every base parameter value, duration, settle, output
interval), so re-running a study finds exactly the cases it already has, and a changed study
never reuses a result that belongs to another.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
import hashlib
import itertools
import json
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np

    from .study import Study


@dataclass(frozen=True)
class Case:
    """One run of a study: its id and the varied values {key: SI value} in the study's key order."""

    case_id: str
    values: dict


def study_fingerprint(study: Study) -> dict[str, Any]:
    """What every case of `study` shares, as plain JSON types (floats round-trip exactly); `until`
    only where it is "periodic" (a study running its duration keeps its case ids)."""
    shared = {"base": dict(sorted(study.base.values.items())), "duration": study.duration,
              "settle": study.settle, "output_interval": study.output_interval}
    return shared if study.until == "duration" else {**shared, "until": study.until}


def case_id(fingerprint: Mapping[str, Any], values: Mapping[str, Any]) -> str:
    """Deterministic 16-hex-digit id of a case: SHA-256 of the study's fingerprint and the values."""
    text = json.dumps({"study": fingerprint, "case": dict(sorted(values.items()))}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def latin_hypercube(dimensions: int, count: int, seed: int) -> np.ndarray:
    """`count` points in [0, 1)^dimensions, one in each of the `count` strata of every axis, seeded."""
    from scipy.stats import qmc   # here: its import costs a worker ~0.3 s and tens of MiB
    return qmc.LatinHypercube(d=dimensions, rng=seed).random(count)


def generate_cases(study: Study) -> list[Case]:
    """The study's cases: the grid (product of the axes in file order) or the Latin hypercube."""
    keys = study.keys
    if study.sample_count is None:
        combos = itertools.product(*(axis.grid() for axis in study.axes))
    else:
        points = latin_hypercube(len(keys), study.sample_count, study.seed)
        combos = ([axis.at(u) for axis, u in zip(study.axes, row)] for row in points.tolist())
    fingerprint = study_fingerprint(study)
    cases, seen = [], set()
    for combo in combos:
        values = dict(zip(keys, combo))
        cid = case_id(fingerprint, values)
        if cid not in seen:        # a hypercube over list axes can draw the same combination twice
            seen.add(cid)
            cases.append(Case(cid, values))
    return cases
