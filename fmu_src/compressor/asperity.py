"""Asperity contact of the rough journal and bearing surfaces (Greenwood & Tripp 1970).

Where the film is thin the surface roughness carries load on its asperities. Two rough surfaces
of combined rms roughness sigma (m) whose mean planes are a distance h apart press on each other
with the nominal contact pressure, and touch over the real area fraction

    p_c = K E' F_5/2(h / sigma),   K = (16 sqrt(2) / 15) pi (eta beta sigma)^2 sqrt(sigma / beta),
    A_r / A = pi^2 (eta beta sigma)^2 F_2(h / sigma),

with eta the asperity density (1/m^2), beta the asperity radius (m), E' the composite modulus of
Hertz's contact (1/E' = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2) and F_n the Greenwood-Williamson
integral of Gaussian asperity heights,

    F_n(t) = (1 / sqrt(2 pi)) integral_t^inf (s - t)^n exp(-s^2 / 2) ds,   dF_n/dt = -n F_{n-1}.

F_2 is closed-form, F_2 = (1 + t^2) Q(t) - t phi(t) (phi, Q the normal density and upper tail);
F_5/2 is read from a table of the exact integral (`TABLE`, computed
by quadrature on first use): ln F_5/2 and its slope -5/2 F_3/2 / F_5/2 on a uniform grid of t,
interpolated by cubic Hermite polynomials (relative error < 1e-8, tests). h may be negative: the
mean planes interpenetrate as the asperities flatten. Beyond h / sigma = T_HIGH the pressure is
below 1e-10 of its value at h = 0 and is taken as zero: the model's pressure is
K E' (F_5/2(h / sigma) - F_5/2(T_HIGH)), continuous there with its slope, so that contact sets in
smoothly (the shift is 5e-11 of the pressure at h = 0); below T_LOW the model has no table and
counts the surfaces as seized.

On the journal the film thickness is h = c (1 - eps cos psi), psi the angle from the minimum
film, uniform along the (aligned) bearing: the contact force points from the minimum film to
the journal centre, of magnitude W = 2 R L integral_0^psi_max p_c(h(psi)) cos psi dpsi, with
psi_max where h / sigma reaches T_HIGH; the integral is Gauss-Legendre over [0, psi_max].

Friction of the boundary films on the asperities, against the sliding of the journal surface:
the integral of mu_b p_c + tau_0 A_r / A over the contact area, T_c = R (mu_b N + tau_0 A_r) s(omega)
with the normal load N = 2 R L integral_0^psi_max p_c dpsi (not the resultant W: a pressure off the
line of centres rubs as hard as one on it; N is 0.4 % above W in table1's boundary regime, 2-3 %
at sigma = 1.5 um, where the arc is wider), the boundary friction coefficient mu_b and shear
strength tau_0 (Pa), regularised at standstill by s = omega / sqrt(omega^2 + omega_s^2),
omega_s = v_s / R: below the sliding speed v_s the friction falls to zero with the speed (a
journal at rest under a torque below breakaway creeps at ~ v_s / R times torque / breakaway).
Left out: the tangential resultant mu_b W of that friction on the journal centre, as the film's
shear resultant is (bearings.py).

Seizure: a nominal contact pressure beyond the hardness of the softer surface (or a film below
the table) is where the model stops (`SeizureError`).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import functools
import math
from typing import TYPE_CHECKING

import numpy as np

from .errors import SeizureError

if TYPE_CHECKING:
    from .parameters import Parameters

T_LOW = -8.0      # lowest tabulated h / sigma: p_c there is ~180 K E', far beyond any hardness
T_HIGH = 6.0      # F_5/2(6) / F_5/2(0) = 5e-11: no contact beyond
T_STEP = 0.02     # table spacing of t = h / sigma
HIGH_NODE = round((T_HIGH - T_LOW) / T_STEP)   # the table's node at T_HIGH
SQRT_2PI = math.sqrt(2.0 * math.pi)
PRESSURE_FACTOR = 16.0 * math.sqrt(2.0) / 15.0 * math.pi   # K / ((eta beta sigma)^2 sqrt(sigma / beta))
AREA_FACTOR = math.pi ** 2                                 # (A_r / A) / ((eta beta sigma)^2 F_2)
# Gauss-Legendre points over the contact arc: the contact force within 1e-7 of adaptive quadrature (tests)
CONTACT_POINTS = 16
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(CONTACT_POINTS)
UNIT_NODES = tuple(0.5 * (float(x) + 1.0) for x in _NODES)   # on [0, 1]
UNIT_WEIGHTS = tuple(0.5 * float(w) for w in _WEIGHTS)
# panels of 20 Gauss-Legendre points for F_n (integral_quadrature): 10 give the table of F_5/2 and
# F_3/2 within 3e-15 of 80 (rounding; tests) in 1/15 of the time, which an FMU pays at every instantiation
QUADRATURE_PANELS = 10


def integral_quadrature(n: float, t: float | Sequence[float] | np.ndarray,
                        panels: int = QUADRATURE_PANELS) -> np.ndarray:
    """F_n(t) by quadrature (for the table and as a reference): with s - t = w^2,
    F_n = (2 / sqrt(2 pi)) integral_0^inf w^(2n+1) exp(-(w^2 + t)^2 / 2) dw, composite Gauss-Legendre
    (`panels` of 20 points) over w up to where the integrand has fallen by e^-50 from its peak."""
    t = np.atleast_1d(np.asarray(t, float))
    top = np.sqrt(np.sqrt(np.maximum(t, 0.0) ** 2 + 100.0) - t)
    x, w = np.polynomial.legendre.leggauss(20)
    edges = np.linspace(0.0, 1.0, panels + 1)
    u = (edges[:-1, None] + 0.5 * (x[None, :] + 1.0) / panels).ravel()        # on [0, 1]
    wu = np.tile(0.5 * w / panels, panels)
    wv = top[:, None] * u[None, :]
    f = wv ** (2.0 * n + 1.0) * np.exp(-0.5 * (wv * wv + t[:, None]) ** 2)
    return 2.0 / SQRT_2PI * top * (f @ wu)


def upper_tail(t: float) -> float:
    """Q(t) = P(S > t) of a standard normal S."""
    return 0.5 * math.erfc(t / math.sqrt(2.0))


def f1(t: float) -> float:
    """F_1(t) = phi(t) - t Q(t) (closed form), = -dF_2/dt / 2."""
    return math.exp(-0.5 * t * t) / SQRT_2PI - t * upper_tail(t)


def f2(t: float) -> float:
    """F_2(t) = (1 + t^2) Q(t) - t phi(t) (closed form)."""
    return (1.0 + t * t) * upper_tail(t) - t * math.exp(-0.5 * t * t) / SQRT_2PI


@dataclass(frozen=True)
class IntegralTable:
    """ln F_5/2 and its slope d ln F_5/2 / dt at t = T_LOW + k T_STEP, k = 0 .. count - 1."""

    log_value: np.ndarray
    log_slope: np.ndarray

    @property
    def count(self) -> int:
        return len(self.log_value)

    @property
    def at_high(self) -> float:
        """F_5/2(T_HIGH), the table's node there."""
        return math.exp(self.log_value[HIGH_NODE])


