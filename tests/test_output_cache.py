"""The binary's copy of the outputs (fmi2/python_core.c, runtime.py): fmi2GetReal of outputs is
answered from the values the slave handed over after its last successful exitInitializationMode,
doStep or setFMUstate, and from the slave's getters after anything else (a setter, a failed step),
so that a host reads what the getters say, bit for bit, with or without the copy.

In this process the FMUs share the host's compressor_fmi (the same files), so counting the calls of
GuardedSlave.get_real (patched before the instance is made) shows which reads entered Python.
"""
import math

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from compressor.loads import InductionMotor
from compressor.parameters import load_parameters
from compressor_fmi import guard
from compressor_fmi.runtime import NO_CACHE


@pytest.fixture
def python_reads(monkeypatch):
    """The number of fmi2GetReal calls that reached a slave's getters, counted from here on."""
    count = [0]
    original = guard.GuardedSlave.get_real

    def counted(self, vrs):
        count[0] += 1
        return original(self, vrs)

    monkeypatch.setattr(guard.GuardedSlave, "get_real", counted)
    return count


class Run:
    """One instance of an FMU through fmpy's FMU2Slave, its value references by name."""

    def __init__(self, path, name="cache", start=None):
        md = read_model_description(path)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
        self.t = 0.0
        self.fmu.instantiate()
        for name, value in (start or {}).items():
            setter = self.fmu.setBoolean if isinstance(value, bool) else self.fmu.setReal
            setter([self.vr[name]], [value])
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def read(self, names=None):
        return self.fmu.getReal(self.outputs if names is None else [self.vr[n] for n in names])

    def step(self, h=1e-3, t=None):
        """The status of a doStep from the current time (or `t`)."""
        try:
            self.fmu.doStep(self.t if t is None else t, h)
        except FMICallException as exc:
            return exc.status
        self.t += h
        return 0

    def get_state(self):
        return self.fmu.getFMUstate(), self.t

    def set_state(self, saved):
        self.fmu.setFMUstate(saved[0])
        self.t = saved[1]

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def scenario(path):
    """Reads after steps, after a restored state, around a setter and a refused step."""
    run = Run(path, start={"use_torque_input": True})
    seen = {"initial": run.read()}
    for k in range(3):
        run.step()
        seen[f"step {k}"] = run.read()
    state = run.get_state()
    run.step()
    run.set_state(state)
    seen["restored"] = run.read()
    run.fmu.setReal([run.vr["crank_torque"]], [2.5])
    seen["after setReal"] = run.read()
    run.step()
    seen["stepped with 2.5 N.m"] = run.read()
    run.fmu.setReal([run.vr["crank_torque"]], [math.nan])
    seen["discard status"] = [run.step()]
    seen["after discard"] = run.read()
    run.fmu.setReal([run.vr["crank_torque"]], [2.5])
    run.step()
    seen["stepped again"] = run.read()
    run.fmu.freeFMUstate(state[0])
    run.free()
    return seen


def test_reads_with_and_without_the_copy_are_bit_identical(fmu_path, monkeypatch):
    cached = scenario(fmu_path)
    monkeypatch.setenv(NO_CACHE, "1")
    assert scenario(fmu_path) == cached
    assert cached["discard status"] == [2]
    assert cached["after discard"] == cached["stepped with 2.5 N.m"]   # the last valid outputs


def test_reads_after_a_step_do_not_enter_python(fmu_path, python_reads):
    run = Run(fmu_path)
    first = run.read()                  # after exitInitializationMode
    for _ in range(5):
        run.step()
        run.read()
        run.read(["crank_speed", "upper_h_min"])
    assert python_reads[0] == 0
    assert first != run.read()
    run.fmu.getReal([run.vr["upper_clearance"]])          # a parameter: the getters
    run.fmu.getReal([run.vr["crank_speed"], run.vr["oil_viscosity"]])   # mixed: the getters
    assert python_reads[0] == 2
    run.free()


