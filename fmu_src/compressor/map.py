"""Compressor maps from the detailed model: operating points over evaporating x condensing
temperatures, the cycle's capacity and COP, and the AHRI 540 polynomials a cycle tool reads.

    python -m compressor.map models/maps/lbp_r134a.toml --out DIR [--scheduler tcp://host:8786] [--workers N]

A map file (TOML, units as in models/table1.toml) names the base parameter set (its refrigerant
and geometry), the evaporating and condensing dew-point temperatures, the suction gas's temperature
at the compressor inlet (`return_gas`) and the liquid's at the expansion device (`liquid`, or a
`subcooling` below the condensing temperature), and optionally each point's cap on simulated time
(`duration`, default 2 s):

    base = "lbp_r134a"
    evaporating = ["-35 degC", "-30 degC", "-25 degC", "-20 degC", "-15 degC"]
    condensing = ["35 degC", "45 degC", "55 degC", "65 degC", "75 degC"]
    return_gas = "32.2 degC"
    liquid = "32.2 degC"

Each point is an operating point (`compressor.operating_point`) at the dew pressures of its two
temperatures (CoolProp, HEOS), run as a case of a study on the sweep's Dask engine (DIR/points:
local or a remote scheduler, resumable, a failed point a row with its reason). Per point: mass
flow, cooling capacity m (h(p_s, T_return) - h_liquid) and COP on the shaft power, shaft and
indicated power, volumetric and isentropic efficiency, discharge temperature, and per bearing the
minimum film, maximum pressure, friction power, contact work per revolution and least film
parameter. The AHRI 540 polynomial X = C1 + C2 S + C3 D + C4 S^2 + C5 S D + C6 D^2 + C7 S^3 +
C8 D S^2 + C9 S D^2 + C10 D^3 (S, D: the evaporating and condensing dew points, degC) is fitted by
least squares to the mass flow (kg/s) and the shaft power (W) of the periodic points. Written:
DIR/map.csv (a row per point), DIR/map.json (the points, the coefficients with their units, each
point's residual), and with matplotlib DIR/map.png (contours and the envelope with the bearings'
contact boundary, film parameter 3).
"""
from __future__ import annotations

import argparse
from collections.abc import Sequence
import csv
from dataclasses import dataclass
import json
from pathlib import Path
import sys
from typing import Any

import numpy as np

from .declarations import BEARINGS
from .errors import ParameterError
from .parameters import Parameters, convert_value, load_parameters, read_toml

MAP_KEYS = ("base", "evaporating", "condensing", "return_gas", "liquid", "subcooling", "duration",
            "output_interval", "meta")
DEFAULT_DURATION = 2.0     # s: a point's cap on simulated time (~100 revolutions; periodic after ~6)
MIN_POINTS = 10            # the AHRI 540 polynomial has ten coefficients
# h_min / sigma below which the asperities carry a share of the load: the usual bound of full-film
# lubrication, Lambda > 3 (Hamrock, Schmid & Jacobson, Fundamentals of Machine Elements)
CONTACT_FILM_PARAMETER = 3.0
# a map point's columns (map.csv, map.json) with their units ("": text)
POINT_UNITS = {"evaporating": "degC", "condensing": "degC", "suction_pressure": "Pa", "discharge_pressure": "Pa",
               "status": "", "periodic": "1", "mass_flow": "kg/s", "capacity": "W", "cop": "1", "shaft_power": "W", "indicated_power": "W",
               "volumetric_efficiency": "1", "isentropic_efficiency": "1", "discharge_temperature": "degC",
               **{f"{b}_{k}": u for b in BEARINGS for k, u in (
                   ("h_min", "m"), ("p_max", "Pa"), ("friction_power", "W"), ("contact_work_per_revolution", "J"),
                   ("min_film_parameter", "1"))}}
POINT_COLUMNS = tuple(POINT_UNITS)
# the columns a point takes as its case's summary has them (the others: its temperatures and
# pressures, status, the cycle's capacity and COP, the discharge temperature in degC)
FROM_SUMMARY = tuple(c for c in POINT_COLUMNS if c not in (
    "evaporating", "condensing", "suction_pressure", "discharge_pressure", "status", "capacity", "cop",
    "discharge_temperature"))
FITTED = ("mass_flow", "shaft_power")   # the quantities the AHRI 540 polynomials are fitted to


