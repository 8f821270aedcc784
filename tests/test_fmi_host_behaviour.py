"""The FMU as a hostile or careless host meets it: wrong calls, wrong order, bad state bytes, every
resource-URI form, failed runs before good ones, two builds, and the exit of the host process.

Each case runs in its own process (tests/fmi_sequences.py or a short script), so a crash fails the
test instead of the suite. Expected statuses follow the FMI 2.0 standard: 0 OK, 2 Discard, 3 Error;
None is a NULL instance from fmi2Instantiate.
"""
import json
import os
from pathlib import Path
import subprocess
import sys
import zipfile

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SEQUENCES = ROOT / "tests" / "fmi_sequences.py"
INIT = [0, 0, 0, 0]   # instantiate, setupExperiment, enterInitializationMode, exitInitializationMode


def sequence(fmu, name, *args):
    done = subprocess.run([sys.executable, str(SEQUENCES), str(fmu), name, *map(str, args)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def messages(report, status=3):
    return [m for s, _, m in report["log"] if s == status]


def test_unknown_value_references_are_errors_and_the_instance_steps_on(fmu_path):
    report = sequence(fmu_path, "unknown_reference_twice_then_step")
    assert report["statuses"] == INIT + [3, 3, 0, 0]   # two getReal of vr 9999, doStep, terminate
    assert messages(report) == ["fmi2GetReal: unknown value reference 9999"] * 2


def test_wrong_types_and_setting_an_output_are_errors(fmu_path):
    report = sequence(fmu_path, "wrong_types")
    assert report["statuses"] == INIT + [3, 3, 3, 0, 0]
    assert "is a Boolean variable, not Real" in messages(report)[0]
    assert "is a Real variable, not Boolean" in messages(report)[1]
    assert "is an output and cannot be set" in messages(report)[2]


def test_a_fixed_parameter_cannot_be_set_after_initialisation(fmu_path):
    report = sequence(fmu_path, "fixed_parameter_after_initialisation")
    assert report["statuses"] == INIT + [3, 0, 0, 0]
    assert "is a fixed parameter and cannot be set in step mode" in messages(report)[0]
    assert report["values"]["upper_clearance"] == pytest.approx(15e-6, rel=1e-12)   # unchanged, not 9 um


def test_calls_out_of_order_are_refused(fmu_path):
    report = sequence(fmu_path, "calls_out_of_order")
    # instantiate, doStep (too early), setup, enter, exit, exit (twice), doStep, terminate, doStep (after)
    assert report["statuses"] == [0, 3, 0, 0, 0, 3, 0, 0, 3]
    assert messages(report) == ["fmi2DoStep is not allowed in instantiated",
                                "fmi2ExitInitializationMode is not allowed in step mode",
                                "fmi2DoStep is not allowed in terminated"]


def test_a_hundred_refused_calls_leave_the_instance_usable(fmu_path):
    report = sequence(fmu_path, "many_errors_then_a_run")
    assert len(messages(report)) == 100
    assert report["statuses"] == INIT + [0] * 7   # 5 steps, getReal, terminate
    alone = sequence(fmu_path, "many_errors_then_a_run", 0)   # the same run without the refused calls
    assert messages(alone) == [] and report["values"] == alone["values"]
    assert 0.0 < report["values"]["upper_h_min"] < 15e-6


def test_bad_state_bytes_are_refused_and_the_state_stays(fmu_path):
    report = sequence(fmu_path, "bad_state_bytes")
    bad = messages(report)
    assert len(bad) == 4
    assert "not a serialized state of this FMU" in bad[0] and "not a serialized state of this FMU" in bad[1]
    assert "the bytes are not a state of this FMU" in bad[2]
    assert "setFMUstate: the state's variables are not this FMU's" in bad[3]
    assert report["values"]["unchanged"] and report["statuses"][-2:] == [0, 0]   # doStep, terminate


def test_every_legal_resource_uri_form_works_and_others_are_refused(fmu_path):
    report = sequence(fmu_path, "resource_locations")
    # file:/// (percent-encoded space), file:/, file://localhost/, plain path; missing, remote, wrong GUID
    assert report["statuses"] == [0, 0, 0, 0, None, None, None]
    bad = messages(report)
    assert "is not an existing folder" in bad[0] and "names a remote host" in bad[1]
    assert "does not match this FMU's" in bad[2]


def test_the_saved_state_does_not_grow_with_simulated_time(fmu_path):
    report = sequence(fmu_path, "state_size_over_time")
    sizes = report["values"]
    assert report["statuses"] == [0]
    assert sizes["1.0"] < 1.02 * sizes["0.05"]   # 50 revolutions later: a few digits longer, no history


def _other_build(fmu_path, folder):
    """A second build of the FMU whose own code logs a warning at instantiation."""
    other = Path(folder) / "other" / "compressor.fmu"
    other.parent.mkdir()
    with zipfile.ZipFile(fmu_path) as zin, zipfile.ZipFile(other, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "resources/compressor_fmu.py":
                data = data.replace(b"        self._model = None\n",
                                    b"        self._model = None\n        self.log_warning('other build')\n", 1)
                assert b"other build" in data
            zout.writestr(item, data)
    return other


def test_two_builds_in_one_process_each_run_their_own_code_or_are_refused(fmu_path, tmp_path):
    report = sequence(fmu_path, "two_builds", _other_build(fmu_path, tmp_path))
    log = [(s, m) for s, _, m in report["log"]]
    runs = [i for i, (_, m) in enumerate(log) if m.startswith("end of run")]
    other_runs = [i for i, (s, m) in enumerate(log) if m == "other build"]
    assert len(other_runs) == 1 and runs[0] < other_runs[0] < runs[1]   # only the second run is the other's
    assert len(set(report["values"]["runs"])) == 1   # the same physics each time
    assert report["statuses"][-2] is None   # the other build while this one lives: refused
    assert any("another build of this FMU is in use in this process" in m for m in messages(report))


ISOLATION = """
import json, sys
from fmpy import simulate_fmu
out = []
for start in json.loads(sys.argv[2]):
    try:
        r = simulate_fmu(sys.argv[1], stop_time=0.02, output_interval=1e-3, start_values=start)
        out.append([float(v) for v in r["upper_x"]])
    except Exception as exc:
        out.append(str(exc))
print(json.dumps(out))
"""


def _runs(fmu_path, starts):
    done = subprocess.run([sys.executable, "-c", ISOLATION, fmu_path, json.dumps(starts)], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("bad", [{"oil_viscosity": 0.0}, {"bearing_model": 7}])
def test_failed_runs_leave_nothing_a_later_run_trips_over(fmu_path, bad):
    alone = _runs(fmu_path, [{}])[0]
    good, failed, again = _runs(fmu_path, [{}, bad, {}])
    first_bad, later = _runs(fmu_path, [bad, {}])
    assert "fmi2ExitInitializationMode failed with status 3" in failed and isinstance(first_bad, str)
    for run in (good, again, later):
        np.testing.assert_array_equal(run, alone)


def test_no_fmu_warns_at_its_own_start_values(system_dir):
    for name, output in (("compressor", "upper_h_min"), ("motor", "torque"), ("cylinder", "gas_pressure")):
        done = subprocess.run([sys.executable, str(ROOT / "tests" / "fmu_driver.py"), str(system_dir / f"{name}.fmu"),
                               json.dumps({"steps": 20, "outputs": [output]})], capture_output=True, text=True,
                              timeout=300)
        report = json.loads(done.stdout.strip().splitlines()[-1])
        assert report["steps_done"] == 20 and [e for e in report["log"] if e[0] >= 1] == [], (name, report["log"])


SCRIPT = """
import sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, terminate, logging = sys.argv[1], sys.argv[2] == "1", sys.argv[3] == "1"
md = read_model_description(path)
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier)
fmu.instantiate(loggingOn=logging)
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
for k in range(5):
    fmu.doStep(k * 1e-3, 1e-3)
if terminate:
    fmu.terminate()
fmu.freeInstance()
"""


def test_thirty_two_host_processes_exit_with_their_own_status(fmu_path, system_dir, tmp_path):
    """fmpy's command line and a user's FMU2Slave script (with and without terminate, logging on and
    off), from the repository root and from another folder, with and without fmu_src on PYTHONPATH:
    every process exits 0 (no exit handler of the FMU's binary runs, none touches freed memory)."""
    env_plain = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env_path = dict(env_plain, PYTHONPATH=str(ROOT / "fmu_src"))
    fmus = [fmu_path, str(system_dir / "motor.fmu"), str(system_dir / "cylinder.fmu")]
    fmpy_cli = str(Path(sys.executable).with_name("fmpy"))
    commands = []
    for env in (env_plain, env_path):
        for cwd in (ROOT, tmp_path):
            for fmu in fmus:
                commands.append(([fmpy_cli, "simulate", fmu, "--stop-time", "0.01",
                                  "--output-file", str(tmp_path / "out.csv")], cwd, env))
            for fmu, terminate, logging in ((fmu_path, "1", "0"), (fmu_path, "0", "1"), (fmu_path, "1", "1"),
                                            (fmus[1], "1", "1"), (fmus[2], "0", "0")):
                commands.append(([sys.executable, "-c", SCRIPT, fmu, terminate, logging], cwd, env))
    assert len(commands) == 32
    failures = []
    for cmd, cwd, env in commands:
        done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
        if done.returncode != 0:
            failures.append((cmd[1:4], str(cwd), done.returncode, done.stderr[-500:]))
    assert failures == []


def test_fmpy_simulate_with_a_bad_bearing_model_exits_non_zero_with_the_reason(fmu_path, tmp_path):
    done = subprocess.run([str(Path(sys.executable).with_name("fmpy")), "simulate", fmu_path, "--start-values",
                           "bearing_model", "7", "--output-file", str(tmp_path / "g.csv")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode != 0
    assert ("[ERROR] initialization: table1: bearing_model (bearings.model: 7 is not one of 0 (from_set), 1 (short), 2 (long), "
            "3 (finite))") in done.stdout
    assert not (tmp_path / "g.csv").exists()


SHARED = """
import sys
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
md = read_model_description(sys.argv[1])
first = FMU2Slave(guid=md.guid, unzipDirectory=extract(sys.argv[1]), modelIdentifier=md.coSimulation.modelIdentifier)
first.instantiate()                # alive while the compressor runs: the library is shared from its folder
r = simulate_fmu(sys.argv[2], stop_time=0.005)
print("rows", len(r))
first.freeInstance()
"""


def test_the_compressor_keeps_its_kernel_when_a_companion_fmu_was_instantiated_first(system_dir, tmp_path):
    """The three FMUs carry the same library; the first one's copy serves all in a process, so
    each carries the compiled kernel (without a compiler, a missing one would be the ~20x slower
    Python engine, with a warning)."""
    env = dict(os.environ, CC="false", XDG_CACHE_HOME=str(tmp_path / "cache"))
    for companion in ("cylinder", "motor"):
        done = subprocess.run([sys.executable, "-c", SHARED, str(system_dir / f"{companion}.fmu"),
                               str(system_dir / "compressor.fmu")], capture_output=True, text=True, timeout=300,
                              env=env)
        assert done.returncode == 0, done.stderr[-2000:]
        assert "rows 6" in done.stdout and "native kernel unavailable" not in done.stdout, done.stdout[-2000:]


def test_fmpy_stops_at_a_discarded_step_with_the_reason(fmu_path, tmp_path):
    """A Discard tells fmpy through fmi2Terminated that the slave cannot go on as asked: it keeps
    the results up to the last successful time (fmi2LastSuccessfulTime) and prints the reason."""
    code = ("import sys, numpy as np; from fmpy import simulate_fmu; "
            "signal = np.array([(0.0, 85.0), (0.004, 85.0), (0.0041, 1e6), (0.02, 1e6)], "
            "dtype=[('time', float), ('preload_x', float)]); "
            "r = simulate_fmu(sys.argv[1], stop_time=0.02, output_interval=1e-3, input=signal); "
            "print('last', r['time'][-1])")
    done = subprocess.run([sys.executable, "-c", code, fmu_path], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    # fmpy applies the input at the start of a step: the 1e6 N preload from the step at 5 ms. The
    # journals sink into their asperities against the squeeze film (45 kN on them after 8 ms) until
    # the lower one's contact pressure reaches the 2 GPa seizure limit, in the step from 13 ms
    assert "[ERROR] doStep from t = " in done.stdout and "seizure at film parameter" in done.stdout, done.stdout
    failed_at = float(done.stdout.split("[ERROR] doStep from t = ")[1].split(" s")[0])
    assert 0.005 < failed_at < 0.02
    assert float(done.stdout.split("last")[-1]) == pytest.approx(failed_at)


@pytest.mark.parametrize("name", ["compressor", "motor", "cylinder"])
def test_a_decodable_state_of_other_variables_is_refused(system_dir, name):
    report = sequence(system_dir / f"{name}.fmu", "foreign_state")
    # init, step, (getFMUstate, size, serialize, free), deserialize, setFMUstate, free, step, terminate
    assert report["statuses"] == INIT + [0, 0, 0, 0, 0, 0, 3, 0, 0, 0], report["log"]
    assert any(m.startswith("setFMUstate: ") and "this FMU" in m for m in messages(report)), report["log"]


def test_a_serialized_state_with_a_nan_journal_position_is_refused(fmu_path):
    report = sequence(fmu_path, "nan_state")
    # init, step, (getFMUstate, size, serialize, free), get upper_x, deserialize, setFMUstate, free,
    # get upper_x, step, terminate: refused with fmi2Error, the instance unchanged and stepping on
    assert report["statuses"] == INIT + [0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 0], report["log"]
    assert any("setFMUstate: " in m and "not finite in integrator.x" in m for m in messages(report)), report["log"]
    assert report["values"]["unchanged"]
