"""Mixed lubrication of the whole compressor: the asperities carry the journals where the film
cannot (start from rest, stall, thin oil), the runs of smooth films are the limit of a
vanishing roughness, the energy balances, and the two engines agree on the asperities too.

References: the smooth-film runs are those of the same bearings built without a contact model;
the converged start from rest is the same run at steps <= 5 us and tolerance 1e-8. Energies from
the outputs by the trapezoidal rule.
"""
import math

import numpy as np
import pytest

from compressor import system
from compressor.bearings import JournalBearing
from compressor.errors import SeizureError
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor.results import SUMMARY_NAMES
from compressor.simulation import simulate
from compressor.sweep import case_summary

TABLE1 = load_parameters("table1")
FILM_OUTPUTS = ("upper_h_min", "upper_p_max", "lower_h_min", "lower_p_max")


def both_bearings(key, value):
    return {f"bearings.upper_{key}": value, f"bearings.lower_{key}": value}


# thin oil (1 mPa.s) on rough surfaces (sigma = 1.5 um in a 15 um clearance): the upper journal runs
# on its asperities over part of every revolution (h_min / sigma ~ 1), 12 % of the motor's work
ROUGH = TABLE1.with_values({"bearings.viscosity": 1e-3, **both_bearings("surface_roughness", 1.5e-6)})


def without_contact_models(monkeypatch):
    """Bearings built without an asperity contact model (contact=None): the smooth-film model."""
    original = system.bearing_from_parameters

    def smooth_bearing(params, side):
        b = original(params, side)
        return JournalBearing(b.radius, b.length, b.clearance, b.viscosity, b.model, b.region, None, b.name)
    monkeypatch.setattr(system, "bearing_from_parameters", smooth_bearing)


@pytest.mark.parametrize("engine, t_end", [("native", 0.1), ("python", 0.01)])
@pytest.mark.parametrize("theory", ["short", "long", "finite"])
def test_a_vanishing_roughness_gives_the_smooth_film_runs(engine, t_end, theory, monkeypatch):
    """sigma = 1e-12 m: the asperities never touch and the film stays below its eccentricity limit,
    so the outputs and per-revolution extremes are those of the same bearings without a contact
    model within 1e-9 (measured ~1e-12: the static equilibrium's bisection ends at another float)."""
    params = load_parameters("table1").with_values(
        {"bearings.model": theory, "integrator.engine": engine, **both_bearings("surface_roughness", 1e-12)})
    rough = simulate(params, t_end=t_end, output_interval=1e-3)
    without_contact_models(monkeypatch)
    smooth = simulate(params, t_end=t_end, output_interval=1e-3)
    np.testing.assert_array_equal(rough.time, smooth.time)
    for name in FILM_OUTPUTS:
        np.testing.assert_allclose(rough[name], smooth[name], rtol=1e-9, atol=0.0, err_msg=name)
        np.testing.assert_allclose([r[name] for r in rough.revolutions], [r[name] for r in smooth.revolutions],
                                   rtol=1e-9, atol=0.0, err_msg=name)
    assert max(rough["upper_contact_force"].max(), rough["lower_contact_force"].max()) == 0.0


def test_a_start_from_rest_runs_up_to_speed_and_lifts_the_journals_off_their_asperities():
    """The bundled `startup` set (pressures equalized, at rest): at t = 0 the asperities alone carry
    the 85 N preload of each journal (0.1 %), the start winding's locked-rotor torque drives; the
    films lift the journals (no contact force left) and the crank runs up to the speed where the
    run winding's torque meets the friction (slip < 1 %, the load is friction alone)."""
    params = load_parameters("startup")
    model = CompressorModel(params)
    start = model.outputs()
    for b in ("upper", "lower"):
        assert start[f"{b}_contact_force"] == pytest.approx(85.0, rel=1e-3)
        assert start[f"{b}_film_parameter"] < 1.0
    assert start["crank_speed"] == 0.0 and start["applied_torque"] == pytest.approx(params.motor.locked_rotor_torque)
    speeds, works = [], []
    for t in np.arange(0.05, 0.501, 0.05):
        model.advance_to(t)
        out = model.outputs()
        speeds.append(out["crank_speed"])
        works.append(out["upper_contact_work"] + out["lower_contact_work"])
    assert speeds[-1] == pytest.approx(params.motor.synchronous_speed, rel=1e-2)
    assert all(b > a for a, b in zip(speeds[:6], speeds[1:7]))   # runs up
    assert out["upper_contact_force"] == out["lower_contact_force"] == 0.0
    assert min(out["upper_film_parameter"], out["lower_film_parameter"]) > 6.0
    assert works[0] > 0.0 and works[-1] == works[-3]   # friction work while on the asperities only


