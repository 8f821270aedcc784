"""Superheated-vapour properties of R134a, R600a (isobutane) and R290 (propane), read from tables.

A table holds the vapour between the dew line and the isotherm T_MAX for densities rho_min..rho_max,
computed once by CoolProp (HEOS: the fluid's reference equation of state and transport models) and
evaluated without it. Its coordinates are

    xi = ln rho,    x = (u - u_g(rho)) / (u_top(rho) - u_g(rho)),

rho the density (kg/m^3), u the specific internal energy (J/kg), u_g(rho) that of the saturated
vapour of density rho (x = 0 is the dew line) and u_top(rho) = u(rho, T_MAX) (x = 1). On a uniform
grid xi_k = ln rho_min + k dxi (k < n_rho), x_j = j / (n_x - 1) (j < n_x) each node holds ln p, T,
s, c, ln mu, ln lambda (QUANTITIES), and each xi node u_g and u_top; both axes are padded by one
node before and two after by cubic extrapolation, so a 4 x 4 stencil always reads inside the arrays.

`state(rho, u)` reads u_g, u_top (and their xi-derivatives) by 1-D Catmull-Rom in xi, forms x, then
reads the six quantities by bicubic Catmull-Rom convolution in (xi, x) (C1, error O(dxi^3 + dx^3));
the derivatives are those of the interpolant, taken to (rho, u) by the chain rule; h = u + p / rho
exactly. Nothing is extrapolated: a state below the dew line (x < -1e-9: two-phase), above T_MAX
(x > 1 + 1e-9) or of a density outside [rho_min, rho_max] raises PropertyRangeError. The inverses
from_pT, from_ps, from_ph find (rho, u) by Newton's method on the interpolant (relative residual
below 1e-12), dew_temperature(p) by Newton along the table's dew line (x = 0): they agree with
`state` to rounding, and its errors are theirs.

Tables are found beside this module (refrigerant_tables/, where a build puts them), else in the user
cache (compressor.cache), else built now by CoolProp and written to the first of the two that is
writable; a file's name carries a hash of this module's source and CoolProp's version, so a stale
table is never read (beside this module, where an FMU carries its build's tables, and anywhere
without CoolProp, one made from this source by any CoolProp is), and a damaged one is built again
and replaced.

Units SI: Pa, K, kg/m^3, J/kg, J/(kg K), m/s, Pa s, W/(m K).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import hashlib
import math
from pathlib import Path
from typing import NamedTuple
import zipfile
import zlib

import numpy as np

from .cache import save_npz, user_cache
from .errors import CompressorError, InputError, ParameterError
from .interpolation import catmull_rom

FLUIDS = {"R134a": "R134a", "R600a": "IsoButane", "R290": "Propane"}   # name: CoolProp's fluid name
T_MAX = 473.15   # K (200 C): the hottest discharge gas; the table's x = 1
# (p_low, p_high) per fluid, Pa. rho_min = rho(p_low, T_MAX): every vapour from p_low up is denser, at
# any temperature; p_low = 0.09 bar, 10 % below 0.1 bar, the dew pressure at -67 C (R134a), -59 C
# (R600a), -84 C (R290), which no freezer's pull-down suction goes under. rho_max = rho_g(p_high),
# the saturated vapour at p_high: every superheated vapour up to p_high is thinner; p_high about
# 0.75 p_c, well above the discharge at 55 C condensing (below), for the overshoots of a start or a
# blocked condenser fan, and far enough from the critical point for smooth tables.
DOMAINS = {
    "R134a": (0.09e5, 30e5),   # p_c = 40.6 bar: p_high = 0.74 p_c (dew 86 C; condensing 55 C is 14.9 bar)
    "R600a": (0.09e5, 27e5),   # p_c = 36.3 bar: p_high = 0.74 p_c (dew 117 C; condensing 55 C is 7.7 bar)
    "R290": (0.09e5, 32e5),    # p_c = 42.5 bar: p_high = 0.75 p_c (dew 81 C; condensing 55 C is 19 bar)
}
# nodes (n_rho in xi, n_x in x) per fluid, 250 kB each: p within 2.3e-5 of CoolProp (the worst: the
# first x interval at rho_min, where the dew line is coldest and ln p bends most in x; n_x sets it),
# T 4e-6, h 2e-6, s 5e-6, c 3e-5 (n_rho sets it), mu 2.5e-5, lambda 1.6e-4 (tests/test_refrigerants.py)
GRIDS = {"R134a": (80, 60), "R600a": (80, 60), "R290": (80, 60)}
QUANTITIES = ("ln_p", "T", "s", "c", "ln_mu", "ln_conductivity")
PAD = 3           # padding nodes per axis: 1 before, 2 after
X_TOL = 1e-9      # rounding allowed beyond x = 0 and x = 1
XI_TOL = 1e-12    # rounding allowed beyond the density ends, in xi = ln rho
NEWTON_TOL = 1e-12    # relative residual of the inverses
NEWTON_ITERATIONS = 60
UNITS = {"T": "K", "s": "J/(kg K)", "h": "J/kg"}   # of the second input of an inverse


class PropertyRangeError(InputError):
    """A state outside a refrigerant table's domain (two-phase, above T_MAX, or a density outside the
    table); `fluid` names the fluid and `limit` the bound passed ("dew line", "T_MAX", "rho_min",
    "rho_max")."""

    def __init__(self, fluid: str, limit: str, message: str) -> None:
        self.fluid = fluid
        self.limit = limit
        super().__init__(f"{fluid}: {message}")


class GasState(NamedTuple):
    """The vapour's properties at (rho, u), SI, and the partial derivatives of p, T, h in rho (at
    constant u) and in u (at constant rho)."""

    p: float              # pressure (Pa)
    T: float              # temperature (K)
    h: float              # specific enthalpy u + p / rho (J/kg)
    s: float              # specific entropy (J/(kg K))
    c: float              # speed of sound (m/s)
    mu: float             # dynamic viscosity (Pa s)
    conductivity: float   # thermal conductivity (W/(m K))
    dp_drho: float        # (Pa m^3/kg)
    dp_du: float          # (Pa kg/J)
    dT_drho: float        # (K m^3/kg)
    dT_du: float          # (K kg/J)
    dh_drho: float        # (J m^3/kg^2)
    dh_du: float          # (1)


def _pad(core: np.ndarray, axis: int) -> np.ndarray:
    """`core` with one node before and two after along `axis`, by cubic extrapolation."""
    core = np.moveaxis(core, axis, 0)
    n = core.shape[0]
    padded = np.empty((n + PAD,) + core.shape[1:])
    padded[1:n + 1] = core
    padded[0] = 3.0 * padded[1] - 3.0 * padded[2] + padded[3]
    padded[n + 1] = 3.0 * padded[n] - 3.0 * padded[n - 1] + padded[n - 2]
    padded[n + 2] = 3.0 * padded[n + 1] - 3.0 * padded[n] + padded[n - 1]
    return np.moveaxis(padded, 0, axis)


@dataclass(frozen=True, eq=False)
class RefrigerantTable:
    """One fluid's table: `values[k + 1, j + 1, q]` at xi = ln(rho_min) + k dxi, x = j / (n_x - 1)
    (q in QUANTITIES), `u_g[k + 1]`, `u_top[k + 1]` (J/kg) at the same xi, padded by one node before
    and two after on each axis; rho_min (kg/m^3), dxi (1), gas_constant R / M (J/(kg K))."""

    name: str
    rho_min: float
    dxi: float
    n_rho: int
    n_x: int
    gas_constant: float
    values: np.ndarray
    u_g: np.ndarray
    u_top: np.ndarray
    coolprop_version: str
    _plain: tuple = field(init=False, repr=False)   # the arrays as Python floats: what `state` reads

    def __post_init__(self) -> None:
        for key in ("values", "u_g", "u_top"):
            object.__setattr__(self, key, np.ascontiguousarray(getattr(self, key), dtype=np.float64))
        rows = [[tuple(node) for node in row] for row in self.values.tolist()]   # rows[k][j][q]
        object.__setattr__(self, "_plain", (rows, self.u_g.tolist(), self.u_top.tolist(), math.log(self.rho_min)))

    @property
    def xi_min(self) -> float:
        """ln rho_min, the first xi node."""
        return self._plain[3]

    @property
    def rho_max(self) -> float:
        """The highest density (kg/m^3): the saturated vapour's at the domain's highest pressure."""
        return math.exp(self.xi_min + (self.n_rho - 1) * self.dxi)

    @property
    def nbytes(self) -> int:
        return self.values.nbytes + self.u_g.nbytes + self.u_top.nbytes

    @property
    def dew_pressure_range(self) -> tuple[float, float]:
        """(lowest, highest) pressure of the table's dew line (Pa), at rho_min and rho_max."""
        return math.exp(self.values[1, 1, 0]), math.exp(self.values[self.n_rho, 1, 0])

    # --- evaluation -------------------------------------------------------------------------------

    def _edges(self, rho: float) -> tuple[float, float, float, float, float, int, float]:
        """(xi, u_g, du_g/dxi, u_top, du_top/dxi, k, t) at rho (kg/m^3): step 1 of `state`, the edges
        by 1-D Catmull-Rom (J/kg), k the interval (nodes k .. k + 1, padded k + 1 .. k + 2) and t in
        [0, 1] along it; PropertyRangeError outside [rho_min, rho_max]."""
        if not rho > 0.0 or not math.isfinite(rho):
            raise PropertyRangeError(self.name, "rho_min", f"the density rho = {rho:.4g} kg/m^3 is not a "
                                     "positive number")
        xi = math.log(rho)
        s = (xi - self._plain[3]) / self.dxi
        if s < -XI_TOL / self.dxi:
            raise PropertyRangeError(self.name, "rho_min", f"the density rho = {rho:.4g} kg/m^3 lies below the "
                                     f"table's rho_min = {self.rho_min:.4g} kg/m^3 (a vapour thinner than the "
                                     "domain's lowest pressure)")
        if s > self.n_rho - 1 + XI_TOL / self.dxi:
            raise PropertyRangeError(self.name, "rho_max", f"the density rho = {rho:.4g} kg/m^3 lies above the "
                                     f"table's rho_max = {self.rho_max:.4g} kg/m^3 (the saturated vapour at "
                                     "the domain's highest pressure)")
        k = min(max(int(s), 0), self.n_rho - 2)
        t = s - k
        w0, w1, w2, w3, d0, d1, d2, d3 = catmull_rom(t)
        _, ug, ut, _ = self._plain
        u_g = w0 * ug[k] + w1 * ug[k + 1] + w2 * ug[k + 2] + w3 * ug[k + 3]
        du_g = (d0 * ug[k] + d1 * ug[k + 1] + d2 * ug[k + 2] + d3 * ug[k + 3]) / self.dxi
        u_top = w0 * ut[k] + w1 * ut[k + 1] + w2 * ut[k + 2] + w3 * ut[k + 3]
        du_top = (d0 * ut[k] + d1 * ut[k + 1] + d2 * ut[k + 2] + d3 * ut[k + 3]) / self.dxi
        return xi, u_g, du_g, u_top, du_top, k, t

    def superheat(self, rho: float, u: float) -> float:
        """The normalised superheat x at (rho (kg/m^3), u (J/kg)): 0 on the dew line, 1 at T_MAX."""
        _, u_g, _, u_top, _, _, _ = self._edges(rho)
        return (u - u_g) / (u_top - u_g)

    def saturated_vapour_energy(self, rho: float) -> float:
        """u_g (J/kg): the internal energy of the saturated vapour of density rho (kg/m^3)."""
        return self._edges(rho)[1]

    def internal_energy(self, rho: float, x: float) -> float:
        """u (J/kg) at density rho (kg/m^3) and normalised superheat x: u_g + x (u_top - u_g)."""
        _, u_g, _, u_top, _, _, _ = self._edges(rho)
        return u_g + x * (u_top - u_g)

    def state(self, rho: float, u: float) -> GasState:
        """The vapour at density rho (kg/m^3) and specific internal energy u (J/kg): p, T, h, s, c, mu,
        conductivity and the derivatives of p, T, h; PropertyRangeError outside the table.

        The hot path, in plain floats, step by step as the C kernel is to do it: (1) the edges u_g,
        u_top and their xi-derivatives at xi = ln rho (`_edges`); (2) x and its derivatives in u and
        xi; (3) the 4 x 4 bicubic stencil of the six quantities, value and derivatives in xi and x,
        then the chain rule to (rho, u)."""
        xi, u_g, du_g, u_top, du_top, k, t = self._edges(rho)      # (1)
        span = u_top - u_g
        x = (u - u_g) / span
        if not x >= -X_TOL:
            if math.isnan(x):
                raise InputError(f"{self.name}: the state rho = {rho!r} kg/m^3, u = {u!r} J/kg is not finite")
            raise PropertyRangeError(
                self.name, "dew line", f"the state rho = {rho:.4g} kg/m^3, u = {u:.6g} J/kg lies below the dew "
                f"line (u_g = {u_g:.6g} J/kg): the gas would condense (two-phase), outside the "
                "superheated-vapour table")
        if not x <= 1.0 + X_TOL:
            raise PropertyRangeError(
                self.name, "T_MAX", f"the state rho = {rho:.4g} kg/m^3, u = {u:.6g} J/kg lies above the table's "
                f"T_MAX = {T_MAX} K (u_top = {u_top:.6g} J/kg)")
        dx_du = 1.0 / span                                             # (2)
        dx_dxi = -(du_g + x * (du_top - du_g)) / span
        # (3) bicubic Catmull-Rom: rows a = 0..3 of the stencil (xi nodes k - 1 .. k + 2, padded k .. k + 3),
        # columns (x nodes j - 1 .. j + 2, padded j .. j + 3), along x first
        w0, w1, w2, w3, d0, d1, d2, d3 = catmull_rom(t)
        sx = x * (self.n_x - 1)
        j = min(max(int(sx), 0), self.n_x - 2)
        v0, v1, v2, v3, e0, e1, e2, e3 = catmull_rom(sx - j)
        rows = self._plain[0]
        value = [0.0] * 6
        d_xi = [0.0] * 6
        d_x = [0.0] * 6
        for a, wa, da in ((0, w0, d0), (1, w1, d1), (2, w2, d2), (3, w3, d3)):
            row = rows[k + a]
            n0, n1, n2, n3 = row[j], row[j + 1], row[j + 2], row[j + 3]
            for q in range(6):
                along = v0 * n0[q] + v1 * n1[q] + v2 * n2[q] + v3 * n3[q]
                value[q] += wa * along
                d_xi[q] += da * along
                d_x[q] += wa * (e0 * n0[q] + e1 * n1[q] + e2 * n2[q] + e3 * n3[q])
        scale_xi = 1.0 / self.dxi
        scale_x = float(self.n_x - 1)
        # chain rule: dq/drho|u = (dq/dxi + dq/dx dx/dxi) / rho, dq/du|rho = dq/dx dx/du
        dlnp_x = d_x[0] * scale_x
        dlnp_drho = (d_xi[0] * scale_xi + dlnp_x * dx_dxi) / rho
        dT_x = d_x[1] * scale_x
        dT_drho = (d_xi[1] * scale_xi + dT_x * dx_dxi) / rho
        p = math.exp(value[0])
        dp_drho = p * dlnp_drho
        dp_du = p * dlnp_x * dx_du
        return GasState(p=p, T=value[1], h=u + p / rho, s=value[2], c=value[3], mu=math.exp(value[4]),
                        conductivity=math.exp(value[5]), dp_drho=dp_drho, dp_du=dp_du, dT_drho=dT_drho,
                        dT_du=dT_x * dx_du, dh_drho=(dp_drho - p / rho) / rho, dh_du=1.0 + dp_du / rho)

    # --- inverses ---------------------------------------------------------------------------------

    def _dew(self, p: float) -> tuple[float, GasState]:
        """(rho, state) of the table's saturated vapour at pressure p (Pa): Newton along x = 0, kept
        inside a bisection bracket; PropertyRangeError outside the dew line's pressure range."""
        low, high = self.dew_pressure_range
        if not low * (1.0 - 1e-12) <= p <= high * (1.0 + 1e-12):
            raise PropertyRangeError(self.name, "rho_min" if not p > low else "rho_max",
                                     f"p = {p:.4g} Pa is outside the pressure range [{low:.4g}, {high:.4g}] Pa "
                                     "of the table's dew line")
        target = math.log(p)
        a, b = self.xi_min, self.xi_min + (self.n_rho - 1) * self.dxi
        xi = a + (b - a) * (target - math.log(low)) / (math.log(high) - math.log(low))
        for _ in range(NEWTON_ITERATIONS):
            rho = math.exp(xi)
            _, u_g, du_g, _, _, _, _ = self._edges(rho)
            gas = self.state(rho, u_g)
            residual = math.log(gas.p) - target
            if abs(residual) < NEWTON_TOL:
                return rho, gas
            if residual > 0.0:
                b = xi
            else:
                a = xi
            slope = rho * (gas.dp_drho + gas.dp_du * du_g / rho) / gas.p   # d ln p / d xi along x = 0
            step = xi - residual / slope if slope > 0.0 else 0.5 * (a + b)
            xi = step if a < step < b else 0.5 * (a + b)
        raise PropertyRangeError(self.name, "dew line", f"the dew point at p = {p:.4g} Pa was not found")

    def dew_temperature(self, p: float) -> float:
        """The table's dew temperature (K) at pressure p (Pa), between the dew line's pressures at
        rho_min and rho_max."""
        return self._dew(p)[1].T

    def _scale(self, given: str, value: float) -> float:
        """The scale of a residual in T (K), s (J/(kg K)) or h (J/kg): |value|, kept away from zero."""
        floor = {"T": 1.0, "s": self.gas_constant, "h": 1e3 * self.gas_constant}[given]
        return max(abs(value), floor)

    def _newton(self, given: str, p: float, second: float, rho: float, u: float) -> tuple[float, float]:
        """(rho, u) where the state has pressure p and T, s or h (`given`) equal to `second`: Newton on
        (ln rho, u), its iterates kept inside the table (x in [0, 1], rho in [rho_min, rho_max], steps
        of at most 1 in ln rho and 0.5 in x); PropertyRangeError where it ends on a bound, unsolved.
        The Jacobian is that of `state`; for s the exact fluid's, ds = (du - p / rho^2 drho) / T,
        which differs from the table's by its interpolation error only (convergence stays fast)."""
        scale = self._scale(given, second)
        xi_lo, xi_hi = self.xi_min, self.xi_min + (self.n_rho - 1) * self.dxi
        bounds = []
        for _ in range(NEWTON_ITERATIONS):
            gas = self.state(rho, u)
            if given == "T":
                value, d_rho, d_u = gas.T, gas.dT_drho, gas.dT_du
            elif given == "h":
                value, d_rho, d_u = gas.h, gas.dh_drho, gas.dh_du
            else:
                value, d_rho, d_u = gas.s, -gas.p / (rho * rho * gas.T), 1.0 / gas.T
            f1, f2 = gas.p / p - 1.0, (value - second) / scale
            if abs(f1) < NEWTON_TOL and abs(f2) < NEWTON_TOL:
                return rho, u
            a11, a12 = rho * gas.dp_drho / p, gas.dp_du / p       # Jacobian in (xi = ln rho, u)
            a21, a22 = rho * d_rho / scale, d_u / scale
            det = a11 * a22 - a12 * a21
            step_xi = max(-1.0, min(1.0, (f1 * a22 - f2 * a12) / det))
            step_u = (a11 * f2 - a21 * f1) / det
            _, u_g, _, u_top, _, _, _ = self._edges(rho)
            x_old = (u - u_g) / (u_top - u_g)
            xi = math.log(rho) - step_xi
            bounds = []
            if xi <= xi_lo:
                xi = xi_lo
                bounds.append("rho_min")
            elif xi >= xi_hi:
                xi = xi_hi
                bounds.append("rho_max")
            rho = math.exp(xi)
            _, u_g, _, u_top, _, _, _ = self._edges(rho)
            x = min(max((u - step_u - u_g) / (u_top - u_g), x_old - 0.5), x_old + 0.5)
            if x <= -0.5 * X_TOL:          # half the rounding `state` allows: its x is then inside
                x = -0.5 * X_TOL
                bounds.append("dew line")
            elif x >= 1.0 + 0.5 * X_TOL:
                x = 1.0 + 0.5 * X_TOL
                bounds.append("T_MAX")
            u = u_g + x * (u_top - u_g)
        raise self._outside(given, p, second, bounds)

    def _outside(self, given: str, p: float, second: float, bounds: list[str]) -> PropertyRangeError:
        """The error of a pair whose solution lies beyond `bounds` (the density's first, then x's; none:
        not found)."""
        pair = f"p = {p:.6g} Pa, {given} = {second:.6g} {UNITS[given]}"
        where = {"dew line": "below the dew line: not superheated vapour (two-phase)",
                 "T_MAX": f"above the table's T_MAX = {T_MAX} K",
                 "rho_min": f"below the table's density rho_min = {self.rho_min:.4g} kg/m^3",
                 "rho_max": f"above the table's density rho_max = {self.rho_max:.4g} kg/m^3 (the saturated "
                            "vapour at the domain's highest pressure)"}
        if not bounds:
            return PropertyRangeError(self.name, "unsolved", f"{pair} was not found in the table")
        return PropertyRangeError(self.name, bounds[0], f"{pair} lies " + ", or ".join(where[b] for b in bounds))

    def _solve(self, given: str, p: float, second: float) -> tuple[float, float]:
        """(rho, u) at (p, T / s / h): checked against T_MAX and the dew line where the table holds the
        dew point at p, guessed by the ideal gas, solved by `_newton`."""
        if not (p > 0.0 and math.isfinite(p) and math.isfinite(second)):
            raise InputError(f"{self.name}: p = {p!r} Pa and {given} = {second!r} {UNITS[given]} must be "
                             "finite, p > 0")
        pair = f"p = {p:.6g} Pa, {given} = {second:.6g} {UNITS[given]}"
        if given == "T" and second > T_MAX * (1.0 + X_TOL):
            raise PropertyRangeError(self.name, "T_MAX", f"{pair} lies above the table's T_MAX = {T_MAX} K")
        low, high = self.dew_pressure_range
        if p < low * (1.0 - NEWTON_TOL):
            raise PropertyRangeError(self.name, "rho_min", f"{pair}: p is below the table's lowest dew pressure "
                                     f"{low:.4g} Pa, where the vapour is thinner than rho_min = "
                                     f"{self.rho_min:.4g} kg/m^3")
        if p <= high:   # the dew point is in the table: below it the state is wet
            rho_g, dew = self._dew(min(max(p, low), high))
            dew_value = getattr(dew, given)
            if second < dew_value - NEWTON_TOL * self._scale(given, dew_value):
                what = {"T": "dew point", "s": "saturated vapour's entropy", "h": "saturated vapour's enthalpy"}
                at = "" if given == "T" else f" (dew point {dew.T:.5g} K)"
                raise PropertyRangeError(self.name, "dew line", f"{pair} is below its {what[given]} "
                                         f"{dew_value:.6g} {UNITS[given]}{at}: not superheated vapour (two-phase)")
            t_low = dew.T
        else:
            t_low = self.state(self.rho_max, self._edges(self.rho_max)[1]).T
        # the guess: the ideal gas at (p, T), T given or halfway between the dew point and T_MAX, and
        # x linear in T between the dew line and T_MAX
        t_guess = second if given == "T" else 0.5 * (t_low + T_MAX)
        rho = min(max(p / (self.gas_constant * t_guess), self.rho_min), self.rho_max)
        _, u_g, _, u_top, _, _, _ = self._edges(rho)
        t_g = self.state(rho, u_g).T
        x = min(max((t_guess - t_g) / (T_MAX - t_g), 0.0), 1.0)
        return self._newton(given, p, second, rho, u_g + x * (u_top - u_g))

    def from_pT(self, p: float, T: float) -> tuple[float, float]:
        """(rho (kg/m^3), u (J/kg)) of the vapour at pressure p (Pa) and temperature T (K)."""
        return self._solve("T", p, T)

    def from_ps(self, p: float, s: float) -> tuple[float, float]:
        """(rho (kg/m^3), u (J/kg)) of the vapour at pressure p (Pa) and specific entropy s (J/(kg K))."""
        return self._solve("s", p, s)

    def from_ph(self, p: float, h: float) -> tuple[float, float]:
        """(rho (kg/m^3), u (J/kg)) of the vapour at pressure p (Pa) and specific enthalpy h (J/kg)."""
        return self._solve("h", p, h)


