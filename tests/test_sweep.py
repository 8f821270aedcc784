"""Parameter sweeps on Dask: study validation, case generation, the per-case summary, distributed
runs equal to serial ones, failed cases as rows, and resumption after a killed worker or client.

Cases are short (0.1 s, five revolutions) so that each test takes seconds; the physics of the
summary is checked against the energy balance (shaft work per revolution = indicated gas work).
"""
import json
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pyarrow.parquet as pq
import pytest

from compressor.errors import ParameterError
from compressor.parameters import load_parameters
from compressor.simulation import simulate
from compressor.sweep import case_summary, generate_cases, load_study, run_case, run_study
from compressor.sweep.cases import case_id, study_fingerprint

ROOT = Path(__file__).resolve().parents[1]
SUMMARY_VALUES = ("upper_h_min", "upper_p_max", "upper_max_orbit_radius", "upper_max_film_force",
                  "lower_h_min", "lower_p_max", "lower_max_orbit_radius", "lower_max_film_force",
                  "mean_speed", "mean_shaft_power", "revolutions")
# 0.01 mPa.s (a film of refrigerant vapour, ~500x thinner than the oil): the upper journal runs on
# its asperities, which seize at 2 MPa in this base set, within the first revolution
SOFT_BEARING = str(ROOT / "tests" / "data" / "soft_bearing.toml")
SMALL_GRID = {"base": SOFT_BEARING, "duration": "0.1 s", "settle": "0.04 s",
              "vary": {"bearings.upper_clearance": ["12 um", "15 um"],
                       "bearings.viscosity": ["0.01 mPa.s", "5 mPa.s"]}}


def summary_rows(out):
    return pq.read_table(Path(out) / "summary.parquet").to_pylist()


# ---------------------------------------------------------------------------- study files
def test_a_broken_study_reports_every_problem_with_its_key():
    broken = {
        "base": "no_such_set",
        "duration": "1 m",                                          # a length, not a time
        "durration": "1 s",                                         # misspelt key
        "vary": {
            "bearings.clearance": ["10 um"],                        # no such parameter
            "bearings.viscosity": {"from": "10 mPa.s", "to": "3 mPa.s", "count": 0},
            "bearings.upper_clearance": ["12 um", "-1 um", 12],     # negative; no unit
            "bearings.model": {"from": "short", "to": "long", "count": 2},
        },
        "sample": {"count": 0},
    }
    with pytest.raises(ParameterError) as info:
        load_study(broken)
    problems = info.value.problems
    expected = ["durration: unknown key", "base (no_such_set): no parameter set", "duration: wrong unit",
                "settle: missing", "sample.count: must be an integer >= 1", "sample.seed: missing",
                "vary.bearings.clearance: unknown parameter",
                "vary.bearings.viscosity.count: a Latin hypercube draws sample.count values",
                "vary.bearings.viscosity: from must be below to",
                "vary.bearings.upper_clearance: must be >0, got -1e-06",
                "vary.bearings.upper_clearance: needs a unit",
                "vary.bearings.model: a range needs a numeric parameter"]
    for text in expected:
        assert any(p.startswith(text) for p in problems), (text, problems)
    assert len(problems) == len(expected), problems


def test_a_valid_study_has_its_values_in_si():
    study = load_study({**SMALL_GRID, "vary": {"bearings.viscosity": {"from": "1 mPa.s", "to": "100 mPa.s",
                                                                      "count": 3, "scale": "log"}}})
    assert (study.duration, study.settle, study.output_interval) == (0.1, 0.04, 1e-4)
    assert study.axes[0].grid() == pytest.approx([1e-3, 1e-2, 1e-1], rel=1e-15)   # geometric steps


def test_a_periodic_study_leaves_settle_out_and_keeps_other_studies_ids():
    """until = "periodic": settle is refused (the summary is of the periodic revolution), a misspelt
    until is named; a study that runs its duration has no until in its fingerprint, so its case ids
    do not depend on `until`, and a periodic one's differ."""
    with pytest.raises(ParameterError) as info:
        load_study({**SMALL_GRID, "until": "periodic"})
    assert [p for p in info.value.problems if p.startswith("settle: not used with until")], info.value.problems
    with pytest.raises(ParameterError) as info:
        load_study({**SMALL_GRID, "until": "steady"})
    assert any(p.startswith("until: must be one of ['duration', 'periodic']") for p in info.value.problems)
    periodic = load_study({k: v for k, v in {**SMALL_GRID, "until": "periodic"}.items() if k != "settle"})
    assert periodic.settle is None and periodic.until == "periodic"
    assert "until" not in study_fingerprint(load_study(SMALL_GRID))
    assert not {c.case_id for c in generate_cases(periodic)} & {c.case_id for c in generate_cases(load_study(SMALL_GRID))}


