"""The cylinder's reed valves and the gas flow through them.

A reed valve is a steel cantilever over its port, one degree of freedom: the lift x (m) of the reed
over the port's centre, a spring-mass-damper

    m x'' + c x' + k x = F,   F = C_f (pi d^2 / 4) dp,

driven by the pressure difference dp over it in its opening direction (Pa) on the force area C_f
times the port's area. The stiffness is the cantilever's at the port's centre, k = 3 E I / L^3 with
I = w t^3 / 12 (L the free length to the port's centre, w the width, t the thickness); the
effective mass puts the natural frequency at the cantilever's first bending mode, m = k / w1^2 with
w1 = 1.8751^2 sqrt(E I / (rho w t L^4)) (a clamped-free beam: m = 0.2427 of the reed's free mass);
c = 2 zeta sqrt(k m) of the damping ratio zeta.

The lift lies between the seat (x = 0) and the stopper (the lift limit x_max). The impact law: a
reed that reaches the seat or the stopper within a step rebounds from it with -e times the velocity
it meets it with (e the coefficient of restitution; that velocity from v_0^2 + 2 a (x_b - x_0) at the
step's mean acceleration a) and ends the step there; a reed that rests on it at the step's start and
is pushed against it stays at rest.

The gas flows through the effective area C_d min(pi d^2 / 4, pi d x) (the port, or the curtain
between reed and seat) as isentropic nozzle flow of an ideal gas of the upstream state's
isentropic exponent kappa = rho c^2 / p, choked below the critical pressure ratio
(2 / (kappa + 1))^(kappa / (kappa - 1)); the flow's slope in dp is infinite at dp = 0, so below
dp = NOZZLE_LINEAR_RANGE p_up the flow is taken linear in dp (its value there times dp over that
bound), which changes no flow by more than that fraction's square root of the flow at the bound.
Units SI.
"""
from __future__ import annotations

import math
from typing import ClassVar, NamedTuple

from .parameters import Parameters

FIRST_MODE = 1.8751040687119611   # lambda_1 L of a clamped-free beam's first bending mode (cos cosh = -1)
# below this pressure difference over p_up the nozzle flow is linear in dp (the module's docstring): at
# full lift it keeps a valve's flow time constant (the cylinder's compressibility V / c^2 over the
# flow's slope in dp) at the order of a step or above, where the trapezoidal rule does not ring
NOZZLE_LINEAR_RANGE = 1e-3


class ValveMotion(NamedTuple):
    """A reed's lift x (m), its rate (m/s) and its acceleration (m/s^2)."""

    lift: float
    rate: float
    acceleration: float


def critical_ratio(kappa: float) -> float:
    """The critical (choking) pressure ratio p_down / p_up of isentropic nozzle flow of exponent kappa."""
    if abs(kappa - 1.0) < 1e-9:
        return math.exp(-0.5)
    return (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))


def _flow_function(ratio: float, kappa: float) -> float:
    """psi^2 = 2 kappa / (kappa - 1) (r^(2 / kappa) - r^((kappa + 1) / kappa)) of the pressure ratio r
    (the limit 2 r^2 ln(1 / r) at kappa = 1): the mass flux is sqrt(psi^2 p_up rho_up)."""
    if abs(kappa - 1.0) < 1e-9:
        return -2.0 * ratio * ratio * math.log(ratio)
    return 2.0 * kappa / (kappa - 1.0) * (ratio ** (2.0 / kappa) - ratio ** ((kappa + 1.0) / kappa))


def nozzle_flow(area: float, p_up: float, rho_up: float, kappa: float, p_down: float) -> float:
    """Mass flow (kg/s, >= 0) of isentropic nozzle flow through `area` (m^2) from the upstream
    pressure p_up (Pa), density rho_up (kg/m^3) and isentropic exponent kappa (1) to p_down (Pa):
    choked below the critical ratio, linear in dp below NOZZLE_LINEAR_RANGE p_up; 0 for
    p_down >= p_up or no area."""
    if area <= 0.0 or p_down >= p_up:
        return 0.0
    bound = NOZZLE_LINEAR_RANGE * p_up
    if p_up - p_down < bound:
        at_bound = area * math.sqrt(_flow_function(1.0 - NOZZLE_LINEAR_RANGE, kappa) * p_up * rho_up)
        return at_bound * (p_up - p_down) / bound
    ratio = max(p_down / p_up, critical_ratio(kappa))
    return area * math.sqrt(_flow_function(ratio, kappa) * p_up * rho_up)



