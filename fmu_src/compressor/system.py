"""The coupled compressor: mechanism + flexible shaft + two journal bearings as one matrix system.

Global unknowns (paper eq. 13, size ndof + 12): the 12 mechanism unknowns (pin forces, theta'',
xB'', alpha'') followed by the shaft accelerations q''. The shaft's crank node carries the crank
centre (xC, yC, beta, Gamma): its four accelerations are the paper's q1''..q4'' shared by the
mechanism rows, and its four equations receive the pin force and moment of the rod. The journal
nodes receive the film forces; the shaft's bearing housings are fixed, so the node displacement
at a bearing is the journal orbit. Newmark DOFs are X = (theta, q). With shaft.reduction =
"craig_bampton" q is the reduced shaft's coordinates (rotor.ReducedRotor): the journal, crank and
motor nodes' DOFs stay physical, so everything above reads them as before.

Loads: crank torque (motor curve or input) less the bearings' friction torque (film and asperities), cylinder
pressure (the cylinder's gas or input), preload at each journal (N), and the motor-rotor unbalance
m e theta'^2 rotating with the crank (its tangential part m e theta'' and the torque it takes are
left out: ~2 % of the 1.8 N unbalance force).
"""
from __future__ import annotations

from dataclasses import dataclass, fields
import math
from typing import TYPE_CHECKING

import numpy as np

from .asperity import AsperityContact
from .bearings import JournalBearing
from .cylinder import Lines, RealGasCylinder
from .declarations import BEARINGS, CYLINDER_FIELDS, INPUT_NAMES, INPUTS, TOTAL_FIELDS, CylinderGas, Evaluation
from .errors import InputError
from .loads import GasCycle, InductionMotor
from .mechanism import CrankState, Mechanism, N_UNKNOWNS, I_THETA, ROW_TORQUE
from .parameters import Parameters
from .rotor import shaft_from_parameters

if TYPE_CHECKING:
    from .mechanism import Kinematics

BEARING_NAMES = BEARINGS
CYLINDER_PRESSURE = CylinderGas._fields.index("pressure")
_NO_GAS = CylinderGas(*[0.0] * len(CYLINDER_FIELDS))   # the real gas's evaluation fields of the polytropic cylinder
_TOTAL = {f.name: k for k, f in enumerate(TOTAL_FIELDS)}   # a total's place in the model's cylinder_totals


@dataclass
class Inputs:
    """External inputs (SI) and which of them drive the model instead of the internal curves."""

    crank_torque: float
    gas_pressure: float
    preload_x: float
    preload_y: float
    suction_pressure: float
    discharge_pressure: float
    suction_temperature: float
    use_torque_input: bool = False
    use_pressure_input: bool = False

    def check(self) -> None:
        """Raise InputError naming the first non-finite or non-physical input in use (crank_torque
        only with use_torque_input, gas_pressure only with use_pressure_input)."""
        in_use = (("crank_torque", self.use_torque_input), ("gas_pressure", self.use_pressure_input),
                  ("preload_x", True), ("preload_y", True), ("suction_pressure", True), ("discharge_pressure", True),
                  ("suction_temperature", True))
        for name in (name for name, used in in_use if used):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise InputError(f"input {name} is not finite ({value!r})")
        if self.use_pressure_input and self.gas_pressure < 0.0:
            raise InputError(f"input gas_pressure must be >= 0 Pa (absolute), got {self.gas_pressure!r}")
        for name, unit in (("suction_pressure", "Pa (absolute)"), ("discharge_pressure", "Pa (absolute)"),
                           ("suction_temperature", "K")):
            if not getattr(self, name) > 0.0:
                raise InputError(f"input {name} must be > 0 {unit}, got {getattr(self, name)!r}")
        if self.suction_pressure > self.discharge_pressure:
            raise InputError(f"input suction_pressure ({self.suction_pressure:g} Pa) is above discharge_pressure "
                             f"({self.discharge_pressure:g} Pa): the compressor pumps from suction to discharge")

    def implausible(self) -> dict[str, str]:
        """{name: a sentence} of the real inputs in use outside the plausible range of a compressor's
        (declarations.INPUTS): the model still runs with them."""
        found = {}
        for declared in INPUTS:
            if declared.plausible is None or (declared.used_when and not getattr(self, declared.used_when)):
                continue
            value, (low, high) = getattr(self, declared.name), declared.plausible
            if math.isfinite(value) and not low <= value <= high:
                found[declared.name] = (f"input {declared.name} = {value:g} {declared.unit} is outside the plausible "
                                        f"range [{low:g}, {high:g}] {declared.unit} of a compressor's (docs/variables.md)")
        return found