# --- building ------------------------------------------------------------------------------------

def _coolprop(name: str):
    """The CoolProp module, or a CompressorError saying it is needed to build the table of `name`."""
    try:
        import CoolProp
    except ImportError as exc:
        raise CompressorError(f"building the table of {name} needs CoolProp: pip install CoolProp "
                              "(the FMU build makes the tables, which an FMU carries)") from exc
    return CoolProp


def _node_values(cp, gas, rho: float, u_g: float, u_top: float, t_g: float, xs: np.ndarray) -> np.ndarray:
    """QUANTITIES at density rho for each x in xs: (len(xs), 6). T by Newton on CoolProp's u(rho, T)
    (the phase imposed as gas: no phase search, a node on the dew line is the vapour's)."""
    out = np.empty((len(xs), len(QUANTITIES)))
    temperature = t_g
    for j, x in enumerate(xs):
        target = u_g + x * (u_top - u_g)
        temperature = t_g + x * (T_MAX - t_g)
        for _ in range(20 if 0.0 < x < 1.0 else 0):   # x = 0, 1: t_g, T_MAX, where u_g, u_top were taken
            gas.update(cp.DmassT_INPUTS, rho, temperature)
            step = (gas.umass() - target) / gas.cvmass()
            temperature -= step
            if abs(step) <= 1e-13 * temperature:
                break
        gas.update(cp.DmassT_INPUTS, rho, temperature)
        out[j] = (math.log(gas.p()), gas.T(), gas.smass(), gas.speed_sound(), math.log(gas.viscosity()),
                  math.log(gas.conductivity()))
    return out


