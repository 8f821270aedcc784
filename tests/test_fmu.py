"""compressor.fmu through fmpy, on an FMU built fresh by the tests (build_fmu.py)."""
import json
import math
import os
from pathlib import Path
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from compressor import native
from compressor.interface import choice
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor.simulation import simulate

ROOT = Path(__file__).resolve().parents[1]
PARAMS = load_parameters("table1")
AREA = math.pi * PARAMS.mechanism.piston_diameter ** 2 / 4


@pytest.fixture(scope="session")
def default_run(fmu_path):
    return simulate_fmu(fmu_path)  # no options: the DefaultExperiment


def test_fmpy_validate_is_clean(fmu_path):
    assert validate_fmu(fmu_path) == []
    md = read_model_description(fmu_path)
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert md.generationTool.startswith("compressor-fmu")
    for v in md.modelVariables:
        assert v.description
        if v.type == "Real":
            assert v.unit, v.name
    assert md.defaultExperiment.stopTime == "1.0" or float(md.defaultExperiment.stopTime) == 1.0


def test_default_experiment_is_the_papers_scenario(default_run):
    r = default_run
    assert r["time"][-1] == pytest.approx(1.0)
    for name in r.dtype.names:
        assert np.all(np.isfinite(r[name])), name
    late = r["time"] > 0.5
    rpm = np.mean(r["crank_speed"][late]) * 60 / (2 * math.pi)
    assert rpm == pytest.approx(2990.0, rel=0.02)
    for b in ("upper", "lower"):
        assert np.max(np.hypot(r[f"{b}_x"], r[f"{b}_y"])) < getattr(PARAMS.bearings, f"{b}_clearance")
        assert np.all(r[f"{b}_h_min_step"] <= r[f"{b}_h_min"] + 1e-15)
        assert np.all(r[f"{b}_p_max_step"] >= r[f"{b}_p_max"] - 1e-6)
    # periodic: the minimum film thickness of the last two revolutions agree
    period = 2 * math.pi / np.mean(r["crank_speed"][late])
    last = r["time"] > 1.0 - period
    before = (r["time"] > 1.0 - 2 * period) & ~last
    assert np.min(r["upper_h_min_step"][last]) == pytest.approx(np.min(r["upper_h_min_step"][before]), rel=5e-3)


def test_fmu_equals_library(fmu_path):
    fmu = simulate_fmu(fmu_path, stop_time=0.02, output_interval=2e-4)
    lib = simulate(PARAMS, t_end=0.02, output_interval=2e-4)
    for name in ("upper_x", "upper_y", "lower_force_x", "crank_speed", "upper_h_min_step", "piston_side_force"):
        np.testing.assert_allclose(fmu[name], lib[name], rtol=1e-12, atol=1e-18)


def test_finite_bearing_fmu_equals_library(fmu_path):
    fmu = simulate_fmu(fmu_path, stop_time=0.02, output_interval=2e-4, start_values={"bearing_model": choice("bearing_model", "finite")})
    lib = simulate(PARAMS.replace(bearings__model="finite"), t_end=0.02, output_interval=2e-4)
    for name in ("upper_x", "lower_force_y", "upper_h_min_step", "upper_friction_torque"):
        np.testing.assert_allclose(fmu[name], lib[name], rtol=1e-12, atol=1e-18)


