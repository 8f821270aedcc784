"""The default compressor model: periodic steady state, physical bounds, energy balance."""
import math

import numpy as np
import pytest

from compressor.loads import GasCycle, InductionMotor
from compressor.model import OUTPUT_NAMES
from compressor.parameters import load_parameters
from compressor.simulation import simulate

PARAMS = load_parameters("table1")


@pytest.fixture(scope="module")
def run():
    return simulate(PARAMS, t_end=0.15, output_interval=5e-5)


def test_reaches_a_periodic_steady_state(run):
    revs = run.revolutions
    assert len(revs) >= 6
    a, b = revs[-2], revs[-1]
    for key in ("upper_h_min", "lower_h_min", "upper_p_max", "upper_max_orbit_radius", "mean_speed"):
        assert b[key] == pytest.approx(a[key], rel=5e-3), key


def test_orbits_stay_inside_the_clearance_and_speed_settles_near_the_papers(run):
    for b in ("upper", "lower"):
        radius = np.hypot(run[f"{b}_x"], run[f"{b}_y"])
        assert radius.max() < getattr(PARAMS.bearings, f"{b}_clearance")
        assert np.all(run[f"{b}_h_min"] > 0.0)
    rpm = run.revolutions[-1]["mean_speed"] * 60 / (2 * math.pi)
    assert rpm == pytest.approx(2990.0, rel=0.02)   # paper: 2990 rpm; our motor curve: 2-pole, 50 Hz
    # and where the motor curve meets the mean torque the gas cycle takes (Kloss curve, indicated
    # work / 2 pi): the speed ripple makes the mean of T(omega) differ from T(mean omega) by ~1e-4
    motor, mean_torque = InductionMotor.from_parameters(PARAMS), GasCycle.from_parameters(PARAMS).mean_torque()
    lo, hi = 0.5 * motor.synchronous_speed, motor.synchronous_speed
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if motor.torque(mid) > mean_torque else (lo, mid)
    assert run.revolutions[-1]["mean_speed"] == pytest.approx(lo, rel=1e-3)


def test_motor_energy_per_revolution_equals_the_indicated_work_plus_the_film_friction(run):
    # periodic state: kinetic energy returns, so input work = gas work + the films' viscous losses
    rev = run.revolutions[-1]
    m = (run.time >= rev["t_start"]) & (run.time <= rev["t_end"])
    energy = np.trapezoid(run["applied_torque"][m] * run["crank_speed"][m], run.time[m])
    friction = np.trapezoid((run["upper_friction_torque"][m] + run["lower_friction_torque"][m])
                            * run["crank_speed"][m], run.time[m])
    assert 0.02 < friction / energy < 0.06    # Petroff's estimate: ~2 x 2.7e-3 N m of ~0.23 N m
    assert energy == pytest.approx(GasCycle.from_parameters(PARAMS).indicated_work() + friction, rel=5e-3)


def test_the_papers_observations_hold(run):
    rev = run.revolutions[-1]
    m = (run.time >= rev["t_start"]) & (run.time <= rev["t_end"])
    angle = (np.degrees(run["crank_angle"][m]) + 180.0) % 360.0 - 180.0   # degrees after TDC
    # the paper's qualitative claims (section 4, the README's claims table), as the paper states
    # them; this model gives 12x, h_min 30 deg after TDC and 30 deg after the pressure peak, and
    # models/crosscheck holds those numbers to 0.2..1 %
    # maximum film pressure more than 6x the cylinder pressure
    assert run["upper_p_max"][m].max() > 6.0 * run["cylinder_pressure"][m].max()
    # minimum film thickness just after top dead centre, after the pressure peak (a delay)
    at_h_min = angle[np.argmin(run["upper_h_min"][m])]
    at_p_max = angle[np.argmax(run["upper_p_max"][m])]
    assert 0.0 < at_h_min < 60.0
    assert at_h_min - at_p_max > 5.0          # the minimum film comes after the pressure peak
    # the X film force of the upper bearing follows the cylinder pressure
    corr = np.corrcoef(run["upper_force_x"][m], run["cylinder_pressure"][m])[0, 1]
    assert corr > 0.9


def test_every_output_is_finite_over_the_run(run):
    assert set(run.series) == set(OUTPUT_NAMES)
    for name in OUTPUT_NAMES:
        assert np.all(np.isfinite(run[name])), name