def build_table(name: str, n_rho: int | None = None, n_x: int | None = None) -> RefrigerantTable:
    """Compute the table of `name` (a key of FLUIDS) by CoolProp on n_rho x n_x nodes (default GRIDS)."""
    if name not in FLUIDS:
        raise ParameterError([f"refrigerant must be one of {sorted(FLUIDS)}, got {name!r}"], source="refrigerants")
    cp = _coolprop(name)
    n_rho = n_rho or GRIDS[name][0]
    n_x = n_x or GRIDS[name][1]
    p_low, p_high = DOMAINS[name]
    gas = cp.AbstractState("HEOS", FLUIDS[name])
    gas.update(cp.PT_INPUTS, p_low, T_MAX)
    xi_min = math.log(gas.rhomass())
    gas.update(cp.PQ_INPUTS, p_high, 1.0)
    xi_max = math.log(gas.rhomass())
    dxi = (xi_max - xi_min) / (n_rho - 1)
    gas_constant = gas.gas_constant() / gas.molar_mass()
    xs = np.arange(n_x) / (n_x - 1)
    core = np.empty((n_rho, n_x, len(QUANTITIES)))
    u_g, u_top = np.empty(n_rho), np.empty(n_rho)
    for k in range(n_rho):
        rho = math.exp(xi_min + k * dxi)
        gas.unspecify_phase()
        gas.update(cp.DmassQ_INPUTS, rho, 1.0)
        t_g = gas.T()
        gas.specify_phase(cp.iphase_gas)
        gas.update(cp.DmassT_INPUTS, rho, t_g)   # the same point, as single-phase vapour
        u_g[k] = gas.umass()
        gas.update(cp.DmassT_INPUTS, rho, T_MAX)
        u_top[k] = gas.umass()
        core[k] = _node_values(cp, gas, rho, u_g[k], u_top[k], t_g, xs)
    values = _pad(_pad(core, 1), 0)
    return RefrigerantTable(name, math.exp(xi_min), dxi, n_rho, n_x, gas_constant, values, _pad(u_g, 0),
                            _pad(u_top, 0), _installed_coolprop())


