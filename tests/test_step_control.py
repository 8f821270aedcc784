"""Error-controlled Newmark steps on the compressor: per-revolution extremes of both bearings
against a tight reference run (steps <= 2 us, corrector tolerance 1e-10, the full shaft: the error
of the default integrator and reduced shaft together), for the three film models and for a
clearance study.

Targets (issue "Ten times faster"): h_min within 1e-3 and p_max within 1e-2, relative, in every
revolution after the first (the start from bottom dead centre with a guessed orbit).
"""
import functools

import numpy as np
import pytest

from compressor.parameters import load_parameters
from compressor.simulation import TIGHT_REFERENCE, simulate

T_END = 0.1   # 5 revolutions at 2990 rpm
EXTREMES = ("upper_h_min", "upper_p_max", "lower_h_min", "lower_p_max")
TARGETS = np.array([1e-3, 1e-2, 1e-3, 1e-2])


def extremes(params):
    result = simulate(params, t_end=T_END, output_interval=1e-3)
    return np.array([[r[k] for k in EXTREMES] for r in result.revolutions]), result


CASES = {"short": {}, "long": {"bearings__model": "long"}, "finite": {"bearings__model": "finite"},
         "short, 10 um": {"bearings__upper_clearance": 10e-6, "bearings__lower_clearance": 10e-6},
         "short, 12 um": {"bearings__upper_clearance": 12e-6, "bearings__lower_clearance": 12e-6}}


@functools.cache
def reference(case):
    """The tight run of CASES[case]: its extremes and result (computed once per session)."""
    return extremes(load_parameters("table1").replace(**CASES[case], **TIGHT_REFERENCE))


@pytest.mark.parametrize("case", CASES)
def test_error_controlled_steps_meet_the_accuracy_targets_in_both_bearings(case):
    params = load_parameters("table1").replace(**CASES[case])
    assert params.integrator.error_tolerance > 0.0   # the default takes error-controlled steps
    got, run = extremes(params)
    ref, tight = reference(case)
    assert len(got) == len(ref) >= 4
    errors = np.max(np.abs(got[1:] / ref[1:] - 1.0), axis=0)
    assert np.all(errors <= TARGETS), dict(zip(EXTREMES, errors))
    assert run.steps < tight.steps / 10   # and the steps are the error's, not the reference's


def test_the_step_cap_alone_misses_the_lower_bearing_peak_pressure():
    """The same comparison with the steps set by a 50 us cap: the lower bearing's p_max is under-
    resolved (2.8e-2 over these 0.1 s, 3.1e-2 over 0.2 s, measured): what the error control is for."""
    params = load_parameters("table1").replace(integrator__error_tolerance=0.0, integrator__max_step=5e-5)
    got, _ = extremes(params)
    ref, _ = reference("short")   # TIGHT_REFERENCE replaces what this run changes
    errors = np.max(np.abs(got[1:] / ref[1:] - 1.0), axis=0)
    assert errors[3] > TARGETS[3]
