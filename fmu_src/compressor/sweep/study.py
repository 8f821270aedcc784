"""Study files: what a parameter sweep runs, parsed and validated before anything runs.

A study file (TOML) names the base parameter set, how long each case runs, after which settling
time its summary is taken, and what varies, with units as in models/table1.toml:

    base = "table1"                 # a bundled set, or a parameter file (relative: to the study file)
    duration = "1 s"                # simulated time of each case
    settle = "0.4 s"                # summary over the complete revolutions that start after it
    until = "periodic"              # optional: each case runs until its revolutions repeat
                                    #   (compressor.operating_point), at most `duration`; its summary
                                    #   is the periodic revolution's, and `settle` is left out
    output_interval = "0.1 ms"      # optional (default 0.1 ms, simulate's): sampling of film force and power
    [vary]                          # parameter key -> a list of values, or a range
    "bearings.upper_clearance" = ["10 um", "12 um", "15 um"]
    "bearings.viscosity" = { from = "3 mPa.s", to = "10 mPa.s", count = 8 }    # scale = "log" optional
    [sample]                        # optional: a seeded Latin hypercube of `count` cases instead of the grid
    count = 200
    seed = 1

Every problem of a file (unknown keys, units, values outside a parameter's rule, a broken base set)
is reported at once in one `ParameterError` with the key names, as parameter files are.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import math
from typing import TYPE_CHECKING, Any

from ..errors import ParameterError
from ..parameters import SCHEMA, Parameters, check_value, convert_value, load_parameters, read_toml

if TYPE_CHECKING:
    from os import PathLike

DEFAULT_OUTPUT_INTERVAL = 1e-4   # s, simulate's default sampling
TOP_KEYS = ("base", "duration", "settle", "until", "output_interval", "vary", "sample", "meta")
UNTIL = ("duration", "periodic")   # a case runs its duration, or until periodic (at most its duration)
RANGE_KEYS = ("from", "to", "count", "scale")
SCALES = ("linear", "log")


@dataclass(frozen=True)
class Axis:
    """One varied parameter: a list of SI values (grid points or discrete choices) or a range."""

    key: str
    dimension: str
    values: tuple = None     # explicit values (SI), when given as a list
    low: float = None        # range, SI
    high: float = None
    count: int = None        # grid points of a range (None in a Latin hypercube)
    scale: str = "linear"

    def grid(self) -> list[Any]:
        """The grid values of this axis (SI)."""
        if self.values is not None:
            return list(self.values)
        if self.count == 1:
            return [self.low]
        if self.scale == "log":
            a, b = math.log(self.low), math.log(self.high)
            points = [math.exp(a + (b - a) * i / (self.count - 1)) for i in range(self.count)]
        else:
            points = [self.low + (self.high - self.low) * i / (self.count - 1) for i in range(self.count)]
        points[0], points[-1] = self.low, self.high   # the ends exactly as written
        return points

    def at(self, u: float) -> Any:
        """The value at the unit-interval coordinate u in [0, 1) (Latin hypercube)."""
        if self.values is not None:
            return self.values[min(int(u * len(self.values)), len(self.values) - 1)]
        if self.scale == "log":
            return math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        return self.low + u * (self.high - self.low)


@dataclass(frozen=True)
class Study:
    """A validated study: base parameters (SI), times (s; settle None until periodic), axes in file
    order, optional sampling, and when a case stops (UNTIL)."""

    name: str
    base: Parameters
    duration: float
    settle: float | None
    output_interval: float
    axes: tuple
    sample_count: int = None   # None: full grid
    seed: int = None
    until: str = "duration"

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(a.key for a in self.axes)


def _time(raw, key, problems, optional_default=None):
    if raw is None:
        if optional_default is None:
            problems.append(f"{key}: missing")
        return optional_default
    value, problem = convert_value(key, raw, "time")
    if problem:
        problems.append(problem)
        return None
    return value


def _si_value(key, raw, declared, problems):
    """SI value of one written value of parameter `key` (its declaration `declared`), or None with
    the problem recorded."""
    value, problem = convert_value(key, raw, declared.dimension)
    if problem:
        problems.append(problem)
        return None
    found = check_value(key, value, declared)
    if found:
        problems.extend(found)
        return None
    return value


def _parse_axis(key, raw, sampled, problems):
    section, _, name = key.partition(".")
    if section not in SCHEMA or name not in SCHEMA[section]:
        problems.append(f"vary.{key}: unknown parameter (write 'section.key' as in models/table1.toml)")
        return None
    declared = SCHEMA[section][name]
    dimension = declared.dimension
    where = f"vary.{key}"
    if isinstance(raw, list):
        if not raw:
            problems.append(f"{where}: an empty list")
            return None
        before = len(problems)
        values = [_si_value(where, v, declared, problems) for v in raw]
        if len(problems) > before:
            return None
        if len(set(values)) != len(values):
            problems.append(f"{where}: a value is listed twice")
            return None
        return Axis(key, dimension, values=tuple(values))
    if not isinstance(raw, dict):
        problems.append(f"{where}: write a list of values or a range {{ from = ..., to = ..., count = ... }}")
        return None
    before = len(problems)
    for extra in raw:
        if extra not in RANGE_KEYS:
            problems.append(f"{where}.{extra}: unknown key (a range has {', '.join(RANGE_KEYS)})")
    if dimension in ("text", "int"):
        problems.append(f"{where}: a range needs a numeric parameter; list the values of this one")
        return None
    ends = []
    for end in ("from", "to"):
        if end not in raw:
            problems.append(f"{where}.{end}: missing")
            ends.append(None)
        else:
            ends.append(_si_value(f"{where}.{end}", raw[end], declared, problems))
    scale = raw.get("scale", "linear")
    if scale not in SCALES:
        problems.append(f"{where}.scale: must be one of {list(SCALES)}, got {scale!r}")
    count = raw.get("count")
    if sampled:
        if count is not None:
            problems.append(f"{where}.count: a Latin hypercube draws sample.count values; leave count out")
    elif count is None:
        problems.append(f"{where}.count: missing (grid points of the range)")
    elif isinstance(count, bool) or not isinstance(count, int) or count < 1:
        problems.append(f"{where}.count: must be a positive integer, got {count!r}")
    low, high = ends
    if low is not None and high is not None:
        if not low < high:
            problems.append(f"{where}: from must be below to (got {raw['from']!r} .. {raw['to']!r})")
        elif scale == "log" and low <= 0.0:
            problems.append(f"{where}: a log scale needs from > 0")
    if len(problems) > before:
        return None
    return Axis(key, dimension, low=low, high=high, count=None if sampled else count, scale=scale)


def _base_parameters(raw, folder, problems):
    if not isinstance(raw, str):
        problems.append("base: missing (a bundled parameter set such as \"table1\", or a .toml path)"
                        if raw is None else f"base: must be a set name or a path, got {raw!r}")
        return None
    path = Path(raw)
    if path.suffix == ".toml" and not path.is_absolute() and folder is not None:
        path = folder / path
    try:
        return load_parameters(str(path) if path.suffix == ".toml" else raw)
    except ParameterError as exc:
        problems.extend(f"base ({exc.source}): {p}" for p in exc.problems)
        return None


def parse_study(data: dict[str, Any], name: str = "study", folder: Path | None = None) -> Study:
    """Validated `Study` from a parsed TOML mapping; every problem reported at once."""
    problems = []
    if not isinstance(data, dict):
        raise ParameterError(["a study must be a TOML table"], source=name)
    for key in data:
        if key not in TOP_KEYS:
            problems.append(f"{key}: unknown key (a study has {', '.join(TOP_KEYS)})")
    base = _base_parameters(data.get("base"), folder, problems)
    duration = _time(data.get("duration"), "duration", problems)
    until = data.get("until", "duration")
    if until not in UNTIL:
        problems.append(f"until: must be one of {list(UNTIL)}, got {until!r}")
    if until == "periodic":
        settle = None
        if "settle" in data:
            problems.append("settle: not used with until = \"periodic\" (the summary is of the periodic revolution): "
                            "leave it out")
    else:
        settle = _time(data.get("settle"), "settle", problems)
    interval = _time(data.get("output_interval"), "output_interval", problems, DEFAULT_OUTPUT_INTERVAL)
    if duration is not None and duration <= 0.0:
        problems.append(f"duration: must be > 0, got {data['duration']!r}")
    if settle is not None and settle < 0.0:
        problems.append(f"settle: must be >= 0, got {data['settle']!r}")
    if duration is not None and settle is not None and duration > 0.0 and settle >= duration:
        problems.append(f"settle: must be shorter than duration ({data['settle']!r} >= {data['duration']!r})")
    if interval is not None and interval <= 0.0:
        problems.append(f"output_interval: must be > 0, got {data['output_interval']!r}")

    sample = data.get("sample")
    count = seed = None
    if sample is not None:
        if not isinstance(sample, dict):
            problems.append("sample: must be a table with count and seed")
            sample = {}
        for key in sample:
            if key not in ("count", "seed"):
                problems.append(f"sample.{key}: unknown key (sample has count, seed)")
        count, seed = sample.get("count"), sample.get("seed")
        for key, value, low in (("count", count, 1), ("seed", seed, 0)):
            if value is None:
                problems.append(f"sample.{key}: missing")
            elif isinstance(value, bool) or not isinstance(value, int) or value < low:
                problems.append(f"sample.{key}: must be an integer >= {low}, got {value!r}")

    vary = data.get("vary")
    axes = []
    if not isinstance(vary, dict) or not vary:
        problems.append("vary: missing (a table of 'section.key' = values or range)"
                        if vary is None else "vary: must be a non-empty table of 'section.key' = values or range")
    else:
        for key, raw in vary.items():
            axis = _parse_axis(key, raw, sample is not None, problems)
            if axis is not None:
                axes.append(axis)
    if problems:
        raise ParameterError(problems, source=name)
    return Study(name, base, duration, settle, interval, tuple(axes), count, seed, until)


def load_study(path_or_dict: Study | dict[str, Any] | str | PathLike[str]) -> Study:
    """A validated `Study` from a study file's path, or from a mapping as TOML would give it."""
    if isinstance(path_or_dict, Study):
        return path_or_dict
    if isinstance(path_or_dict, dict):
        return parse_study(path_or_dict)
    path = Path(path_or_dict)
    return parse_study(read_toml(path, "study"), name=path.stem, folder=path.parent)

