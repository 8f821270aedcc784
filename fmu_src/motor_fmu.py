"""FMI 2.0 co-simulation adapter: the induction motor of the library (compressor.loads.InductionMotor).

Stateless, direct feedthrough: torque = T(shaft_speed), evaluated when read.
"""
import math

from pythonfmu.default_experiment import DefaultExperiment

from compressor import __version__
from compressor.errors import InputError
from compressor.interface import motor_variables
from compressor.loads import InductionMotor
from compressor.parameters import load_parameters
from fmu_guard import GuardedSlave


class motor(GuardedSlave):  # noqa: N801 - the class name is the FMU's modelIdentifier
    author = "compressor-fmu developers"
    description = "2-pole induction motor, Kloss torque-speed curve (shaft speed in, torque out)"
    version = __version__
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.modelName = "motor"
        for var in motor_variables(self.models):
            if var.kind == "output":
                self.register_output(var, self._torque)
            else:
                self.register_value(var)
        self._motor = None
        self._failure = None
        self._last = 0.0

    def _torque(self):
        """Torque at the current input; the last valid value while the input is not finite."""
        speed = self._values["shaft_speed"]
        if self._motor is not None and math.isfinite(speed):
            self._last = self._motor.torque(speed)
        return self._last

    def exit_initialization_mode(self):
        try:
            params = load_parameters("table1", models=self.models).with_values(
                {var.key: self._values[var.name] for var in motor_variables(self.models) if var.key})
            self._motor = InductionMotor.from_parameters(params)
        except Exception as exc:
            self._failure = str(exc)
            self.report(exc, "initialization")

    def do_step(self, current_time, step_size):
        if self._failure:
            self.log_error(f"doStep refused: the instance did not initialise ({self._failure})")
            return False
        speed = self._values["shaft_speed"]
        if not math.isfinite(speed):
            self.report(InputError(f"input shaft_speed is not finite ({speed!r})"), f"doStep from t = {current_time:.9g} s")
            return False
        return True
