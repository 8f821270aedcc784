"""A small co-simulation master on fmpy's FMU2Slave API for compressor + motor + cylinder.

Fixed communication step H, Gauss-Seidel order: the compressor steps first with the torque and
pressure computed from its state at the start of the step (zero-order hold); then the motor and
the cylinder (direct feedthrough; the cylinder's gas advances at its doStep) take the compressor's new speed and piston motion and
give the inputs of the next step. Before each compressor step its FMU state is saved; a step the
compressor rejects (fmi2Discard: no convergence, contact) is retried from the saved state with half
the step, and the step grows back to H afterwards. Inputs are consistent at the start: the motor
and cylinder are evaluated on the compressor's initial outputs before the first step.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

if TYPE_CHECKING:
    from os import PathLike

RECORDED = ("crank_angle_total", "crank_speed", "piston_position", "upper_x", "upper_y", "lower_x", "lower_y",
            "upper_h_min_step", "upper_p_max_step", "lower_h_min_step", "gas_force", "applied_torque",
            "cylinder_pressure")


class Component:
    """One FMU instance with its value references."""

    def __init__(self, path: str | PathLike[str], name: str, booleans: Mapping[str, bool] | None = None,
                 integers: Mapping[str, int] | None = None) -> None:
        """Instantiated and initialised, with Boolean and Integer (an Enumeration's) parameters set before."""
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        for key, value in (booleans or {}).items():
            self.fmu.setBoolean([self.vr[key]], [value])
        for key, value in (integers or {}).items():
            self.fmu.setInteger([self.vr[key]], [value])
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def get(self, *names: str) -> list[float]:
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, **values: float) -> None:
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def free(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


class GaussSeidelMaster:
    """compressor.fmu driven by motor.fmu (torque from speed) and cylinder.fmu (pressure from piston motion)."""

    def __init__(self, compressor: str | PathLike[str], motor: str | PathLike[str],
                 cylinder: str | PathLike[str]) -> None:
        self.compressor = Component(compressor, "compressor", {"use_torque_input": True, "use_pressure_input": True})
        self.motor = Component(motor, "motor")
        self.cylinder = Component(cylinder, "cylinder")
        self.rejected = 0
        self._exchange()

    def _exchange(self):
        """Compressor outputs -> motor and cylinder inputs -> compressor inputs (direct feedthrough)."""
        speed, position, velocity = self.compressor.get("crank_speed", "piston_position", "piston_velocity")
        self.motor.set(shaft_speed=speed)
        self.cylinder.set(piston_position=position, piston_velocity=velocity, crank_speed=speed)
        (torque,) = self.motor.get("torque")
        (pressure,) = self.cylinder.get("gas_pressure")
        self.compressor.set(crank_torque=torque, gas_pressure=pressure)

    def _step_compressor(self, t, h, min_step):
        """Step the compressor from t by h, halving from a saved state on rejection; returns the step done."""
        fmu = self.compressor.fmu
        while True:
            state = fmu.getFMUstate()
            try:
                fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                fmu.freeFMUstate(state)
                return h
            except FMICallException:
                fmu.setFMUstate(state)
                fmu.freeFMUstate(state)
                self.rejected += 1
                h *= 0.5
                if h < min_step:
                    raise RuntimeError(f"compressor rejected the step at t = {t:.9g} s down to {h:.3g} s")

    def run(self, stop_time: float, step: float, min_step: float = 1e-7,
            names: Sequence[str] = RECORDED) -> np.ndarray:
        """Co-simulate to stop_time (s) with communication step `step` (s); a structured array of `names`."""
        rows = [(0.0, *self.compressor.get(*names))]
        t, h = 0.0, step
        while t < stop_time - 1e-12:
            done = self._step_compressor(t, min(h, stop_time - t), min_step)
            for other in (self.motor, self.cylinder):
                other.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=done)
            t += done
            self._exchange()
            rows.append((t, *self.compressor.get(*names)))
            h = min(step, 2.0 * done)
        return np.array(rows, dtype=[("time", float)] + [(n, float) for n in names])

    def free(self) -> None:
        for c in (self.compressor, self.motor, self.cylinder):
            c.free()
