"""Pictures of a study's results: maps over its two main varied parameters and a one-page summary.

The two main parameters are the numeric varied keys with the most distinct values (ties: file
order). A varied text parameter (e.g. bearings.model) gives one column of maps per value. Any
further parameter is reduced to its worst case at each point of the map: the smallest minimum
film, the largest pressure, force and power, and a point is failed when any of its cases failed.
Failed points are marked with red crosses and the region they span is hatched; contours are drawn
on the triangles whose corners all completed.

    DIR/h_min_map.png   minimum film thickness (um) per bearing
    DIR/p_max_map.png   peak film pressure (MPa) per bearing
    DIR/contact_map.png smallest film parameter h_min/sigma and asperity friction work per
                        revolution (mJ, the wear indicator) per bearing
    DIR/summary.png     one page: both maps for both bearings, film force, shaft power, counts
"""
from __future__ import annotations

from collections import defaultdict
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

from matplotlib.collections import PolyCollection
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure
from matplotlib.ticker import FormatStrFormatter
import matplotlib.tri as mtri
import numpy as np
import pyarrow.parquet as pq

from ..errors import ParameterError
from ..system import BEARING_NAMES
from ..units import si_factor

if TYPE_CHECKING:
    from os import PathLike

DPI = 150
LOG_SPAN = 20.0   # a listed axis spanning this factor or more is drawn on a log scale
# unit each dimension of a varied parameter is shown in (a unit of units.UNITS), and its label
AXIS_UNITS = {"length": "um", "viscosity": "mPa.s", "pressure": "bar", "angular_speed": "rpm", "time": "ms",
              "force": "N", "torque": "N.m", "mass": "g", "inertia": "kg.mm2", "unbalance": "g.mm",
              "angle": "deg", "density": "kg/m3"}
LABELS = {"um": "µm", "mPa.s": "mPa·s", "N.m": "N·m", "kg.mm2": "kg·mm²", "g.mm": "g·mm", "kg/m3": "kg/m³",
          "MPa": "MPa", "W": "W"}
# quantity -> (title, unit of UNITS or "W")
QUANTITIES = {"h_min": ("minimum film thickness", "um"), "p_max": ("peak film pressure", "MPa"),
              "max_film_force": ("largest film force", "N"),
              "min_film_parameter": ("smallest film parameter h_min/σ", "1"),
              "contact_work_per_revolution": ("asperity friction work per revolution", "mJ")}
SMALLEST_IS_WORST = ("h_min", "min_film_parameter")
_OTHER_FACTORS = {"W": 1.0, "1": 1.0, "mJ": 1e-3}   # units of no parameter


def _factor(unit):
    return _OTHER_FACTORS[unit] if unit in _OTHER_FACTORS else si_factor(unit)


def _label(unit):
    return LABELS.get(unit, unit)


def _axis_label(key, dimension):
    unit = AXIS_UNITS.get(dimension)
    return f"{key} ({_label(unit)})" if unit else key


def _shown(values, dimension):
    unit = AXIS_UNITS.get(dimension)
    return np.asarray(values, float) / (_factor(unit) if unit else 1.0)


