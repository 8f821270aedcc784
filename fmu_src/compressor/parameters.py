"""Parameter sets of the compressor model: reading and validation of models/*.toml.

A parameter file has the sections and keys declared in compressor.declarations (PARAMETERS).
Dimensional values carry their unit ("15 um", "2990 rpm"); they are converted to SI on loading.
`load_parameters` reports every problem of a file at once (unknown or missing keys, wrong or
missing units, values outside their rule or their plausible range, and what the physics modules
find wrong with the set) in one `ParameterError`, with the dotted key names. A set may name a
bundled `base` set in its [meta] section and give only the values it changes.

This module knows units and keys, not physics: a check that involves the physics (a geometry
that cannot be assembled, a film theory's range) lives in the physics module it belongs to, which
registers it here (`register_check`, and `register_choices` for a text key whose choices a module
owns, such as the films registry's theories); the package imports every physics module, so the
checks are registered before any set is validated.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
import math
from os import PathLike
from pathlib import Path
from typing import Any
import tomllib

from .declarations import PARAMETERS, REQUIRED, Parameter
from .errors import ParameterError
from .units import parse_quantity

# section -> {key in the section: its declaration}, per-bearing keys once per bearing
SCHEMA: dict[str, dict[str, Parameter]] = {}
for _p in PARAMETERS:
    for _key in _p.keys():
        SCHEMA.setdefault(_p.section, {})[_key.partition(".")[2]] = _p
# keys a file may leave out, with the value then taken
OPTIONAL = {key: p.default for p in PARAMETERS if p.default is not REQUIRED for key in p.keys()}

Check = Callable[[Mapping[str, Any]], list[str]]
_CHECKS: list[Check] = []
_CHOICES: dict[str, Callable[[], Iterable[str]]] = {}


def register_check(check: Check) -> Check:
    """Register a check of a whole set: check(values) -> problems, with values {'section.key': SI
    value}; it runs once every value is valid on its own. Used as a decorator by the physics modules."""
    _CHECKS.append(check)
    return check


def register_choices(key: str, choices: Callable[[], Iterable[str]]) -> None:
    """Give the allowed strings of text key `key` (declared with rule None) as a function, called at
    each check: a registry's current names."""
    _CHOICES[key] = choices


def models_dir() -> Path:
    """The bundled models/ folder: beside the package inside an FMU, at the repository root otherwise."""
    here = Path(__file__).resolve().parent
    for candidate in (here.parent / "models", here.parent.parent / "models"):
        if candidate.is_dir():
            return candidate
    raise ParameterError([f"no models/ folder beside {here}"], source="models")


class Section:
    """Attribute access to one section of SI values (e.g. ``params.mechanism.crank_radius``)."""

    def __init__(self, values: dict[str, Any]) -> None:
        self.__dict__.update(values)


@dataclass(frozen=True)
class Parameters:
    """A validated parameter set in SI units; `values` maps 'section.key' to the value."""

    name: str
    values: dict[str, Any]

    def __getattr__(self, section: str) -> Section:
        if section.startswith("_") or section not in SCHEMA:
            raise AttributeError(section)
        return Section({k: self.values[f"{section}.{k}"] for k in SCHEMA[section]})

    def replace(self, **changes: Any) -> Parameters:
        """A new validated set with 'section__key'=value changes (SI), e.g. bearings__upper_clearance=12e-6."""
        return self.with_values({k.replace("__", "."): v for k, v in changes.items()})

    def with_values(self, changes: dict[str, Any]) -> Parameters:
        """A new validated set with {'section.key': SI value} changes; all problems reported at once."""
        problems = []
        values = dict(self.values)
        for key, value in changes.items():
            section, _, name = key.partition(".")
            if section not in SCHEMA or name not in SCHEMA[section]:
                problems.append(f"{key}: unknown parameter")
                continue
            if value is not None or SCHEMA[section][name].needed_when is None:   # None: a needed_when key left out
                problems += check_value(key, value, SCHEMA[section][name])
            values[key] = value
        if not problems:
            problems += _check_set(values)
        if problems:
            raise ParameterError(problems, source=self.name)
        return Parameters(self.name, values)


def _number(value: float, unit: str) -> str:
    return f"{value:g} {unit}".rstrip() if unit not in ("", "1") else f"{value:g}"


def check_value(key: str, value: Any, declared: Parameter) -> list[str]:
    """Problems with one SI value against its declaration: its rule, then its plausible range."""
    dimension, rule = declared.dimension, declared.rule
    if dimension == "text":
        choices = tuple(rule if rule is not None else _choices(key, declared))
        if value not in choices:
            return [f"{key}: must be one of {list(choices)}, got {value!r}"]
        return []
    if dimension == "int":
        if not isinstance(value, int) or isinstance(value, bool) or value < (0 if rule == ">=0" else 1):
            return [f"{key}: must be a {'non-negative' if rule == '>=0' else 'positive'} integer, got {value!r}"]
    elif isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return [f"{key}: must be a finite number, got {value!r}"]
    else:
        bad = {
            ">0": value <= 0.0, ">=0": value < 0.0, "(0,1)": not 0.0 < value < 1.0,
            "[0,1)": not 0.0 <= value < 1.0, "any": False,
        }[rule]
        if bad:
            return [f"{key}: must be {rule.replace('(0,1)', 'in (0, 1)')}, got {value!r}"]
    if declared.plausible is not None:
        low, high = declared.plausible
        if not low <= value <= high:
            unit = declared.unit
            return [f"{key}: {_number(value, unit)} is outside the plausible range "
                    f"[{_number(low, unit)}, {_number(high, unit)}] of its {declared.description[0].lower()}"
                    f"{declared.description[1:]} (docs/variables.md)"]
    return []