@functools.cache
def table() -> IntegralTable:
    """The F_5/2 table (computed once per process, ~8 ms)."""
    t = T_LOW + T_STEP * np.arange(int(round((T_HIGH - T_LOW) / T_STEP)) + 2)
    f52, f32 = integral_quadrature(2.5, t), integral_quadrature(1.5, t)
    return IntegralTable(np.log(f52), -2.5 * f32 / f52)


def f52(t: float) -> tuple[float, float]:
    """F_5/2(t) and dF_5/2/dt from the table, for T_LOW <= t < T_HIGH (0 beyond T_HIGH)."""
    if t >= T_HIGH:
        return 0.0, 0.0
    tab = table()
    x = (t - T_LOW) / T_STEP
    k = min(max(int(x), 0), tab.count - 2)
    s = x - k
    g0, g1 = tab.log_value[k], tab.log_value[k + 1]
    d0, d1 = tab.log_slope[k] * T_STEP, tab.log_slope[k + 1] * T_STEP
    s2, s3 = s * s, s * s * s
    g = (2.0 * s3 - 3.0 * s2 + 1.0) * g0 + (s3 - 2.0 * s2 + s) * d0 + (3.0 * s2 - 2.0 * s3) * g1 + (s3 - s2) * d1
    dg = ((6.0 * s2 - 6.0 * s) * (g0 - g1) + (3.0 * s2 - 4.0 * s + 1.0) * d0 + (3.0 * s2 - 2.0 * s) * d1) / T_STEP
    value = math.exp(g)
    return value, value * dg


@dataclass(frozen=True)
class ContactState:
    """Asperity contact of one journal position: force magnitude W (N, toward the journal centre
    from the minimum film), its slope dW/de (N/m), the normal load N (N: the contact pressure
    integrated over the contact area, what the boundary friction acts on; N >= W, the resultant
    of pressures that are not all along the line of centres) and its slope dN/de (N/m), the real
    contact area A_r (m^2) and its slope dA_r/de (m; both computed only for a boundary shear
    strength, their one use), the nominal contact pressure at the minimum film (Pa) and the film
    parameter h_min / sigma."""

    force: float
    stiffness: float
    normal: float
    normal_slope: float
    area: float
    area_slope: float
    pressure_max: float
    film_parameter: float


