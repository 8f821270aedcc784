"""Figures of runs (needs the `plot` extra, matplotlib): crank-angle axes centred on top dead centre and journal
orbits with their clearance circles and the marks an engineer needs to read them.

Conventions (docs/model.md): crank angle 0 = top dead centre (TDC), drawn from -180 to 180 deg
(bottom dead centre at both edges, so the load peak near TDC is not split); the shaft turns from X
toward Y (counter-clockwise in an x-y plot); the gas force pushes the piston, and through the rod the
crank and the shaft, toward -X. Orbits are the journal centres in their bearings. Plot lengths are
in µm; figures are saved at 150 dpi.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
import math
from typing import TYPE_CHECKING, TypeVar

from matplotlib.lines import Line2D
import matplotlib.pyplot as plt
import numpy as np

if TYPE_CHECKING:
    from os import PathLike

    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.typing import ColorType

_PathT = TypeVar("_PathT", bound="str | PathLike[str]")

DPI = 150
UM = 1e6            # m -> µm
RPM = 30.0 / math.pi  # rad/s -> rpm


def degrees_after_tdc(theta: float | np.ndarray) -> float | np.ndarray:
    """Crank angle (rad, any range) -> degrees after TDC in [-180, 180)."""
    return (np.degrees(theta) + 180.0) % 360.0 - 180.0


def angle_axis(ax: Axes, events: Iterable[tuple[float, str]] = ()) -> None:
    """Crank-angle x axis (-180..180 deg, ticks every 45), grid, TDC and the given (deg, text) events."""
    ax.set_xlim(-180.0, 180.0)
    ax.set_xticks(range(-180, 181, 45))
    ax.grid(True, alpha=0.35)
    ax.axvline(0.0, color="k", lw=0.8, alpha=0.6)
    ax.text(0.0, 0.98, " TDC", transform=ax.get_xaxis_transform(), ha="left", va="top", fontsize=8)
    for deg, text in events:   # labelled on the side away from TDC
        ax.axvline(deg, color="k", lw=0.8, ls="--", alpha=0.6)
        ax.text(deg, 0.98, f"{text} " if deg < 0 else f" {text}", transform=ax.get_xaxis_transform(),
                ha="right" if deg < 0 else "left", va="top", fontsize=8)


@dataclass
class Orbit:
    """One case's journal orbit over a revolution (SI), samples in time order."""

    x: np.ndarray          # journal centre (m)
    y: np.ndarray
    angle: np.ndarray      # crank angle of each sample, degrees after TDC
    h_min: np.ndarray      # minimum film thickness at each sample (m)
    clearance: float       # radial clearance (m)
    label: str             # the case, e.g. "short, c = 15 µm"


def whirl_sense(x: np.ndarray, y: np.ndarray) -> float:
    """Signed area swept by the orbit about its centroid (m^2): > 0 counter-clockwise, i.e. forward
    whirl (the way the shaft turns), < 0 backward."""
    u, v = x - np.mean(x), y - np.mean(y)
    return 0.5 * float(np.sum(u * np.roll(v, -1) - np.roll(u, -1) * v))