class StudyResults:
    """The rows of DIR/summary.parquet with the study description of DIR/study.json."""

    def __init__(self, out: str | PathLike[str]) -> None:
        self.out = Path(out)
        problems = [f"{self.out / name}: missing (run the study first)"
                    for name in ("study.json", "summary.parquet") if not (self.out / name).is_file()]
        if problems:
            raise ParameterError(problems, source=str(self.out))
        self.study = json.loads((self.out / "study.json").read_text())
        self.rows = pq.read_table(self.out / "summary.parquet").to_pylist()
        dims = self.study["dimensions"]
        numeric = [k for k in self.study["keys"] if dims[k] != "text"]
        if not numeric:
            raise ParameterError(["the maps need a numeric varied parameter; this study varies only "
                                  + ", ".join(self.study["keys"])], source=str(self.out))
        distinct = {k: len({r[k] for r in self.rows}) for k in self.study["keys"]}
        ranked = sorted(numeric, key=lambda k: -distinct[k])   # stable: file order among ties
        self.main = [k for k in ranked if distinct[k] > 1][:2] or ranked[:1]
        texts = [k for k in self.study["keys"] if dims[k] == "text"]
        self.category = texts[0] if texts else None
        self.categories = sorted({r[self.category] for r in self.rows}) if self.category else [None]
        self.reduced = [k for k in self.study["keys"] if k not in self.main and k != self.category]

    def points(self, quantity: str, category: str | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(coordinates per main key, worst-case values or nan, failed flags) over the map's points."""
        worst = min if quantity.endswith(SMALLEST_IS_WORST) else max
        groups = defaultdict(list)
        for r in self.rows:
            if self.category is None or r[self.category] == category:
                groups[tuple(r[k] for k in self.main)].append(r)
        coords, values, failed = [], [], []
        for point, rows in sorted(groups.items()):
            coords.append(point)
            bad = any(r["status"] != "ok" for r in rows)
            failed.append(bad)
            values.append(math.nan if bad else worst(r[quantity] for r in rows))
        return np.array(coords, float).reshape(-1, len(self.main)), np.array(values, float), np.array(failed, bool)

    def log_scale(self, key: str) -> bool:
        """A log axis for a log range, and for a list of positive values spanning a factor >= 20."""
        scale = self.study.get("scales", {}).get(key)
        if scale == "list":
            values = [r[key] for r in self.rows]
            return min(values) > 0 and max(values) >= LOG_SPAN * min(values)
        return scale == "log"

    @property
    def counts(self) -> tuple[int, int]:
        ok = sum(r["status"] == "ok" for r in self.rows)
        return ok, len(self.rows) - ok


def _draw_map(ax, results, quantity, unit, category, title):
    coords, values, failed = results.points(quantity, category)
    dims = results.study["dimensions"]
    shown = values / _factor(unit)
    x = _shown(coords[:, 0], dims[results.main[0]])
    ax.set_xlabel(_axis_label(results.main[0], dims[results.main[0]]))
    ax.set_title(title, fontsize=8)
    if coords.shape[1] == 1 or len(np.unique(coords[:, 1])) < 2 or len(x) < 3:
        ax.plot(x[~failed], shown[~failed], "o-", color="C0")
        ax.plot(x[failed], np.full(failed.sum(), np.nanmin(shown) if np.isfinite(shown).any() else 0.0),
                "x", color="red", label="failed")
        ax.set_ylabel(f"({_label(unit)})")
        if results.log_scale(results.main[0]):
            ax.set_xscale("log")
        return None
    y = _shown(coords[:, 1], dims[results.main[1]])
    ax.set_ylabel(_axis_label(results.main[1], dims[results.main[1]]))
    log_x, log_y = results.log_scale(results.main[0]), results.log_scale(results.main[1])
    # triangulate in the axes' own scales, so that a log-spaced axis gives regular cells
    tx = np.log(x) if log_x else x
    ty = np.log(y) if log_y else y
    tri = mtri.Triangulation((tx - tx.min()) / np.ptp(tx), (ty - ty.min()) / np.ptp(ty))
    tri = mtri.Triangulation(x, y, tri.triangles)
    ok_tri = ~failed[tri.triangles].any(axis=1)
    filled = None
    if ok_tri.any():
        tri_ok = mtri.Triangulation(x, y, tri.triangles[ok_tri])
        z = np.where(failed, np.nanmean(shown) if np.isfinite(shown).any() else 0.0, shown)
        finite = shown[np.isfinite(shown)]
        if finite.min() > 0 and finite.max() >= LOG_SPAN / 2 * finite.min():   # levels by factors
            levels = np.geomspace(finite.min(), finite.max(), 13)
            filled = ax.tricontourf(tri_ok, z, levels=levels, cmap="viridis", norm=LogNorm())
        else:
            filled = ax.tricontourf(tri_ok, z, levels=12, cmap="viridis")
        lines = ax.tricontour(tri_ok, z, levels=filled.levels[1:-1:2], colors="k", linewidths=0.5)
        ax.clabel(lines, fontsize=6, fmt="%.3g")
    if failed.any():   # hatch the cells that have a failed corner, cross the failed cases
        cells = tri.triangles[~ok_tri]
        ax.add_collection(PolyCollection(np.stack([x[cells], y[cells]], axis=-1), facecolor="none",
                                         edgecolor="0.4", linewidth=0.0, hatch="///"))
        ax.plot(x[failed], y[failed], "x", color="red", markersize=5, clip_on=False,
                label="failed (seizure etc.)")
        ax.legend(loc="best", fontsize=6, framealpha=0.8)
    ax.plot(x[~failed], y[~failed], ".", color="white", markersize=2, clip_on=False)
    ax.set_xlim(x.min(), x.max())
    ax.set_ylim(y.min(), y.max())
    if log_x:
        ax.set_xscale("log")
    if log_y:
        ax.set_yscale("log")
    return filled


def _colorbar(fig, filled, ax, label):
    fig.colorbar(filled, ax=ax, label=label, ticks=filled.levels[::2], format=FormatStrFormatter("%.3g"))


def _map_figure(results, name, *quantities):
    """DIR/<name>_map.png: one row of maps per quantity and bearing, a column per category."""
    ncol = len(results.categories)
    rows = [(q, b) for q in quantities for b in BEARING_NAMES]
    fig = Figure(figsize=(4.6 * ncol, 3.6 * len(rows)), layout="constrained")
    axes = fig.subplots(len(rows), ncol, squeeze=False)
    for row, (quantity, bearing) in enumerate(rows):
        title, unit = QUANTITIES[quantity]
        for col, category in enumerate(results.categories):
            where = f"\n{results.category} = {category}" if results.category else ""
            filled = _draw_map(axes[row, col], results, f"{bearing}_{quantity}", unit, category,
                               f"{bearing} bearing: {title}{where}")
            if filled is not None:
                _colorbar(fig, filled, axes[row, col], f"{title} ({_label(unit)})")
    reduced = f"; worst case over {', '.join(results.reduced)}" if results.reduced else ""
    titles = " and ".join(QUANTITIES[q][0] for q in quantities)
    fig.suptitle(f"{results.study['name']}: {titles}{reduced}", fontsize=10)
    path = results.out / f"{name}_map.png"
    fig.savefig(path, dpi=DPI)
    return path


def _summary_figure(results):
    fig = Figure(figsize=(8.27, 11.0), layout="constrained")   # A4 portrait
    axes = fig.subplots(3, 2)
    category = results.categories[0]
    panels = [(f"{b}_{q}", q, b) for q in ("h_min", "p_max") for b in BEARING_NAMES] + \
             [("upper_max_film_force", "max_film_force", "upper"), ("mean_shaft_power", None, None)]
    for ax, (column, quantity, bearing) in zip(axes.flat, panels):
        if quantity is None:
            title, unit = "mean shaft power", "W"
        else:
            title, unit = QUANTITIES[quantity]
            title = f"{bearing} bearing: {title}"
        filled = _draw_map(ax, results, column, unit, category, title)
        if filled is not None:
            _colorbar(fig, filled, ax, f"({_label(unit)})")
    ok, failed = results.counts
    s = results.study
    where = f", {results.category} = {category}" if results.category else ""
    reduced = f", worst case over {', '.join(results.reduced)}" if results.reduced else ""
    messages = sorted({r["message"].split(" (eccentricity")[0] for r in results.rows if r["status"] != "ok"})
    failures = ("\nfailures: " + "; ".join(messages))[:200] if messages else ""
    span = (f"until periodic (at most {s['duration']:g} s), summary of the periodic revolution"
            if s.get("until") == "periodic" else
            f"{s['duration']:g} s, summary over the complete revolutions after {s['settle']:g} s")
    fig.suptitle(f"study {s['name']}: {len(results.rows)} cases, {ok} ok, {failed} failed; each {span}"
                 f"{where}{reduced}{failures}", fontsize=8)
    path = results.out / "summary.png"
    fig.savefig(path, dpi=DPI)
    return path


def plot_study(out: str | PathLike[str]) -> list[Path]:
    """Write h_min_map.png, p_max_map.png, contact_map.png and summary.png into the result folder
    `out`; their paths."""
    results = StudyResults(out)
    return [_map_figure(results, "h_min", "h_min"), _map_figure(results, "p_max", "p_max"),
            _map_figure(results, "contact", "min_film_parameter", "contact_work_per_revolution"),
            _summary_figure(results)]