@dataclass(frozen=True)
class MapSpec:
    """A validated map file: the base parameters, the dew-point temperatures (K), the return gas's
    temperature (K), the liquid's (K) or its subcooling (K), the cap on each point's simulated time
    and the sampling (s)."""

    name: str
    base: Parameters
    base_source: str   # the set's name or the parameter file's path, as a study names its base
    evaporating: tuple[float, ...]
    condensing: tuple[float, ...]
    return_gas: float
    liquid: float | None
    subcooling: float | None
    duration: float
    output_interval: float

    @property
    def refrigerant(self) -> str:
        return self.base.gas.refrigerant

    def liquid_temperature(self, condensing: float) -> float:
        """The liquid's temperature (K) at the expansion device for a condensing dew point (K)."""
        return self.liquid if self.liquid is not None else condensing - self.subcooling


def _temperatures(raw: Any, key: str, problems: list[str]) -> tuple[float, ...]:
    if not isinstance(raw, list) or not raw:
        problems.append(f"{key}: a non-empty list of temperatures, e.g. [\"-25 degC\", \"-15 degC\"]")
        return ()
    values = []
    for item in raw:
        value, problem = convert_value(key, item, "temperature")
        if problem:
            problems.append(problem)
        else:
            values.append(value)
    if len(set(values)) != len(values):
        problems.append(f"{key}: a temperature is listed twice")
    return tuple(values)


def parse_map(data: dict[str, Any], name: str = "map", folder: Path | None = None) -> MapSpec:
    """A validated `MapSpec` from a parsed map file (a relative parameter-file path is taken from
    `folder`, the map file's); every problem reported at once (ParameterError)."""
    problems = [f"{key}: unknown key (a map has {', '.join(MAP_KEYS)})" for key in data if key not in MAP_KEYS]
    base, source = None, data.get("base")
    if isinstance(source, str) and source.endswith(".toml") and folder is not None and not Path(source).is_absolute():
        source = str(folder / source)
    try:
        base = load_parameters(source) if isinstance(source, str) else None
        if base is None:
            problems.append("base: missing (a parameter set with the real-gas cylinder, e.g. \"lbp_r134a\")")
        elif base.gas.model != "real" or base.gas.refrigerant == "ideal":
            problems.append(f"base: {data['base']!r} does not run a refrigerant (gas.model 'real' with a "
                            "refrigerant's table): a map needs one")
    except ParameterError as exc:
        problems += [f"base ({exc.source}): {p}" for p in exc.problems]
    evaporating = _temperatures(data.get("evaporating"), "evaporating", problems)
    condensing = _temperatures(data.get("condensing"), "condensing", problems)
    if evaporating and condensing and max(evaporating) >= min(condensing):
        problems.append("evaporating: every evaporating temperature must lie below every condensing one")
    scalars = {}
    for key, dimension in (("return_gas", "temperature"), ("liquid", "temperature"), ("subcooling", "temperature"),
                           ("duration", "time"), ("output_interval", "time")):
        if key in data:
            value, problem = convert_value(key, data[key], dimension)
            problems += [problem] if problem else []
            scalars[key] = value
    if "return_gas" not in data:
        problems.append("return_gas: missing (the suction gas's temperature at the compressor inlet)")
    if ("liquid" in data) == ("subcooling" in data):
        problems.append("liquid: give the liquid's temperature or a subcooling (K), one of them")
    if len(evaporating) * len(condensing) < MIN_POINTS and evaporating and condensing:
        problems.append(f"evaporating, condensing: {len(evaporating) * len(condensing)} points, the AHRI 540 "
                        f"polynomial's {MIN_POINTS} coefficients need at least {MIN_POINTS}")
    for key in ("duration", "output_interval"):
        if scalars.get(key) is not None and scalars[key] <= 0.0:
            problems.append(f"{key}: must be > 0")
    if problems:
        raise ParameterError(problems, source=name)
    return MapSpec(name, base, source, evaporating, condensing, scalars["return_gas"], scalars.get("liquid"),
                   scalars.get("subcooling"), scalars.get("duration") or DEFAULT_DURATION,
                   scalars.get("output_interval") or 1e-4)


def load_map(path: str | Path) -> MapSpec:
    """A validated `MapSpec` from a map file's path."""
    path = Path(path)
    return parse_map(read_toml(path, "map"), name=path.stem, folder=path.parent)


def dew_pressure(refrigerant: str, temperature: float) -> float:
    """The refrigerant's dew pressure (Pa) at `temperature` (K), CoolProp's HEOS."""
    from CoolProp.CoolProp import PropsSI
    return float(PropsSI("P", "T", temperature, "Q", 1.0, refrigerant))


def dew_pressures(spec: MapSpec) -> dict[float, float]:
    """The dew pressure (Pa) of each of the map's evaporating and condensing temperatures (K)."""
    return {t: dew_pressure(spec.refrigerant, t) for t in (*spec.evaporating, *spec.condensing)}


