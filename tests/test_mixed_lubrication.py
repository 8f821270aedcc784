"""Mixed lubrication of the whole compressor: the asperities carry the journals where the film
cannot (start from rest, stall, thin oil), the runs of smooth films are the limit of a
vanishing roughness, the energy balances, and the two engines agree on the asperities too.

References: the smooth-film runs are tests/data/smooth_film.npz, the per-output values of the model
without asperity contact (table1, each film theory; native 0.1 s, Python 0.01 s, 1 ms samples),
kept from the identity store of that model. Energies from the outputs by the trapezoidal rule.
"""
import math

import numpy as np
import pytest

from compressor.errors import SeizureError
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor.results import SUMMARY_NAMES
from compressor.simulation import simulate
from compressor.sweep import case_summary
from pathlib import Path

SMOOTH_FILM = Path(__file__).resolve().parent / "data" / "smooth_film.npz"
TABLE1 = load_parameters("table1")
FILM_OUTPUTS = ("upper_h_min", "upper_p_max", "lower_h_min", "lower_p_max")


def both_bearings(key, value):
    return {f"bearings.upper_{key}": value, f"bearings.lower_{key}": value}


# thin oil (1 mPa.s) on rough surfaces (sigma = 1.5 um in a 15 um clearance): the upper journal runs
# on its asperities over part of every revolution (h_min / sigma ~ 1), 12 % of the motor's work
ROUGH = TABLE1.with_values({"bearings.viscosity": 1e-3, **both_bearings("surface_roughness", 1.5e-6)})


@pytest.mark.parametrize("engine, t_end", [("native", 0.1), ("python", 0.01)])
@pytest.mark.parametrize("theory", ["short", "long", "finite"])
def test_a_vanishing_roughness_gives_the_smooth_film_runs(engine, t_end, theory):
    """sigma = 1e-12 m: the asperities never touch, the film stays below its eccentricity limit, and
    the outputs and the per-revolution extremes of the model without contact come back within 1e-9
    (measured ~1e-12: the static equilibrium's bisection ends at another float)."""
    smooth = load_parameters("table1").with_values(
        {"bearings.model": theory, "integrator.engine": engine, **both_bearings("surface_roughness", 1e-12)})
    result = simulate(smooth, t_end=t_end, output_interval=1e-3)
    reference = np.load(SMOOTH_FILM)
    key = f"{engine}_{theory}"
    np.testing.assert_array_equal(result.time, reference[f"{key}_time"])
    for name in FILM_OUTPUTS:
        np.testing.assert_allclose(result[name], reference[f"{key}_{name}"], rtol=1e-9, atol=0.0, err_msg=name)
        per_revolution = [r[name] for r in result.revolutions]
        np.testing.assert_allclose(per_revolution, reference[f"{key}_revolution_{name}"], rtol=1e-9, atol=0.0)
    assert max(result["upper_contact_force"].max(), result["lower_contact_force"].max()) == 0.0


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


def test_a_start_against_the_full_pressure_difference_stalls_in_the_compression_stroke():
    """The bundled `stall` set (a 0.3 N.m low-starting-torque motor, 1.1 / 15 bar, at rest at bottom
    dead centre): the crank runs into the compression stroke on its asperities, the gas spring stops
    it short of top dead centre and drives it back, without a failed step."""
    model = CompressorModel(load_parameters("stall"))
    start = model.outputs()
    assert min(start["upper_contact_force"], start["lower_contact_force"]) == pytest.approx(85.0, rel=1e-3)
    theta0, speeds, angles = start["crank_angle_total"], [], []
    for t in np.arange(0.01, 0.2001, 0.01):
        model.advance_to(t)
        out = model.outputs()
        speeds.append(out["crank_speed"])
        angles.append(out["crank_angle_total"] - theta0)
    assert speeds[0] > 0.0 and min(speeds) < 0.0             # ran forward, then was driven back
    assert 0.0 < max(angles) < math.pi                        # did not reach top dead centre
    assert max(out["upper_contact_work"], out["lower_contact_work"]) > 0.0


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


@pytest.mark.parametrize("case", ["rough", "startup"])
def test_both_engines_take_the_same_steps_on_the_asperities(case):
    """As tests/test_native.py for the smooth films: the same steps and outputs within 1e-8 of their
    largest value, with the journals on their asperities (contact force, friction and its tangent)."""
    params = ROUGH if case == "rough" else load_parameters("startup")
    runs = run_both(params, t_end=0.012, samples=6)
    (po, ps), (no, ns) = runs["python"], runs["native"]
    assert (ns.steps, ns.rejected) == (ps.steps, ps.rejected)
    assert max(o["upper_contact_force"] for o in po) > 1.0   # the case is on its asperities
    for name in po[0]:
        ref = np.array([o[name] for o in po])
        got = np.array([o[name] for o in no])
        assert np.max(np.abs(got - ref)) <= 1e-8 * max(np.max(np.abs(ref)), 1e-30), name


@pytest.mark.parametrize("model", ["short", "finite"])
def test_the_example_study_at_its_lowest_viscosity_completes_with_its_contact_figures(model):
    """models/studies/clearance_viscosity.toml's lowest viscosity, 0.01 mPa.s (refrigerant vapour), at
    its smallest, middle and largest upper clearance: each case runs (or stops only at seizure)
    and its summary carries the contact figures: the journals ride on their asperities."""
    for clearance in (8e-6, 14e-6, 20e-6):
        params = TABLE1.with_values({"bearings.viscosity": 1e-5, "bearings.upper_clearance": clearance,
                                     "bearings.model": model})
        try:
            result = simulate(params, t_end=0.1, output_interval=1e-3)
        except SeizureError:
            continue
        summary, rows = case_summary(result, settle=0.04)
        assert len(rows[0]) == len(SUMMARY_NAMES)
        assert summary["upper_max_contact_force"] > 1.0
        assert summary["upper_min_film_parameter"] < 3.0
        assert summary["upper_contact_work_per_revolution"] > 0.0
