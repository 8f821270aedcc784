"""Parameter sets of the compressor model: loading and validation of models/*.toml.

A parameter file has the sections and keys of `SCHEMA`. Dimensional values carry their unit
("15 um", "2990 rpm"); they are converted to SI on loading. `load_parameters` reports every
problem of a file at once (unknown or missing keys, wrong or missing units, non-physical values)
in one `ParameterError`, with the dotted key names. A set may name a bundled `base` set in its
[meta] section and give only the values it changes.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from os import PathLike
from pathlib import Path
from typing import Any
import tomllib

from . import films
from .bearings import clearance_problems
from .errors import ParameterError
from .rotor import REDUCTIONS, interior_dof_count
from .units import parse_quantity



def models_dir() -> Path:
    """The bundled models/ folder: beside the package inside an FMU, at the repository root otherwise."""
    here = Path(__file__).resolve().parent
    for candidate in (here.parent / "models", here.parent.parent / "models"):
        if candidate.is_dir():
            return candidate
    raise ParameterError([f"no models/ folder beside {here}"], source="models")


# key -> (dimension, rule); dimension "1" is dimensionless, "text" a string, "int" an integer.
# rules: ">0", ">=0", "any", "(0,1)", "[0,1)", or a tuple of allowed strings.
SCHEMA = {
    "mechanism": {
        "crank_radius": ("length", ">0"),
        "rod_length": ("length", ">0"),
        "pin_offset": ("length", "any"),
        "piston_diameter": ("length", ">0"),
        "piston_mass": ("mass", ">0"),
        "rod_mass": ("mass", ">0"),
        "rod_cm_from_crank_pin": ("length", ">=0"),
        "rod_inertia": ("inertia", ">0"),
        "crank_mass": ("mass", ">0"),
        "crank_cm_offset": ("length", "any"),
        "crank_polar_inertia": ("inertia", ">0"),
        "crank_transverse_inertia": ("inertia", ">0"),
    },
    "shaft": {
        "youngs_modulus": ("pressure", ">0"),
        "density": ("density", ">0"),
        "diameter": ("length", ">0"),
        "length": ("length", ">0"),
        "stiffness_damping": ("time", ">=0"),
        "max_element_length": ("length", ">0"),
        "motor_z": ("length", ">=0"),
        "lower_bearing_z": ("length", ">=0"),
        "upper_bearing_z": ("length", ">=0"),
        "crank_z": ("length", ">=0"),
        "reduction": ("text", REDUCTIONS),
        "fixed_interface_modes": ("int", ">=0"),
    },
    "motor_rotor": {
        "mass": ("mass", ">0"),
        "transverse_inertia": ("inertia", ">0"),
        "polar_inertia": ("inertia", ">0"),
        "unbalance": ("unbalance", ">=0"),
        "unbalance_phase": ("angle", "any"),
    },
    "bearings": {
        "model": ("text", films.THEORY_NAMES),     # the registry's, as it is when checked
        "region": ("text", films.REGION_NAMES),
        "viscosity": ("viscosity", ">0"),
        **{f"{side}_{key}": rule for side in ("upper", "lower") for key, rule in (
            ("radius", ("length", ">0")),
            ("length", ("length", ">0")),
            ("clearance", ("length", ">0")),
            ("surface_roughness", ("length", ">0")),            # combined rms roughness sigma
            ("eta_beta_sigma", ("1", ">0")),                    # asperity density x radius x sigma
            ("sigma_over_beta", ("1", ">0")),                   # roughness / asperity radius
            ("composite_modulus", ("pressure", ">0")),          # Hertz E'
            ("boundary_friction", ("1", ">=0")),
            ("boundary_shear_strength", ("pressure", ">=0")),
            ("seizure_pressure", ("pressure", ">0")),           # hardness of the softer surface
        )},
        "friction_slip_speed": ("speed", ">0"),
    },
    "motor": {
        "synchronous_speed": ("angular_speed", ">0"),
        "breakdown_torque": ("torque", ">0"),
        "breakdown_slip": ("1", "(0,1)"),
        "locked_rotor_torque": ("torque", ">0"),
        "start_breakdown_slip": ("1", "(0,1)"),
        "start_cutout_speed": ("angular_speed", ">0"),
    },
    "gas": {
        "suction_pressure": ("pressure", ">0"),
        "discharge_pressure": ("pressure", ">0"),
        "shell_pressure": ("pressure", ">=0"),
        "polytropic_exponent": ("1", ">0"),
        "clearance_volume_ratio": ("1", "(0,1)"),
        "piston_clearance": ("length", ">=0"),
        "piston_seal_length": ("length", ">0"),
        "gas_viscosity": ("viscosity", ">0"),
    },
    "operation": {
        "initial_speed": ("angular_speed", ">=0"),
        "initial_crank_angle": ("angle", "any"),
        "preload_x": ("force", "any"),
        "preload_y": ("force", "any"),
    },
    "integrator": {
        "newmark_gamma": ("1", ">0"),
        "newmark_beta": ("1", ">0"),
        "initial_step": ("time", ">0"),
        "min_step": ("time", ">0"),
        "max_step": ("time", ">0"),
        "tolerance": ("1", ">0"),
        "max_iterations": ("int", ">0"),
        "predictor": ("text", ("taylor", "heun")),
        "step_growth": ("1", ">0"),
        "error_tolerance": ("1", ">=0"),
        "contact_damping": ("1", "[0,1)"),
        "engine": ("text", ("native", "python")),
    },
}

# keys a file may leave out, with the value then taken
OPTIONAL = {"integrator.engine": "native", "integrator.error_tolerance": 0.0, "integrator.contact_damping": 0.0, "shaft.reduction": "full", "shaft.fixed_interface_modes": 6}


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
            dimension, rule = SCHEMA[section][name]
            problems += check_value(key, value, dimension, rule)
            values[key] = value
        if not problems:
            problems += _check_consistency(values)
        if problems:
            raise ParameterError(problems, source=self.name)
        return Parameters(self.name, values)


def check_value(key: str, value: Any, dimension: str, rule: Any) -> list[str]:
    """Problems with one SI value against its rule."""
    if dimension == "text":
        if value not in rule:
            return [f"{key}: must be one of {list(rule)}, got {value!r}"]
        return []
    if dimension == "int":
        if not isinstance(value, int) or isinstance(value, bool) or value < (0 if rule == ">=0" else 1):
            return [f"{key}: must be a {'non-negative' if rule == '>=0' else 'positive'} integer, got {value!r}"]
        return []
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return [f"{key}: must be a finite number, got {value!r}"]
    bad = {
        ">0": value <= 0.0, ">=0": value < 0.0, "(0,1)": not 0.0 < value < 1.0,
        "[0,1)": not 0.0 <= value < 1.0, "any": False,
    }[rule]
    if bad:
        return [f"{key}: must be {rule.replace('(0,1)', 'in (0, 1)')}, got {value!r}"]
    return []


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


def _clearance_problems(side, v):
    """A bearing's clearance against its journal radius and roughness (bearings.clearance_problems)."""
    return clearance_problems(v[f"bearings.{side}_clearance"], v[f"bearings.{side}_radius"],
                              v[f"bearings.{side}_surface_roughness"], f"bearings.{side}_clearance",
                              f"bearings.{side}_surface_roughness")