def test_csv_stream_holds_every_sample_including_the_last(tmp_path):
    path = tmp_path / "run.csv"
    result = simulate(PARAMS, t_end=0.0025, output_interval=1e-3, csv_path=path)
    rows = path.read_text().splitlines()
    assert rows[0].split(",")[:2] == ["time", OUTPUT_NAMES[0]]
    times = [float(r.split(",")[0]) for r in rows[1:]]
    assert times == list(result.time) and times[-1] == pytest.approx(0.0025)


def test_the_stroke_turns_with_the_piston_only_while_a_valve_is_open():
    """loads.GasCycle.stroke: at the dead centres (a valve open: p on its plateau) the stroke is the
    piston's direction; in mid-stroke (valves closed) a piston that turns back keeps its stroke."""
    gas = GasCycle.from_parameters(PARAMS)
    # mid-compression at half the largest volume (2.3 bar), mid-re-expansion at twice the clearance volume (7 bar)
    for compressing, volume in ((True, 0.5 * gas.v_max), (False, 2.0 * gas.v_clear)):
        assert gas.ps < gas.pressure_at(volume, compressing) < gas.pd                # valves closed
        for velocity in (-1.0, 1.0):
            assert gas.stroke(volume, velocity, compressing) is compressing
    # at bottom dead centre (suction valve open) and top dead centre (discharge valve open)
    assert gas.stroke(gas.v_max, 0.5, False) and not gas.stroke(gas.v_max, -0.5, False)
    assert not gas.stroke(gas.v_clear, -0.5, True) and gas.stroke(gas.v_clear, 0.5, True)


def test_a_piston_rocking_in_mid_stroke_sees_a_conservative_gas_spring():
    """A crank that turns back in mid-compression (stall, coast-down) with the valves closed: the gas
    does no net work over the back-and-forth (the pressure returns along its polytrope), where
    the piston's direction alone would jump to the re-expansion curve (here at p_s) and keep a
    quarter of the forward work (table1's gas, 1.1 / 15 bar: 0.088 J of 0.37 J)."""
    gas = GasCycle.from_parameters(PARAMS)
    forward = np.linspace(gas.v_max, 0.6 * gas.v_max, 400)          # compression, then back
    path = np.concatenate((forward, forward[::-1]))
    velocity = np.concatenate((np.ones(400), -np.ones(400)))       # > 0 compresses
    stroke, pressures = False, []
    for volume, v in zip(path, velocity):
        stroke = gas.stroke(volume, v, stroke)
        pressures.append(gas.pressure_at(volume, stroke))
    work = -np.trapezoid(pressures, path)                           # work done on the gas (J)
    forward_work = -np.trapezoid(pressures[:400], forward)
    assert forward_work > 0.1
    assert abs(work) < 1e-9 * forward_work
    by_direction = [gas.pressure_at(volume, v > 0.0) for volume, v in zip(path, velocity)]
    assert -np.trapezoid(by_direction, path) > 0.2 * forward_work   # 0.088 J of 0.37


@pytest.mark.parametrize("with_speed, tolerance", [(True, 4e-7), (False, 1e-3)])
def test_per_revolution_mean_speed_is_that_of_the_exact_revolution(with_speed, tolerance):
    """A crank angle with a 10 % speed ripple once per revolution, sampled every 1 ms: theta(t) =
    w t + a sin(w t), so a revolution takes exactly 2 pi / w and its mean speed is w. The cubic
    Hermite of angle and speed misses a passage by at most a w^4 dt^4 / 384 / w (8 ns here: 4e-7 of
    a revolution); the chord by up to a w^2 dt^2 / 8 / w (measured: 1e-7 and 4e-5)."""
    from compressor.results import per_revolution
    w, a = 311.0, 0.1
    t = np.arange(0.0, 0.2, 1e-3)
    series = {"time": t, "crank_angle_total": w * t + a * np.sin(w * t)}
    if with_speed:
        series["crank_speed"] = w * (1.0 + a * np.cos(w * t))
    rows = per_revolution(series, {}, origin=0.5)
    assert len(rows) >= 8
    errors = [abs(r["mean speed"] / w - 1.0) for r in rows]
    assert max(errors) < tolerance
    if not with_speed:
        assert max(errors) > 1e-5   # measurably worse: what the speed samples are for