if tuple(f.name for f in fields(Inputs)) != INPUT_NAMES:   # declarations.INPUTS: the kernel's order too
    raise ImportError(f"system.Inputs has the fields {[f.name for f in fields(Inputs)]}, declarations.INPUTS "
                      f"{list(INPUT_NAMES)}")


def default_inputs(params: Parameters) -> Inputs:
    """A parameter set's own input values: the mean torque its polytropic gas cycle needs, its suction
    pressure, its preload, its line pressures and suction temperature; the internal motor curve and gas."""
    g = params.gas
    return Inputs(crank_torque=GasCycle.from_parameters(params).mean_torque(), gas_pressure=g.suction_pressure,
                  preload_x=params.operation.preload_x, preload_y=params.operation.preload_y,
                  suction_pressure=g.suction_pressure, discharge_pressure=g.discharge_pressure,
                  suction_temperature=g.suction_temperature)


def bearing_from_parameters(params: Parameters, side: str) -> JournalBearing:
    """The `JournalBearing` of BEARING_NAMES' `side`, with its asperity contact."""
    b = vars(params.bearings)
    return JournalBearing(b[f"{side}_radius"], b[f"{side}_length"], b[f"{side}_clearance"], b["viscosity"],
                          b["model"], b["region"], AsperityContact.from_parameters(params, side), side)