def test_a_start_against_the_full_pressure_difference_stalls_and_creeps_over_top_dead_centre_as_the_gas_leaks():
    """The bundled `stall` set (a 0.3 N.m low-starting-torque motor, 1.1 / 15 bar, at rest at bottom
    dead centre): the crank runs into the compression stroke on its asperities, the gas spring stops
    it short of top dead centre and drives it back, and it rocks within the stroke. The gas leaks
    past the piston, the rocking dies out, and the motor creeps the crank forward on its asperities
    (~0.2 rad/s at 10 s, the lower journal's contact carrying more than a third of the preload); at
    ~11 s it passes top dead centre and runs up (measured); no failed step."""
    params = load_parameters("stall")
    model = CompressorModel(params)
    start = model.outputs()
    assert min(start["upper_contact_force"], start["lower_contact_force"]) == pytest.approx(85.0, rel=1e-3)
    theta0, times, out = start["crank_angle_total"], np.arange(0.01, 13.0001, 0.01), []
    for t in times:
        model.advance_to(t)
        out.append(model.outputs())
    speed = np.array([o["crank_speed"] for o in out])
    angle = np.array([o["crank_angle_total"] for o in out]) - theta0
    rocking = times < 0.4
    assert speed[0] > 0.0 and min(speed[rocking]) < 0.0 and max(speed[20:40]) > 0.0   # forward, back, forward
    assert 0.0 < max(angle[rocking]) < math.pi and min(angle[rocking]) > -math.pi      # within the stroke
    creeping = (times > 9.8) & (times < 10.4)
    assert np.all((speed[creeping] > 0.0) & (speed[creeping] < 1.0))
    assert min(o["lower_contact_force"] for o, c in zip(out, creeping) if c) > 0.33 * params.operation.preload_x
    assert angle[-1] > 4.0 * math.pi and speed[-1] > 0.5 * params.motor.synchronous_speed   # over and running
    assert max(out[-1]["upper_contact_work"], out[-1]["lower_contact_work"]) > 0.0


def test_with_the_torque_at_zero_the_compressor_coasts_to_rest_and_the_journals_settle_on_their_asperities():
    """From steady running, crank_torque = 0: the gas and the friction brake the crank; it stops short
    of a top dead centre within 1.5 s and rocks on the gas, never through a top dead centre. The gas
    leaks past the piston and the films shear, the rocking dies out, and once the journals touch
    their asperities their friction holds the crank (at ~19 s; measured). Then the gas is back at the
    shell pressure and the journals sink onto their asperities, which take the preload (82.7 N of
    85 N at 39 s, the squeeze film carrying the rest: measured); no failed step. "At rest": the
    regularised boundary friction (friction_slip_speed) lets the crank creep under what is left of
    the gas torque while the gas leaks down, ~1e-4 rad/s (measured: 1.2e-3 rad over 25..40 s)."""
    model = CompressorModel(TABLE1)
    model.advance_to(0.1)
    model.inputs.use_torque_input, model.inputs.crank_torque = True, 0.0
    times = np.arange(0.2, 40.0001, 0.1)
    out = []
    for t in times:
        model.advance_to(t)
        out.append(model.outputs())
    speed = np.array([o["crank_speed"] for o in out])
    angle = np.array([o["crank_angle_total"] for o in out])
    stopped = np.argmax(speed < 0.0)
    assert speed[0] > 200.0 and 0 < stopped and times[stopped] <= 1.5 + 1e-9
    turns = np.floor(angle[stopped:] / (2.0 * math.pi))   # top dead centres at multiples of 2 pi
    assert turns.min() == turns.max()
    at_rest = times > 25.0
    assert np.abs(speed[at_rest]).max() < 1e-3 and np.ptp(angle[at_rest]) < 1e-2   # the creep of the docstring
    assert out[-1]["cylinder_pressure"] == pytest.approx(TABLE1.gas.shell_pressure, rel=2e-3)
    preload = TABLE1.operation.preload_x
    for side in ("upper", "lower"):
        force = np.array([o[f"{side}_contact_force"] for o in out])[at_rest]
        assert np.all(np.diff(force) > 0.0) and force[-1] > 0.95 * preload
        assert out[-1][f"{side}_film_parameter"] < 0.5