# --- the tables: memory, files, build ------------------------------------------------------------

def bundled() -> tuple[str, ...]:
    """The refrigerants a table is made for."""
    return tuple(FLUIDS)


# read at import: inside an FMU the package folder may be gone by the time a table is first asked for
SOURCE = Path(__file__).read_bytes()
PACKAGE_TABLES = Path(__file__).resolve().parent / "refrigerant_tables"   # where a build puts the tables


def cache_dir() -> Path:
    """The user cache's folder of the tables."""
    return user_cache() / "refrigerants"


def _digest(coolprop_version: str) -> str:
    return hashlib.sha256(SOURCE + b"\0CoolProp " + coolprop_version.encode()).hexdigest()[:12]


def _installed_coolprop() -> str | None:
    """CoolProp's version string where it is installed (None where not), from its package metadata
    (importing CoolProp only where that is missing)."""
    from importlib import metadata
    try:
        return metadata.version("CoolProp")
    except metadata.PackageNotFoundError:
        try:
            import CoolProp
        except ImportError:
            return None
        return str(CoolProp.__version__)


def file_name(name: str, coolprop_version: str) -> str:
    """A table's file name: fluid, grid and the hash of this module's source and CoolProp's version."""
    n_rho, n_x = GRIDS[name]
    return f"{name}-{n_rho}x{n_x}-{_digest(coolprop_version)}.npz"