def test_a_periodic_case_is_summarised_by_its_periodic_revolution():
    """A case of a periodic study (table1, 12 um): its summary is the operating point's last revolution
    (h_min, p_max, mean speed as the row; shaft power over that revolution), periodic 1, and it ran
    fewer revolutions than a 1 s case (measured 5 of ~50), with the fixed-duration case's figures
    within the operating point's tolerances (its min / max over 30 revolutions)."""
    spec = {"base": "table1", "duration": "1 s", "until": "periodic",
            "vary": {"bearings.upper_clearance": ["12 um"]}}
    study = load_study(spec)
    record = run_case(study, generate_cases(study)[0])
    assert record["status"] == "ok", record["message"]
    summary = record["summary"]
    assert summary["periodic"] == 1.0 and summary["revolutions"] == 1 and 3 <= summary["revolutions_run"] <= 12
    fixed = load_study({**{k: v for k, v in spec.items() if k != "until"}, "settle": "0.4 s"})
    reference = run_case(fixed, generate_cases(fixed)[0])["summary"]
    assert reference["periodic"] is None and reference["revolutions_run"] > 40
    for name, tolerance in (("upper_h_min", 1e-3), ("lower_h_min", 1e-3), ("upper_p_max", 1e-2),
                            ("lower_p_max", 1e-2), ("mean_speed", 1e-5), ("mean_shaft_power", 1e-3)):
        assert summary[name] == pytest.approx(reference[name], rel=tolerance), name


# ---------------------------------------------------------------------------- cases
def test_the_grid_is_the_product_of_the_axes_with_deterministic_ids():
    study = load_study(SMALL_GRID)
    cases = generate_cases(study)
    expected = [(12e-6, 0.01e-3), (12e-6, 5e-3), (15e-6, 0.01e-3), (15e-6, 5e-3)]   # file order, last fastest
    assert [tuple(c.values) for c in cases] == [("bearings.upper_clearance", "bearings.viscosity")] * 4
    for case, values in zip(cases, expected):
        assert tuple(case.values.values()) == pytest.approx(values, rel=1e-15)
    assert len({c.case_id for c in cases}) == 4
    assert [c.case_id for c in generate_cases(load_study(SMALL_GRID))] == [c.case_id for c in cases]
    # the id depends on everything the result depends on: another duration gives other ids
    longer = load_study({**SMALL_GRID, "duration": "0.2 s"})
    assert not {c.case_id for c in generate_cases(longer)} & {c.case_id for c in cases}
    fingerprint = study_fingerprint(study)
    assert case_id(fingerprint, cases[0].values) == cases[0].case_id


def test_a_latin_hypercube_is_seeded_and_has_one_sample_in_every_stratum():
    spec = {**SMALL_GRID, "sample": {"count": 20, "seed": 7},
            "vary": {"bearings.upper_clearance": {"from": "8 um", "to": "20 um"},
                     "bearings.viscosity": {"from": "1 mPa.s", "to": "10 mPa.s", "scale": "log"}}}
    cases = generate_cases(load_study(spec))
    assert len(cases) == 20
    again = generate_cases(load_study(spec))
    assert [c.values for c in again] == [c.values for c in cases]
    other = generate_cases(load_study({**spec, "sample": {"count": 20, "seed": 8}}))
    assert [c.values for c in other] != [c.values for c in cases]
    # Latin hypercube property (McKay et al. 1979): each of the 20 equal strata of each axis
    # (in the axis' own scale) holds exactly one sample
    clearance = [(c.values["bearings.upper_clearance"] - 8e-6) / 12e-6 for c in cases]
    viscosity = [math.log(c.values["bearings.viscosity"] / 1e-3) / math.log(10.0) for c in cases]
    for unit in (clearance, viscosity):
        assert sorted(int(u * 20) for u in unit) == list(range(20))


