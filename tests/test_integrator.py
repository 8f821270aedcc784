"""Newmark integrator on linear oscillators: order, energy conservation, step rejection."""
import math

import numpy as np
import pytest

from compressor.errors import ConvergenceError
from compressor.integrator import NewmarkIntegrator, StepControl


class Oscillator:
    """m x'' + c x' + k x = f0 cos(wf t), written as the integrator's matrix system (z = a)."""

    def __init__(self, m=1.0, c=0.0, k=(2 * math.pi) ** 2, f0=0.0, wf=0.0, tangent=True):
        self.m, self.c, self.k, self.f0, self.wf, self.tangent = m, c, k, f0, wf, tangent
        self.accel_index = np.array([0])
        self.equation_rows = np.array([0])
        self.scale = np.array([1.0])

    def equations(self, t, x, v):
        return np.array([[self.m]]), np.array([self.f0 * math.cos(self.wf * t) - self.c * v[0] - self.k * x[0]])

    def on_asperities(self, x):
        return False

    def inner_acceleration_change(self, t):
        return 0.0

    def tangents(self, t, x, v):
        if not self.tangent:   # plain substitution, as the paper iterates the bearing forces
            return np.zeros((1, 1)), np.zeros((1, 1))
        return np.array([[self.k]]), np.array([[self.c]])


def run(problem, h, t_end, **ctl):
    control = StepControl(initial_step=h, min_step=min(h, 1e-9), max_step=h, tolerance=1e-12, **ctl)
    integ = NewmarkIntegrator(problem, control)
    state = integ.initial_state(0.0, np.array([1.0]), np.array([0.0]))
    energies = []
    state = integ.advance(state, t_end, lambda s: energies.append(
        0.5 * problem.m * s.v[0] ** 2 + 0.5 * problem.k * s.x[0] ** 2))
    return state, np.array(energies)


def test_second_order_convergence_on_a_damped_oscillator():
    p = Oscillator(c=0.4)
    wd = math.sqrt(p.k - 0.04)
    exact = math.exp(-0.2 * 1.0) * (math.cos(wd) + 0.2 / wd * math.sin(wd))
    errors = [abs(run(p, h, 1.0)[0].x[0] - exact) for h in (1e-2, 5e-3, 2.5e-3)]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert all(1.9 < o < 2.1 for o in orders)


def test_energy_is_conserved_on_an_undamped_oscillator():
    _, energies = run(Oscillator(), 0.05, 20.0)   # 400 steps of 1/20 period, ~ 20 periods
    assert np.ptp(energies) < 1e-12 * energies[0]


class OnAsperities(Oscillator):
    """The oscillator as a journal on its asperities: every step takes the contact rule."""

    def on_asperities(self, x):
        return True


@pytest.mark.parametrize("alpha", [0.0, 0.05, 0.2])
def test_on_the_asperities_a_stiff_mode_decays_by_the_damped_rules_spectral_radius(alpha):
    """A step that starts on the asperities takes Newmark's rule with gamma = 1/2 + alpha and beta =
    (1 + alpha)^2 / 4 (StepControl.contact_damping = alpha). Far above the step's frequency
    (omega h = 628) its amplification has the double eigenvalue -(1 - alpha) / (1 + alpha)
    (Hughes, The Finite Element Method, 9.1): the amplitude falls by that factor a step, within
    1e-3 (the finite omega h); alpha = 0 is the average-acceleration rule, which keeps it."""
    p = OnAsperities(k=(2 * math.pi * 1e3) ** 2)
    h, w = 0.1, 2 * math.pi * 1e3
    control = StepControl(initial_step=h, min_step=h, max_step=h, tolerance=1e-8, contact_damping=alpha)
    integ = NewmarkIntegrator(p, control)
    amplitudes = []
    integ.advance(integ.initial_state(0.0, np.array([1.0]), np.array([0.0])), 30.0,
                  lambda s: amplitudes.append(math.hypot(s.x[0], s.v[0] / w)))
    rate = (amplitudes[299] / amplitudes[199]) ** (1.0 / 100.0)
    assert rate == pytest.approx((1.0 - alpha) / (1.0 + alpha), rel=1e-3)
    if alpha == 0.0:
        assert rate == pytest.approx(1.0, abs=1e-9)


def test_off_the_asperities_the_contact_damping_leaves_the_rule_alone():
    """contact_damping acts only where a journal touches its asperities: the undamped oscillator off
    them conserves its energy with it as without it."""
    _, energies = run(Oscillator(), 0.05, 20.0, contact_damping=0.2)
    assert np.ptp(energies) < 1e-12 * energies[0]


