"""The real-gas cylinder (gas.model = "real"): a control volume of mass m and internal energy U.

    dm/dt = m_s - m_d - m_l,    dU/dt = H_s - H_d - H_l + Q - p dV/dt,

m_s the flow in through the suction valve, m_d out through the discharge valve, m_l out past the
piston into the shell (kg/s, each of either sign: backflow), H = m h their enthalpy flows (W, h the
upstream gas's: the line's into the cylinder, the cylinder's out of it), Q the heat from the wall
(W). The gas's state follows from rho = m / V and u = U / m by its property table (refrigerants.py)
or the ideal gas (ideal_gas.py).

Over a step of h from the last accepted state (0) to the end (1), with the volume V_1 at the
mechanism's iterate, the trapezoidal rule

    m_1 = m_0 + h/2 (m'_0 + m'_1),   U_1 = U_0 + h/2 (E_0 + E_1) - (p_0 + p_1)/2 (V_1 - V_0)

(E the flows' and the heat's part of dU/dt) is solved for (m_1, U_1) by Newton's method (chord, its
Jacobian by forward differences, taken again where an iterate does not contract), inside each
evaluation of the system's equations: the gas force on the piston is the end's pressure, a function
of the mechanism's iterate. The work term on the volume difference makes the discrete energy balance
exact: U_1 - U_0 is the integrated flows and heat less the integrated p dV. The reeds (valves.py) step
with the gas, their force from the end's pressure difference.

Ideal valves (valves.model = "ideal"): a valve opens when the closed cylinder's pressure would pass
its line's and closes when its flow would reverse; while it is open the pressure is the line's and the
mass through it over the step a third unknown of the Newton solve (its flow is algebraic: taken by the
trapezoidal rule it would alternate from step to step). The valves' transfers over a step (their mass
and enthalpy, CylinderGas' *_step_*) are what the model's totals add up.

The lines: the suction line's gas is at the inputs suction_pressure and suction_temperature; the
discharge line's, which only a backflow through the discharge valve reads, at discharge_pressure and
the suction gas's entropy (an isentropic compressor's discharge: no line temperature is an input). The
shell is at the suction pressure (a low-side hermetic compressor) and holds suction gas. The leak past
the piston is laminar isothermal flow through the annular gap, m_l = G rho_up (p_up^2 - p_dn^2) / p_up
(G the gap's conductance, loads.GasCycle). Heat: Annand's correlation Nu = a Re^b with
Re = rho v_p D / mu of the mean piston speed v_p = 2 r_c |omega| / pi, Q = a (lambda / D) Re^b A_w
(T_w - T) over the wall A_w = 2 A_p + 4 V / D (head, piston crown and the liner's exposed length), or
none (gas.heat_transfer = "adiabatic"). Units SI.
"""
from __future__ import annotations

import math
from typing import Any, ClassVar, NamedTuple

from .declarations import CylinderGas
from .ideal_gas import IdealGas
from .parameters import Parameters, register_check, register_choices
from . import refrigerants
from .valves import ReedValve, ValveMotion, nozzle_flow

CLOSED, SUCTION_OPEN, DISCHARGE_OPEN = 0, 1, 2   # an ideal valve's state (CylinderGas.valve_mode)

register_choices("gas.refrigerant", lambda: ("ideal", *refrigerants.bundled()))


@register_check
def _parameter_problems(v: dict[str, Any]) -> list[str]:
    """A port its reed covers, and an ideal gas the control volume can take."""
    problems = []
    if v["valves.model"] == "reed":
        for name in ("suction", "discharge"):
            if v[f"valves.{name}_reed_width"] < v[f"valves.{name}_port_diameter"]:
                problems.append(f"valves.{name}_reed_width must be at least valves.{name}_port_diameter: the reed "
                                "covers its port")
    if v["gas.model"] == "real" and v["gas.refrigerant"] == "ideal" and v["gas.polytropic_exponent"] <= 1.0:
        problems.append("gas.polytropic_exponent must be > 1 for the ideal gas of the real-gas cylinder "
                        "(its kappa = c_p / c_v)")
    return problems


