"""The system compressor + motor + cylinder: companion FMUs, SSP, the co-simulation master."""
import json
import math
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd
from fmpy.validation import validate_fmu

from compressor.interface import cylinder_variables
from compressor.loads import GasCycle, InductionMotor
from compressor.parameters import load_parameters

from compressor.results import last_revolution_summary
from compressor_hosts.cosim_master import Component, GaussSeidelMaster

ROOT = Path(__file__).resolve().parents[1]

PARAMS = load_parameters("table1")


def test_every_built_fmu_validates_and_the_ssp_reads(system_dir):
    for name in ("compressor", "motor", "cylinder"):
        assert validate_fmu(str(system_dir / f"{name}.fmu")) == [], name
    ssd = read_ssd(str(system_dir / "compressor_system.ssp"))   # validates against the SSP schema
    assert {c.name for c in ssd.system.elements} == {"compressor", "motor", "cylinder"}
    assert len(ssd.system.connections) == 6   # speed and torque, piston motion (3: its speed for the heat), pressure


def test_motor_fmu_is_the_library_torque_speed_curve(system_dir):
    motor = Component(str(system_dir / "motor.fmu"), "motor")
    curve = InductionMotor.from_parameters(PARAMS)
    for speed in (0.0, 150.0, 290.0, 311.0, 314.0, 320.0):
        motor.set(shaft_speed=speed)
        assert motor.get("torque")[0] == pytest.approx(curve.torque(speed), rel=1e-14, abs=1e-14)
    motor.free()


def test_cylinder_fmu_is_the_librarys_gas_stepped_at_its_communication_points(system_dir):
    """cylinder.fmu along the nominal kinematics at 300 rad/s, 1 deg per communication step over a
    revolution from 17 deg past bottom dead centre: after each doStep its pressure at the next inputs
    is the library's gas at the end of a step there (GasCycle.start at the first doStep's inputs,
    after_step at each later one, then end_pressure) within 1e-12, with the leak (table1's gap); on
    those kinematics without the leak that gas is the ideal cycle (test_model)."""
    cylinder = Component(str(system_dir / "cylinder.fmu"), "cylinder")
    gas = GasCycle.from_parameters(PARAMS)
    rc, l = PARAMS.mechanism.crank_radius, PARAMS.mechanism.rod_length  # noqa: E741
    omega, h = 300.0, math.radians(1.0) / 300.0

    def piston(theta):
        s, c = math.sin(theta), math.cos(theta)
        root = math.sqrt(l ** 2 - (rc * s) ** 2)
        return rc * c + root, (-rc * s - rc ** 2 * s * c / root) * omega

    state, pressures = None, []
    for k in range(361):
        x, v = piston(math.pi + 0.3 + omega * h * k)
        if k:
            cylinder.set(piston_position=x, piston_velocity=v)
            expected = gas.end_pressure(state, gas.volume_at(x), -gas.piston_area * v, h)
            assert cylinder.get("gas_pressure")[0] == pytest.approx(expected, rel=1e-12)
            pressures.append(expected)
        cylinder.set(piston_position=x, piston_velocity=v)
        cylinder.fmu.doStep(currentCommunicationPoint=h * k, communicationStepSize=h)
        volume, rate = gas.volume_at(x), -gas.piston_area * v
        state = gas.start(volume, rate) if state is None else gas.after_step(state, volume, rate, h)
    assert max(pressures) == PARAMS.gas.discharge_pressure and min(pressures) == PARAMS.gas.suction_pressure
    cylinder.free()


