"""The short-bearing theory (Ocvirk): the circumferential pressure flow of the Reynolds equation
dropped, exact for L/D -> 0 (bearings.py's module text has the frame and the equation):

    p = 6 mu (L^2/4 - z^2) (-(W_r cos phi + W_t sin phi)) / h^3,   h = c (1 + eps cos phi),

integrated over the half-Sommerfeld region: ``"fixed"`` the converging half 0 <= phi <= pi,
``"dynamic"`` the half circle where p > 0 (centred opposite to W). The force is closed-form
(sommerfeld.py).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .base import FilmTheory, ForceMatrix
from .sommerfeld import FIXED_ARC, TWO_PI, half_turn_integrals, half_turn_slopes, on_region

if TYPE_CHECKING:
    from ..bearings import JournalBearing


class ShortFilm(FilmTheory):
    """Ocvirk's short bearing, regions ``"dynamic"`` and ``"fixed"``."""

    description = "Ocvirk"

    def region(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> tuple[float, float]:
        """Film-angle interval (a, b) over which the pressure is integrated."""
        if bearing.region == "fixed":
            return FIXED_ARC
        # p ~ -(W_r cos phi + W_t sin phi) > 0 on a half circle centred opposite to W.
        a = math.atan2(wt, wr) + 0.5 * math.pi
        return a, a + math.pi

    def start(self, bearing: JournalBearing, wr: float, wt: float) -> tuple[float, float]:
        """Cosine and sine of the region's start a (`region`), without its angle: the region is a
        half turn, and for ``"dynamic"`` a = atan2(W_t, W_r) + pi/2, so (cos a, sin a) = (-W_t, W_r) / |W|."""
        if bearing.region == "fixed":
            return 1.0, 0.0
        w = math.sqrt(wr * wr + wt * wt)
        return (-wt / w, wr / w) if w > 0.0 else (0.0, 1.0)

    def force_matrix(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> ForceMatrix:
        one, cos1, cos2, sin1, sincos, sin2 = half_turn_integrals(eps, *self.start(bearing, wr, wt))
        k = -bearing.viscosity * bearing.radius * bearing.length ** 3 / bearing.clearance ** 3
        return (k * cos2, k * sincos, k * sincos, k * sin2)

    def force_matrix_slope(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> ForceMatrix:
        """dB/d(eps): the region's ends carry zero pressure ("dynamic") or are fixed."""
        one, cos1, cos2, sin1, sincos, sin2 = half_turn_slopes(eps, *self.start(bearing, wr, wt))
        k = -bearing.viscosity * bearing.radius * bearing.length ** 3 / bearing.clearance ** 3
        return (k * cos2, k * sincos, k * sincos, k * sin2)

    def p_max(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> tuple[float, float]:
        a, b = self.region(bearing, eps, wr, wt)
        if b - a <= 0.0:
            return 0.0, 0.0
        # p ~ g / D^3 with g = -(W_r cos + W_t sin); coarse grid, then Newton on the
        # stationarity numerator N = g' D + 3 eps g sin (N' = -g D + 2 eps g' sin + 3 eps g cos)
        scale = 1.5 * bearing.viscosity * bearing.length ** 2 / bearing.clearance ** 3
        best, phi = -math.inf, a
        for k in range(9):
            f = a + (b - a) * k / 8.0
            val = -(wr * math.cos(f) + wt * math.sin(f)) / (1.0 + eps * math.cos(f)) ** 3
            if val > best:
                best, phi = val, f
        for _ in range(20):
            c, sn = math.cos(phi), math.sin(phi)
            d = 1.0 + eps * c
            g = -(wr * c + wt * sn)
            gp = wr * sn - wt * c
            n = gp * d + 3.0 * eps * g * sn
            dn = -g * d + 2.0 * eps * gp * sn + 3.0 * eps * g * c
            if dn >= 0.0:
                break  # not near a maximum: keep the grid point
            step = n / dn
            phi = min(max(phi - step, a), b)
            if abs(step) < 1e-12:
                break
        c, sn = math.cos(phi), math.sin(phi)
        value = scale * -(wr * c + wt * sn) / (1.0 + eps * c) ** 3
        return max(value, scale * best, 0.0), phi % TWO_PI

    def pressure(self, bearing: JournalBearing, eps: float, wr: float, wt: float,
                 n_circ: int, n_axial: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        phi = np.linspace(0.0, TWO_PI, n_circ)
        z = np.linspace(-0.5 * bearing.length, 0.5 * bearing.length, n_axial)
        a, b = self.region(bearing, eps, wr, wt)
        d3 = (1.0 + eps * np.cos(phi)) ** 3
        mid = (1.5 * bearing.viscosity * bearing.length ** 2 / bearing.clearance ** 3) * (
            -(wr * np.cos(phi) + wt * np.sin(phi))) / d3
        mid = on_region(mid, phi, a, b, bearing.region)
        shape = 1.0 - (2.0 * z / bearing.length) ** 2  # parabolic in z, 1 at mid-plane
        return phi, z, shape[:, None] * mid[None, :]