def _read_cached(path: Path, name: str) -> RefrigerantTable | None:
    """The table of `name` at `path`, or None where the file does not load (truncated, damaged, not a
    zip) or holds no such table (another dtype, shape or grid, a value that is not finite, a name
    whose hash is not this source's with the CoolProp that made it): the caller builds it again."""
    n_rho, n_x = GRIDS[name]
    try:
        with np.load(path) as data:
            arrays = {key: np.ascontiguousarray(data[key]) for key in ("values", "u_g", "u_top")}
            rho_min, dxi, gas_constant = float(data["rho_min"]), float(data["dxi"]), float(data["gas_constant"])
            version = str(data["coolprop_version"])
    except (OSError, EOFError, KeyError, ValueError, TypeError, zipfile.BadZipFile, zlib.error):
        return None
    shapes = {"values": (n_rho + PAD, n_x + PAD, len(QUANTITIES)), "u_g": (n_rho + PAD,), "u_top": (n_rho + PAD,)}
    if (path.name != file_name(name, version)
            or any(a.dtype != np.float64 or a.shape != shapes[key] or not np.all(np.isfinite(a))
                   for key, a in arrays.items())
            or not all(math.isfinite(v) and v > 0.0 for v in (rho_min, dxi, gas_constant))):
        return None
    return RefrigerantTable(name, rho_min, dxi, n_rho, n_x, gas_constant, arrays["values"], arrays["u_g"],
                            arrays["u_top"], version)


