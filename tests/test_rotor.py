"""Finite-element rotor against the analytic Rayleigh beam (pinned-pinned, at rest and spinning)."""
import math

import numpy as np
import pytest

from compressor.parameters import load_parameters
from compressor.rotor import Rotor, shaft_from_parameters

E, RHO, D, LEN = 2.1e11, 7850.0, 0.016, 0.5
FE_SHAFT = {"shaft.reduction": "full"}   # the compressor's shaft with every FE DOF (the default is reduced)
AREA, INERTIA = math.pi * D ** 2 / 4, math.pi * D ** 4 / 64


def pinned_pinned(n_elements):
    rotor = Rotor(np.linspace(0.0, LEN, n_elements + 1), D, E, RHO)
    fixed = [rotor.dof(0, 0), rotor.dof(0, 1), rotor.dof(n_elements, 0), rotor.dof(n_elements, 1)]
    return rotor, fixed


def rayleigh_whirl(n, speed):
    """Pinned-pinned spinning Rayleigh beam, mode n: backward and forward whirl (Hz).

    (rho A + rho I k^2) w^2 -/+ 2 rho I k^2 Omega w - E I k^4 = 0, k = n pi / L
    (e.g. Genta, Dynamics of Rotating Systems, sec. 5.4).
    """
    k = n * math.pi / LEN
    m = RHO * AREA + RHO * INERTIA * k ** 2
    g = RHO * INERTIA * k ** 2 * speed
    roots = [(sign * g + math.sqrt(g * g + m * E * INERTIA * k ** 4)) / m for sign in (-1.0, 1.0)]
    return [r / (2 * math.pi) for r in roots]


def test_pinned_pinned_frequencies_match_the_rayleigh_beam_and_converge():
    errors = []
    for ne in (4, 8, 16):
        rotor, fixed = pinned_pinned(ne)
        freq, _ = rotor.natural_frequencies(0.0, fixed)
        exact = [rayleigh_whirl(n, 0.0)[0] for n in (1, 2, 3)]
        errors.append([abs(freq[2 * (n - 1)] / exact[n - 1] - 1) for n in (1, 2, 3)])
    errors = np.array(errors)
    assert np.all(errors[-1] < 1e-3)          # 16 elements: within 0.1 % for three modes
    assert np.all(errors[1] < 1e-2)           # 8 elements: within 1 %
    assert np.all(errors[1:] < errors[:-1] / 8)  # h^4 convergence of cubic Hermite elements (ratio ~16)


def test_spinning_shaft_whirl_splits_as_the_rayleigh_beam():
    rotor, fixed = pinned_pinned(16)
    speed = 3000.0
    freq, _ = rotor.natural_frequencies(speed, fixed)
    backward, forward = rayleigh_whirl(1, speed)
    assert freq[0] == pytest.approx(backward, rel=1e-3)
    assert freq[1] == pytest.approx(forward, rel=1e-3)
    assert forward > backward


def test_compressor_shaft_mesh_is_converged():
    params = load_parameters("table1", overrides=FE_SHAFT)
    coarse = shaft_from_parameters(params)
    fine = shaft_from_parameters(params.replace(shaft__max_element_length=5e-3))
    # 5e7 N/m: the order of the films' direct stiffness at the 85 N preload (upper bearing at
    # 313 rad/s: k_xx = 3.6e7, k_yy = 1.1e7 N/m from JournalBearing.jacobian)
    springs = lambda s: {s.rotor.dof(n, d): 5e7 for n in (s.lower_node, s.upper_node) for d in (0, 1)}
    fc, _ = coarse.rotor.natural_frequencies(313.0, support_stiffness=springs(coarse), count=6)
    ff, _ = fine.rotor.natural_frequencies(313.0, support_stiffness=springs(fine), count=6)
    np.testing.assert_allclose(fc, ff, rtol=1e-3)


def test_disks_add_mass_and_gyroscopic_coupling():
    params = load_parameters("table1", overrides=FE_SHAFT)
    shaft = shaft_from_parameters(params)
    r = shaft.rotor
    total_x = r.mass[0::4, 0::4].sum()
    expected = r.shaft_mass + params.motor_rotor.mass + params.mechanism.crank_mass
    assert total_x == pytest.approx(expected, rel=1e-12)   # consistent mass: rigid translation
    assert np.allclose(r.gyroscopic, -r.gyroscopic.T)      # gyroscopic matrix is skew
    assert np.allclose(r.stiffness @ np.tile([1.0, 0, 0, 0], r.n_nodes), 0.0, atol=1e-6)  # free rigid body


def test_campbell_forward_whirl_rises_and_backward_falls_with_speed():
    params = load_parameters("table1", overrides=FE_SHAFT)
    shaft = shaft_from_parameters(params)
    springs = {shaft.rotor.dof(n, d): 5e7 for n in (shaft.lower_node, shaft.upper_node) for d in (0, 1)}  # as above
    table = shaft.rotor.campbell([0.0, 300.0, 600.0], support_stiffness=springs)
    assert table.shape[0] == 3
    backward, forward = table[:, 0], table[:, 1]   # first pair of modes: the split grows with speed
    assert np.all(np.diff(forward) > 0) and np.all(np.diff(backward) < 0)
