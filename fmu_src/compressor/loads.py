"""External loads of the compressor: motor torque-speed curve and the gas in the cylinder.

Motor: the 2-pole single-phase induction motor of a hermetic compressor, on its run winding a
Kloss curve T = 2 T_b / (s / s_b + s_b / s) with slip s = 1 - omega / omega_sync (the run
winding's backward field folded into T_b, s_b). A single-phase winding has no torque at
standstill; the motor starts on its start (auxiliary) winding, which a current relay keeps in
circuit below the cut-out speed: there the curve is the start winding's own Kloss curve of
breakdown slip s_bs through the locked-rotor torque T_LR,
T = T_LR (1 / s_bs + s_bs) / (s / s_bs + s_bs / s). Positive torque drives the shaft in the +theta
direction.

Gas: the cylinder of a household refrigeration compressor, as a function of the cylinder volume
(from the actual piston position): polytropic compression p V^n = const until the discharge
pressure is reached (discharge valve opens), discharge at constant pressure until the piston
turns, polytropic re-expansion down to the suction pressure (suction valve opens), suction at
constant pressure until the piston turns. Each polytrope starts where the piston turned, and with
both valves closed the trapped gas leaks past the piston into the shell. On the nominal slider-crank
kinematics without leak this is the ideal cycle p(theta) (theta = 0 at top dead centre), from p_s at
bottom dead centre and from p_d at top dead centre. The net gas force on the piston is
-(p - p_shell) A_p along X (toward the crank): system.CompressorSystem.gas_force, whose shell is
`shell_pressure` here and the suction line's with the real gas. The line pressures `suction_pressure`
and `discharge_pressure` are those in effect: the model's inputs put them here (system.apply_inputs),
cylinder.fmu's too.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
import math
from typing import Any

import numpy as np

from .mechanism import piston_area
from .parameters import Parameters, register_check


@register_check
def _parameter_problems(v: Mapping[str, Any]) -> list[str]:
    """A gas cycle that compresses (or holds equal pressures) and a start winding that cuts out below
    the synchronous speed."""
    problems = []
    if v["gas.discharge_pressure"] < v["gas.suction_pressure"]:
        problems.append("gas.discharge_pressure must be at least gas.suction_pressure")
    if v["motor.start_cutout_speed"] >= v["motor.synchronous_speed"]:
        problems.append("motor.start_cutout_speed must be below motor.synchronous_speed")
    return problems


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
    """Cylinder pressure of a reciprocating compressor (Pa): polytropic gas, ideal valves and the
    leak past the piston.

    crank_radius, rod_length (m); piston_area (m^2); suction, discharge and shell pressures (Pa);
    polytropic_exponent n (1); clearance volume as a fraction of the swept volume (1); the leak
    past the piston: radial clearance (m), sealing length (m) and the gas's viscosity (Pa s). The
    short names rc, l, area, ps, pd, p_shell, n are read-only aliases.
    """

    def __init__(self, crank_radius: float, rod_length: float, piston_area: float, suction_pressure: float,
                 discharge_pressure: float, shell_pressure: float, polytropic_exponent: float,
                 clearance_volume_ratio: float, piston_clearance: float, piston_seal_length: float,
                 gas_viscosity: float) -> None:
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
        # laminar flow through the concentric annular gap around the piston, isothermal at the gas's
        # own temperature: mass flow = G (p^2 - p_shell^2) / (R T), G = pi D c^3 / (24 mu L) (m^3/(Pa s))
        diameter = math.sqrt(4.0 * piston_area / math.pi)
        self.leak_conductance = math.pi * diameter * piston_clearance ** 3 / (24.0 * gas_viscosity * piston_seal_length)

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
                   g.polytropic_exponent, g.clearance_volume_ratio,
                   g.piston_clearance, g.piston_seal_length, g.gas_viscosity)

    def volume(self, theta: float) -> float:
        """Cylinder volume (m^3) at crank angle theta (rad) on the nominal kinematics."""
        s = math.sin(theta)
        rc, l = self.crank_radius, self.rod_length  # noqa: E741
        return self.volume_at(rc * math.cos(theta) + math.sqrt(l ** 2 - (rc * s) ** 2))

    def volume_at(self, piston_position: float) -> float:
        """Cylinder volume (m^3) for a piston (wrist-pin) position along X (m) from the crank axis."""
        return self.v_clear + self.piston_area * (self.crank_radius + self.rod_length - piston_position)

    def volume_rate(self, piston_velocity: float) -> float:
        """Rate of the cylinder volume (m^3/s) at a piston velocity along X (m/s, > 0 toward the head)."""
        return -self.piston_area * piston_velocity

    def valves(self, pressure: float) -> float:
        """A polytrope's pressure (Pa) with the valves: held at p_s or p_d while one is open."""
        return min(max(pressure, self.suction_pressure), self.discharge_pressure)

    def polytrope(self, volume: float, compressing: bool) -> float:
        """The ideal cycle's polytrope at `volume` (m^3), without the valves (Pa): compression from p_s
        at v_max, or re-expansion of the clearance volume from p_d."""
        if compressing:
            return self.suction_pressure * (self.v_max / volume) ** self.polytropic_exponent
        return self.discharge_pressure * (self.v_clear / volume) ** self.polytropic_exponent

    # -------------------------------------------------------------- the trapped gas, step by step
    # Its state `gas` = [pressure (Pa), volume (m^3), volume rate (m^3/s)] at the last accepted step.
    # Within a step the gas follows its polytrope p V^n = const from there, the valves holding p in
    # [p_s, p_d]; at the step's end a closed cylinder loses gas through the leak.

    def start(self, volume: float, rate: float) -> list[float]:
        """The gas state at `volume` (m^3) and `rate` (m^3/s) of a start: the ideal cycle's pressure
        on the stroke of the piston's direction (compressing where the volume shrinks)."""
        return [self.valves(self.polytrope(volume, rate < 0.0)), volume, rate]

    def pressure_on(self, gas: Sequence[float], volume: float) -> float:
        """Cylinder pressure (Pa) at `volume` (m^3) within the step after the gas state `gas`."""
        return self.valves(gas[0] * (gas[1] / volume) ** self.polytropic_exponent)

    def end_pressure(self, gas: Sequence[float], volume: float, rate: float, h: float) -> float:
        """Cylinder pressure (Pa) at the end of a step of h (s) from the gas state `gas` to `volume`
        (m^3), `rate` (m^3/s), before the leak: a valve open at the step's start closes where the
        piston turns within the step, and the polytrope starts there (`turning_volume`)."""
        pressure, start_volume, start_rate = gas
        if pressure in (self.suction_pressure, self.discharge_pressure) and start_rate * rate < 0.0:
            start_volume = self.turning_volume(start_volume, start_rate, volume, rate, h)
        return self.valves(pressure * (start_volume / volume) ** self.polytropic_exponent)

    def after_step(self, gas: Sequence[float], volume: float, rate: float, h: float) -> list[float]:
        """The gas state after a step of h (s) from the state `gas` to `volume` (m^3), `rate` (m^3/s):
        the `end_pressure`, less the leak over h at that pressure where both valves are closed
        (`leak_rate`)."""
        p = self.end_pressure(gas, volume, rate, h)
        if self.suction_pressure < p < self.discharge_pressure:
            p = self.valves(p * math.exp(-h * self.leak_rate(p, volume)))
        return [p, volume, rate]

    @staticmethod
    def turning_volume(v0: float, rate0: float, v1: float, rate1: float, h: float) -> float:
        """The volume (m^3) where the piston turns within a step of h (s) from v0 (rate rate0, m^3/s)
        to v1 (rate1 of the other sign), the rate taken linear in time; never inside [v0, v1]."""
        turn = v0 + 0.5 * rate0 * h * rate0 / (rate0 - rate1)
        return max(turn, v0, v1) if rate0 > 0.0 else min(turn, v0, v1)

    def leak_rate(self, pressure: float, volume: float) -> float:
        """Relative rate (1/s) at which the trapped gas's p V^n falls by the leak at `pressure` (Pa) and
        `volume` (m^3): n G (p^2 - p_shell^2) / (p V), the gas constant and temperature cancelling
        between the leak's mass flow and the trapped mass."""
        return (self.polytropic_exponent * self.leak_conductance
                * (pressure * pressure - self.shell_pressure * self.shell_pressure) / (pressure * volume))

    def pressure(self, theta: float) -> float:
        """Cylinder pressure (Pa) at crank angle theta (rad); theta in [pi, 2 pi) is the compression stroke."""
        phase = theta % (2.0 * math.pi)
        return self.valves(self.polytrope(self.volume(phase), phase >= math.pi))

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