def study_of(spec: MapSpec, pressures: dict[float, float]) -> dict[str, Any]:
    """The map as a periodic study: the dew pressures of the temperatures (`dew_pressures`) as the
    base's line pressures, the return gas's temperature as its suction temperature."""
    return {"base": spec.base_source,
            "duration": f"{spec.duration!r} s", "until": "periodic", "output_interval": f"{spec.output_interval!r} s",
            "vary": {"gas.suction_pressure": [f"{pressures[t]!r} Pa" for t in spec.evaporating],
                     "gas.discharge_pressure": [f"{pressures[t]!r} Pa" for t in spec.condensing],
                     "gas.suction_temperature": [f"{spec.return_gas!r} K"]}}


def point_rows(spec: MapSpec, pressures: dict[float, float],
               records: dict[tuple[float, float], dict[str, Any]]) -> list[dict[str, Any]]:
    """A row per map point (POINT_COLUMNS, SI but the temperatures in degC) from the case records by
    (evaporating, condensing) temperature (K); a point without a record (its case raised, see the
    sweep's errors) has the status "not run"."""
    from CoolProp.CoolProp import PropsSI
    rows = []
    for t_e in spec.evaporating:
        for t_c in spec.condensing:
            record = records.get((t_e, t_c))
            row = {"evaporating": round(t_e - 273.15, 9), "condensing": round(t_c - 273.15, 9),
                   "suction_pressure": pressures[t_e], "discharge_pressure": pressures[t_c]}
            if record is None:
                rows.append({**row, "status": "not run"})
                continue
            summary = record["summary"]
            row["status"] = record["status"] if record["status"] != "ok" else ("ok" if summary["periodic"] else "not periodic")
            if record["status"] == "ok":
                h_in = PropsSI("H", "P", row["suction_pressure"], "T", spec.return_gas, spec.refrigerant)
                h_liquid = PropsSI("H", "P", row["discharge_pressure"], "T", spec.liquid_temperature(t_c), spec.refrigerant)
                capacity = summary["mass_flow"] * (h_in - h_liquid)
                row.update({c: summary[c] for c in FROM_SUMMARY}, capacity=capacity,
                           cop=capacity / summary["shaft_power"],
                           discharge_temperature=summary["discharge_temperature"] - 273.15)
            rows.append(row)
    return rows