def _write(table: RefrigerantTable, folder: Path) -> Path:
    """Write `table` into `folder` (created, with a .gitignore of everything in it); OSError where
    the folder is not writable."""
    folder.mkdir(parents=True, exist_ok=True)
    ignore = folder / ".gitignore"
    if not ignore.exists():
        ignore.write_text("# refrigerant tables: built, never committed\n*\n")
    return save(table, folder)


def save(table: RefrigerantTable, folder: Path) -> Path:
    """Write `table` into the existing `folder` under its `file_name` (written under a temporary name
    and renamed: parallel writers are safe) and return its path; OSError where it is not writable."""
    path = folder / file_name(table.name, table.coolprop_version)
    save_npz(path, values=table.values, u_g=table.u_g, u_top=table.u_top, rho_min=table.rho_min,
             dxi=table.dxi, gas_constant=table.gas_constant, coolprop_version=table.coolprop_version)
    return path


_LOADED: dict[str, RefrigerantTable] = {}


def table(name: str) -> RefrigerantTable:
    """The table of refrigerant `name` (a key of FLUIDS): from memory, else from a file beside this
    module or in the user cache, else built by CoolProp now and written to the first of the two
    that is writable (an unwritable cache only costs the build next time). Beside this module (where
    a build puts the tables an FMU carries), a table of any CoolProp version made from this source is
    read, this CoolProp's first; in the user cache, with CoolProp installed, only one of its version,
    and without it, one of any version made from this source."""
    if name in _LOADED:
        return _LOADED[name]
    if name not in FLUIDS:
        raise ParameterError([f"refrigerant must be one of {sorted(FLUIDS)}, got {name!r}"], source="refrigerants")
    version = _installed_coolprop()
    n_rho, n_x = GRIDS[name]
    found = None
    for folder in (PACKAGE_TABLES, cache_dir()):
        # beside this module (an FMU's, carried from its build), a table of this source by any CoolProp:
        # the host's CoolProp, if it has one, neither rebuilds nor replaces it
        if version is not None and folder != PACKAGE_TABLES:
            candidates = [folder / file_name(name, version)]
        else:
            candidates = sorted(folder.glob(f"{name}-{n_rho}x{n_x}-*.npz")) if folder.is_dir() else []
            if version is not None:   # this CoolProp's own first, where it is there
                candidates.sort(key=lambda path: path.name != file_name(name, version))
        for path in candidates:
            found = _read_cached(path, name) if path.is_file() else None
            if found is not None:
                break
        if found is not None:
            break
    if found is None:
        if version is None:
            raise CompressorError(f"no table of {name} is cached, and building it needs CoolProp: "
                                  "pip install CoolProp (the FMU build makes the tables, which an FMU carries)")
        found = build_table(name)
        for folder in (PACKAGE_TABLES, cache_dir()):
            try:
                _write(found, folder)
                break
            except OSError:
                continue
    _LOADED[name] = found
    return found
