"""The finite-length theory: the whole 2-D Reynolds equation at the bearing's L/D (in [0.1, 2]),
solved by reynolds.py and read from the impedance tables of film_tables.py. Force and p_max are
|W| times tabulated functions of eps and of the direction alpha of W; regions ``"dynamic"``
(Gumbel: the periodic solution, negative pressure clipped) and ``"reynolds"`` (Swift-Stieber, the
film from the maximum-film line). The tables end at eccentricity film_tables.EPS_MAX, the film's
eccentricity limit (bearings.py).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .. import film_tables, reynolds
from .base import TWO_PI, FilmTheory, ForceMatrix

if TYPE_CHECKING:
    from ..bearings import JournalBearing


class FiniteFilm(FilmTheory):
    """The tabulated 2-D Reynolds film, regions ``"dynamic"`` (Gumbel) and ``"reynolds"``."""

    description = "2-D Reynolds at the bearing's L/D"
    eccentricity_limit = film_tables.EPS_MAX   # the tables' last node

    def check_geometry(self, length_ratio: float, where: str) -> list[str]:
        return film_tables.check_ratio(length_ratio, where)

    def table_for(self, length_ratio: float, region: str) -> film_tables.FilmTable:
        return film_tables.table_for(length_ratio, region)

    def force_matrix(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> ForceMatrix:
        """B = dF/dW of the tabulated film: F = |W| f(eps, alpha) with alpha the direction of W, so
        dF/dW_r = f cos alpha - f' sin alpha, dF/dW_t = f sin alpha + f' cos alpha (f' = df/dalpha)
        and B W = F exactly (homogeneity of degree 1)."""
        alpha = math.atan2(wt, wr)
        value, slope = film_tables.evaluate(bearing.table, eps, alpha)
        k = 12.0 * bearing.viscosity * bearing.radius ** 4 / bearing.clearance ** 3
        ca, sa = math.cos(alpha), math.sin(alpha)
        fr, ft, dfr, dft = k * value[0], k * value[1], k * slope[0], k * slope[1]
        return (fr * ca - dfr * sa, fr * sa + dfr * ca, ft * ca - dft * sa, ft * sa + dft * ca)

    def p_max(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> tuple[float, float]:
        amp = math.hypot(wr, wt)
        value, _ = film_tables.evaluate(bearing.table, eps, math.atan2(wt, wr))
        scale = 12.0 * bearing.viscosity * bearing.radius ** 2 / bearing.clearance ** 3
        return max(scale * amp * value[2], 0.0), math.atan2(value[4], value[3]) % TWO_PI

    def pressure(self, bearing: JournalBearing, eps: float, wr: float, wt: float,
                 n_circ: int, n_axial: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The film by a direct solve (reynolds.py's grid), linearly resampled on the plot grid."""
        s = reynolds.solve(eps, wr, wt, bearing.length_ratio, bearing.region)
        scale = 12.0 * bearing.viscosity * bearing.radius ** 2 / bearing.clearance ** 3
        phi = np.linspace(0.0, TWO_PI, n_circ)
        z = np.linspace(-0.5 * bearing.length, 0.5 * bearing.length, n_axial)
        ring_phi = np.append(s.phi, TWO_PI)
        ring = np.vstack((s.pressure, s.pressure[:1]))          # periodic in phi
        along = np.array([np.interp(phi, ring_phi, ring[:, j]) for j in range(ring.shape[1])])   # (M + 1, n_circ)
        depth = np.abs(z) / bearing.radius / (s.z[1] - s.z[0])   # in axial cells from the mid-plane
        j = np.minimum(depth.astype(int), len(s.z) - 2)
        w = (depth - j)[:, None]
        p = (1.0 - w) * along[j] + w * along[j + 1]
        return phi, z, scale * p