def ahri_terms(s: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The AHRI 540 polynomial's ten terms at evaporating s and condensing d dew points (degC)."""
    s, d = np.asarray(s, float), np.asarray(d, float)
    return np.stack([np.ones_like(s), s, d, s * s, s * d, d * d, s ** 3, d * s * s, s * d * d, d ** 3], axis=-1)


def fit_ahri(rows: Sequence[dict[str, Any]], quantity: str) -> dict[str, Any]:
    """The AHRI 540 coefficients C1..C10 of `quantity` fitted by least squares to the periodic points,
    with each point's residual (fit - point, and over the point's value)."""
    used = [r for r in rows if r["status"] == "ok"]
    if len(used) < MIN_POINTS:
        raise ValueError(f"{quantity}: {len(used)} periodic points, the fit needs {MIN_POINTS}")
    s, d = np.array([r["evaporating"] for r in used]), np.array([r["condensing"] for r in used])
    y = np.array([r[quantity] for r in used])
    terms = ahri_terms(s, d)
    scale = np.max(np.abs(terms), axis=0)   # columns scaled for the conditioning of the cubic terms
    coefficients = np.linalg.lstsq(terms / scale, y, rcond=None)[0] / scale
    fitted = terms @ coefficients
    return {"unit": POINT_UNITS[quantity], "temperatures": "degC (evaporating S, condensing D: dew points)",
            "coefficients": coefficients.tolist(),
            "residuals": [{"evaporating": float(a), "condensing": float(b), "value": float(v), "fit": float(f),
                           "relative": float((f - v) / v)} for a, b, v, f in zip(s, d, y, fitted)],
            "largest_relative_residual": float(np.max(np.abs((fitted - y) / y)))}


def _fit_or_reason(rows: Sequence[dict[str, Any]], quantity: str) -> dict[str, Any]:
    """`fit_ahri`, or {"error": why} where too few points are periodic."""
    try:
        return fit_ahri(rows, quantity)
    except ValueError as exc:
        return {"error": str(exc)}


def evaluate_ahri(coefficients: Sequence[float], evaporating: float, condensing: float) -> float:
    """The AHRI 540 polynomial of `coefficients` at the dew points (degC)."""
    return float(ahri_terms(np.array(evaporating), np.array(condensing)) @ np.asarray(coefficients))


def write_map(spec: MapSpec, rows: list[dict[str, Any]], out: Path) -> dict[str, Any]:
    """map.csv and map.json into `out`; returns what map.json holds."""
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "map.csv", "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow([f"{c} ({unit})" if unit else c for c, unit in POINT_UNITS.items()])
        for row in rows:
            writer.writerow([repr(row[c]) if isinstance(row.get(c), float) else row.get(c, "") for c in POINT_COLUMNS])
    content = {"name": spec.name, "base": spec.base.name, "refrigerant": spec.refrigerant,
               "return_gas_degC": spec.return_gas - 273.15,
               "liquid": ({"temperature_degC": spec.liquid - 273.15} if spec.liquid is not None
                          else {"subcooling_K": spec.subcooling}),
               "units": POINT_UNITS, "points": rows,
               "ahri540": {q: _fit_or_reason(rows, q) for q in FITTED}}
    (out / "map.json").write_text(json.dumps(content, indent=1))
    return content


def plot_map(rows: list[dict[str, Any]], out: Path) -> Path:
    """map.png: mass flow, capacity, COP and the upper bearing's minimum film over the envelope, the
    contact boundary (either bearing's film parameter 3) drawn, the points that failed crossed."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = [r for r in rows if r["status"] in ("ok", "not periodic")]
    s, d = np.array([r["evaporating"] for r in ok]), np.array([r["condensing"] for r in ok])
    fig, axes = plt.subplots(2, 2, figsize=(10, 8))
    for ax, (key, label, factor) in zip(axes.flat, (("mass_flow", "mass flow (kg/h)", 3600.0),
                                                    ("capacity", "cooling capacity (W)", 1.0),
                                                    ("cop", "COP on the shaft power", 1.0),
                                                    ("upper_h_min", "upper bearing h_min (um)", 1e6))):
        filled = ax.tricontourf(s, d, np.array([r[key] for r in ok]) * factor, levels=12)
        fig.colorbar(filled, ax=ax, label=label)
        film = np.array([min(r["upper_min_film_parameter"], r["lower_min_film_parameter"]) for r in ok])
        if film.min() < CONTACT_FILM_PARAMETER < film.max():
            ax.tricontour(s, d, film, levels=[CONTACT_FILM_PARAMETER], colors="red", linewidths=2)
        ax.plot(s, d, "k.", ms=3)
        for r in rows:
            if r["status"] not in ("ok", "not periodic"):
                ax.plot(r["evaporating"], r["condensing"], "rx")
        ax.set_xlabel("evaporating dew point (degC)")
        ax.set_ylabel("condensing dew point (degC)")
    fig.suptitle("compressor map from the detailed model; red: a bearing's film parameter h_min / sigma = 3")
    fig.tight_layout()
    path = out / "map.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def run_map(spec: MapSpec | str | Path, out: str | Path, scheduler: str | None = None, workers: int | None = None,
            progress: bool = True) -> dict[str, Any]:
    """Compute the map of `spec` (a `MapSpec` or a map file's path) into `out`; returns map.json's content."""
    from .sweep import generate_cases, load_study, run_study
    from .sweep.store import ResultStore
    spec = spec if isinstance(spec, MapSpec) else load_map(spec)
    out = Path(out)
    pressures = dew_pressures(spec)
    study = load_study(study_of(spec, pressures))
    run_study(study, out / "points", scheduler=scheduler, workers=workers, progress=progress)
    cases = generate_cases(study)
    store = ResultStore(out / "points", study, cases)
    temperature = {p: t for t, p in pressures.items()}
    records = {(temperature[c.values["gas.suction_pressure"]], temperature[c.values["gas.discharge_pressure"]]):
               store.records[c.case_id] for c in cases if c.case_id in store.records}
    content = write_map(spec, point_rows(spec, pressures, records), out)
    try:
        plot_map(content["points"], out)
    except ImportError:   # matplotlib is the [plot] extra
        pass
    return content


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m compressor.map", description=__doc__.splitlines()[0])
    parser.add_argument("map", help="map file (TOML): base, evaporating, condensing, return_gas, liquid or subcooling")
    parser.add_argument("--out", required=True, help="result folder")
    parser.add_argument("--scheduler", help="a Dask scheduler's address (default: a local cluster)")
    parser.add_argument("--workers", type=int, help="local workers (default: one per core)")
    args = parser.parse_args(argv)
    try:
        content = run_map(args.map, args.out, args.scheduler, args.workers)
    except ParameterError as exc:
        print(exc, file=sys.stderr)
        return 2
    for quantity, fit in content["ahri540"].items():
        print(f"{quantity}: " + (fit["error"] if "error" in fit else
                                 f"AHRI 540 fit over {len(fit['residuals'])} points, largest residual "
                                 f"{fit['largest_relative_residual']:.2e}"))
    print(f"written: {args.out}/map.csv, map.json" + (", map.png" if (Path(args.out) / "map.png").exists() else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