def test_motor_work_is_indicated_work_plus_film_and_asperity_friction():
    """Over a revolution of steady running in mixed lubrication: motor work = indicated work on the
    gas + film friction + asperity friction within 0.5 % (what is left: the squeeze film's and the
    shaft's damping, the kinetic energy's change, the trapezoidal rule; measured 0.2 %); the
    asperities take more than 5 % of it, and the per-revolution contact work of the summary is the
    friction torque's work within 0.5 %."""
    result = simulate(ROUGH, t_end=0.16, output_interval=1e-5)
    last = result.revolutions[-1]
    window = (result.time >= last["t_start"]) & (result.time <= last["t_end"])
    t, speed = result.time[window], result["crank_speed"][window]

    def work(power):
        return np.trapezoid(power[window], t)

    motor = work(result["applied_torque"] * result["crank_speed"])
    indicated = -work(result["gas_force"] * result["piston_velocity"])
    friction = {b: work(result[f"{b}_friction_torque"] * result["crank_speed"]) for b in ("upper", "lower")}
    asperity = {b: work(result[f"{b}_contact_friction_torque"] * result["crank_speed"]) for b in ("upper", "lower")}
    assert indicated + sum(friction.values()) == pytest.approx(motor, rel=5e-3)
    assert sum(asperity.values()) > 0.05 * motor
    for b in ("upper", "lower"):
        assert last[f"{b}_contact_work"] == pytest.approx(asperity[b], rel=5e-3, abs=1e-6)
    assert speed.min() > 0.9 * speed.max()   # steady running


def run_both(params, t_end, samples):
    runs = {}
    for engine in ("python", "native"):
        model = CompressorModel(params.with_values({"integrator.engine": engine}))
        outs = []
        for k in range(1, samples + 1):
            model.advance_to(t_end * k / samples)
            outs.append(model.outputs())
        runs[engine] = (outs, model.state)
    return runs


def test_both_engines_take_the_same_steps_on_the_asperities():
    """As tests/test_native.py for the smooth films: the same steps and outputs within 1e-8 of their
    largest value, with the journals on their asperities (contact force, friction and its tangent)."""
    runs = run_both(ROUGH, t_end=0.012, samples=6)
    (po, ps), (no, ns) = runs["python"], runs["native"]
    assert (ns.steps, ns.rejected) == (ps.steps, ps.rejected)
    assert max(o["upper_contact_force"] for o in po) > 1.0   # the case is on its asperities
    for name in po[0]:
        ref = np.array([o[name] for o in po])
        got = np.array([o[name] for o in no])
        assert np.max(np.abs(got - ref)) <= 1e-8 * max(np.max(np.abs(ref)), 1e-30), name


def test_from_rest_both_engines_follow_the_converged_run():
    """A start from rest (the `startup` set) over its first 10 ms, the journals on their asperities:
    the squeeze film of a journal at rest has a kink at zero velocity, so the two engines' last-bit
    differences take them on different steps (they agree step for step only while the journals
    turn: 446 and 460 steps here). Each follows the converged run (steps <= 5 us, tolerance 1e-8)
    within 2e-4 in crank speed and 5e-4 in contact force (measured: native 8.2e-5 / 2.7e-5, Python
    7.4e-5 / 3.2e-5; with the plain rule on the asperities 3.6e-4 / 3.3e-4 and 8.3e-4 / 9.1e-4)."""
    params = load_parameters("startup")
    converged = CompressorModel(params.with_values({"integrator.max_step": 5e-6, "integrator.initial_step": 5e-6,
                                                    "integrator.tolerance": 1e-8}))
    converged.advance_to(0.01)
    ref = converged.outputs()
    for engine in ("native", "python"):
        model = CompressorModel(params.with_values({"integrator.engine": engine}))
        model.advance_to(0.01)
        out = model.outputs()
        assert out["crank_speed"] == pytest.approx(ref["crank_speed"], rel=2e-4), engine
        for b in ("upper", "lower"):
            assert out[f"{b}_contact_force"] == pytest.approx(ref[f"{b}_contact_force"], rel=5e-4), (engine, b)


