"""External loads of the compressor: motor torque-speed curve and the ideal gas cycle in the cylinder.

Motor: the 2-pole single-phase induction motor of a hermetic compressor, on its run winding a
Kloss curve T = 2 T_b / (s / s_b + s_b / s) with slip s = 1 - omega / omega_sync (the run
winding's backward field folded into T_b, s_b). A single-phase winding has no torque at
standstill; the motor starts on its start (auxiliary) winding, which a current relay keeps in
circuit below the cut-out speed: there the curve is the start winding's own Kloss curve of
breakdown slip s_bs through the locked-rotor torque T_LR,
T = T_LR (1 / s_bs + s_bs) / (s / s_bs + s_bs / s). Positive torque drives the shaft in the +theta
direction.

Gas: an ideal cycle of a household refrigeration compressor, a function of the cylinder volume
(from the actual piston position) and the stroke direction, or of the crank angle theta (theta = 0
at top dead centre) on the nominal slider-crank kinematics: polytropic compression
p V^n = const from suction pressure at bottom dead centre until the discharge pressure is reached
(discharge valve opens), discharge at constant pressure until top dead centre, polytropic
re-expansion of the clearance volume down to the suction pressure, then suction at constant
pressure. The net gas force on the piston is -(p - p_shell) A_p along X (toward the crank).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .mechanism import piston_area

if TYPE_CHECKING:
    from .parameters import Parameters


class InductionMotor:
    """Single-phase motor curve: synchronous speed (rad/s), run winding's breakdown torque (N m) and
    slip (1), locked-rotor torque (N m) and breakdown slip (1) of the start winding, and the speed
    below which the start winding is in circuit (rad/s)."""

    def __init__(self, synchronous_speed: float, breakdown_torque: float, breakdown_slip: float,
                 locked_rotor_torque: float, start_breakdown_slip: float, start_cutout_speed: float) -> None:
        self.synchronous_speed = synchronous_speed
        self.breakdown_torque = breakdown_torque
        self.breakdown_slip = breakdown_slip
        self.locked_rotor_torque = locked_rotor_torque
        self.start_breakdown_slip = start_breakdown_slip
        self.start_cutout_speed = start_cutout_speed

    @classmethod
    def from_parameters(cls, params: Parameters) -> InductionMotor:
        m = params.motor
        return cls(m.synchronous_speed, m.breakdown_torque, m.breakdown_slip, m.locked_rotor_torque,
                   m.start_breakdown_slip, m.start_cutout_speed)

    def torque(self, speed: float) -> float:
        """Motor torque (N m) at shaft speed `speed` (rad/s)."""
        slip = 1.0 - speed / self.synchronous_speed
        if speed < self.start_cutout_speed:
            sb = self.start_breakdown_slip
            return self.locked_rotor_torque * (1.0 / sb + sb) / (slip / sb + sb / slip)
        if slip == 0.0:
            return 0.0
        return 2.0 * self.breakdown_torque / (slip / self.breakdown_slip + self.breakdown_slip / slip)


class GasCycle:
    """Ideal cylinder pressure p(theta) of a reciprocating compressor (Pa).

    crank_radius, rod_length (m); piston_area (m^2); suction, discharge and shell pressures (Pa);
    polytropic_exponent n (1); clearance volume as a fraction of the swept volume (1). The short
    names rc, l, area, ps, pd, p_shell, n are read-only aliases.
    """

    def __init__(self, crank_radius: float, rod_length: float, piston_area: float, suction_pressure: float,
                 discharge_pressure: float, shell_pressure: float, polytropic_exponent: float,
                 clearance_volume_ratio: float) -> None:
        self.crank_radius = crank_radius
        self.rod_length = rod_length
        self.piston_area = piston_area
        self.suction_pressure = suction_pressure
        self.discharge_pressure = discharge_pressure
        self.shell_pressure = shell_pressure
        self.polytropic_exponent = polytropic_exponent
        self.swept = 2.0 * crank_radius * piston_area            # swept volume (m^3)
        self.v_clear = clearance_volume_ratio * self.swept      # clearance volume (m^3)
        self.v_max = self.v_clear + self.swept                  # volume at bottom dead centre (m^3)

    rc = property(lambda self: self.crank_radius, doc="crank_radius (m)")
    l = property(lambda self: self.rod_length, doc="rod_length (m)")  # noqa: E741
    area = property(lambda self: self.piston_area, doc="piston_area (m^2)")
    ps = property(lambda self: self.suction_pressure, doc="suction_pressure (Pa)")
    pd = property(lambda self: self.discharge_pressure, doc="discharge_pressure (Pa)")
    p_shell = property(lambda self: self.shell_pressure, doc="shell_pressure (Pa)")
    n = property(lambda self: self.polytropic_exponent, doc="polytropic_exponent (1)")

    @classmethod
    def from_parameters(cls, params: Parameters) -> GasCycle:
        m, g = params.mechanism, params.gas
        return cls(m.crank_radius, m.rod_length, piston_area(params),
                   g.suction_pressure, g.discharge_pressure, g.shell_pressure,
                   g.polytropic_exponent, g.clearance_volume_ratio)

    def volume(self, theta: float) -> float:
        """Cylinder volume (m^3) at crank angle theta (rad) on the nominal kinematics."""
        s = math.sin(theta)
        rc, l = self.crank_radius, self.rod_length  # noqa: E741
        return self.volume_at(rc * math.cos(theta) + math.sqrt(l ** 2 - (rc * s) ** 2))

    def volume_at(self, piston_position: float) -> float:
        """Cylinder volume (m^3) for a piston (wrist-pin) position along X (m) from the crank axis."""
        return self.v_clear + self.piston_area * (self.crank_radius + self.rod_length - piston_position)

    def pressure_at(self, volume: float, compressing: bool) -> float:
        """Cylinder pressure (Pa) at `volume` (m^3) on the compression stroke (True) or the expansion one.

        Ideal valves: the suction valve closes at bottom dead centre (v_max), the discharge valve at
        top dead centre (v_clear), so the pressure is a function of volume and stroke direction only;
        a valve stays open while the pressure would pass its plateau, so p stays in [p_s, p_d] even
        where the actual stroke ends a little beyond the nominal volumes.
        """
        return self.valves(self.polytrope(volume, compressing))

    def valves(self, pressure: float) -> float:
        """A polytrope's pressure (Pa) with the valves: held at p_s or p_d while one is open."""
        return min(max(pressure, self.suction_pressure), self.discharge_pressure)

    def polytrope(self, volume: float, compressing: bool) -> float:
        """The stroke's polytrope at `volume` (m^3), without the valves (Pa): compression from p_s at
        v_max, or re-expansion of the clearance volume from p_d."""
        if compressing:
            return self.suction_pressure * (self.v_max / volume) ** self.polytropic_exponent
        return self.discharge_pressure * (self.v_clear / volume) ** self.polytropic_exponent

    def stroke(self, volume: float, piston_velocity: float, compressing: bool) -> bool:
        """The stroke at `volume` (m^3) and `piston_velocity` (m/s, > 0 compresses), from the stroke
        `compressing` of the last step. The stroke follows the piston's direction only while a valve
        is open (the pressure on the stroke's curve at p_s or p_d); with both valves closed the
        trapped gas is a spring: a piston that turns back in mid-stroke (stall, coast-down) rides
        the same polytrope back. In running forward the piston turns only at the dead centres,
        where a valve is open: there this is the piston's direction."""
        return self.stroke_and_polytrope(volume, piston_velocity, compressing)[0]

    def stroke_and_polytrope(self, volume: float, piston_velocity: float, compressing: bool) -> tuple[bool, float]:
        """`stroke` and that stroke's polytrope at `volume` (Pa, without the valves): one evaluation
        of the polytrope where the stroke stays, two where it turns."""
        p = self.polytrope(volume, compressing)
        if self.suction_pressure < p < self.discharge_pressure:   # both valves closed: the gas is a spring
            return compressing, p
        turned = piston_velocity > 0.0
        return turned, p if turned == compressing else self.polytrope(volume, turned)

    def pressure(self, theta: float) -> float:
        """Cylinder pressure (Pa) at crank angle theta (rad); theta in [pi, 2 pi) is the compression stroke."""
        phase = theta % (2.0 * math.pi)
        return self.pressure_at(self.volume(phase), phase >= math.pi)

    def force(self, pressure: float) -> float:
        """Net gas force on the piston along X (N) for cylinder pressure `pressure` (Pa)."""
        return -(pressure - self.shell_pressure) * self.piston_area

    def indicated_work(self, samples: int = 3600) -> float:
        """Work done on the gas per revolution (J), the closed integral of p dV by the trapezoidal
        rule on `samples` crank-angle intervals (3600: 0.1 deg, ~1e-6 relative)."""
        theta = np.linspace(0.0, 2.0 * math.pi, samples + 1)
        rc, l = self.crank_radius, self.rod_length  # noqa: E741
        ps, pd, n = self.suction_pressure, self.discharge_pressure, self.polytropic_exponent
        volume = self.volume_at(rc * np.cos(theta) + np.sqrt(l ** 2 - (rc * np.sin(theta)) ** 2))
        compressing = theta % (2.0 * math.pi) >= math.pi   # as pressure(theta)
        p = np.where(compressing, ps * (self.v_max / volume) ** n, pd * (self.v_clear / volume) ** n)
        p = np.clip(p, ps, pd)
        return float(-np.sum(0.5 * (p[:-1] + p[1:]) * np.diff(volume)))

    def mean_torque(self) -> float:
        """Mean shaft torque the gas cycle takes (N m): indicated work per revolution / 2 pi."""
        return self.indicated_work() / (2.0 * math.pi)