class CompressorSystem:
    """Assembles the global system (paper eq. 13) for the Newmark integrator."""

    # central-difference step of the motor torque slope, as a fraction of the synchronous speed
    # (0.3 mrad/s here: the Kloss curve is smooth on that scale)
    MOTOR_SLOPE_STEP = 1e-6

    def __init__(self, params: Parameters) -> None:
        self.params = params
        self.mechanism = Mechanism.from_parameters(params)
        self.shaft = shaft_from_parameters(params)
        rotor = self.shaft.rotor
        self.bearings = tuple(bearing_from_parameters(params, side) for side in BEARING_NAMES)
        self.motor = InductionMotor.from_parameters(params)
        self.gas = GasCycle.from_parameters(params)
        self.inputs = default_inputs(params)   # the set's own input values until told otherwise
        # the polytropic cylinder's gas at the last accepted step (loads.GasCycle.after_step): pressure (Pa),
        # volume (m^3), volume rate (m^3/s); a list changed in place, one of the model's per-step quantities
        self.cylinder_gas = [params.gas.suction_pressure, self.gas.v_max, 0.0]
        # the real-gas cylinder (gas.model "real"), its gas at the last accepted step (declarations.CylinderGas)
        # and the lines' gas at the inputs (`apply_inputs`); the last solve of a step (equations)
        self.real_gas = params.gas.model == "real"
        self.cylinder_model = (RealGasCylinder.from_parameters(params, self.gas.leak_conductance) if self.real_gas
                               else None)
        self.ideal_gas = self.cylinder_model.gas if self.real_gas and self.cylinder_model.ideal_gas else None
        self.cylinder = [0.0] * len(CYLINDER_FIELDS)
        self.lines: Lines | None = None
        self._line_inputs = None
        self._cylinder_end: CylinderGas | None = None
        # what the cylinder and the shaft exchanged since the start (declarations.TOTAL_FIELDS) and the
        # shaft power at the last accepted step (W): the model's per-step quantities
        self.cylinder_totals = [0.0] * len(TOTAL_FIELDS)
        self.shaft_power = [0.0]
        self.ndof = rotor.ndof
        self.size = N_UNKNOWNS + self.ndof
        nodes = [getattr(self.shaft, f"{side}_node") for side in BEARING_NAMES]
        self.journal_dofs = [(rotor.dof(n, 0), rotor.dof(n, 1)) for n in nodes]
        self.crank_dofs = np.array([rotor.dof(self.shaft.crank_node, k) for k in range(4)])
        self.motor_dofs = (rotor.dof(self.shaft.motor_node, 0), rotor.dof(self.shaft.motor_node, 1))
        self.polar_inertia = (params.motor_rotor.polar_inertia + params.mechanism.crank_polar_inertia
                              + rotor.shaft_polar_inertia)
        # Newmark bookkeeping: X = (theta, q); z = (mechanism unknowns, q'')
        self.accel_index = np.concatenate(([I_THETA], N_UNKNOWNS + np.arange(self.ndof)))
        self.equation_rows = np.concatenate(([ROW_TORQUE], N_UNKNOWNS + np.arange(self.ndof)))
        clearance = min(bb.clearance for bb in self.bearings)
        span = params.shaft.upper_bearing_z - params.shaft.lower_bearing_z
        scale = np.empty(1 + self.ndof)
        scale[0] = clearance / params.mechanism.crank_radius
        scale[1:] = rotor.iterate_scale(clearance, span)
        self.scale = scale
        self._base = np.zeros((self.size, self.size))
        self._base[N_UNKNOWNS:, N_UNKNOWNS:] = rotor.mass
        n = 1 + self.ndof   # tangents act on X = (theta, q)
        self._tangent_stiffness = np.zeros((n, n))
        self._tangent_stiffness[1:, 1:] = rotor.stiffness
        self._tangent_damping = np.zeros((n, n))
        self._tangent_damping[1:, 1:] = rotor.damping
        self._tangent_gyro = np.zeros((n, n))
        self._tangent_gyro[1:, 1:] = rotor.gyroscopic
        self._journal_blocks = [np.ix_([1 + i, 1 + j], [1 + i, 1 + j]) for i, j in self.journal_dofs]
        self._stiff = rotor.stiffness
        self._damp = rotor.damping
        self._gyro = rotor.gyroscopic

    # ------------------------------------------------------------------ loads
    def torque(self, dtheta: float) -> float:
        """Shaft torque (N m): the input, or the motor curve at speed dtheta (rad/s)."""
        return self.inputs.crank_torque if self.inputs.use_torque_input else self.motor.torque(dtheta)

    def apply_inputs(self) -> None:
        """Put the inputs' line pressures into the polytropic cycle and, with the real gas, the lines' gas
        (cylinder.RealGasCylinder.lines: PropertyRangeError, an InputError, for a suction gas that is not
        superheated vapour of its table); only where they changed."""
        i = self.inputs
        key = (i.suction_pressure, i.discharge_pressure, i.suction_temperature)
        if key == self._line_inputs:
            return
        if self.real_gas:
            try:
                self.lines = self.cylinder_model.lines(key[0], key[2], key[1])
            except InputError as exc:
                raise InputError(f"inputs suction_pressure = {key[0]:g} Pa, suction_temperature = {key[2]:g} K, "
                                 f"discharge_pressure = {key[1]:g} Pa: {exc}") from exc
        self.gas.suction_pressure, self.gas.discharge_pressure = key[0], key[1]
        self._line_inputs = key

    def shell_pressure(self) -> float:
        """The pressure behind the piston (Pa): gas.shell_pressure, or with the real gas the suction
        line's (a low-side hermetic shell)."""
        return self.inputs.suction_pressure if self.real_gas else self.gas.shell_pressure

    def cylinder_pressure(self, kin: Kinematics) -> float:
        """Cylinder pressure (Pa) at the last accepted step's gas: the input, the polytrope from there at
        the actual piston position of the `Kinematics` kin (the crank-centre motion moves the piston
        too), or the real gas's."""
        if self.inputs.use_pressure_input:
            return self.inputs.gas_pressure
        if self.real_gas:
            return self.cylinder[CYLINDER_PRESSURE]
        return self.gas.pressure_on(self.cylinder_gas, self.gas.volume_at(kin.xb))

    def _step_pressure(self, t: float, kin: Kinematics, omega: float) -> float:
        """The cylinder pressure (Pa) at the end of a step to time t (s) with the mechanism at `kin` and
        crank speed omega (rad/s): the real gas is solved over the step (kept as the step's last solve)."""
        if self.real_gas:
            end = self.cylinder_model.advance(CylinderGas(*self.cylinder), self.gas.volume_at(kin.xb), omega, t,
                                              self.lines)
            self._cylinder_end = end
            if not self.inputs.use_pressure_input:
                return end.pressure
        return self.cylinder_pressure(kin)

    def gas_force(self, pressure: float) -> float:
        """Net gas force on the piston along X (N) at cylinder pressure `pressure` (Pa)."""
        return -(pressure - self.shell_pressure()) * self.gas.piston_area

    def _volume_and_rate(self, x, v) -> tuple[float, float]:
        """Cylinder volume (m^3) and its rate (m^3/s) at the state (x, v)."""
        kin = self.mechanism.kinematics(self.crank_state(x, v))
        return float(self.gas.volume_at(kin.xb)), float(self.gas.volume_rate(kin.dxb))

    def update_gas(self, t: float, x: np.ndarray, v: np.ndarray, h: float) -> None:
        """After an accepted step of h (s) ending at time t (s) at (x, v): the gas it ended with becomes
        the next step's (the real gas: the step's last solve), and the totals take the step (the
        trapezoidal rule: the indicated work on the volume difference, as the cylinder's energy balance)."""
        totals = self.cylinder_totals
        if self.real_gas:
            start, end = CylinderGas(*self.cylinder), self._cylinder_end
            if end is None or end.time != t:   # not solved at this step's end
                end = self.cylinder_model.advance(start, self._volume_and_rate(x, v)[0], float(v[0]), t, self.lines)
            suction, discharge = self.lines
            t_ = _TOTAL   # the valves' transfers over the step, as the balance took them
            totals[t_["suction_mass"]] += end.suction_step_mass
            totals[t_["discharge_mass"]] += end.discharge_step_mass
            totals[t_["leak_mass"]] += 0.5 * h * (start.leak_flow + end.leak_flow)
            totals[t_["suction_energy"]] += end.suction_step_energy
            totals[t_["discharge_energy"]] += end.discharge_step_energy
            totals[t_["leak_energy"]] += 0.5 * h * (start.leak_enthalpy_flow + end.leak_enthalpy_flow)
            totals[t_["heat"]] += 0.5 * h * (start.heat_flow + end.heat_flow)
            totals[t_["isentropic_work"]] += end.discharge_step_mass * (discharge.enthalpy - suction.enthalpy)
            totals[t_["suction_density_time"]] += h * suction.density
            totals[t_["discharge_pressure_time"]] += h * discharge.pressure
            p0, v0, p1, v1 = start.pressure, start.volume, end.pressure, end.volume
            self.cylinder[:] = end
            self.forget_guess()
        else:
            p0, v0 = self.cylinder_gas[0], self.cylinder_gas[1]
            self.cylinder_gas[:] = self.gas.after_step(self.cylinder_gas, *self._volume_and_rate(x, v), h)
            p1, v1 = self.cylinder_gas[0], self.cylinder_gas[1]
        totals[_TOTAL["indicated_work"]] -= 0.5 * (p0 + p1) * (v1 - v0)
        power = self.torque(float(v[0])) * float(v[0])
        totals[_TOTAL["shaft_work"]] += 0.5 * h * (self.shaft_power[0] + power)
        self.shaft_power[0] = power

    def inner_acceleration_change(self, t: float) -> float:
        """The largest |a_{n+1} - a_n| / scale over the Newmark DOFs the equations step within
        themselves, for the step ending at t (s): the reeds' lift accelerations over their
        `ReedValve.error_scale` (1/s^2), from the step's last solve; 0 without reeds."""
        end = self._cylinder_end
        if not (self.real_gas and self.cylinder_model.reeds) or end is None or end.time != t:
            return 0.0
        start = CylinderGas(*self.cylinder)
        suction, discharge = self.cylinder_model.valves
        return max(abs(end.suction_lift_acceleration - start.suction_lift_acceleration) / suction.error_scale,
                   abs(end.discharge_lift_acceleration - start.discharge_lift_acceleration) / discharge.error_scale)

    def forget_guess(self) -> None:
        """The real gas's Newton starts afresh (the explicit Euler step): at each accepted step and each
        advance, so that a step's result depends on its state alone."""
        if self.real_gas:
            self.cylinder_model.forget_guess()

    def start_gas(self, t: float, x: np.ndarray, v: np.ndarray) -> None:
        """The gas at the initial state (x, v) at time t (s): the ideal cycle's on the piston's stroke,
        or suction gas; no totals yet."""
        self.apply_inputs()
        volume, rate = self._volume_and_rate(x, v)
        self.cylinder_gas[:] = self.gas.start(volume, rate)
        if self.real_gas:
            self.cylinder[:] = self.cylinder_model.start(t, volume, self.lines, float(v[0]))
        self._cylinder_end = None
        self.cylinder_totals[:] = [0.0] * len(TOTAL_FIELDS)
        self.shaft_power[0] = self.torque(float(v[0])) * float(v[0])

    @property
    def journal_dof_list(self) -> tuple[int, int, int, int]:
        """The journals' shaft DOF indices: upper x, y, lower x, y."""
        return (*self.journal_dofs[0], *self.journal_dofs[1])

    def evaluate(self, x: np.ndarray, v: np.ndarray) -> Evaluation:
        """What the Python engine computes at X = x, V = v with the current inputs (the kernel's
        cf_outputs): the mechanism's and the gas's values and each bearing's `FilmValues`."""
        self.apply_inputs()
        kin = self.mechanism.kinematics(self.crank_state(x, v))
        q, dq, omega = x[1:], v[1:], v[0]
        pressure = self.cylinder_pressure(kin)
        films = tuple(brg.film(q[i], q[j], dq[i], dq[j], omega) for brg, (i, j) in zip(self.bearings, self.journal_dofs))
        gas = CylinderGas(*self.cylinder) if self.real_gas else _NO_GAS
        return Evaluation(piston_position=kin.xb, piston_velocity=kin.dxb, rod_angle=kin.alpha,
                          gas_force=self.gas_force(pressure), cylinder_pressure=pressure,
                          applied_torque=self.torque(omega), suction_mass_flow=gas.suction_flow,
                          discharge_mass_flow=gas.discharge_flow, leak_mass_flow=gas.leak_flow,
                          cylinder_temperature=gas.temperature, suction_valve_lift=gas.suction_lift,
                          discharge_valve_lift=gas.discharge_lift, films=films)

    def crank_state(self, x: np.ndarray, v: np.ndarray) -> CrankState:
        q, dq = x[1:], v[1:]
        cd = self.crank_dofs
        return CrankState(x[0], v[0], q[cd[0]], q[cd[1]], q[cd[2]], q[cd[3]],
                          dq[cd[0]], dq[cd[1]], dq[cd[2]], dq[cd[3]])

    def on_asperities(self, x: np.ndarray) -> bool:
        """Whether a journal touches its asperities at X = x."""
        q = x[1:]
        return any(brg.on_asperities(q[i], q[j]) for brg, (i, j) in zip(self.bearings, self.journal_dofs))

    def films(self, x: np.ndarray, v: np.ndarray) -> list[tuple[float, float, float]]:
        """Film force (fx, fy) on each journal and its friction torque (N m, against the rotation),
        in BEARING_NAMES order."""
        q, dq, omega = x[1:], v[1:], v[0]
        return [brg.loads(q[i], q[j], dq[i], dq[j], omega) for brg, (i, j) in zip(self.bearings, self.journal_dofs)]

    # ------------------------------------------------------------------ integrator interface
    def equations(self, t: float, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Global matrix and right-hand side at X = x, V = v (paper eq. 13)."""
        n0 = N_UNKNOWNS
        s = self.crank_state(x, v)
        kin = self.mechanism.kinematics(s)
        gas_force = self.gas_force(self._step_pressure(t, kin, s.dtheta))
        films = self.films(x, v)
        friction = sum(f[2] for f in films)   # its tangent (~2e-4 of the motor slope) stays out of the chord
        a_mm, a_mc, rhs_m, c_cm, rhs_c = self.mechanism.rows(
            s, kin, gas_force, self.torque(s.dtheta) - friction, self.polar_inertia)
        a = self._base.copy()      # shaft mass block, built once
        rhs = np.empty(self.size)
        a[:n0, :n0] = a_mm
        a[:n0, n0 + self.crank_dofs] = a_mc
        rhs[:n0] = rhs_m
        a[n0 + self.crank_dofs, :n0] = c_cm
        q, dq = x[1:], v[1:]
        fe = -(self._damp @ dq) - s.dtheta * (self._gyro @ dq) - self._stiff @ q
        fe[self.crank_dofs] += rhs_c
        for (i, j), (fx, fy, _) in zip(self.journal_dofs, films):
            fe[i] += fx + self.inputs.preload_x
            fe[j] += fy + self.inputs.preload_y
        mu = self.params.motor_rotor
        phase = s.theta + mu.unbalance_phase
        fe[self.motor_dofs[0]] += mu.unbalance * s.dtheta ** 2 * math.cos(phase)
        fe[self.motor_dofs[1]] += mu.unbalance * s.dtheta ** 2 * math.sin(phase)
        rhs[n0:] = fe
        return a, rhs

    def tangents(self, t: float, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tangent stiffness and damping of the right-hand side, -d rhs / dX and -d rhs / dV."""
        kt = self._tangent_stiffness.copy()      # shaft stiffness, built once
        ct = self._tangent_damping + v[0] * self._tangent_gyro
        h = self.MOTOR_SLOPE_STEP * self.motor.synchronous_speed
        if not self.inputs.use_torque_input:
            ct[0, 0] = -(self.motor.torque(v[0] + h) - self.motor.torque(v[0] - h)) / (2.0 * h)
        q, dq = x[1:], v[1:]
        for brg, (i, j), idx in zip(self.bearings, self.journal_dofs, self._journal_blocks):
            kb, cb = brg.jacobian(q[i], q[j], dq[i], dq[j], v[0])
            kt[idx] += kb
            ct[idx] += cb
            # the torque row has T - T_friction on its right: the asperity friction's slopes
            d_omega, d_x, d_y = brg.friction_slopes(q[i], q[j], v[0])
            ct[0, 0] += d_omega
            kt[0, 1 + i] += d_x
            kt[0, 1 + j] += d_y
        return kt, ct

    # ------------------------------------------------------------------ initial state
    def initial_conditions(self) -> tuple[np.ndarray, np.ndarray]:
        """X0, V0: crank at the initial angle and speed, journals at their static preload position
        (on film and asperities; at rest on the asperities alone)."""
        op = self.params.operation
        x0 = np.zeros(1 + self.ndof)
        v0 = np.zeros(1 + self.ndof)
        x0[0], v0[0] = op.initial_crank_angle, op.initial_speed
        pos = [brg.equilibrium(self.inputs.preload_x, self.inputs.preload_y, op.initial_speed)
               for brg in self.bearings]
        x0[1:] = self.rigid_line(pos[0], pos[1])
        return x0, v0

    def rigid_line(self, upper: tuple[float, float], lower: tuple[float, float]) -> np.ndarray:
        """Shaft coordinates of the rigid-body line through the journal positions upper = (x, y) and
        lower = (x, y) (m): at every physical node (x, y, rot_x, rot_y); a reduced shaft's boundary
        DOFs, modal coordinates 0."""
        rotor = self.shaft.rotor
        zu, zl = rotor.z[self.shaft.upper_node], rotor.z[self.shaft.lower_node]
        line = np.zeros(4 * len(rotor.z))
        for k, zk in enumerate(rotor.z):
            w = (zk - zl) / (zu - zl)
            px = lower[0] + w * (upper[0] - lower[0])
            py = lower[1] + w * (upper[1] - lower[1])
            line[4 * k: 4 * k + 4] = (px, py, -(upper[1] - lower[1]) / (zu - zl), (upper[0] - lower[0]) / (zu - zl))
        return rotor.rigid_coordinates(line)