@pytest.mark.parametrize("model", ["short", "finite"])
def test_the_example_study_at_its_lowest_viscosity_completes_with_its_contact_figures(model):
    """models/studies/clearance_viscosity.toml's lowest viscosity, 0.01 mPa.s (refrigerant vapour), at
    its smallest, middle and largest upper clearance: each case runs (or stops only at seizure)
    and its summary carries the contact figures: the journals ride on their asperities."""
    ran = []
    for clearance in (8e-6, 14e-6, 20e-6):
        params = TABLE1.with_values({"bearings.viscosity": 1e-5, "bearings.upper_clearance": clearance,
                                     "bearings.model": model})
        try:
            result = simulate(params, t_end=0.1, output_interval=1e-3)
        except SeizureError:
            continue
        ran.append(clearance)
        summary, rows = case_summary(result, settle=0.04)
        assert len(rows[0]) == len(SUMMARY_NAMES)
        assert summary["upper_max_contact_force"] > 1.0
        assert summary["upper_min_film_parameter"] < 3.0
        assert summary["upper_contact_work_per_revolution"] > 0.0
    # the cases did run: all three ride on their asperities without seizing (measured, both theories),
    # so a seizure of every case cannot pass as a check of their figures
    assert ran == [8e-6, 14e-6, 20e-6]


@pytest.fixture(scope="module")
def converged_start():
    """The `startup` set's state at 0.04 s from steps <= 5 us, tolerance 1e-8 (full shaft)."""
    converged = CompressorModel(load_parameters("startup").with_values(
        {"integrator.max_step": 5e-6, "integrator.initial_step": 5e-6, "integrator.tolerance": 1e-8,
         "shaft.reduction": "full"}))
    converged.advance_to(0.04)
    return converged.outputs()


@pytest.mark.parametrize("reduction", ["full", "craig_bampton"])
def test_a_start_from_rest_follows_the_converged_run_at_every_communication_step(converged_start, reduction):
    """The `startup` set to 0.04 s in chunks of 0.5, 1, 2, 2.5 and 10 ms (native engine), with the
    full and the reduced shaft: the steps that start on the asperities take Newmark's numerically
    damped rule (integrator.contact_damping), so the journals' stiff ringing on the asperities dies
    out instead of driving the iterates across the squeeze film's kink at zero velocity. Every run
    then lands where the converged full-shaft run does: both contact forces within 1e-3 (measured
    1.3e-4 full, 6.9e-4 reduced) and the speed within 1e-4 (1.3e-5, 2.8e-5), in fewer than 2 000
    steps (1 000-1 161). With the plain rule (contact_damping 0) the step path is chaotic: 967 to
    24 631 steps, contact forces 2 % apart, and a reduced shaft in 2.5 ms chunks stuck on the
    asperities (63.6 N against 19.6 N: docs/model.md)."""
    params = load_parameters("startup").with_values({"shaft.reduction": reduction})
    for chunk in (5e-4, 1e-3, 2e-3, 2.5e-3, 1e-2):
        model = CompressorModel(params)
        for k in range(1, int(round(0.04 / chunk)) + 1):
            model.advance_to(k * chunk)
        out = model.outputs()
        assert model.state.steps < 2000, chunk
        for b in ("upper", "lower"):
            assert out[f"{b}_contact_force"] == pytest.approx(converged_start[f"{b}_contact_force"], rel=1e-3), (chunk, b)
        assert out["crank_speed"] == pytest.approx(converged_start["crank_speed"], rel=1e-4), chunk
