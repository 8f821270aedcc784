"""The interface of a film theory: what `JournalBearing` asks of the theory its ``model`` names.

A theory computes the fluid film of one plain journal bearing in the film's own polar frame: the
eccentricity ratio eps = e / c, the film angle phi from the maximum film in the direction of
rotation, and the effective squeeze velocity W = v - (omega / 2) z x r by its components W_r
along and W_t across the line of centres (m/s). The bearing (bearings.py) does everything that
does not depend on the theory: the polar decomposition of the journal state, the rotation of the
force into the bearing frame, the stiffness, the contact checks and the static
equilibrium.

The theory gets the bearing as its first argument: its geometry (``radius``, ``length``,
``clearance``, SI), ``viscosity`` (Pa s), cavitation ``region``, its
precomputed ``table`` (`table_for`) and ``name``. A theory holds no state of its own.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .sommerfeld import TWO_PI

if TYPE_CHECKING:
    from ..bearings import JournalBearing

# B = dF/dW in the polar frame, row-major: (B_rr, B_rt, B_tr, B_tt) (N s/m)
ForceMatrix = tuple[float, float, float, float]


class FilmTheory:
    """One film theory. The registry (`compressor.films.register`) sets its ``name``, the cavitation
    ``regions`` it supports and its ``kernel_code`` (the C kernel's number for its film functions,
    None for a theory the native engine does not have); a subclass implements `force_matrix`,
    `p_max` and `pressure`, and overrides the checks and hooks below where it needs them."""

    description = ""   # a few words for the FMU's bearing_model description, e.g. "Ocvirk"
    # the film is evaluated at no larger eccentricity ratio (bearings.py: h_min = 0.5 % of c, where
    # the asperities carry the load); a theory with a narrower range lowers it
    eccentricity_limit = 0.995

    def __init__(self, name: str, regions: tuple[str, ...], kernel_code: int | None = None) -> None:
        self.name = name
        self.regions = tuple(regions)
        self.kernel_code = kernel_code

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, regions={self.regions!r}, kernel_code={self.kernel_code!r})"

    # ------------------------------------------------------------------ validity and set-up
    def check_geometry(self, length_ratio: float, where: str) -> list[str]:
        """Problems with a bearing of this L/D for the theory (a list of messages naming `where`)."""
        return []

    def table_for(self, length_ratio: float, region: str) -> Any:
        """Data the theory precomputes for a bearing of this L/D and region (the bearing's ``table``),
        or None. Computed once, when the bearing is made (the sweep also calls it ahead of its cases)."""
        return None

    # ------------------------------------------------------------------ film values
    def force_matrix(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> ForceMatrix:
        """B = dF/dW (N s/m) of the film at eccentricity eps for the squeeze velocity (W_r, W_t):
        the film's damping, and with `polar_force` its force."""
        raise NotImplementedError

    def force_matrix_slope(self, bearing: JournalBearing, eps: float, wr: float,
                           wt: float) -> ForceMatrix | None:
        """dB/d(eps) (N s/m) at fixed W, for a theory whose region's ends carry zero pressure or do
        not move (then dF/dW = B and the bearing's stiffness is exact, `JournalBearing.jacobian`);
        None: the bearing differentiates the force numerically."""
        return None

    def polar_force(self, bearing: JournalBearing, eps: float, matrix: ForceMatrix,
                    wr: float, wt: float) -> tuple[float, float]:
        """Film force (F_r, F_t) on the journal along and across the line of centres (N). A Reynolds
        film carries no load without motion and is linear in W: F = B W, what this default computes.
        A theory with a force that does not depend on the motion (a spring, asperity contact) adds it."""
        brr, brt, btr, btt = matrix
        return brr * wr + brt * wt, btr * wr + btt * wt

    def friction(self, bearing: JournalBearing, eps: float, omega: float, force_t: float) -> float:
        """Viscous friction torque on the journal (N m, against omega): the Couette shear over the whole
        film and the pressure part e F_t / 2 (bearings.py's module text); force_t is F_t (N)."""
        couette = TWO_PI * bearing.viscosity * omega * (bearing.radius * bearing.radius * bearing.radius) * bearing.length / (
            bearing.clearance * math.sqrt(1.0 - eps * eps))
        return couette + 0.5 * eps * bearing.clearance * force_t

    def p_max(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> tuple[float, float]:
        """Maximum film pressure (Pa, >= 0) and the film angle phi where it lies (rad, in [0, 2 pi))."""
        raise NotImplementedError

    def pressure(self, bearing: JournalBearing, eps: float, wr: float, wt: float,
                 n_circ: int, n_axial: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pressure field for plots: film angles phi (rad, n_circ of them over [0, 2 pi]), axial
        positions z (m, n_axial of them over [-L/2, L/2]) and the pressure (Pa, n_axial x n_circ)."""
        raise NotImplementedError