def test_finite_bearing_runs_after_the_folder_of_an_earlier_fmu_is_gone(fmu_path):
    # fmpy extracts each run to a temporary folder and removes it, while the library modules stay
    # imported from the first one (README: two builds in one process): nothing of the library may
    # read its own files later. In a fresh process, which imports the library from the FMU.
    code = ("import sys; from fmpy import simulate_fmu; "
            "simulate_fmu(sys.argv[1], stop_time=0.002); "
            "r = simulate_fmu(sys.argv[1], stop_time=0.01, start_values={'bearing_model': 3}); "
            "print(r['time'][-1])")
    done = subprocess.run([sys.executable, "-c", code, fmu_path], capture_output=True,
                          text=True, timeout=300, env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
    assert done.returncode == 0, done.stderr[-2000:]
    assert float(done.stdout.strip().splitlines()[-1]) == pytest.approx(0.01)


def run_with_pressure(fmu_path, pressure):
    signals = np.array([(0.0, pressure), (1.0, pressure)], dtype=[("time", float), ("gas_pressure", float)])
    return simulate_fmu(fmu_path, stop_time=0.08, output_interval=1e-4, input=signals,
                        start_values={"use_pressure_input": True, "crank_torque": 0.0, "preload_x": 85.0,
                                      "preload_y": 0.0})


def test_pressure_input_changes_the_forces_as_the_gas_force_says(fmu_path):
    low, high = run_with_pressure(fmu_path, 5e5), run_with_pressure(fmu_path, 10e5)
    p_shell = PARAMS.gas.shell_pressure
    np.testing.assert_allclose(low["gas_force"], -(5e5 - p_shell) * AREA, rtol=1e-12)
    np.testing.assert_allclose(high["gas_force"], -(10e5 - p_shell) * AREA, rtol=1e-12)
    # statics of the overhung crank on two bearings: over a revolution the rotating inertia loads
    # average out and the upper bearing carries the mean pin force times (z_pin - z_lower) / span,
    # the rod acting in the plane hp below the crank node (paper: B3R = (rc, 0, -hp))
    sh = PARAMS.shaft
    z_pin = sh.crank_z - PARAMS.mechanism.pin_offset
    lever = (z_pin - sh.lower_bearing_z) / (sh.upper_bearing_z - sh.lower_bearing_z)
    rev = (low["time"] > 0.04) & (low["time"] <= 0.04 + 2 * math.pi / 311.4)
    d_upper = np.mean(high["upper_force_x"][rev]) - np.mean(low["upper_force_x"][rev])
    d_gas = high["gas_force"][0] - low["gas_force"][0]
    assert d_upper == pytest.approx(-lever * d_gas, rel=5e-3)


def instance(fmu_path, name="i"):
    md = read_model_description(fmu_path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu_path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


def start(fmu, vrs, reals=None):
    for name, value in (reals or {}).items():
        fmu.setReal([vrs[name]], [value])
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()


OBSERVED = ("upper_x", "upper_y", "lower_x", "crank_speed", "upper_p_max_step", "upper_h_min_step")


def steps(fmu, vrs, t, n, h=1e-3):
    rows = []
    for _ in range(n):
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
        rows.append(fmu.getReal([vrs[k] for k in OBSERVED]))
    return t, rows


def test_rollback_and_serialization_replay_bit_identically(fmu_path):
    fmu, vrs = instance(fmu_path)
    start(fmu, vrs)
    t, _ = steps(fmu, vrs, 0.0, 5)
    state = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(state)
    _, first = steps(fmu, vrs, t, 4)
    fmu.setFMUstate(state)
    _, again = steps(fmu, vrs, t, 4)
    assert again == first                       # bit-identical
    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    _, third = steps(fmu, vrs, t, 4)
    assert third == first
    fmu.freeFMUstate(state)
    fmu.freeFMUstate(restored)
    fmu.terminate()
    fmu.freeInstance()


def test_reset_returns_to_the_start_values(fmu_path):
    fmu, vrs = instance(fmu_path)
    start(fmu, vrs, {"preload_x": 120.0})
    steps(fmu, vrs, 0.0, 3)
    fmu.reset()
    assert fmu.getReal([vrs["preload_x"]]) == [85.0]
    start(fmu, vrs)
    _, after_reset = steps(fmu, vrs, 0.0, 3)
    fresh, fvrs = instance(fmu_path, "fresh")
    start(fresh, fvrs)
    _, expected = steps(fresh, fvrs, 0.0, 3)
    assert after_reset == expected
    for f in (fmu, fresh):
        f.terminate()
        f.freeInstance()


def test_two_instances_in_one_process_are_independent(fmu_path):
    a, va = instance(fmu_path, "a")
    b, vb = instance(fmu_path, "b")
    start(a, va)
    start(b, vb, {"upper_clearance": 12e-6})
    ta = tb = 0.0
    rows_a = []
    for _ in range(3):       # interleaved
        ta, ra = steps(a, va, ta, 1)
        tb, _ = steps(b, vb, tb, 1)
        rows_a += ra
    solo, vs = instance(fmu_path, "solo")
    start(solo, vs)
    _, expected = steps(solo, vs, 0.0, 3)
    assert rows_a == expected
    assert steps(b, vb, tb, 1)[1][0] != steps(a, va, ta, 1)[1][0]
    for f in (a, b, solo):
        f.terminate()
        f.freeInstance()


def probe(fmu_path, settings, env=None):
    """Run the FMU in a subprocess: a crash fails the test instead of killing the suite."""
    done = subprocess.run([sys.executable, str(ROOT / "tests" / "fmu_driver.py"), fmu_path, json.dumps(settings)],
                          capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["freed"]
    return report


BAD_PARAMETERS = [   # refused when the model is built: exitInitializationMode returns fmi2Error
    ({"start": {"upper_clearance": -1e-6}}, "upper_clearance (bearings.upper_clearance: must be >0"),
    ({"start": {"upper_clearance": 1e12}}, "upper_clearance (bearings.upper_clearance: 1e+12 m is outside the plausible "
     "range [1e-07 m, 0.001 m]"),
    ({"start": {"upper_clearance": 0.2e-3}}, "upper_clearance (bearings.upper_clearance: 0.0002 m is 0.025 times "
     "the journal radius 0.008 m"),
    ({"start": {"parameter_set": "nosuch"}}, "no parameter set 'nosuch'"),
    # absurd values a host may set: refused at initialisation naming the parameter and its range
    ({"start": {"oil_viscosity": 1e300}}, "oil_viscosity (bearings.viscosity: 1e+300 Pa.s is outside the plausible range"),
    ({"start": {"crank_mass": 1e300}}, "crank_mass (mechanism.crank_mass: 1e+300 kg is outside the plausible range"),
    ({"start": {"unbalance": 1e300}}, "unbalance (motor_rotor.unbalance: 1e+300 kg.m is outside the plausible range"),
    ({"start": {"bearing_model": 9}}, "bearing_model (bearings.model: 9 is not one of 0 (from_set), 1 (short), 2 (long), 3 (finite))"),
    ({"start": {"bearing_model": 3, "film_region": 2}},   # finite, fixed
     "film_region (bearings.region: 'fixed' does not apply to the finite model"),
]
BAD_STEPS = [   # refused by doStep with fmi2Discard: the instance keeps its last valid state
    ({"start": {"use_pressure_input": True}, "inputs": {"gas_pressure": float("nan")}}, "logInput",
     "gas_pressure is not finite"),
    ({"start": {"use_torque_input": True}, "inputs": {"crank_torque": float("inf")}}, "logInput",
     "crank_torque is not finite"),
    # 6000 bar on the piston presses the upper journal onto asperities that seize at 2 MPa
    ({"start": {"parameter_set": str(Path(__file__).parent / "data" / "soft_bearing.toml"), "use_pressure_input": True},
      "inputs": {"gas_pressure": 6e8}}, "logContact", "upper: seizure at film parameter h_min/sigma"),
    ({"start": {"use_torque_input": True}, "inputs": {"crank_torque": 1e5}, "steps": 40},
     "logConvergence", "step rejected down to"),
    # the lines of a refrigeration cycle: pressures that do not pump, a suction gas that is not vapour
    ({"inputs": {"suction_pressure": 20e5}}, "logInput",
     "input suction_pressure (2e+06 Pa) is above discharge_pressure (1.5e+06 Pa)"),
    ({"inputs": {"discharge_pressure": -1.0}}, "logInput", "input discharge_pressure must be > 0 Pa (absolute), got -1.0"),
    ({"inputs": {"suction_pressure": float("nan")}}, "logInput", "input suction_pressure is not finite"),
    ({"start": {"parameter_set": "lbp_r134a"}, "inputs": {"suction_temperature": 240.0}}, "logInput",
     "suction_temperature = 240 K, discharge_pressure = 1.4698e+06 Pa: R134a: p = 114840 Pa, T = 240 K is below its "
     "dew point"),
    # its gas passes the table's T_MAX in the cylinder (suction at 107 C, adiabatic): the table's own error
    ({"start": {"parameter_set": str(Path(__file__).parent / "data" / "hot_suction.toml")}, "steps": 40},
     "logInput", "R134a: the state rho = "),
]


@pytest.mark.parametrize("settings,text", BAD_PARAMETERS)
def test_a_failed_initialisation_is_an_fmi_error_with_its_reason(fmu_path, settings, text):
    report = probe(fmu_path, {"steps": 3, **settings})
    assert report["init"] == 3 and report["step_status"] == 3 and report["steps_done"] == 0
    errors = [msg for status, cat, msg in report["log"] if status == 3 and cat == "logParameter"]
    assert any(text in msg for msg in errors), report["log"]
    assert any("fmi2DoStep is not allowed in error" in msg for _, _, msg in report["log"])


@pytest.mark.parametrize("settings,category,text", BAD_STEPS)
def test_a_step_that_cannot_proceed_is_a_discard_and_the_host_survives(fmu_path, settings, category, text):
    report = probe(fmu_path, {"steps": 3, **settings})
    assert report["init"] == 0
    assert report["step_status"] == 2               # fmi2Discard
    errors = [entry for entry in report["log"] if entry[0] == 3]
    assert any(cat == category and text in msg for _, cat, msg in errors), report["log"]
    assert all(math.isfinite(v) for v in report["outputs"].values())   # last valid outputs kept


def test_a_refused_cycle_input_leaves_a_real_gas_run_that_rolls_back_exactly(fmu_path):
    """lbp_r134a: after 5 steps the host saves the state, sets a suction temperature below the dew point
    (the step is a Discard), restores the state and the good input, and steps on: every output equals
    that of a run that never saw the bad input, bit for bit."""
    from fmpy.fmi1 import FMICallException
    names = ("cylinder_pressure", "discharge_mass_flow", "discharge_valve_lift", "cylinder_temperature", "upper_x")
    runs = []
    for interrupted in (False, True):
        fmu, vrs = instance(fmu_path, f"run{interrupted}")
        fmu.setString([vrs["parameter_set"]], ["lbp_r134a"])
        start(fmu, vrs)
        t = 0.0
        for _ in range(5):
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
            t += 1e-3
        if interrupted:
            state = fmu.getFMUstate()
            fmu.setReal([vrs["suction_temperature"]], [240.0])
            with pytest.raises(FMICallException, match="discard"):
                fmu.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
            fmu.setFMUstate(state)
            fmu.setReal([vrs["suction_temperature"]], [305.35])
        rows = []
        for _ in range(5):
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
            t += 1e-3
            rows.append(fmu.getReal([vrs[n] for n in names]))
        fmu.terminate()
        fmu.freeInstance()
        runs.append(rows)
    assert runs[0] == runs[1]
    assert max(row[1] for row in runs[0]) > 0.0   # it pumps


def test_an_unused_input_may_be_nan(fmu_path):
    """crank_torque drives nothing while use_torque_input is false: a NaN there does not block the step."""
    report = probe(fmu_path, {"inputs": {"crank_torque": float("nan")}, "steps": 2})
    assert report["step_status"] == 0 and report["steps_done"] == 2


def test_a_message_reaches_the_host_as_data_not_as_a_format(fmu_path):
    report = probe(fmu_path, {"start": {"parameter_set": "100%d %s"}, "steps": 1})
    assert any("'100%d %s'" in msg for _, _, msg in report["log"]), report["log"]


def test_communication_steps_from_1e5_to_0p1_s_agree(fmu_path):
    fine = simulate_fmu(fmu_path, stop_time=0.02, output_interval=1e-5)
    coarse = simulate_fmu(fmu_path, stop_time=0.02, output_interval=0.02)
    clearance = PARAMS.bearings.upper_clearance
    for name in ("upper_x", "upper_y", "lower_x"):
        assert abs(fine[name][-1] - coarse[name][-1]) < 1e-3 * clearance
    assert np.min(fine["upper_h_min"]) == pytest.approx(coarse["upper_h_min_step"][-1], rel=1e-3)
    long_step = simulate_fmu(fmu_path, stop_time=0.1, output_interval=0.1)
    assert long_step["time"][-1] == pytest.approx(0.1)
    assert 0.0 < long_step["upper_h_min_step"][-1] <= np.min(coarse["upper_h_min_step"])


def test_parameter_set_may_be_the_users_own_file(fmu_path, tmp_path):
    from compressor.parameters import models_dir
    mine = tmp_path / "mine.toml"
    mine.write_text((models_dir() / "table1.toml").read_text().replace('upper_clearance = "15 um"',
                                                                       'upper_clearance = "12 um"'))
    fmu = simulate_fmu(fmu_path, stop_time=0.005, output_interval=1e-3, start_values={"parameter_set": str(mine)})
    lib = simulate(load_parameters(mine), t_end=0.005, output_interval=1e-3)
    np.testing.assert_allclose(fmu["upper_x"], lib["upper_x"], rtol=1e-12, atol=1e-18)
    assert not np.allclose(fmu["upper_x"], simulate(PARAMS, t_end=0.005, output_interval=1e-3)["upper_x"])


def test_a_parameter_sets_own_preload_holds_until_the_host_sets_the_input(fmu_path, tmp_path):
    from compressor.parameters import models_dir
    mine = tmp_path / "preload60.toml"
    mine.write_text((models_dir() / "table1.toml").read_text().replace('preload_x = "85 N"', 'preload_x = "60 N"'))
    fmu = simulate_fmu(fmu_path, stop_time=0.003, output_interval=1e-3, start_values={"parameter_set": str(mine)})
    lib = simulate(load_parameters(mine), t_end=0.003, output_interval=1e-3)
    np.testing.assert_allclose(fmu["upper_x"], lib["upper_x"], rtol=1e-12, atol=1e-18)
    # set by the host, the input wins over the set's value
    pushed = simulate_fmu(fmu_path, stop_time=0.003, output_interval=1e-3,
                          start_values={"parameter_set": str(mine), "preload_x": 100.0})
    lib100 = simulate(load_parameters(mine).replace(operation__preload_x=100.0), t_end=0.003, output_interval=1e-3)
    np.testing.assert_allclose(pushed["upper_x"], lib100["upper_x"], rtol=1e-12, atol=1e-18)


def test_a_nan_communication_time_is_refused(fmu_path):
    from fmpy.fmi1 import FMICallException
    fmu, vrs = instance(fmu_path)
    start(fmu, vrs)
    with pytest.raises(FMICallException, match="discard"):
        fmu.doStep(currentCommunicationPoint=float("nan"), communicationStepSize=1e-3)
    _, rows = steps(fmu, vrs, 0.0, 1)       # the instance still works from where it was
    assert all(math.isfinite(v) for v in rows[0])
    fmu.terminate()
    fmu.freeInstance()


def test_the_fmu_carries_the_current_native_kernel_and_runs_it(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        kernels = [n for n in z.namelist() if n.startswith("resources/compressor/newmark_kernel-")]
        platforms = {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/")}
    # built for this source only, one per platform the FMU has binaries for, named by platform
    assert sorted(kernels) == sorted(f"resources/compressor/{native.library_name(p)}" for p in platforms)
    assert f"resources/compressor/{native.library_name()}" in kernels
    report = probe(fmu_path, {"steps": 2})
    assert report["steps_done"] == 2
    assert not [m for _, _, m in report["log"] if "native kernel" in m], report["log"]


def test_without_its_kernel_and_a_compiler_the_fmu_warns_and_runs_the_python_engine(fmu_path, tmp_path):
    bare = tmp_path / "compressor.fmu"
    with zipfile.ZipFile(fmu_path) as zin, zipfile.ZipFile(bare, "w") as zout:
        for item in zin.infolist():
            if "newmark_kernel-" not in item.filename:
                zout.writestr(item, zin.read(item.filename))
    env = {**os.environ, "CC": "false", "XDG_CACHE_HOME": str(tmp_path / "cache")}
    settings = {"steps": 2, "outputs": ["upper_x", "upper_h_min", "crank_speed"]}
    report = probe(str(bare), settings, env=env)
    warnings = [m for status, _, m in report["log"] if status == 1]
    assert any("native kernel unavailable" in m and "compiling newmark_kernel.c failed" in m for m in warnings)
    assert report["steps_done"] == 2
    reference = probe(fmu_path, settings)["outputs"]
    for name, value in report["outputs"].items():
        assert value == pytest.approx(reference[name], rel=1e-9), name


def test_a_cap_below_the_initial_step_is_taken(fmu_path):
    """max_step 10 us (below table1's 20 us initial step, which the FMU does not expose): the run
    goes, its first step at the cap."""
    report = probe(fmu_path, {"start": {"max_step": 1e-5}, "steps": 3})
    assert report["init"] == 0 and report["steps_done"] == 3, report["log"]


@pytest.mark.parametrize("inputs, name", [
    ({"use_pressure_input": True, "gas_pressure": 1e9}, "gas_pressure"),   # film pressures of 1e11 Pa
    ({"use_torque_input": True, "crank_torque": 1e4}, "crank_torque"),     # 86 000 rad/s within seconds
])
def test_an_input_far_outside_a_compressors_range_is_warned_about_once_and_the_run_goes_on(fmu_path, inputs, name):
    switches = {k: v for k, v in inputs.items() if k.startswith("use_")}
    report = probe(fmu_path, {"start": switches, "inputs": {k: v for k, v in inputs.items() if k not in switches},
                              "steps": 3, "step": 1e-4})
    assert report["init"] == 0 and report["step_status"] == 0 and report["steps_done"] == 3
    warnings = [msg for status, cat, msg in report["log"] if status == 1 and cat == "logInput"]
    assert len(warnings) == 1 and f"input {name} = " in warnings[0] and "outside the plausible range" in warnings[0]


def test_the_film_choices_are_enumerations_a_host_sets_as_integers_and_the_setup_is_logged(fmu_path):
    """bearing_model and film_region travel as Integers (OMSimulator applies no String start value
    before instantiation); each instance logs what it runs."""
    md = read_model_description(fmu_path)
    variables = {v.name: v for v in md.modelVariables}
    for name, items in (("bearing_model", ["short", "long", "finite"]), ("film_region", ["dynamic", "fixed", "reynolds"])):
        assert variables[name].type == "Enumeration" and variables[name].causality == "parameter"
        assert [item.name for item in variables[name].declaredType.items] == ["from_set", *items]
        assert [int(item.value) for item in variables[name].declaredType.items] == [0, 1, 2, 3]
    assert variables["bearing_model"].start == "0" and variables["film_region"].start == "0"   # the set's own
    report = probe(fmu_path, {"start": {"parameter_set": "startup", "bearing_model": 3}, "steps": 1,
                              "outputs": ["upper_p_max"]})
    setup = [msg for status, cat, msg in report["log"] if cat == "logSetup"]
    assert setup == ["parameter set 'startup' (startup), film theory 'finite', cavitation region 'dynamic', "
                     "gas 'polytropic', native engine"], report["log"]
    short = probe(fmu_path, {"start": {"parameter_set": "startup"}, "steps": 1, "outputs": ["upper_p_max"]})
    assert report["outputs"]["upper_p_max"] != short["outputs"]["upper_p_max"]   # the finite film did run


def test_a_state_saved_with_other_parameters_continues_as_the_instance_that_saved_it(fmu_path):
    """setFMUstate with a (serialized) state of an instance whose parameters differ: the model is
    rebuilt from the state's parameters (compressor_fmu.py's rebuild branch), and the run goes on
    exactly as the saving instance's does."""
    a, va = instance(fmu_path, "a")
    start(a, va, {"upper_clearance": 12e-6})
    t, _ = steps(a, va, 0.0, 5)
    blob = a.serializeFMUstate(a.getFMUstate())
    _, expected = steps(a, va, t, 4)
    b, vb = instance(fmu_path, "b")
    start(b, vb)   # table1's 15 um
    steps(b, vb, 0.0, 2)
    b.setFMUstate(b.deSerializeFMUstate(blob))
    assert b.getReal([vb["upper_clearance"]]) == [12e-6]
    _, got = steps(b, vb, t, 4)
    assert got == expected
    for f in (a, b):
        f.terminate()
        f.freeInstance()


def test_a_start_time_other_than_zero_and_no_tolerance_from_the_host(fmu_path):
    """setupExperiment at t = 1 s without a tolerance: the run starts there, the parameter set's own
    corrector tolerance holds (table1's, not fmpy's 1e-6 default experiment tolerance, which is the
    same number: so compared with the library at that tolerance), and the model, autonomous, gives
    at 1 s + tau what a run from 0 gives at tau."""
    fmu, vrs = instance(fmu_path, "late")
    fmu.setupExperiment(startTime=1.0)   # no tolerance
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    t, late = steps(fmu, vrs, 1.0, 3)
    assert t == pytest.approx(1.003)
    fmu.terminate()
    fmu.freeInstance()
    model = CompressorModel(PARAMS)
    early = []
    for k in range(1, 4):
        model.advance_to(1e-3 * k)
        early.append([model.outputs()[n] for n in OBSERVED])
    np.testing.assert_allclose(late, early, rtol=1e-9, atol=1e-15)


def test_a_step_whose_state_cannot_be_restored_is_an_error_and_the_instance_refuses_to_go_on(monkeypatch):
    """The slave in this process (compressor_fmu.py over the repository's models/): a step that
    fails and then fails to restore its state returns fmi2Error, says so, and later steps are refused."""
    import importlib.util
    from pythonfmu.enums import Fmi2Status
    from compressor.errors import ConvergenceError
    spec = importlib.util.spec_from_file_location("compressor_fmu_here", ROOT / "fmu_src" / "compressor_fmi" / "slaves"
                                                  / "compressor_fmu.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    slave = module.compressor(instance_name="here", resources=str(ROOT), visible=False)
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    assert slave.exit_initialization_mode()

    def fail(*_):
        raise ConvergenceError("a step that fails (test)")

    def broken(*_):
        raise RuntimeError("the snapshot is gone (test)")

    monkeypatch.setattr(slave._model, "advance_to", fail)
    monkeypatch.setattr(slave._model, "restore", broken)
    assert slave.do_step(0.0, 1e-3) == Fmi2Status.error
    messages = [m.msg for m in slave.log_queue]
    assert any("a step that fails (test)" in m for m in messages), messages   # what failed first, reported
    assert slave._failure == "could not restore the state after a failed step: the snapshot is gone (test)"
    assert slave.do_step(0.0, 1e-3) == Fmi2Status.error
    assert "doStep refused: the instance is unusable (could not restore the state after a failed step" in \
        slave.log_queue[-1].msg


def test_a_line_set_after_initialization_is_taken_even_at_table1s_start_value(fmu_path):
    """lbp_r134a's own suction line is 1.1484 bar; a cycle that sets 1.1 bar (table1's start value) after
    initialization runs at 1.1 bar, as the library with that input does (before initialization an echoed
    start value leaves the set's own, test_a_parameter_sets_own_preload_holds_until_the_host_sets_the_input)."""
    from compressor.model import CompressorModel
    assert load_parameters("lbp_r134a").gas.suction_pressure != 1.1e5 == PARAMS.gas.suction_pressure
    report = probe(fmu_path, {"start": {"parameter_set": "lbp_r134a"}, "inputs": {"suction_pressure": 1.1e5},
                              "steps": 5, "outputs": ["cylinder_pressure", "upper_x", "crank_speed"]})
    assert report["step_status"] == 0 and report["steps_done"] == 5
    model = CompressorModel(load_parameters("lbp_r134a"), keep_revolutions=1)
    model.inputs.suction_pressure = 1.1e5
    for k in range(1, 6):
        model.advance_to(k * 1e-3)
    out = model.outputs()
    for name, value in report["outputs"].items():
        assert value == pytest.approx(out[name], rel=1e-12), name


def test_an_item_chosen_explicitly_is_taken_even_where_it_is_table1s(fmu_path):
    """The Enumerations start at from_set (0), the parameter set's own choice: lbp_r134a keeps its reed
    valves (the suction reed lifts) when the host leaves valves alone or echoes the start value, and
    takes ideal valves (no lift) when the host sets item 1, "ideal", table1's own: a value equal to a
    start value of table1's item would otherwise be taken for an echo."""
    lifts = {}
    for label, starts in (("left", {}), ("echoed", {"valves": 0}), ("ideal", {"valves": choice("valves", "ideal")})):
        result = simulate_fmu(fmu_path, stop_time=0.03, output_interval=1e-3,
                              start_values={"parameter_set": "lbp_r134a", **starts}, output=["suction_valve_lift"])
        lifts[label] = float(np.max(result["suction_valve_lift"]))
    assert lifts["left"] == lifts["echoed"] > 1e-4 and lifts["ideal"] == 0.0