def test_with_the_copy_off_every_read_enters_python(fmu_path, python_reads, monkeypatch):
    monkeypatch.setenv(NO_CACHE, "1")
    run = Run(fmu_path)
    run.step()
    run.read()
    assert python_reads[0] == 1
    run.free()


def test_after_set_fmu_state_the_outputs_are_the_restored_states(fmu_path, python_reads):
    run = Run(fmu_path)
    for _ in range(3):
        run.step()
    state = run.get_state()
    at_state = run.read()
    blob = run.fmu.serializeFMUstate(state[0])
    for _ in range(4):
        run.step()
    later = run.read()
    assert later != at_state
    run.set_state(state)
    assert run.read() == at_state
    run.step()
    run.read()
    restored = run.fmu.deSerializeFMUstate(blob)
    run.set_state((restored, state[1]))
    assert run.read() == at_state
    assert python_reads[0] == 0         # refreshed by setFMUstate itself
    assert run.step() == 0 and run.read() != at_state
    for saved in (state[0], restored):
        run.fmu.freeFMUstate(saved)
    run.free()


def test_a_setter_makes_reads_ask_the_getters_until_the_next_step(fmu_path, python_reads):
    """applied_torque has no direct feedthrough (the modelDescription's dependencies=""): after a
    setReal of crank_torque it is still the last step's, as the getters say, and the new torque
    after the step."""
    run = Run(fmu_path, start={"use_torque_input": True})
    run.step()
    before = run.read(["applied_torque"])
    run.fmu.setReal([run.vr["crank_torque"]], [3.25])
    assert run.read(["applied_torque"]) == before
    assert python_reads[0] == 1
    run.step()
    assert run.read(["applied_torque"]) == [3.25]
    assert python_reads[0] == 1
    run.free()


def test_a_feedthrough_output_follows_its_input_before_the_next_step(system_dir, python_reads):
    curve = InductionMotor.from_parameters(load_parameters("table1"))
    run = Run(str(system_dir / "motor.fmu"))
    run.step()
    speed = curve.synchronous_speed * 0.97
    run.fmu.setReal([run.vr["shaft_speed"]], [speed])
    assert run.read(["torque"]) == [curve.torque(speed)]          # before doStep
    run.step()
    assert run.read(["torque"]) == [curve.torque(speed)]
    assert python_reads[0] == 1                                   # after the step: the copy
    run.free()


def test_after_a_refused_step_the_outputs_are_the_last_valid_ones_from_the_getters(fmu_path, python_reads):
    """A doStep at the wrong time (nothing set before it) is a Discard: the copy is stale, and reads
    go to the getters, which give the last valid outputs (docs/fmu.md)."""
    run = Run(fmu_path)
    run.step()
    valid = run.read()
    assert run.step(t=0.5) == 2           # fmi2Discard
    assert python_reads[0] == 0
    assert run.read() == valid
    assert python_reads[0] == 1
    assert run.step() == 0                                         # goes on from the valid state
    assert run.read() != valid
    assert python_reads[0] == 1
    run.free()


def test_a_cylinder_copy_is_the_getters(system_dir, monkeypatch):
    """The companion whose output is direct feedthrough of two inputs, with and without the copy."""
    def trace():
        run = Run(str(system_dir / "cylinder.fmu"))
        rows = []
        for x, v in ((0.05, 1.0), (0.04, -1.0), (math.nan, 1.0), (0.045, 0.5)):
            run.fmu.setReal([run.vr["piston_position"], run.vr["piston_velocity"]], [x, v])
            rows.append(run.read())
            rows.append([run.step()])
            rows.append(run.read())
        run.free()
        return rows

    cached = trace()
    monkeypatch.setenv(NO_CACHE, "1")
    assert trace() == cached
    assert cached[7] == [2]              # the NaN position: a Discard
