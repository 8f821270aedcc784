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
from compressor.parameters import load_parameters
from fmu_guard import GuardedSlave


class cylinder(GuardedSlave):  # noqa: N801 - the class name is the FMU's modelIdentifier
    author = "compressor-fmu developers"
    description = "Compressor cylinder: polytropic gas with ideal valves (piston motion in, gas pressure out)"
    version = __version__
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.modelName = "cylinder"
        for var in cylinder_variables(self.models):
            if var.kind == "output":
                self.register_output(var, self._pressure)
            else:
                self.register_value(var)
        self._gas = None
        self._failure = None
        self._last = 0.0

    def _volume(self):
        """Cylinder volume (m^3) at the current input, clamped to the stroke; InputError if not finite."""
        x, v = self._values["piston_position"], self._values["piston_velocity"]
        if not (math.isfinite(x) and math.isfinite(v)):
            raise InputError(f"inputs piston_position = {x!r} m, piston_velocity = {v!r} m/s must be finite")
        return min(max(self._gas.volume_at(x), self._gas.v_clear), self._gas.v_max)

    def _pressure(self):
        """Pressure at the current input; the last valid value while the input is not finite."""
        if self._gas is not None:
            try:
                self._last = self._gas.pressure_at(self._volume(), self._values["piston_velocity"] > 0.0)
            except InputError:
                pass
        return self._last

    def exit_initialization_mode(self):
        try:
            params = load_parameters("table1", models=self.models).with_values(
                {var.key: self._values[var.name] for var in cylinder_variables(self.models) if var.key})
            self._gas = GasCycle.from_parameters(params)
        except Exception as exc:
            self._failure = str(exc)
            self.report(exc, "initialization")

    def do_step(self, current_time, step_size):
        if self._failure:
            self.log_error(f"doStep refused: the instance did not initialise ({self._failure})")
            return False
        try:
            self._volume()
        except InputError as exc:
            self.report(exc, f"doStep from t = {current_time:.9g} s")
            return False
        x = self._values["piston_position"]
        if not self._gas.v_clear <= self._gas.volume_at(x) <= self._gas.v_max:
            self.log_warning(f"t = {current_time:.9g} s: piston_position {x!r} m lies outside the stroke; "
                             "the volume is clamped to it", "logInput")
        return True