def test_cylinder_fmus_real_gas_is_the_librarys_stepped_within_each_communication_step(system_dir):
    """gas_model "real" with reed valves along the nominal kinematics at 300 rad/s, 2 deg per
    communication step (116 us, three internal steps of at most max_step) over a revolution: after each
    doStep its outputs at the next inputs are the library's RealGasCylinder.advance_over from the gas of
    the last point (RealGasCylinder.start at the first doStep's inputs) within 1e-10: the Newton solves
    stop at a residual of 1e-12, and their first iterates (the last solve's) follow each caller's own
    history; the reeds open and the gas is pumped (the mean discharge flow over the revolution positive)."""
    from compressor.cylinder import RealGasCylinder
    params = PARAMS.replace(gas__model="real", valves__model="reed")
    items = {v.name: v for v in cylinder_variables()}
    cylinder = Component(str(system_dir / "cylinder.fmu"), "cylinder",
                         integers={name: items[name].item_value(item) for name, item in (("gas_model", "real"),
                                                                                         ("valves", "reed"))})
    gas = GasCycle.from_parameters(params)
    real = RealGasCylinder.from_parameters(params, gas.leak_conductance)
    lines = real.lines(params.gas.suction_pressure, params.gas.suction_temperature, params.gas.discharge_pressure)
    rc, l = params.mechanism.crank_radius, params.mechanism.rod_length  # noqa: E741
    omega, h = 300.0, math.radians(2.0) / 300.0
    state, flows, lifts = None, [], []
    for k in range(181):
        theta = math.pi + omega * h * k
        x = rc * math.cos(theta) + math.sqrt(l ** 2 - (rc * math.sin(theta)) ** 2)
        cylinder.set(piston_position=x, piston_velocity=0.0, crank_speed=omega)
        if k:
            expected = real.advance_over(state, gas.volume_at(x), omega, h * k, lines, params.integrator.max_step)
            assert cylinder.get("gas_pressure")[0] == pytest.approx(expected.pressure, rel=1e-10)
            assert cylinder.get("discharge_valve_lift")[0] == pytest.approx(expected.discharge_lift, rel=1e-10, abs=1e-14)
            flows.append(cylinder.get("discharge_mass_flow")[0])
            lifts.append(cylinder.get("suction_valve_lift")[0])
        cylinder.fmu.doStep(currentCommunicationPoint=h * k, communicationStepSize=h)
        state = (real.start(0.0, gas.volume_at(x), lines, omega) if state is None
                 else real.advance_over(state, gas.volume_at(x), omega, h * k, lines, params.integrator.max_step))
    assert np.mean(flows) > 0.0 and max(lifts) > 0.0
    cylinder.free()


def test_cylinder_fmus_real_gas_is_solved_once_per_communication_step(system_dir, monkeypatch):
    """A master that reads the outputs at the inputs it set (feedthrough), then steps: one solve of the
    communication step (RealGasCylinder.advance_over, counted in this process, which the FMU's Python
    shares), taken by the doStep too, and none again while the values and the state stay."""
    from compressor.cylinder import RealGasCylinder
    calls = []
    solve = RealGasCylinder.advance_over
    monkeypatch.setattr(RealGasCylinder, "advance_over", lambda self, *a, **k: calls.append(1) or solve(self, *a, **k))
    items = {v.name: v for v in cylinder_variables()}
    cylinder = Component(str(system_dir / "cylinder.fmu"), "cylinder",
                         integers={name: items[name].item_value(item) for name, item in (("gas_model", "real"),
                                                                                         ("valves", "reed"))})
    h, counts = 1e-4, []
    for k in range(5):
        cylinder.set(piston_position=0.02 - 1e-4 * k, piston_velocity=-1.0, crank_speed=300.0)
        before = len(calls)
        cylinder.get("gas_pressure")
        cylinder.get("discharge_mass_flow")
        cylinder.fmu.doStep(currentCommunicationPoint=h * k, communicationStepSize=h)
        counts.append(len(calls) - before)
    cylinder.free()
    assert counts == [0, 1, 1, 1, 1]   # the first doStep starts the gas (RealGasCylinder.start)


def test_cylinder_fmu_refuses_a_step_at_another_time_or_of_no_length(system_dir):
    """The gas advances by the time between communication points: a doStep at another time than the
    FMU's, or with a step that is not finite and > 0, is refused (Discard), the gas unchanged."""
    cylinder = Component(str(system_dir / "cylinder.fmu"), "cylinder")
    cylinder.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    before = cylinder.get("gas_pressure")[0]
    for t, h in ((-5.0, 1e-3), (0.0, 1e-3), (1e-3, 0.0), (1e-3, math.nan), (math.nan, 1e-3)):
        with pytest.raises(FMICallException):
            cylinder.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    assert cylinder.get("gas_pressure")[0] == before
    cylinder.fmu.doStep(currentCommunicationPoint=1e-3, communicationStepSize=1e-3)   # the FMU's time: taken
    cylinder.free()


