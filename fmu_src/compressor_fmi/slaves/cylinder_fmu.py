"""FMI 2.0 co-simulation adapter: the cylinder of the library (compressor.loads.GasCycle).

Polytropic compression and re-expansion with ideal suction and discharge valves and the leak past
the piston. The pressure is that at the end of a step from the last communication point to the
current inputs (loads.GasCycle.end_pressure: on the gas's polytrope, from where the piston turned if
a valve was open), evaluated when read (direct feedthrough); each doStep moves the gas to its inputs
(loads.GasCycle.after_step), so the gas is this FMU's state. The gas starts at the first doStep, from the
inputs the host has set by then (the ideal cycle's pressure on the piston's direction, GasCycle.start);
before, the pressure read is that start's. A position outside the stroke (e.g. a master's zero initial
value) is clamped to the stroke with a warning; a non-finite input, or a doStep at another time than
the FMU's or with a step that is not > 0, is an error (Discard).
"""
from __future__ import annotations

import math
from typing import Any

from pythonfmu.default_experiment import DefaultExperiment

from compressor import __version__
from compressor.errors import InputError
from compressor.interface import cylinder_variables
from compressor.loads import GasCycle
from compressor_fmi.guard import FeedthroughSlave, check_communication_point

GAS_STATE = "cylinder_gas"   # key of the gas (and its time) in the saved FMU state


class cylinder(FeedthroughSlave):  # noqa: N801 - the class name is the FMU's modelIdentifier
    author = "compressor-fmu developers"
    description = ("Compressor cylinder: polytropic gas with ideal valves and the leak past the piston "
                   "(piston motion in, gas pressure out)")
    version = __version__
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)

    variables = staticmethod(cylinder_variables)
    build = staticmethod(GasCycle.from_parameters)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        # loads.GasCycle's gas state (None until the first doStep), its time (s) and the step (s) from
        # there to the next communication point
        self._gas, self._gas_time, self._step = None, 0.0, 0.0

    def check(self, gas: GasCycle) -> None:
        x, v = self._values["piston_position"], self._values["piston_velocity"]
        if not (math.isfinite(x) and math.isfinite(v)):
            raise InputError(f"inputs piston_position = {x!r} m, piston_velocity = {v!r} m/s must be finite")

    def _volume_and_rate(self, gas):
        """The cylinder volume (m^3, clamped to the stroke) and its rate (m^3/s) of the inputs."""
        volume = min(max(gas.volume_at(self._values["piston_position"]), gas.v_clear), gas.v_max)
        return volume, gas.volume_rate(self._values["piston_velocity"])

    def evaluate(self, gas: GasCycle) -> float:
        volume, rate = self._volume_and_rate(gas)
        if self._gas is None:
            return gas.start(volume, rate)[0]
        return gas.end_pressure(self._gas, volume, rate, self._step)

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
        x, gas = self._values["piston_position"], self._object
        slack = 1e-12 * gas.swept   # the rounding of rc + l - x at the stroke ends (its start value): inside
        if ok and not gas.v_clear - slack <= gas.volume_at(x) <= gas.v_max + slack:
            self.log_warning(f"t = {current_time:.9g} s: piston_position {x!r} m lies outside the stroke; "
                             "the volume is clamped to it", "logInput")
        if ok:   # the gas from the last communication point to this one's inputs
            volume, rate = self._volume_and_rate(gas)
            self._gas = (gas.start(volume, rate) if self._gas is None
                         else gas.after_step(self._gas, volume, rate, current_time - self._gas_time))
            self._gas_time, self._step = current_time, step_size
        return ok

    def _get_fmu_state(self):
        return {**super()._get_fmu_state(), GAS_STATE: [self._gas, self._gas_time, self._step]}

    def _set_fmu_state(self, state):
        gas = state.get(GAS_STATE) if isinstance(state, dict) else None
        if not (isinstance(gas, list) and len(gas) == 3
                and (gas[0] is None or (isinstance(gas[0], list) and len(gas[0]) == 3))):
            self.report(InputError("the state's variables are not this FMU's"), "setFMUstate")
            return False
        values = dict(state)
        values.pop(GAS_STATE)
        if not super()._set_fmu_state(values):
            return False
        self._gas, self._gas_time, self._step = gas
        return True
