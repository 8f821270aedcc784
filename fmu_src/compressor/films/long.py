"""The long-bearing theory (Sommerfeld): the axial pressure flow of the Reynolds equation dropped,
exact for L/D -> infinity (bearings.py's module text has the frame and the equation). The periodic
(full-Sommerfeld) solution, referenced to ambient pressure at the maximum film (phi = 0), is

    p = (12 mu R^2 / c^3) [W_r A_s - W_t (A_c + 3 eps A_1 / (2 + eps^2))],
    A_f(phi) = integral_0^phi f(phi') / (1 + eps cos phi')^3 dphi',

uniform along the bearing, and integrated over the half-Sommerfeld region: ``"fixed"`` the
converging half 0 <= phi <= pi, ``"dynamic"`` the arc where p > 0 (its second end a root found to
1e-14 of the pressure). Forces are closed-form (sommerfeld.py) by integration by parts.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .base import FilmTheory, ForceMatrix
from .sommerfeld import (FIXED_ARC, TWO_PI, film_integrals, integral_slopes, integrals_from_zero, on_region,
                         slopes_from_zero)

if TYPE_CHECKING:
    from ..bearings import JournalBearing


class LongFilm(FilmTheory):
    """Sommerfeld's long bearing, regions ``"dynamic"`` and ``"fixed"``."""

    description = "Sommerfeld"

    # ------------------------------------------------------------------ pressure
    def constant(self, bearing: JournalBearing) -> float:
        """12 mu R^2 / c^3 (Pa s/m)."""
        return 12.0 * bearing.viscosity * bearing.radius ** 2 / bearing.clearance ** 3

    def pressure_at(self, bearing: JournalBearing, eps: float, wr: float, wt: float, phi: float) -> float:
        """Full-Sommerfeld long-bearing pressure at film angle phi (Pa), p(0) = 0."""
        one, cos1, _, sin1, _, _ = integrals_from_zero(eps, phi)
        kappa = 3.0 * eps / (2.0 + eps * eps)
        return self.constant(bearing) * (wr * sin1 - wt * (cos1 + kappa * one))

    def extrema(self, eps: float, wr: float, wt: float) -> list[float]:
        """Film angles in [0, 2 pi) where dp/dphi = 0 (0 or 2 of them)."""
        kappa = 3.0 * eps / (2.0 + eps * eps)
        # dp/dphi ~ W_r sin phi - W_t cos phi - kappa W_t = amp sin(phi - delta) - kappa W_t
        amp = math.hypot(wr, wt)
        if amp == 0.0 or abs(kappa * wt) >= amp:
            return []
        delta = math.atan2(wt, wr)
        base = math.asin(kappa * wt / amp)
        return [(delta + base) % TWO_PI, (delta + math.pi - base) % TWO_PI]

    # ------------------------------------------------------------------ region of positive pressure
    def region(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> tuple[float, float]:
        """Film-angle interval (a, b) over which the pressure is integrated."""
        if bearing.region == "fixed":
            return FIXED_ARC
        return self.positive_arc(bearing, eps, wr, wt)

    def positive_arc(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> tuple[float, float]:
        """Arc where the full-Sommerfeld pressure is positive; p(0) = 0 bounds it."""
        ext = sorted(self.extrema(eps, wr, wt))
        if len(ext) < 2:
            # p is monotone-free: no second zero; p >= 0 or p <= 0 everywhere.
            if self.pressure_at(bearing, eps, wr, wt, math.pi) > 0.0:
                return 0.0, TWO_PI
            return 0.0, 0.0
        lo, hi = ext
        # The arc (lo, hi) does not contain 0; p is monotone there and its zero is the second root.
        p_lo = self.pressure_at(bearing, eps, wr, wt, lo)
        p_hi = self.pressure_at(bearing, eps, wr, wt, hi)
        if p_lo * p_hi > 0.0:
            return (0.0, TWO_PI) if p_lo > 0.0 else (0.0, 0.0)
        root = self.zero(bearing, eps, wr, wt, lo, hi, p_lo, p_hi)
        if p_lo > 0.0:  # positive from 0 up to the root
            return 0.0, root
        return root, TWO_PI

    def zero(self, bearing: JournalBearing, eps: float, wr: float, wt: float,
             lo: float, hi: float, p_lo: float, p_hi: float) -> float:
        """Zero of the monotone pressure on (lo, hi), p(lo) = p_lo and p(hi) = p_hi of opposite
        signs, by Newton's method safeguarded by bisection. It stops where the pressure is below
        1e-14 of its extremes: near a double root (the zero close to an extremum) Newton is only
        linear, and the film force no longer depends on where exactly the vanishing pressure ends."""
        kconst = self.constant(bearing)
        kappa = 3.0 * eps / (2.0 + eps * eps)
        negligible = 1e-14 * max(abs(p_lo), abs(p_hi))
        a, b, fa = lo, hi, p_lo
        x = 0.5 * (a + b)
        for _ in range(60):
            fx = self.pressure_at(bearing, eps, wr, wt, x)
            if abs(fx) <= negligible:
                return x
            if (fx > 0.0) == (fa > 0.0):
                a, fa = x, fx
            else:
                b = x
            # Newton step from x with dp/dphi known in closed form, kept inside (a, b)
            d = 1.0 + eps * math.cos(x)
            dp = kconst * (wr * math.sin(x) - wt * math.cos(x) - kappa * wt) / d ** 3
            nx = x - fx / dp if dp != 0.0 else 0.5 * (a + b)
            if not (a < nx < b):
                nx = 0.5 * (a + b)
            if abs(nx - x) < 1e-13:
                return nx
            x = nx
        return x

    # ------------------------------------------------------------------ film values
    def force_matrix(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> ForceMatrix:
        a, b = self.region(bearing, eps, wr, wt)
        one, cos1, cos2, sin1, sincos, sin2 = film_integrals(eps, a, b)
        # integrate by parts, F_r = R L ([p sin] - int p' sin), F_t = R L ([-p cos] + int p' cos)
        kk = self.constant(bearing)
        kappa = 3.0 * eps / (2.0 + eps * eps)
        rl = bearing.radius * bearing.length

        def boundary(phi):
            if phi == 0.0:
                return 0.0, 0.0
            o, c1, _, s1, _, _ = integrals_from_zero(eps, phi)
            return kk * s1, -kk * (c1 + kappa * o)  # dp/dW_r, dp/dW_t at phi

        pa_r, pa_t = boundary(a)
        pb_r, pb_t = boundary(b)
        sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
        # p' = kk (W_r sin - W_t cos - kappa W_t) / D^3
        brr = rl * ((pb_r * sb - pa_r * sa) - kk * sin2)
        brt = rl * ((pb_t * sb - pa_t * sa) - kk * (-sincos - kappa * sin1))
        btr = rl * (-(pb_r * cb - pa_r * ca) + kk * sincos)
        btt = rl * (-(pb_t * cb - pa_t * ca) + kk * (-cos2 - kappa * cos1))
        return (brr, brt, btr, btt)

    def force_matrix_slope(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> ForceMatrix:
        """dB/d(eps) of `force_matrix` at fixed region ends: those carry zero pressure ("dynamic":
        0, 2 pi and the root) or are fixed, so their motion adds nothing."""
        a, b = self.region(bearing, eps, wr, wt)
        _, cos1, cos2, sin1, sincos, _ = film_integrals(eps, a, b)
        _, d_cos1, d_cos2, d_sin1, d_sincos, d_sin2 = integral_slopes(eps, a, b)
        kk = self.constant(bearing)
        kappa = 3.0 * eps / (2.0 + eps * eps)
        d_kappa = (6.0 - 3.0 * eps * eps) / (2.0 + eps * eps) ** 2
        rl = bearing.radius * bearing.length

        def boundary_slope(phi):
            if phi == 0.0:
                return 0.0, 0.0
            o, _, _, _, _, _ = integrals_from_zero(eps, phi)
            do, dc1, _, ds1, _, _ = slopes_from_zero(eps, phi)
            return kk * ds1, -kk * (dc1 + d_kappa * o + kappa * do)

        pa_r, pa_t = boundary_slope(a)
        pb_r, pb_t = boundary_slope(b)
        sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
        brr = rl * ((pb_r * sb - pa_r * sa) - kk * d_sin2)
        brt = rl * ((pb_t * sb - pa_t * sa) - kk * (-d_sincos - d_kappa * sin1 - kappa * d_sin1))
        btr = rl * (-(pb_r * cb - pa_r * ca) + kk * d_sincos)
        btt = rl * (-(pb_t * cb - pa_t * ca) + kk * (-d_cos2 - d_kappa * cos1 - kappa * d_cos1))
        return (brr, brt, btr, btt)

    def p_max(self, bearing: JournalBearing, eps: float, wr: float, wt: float) -> tuple[float, float]:
        a, b = self.region(bearing, eps, wr, wt)
        if b - a <= 0.0:
            return 0.0, 0.0
        cands = [a, b] + [f for f in self.extrema(eps, wr, wt) if (f - a) % TWO_PI <= (b - a)]
        vals = [self.pressure_at(bearing, eps, wr, wt, f) if f not in (0.0,) else 0.0 for f in cands]
        i = int(np.argmax(vals))
        return max(vals[i], 0.0), cands[i] % TWO_PI

    def pressure(self, bearing: JournalBearing, eps: float, wr: float, wt: float,
                 n_circ: int, n_axial: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        phi = np.linspace(0.0, TWO_PI, n_circ)
        z = np.linspace(-0.5 * bearing.length, 0.5 * bearing.length, n_axial)
        a, b = self.region(bearing, eps, wr, wt)
        mid = np.array([self.pressure_at(bearing, eps, wr, wt, float(f)) for f in phi.ravel()]).reshape(phi.shape)
        mid = on_region(mid, phi, a, b, bearing.region)
        shape = np.ones_like(z)   # uniform along the bearing
        return phi, z, shape[:, None] * mid[None, :]