class AsperityContact:
    """Greenwood-Tripp contact of one bearing (SI), with the names of the parameter set's per-bearing
    keys: combined rms roughness sigma (m), eta beta sigma (1), sigma / beta (1), composite modulus
    E' (Pa), boundary friction coefficient mu_b (1), boundary shear strength tau_0 (Pa), seizure
    pressure (Pa, the softer surface's hardness), sliding speed v_s of the friction's
    regularisation (m/s); the journal radius R, bearing length L and radial clearance c (m)."""

    def __init__(self, surface_roughness: float, eta_beta_sigma: float, sigma_over_beta: float,
                 composite_modulus: float, boundary_friction: float, boundary_shear_strength: float,
                 seizure_pressure: float, friction_slip_speed: float, radius: float, length: float,
                 clearance: float, name: str = "bearing") -> None:
        self.surface_roughness = surface_roughness
        self.boundary_friction = boundary_friction
        self.boundary_shear_strength = boundary_shear_strength
        self.seizure_pressure = seizure_pressure
        self.friction_slip_speed = friction_slip_speed
        self.radius, self.length, self.clearance = radius, length, clearance
        self.name = name
        self.pressure_scale = PRESSURE_FACTOR * eta_beta_sigma ** 2 * math.sqrt(sigma_over_beta) * composite_modulus
        self.area_scale = AREA_FACTOR * eta_beta_sigma ** 2

    @classmethod
    def from_parameters(cls, params: Parameters, side: str) -> AsperityContact:
        """The contact of bearing `side` ("upper" or "lower") of a parameter set."""
        b = vars(params.bearings)
        return cls(*(b[f"{side}_{key}"] for key in ("surface_roughness", "eta_beta_sigma", "sigma_over_beta",
                                                     "composite_modulus", "boundary_friction",
                                                     "boundary_shear_strength", "seizure_pressure")),
                   b["friction_slip_speed"], *(b[f"{side}_{key}"] for key in ("radius", "length", "clearance")), side)

    def _peak(self, eps: float) -> tuple[float, float]:
        """(h_min / sigma, peak asperity pressure in Pa; inf below the table) at eccentricity ratio eps."""
        t_min = self.clearance / self.surface_roughness * (1.0 - eps)
        if t_min >= T_HIGH:
            return t_min, 0.0
        if t_min < T_LOW:
            return t_min, math.inf
        return t_min, self.pressure_scale * (f52(t_min)[0] - table().at_high)

    def seizes(self, eps: float) -> bool:
        """Whether the contact at eccentricity ratio eps is beyond the seizure pressure or below the
        table (where `state` raises SeizureError)."""
        return self._peak(eps)[1] >= self.seizure_pressure

    def state(self, eps: float) -> ContactState:
        """The contact at eccentricity ratio eps (may exceed 1); SeizureError beyond the seizure
        pressure or below the table."""
        ratio = self.clearance / self.surface_roughness
        t_min, p_peak = self._peak(eps)
        if t_min >= T_HIGH:
            return ContactState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, t_min)
        if p_peak >= self.seizure_pressure:
            raise SeizureError(self.name, t_min, p_peak, self.seizure_pressure)
        shift = table().at_high
        edge = (1.0 - T_HIGH / ratio) / eps
        arc = math.acos(edge) if edge > -1.0 else math.pi
        force = slope = normal = normal_slope = area = area_slope = 0.0
        for u, w in zip(UNIT_NODES, UNIT_WEIGHTS):
            c = math.cos(arc * u)
            t = ratio * (1.0 - eps * c)
            f, df = f52(t)
            force += w * (f - shift) * c
            slope += w * df * c * c
            normal += w * (f - shift)
            normal_slope += w * df * c
            if self.boundary_shear_strength:
                area += w * f2(t)
                area_slope += w * 2.0 * f1(t) * c
        surface = 2.0 * self.radius * self.length * arc
        scale = surface * self.pressure_scale
        # dt/de = -cos psi / sigma at fixed psi (the arc's end moves where p_c is ~0); dF_2/dt = -2 F_1
        return ContactState(scale * force, -scale * slope / self.surface_roughness, scale * normal,
                            -scale * normal_slope / self.surface_roughness,
                            surface * self.area_scale * area, surface * self.area_scale * area_slope / self.surface_roughness,
                            p_peak, t_min)

    def friction(self, contact: ContactState, omega: float) -> tuple[float, float, float]:
        """Asperity friction torque on the journal (N m, against omega), R (mu_b N + tau_0 A_r) times
        the regularised sign omega / sqrt(omega^2 + omega_s^2), and its slopes in omega (N m s) and in
        the eccentricity (N m / m)."""
        load = self.boundary_friction * contact.normal + self.boundary_shear_strength * contact.area
        load_slope = self.boundary_friction * contact.normal_slope + self.boundary_shear_strength * contact.area_slope
        ws = self.friction_slip_speed / self.radius
        root = math.sqrt(omega * omega + ws * ws)
        sign = omega / root
        return (self.radius * load * sign, self.radius * load * ws * ws / (root * root * root),
                self.radius * load_slope * sign)
