"""Journal bearings: closed-form limits from the literature and an independent numerical Reynolds solution.

References: short bearing (Ocvirk) load and attitude, e.g. Hamrock, Fundamentals of Fluid Film
Lubrication, ch. 16: W = mu w R L^3 / (4 c^2) eps / (1 - eps^2)^2 sqrt(16 eps^2 + pi^2 (1 - eps^2)),
tan psi = pi sqrt(1 - eps^2) / (4 eps); long bearing (half-Sommerfeld), Hamrock ch. 10:
F_r = -6 mu w R^3 L / c^2 * 2 eps^2 / ((2 + eps^2)(1 - eps^2)),
F_t =  6 mu w R^3 L / c^2 * pi eps / ((2 + eps^2) sqrt(1 - eps^2)), tan psi = pi sqrt(1-eps^2) / (2 eps).
Friction torque: Petroff, T = 2 pi mu w R^3 L / c for the concentric journal (e.g. Hamrock ch. 10); at
eccentricity the Couette part 2 pi mu w R^3 L / (c sqrt(1 - eps^2)) plus e F_t / 2 (Hamrock; the form
of Raimondi & Boyd's friction variable).
"""
import math

import numpy as np
import pytest

from compressor.bearings import JournalBearing
from compressor.errors import InputError, MetalContactError, ParameterError
from compressor.parameters import load_parameters
from compressor.system import bearing_from_parameters

R, L, C, MU, W = 8e-3, 8e-3, 15e-6, 0.005, 313.0


def bearing(model, region="dynamic"):
    return JournalBearing(R, L, C, MU, model, region)


@pytest.mark.parametrize("region", ["dynamic", "fixed"])
@pytest.mark.parametrize("eps", [0.05, 0.3, 0.6, 0.9, 0.98])
def test_short_static_load_and_attitude(eps, region):
    fx, fy = bearing("short", region).force(eps * C, 0.0, 0.0, 0.0, W)
    load = MU * W * R * L ** 3 / (4 * C ** 2) * eps / (1 - eps ** 2) ** 2 * math.sqrt(16 * eps ** 2 + math.pi ** 2 * (1 - eps ** 2))
    assert math.hypot(fx, fy) == pytest.approx(load, rel=1e-10)
    assert fy / -fx == pytest.approx(math.pi * math.sqrt(1 - eps ** 2) / (4 * eps), rel=1e-10)


@pytest.mark.parametrize("region", ["dynamic", "fixed"])
@pytest.mark.parametrize("eps", [0.05, 0.3, 0.6, 0.9, 0.98])
def test_long_static_load_and_attitude(eps, region):
    fx, fy = bearing("long", region).force(eps * C, 0.0, 0.0, 0.0, W)
    s = MU * W * R ** 3 * L / C ** 2
    assert fx == pytest.approx(-s * 12 * eps ** 2 / ((2 + eps ** 2) * (1 - eps ** 2)), rel=1e-9)
    assert fy == pytest.approx(s * 6 * math.pi * eps / ((2 + eps ** 2) * math.sqrt(1 - eps ** 2)), rel=1e-9)
    assert fy / -fx == pytest.approx(math.pi * math.sqrt(1 - eps ** 2) / (2 * eps), rel=1e-9)


@pytest.mark.parametrize("model", ["short", "long"])
def test_equilibrium_carries_the_load(model):
    b = bearing(model)
    for load in [(85.0, 0.0), (-300.0, 450.0), (10.0, -2.0)]:
        x, y = b.equilibrium(*load, W)
        fx, fy = b.force(x, y, 0.0, 0.0, W)
        assert fx == pytest.approx(-load[0], rel=1e-8, abs=1e-8)
        assert fy == pytest.approx(-load[1], rel=1e-8, abs=1e-8)
        assert math.hypot(x, y) < C


