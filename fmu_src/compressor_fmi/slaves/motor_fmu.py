"""FMI 2.0 co-simulation adapter: the induction motor of the library (compressor.loads.InductionMotor).

Stateless, direct feedthrough: torque = T(shaft_speed), evaluated when read.
"""
from __future__ import annotations

import math

from pythonfmu.default_experiment import DefaultExperiment

from compressor import __version__
from compressor.errors import InputError
from compressor.interface import motor_variables
from compressor.loads import InductionMotor
from compressor_fmi.guard import FeedthroughSlave


class motor(FeedthroughSlave):  # noqa: N801 - the class name is the FMU's modelIdentifier
    author = "compressor-fmu developers"
    description = ("2-pole single-phase induction motor: run winding and start winding torque-speed curves "
                   "(shaft speed in, torque out)")
    version = __version__
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)

    variables = staticmethod(motor_variables)
    build = staticmethod(InductionMotor.from_parameters)

    def check(self, curve: InductionMotor) -> None:
        speed = self._values["shaft_speed"]
        if not math.isfinite(speed):
            raise InputError(f"input shaft_speed is not finite ({speed!r})")

    def evaluate(self, curve: InductionMotor) -> dict[str, float]:
        return {"torque": curve.torque(self._values["shaft_speed"])}