def test_non_converging_steps_are_rejected_and_the_result_stays_accurate():
    # plain substitution on a stiff spring converges only for beta h^2 k / m < 1: h < 2 / w
    p = Oscillator(k=1e6, tangent=False)
    control = StepControl(initial_step=5e-3, min_step=1e-7, max_step=5e-3, tolerance=1e-10, max_iterations=30)
    integ = NewmarkIntegrator(p, control)
    times = [0.0]
    state = integ.advance(integ.initial_state(0.0, np.array([1.0]), np.array([0.0])), 0.01,
                          on_step=lambda s: times.append(s.t))
    assert state.rejected >= 2
    assert state.h < 2e-3
    reference = run(Oscillator(k=1e6), 1e-6, 0.01)[0].x[0]
    assert state.x[0] == pytest.approx(reference, abs=0.05)
    assert state.x[0] == pytest.approx(math.cos(1000 * 0.01), abs=0.05)
    # sharper: the average-acceleration rule turns (x, v / w) by exactly 2 atan(w h / 2) a step
    # (Hughes, The Finite Element Method, 9.1), over the steps actually taken
    turned = sum(2.0 * math.atan(1000.0 * h / 2.0) for h in np.diff(times))
    assert state.x[0] == pytest.approx(math.cos(turned), abs=1e-8)


def test_a_step_that_never_converges_is_a_clear_error():
    class Diverging(Oscillator):
        def equations(self, t, x, v):
            a, rhs = super().equations(t, x, v)
            return a, rhs * (np.nan if t > 0.05 else 1.0)
    integ = NewmarkIntegrator(Diverging(), StepControl(initial_step=1e-2, min_step=1e-6, max_step=1e-2))
    with pytest.raises(ConvergenceError, match="min_step"):
        integ.advance(integ.initial_state(0.0, np.array([1.0]), np.array([0.0])), 0.2)


def test_error_controlled_steps_converge_as_the_two_thirds_power_of_the_tolerance():
    """A local error of order h^3 held at the tolerance gives steps h ~ tol^(1/3) and, for this
    second-order rule, a global error ~ h^2 ~ tol^(2/3): 8x tighter is 2x the steps, 4x the accuracy.
    Read at a zero crossing (t = 1.25 periods), where x's error is the phase error itself."""
    p = Oscillator()
    runs = []
    for tol in (1e-6, 1.25e-7):
        control = StepControl(initial_step=1e-4, min_step=1e-9, max_step=0.1, tolerance=1e-12,
                              growth=1.5, error_tolerance=tol)
        integ = NewmarkIntegrator(p, control)
        state = integ.advance(integ.initial_state(0.0, np.array([1.0]), np.array([0.0])), 1.25)
        runs.append((abs(state.x[0] - math.cos(2.5 * math.pi)), state.steps))
    (e1, n1), (e2, n2) = runs
    assert 3.5 < e1 / e2 < 4.6, (e1, e2)
    assert 1.8 < n2 / n1 < 2.2, (n1, n2)


def test_error_controlled_steps_shorten_where_the_load_changes_fast():
    """A force pulse of width 1 ms on a slow oscillator: the steps inside it are much shorter than
    outside, and the response matches a run of fixed tiny steps."""
    class Pulsed(Oscillator):
        def equations(self, t, x, v):
            a, rhs = super().equations(t, x, v)
            return a, rhs + 1000.0 * math.exp(-((t - 0.5) / 1e-3) ** 2)
    times = [0.0]
    control = StepControl(initial_step=1e-4, min_step=1e-9, max_step=0.05, tolerance=1e-12, error_tolerance=1e-7)
    integ = NewmarkIntegrator(Pulsed(), control)
    state = integ.advance(integ.initial_state(0.0, np.array([1.0]), np.array([0.0])), 1.0,
                          on_step=lambda s: times.append(s.t))
    t = np.array(times)
    h = np.diff(t)
    mid = 0.5 * (t[1:] + t[:-1])
    assert np.median(h[np.abs(mid - 0.5) < 1e-3]) < 0.1 * np.median(h[mid > 0.8])
    fine = run(Pulsed(), 4e-5, 1.0)[0]
    assert state.x[0] == pytest.approx(fine.x[0], abs=2e-4)


def test_a_cap_below_the_initial_step_shortens_the_first_step_and_a_min_step_above_it_is_named():
    """The FMU exposes max_step, not initial_step: a host that sets max_step below table1's 20 us
    initial step gets a first step at the cap, not a refusal naming a parameter it cannot set."""
    from compressor.errors import ParameterError
    from compressor.model import CompressorModel
    from compressor.parameters import load_parameters
    params = load_parameters("table1").replace(integrator__max_step=1e-5)
    model = CompressorModel(params)
    assert model.state.h == 1e-5
    model.advance_to(2e-4)
    assert model.state.steps >= 20 and model.time == pytest.approx(2e-4)
    with pytest.raises(ParameterError, match=r"integrator.min_step: 2e-05 s is above the first step "
                                             r"min\(initial_step, max_step\) = 1e-05 s"):
        params.replace(integrator__min_step=2e-5)
