"""FMI 2.0 co-simulation adapter: the cylinder of the library (compressor.loads.GasCycle).

Polytropic compression and re-expansion with ideal suction and discharge valves: stateless, the
pressure follows from the volume (piston position) and the stroke direction (sign of the velocity),
evaluated when read (direct feedthrough). A position outside the stroke (e.g. a master's zero
initial value) is clamped to the stroke with a warning; a non-finite input is an error (Discard).
"""
import math

from pythonfmu.default_experiment import DefaultExperiment

from compressor import __version__
from compressor.errors import InputError
from compressor.interface import cylinder_variables
from compressor.loads import GasCycle
from compressor_fmi.guard import FeedthroughSlave


class cylinder(FeedthroughSlave):  # noqa: N801 - the class name is the FMU's modelIdentifier
    author = "compressor-fmu developers"
    description = "Compressor cylinder: polytropic gas with ideal valves (piston motion in, gas pressure out)"
    version = __version__
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)

    variables = staticmethod(cylinder_variables)
    build = staticmethod(GasCycle.from_parameters)

    def check(self, gas):
        x, v = self._values["piston_position"], self._values["piston_velocity"]
        if not (math.isfinite(x) and math.isfinite(v)):
            raise InputError(f"inputs piston_position = {x!r} m, piston_velocity = {v!r} m/s must be finite")

    def evaluate(self, gas):
        volume = min(max(gas.volume_at(self._values["piston_position"]), gas.v_clear), gas.v_max)
        return gas.pressure_at(volume, self._values["piston_velocity"] > 0.0)

    def do_step(self, current_time, step_size):
        ok = super().do_step(current_time, step_size)
        x, gas = self._values["piston_position"], self._object
        slack = 1e-12 * gas.swept   # the rounding of rc + l - x at the stroke ends (its start value): inside
        if ok and not gas.v_clear - slack <= gas.volume_at(x) <= gas.v_max + slack:
            self.log_warning(f"t = {current_time:.9g} s: piston_position {x!r} m lies outside the stroke; "
                             "the volume is clamped to it", "logInput")
        return ok
