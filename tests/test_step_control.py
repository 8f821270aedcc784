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


CASES = {   # name -> (parameter set, changes)
    "short": ("table1", {}), "long": ("table1", {"bearings__model": "long"}),
    "finite": ("table1", {"bearings__model": "finite"}),
    "short, 10 um": ("table1", {"bearings__upper_clearance": 10e-6, "bearings__lower_clearance": 10e-6}),
    "short, 12 um": ("table1", {"bearings__upper_clearance": 12e-6, "bearings__lower_clearance": 12e-6}),
    # the real gas with reed valves: their impacts reach the bearings through the gas force, and the
    # reeds' own local error is in the norm (valves.reed_error_scale; measured margins 2.1x here)
    "R134a, reed valves": ("lbp_r134a", {}),
}


def case_parameters(case, **changes):
    name, own = CASES[case]
    return load_parameters(name).replace(**own, **changes)


@functools.cache
def reference(case):
    """The tight run of CASES[case]: its extremes and result (computed once per session)."""
    return extremes(case_parameters(case, **TIGHT_REFERENCE))


@pytest.mark.parametrize("case", CASES)
def test_error_controlled_steps_meet_the_accuracy_targets_in_both_bearings(case):
    params = case_parameters(case)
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


def test_the_reeds_out_of_the_error_norm_miss_the_lower_bearing_peak_pressure():
    """lbp_r134a with each reed's error measured in its whole stopper lift (reed_error_scale 1, the
    reeds nearly out of the norm): the discharge reed's closing at top dead centre is under-resolved
    and the lower bearing's p_max misses (1.34e-2 measured; without the reeds' term 2.1e-2), while the
    default's 0.05 leaves 4.8e-3: what the reeds' term is for."""
    ref, _ = reference("R134a, reed valves")
    loose, _ = extremes(case_parameters("R134a, reed valves", valves__reed_error_scale=1.0))
    default, _ = extremes(case_parameters("R134a, reed valves"))
    errors = [np.max(np.abs(got[1:] / ref[1:] - 1.0), axis=0)[3] for got in (loose, default)]
    assert errors[0] > TARGETS[3] > 2.0 * errors[1]
