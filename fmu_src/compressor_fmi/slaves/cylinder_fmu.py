"""FMI 2.0 co-simulation adapter: the cylinder of the library (compressor.loads.GasCycle, compressor.cylinder).

gas_model "polytropic": polytropic compression and re-expansion with ideal suction and discharge
valves and the leak past the piston. The pressure is that at the end of a step from the last
communication point to the current inputs (loads.GasCycle.end_pressure: on the gas's polytrope, from
where the piston turned if a valve was open); each doStep moves the gas to its inputs
(loads.GasCycle.after_step).

gas_model "real": the real-gas control volume (cylinder.RealGasCylinder) with the set's valves, heat
and leak, and the lines of the inputs suction_pressure, suction_temperature and discharge_pressure. The
outputs are those at the end of the step from the last communication point to the current inputs, in
steps of at most the set's integrator.max_step with the volume linear in time between the two points
(RealGasCylinder.advance_over); each doStep takes that end as the gas.

Either way the outputs are evaluated when read (direct feedthrough; the FMU's binary keeps no copy of
them), the doStep takes the solve of the outputs read at its inputs, and the gas is this FMU's state. It
starts at the first doStep, from the inputs the host has set by then (the polytrope: the ideal cycle's
pressure on the piston's direction, GasCycle.start; the real gas: suction gas at rest valves); before,
the outputs are that start's. A position outside the stroke (e.g. a master's zero initial value) is
clamped to the stroke with a warning; a non-finite input, a suction pressure above the discharge
pressure, a suction gas outside its refrigerant's table, or a doStep at another time than the FMU's or
with a step that is not > 0, is an error (Discard).
"""
from __future__ import annotations

import math
from typing import Any, NamedTuple

from pythonfmu.default_experiment import DefaultExperiment

from compressor import __version__
from compressor.cylinder import Lines, RealGasCylinder
from compressor.declarations import CylinderGas
from compressor.errors import ConvergenceError, InputError
from compressor.interface import CYLINDER_INPUTS, cylinder_variables
from compressor.loads import GasCycle
from compressor.parameters import Parameters
from compressor_fmi.guard import FeedthroughSlave, check_communication_point

GAS_STATE = "cylinder_gas"   # key of the gas (and its time) in the saved FMU state


class Cylinder(NamedTuple):
    """The library objects of a cylinder.fmu: the polytropic cycle (its volumes too), the real gas (or
    None) and its step (s)."""

    cycle: GasCycle
    real: RealGasCylinder | None
    max_step: float


def _build(params: Parameters) -> Cylinder:
    cycle = GasCycle.from_parameters(params)
    real = RealGasCylinder.from_parameters(params, cycle.leak_conductance) if params.gas.model == "real" else None
    return Cylinder(cycle, real, params.integrator.max_step)