def numerical_film(model, region, x, y, vx, vy, omega, n=40000):
    """Independent Reynolds solution on a fine grid, straight from the Cartesian state.

    Reynolds in the absolute angle psi: d/dpsi(h^3 dp/dpsi)/R^2 + d/dz(h^3 dp/dz) = 12 mu G,
    h = c - x cos psi - y sin psi, G = (omega/2) dh/dpsi + dh/dt.
    """
    psi = np.linspace(0.0, 2 * np.pi, n, endpoint=False) + math.atan2(y, x) + np.pi  # start at max film
    h = C - x * np.cos(psi) - y * np.sin(psi)
    g = 0.5 * omega * (x * np.sin(psi) - y * np.cos(psi)) - (vx * np.cos(psi) + vy * np.sin(psi))
    dpsi = 2 * np.pi / n
    if model == "short":
        mid = -(1.5 * MU * L ** 2) * g / h ** 3      # p at z = 0; p(z) = mid (1 - (2z/L)^2)
        axial = 2.0 * L / 3.0                        # integral of (1 - (2z/L)^2) dz
    else:
        gi = np.concatenate(([0.0], np.cumsum(0.5 * (g[1:] + g[:-1]) * dpsi)))
        gi_end = gi[-1] + 0.5 * (g[-1] + g[0]) * dpsi
        w = 1.0 / h ** 3
        w_end = np.sum(w) * dpsi
        c1 = -12 * MU * R ** 2 * (np.sum(gi * w) * dpsi + 0.0 * gi_end) / w_end
        dp = (12 * MU * R ** 2 * gi + c1) * w
        mid = np.concatenate(([0.0], np.cumsum(0.5 * (dp[1:] + dp[:-1]) * dpsi)))
        axial = L
    weight = np.ones(n)
    if region == "dynamic":
        mid = np.maximum(mid, 0.0)
    else:  # converging half, the first pi after the maximum film: trapezoid weights at its ends
        weight[n // 2 + 1:] = 0.0
        weight[[0, n // 2]] = 0.5
    fx = -np.sum(weight * mid * np.cos(psi)) * dpsi * R * axial
    fy = -np.sum(weight * mid * np.sin(psi)) * dpsi * R * axial
    return fx, fy, mid[weight > 0].max()


STATES = [  # (x, y, vx, vy, omega): whirl, squeeze toward and away, pure squeeze, reversed rotation
    (6e-6, 4e-6, 0.0, 0.0, W),
    (6e-6, 4e-6, 2e-3, -1e-3, W),
    (-9e-6, 5e-6, -4e-3, 3e-3, W),
    (1e-5, -7e-6, 1e-3, 2e-3, W),
    (2e-6, 1e-5, 0.0, 0.0, -W),
    (8e-6, 0.0, 5e-3, 0.0, 0.0),
    (3e-6, -1.2e-5, -2e-3, 6e-3, 150.0),
]


@pytest.mark.parametrize("model", ["short", "long"])
@pytest.mark.parametrize("region", ["dynamic", "fixed"])
@pytest.mark.parametrize("state", STATES)
def test_dynamic_forces_match_numerical_pressure_integration(model, region, state):
    b = bearing(model, region)
    fx, fy = b.force(*state)
    nx, ny, npmax = numerical_film(model, region, *state)
    scale = max(math.hypot(nx, ny), 1e-3)
    assert abs(fx - nx) / scale < 2e-4
    assert abs(fy - ny) / scale < 2e-4
    assert b.film(*state).p_max == pytest.approx(npmax, rel=2e-3, abs=1.0)


def test_pure_squeeze_at_rest_damps_the_motion():
    for model in ("short", "long"):
        b = bearing(model)
        for v in [(1e-3, 0.0), (0.0, -2e-3), (1e-3, 1e-3)]:
            fx, fy = b.force(5e-6, 2e-6, v[0], v[1], 0.0)
            assert fx * v[0] + fy * v[1] < 0.0  # the film takes energy out of the squeeze motion
        assert b.force(0.0, 0.0, 1e-3, 0.0, 0.0)[0] < 0.0  # also at the bearing centre


@pytest.mark.parametrize("model", ["short", "long"])
def test_fixed_half_errs_under_strong_squeeze(model):
    # pure squeeze toward +X: the true positive region is centred on the minimum film (phi = pi);
    # the fixed half 0..pi holds only half of it, plus a negative-pressure quarter
    fixed = bearing(model, "fixed").force(0.8 * C, 0.0, 5e-3, 0.0, 0.0)
    dynamic = bearing(model, "dynamic").force(0.8 * C, 0.0, 5e-3, 0.0, 0.0)
    assert abs(dynamic[1]) < 1e-9 * abs(dynamic[0])          # symmetric: purely radial
    assert abs(dynamic[0]) > 1.9 * abs(fixed[0])             # fixed half: about half the force
    assert abs(fixed[1]) > 0.1 * abs(fixed[0])               # and a spurious tangential part
    # whirl faster than half the speed reverses the wedge: the fixed half sees only suction
    whirl = (0.5 * C, 0.0, 0.0, 0.5 * C * 0.8 * W, W)        # attitude rate 0.8 omega > omega / 2
    fx_fixed, _ = bearing(model, "fixed").force(*whirl)
    fx_dyn, _ = bearing(model, "dynamic").force(*whirl)
    assert fx_dyn < 0.0 < fx_fixed                            # fixed half pushes the journal outward


@pytest.mark.parametrize("model", ["short", "long"])
def test_velocity_jacobian_is_exact(model):
    b = bearing(model)
    state = (6e-6, 4e-6, 2e-3, -1e-3, W)
    k, c = b.jacobian(*state)
    dv = 1e-7
    for j in range(2):
        sp = list(state)
        sm = list(state)
        sp[2 + j] += dv
        sm[2 + j] -= dv
        fp, fm = b.force(*sp), b.force(*sm)
        for i in range(2):
            assert -(fp[i] - fm[i]) / (2 * dv) == pytest.approx(c[i, j], rel=1e-6)


@pytest.mark.parametrize("model, region", [("short", "dynamic"), ("short", "fixed"),
                                           ("long", "dynamic"), ("long", "fixed")])
def test_position_jacobian_is_the_closed_form_tangent(model, region):
    """The stiffness from dB/deps and the attitude's turn (JournalBearing.jacobian) against
    fourth-order central differences of the force over 400 states (eps 0.001..0.95, squeeze up to
    ~1 cm/s, omega 0 / 50 / 313 rad/s), the step 1e-3 of the distance to the centre or the wall.
    Measured worst: 1.7e-9 short dynamic, 6e-8 long dynamic (a short positive arc whose end is a
    root: the differences' noise), 5e-11 on the fixed half; a term lost or of the wrong sign is O(1)."""
    b = bearing(model, region)
    assert b.theory.force_matrix_slope(b, 0.5, 1e-3, 0.0) is not None
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(400):
        e, angle = rng.uniform(0.001, 0.95) * C, rng.uniform(0.0, 2.0 * math.pi)
        state = [e * math.cos(angle), e * math.sin(angle), *rng.normal(0.0, 3e-3, 2), rng.choice([0.0, 50.0, W])]
        k, _ = b.jacobian(*state)
        h = 1e-3 * min(e, C - e)
        numerical = np.empty((2, 2))
        for j in range(2):
            def force(d):
                shifted = list(state)
                shifted[j] += d
                return np.array(b.force(*shifted))
            numerical[:, j] = -(8.0 * (force(h) - force(-h)) - (force(2 * h) - force(-2 * h))) / (12.0 * h)
        worst = max(worst, np.max(np.abs(numerical - k)) / np.max(np.abs(k)))
    assert worst < 1e-6


@pytest.mark.parametrize("model", ["short", "long"])
def test_the_film_is_held_at_its_eccentricity_limit(model):
    """Beyond eccentricity_limit (0.995) the film keeps the force matrix of the limit: under a pure
    squeeze (omega = 0, W = v) its force stops growing as the journal nears the wall, stays finite
    up to eccentricity 1, and smooth surfaces (no contact model) stop at 1 with MetalContactError."""
    b = bearing(model)
    assert b.eccentricity_limit == 0.995
    at_limit = b.force(0.995 * C, 0.0, 1e-3, 0.0, 0.0)
    assert at_limit[0] < 0.0   # the squeeze film pushes back against the approach
    for eps in (0.997, 0.9999):
        assert b.force(eps * C, 0.0, 1e-3, 0.0, 0.0) == at_limit
    assert abs(b.force(0.99 * C, 0.0, 1e-3, 0.0, 0.0)[0]) < abs(at_limit[0])   # below the limit it still grows
    with pytest.raises(MetalContactError, match="eccentricity ratio 1 >= 1 with smooth surfaces"):
        b.force(C, 0.0, 1e-3, 0.0, 0.0)


def test_film_outputs_are_consistent():
    b = bearing("short")
    f = b.film(6e-6, 8e-6, 0.0, 0.0, W)
    assert f.eccentricity == pytest.approx(10e-6 / C)
    assert f.h_min == pytest.approx(C - 10e-6)
    _, angle_h_min, angle_p_max = b.angles(6e-6, 8e-6, 0.0, 0.0, W)
    assert angle_h_min == pytest.approx(math.atan2(8e-6, 6e-6))
    # steady load: the pressure peak lies ahead of the minimum film, upstream in the converging wedge
    assert 0.0 < (angle_h_min - angle_p_max) % (2 * math.pi) < math.pi
    angle, z, p = b.pressure(6e-6, 8e-6, 0.0, 0.0, W, n_circ=4001)
    assert p.shape == (len(z), len(angle))
    assert p.max() == pytest.approx(f.p_max, rel=1e-3)


def test_metal_contact_and_bad_input_are_clear_errors():
    b = bearing("short")
    with pytest.raises(MetalContactError, match="eccentricity ratio 1"):
        b.force(C, 0.0, 0.0, 0.0, W)
    with pytest.raises(InputError, match="journal vx is not finite"):
        b.force(1e-6, 0.0, float("nan"), 0.0, W)
    with pytest.raises(ParameterError, match="clearance must be a finite number > 0"):
        JournalBearing(R, L, -1e-6, MU)
    with pytest.raises(ParameterError, match="model: must be one of"):
        JournalBearing(R, L, C, MU, model="medium")
    with pytest.raises(InputError, match="smooth surfaces carry no load at rest"):
        b.equilibrium(85.0, 0.0, 0.0)
    with pytest.raises(InputError, match="steady load needs omega >= 0"):
        b.equilibrium(85.0, 0.0, -1.0)


@pytest.mark.parametrize("model", ["short", "long"])
def test_friction_torque_is_petroffs_when_concentric_and_the_closed_form_at_eccentricity(model):
    b = bearing(model)
    petroff = 2 * math.pi * MU * W * R ** 3 * L / C
    assert b.film(0.0, 0.0, 0.0, 0.0, W).friction_torque == pytest.approx(petroff, rel=1e-12)
    assert b.loads(0.0, 0.0, 0.0, 0.0, -W)[2] == pytest.approx(-petroff, rel=1e-12)   # always against the rotation
    for eps in (0.3, 0.6, 0.9):
        if model == "short":   # Ocvirk: F_t = pi mu w R L^3 eps / (4 c^2 (1 - eps^2)^1.5)
            f_t = math.pi * MU * W * R * L ** 3 * eps / (4 * C ** 2 * (1 - eps ** 2) ** 1.5)
        else:                  # half-Sommerfeld long bearing (Hamrock)
            f_t = 6 * MU * W * R ** 3 * L / C ** 2 * math.pi * eps / ((2 + eps ** 2) * math.sqrt(1 - eps ** 2))
        expected = petroff / math.sqrt(1 - eps ** 2) + 0.5 * eps * C * f_t
        assert b.film(eps * C, 0.0, 0.0, 0.0, W).friction_torque == pytest.approx(expected, rel=1e-9)


def test_a_bearing_refuses_a_clearance_beyond_the_thin_film_and_one_in_contact_naming_it():
    with pytest.raises(ParameterError, match=r"upper.clearance: 1e\+12 m is 1.25e\+14 times the journal radius"):
        JournalBearing(8e-3, 8e-3, 1e12, 0.005, name="upper")
    rough = bearing_from_parameters(load_parameters("table1"), "upper").contact   # sigma = 0.2 um
    with pytest.raises(ParameterError, match=r"upper.clearance: 1e-06 m is not above 6 times upper.surface_roughness 2e-07 m"):
        JournalBearing(8e-3, 8e-3, 1e-6, 0.005, contact=rough, name="upper")