# ---------------------------------------------------------------------------- the summary
def test_the_summary_follows_the_revolutions_after_settle_and_the_energy_balance():
    params = load_parameters("table1")
    run = simulate(params, t_end=0.15, output_interval=5e-5)
    summary, revolutions = case_summary(run, settle=0.05)
    revs = [r for r in run.revolutions if r["t_start"] >= 0.05]
    assert len(revolutions) == len(revs) == summary["revolutions"] >= 4
    assert summary["upper_h_min"] == min(r["upper_h_min"] for r in revs)
    assert summary["lower_p_max"] == max(r["lower_p_max"] for r in revs)
    assert summary["mean_speed"] == pytest.approx(np.mean([r["mean_speed"] for r in revs]), rel=1e-4)
    # periodic state: the shaft work per revolution is the indicated gas work plus the films'
    # friction work (test_model holds this to 0.5 % for one revolution), so mean power = the mean
    # indicated power + the mean friction power over the same revolutions
    window = (run.time >= revs[0]["t_start"]) & (run.time <= revs[-1]["t_end"])
    friction = np.mean(((run["upper_friction_torque"] + run["lower_friction_torque"]) * run["crank_speed"])[window])
    indicated = np.mean(-(run["gas_force"] * run["piston_velocity"])[window])
    assert 0.02 < friction / summary["mean_shaft_power"] < 0.06   # Petroff: ~4 % of the shaft work
    assert summary["mean_shaft_power"] == pytest.approx(indicated + friction, rel=5e-3)
    # the largest upper film force is the crank statics at the peak gas force (lever rule: the
    # rod acts pin_offset below the crank node, beyond the upper bearing) less the 85 N preload
    # the journal carries in +X; 10 %: piston and rod inertia near top dead centre are ~50 N
    m, shaft = params.mechanism, params.shaft
    peak_gas = (params.gas.discharge_pressure - params.gas.shell_pressure) * math.pi / 4 * m.piston_diameter ** 2
    lever = (shaft.crank_z - m.pin_offset - shaft.lower_bearing_z) / (shaft.upper_bearing_z - shaft.lower_bearing_z)
    statics = peak_gas * lever - params.operation.preload_x      # 578 N x 1.09 - 85 N = 543 N
    assert summary["upper_max_film_force"] == pytest.approx(statics, rel=0.10)


# ---------------------------------------------------------------------------- on Dask
@pytest.fixture(scope="module")
def small_grid_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "grid"
    run = run_study(SMALL_GRID, out, workers=2, progress=False)
    return run, out


def test_a_local_cluster_of_two_workers_equals_the_cases_run_one_by_one(small_grid_run):
    run, out = small_grid_run
    study = load_study(SMALL_GRID)
    rows = {r["case_id"]: r for r in summary_rows(out)}
    assert len(rows) == 4 and run.ok == 2
    for case in generate_cases(study):
        row = rows[case.case_id]
        if row["status"] != "ok":
            continue
        serial = simulate(study.base.with_values(case.values), t_end=0.1, output_interval=1e-4)
        expected, _ = case_summary(serial, settle=0.04)
        for key in SUMMARY_VALUES:
            assert row[key] == expected[key], key          # bit for bit
        for key, value in case.values.items():
            assert row[key] == value


def test_a_case_that_seizes_is_a_failed_row_and_the_others_complete(small_grid_run):
    run, out = small_grid_run
    rows = summary_rows(out)
    failed = [r for r in rows if r["status"] == "failed"]
    assert run.failed == 2 and run.errors == []
    assert {r["bearings.viscosity"] for r in failed} == {1e-5}
    for r in failed:
        assert r["message"].startswith("SeizureError: upper: seizure at film parameter h_min/sigma")
        assert r["upper_h_min"] is None
    assert all(r["status"] == "ok" and r["upper_h_min"] > 0.1e-6 for r in rows if r["bearings.viscosity"] == 5e-3)


def test_a_folder_of_another_study_is_refused_naming_what_differs(small_grid_run):
    _, out = small_grid_run
    with pytest.raises(ParameterError) as info:
        run_study({**SMALL_GRID, "settle": "0.05 s"}, out, workers=1, progress=False)
    assert "holds the results of another study" in info.value.problems[0]
    assert [p.split(":")[0] for p in info.value.problems[1:]] == ["settle"]


def test_a_case_without_a_complete_revolution_after_settle_is_failed_with_the_reason(tmp_path):
    run = run_study({**SMALL_GRID, "duration": "0.05 s", "settle": "0.04 s",
                     "vary": {"bearings.viscosity": ["5 mPa.s"]}}, tmp_path, workers=1, progress=False)
    (row,) = summary_rows(tmp_path)
    assert run.failed == 1 and row["status"] == "failed"
    assert "no complete revolution starts after settle = 0.04 s" in row["message"]


KILL_STUDY = {"base": "table1", "duration": "0.1 s", "settle": "0.04 s",
              "vary": {"bearings.upper_clearance": {"from": "10 um", "to": "16 um", "count": 4},
                       "bearings.viscosity": {"from": "4 mPa.s", "to": "8 mPa.s", "count": 5}}}


