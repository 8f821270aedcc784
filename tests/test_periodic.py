"""Operating points (compressor.operating_point, periodic.py): the periodic state found revolution by
revolution equals a long transient's, a warm start finds the same point sooner, a point that does not
settle within its cap says so, and the point's powers balance."""
import numpy as np
import pytest

import compressor
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor.periodic import Periodicity, revolution_values
from compressor.results import window_mean

CASES = {   # name -> (parameter set, changes)
    "short": ("table1", {}),
    "finite": ("table1", {"bearings__model": "finite"}),
    "real gas, reeds": ("lbp_r134a", {}),
}


def params_of(case):
    name, changes = CASES[case]
    return load_parameters(name).replace(**changes)


@pytest.mark.parametrize("case", CASES)
def test_the_operating_point_is_the_long_transients_last_revolution(case):
    """The converged revolution against the last of a 1 s run (~50 revolutions): every compared
    quantity within its Periodicity tolerance (the revolutions of the settled run itself differ by up
    to 1.7e-3 in p_max and 2e-4 in h_min: the step control's noise); and it took a handful of
    revolutions, not fifty."""
    params = params_of(case)
    point = compressor.operating_point(params)
    assert point.converged and 3 <= point.revolutions <= 12, point.changes
    transient = CompressorModel(params)
    transient.advance_to(1.0)
    assert len(transient.revolutions()) > 40
    expected, got = revolution_values(transient), dict(point.figures, **point.row)
    tolerances = Periodicity()
    for name, value in expected.items():
        assert got[name] == pytest.approx(value, rel=tolerances.tolerance(name), abs=1e-12), name


def test_a_warm_start_finds_the_same_point_in_fewer_revolutions():
    """From table1's point, the point at a 12 um upper clearance: the cold start's figures within the
    tolerances, in fewer revolutions (measured 5 cold, 3 warm)."""
    near = load_parameters("table1").replace(bearings__upper_clearance=12e-6)
    cold = compressor.operating_point(near)
    warm = compressor.operating_point(near, start=compressor.operating_point("table1"))
    assert cold.converged and warm.converged and warm.revolutions < cold.revolutions
    tolerances = Periodicity()
    for name in tolerances.compared():
        a, b = dict(cold.figures, **cold.row)[name], dict(warm.figures, **warm.row)[name]
        assert b == pytest.approx(a, rel=tolerances.tolerance(name), abs=1e-12), name


def test_a_point_that_does_not_settle_within_its_cap_says_so():
    """Two revolutions from the guessed orbit are not periodic: converged False, the changes that
    are still above their tolerances named in `changes`."""
    point = compressor.operating_point("table1", Periodicity(max_revolutions=2))
    assert not point.converged and point.revolutions == 2
    assert any(point.changes[name] > Periodicity().tolerance(name) for name in point.changes)


@pytest.mark.parametrize("case", ["short", "real gas, reeds"])
def test_the_shaft_power_is_the_indicated_power_and_the_bearings_losses(case):
    """Over the periodic revolution, shaft power = indicated power + the films' friction torque times
    the speed + the films' work on the journals' orbits, -F . v (the orbit's squeeze and whirl): within
    2e-3 of the shaft power (measured 4e-4: the shaft's structural damping and the velocities'
    differences over the 0.1 ms samples). Without the orbits' share (0.25 W of 72.7) it would be
    3.1e-3 off, and a friction torque 10 % off 3.5e-3."""
    point = compressor.operating_point(params_of(case))
    r, t_a, t_b = point.result, point.row["t_start"], point.row["t_end"]
    friction = window_mean(r.time, (r["upper_friction_torque"] + r["lower_friction_torque"]) * r["crank_speed"], t_a, t_b)
    orbits = sum(window_mean(r.time, -(r[f"{b}_force_x"] * np.gradient(r[f"{b}_x"], r.time)
                                       + r[f"{b}_force_y"] * np.gradient(r[f"{b}_y"], r.time)), t_a, t_b)
                 for b in ("upper", "lower"))
    shaft, indicated = point.figures["shaft_power"], point.figures["indicated_power"]
    assert indicated > 0.0 and friction > 0.0 and orbits > 0.0
    assert abs(shaft - indicated - friction - orbits) < 2e-3 * shaft