class Line(NamedTuple):
    """A line's gas: pressure (Pa), density (kg/m^3), specific enthalpy (J/kg), isentropic exponent
    rho c^2 / p (1), specific entropy (J/(kg K))."""

    pressure: float
    density: float
    enthalpy: float
    kappa: float
    entropy: float


class Lines(NamedTuple):
    """The suction and the discharge line's gas (`Line`)."""

    suction: Line
    discharge: Line


def gas_of(params: Parameters) -> refrigerants.RefrigerantTable | IdealGas:
    """The cylinder gas's properties of a parameter set: its refrigerant's table, or the ideal gas of
    gas.ideal_gas_constant, gas.polytropic_exponent and gas.gas_viscosity."""
    g = params.gas
    if g.refrigerant == "ideal":
        return IdealGas(g.ideal_gas_constant, g.polytropic_exponent, g.gas_viscosity)
    return refrigerants.table(g.refrigerant)


class RealGasCylinder:
    """The control volume: its gas (a table or IdealGas), bore (m), crank radius (m), the leak's
    conductance G (m^3/(Pa s)), the reed valves (suction, discharge; None: ideal valves), heat transfer
    ("annand" or "adiabatic"), wall temperature (K) and Annand's a and b (1). Its volume is the
    mechanism's (loads.GasCycle.volume_at)."""

    # Newton's method on (m_1, U_1): converged where each scaled residual is below TOLERANCE (m_1 in
    # units of m_0, U_1 of |U_0| + p_0 V_0); a forward-difference step of DIFFERENCE_STEP in those
    # units; the Jacobian taken again where an iterate's residual is above CONTRACTION of the last
    # one's (at 0.5 a Jacobian from a poor first iterate contracted by 0.43 an iteration and ran out of
    # ITERATIONS); measured on lbp_r134a: 4.4 evaluations of the gas a solve, 2.2 solves a step
    TOLERANCE: ClassVar[float] = 1e-12
    DIFFERENCE_STEP: ClassVar[float] = 1e-7
    CONTRACTION: ClassVar[float] = 0.1
    ITERATIONS: ClassVar[int] = 20

    def __init__(self, gas: Any, bore: float, crank_radius: float, leak_conductance: float,
                 valves: tuple[ReedValve, ReedValve] | None, heat_transfer: str, wall_temperature: float,
                 annand_a: float, annand_b: float) -> None:
        self.gas = gas
        self.bore = bore
        self.crank_radius = crank_radius
        self.leak_conductance = leak_conductance
        self.valves = valves
        self.reeds = valves is not None
        self.ideal_gas = isinstance(gas, IdealGas)
        self.adiabatic = heat_transfer == "adiabatic"
        self.wall_temperature = wall_temperature
        self.annand_a = annand_a
        self.annand_b = annand_b
        self.piston_area = math.pi * bore * bore / 4.0
        self._guess = (None, 0.0, None)   # (start, h, end) of the last solve: the next one's first iterate

    @classmethod
    def from_parameters(cls, params: Parameters, leak_conductance: float) -> RealGasCylinder:
        m, g = params.mechanism, params.gas
        valves = (None if params.valves.model == "ideal" else
                  tuple(ReedValve.from_parameters(params, name) for name in ("suction", "discharge")))
        return cls(gas_of(params), m.piston_diameter, m.crank_radius, leak_conductance, valves, g.heat_transfer,
                   g.wall_temperature, g.annand_a, g.annand_b)

    def forget_guess(self) -> None:
        """The next solve starts from the explicit Euler step (its first iterate is not the last solve's)."""
        self._guess = (None, 0.0, None)

    # ------------------------------------------------------------------ the lines
    def line(self, pressure: float, rho: float, u: float) -> Line:
        gas = self.gas.state(rho, u)
        return Line(pressure, rho, gas.h, rho * gas.c * gas.c / gas.p, gas.s)

    def lines(self, suction_pressure: float, suction_temperature: float, discharge_pressure: float) -> Lines:
        """The lines' gas at the inputs (Pa, K, Pa); PropertyRangeError (an InputError) where the suction
        gas is not superheated vapour of the table, or its isentrope leaves the table at discharge_pressure."""
        suction = self.line(suction_pressure, *self.gas.from_pT(suction_pressure, suction_temperature))
        discharge = self.line(discharge_pressure, *self.gas.from_ps(discharge_pressure, suction.entropy))
        return Lines(suction, discharge)

    # ------------------------------------------------------------------ the gas's flows at a state
    def flows(self, gas: Any, rho: float, volume: float, lifts: tuple[float, float], lines: Lines,
              omega: float) -> list[float]:
        """The rates (CylinderGas' suction_flow .. heat_flow) of the cylinder's gas `gas` (its state:
        refrigerants.GasState) of density rho (kg/m^3) in `volume` (m^3) at reed lifts (m) and crank speed
        omega (rad/s): the reeds' nozzle flows (0 at ideal valves), the leak and the heat."""
        p, h = gas.p, gas.h
        s, d = lines
        m_s = m_d = h_s = h_d = 0.0
        if self.valves is not None:
            kappa = rho * gas.c * gas.c / p
            suction_area, discharge_area = (v.flow_area(x) for v, x in zip(self.valves, lifts))
            if s.pressure >= p:
                m_s = nozzle_flow(suction_area, s.pressure, s.density, s.kappa, p)
                h_s = s.enthalpy
            else:
                m_s = -nozzle_flow(suction_area, p, rho, kappa, s.pressure)
                h_s = h
            if p >= d.pressure:
                m_d = nozzle_flow(discharge_area, p, rho, kappa, d.pressure)
                h_d = h
            else:
                m_d = -nozzle_flow(discharge_area, d.pressure, d.density, d.kappa, p)
                h_d = d.enthalpy
        shell = s.pressure
        if p >= shell:
            m_l, h_l = self.leak_conductance * rho * (p * p - shell * shell) / p, h
        else:
            m_l, h_l = -self.leak_conductance * s.density * (shell * shell - p * p) / shell, s.enthalpy
        heat = 0.0
        if not self.adiabatic:
            reynolds = rho * 2.0 * self.crank_radius * abs(omega) / math.pi * self.bore / gas.mu
            wall = 2.0 * self.piston_area + 4.0 * volume / self.bore
            heat = (self.annand_a * gas.conductivity / self.bore * reynolds ** self.annand_b * wall
                    * (self.wall_temperature - gas.T))
        return [m_s, m_d, m_l, m_s * h_s, m_d * h_d, m_l * h_l, heat]

    # ------------------------------------------------------------------ start and step
    def start(self, t: float, volume: float, lines: Lines, omega: float) -> CylinderGas:
        """The gas at time t (s) of a start: suction gas filling `volume` (m^3), the reeds closed at rest."""
        s = lines.suction
        mass = s.density * volume
        energy = mass * (s.enthalpy - s.pressure / s.density)
        gas = self.gas.state(s.density, energy / mass)
        rates = self.flows(gas, s.density, volume, (0.0, 0.0), lines, omega)
        return CylinderGas(t, mass, energy, volume, gas.p, gas.T, gas.h, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, CLOSED, *rates,
                           0.0, 0.0, 0.0, 0.0)

    def advance(self, start: CylinderGas, volume: float, omega: float, t: float, lines: Lines) -> CylinderGas:
        """The gas at time t (s), the end of a step from `start`, at `volume` (m^3) and crank speed omega
        (rad/s)."""
        h = t - start.time
        if h == 0.0:
            return start
        if self.valves is not None:
            return self._solve(start, volume, omega, t, lines, CLOSED)
        mode = int(start.valve_mode)
        end = self._solve(start, volume, omega, t, lines, mode)
        if mode == CLOSED:
            if end.pressure > lines.discharge.pressure:
                end = self._solve(start, volume, omega, t, lines, DISCHARGE_OPEN)
            elif end.pressure < lines.suction.pressure:
                end = self._solve(start, volume, omega, t, lines, SUCTION_OPEN)
        elif (end.suction_step_mass if mode == SUCTION_OPEN else end.discharge_step_mass) < 0.0:   # it reverses
            end = self._solve(start, volume, omega, t, lines, CLOSED)
        return end

    def advance_over(self, start: CylinderGas, volume: float, omega: float, t: float, lines: Lines,
                     max_step: float) -> CylinderGas:
        """The gas at time t (s) from `start` in equal steps of at most max_step (s), the volume linear in
        time from the start's to `volume` (m^3) at crank speed omega (rad/s): a communication step of
        cylinder.fmu, whose host gives the piston's motion at its ends only."""
        h = t - start.time
        count = max(1, math.ceil(h / max_step * (1.0 - 1e-12)))
        gas = start
        for k in range(1, count + 1):
            step_end = t if k == count else start.time + h * k / count
            gas = self.advance(gas, start.volume + (volume - start.volume) * k / count, omega, step_end, lines)
        return gas

    def _end(self, start: CylinderGas, volume: float, omega: float, t: float, lines: Lines, mode: int,
             mass: float, energy: float, transfer: float) -> CylinderGas:
        """The end's `CylinderGas` at time t (s) at (mass (kg), energy (J)): the reeds stepped by the end's
        pressure, the flows at the end and what went through the valves over the step: the reeds' flows
        by the trapezoidal rule, or `transfer` (kg) through an open ideal valve (`mode`), whose flows at
        the end are its mean over the step (the valve's flow is algebraic: the trapezoidal rule would let
        it alternate from step to step)."""
        h = t - start.time
        rho = mass / volume
        gas = self.gas.state(rho, energy / mass)
        p = gas.p
        motion = [ValveMotion(start.suction_lift, start.suction_lift_rate, start.suction_lift_acceleration),
                  ValveMotion(start.discharge_lift, start.discharge_lift_rate, start.discharge_lift_acceleration)]
        if self.valves is not None:
            suction, discharge = self.valves
            motion = [suction.step(motion[0], suction.force(lines.suction.pressure - p), h),
                      discharge.step(motion[1], discharge.force(p - lines.discharge.pressure), h)]
        rates = self.flows(gas, rho, volume, (motion[0].lift, motion[1].lift), lines, omega)
        if self.valves is not None:
            steps = (0.5 * h * (start.suction_flow + rates[0]), 0.5 * h * (start.discharge_flow + rates[1]),
                     0.5 * h * (start.suction_enthalpy_flow + rates[3]), 0.5 * h * (start.discharge_enthalpy_flow + rates[4]))
        else:
            into = transfer if mode == SUCTION_OPEN else 0.0
            out = transfer if mode == DISCHARGE_OPEN else 0.0
            steps = (into, out, into * lines.suction.enthalpy, out * (0.5 * (start.enthalpy + gas.h)))
            rates[0], rates[1], rates[3], rates[4] = into / h, out / h, steps[2] / h, steps[3] / h
        return CylinderGas(t, mass, energy, volume, p, gas.T, gas.h, *motion[0], *motion[1], mode, *rates, *steps)

    @staticmethod
    def _residual(start: CylinderGas, end: CylinderGas, h: float, lines: Lines, mode: int,
                  scales: tuple[float, float]) -> list[float]:
        """The scaled residuals of the mass and energy balances over the step (the valves' transfers, the
        leak and the heat by the trapezoidal rule, the work on the volume difference) and, with an open
        ideal valve, of its pressure (the line's)."""
        half = 0.5 * h
        work = 0.5 * (start.pressure + end.pressure) * (end.volume - start.volume)
        r = [(end.mass - start.mass - (end.suction_step_mass - end.discharge_step_mass)
              + half * (start.leak_flow + end.leak_flow)) / scales[0],
             (end.energy - start.energy - (end.suction_step_energy - end.discharge_step_energy)
              + half * (start.leak_enthalpy_flow + end.leak_enthalpy_flow) - half * (start.heat_flow + end.heat_flow)
              + work) / scales[1]]
        if mode != CLOSED:
            line = lines.suction if mode == SUCTION_OPEN else lines.discharge
            r.append(end.pressure / line.pressure - 1.0)
        return r

    def _solve(self, start: CylinderGas, volume: float, omega: float, t: float, lines: Lines, mode: int) -> CylinderGas:
        """Newton's method on the step's unknowns (mass, energy and, with an open ideal valve, the mass
        through it) at the end t (s) of the step from `start`."""
        h = t - start.time
        m_scale = start.mass
        e_scale = abs(start.energy) + start.pressure * start.volume
        scales = (m_scale, e_scale)
        n = 2 if mode == CLOSED else 3
        guess_start, guess_h, guess = self._guess
        if guess_start == start and guess_h == h and int(guess.valve_mode) == mode:
            y = [guess.mass / m_scale, guess.energy / e_scale,
                 (guess.suction_step_mass if mode == SUCTION_OPEN else guess.discharge_step_mass) / m_scale]
        else:   # the explicit Euler step from the start
            rate = start.suction_flow - start.discharge_flow - start.leak_flow
            power = (start.suction_enthalpy_flow - start.discharge_enthalpy_flow - start.leak_enthalpy_flow
                     + start.heat_flow)
            open_flow = start.suction_flow if mode == SUCTION_OPEN else start.discharge_flow
            y = [(start.mass + h * rate) / m_scale,
                 (start.energy + h * power - start.pressure * (volume - start.volume)) / e_scale,
                 max(open_flow, 0.0) * h / m_scale]

        def evaluate(y):
            end = self._end(start, volume, omega, t, lines, mode, y[0] * m_scale, y[1] * e_scale, y[2] * m_scale)
            return end, self._residual(start, end, h, lines, mode, scales)

        end, r = evaluate(y)
        jacobian, previous = None, math.inf
        for _ in range(self.ITERATIONS):
            size = max(abs(v) for v in r)
            if size < self.TOLERANCE:
                self._guess = (start, h, end)
                return end
            if jacobian is None or size > self.CONTRACTION * previous:
                jacobian = self._jacobian(evaluate, y, r, n)
            previous = size
            step = _solve_small(jacobian, r)
            if step is None:   # a singular Newton matrix: not converged, as the kernel says it
                break
            y = [y[k] - step[k] if k < n else y[k] for k in range(3)]
            end, r = evaluate(y)
        raise ValueError(f"the cylinder's gas did not converge in {self.ITERATIONS} Newton iterations "
                         f"(residual {max(abs(v) for v in r):.3g})")

    def _jacobian(self, evaluate, y: list[float], r: list[float], n: int) -> list[list[float]]:
        """Forward-difference Jacobian d r / d y (n x n) at y, whose residual is r."""
        columns = []
        for k in range(n):
            shifted = list(y)
            shifted[k] += self.DIFFERENCE_STEP
            _, rk = evaluate(shifted)
            columns.append([(rk[i] - r[i]) / self.DIFFERENCE_STEP for i in range(n)])
        return [[columns[k][i] for k in range(n)] for i in range(n)]


def _solve_small(a: list[list[float]], b: list[float]) -> list[float] | None:
    """x of a x = b for a 2 x 2 or 3 x 3 matrix by Gaussian elimination with partial pivoting (None
    where it is singular)."""
    n = len(a)
    m = [list(a[i]) + [b[i]] for i in range(n)]
    for k in range(n):
        p = max(range(k, n), key=lambda i: abs(m[i][k]))
        if m[p][k] == 0.0 or not math.isfinite(m[p][k]):
            return None
        m[k], m[p] = m[p], m[k]
        for i in range(k + 1, n):
            f = m[i][k] / m[k][k]
            for j in range(k, n + 1):
                m[i][j] -= f * m[k][j]
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        x[i] = (m[i][n] - sum(m[i][j] * x[j] for j in range(i + 1, n))) / m[i][i]
    return x