def test_killing_a_worker_midway_still_stores_every_case_exactly_once(tmp_path):
    from distributed import Client, LocalCluster
    out = tmp_path / "out"
    killed = {}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        pids = client.run(os.getpid)

        def kill_one_worker_once_cases_arrive():
            while not list(out.glob("cases/*.json")):
                time.sleep(0.005)
            killed["pid"] = next(iter(pids.values()))
            killed["done_then"] = len(list(out.glob("cases/*.json")))
            os.kill(killed["pid"], signal.SIGKILL)

        killer = threading.Thread(target=kill_one_worker_once_cases_arrive, daemon=True)
        killer.start()
        run = run_study(KILL_STUDY, out, scheduler=cluster.scheduler_address, progress=False)
        killer.join(5)
        after = client.run(os.getpid)
    assert killed["done_then"] < 20                 # the worker died while cases were left
    assert killed["pid"] not in after.values()      # it was replaced (the nanny restarts it)
    rows = summary_rows(out)
    assert run.errors == [] and run.ok == 20
    assert len(rows) == 20 and len({r["case_id"] for r in rows}) == 20
    assert {r["case_id"] for r in rows} == {c.case_id for c in generate_cases(load_study(KILL_STUDY))}


def test_killing_the_client_and_rerunning_runs_only_the_missing_cases(tmp_path):
    study_file = tmp_path / "study.toml"
    study_file.write_text('base = "table1"\nduration = "0.1 s"\nsettle = "0.04 s"\n[vary]\n'
                          '"bearings.upper_clearance" = { from = "10 um", to = "16 um", count = 4 }\n'
                          '"bearings.viscosity" = { from = "4 mPa.s", to = "8 mPa.s", count = 6 }\n')
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "fmu_src"), os.environ.get("PYTHONPATH", "")])}
    command = [sys.executable, "-m", "compressor.sweep", str(study_file), "--out", str(out), "--workers", "2"]
    first = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while len(list(out.glob("cases/*.json"))) < 3 and first.poll() is None and time.monotonic() < deadline:
            time.sleep(0.005)
        os.kill(first.pid, signal.SIGKILL)            # the client dies without any clean-up
    finally:
        first.wait()
        try:
            os.killpg(first.pid, signal.SIGKILL)      # and its orphaned worker processes
        except ProcessLookupError:
            pass
    kept = {p.name: p.read_bytes() for p in out.glob("cases/*.json")}
    assert 3 <= len(kept) < 24, len(kept)
    second = subprocess.run(command + ["--quiet"], env=env, capture_output=True, text=True, timeout=300)
    assert second.returncode == 0, second.stderr
    assert f"ran {24 - len(kept)} cases" in second.stdout and f"skipped {len(kept)}" in second.stdout
    rows = summary_rows(out)
    assert len(rows) == 24 and len({r["case_id"] for r in rows}) == 24
    by_run = {}
    for r in rows:
        by_run.setdefault(r["run_id"], []).append(r["case_id"])
    assert sorted(len(v) for v in by_run.values()) == sorted([len(kept), 24 - len(kept)])
    for name, data in kept.items():                  # the first run's files are untouched
        assert (out / "cases" / name).read_bytes() == data
    assert not list(out.glob("cases/.*.tmp"))
    assert json.loads((out / "study.json").read_text())["keys"] == ["bearings.upper_clearance", "bearings.viscosity"]


def test_the_plots_mark_the_failed_cases_and_are_written_at_150_dpi(small_grid_run):
    from PIL import Image
    from compressor.sweep import plot_study
    from compressor.sweep.plots import StudyResults
    _, out = small_grid_run
    results = StudyResults(out)
    assert results.main == ["bearings.upper_clearance", "bearings.viscosity"]
    coords, values, failed = results.points("upper_h_min")
    assert list(failed) == list(coords[:, 1] == 1e-5)            # the contact cases
    assert np.isnan(values[failed]).all() and (values[~failed] > 0.1e-6).all()
    for path in plot_study(out):
        assert Image.open(path).info["dpi"] == pytest.approx((150, 150), abs=0.1), path
    with pytest.raises(ParameterError, match="summary.parquet: missing"):
        plot_study(out / "cases")


def test_workers_with_another_version_of_the_package_are_refused():
    from compressor.sweep.case_run import code_fingerprint
    from compressor.sweep.runner import WorkerSetupError, check_workers

    class Cluster:   # stands for a Client: client.run(f) answers {worker address: f's result}
        def __init__(self, answers):
            self.answers = answers

        def run(self, function):
            if isinstance(self.answers, Exception):
                raise self.answers
            return self.answers

    here = code_fingerprint()
    assert len(check_workers(Cluster({"tcp://a:1": (1, "", here)}))) == 1
    with pytest.raises(WorkerSetupError, match=r"another version .* tcp://b:2 \(code 000000000000\)"):
        check_workers(Cluster({"tcp://a:1": (1, "", here), "tcp://b:2": (2, "", "000000000000")}))
    with pytest.raises(WorkerSetupError, match="install this project on every worker"):
        check_workers(Cluster(ModuleNotFoundError("No module named 'compressor'")))