def test_cylinder_fmu_takes_the_parameters_of_a_state_from_another_instance(system_dir):
    """A state of an instance with a 4x wider piston gap (64x the leak), deserialized into an
    instance of table1's gap, carries on as the wider one would: the same pressure after the next
    steps of gas trapped in mid-stroke (the library object is rebuilt with the state's parameters)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    path = str(system_dir / "cylinder.fmu")
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    rc, l = PARAMS.mechanism.crank_radius, PARAMS.mechanism.rod_length  # noqa: E741

    def instance(name, clearance):
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName=name)
        fmu.instantiate()
        fmu.setReal([vr["piston_clearance"]], [clearance])
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        return fmu

    def step(fmu, k, x, v, h=1e-4):
        fmu.setReal([vr["piston_position"], vr["piston_velocity"]], [x, v])
        fmu.doStep(currentCommunicationPoint=h * k, communicationStepSize=h)
        return fmu.getReal([vr["gas_pressure"]])[0]

    narrow, wide = instance("narrow", PARAMS.gas.piston_clearance), instance("wide", 4 * PARAMS.gas.piston_clearance)
    x_bdc, x_mid = l - rc, l + 0.3 * rc   # compressed from bottom dead centre (valves shut), then held
    for k in range(20):
        x = x_bdc + (x_mid - x_bdc) * (k + 1) / 20
        for fmu in (narrow, wide):
            step(fmu, k, x, (x_mid - x_bdc) / 20 / 1e-4)
    blob = wide.serializeFMUstate(wide.getFMUstate())
    narrow.setFMUstate(narrow.deSerializeFMUstate(blob))
    held = [(step(narrow, k, x_mid, 0.0), step(wide, k, x_mid, 0.0)) for k in range(20, 40)]
    assert held[-1][1] < 0.999 * held[0][1]   # the wide gap's leak shows over these steps
    for restored, own in held:
        assert restored == own
    for fmu in (narrow, wide):
        fmu.terminate()
        fmu.freeInstance()


def test_coupled_system_agrees_with_the_standalone_compressor(system_dir):
    fmus = [str(system_dir / f"{n}.fmu") for n in ("compressor", "motor", "cylinder")]
    system = GaussSeidelMaster(*fmus)
    coupled = system.run(0.1, 2e-5)
    system.free()
    alone = simulate_fmu(fmus[0], stop_time=0.1, output_interval=2e-5,
                         output=["crank_angle_total", "upper_h_min_step", "upper_p_max_step"])
    a, b = last_revolution_summary(coupled), last_revolution_summary(alone)
    # measured (README table): the coupling error is first order in the communication step
    assert a["upper_h_min"] == pytest.approx(b["upper_h_min"], rel=2e-3)
    assert a["mean_speed"] == pytest.approx(b["mean_speed"], rel=5e-4)


def test_master_retries_a_rejected_step_from_the_saved_state(system_dir):
    fmus = [str(system_dir / f"{n}.fmu") for n in ("compressor", "motor", "cylinder")]
    reference = GaussSeidelMaster(*fmus)
    expected = reference.run(0.004, 1e-3)
    reference.free()
    system = GaussSeidelMaster(*fmus)
    real = system.compressor.fmu.doStep
    calls = {"n": 0}

    def flaky(currentCommunicationPoint, communicationStepSize):
        calls["n"] += 1
        if calls["n"] == 2:   # the second step: advance, then report Discard as a failing FMU would
            real(currentCommunicationPoint=currentCommunicationPoint, communicationStepSize=communicationStepSize)
            raise FMICallException("fmi2DoStep", 2)
        return real(currentCommunicationPoint=currentCommunicationPoint, communicationStepSize=communicationStepSize)

    system.compressor.fmu.doStep = flaky
    result = system.run(0.004, 1e-3)
    system.free()
    assert system.rejected == 1
    assert result["time"][-1] == pytest.approx(0.004)
    assert len(result) == len(expected) + 1              # the rejected step was done as two halves
    # the halves see updated inputs: a coupling difference of first order in the step (~0.1 % of c here)
    clearance = PARAMS.bearings.upper_clearance
    assert abs(result["upper_x"][-1] - expected["upper_x"][-1]) < 1e-2 * clearance


def test_fmpys_ssp_runner_runs_the_system(system_dir):
    ssp = str(system_dir / "compressor_system.ssp")
    parameters = read_ssd(ssp).system.parameterBindings[0].parameterValues[0]
    result = simulate_ssp(ssp, stop_time=0.06, step_size=1e-4, parameter_set=parameters)
    speed = result["compressor.crank_speed"][result["time"] > 0.03]
    assert np.mean(speed) * 30 / math.pi == pytest.approx(2990.0, rel=0.02)
    assert np.all(result["compressor.upper_h_min_step"] > 0.0)
    assert np.max(result["cylinder.gas_pressure"]) == pytest.approx(PARAMS.gas.discharge_pressure, rel=1e-9)


def probe(fmu, settings):
    done = subprocess.run([sys.executable, str(ROOT / "tests" / "fmu_driver.py"), fmu, json.dumps(settings)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("name,settings,category,text,init,step", [   # a bad parameter: fmi2Error at
    # initialisation (the instance is unusable); a bad input: fmi2Discard at the step
    ("motor", {"inputs": {"shaft_speed": float("nan")}, "outputs": ["torque"]}, "logInput", "shaft_speed is not finite",
     0, 2),
    ("motor", {"start": {"breakdown_slip": 1.5}, "outputs": ["torque"]}, "logParameter", "motor.breakdown_slip", 3, 3),
    ("cylinder", {"inputs": {"piston_position": float("inf")}, "outputs": ["gas_pressure"]}, "logInput",
     "must be finite", 0, 2),
    ("cylinder", {"inputs": {"discharge_pressure": 0.5e5}, "outputs": ["gas_pressure"]}, "logInput",
     "the suction pressure must be > 0 and at most the discharge pressure", 0, 2),
    ("cylinder", {"start": {"gas_model": 2}, "inputs": {"suction_temperature": 240.0}, "outputs": ["gas_pressure"]},
     "logInput", "suction_temperature = 240 K, discharge_pressure = 1.5e+06 Pa: R134a: p = 110000 Pa, T = 240 K is "
     "below its dew point", 0, 2),
])
def test_companion_fmus_report_bad_input_and_survive(system_dir, name, settings, category, text, init, step):
    report = probe(str(system_dir / f"{name}.fmu"), {"steps": 2, **settings})
    assert report["init"] == init and report["step_status"] == step and report["freed"]
    assert any(cat == category and text in msg for status, cat, msg in report["log"] if status == 3), report["log"]


def test_the_master_gives_up_at_its_minimum_step_naming_the_time_and_keeps_the_saved_state(system_dir):
    """A compressor that rejects every step: the master halves the step from the state saved before
    it (four times from 1e-4 s to 6.25e-6 s, below a minimum of 1e-5 s), then stops with the reason,
    and the compressor is back at that state."""
    system = GaussSeidelMaster(*(str(system_dir / f"{n}.fmu") for n in ("compressor", "motor", "cylinder")))
    try:
        before = system.compressor.get("crank_angle_total", "upper_x")
        attempts = []

        def reject(currentCommunicationPoint, communicationStepSize):
            attempts.append(communicationStepSize)
            raise FMICallException("fmi2DoStep", 2)   # Discard

        system.compressor.fmu.doStep = reject
        with pytest.raises(RuntimeError, match=r"compressor rejected the step at t = 0 s down to 6.25e-06 s"):
            system.run(1e-3, 1e-4, min_step=1e-5)
        assert attempts == [1e-4, 5e-5, 2.5e-5, 1.25e-5] and system.rejected == 4
        assert system.compressor.get("crank_angle_total", "upper_x") == before
    finally:
        system.free()