def _check_consistency(v):
    """Problems that involve several values (geometry that cannot be assembled)."""
    problems = []
    if v["mechanism.crank_radius"] >= v["mechanism.rod_length"]:
        problems.append("mechanism.crank_radius must be smaller than mechanism.rod_length "
                        f"({v['mechanism.crank_radius']} >= {v['mechanism.rod_length']} m)")
    if v["mechanism.rod_cm_from_crank_pin"] > v["mechanism.rod_length"]:
        problems.append("mechanism.rod_cm_from_crank_pin must lie on the rod (<= rod_length)")
    for station in ("motor_z", "lower_bearing_z", "upper_bearing_z", "crank_z"):
        if v[f"shaft.{station}"] > v["shaft.length"]:
            problems.append(f"shaft.{station} lies beyond the shaft end "
                            f"({v[f'shaft.{station}']} > {v['shaft.length']} m)")
    if not v["shaft.lower_bearing_z"] < v["shaft.upper_bearing_z"]:
        problems.append("shaft.lower_bearing_z must be below shaft.upper_bearing_z")
    if len({v[f"shaft.{s}"] for s in ("motor_z", "lower_bearing_z", "upper_bearing_z", "crank_z")}) < 4:
        problems.append("shaft stations (motor, bearings, crank) must be at distinct positions")
    if v["shaft.reduction"] == "craig_bampton":
        modes = v["shaft.fixed_interface_modes"]
        stations = [v[f"shaft.{s}"] for s in ("motor_z", "lower_bearing_z", "upper_bearing_z", "crank_z")]
        interior = interior_dof_count(v["shaft.length"], stations, v["shaft.max_element_length"])
        if modes % 2:
            problems.append(f"shaft.fixed_interface_modes must be even for the craig_bampton reduction (the round "
                            f"shaft's modes come in x/y pairs), got {modes}")
        if modes > interior:
            problems.append(f"shaft.fixed_interface_modes: {modes} modes asked, but the shaft mesh has only {interior} "
                            "interior DOFs (nodes other than motor, bearings and crank) to reduce")
    if v["gas.discharge_pressure"] < v["gas.suction_pressure"]:
        problems.append("gas.discharge_pressure must be at least gas.suction_pressure")
    if v["motor.start_cutout_speed"] >= v["motor.synchronous_speed"]:
        problems.append("motor.start_cutout_speed must be below motor.synchronous_speed")
    for side in ("upper", "lower"):
        if 2.0 * v[f"bearings.{side}_radius"] < v["shaft.diameter"] * 0.5:
            problems.append(f"bearings.{side}_radius is implausibly small for the shaft diameter")
        problems += _clearance_problems(side, v)
    model, region = v["bearings.model"], v["bearings.region"]
    theory = films.get(model)
    if region not in theory.regions:
        problems.append(f"bearings.region: {region!r} does not apply to the {model} model "
                        f"(it has {list(theory.regions)})")
    for side in ("upper", "lower"):
        problems += theory.check_geometry(v[f"bearings.{side}_length"] / (2.0 * v[f"bearings.{side}_radius"]),
                                          f"bearings.{side}_length (with {side}_radius)")
    gamma, beta = v["integrator.newmark_gamma"], v["integrator.newmark_beta"]
    # unconditional stability needs 2 beta >= gamma >= 1/2; the rule kept here is the stricter
    # beta >= (gamma + 1/2)^2 / 4, which also damps the highest frequencies most for a given gamma
    # (Hughes, The Finite Element Method, 9.1): spurious film-mode oscillation is what it prevents
    if gamma < 0.5 or beta < 0.25 * (gamma + 0.5) ** 2:
        problems.append("integrator: Newmark here needs gamma >= 1/2 and beta >= (gamma + 1/2)^2 / 4: "
                        "unconditionally stable with the most high-frequency damping "
                        f"(got gamma={gamma}, beta={beta})")
    if v["integrator.step_growth"] < 1.0:
        problems.append(f"integrator.step_growth must be >= 1, got {v['integrator.step_growth']}")
    if not v["integrator.min_step"] <= v["integrator.initial_step"] <= v["integrator.max_step"]:
        problems.append("integrator: need min_step <= initial_step <= max_step")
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
        for key, (dimension, rule) in keys.items():
            dotted = f"{section}.{key}"
            if key not in raw_section:
                if dotted in OPTIONAL:
                    values[dotted] = OPTIONAL[dotted]
                else:
                    problems.append(f"{dotted}: missing")
                continue
            value, problem = convert_value(dotted, raw_section[key], dimension)
            if problem:
                problems.append(problem)
                continue
            found = check_value(dotted, value, dimension, rule)
            if found:
                problems += found
                continue
            values[dotted] = value
    if not problems:
        problems += _check_consistency(values)
    if problems:
        raise ParameterError(problems, source=name)
    return Parameters(name, values)


def _read_set(path: Path, folder: Path, seen: tuple) -> dict[str, Any]:
    """The TOML mapping of a set; one whose [meta] names a `base` set of `folder` is that set's
    mapping with this file's sections laid over it, key by key."""
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError([f"not valid TOML: {exc}"], source=str(path)) from exc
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