def _whirl_arrows(ax, x, y, color, count=3):
    """Arrow heads along the orbit in its direction of travel (the whirl)."""
    n = len(x)
    for k in range(count):
        i = (k * n) // count + n // (2 * count)
        j = min(i + max(2, n // 60), n - 1)
        ax.annotate("", xy=(x[j], y[j]), xytext=(x[i], y[i]),
                    arrowprops=dict(arrowstyle="-|>", color=color, lw=1.2, mutation_scale=14))


def draw_clearances(ax: Axes, orbits: Iterable[Orbit], colors: Iterable[ColorType]) -> None:
    """The clearance circle of every case, labelled; one circle (in grey) for cases sharing a clearance."""
    by_clearance = {}
    for orbit, color in zip(orbits, colors):
        by_clearance.setdefault(round(orbit.clearance * UM, 6), []).append(color)
    for c, shared in by_clearance.items():
        color = shared[0] if len(shared) == 1 else "0.35"
        text = f"clearance {c:.0f} µm" + ("" if len(shared) == 1 else f" ({len(shared)} cases)")
        ax.add_patch(plt.Circle((0.0, 0.0), c, fill=False, ls="--", lw=0.9, color=color))
        ax.text(0.0, -c, text, color=color, fontsize=7, ha="center", va="bottom", clip_on=True,
                bbox=dict(fc="white", ec="none", pad=0.3, alpha=0.8))


def draw_orbit(ax: Axes, orbit: Orbit, color: ColorType, style: str = "-") -> str:
    """The orbit (µm) with its TDC point, its h_min point and whirl arrows.

    Returns the legend text of the case: label, h_min and where it occurs.
    """
    x, y = orbit.x * UM, orbit.y * UM
    k = int(np.argmin(orbit.h_min))
    whirl = "forward" if whirl_sense(orbit.x, orbit.y) > 0 else "backward"
    text = f"{orbit.label}: h_min {orbit.h_min[k] * UM:.2f} µm at {orbit.angle[k]:+.0f}°, {whirl} whirl"
    ax.plot(np.append(x, x[0]), np.append(y, y[0]), style, color=color, lw=1.4, label=text)
    i_tdc = int(np.argmin(np.abs(orbit.angle)))
    ax.plot(x[i_tdc], y[i_tdc], "o", color=color, ms=6, mfc="white", mew=1.5)
    ax.plot(x[k], y[k], "*", color=color, ms=12, mec="k", mew=0.5)
    _whirl_arrows(ax, x, y, color)
    return text


def draw_directions(ax: Axes) -> None:
    """Shaft rotation (X toward Y) and the gas force's direction, as arrows in the panel's corner."""
    ax.annotate("", xy=(0.13, 0.98), xytext=(0.20, 0.86), xycoords="axes fraction",
                arrowprops=dict(arrowstyle="-|>", connectionstyle="arc3,rad=0.5", color="0.25", lw=1.3))
    ax.text(0.22, 0.94, "shaft rotation", transform=ax.transAxes, fontsize=7, color="0.25", va="center")
    ax.annotate("", xy=(0.78, 0.96), xytext=(0.97, 0.96), xycoords="axes fraction",
                arrowprops=dict(arrowstyle="-|>", color="firebrick", lw=1.8))
    ax.text(0.975, 0.93, "gas force on piston\nand crank (−X)", transform=ax.transAxes, fontsize=7,
            color="firebrick", va="top", ha="right")


MARKER_LEGEND = [
    Line2D([], [], marker="o", ls="", color="0.3", mfc="white", mew=1.5, label="position at TDC"),
    Line2D([], [], marker="*", ls="", color="0.3", ms=12, mec="k", mew=0.5, label="h_min point"),
    Line2D([], [], marker=r"$\rightarrow$", ls="", color="0.3", ms=12, label="whirl (direction of travel)"),
]


def orbit_panel(ax: Axes, orbits: Sequence[Orbit], colors: Sequence[ColorType], title: str,
                zoom: bool = False) -> None:
    """All orbits in one panel: whole clearance (square ±1.1 c) or zoomed on the orbits themselves.
    The legend (cases with their h_min and whirl, then the markers) goes under the panel; a zoomed
    panel, which repeats a whole one, shows only the markers'."""
    draw_clearances(ax, orbits, colors)
    for orbit, color in zip(orbits, colors):
        draw_orbit(ax, orbit, color)
    if zoom:
        xs = np.concatenate([o.x for o in orbits]) * UM
        ys = np.concatenate([o.y for o in orbits]) * UM
        half = 0.6 * max(np.ptp(xs), np.ptp(ys))
        cx, cy = 0.5 * (xs.max() + xs.min()), 0.5 * (ys.max() + ys.min())
        lim_x, lim_y = (cx - half, cx + half), (cy - half, cy + half)
    else:
        r = 1.1 * max(o.clearance for o in orbits) * UM
        lim_x = lim_y = (-r, r)
        ax.plot(0.0, 0.0, "+", color="0.4", ms=8)
        draw_directions(ax)
    ax.set(xlim=lim_x, ylim=lim_y, aspect="equal", xlabel="x (µm)", ylabel="y (µm)", title=title)
    ax.grid(True, alpha=0.35)
    handles = [] if zoom else ax.get_legend_handles_labels()[0]
    ax.legend(handles=handles + MARKER_LEGEND, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1))


def caption(fig: Figure, text: str) -> None:
    """A caption under the figure (wrapped, small), kept by the tight bounding box at save time."""
    fig.text(0.01, -0.01, text, ha="left", va="top", fontsize=8, wrap=True)


def save(fig: Figure, path: _PathT) -> _PathT:
    """Save at DPI with a tight bounding box, close the figure, return the path."""
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return path