class ReedValve:
    """One reed valve: port diameter d, reed free length L, width w, thickness t, lift limit x_max (m);
    flow coefficient C_d, force coefficient C_f, damping ratio zeta, restitution e (1); the reed
    steel's Young's modulus E (Pa) and density rho (kg/m^3); the fraction of x_max its motion's local
    error is measured in by the error-controlled steps (`error_scale`, m)."""

    # Newmark's gamma and beta of the reed's motion: the average-acceleration rule, unconditionally
    # stable and without numerical damping (its period error (w h)^2 / 12 is 0.4 % at w h = 0.2)
    GAMMA: ClassVar[float] = 0.5
    BETA: ClassVar[float] = 0.25

    def __init__(self, name: str, port_diameter: float, reed_length: float, reed_width: float,
                 reed_thickness: float, max_lift: float, flow_coefficient: float, force_coefficient: float,
                 damping_ratio: float, restitution: float, youngs_modulus: float, density: float,
                 error_scale: float) -> None:
        self.name = name
        self.error_scale = error_scale * max_lift
        self.port_diameter = port_diameter
        self.max_lift = max_lift
        self.flow_coefficient = flow_coefficient
        self.force_coefficient = force_coefficient
        self.restitution = restitution
        self.port_area = math.pi * port_diameter ** 2 / 4.0
        bending = youngs_modulus * reed_width * reed_thickness ** 3 / 12.0   # E I (N m^2)
        self.stiffness = 3.0 * bending / reed_length ** 3
        self.natural_frequency = FIRST_MODE ** 2 * math.sqrt(bending / (density * reed_width * reed_thickness
                                                                         * reed_length ** 4))   # rad/s
        self.mass = self.stiffness / self.natural_frequency ** 2
        self.damping = 2.0 * damping_ratio * math.sqrt(self.stiffness * self.mass)

    @classmethod
    def from_parameters(cls, params: Parameters, name: str) -> ReedValve:
        """The valve `name` ("suction" or "discharge") of a parameter set's [valves]."""
        v = vars(params.valves)
        keys = ("port_diameter", "reed_length", "reed_width", "reed_thickness", "max_lift", "flow_coefficient",
                "force_coefficient", "damping_ratio", "restitution")
        return cls(name, *(v[f"{name}_{key}"] for key in keys), v["reed_youngs_modulus"], v["reed_density"],
                   v["reed_error_scale"])

    def flow_area(self, lift: float) -> float:
        """Effective flow area (m^2) at `lift` (m): C_d min(port area, curtain area pi d x)."""
        return self.flow_coefficient * min(self.port_area, math.pi * self.port_diameter * lift)

    def force(self, pressure_difference: float) -> float:
        """Gas force on the reed (N, > 0 opening) of the pressure difference (Pa) in the opening direction."""
        return self.force_coefficient * self.port_area * pressure_difference

    def step(self, start: ValveMotion, force: float, h: float) -> ValveMotion:
        """The reed's motion after a step of h (s) from `start` under the gas force `force` (N) at the
        step's end (Newmark, GAMMA and BETA), with the seat and the stopper's impact law."""
        beta, gamma = self.BETA, self.GAMMA
        x0, v0, a0 = start
        xp = x0 + h * v0 + h * h * (0.5 - beta) * a0
        vp = v0 + h * (1.0 - gamma) * a0
        a = (force - self.stiffness * xp - self.damping * vp) / (self.mass + gamma * h * self.damping
                                                                   + beta * h * h * self.stiffness)
        x, v = xp + beta * h * h * a, vp + gamma * h * a
        if x <= 0.0:
            bound, arriving = 0.0, x0 > 0.0
        elif x >= self.max_lift:
            bound, arriving = self.max_lift, x0 < self.max_lift
        else:
            return ValveMotion(x, v, a)
        if not arriving:   # at rest on it, pushed against it
            return ValveMotion(bound, 0.0, 0.0)
        # the velocity it meets the bound with, at the step's mean acceleration (not the step end's: a
        # reed a hair above its seat under a large closing force would rebound at h F / m)
        impact = math.sqrt(max(v0 * v0 + (a0 + a) * (bound - x0), 0.0))
        v = self.restitution * impact * (1.0 if bound == 0.0 else -1.0)
        return ValveMotion(bound, v, (force - self.stiffness * bound - self.damping * v) / self.mass)