class cylinder(FeedthroughSlave):  # noqa: N801 - the class name is the FMU's modelIdentifier
    author = "compressor-fmu developers"
    description = ("Compressor cylinder: polytropic gas with ideal valves, or the real-gas control volume with "
                   "reed or ideal valves, and the leak past the piston (piston motion and lines in, gas out)")
    version = __version__
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)

    variables = staticmethod(cylinder_variables)
    build = staticmethod(_build)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        # the gas state (GasCycle's list, or a CylinderGas; None until the first doStep), its time (s)
        # and the step (s) from there to the next communication point
        self._gas, self._gas_time, self._step = None, 0.0, 0.0
        self._lines = (None, None)   # (the inputs they are of, cylinder.Lines)
        self._end = (None, None)     # (the values, state revision and object it is of, the real gas's end)

    def cached_outputs(self) -> tuple[int, ...]:
        """None: the outputs are evaluated when read. A cached copy would be evaluated at the end of
        every doStep, at inputs a master mostly sets anew before it reads: for the real gas a solve
        of the communication step thrown away."""
        return ()

    def check(self, obj: Cylinder) -> None:
        names = ("piston_position", "piston_velocity", *CYLINDER_INPUTS, "crank_speed")
        bad = [f"{n} = {self._values[n]!r}" for n in names if not math.isfinite(self._values[n])]
        if bad:
            raise InputError(f"inputs {', '.join(bad)} must be finite")
        ps, pd = self._values["suction_pressure"], self._values["discharge_pressure"]
        if not 0.0 < ps <= pd:
            raise InputError(f"inputs suction_pressure = {ps!r} Pa and discharge_pressure = {pd!r} Pa: the suction "
                             "pressure must be > 0 and at most the discharge pressure")
        if obj.real is not None:
            self._lines_of(obj)

    def _lines_of(self, obj: Cylinder) -> Lines:
        """The lines' gas at the current inputs (InputError for a suction gas outside the table)."""
        inputs = tuple(self._values[n] for n in ("suction_pressure", "suction_temperature", "discharge_pressure"))
        key = (id(obj), inputs)   # of this library object: a restored state may bring another refrigerant
        if self._lines[0] != key:
            try:
                self._lines = (key, obj.real.lines(*inputs))
            except InputError as exc:
                raise InputError(f"inputs suction_pressure = {inputs[0]:g} Pa, suction_temperature = {inputs[1]:g} K, "
                                 f"discharge_pressure = {inputs[2]:g} Pa: {exc}") from exc
        return self._lines[1]

    def _volume_and_rate(self, cycle: GasCycle) -> tuple[float, float]:
        """The cylinder volume (m^3, clamped to the stroke) and its rate (m^3/s) of the inputs."""
        volume = min(max(cycle.volume_at(self._values["piston_position"]), cycle.v_clear), cycle.v_max)
        return volume, cycle.volume_rate(self._values["piston_velocity"])

    def _lines_in_cycle(self, cycle: GasCycle) -> None:
        cycle.suction_pressure = self._values["suction_pressure"]
        cycle.discharge_pressure = self._values["discharge_pressure"]

    def _real_end(self, obj: Cylinder) -> CylinderGas:
        """The real gas at the end of the step to the current inputs (or the start's before the first):
        solved once for the values and the state it is of, so that the doStep after the outputs were
        read at its inputs (a master's feedthrough) takes that solve instead of repeating it."""
        key = (tuple(self._values.values()), self._revision, id(obj))
        if self._end[0] == key:
            return self._end[1]
        volume, _ = self._volume_and_rate(obj.cycle)
        lines, omega = self._lines_of(obj), self._values["crank_speed"]
        if self._gas is None:
            end = obj.real.start(self._gas_time, volume, lines, omega)
        else:
            end = obj.real.advance_over(self._gas, volume, omega, self._gas_time + self._step, lines, obj.max_step)
        self._end = (key, end)
        return end

    def evaluate(self, obj: Cylinder) -> dict[str, float]:
        if obj.real is not None:
            end = self._real_end(obj)
            return {"gas_pressure": end.pressure, "suction_mass_flow": end.suction_flow,
                    "discharge_mass_flow": end.discharge_flow, "leak_mass_flow": end.leak_flow,
                    "cylinder_temperature": end.temperature, "suction_valve_lift": end.suction_lift,
                    "discharge_valve_lift": end.discharge_lift}
        cycle = obj.cycle
        self._lines_in_cycle(cycle)
        volume, rate = self._volume_and_rate(cycle)
        pressure = cycle.start(volume, rate)[0] if self._gas is None else cycle.end_pressure(self._gas, volume, rate,
                                                                                              self._step)
        return {"gas_pressure": pressure, **{name: 0.0 for name in self._last if name != "gas_pressure"}}

    def setup_experiment(self, start_time: float, stop_time: float | None = None,
                         tolerance: float | None = None) -> None:
        self._gas_time = start_time

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self._object is None:
            self.log_error("doStep refused: the instance is not initialised")
            return False
        try:
            check_communication_point(current_time, step_size, self._gas_time + self._step)
        except InputError as exc:
            self.report(exc, "doStep")
            return False
        ok = super().do_step(current_time, step_size)
        x, obj = self._values["piston_position"], self._object
        cycle = obj.cycle
        slack = 1e-12 * cycle.swept   # the rounding of rc + l - x at the stroke ends (its start value): inside
        if ok and not cycle.v_clear - slack <= cycle.volume_at(x) <= cycle.v_max + slack:
            self.log_warning(f"t = {current_time:.9g} s: piston_position {x!r} m lies outside the stroke; "
                             "the volume is clamped to it", "logInput")
        if not ok:
            return False
        try:   # the gas from the last communication point to this one's inputs
            if obj.real is not None:
                gas = self._real_end(obj)
            else:
                self._lines_in_cycle(cycle)
                volume, rate = self._volume_and_rate(cycle)
                gas = (cycle.start(volume, rate) if self._gas is None
                       else cycle.after_step(self._gas, volume, rate, current_time - self._gas_time))
        except InputError as exc:   # a gas state outside its table
            self.report(exc, f"doStep from t = {current_time:.9g} s")
            return False
        except (ValueError, ArithmeticError) as exc:   # the gas's solve failed over the communication step
            self.report(ConvergenceError(f"the cylinder's gas: {exc}"), f"doStep from t = {current_time:.9g} s")
            return False
        self._gas, self._gas_time, self._step = gas, current_time, step_size
        self._revision += 1
        return True

    def _get_fmu_state(self):
        gas = list(self._gas) if self._gas is not None else None
        return {**super()._get_fmu_state(), GAS_STATE: [gas, self._gas_time, self._step]}

    def _set_fmu_state(self, state):
        gas = state.get(GAS_STATE) if isinstance(state, dict) else None
        if not (isinstance(gas, list) and len(gas) == 3
                and (gas[0] is None or (isinstance(gas[0], list) and len(gas[0]) in (3, len(CylinderGas._fields))))):
            self.report(InputError("the state's variables are not this FMU's"), "setFMUstate")
            return False
        kept = self._get_fmu_state()
        values = dict(state)
        values.pop(GAS_STATE)
        if not super()._set_fmu_state(values):
            return False
        saved = gas[0]
        real = self._object is not None and self._object.real is not None
        if saved is not None and (len(saved) == len(CylinderGas._fields)) != real:
            self._set_fmu_state(kept)
            self.report(InputError("the state's gas is not of this instance's gas model"), "setFMUstate")
            return False
        self._gas = CylinderGas(*saved) if saved is not None and real else saved
        self._gas_time, self._step = gas[1], gas[2]
        self._revision += 1
        return True