def _choices(key: str, declared: Parameter) -> Iterable[str]:
    """The allowed strings of a text key whose choices a physics module owns."""
    template = declared.key
    provider = _CHOICES.get(key) or _CHOICES.get(template)
    if provider is None:   # a physics module that owns them was not imported: a defect, said as such
        raise RuntimeError(f"no module registered the choices of {key} (parameters.register_choices)")
    return provider()


def choices_of(key: str) -> tuple[str, ...]:
    """The allowed strings of the text key `key` whose choices a physics module registered."""
    return tuple(_choices(key, SCHEMA[key.partition(".")[0]][key.partition(".")[2]]))


def convert_value(key: str, raw: Any, dimension: str) -> tuple[Any, str | None]:
    """SI value from the raw TOML value, or a problem string."""
    if dimension in ("text", "int"):
        return raw, None
    if dimension == "1":
        if isinstance(raw, str):
            return None, f"{key}: dimensionless, write a plain number (got {raw!r})"
        return raw, None
    if not isinstance(raw, str):
        return None, f"{key}: needs a unit, write e.g. \"{raw} <unit>\" with a {dimension} unit"
    try:
        value, dim = parse_quantity(raw)
    except ValueError as exc:
        return None, f"{key}: {exc}"
    if dim != dimension:
        return None, f"{key}: wrong unit in {raw!r}: a {dim} unit where a {dimension} unit is needed"
    return value, None


def _check_set(values: Mapping[str, Any]) -> list[str]:
    """Problems of the whole set: a key left out where another key's value needs it, then what the
    physics modules find (their registered checks)."""
    problems = [f"{key}: missing (needed with {p.needed_when[0]} = {p.needed_when[1]!r})"
                for p in PARAMETERS if p.needed_when is not None for key in p.keys()
                if values[key] is None and values[p.needed_when[0]] == p.needed_when[1]]
    if problems:
        return problems
    for check in _CHECKS:
        problems += check(values)
    return problems


def parse_parameters(data: dict[str, Any], name: str = "parameters") -> Parameters:
    """Validated `Parameters` from a parsed TOML mapping; every problem reported at once."""
    problems = []
    values = {}
    for section, raw_section in data.items():
        if section == "meta":
            continue
        if section not in SCHEMA:
            problems.append(f"{section}: unknown section")
            continue
        if not isinstance(raw_section, dict):
            problems.append(f"{section}: must be a table")
            continue
        for key in raw_section:
            if key not in SCHEMA[section]:
                problems.append(f"{section}.{key}: unknown key")
    for section, keys in SCHEMA.items():
        raw_section = data.get(section, {})
        if not isinstance(raw_section, dict):
            continue
        for key, declared in keys.items():
            dotted = f"{section}.{key}"
            if key not in raw_section:
                if dotted in OPTIONAL:
                    values[dotted] = OPTIONAL[dotted]
                elif declared.needed_when is not None:   # needed only with another key's value
                    values[dotted] = None
                else:
                    problems.append(f"{dotted}: missing")
                continue
            value, problem = convert_value(dotted, raw_section[key], declared.dimension)
            if problem:
                problems.append(problem)
                continue
            found = check_value(dotted, value, declared)
            if found:
                problems += found
                continue
            values[dotted] = value
    if not problems:
        problems += _check_set(values)
    if problems:
        raise ParameterError(problems, source=name)
    return Parameters(name, values)


def read_toml(path: str | PathLike, kind: str) -> dict[str, Any]:
    """The mapping of a TOML file (a parameter set, a study, a map: `kind` names it in the message);
    ParameterError naming the file where there is none or it is not TOML."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError([f"no {kind} file {str(path)!r}"], source=str(path))
    try:
        return tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError([f"not valid TOML: {exc}"], source=str(path)) from exc


def _read_set(path: Path, folder: Path, seen: tuple) -> dict[str, Any]:
    """The TOML mapping of a set; one whose [meta] names a `base` set of `folder` is that set's
    mapping with this file's sections laid over it, key by key."""
    data = read_toml(path, "parameter")
    base = data.get("meta", {}).get("base") if isinstance(data.get("meta"), dict) else None
    if base is None:
        return data
    base_path = folder / f"{base}.toml"
    if not base_path.is_file() or base in seen:
        why = "a cycle of bases" if base in seen else "no such bundled set"
        raise ParameterError([f"meta.base: {base!r}: {why}"], source=str(path))
    merged = _read_set(base_path, folder, seen + (path.stem,))
    for section, values in data.items():
        if section != "meta" and isinstance(values, dict) and isinstance(merged.get(section), dict):
            merged[section] = {**merged[section], **values}
        else:
            merged[section] = values
    return merged


def load_parameters(name_or_path: str | PathLike = "table1", overrides: dict[str, Any] | None = None,
                    models: str | PathLike | None = None) -> Parameters:
    """Load a set by name (``"table1"``) from `models` (default: the bundled models/ folder) or a
    TOML file by path, then apply SI overrides."""
    path = Path(name_or_path)
    folder = Path(models) if models is not None else models_dir()
    if path.suffix != ".toml":
        path = folder / f"{name_or_path}.toml"
    if not path.is_file():
        known = sorted(p.stem for p in folder.glob("*.toml"))
        raise ParameterError([f"no parameter set {str(name_or_path)!r} (bundled sets: {known})"],
                             source=str(name_or_path))
    data = _read_set(path, folder, ())
    params = parse_parameters(data, name=path.stem)
    return params.with_values(overrides) if overrides else params
