"""The 2-D Reynolds solver (compressor/reynolds.py): convergence order, closed-form limits, published tables.

References
----------
Raimondi & Boyd: A. A. Raimondi and J. Boyd, "A solution for the finite journal bearing and its
application to analysis and design", ASLE Transactions 1 (1958), full (360 deg) bearing, Reynolds
(Swift-Stieber) condition, film starting at the maximum film; values as reproduced in the table of
dimensionless performance parameters for full journal bearings with side flow of Shigley's
Mechanical Engineering Design (ch. 12, Raimondi-Boyd). Typed in below: eccentricity eps = 1 - h0/c,
Sommerfeld number S = (R/c)^2 mu N / P (N rev/s, P = W / (2 R L)), attitude angle (deg) and friction
variable (R/c) f. The eps = 0.97 rows are not used (the table's own resolution there is coarse and
our grid is too: +1.4..3 % in S).
Short / long bearing: the closed forms of bearings.py (themselves tested against Hamrock).
"""
import math

import numpy as np
import pytest

from compressor import reynolds
from compressor.bearings import JournalBearing

RAIMONDI_BOYD = {   # L/D -> [(eps, S, attitude deg, (R/c) f)]
    1.0: [(0.1, 1.33, 79.5, 26.4), (0.2, 0.631, 74.02, 12.8), (0.4, 0.264, 63.10, 5.79),
          (0.6, 0.121, 50.58, 3.22), (0.8, 0.0446, 36.24, 1.70), (0.9, 0.0188, 26.45, 1.05)],
    0.5: [(0.1, 4.31, 81.62, 85.6), (0.2, 2.03, 74.94, 40.9), (0.4, 0.779, 61.45, 17.0),
          (0.6, 0.319, 48.14, 8.10), (0.8, 0.0923, 33.31, 3.26), (0.9, 0.0313, 23.66, 1.60)],
    0.25: [(0.1, 16.2, 82.31, 322.0), (0.2, 7.57, 75.18, 153.0), (0.4, 2.83, 60.86, 61.1),
           (0.6, 1.07, 46.72, 26.7), (0.8, 0.261, 31.04, 8.80), (0.9, 0.0736, 21.00, 3.50)],
}


def static_performance(eps, ratio):
    """(S, attitude deg, (R/c) f) of the steadily loaded bearing under the Reynolds condition.

    Steady load: W = -(omega/2) z x r, so W_t = -omega e / 2 and F = 12 mu R^4 / c^3 |W| f, hence
    S = (L/D) / (3 pi eps |f|). Friction on the journal: Couette shear over the whole film (as
    Raimondi & Boyd) plus the pressure term e F_t / 2, so (R/c) f = 2 pi^2 S / sqrt(1 - eps^2)
    + eps sin(attitude) / 2.
    """
    s = reynolds.solve(eps, 0.0, -1.0, ratio, "reynolds")
    load = math.hypot(s.force_r, s.force_t)
    sommerfeld = ratio / (3.0 * math.pi * eps * load)
    attitude = math.atan2(abs(s.force_t), abs(s.force_r))
    friction = 2.0 * math.pi ** 2 * sommerfeld / math.sqrt(1.0 - eps ** 2) + 0.5 * eps * math.sin(attitude)
    return sommerfeld, math.degrees(attitude), friction


@pytest.mark.parametrize("ratio", sorted(RAIMONDI_BOYD))
def test_static_load_attitude_and_friction_match_raimondi_and_boyd(ratio):
    for eps, sommerfeld, attitude, friction in RAIMONDI_BOYD[ratio]:
        s, att, f = static_performance(eps, ratio)
        # the table has 3-4 digits read from the 1958 computation; measured here within 1.3 %
        assert s == pytest.approx(sommerfeld, rel=0.015), (ratio, eps)
        assert att == pytest.approx(attitude, abs=1.0), (ratio, eps)
        assert f == pytest.approx(friction, rel=0.015), (ratio, eps)


@pytest.mark.parametrize("region", reynolds.REGIONS)
@pytest.mark.parametrize("eps, angle", [(0.6, -1.2), (0.9, 0.7)])
def test_grid_convergence_is_second_order(region, eps, angle):
    values = []
    for n, m in ((40, 4), (80, 8), (160, 16), (320, 32)):
        s = reynolds.solve(eps, math.cos(angle), math.sin(angle), 0.5, region, n, m)
        values.append((s.force_r, s.force_t, s.p_max))
    diffs = np.abs(np.diff(np.array(values), axis=0))
    order = np.log2(diffs[:-1] / diffs[1:])
    assert np.all(np.abs(order - 2.0) < 0.2), order


R, C, MU = 8e-3, 15e-6, 0.005


def closed_form(model, ratio, eps, wr, wt):
    """bearings.py's (F_r, F_t) in the solver's units (per 12 mu R^4 / c^3)."""
    b = JournalBearing(R, 2.0 * R * ratio, C, MU, model)
    m = b._force_matrix(eps, wr, wt)
    scale = 12.0 * MU * R ** 4 / C ** 3
    return (m[0] * wr + m[1] * wt) / scale, (m[2] * wr + m[3] * wt) / scale


def relative_error(ratio, eps, wr, wt, model, n_axial=16):
    s = reynolds.solve(eps, wr, wt, ratio, "dynamic", 160, n_axial)
    ref = closed_form(model, ratio, eps, wr, wt)
    return math.hypot(s.force_r - ref[0], s.force_t - ref[1]) / math.hypot(*ref)


@pytest.mark.parametrize("eps, angle", [(0.3, 1.0), (0.6, -1.5), (0.8, 2.5), (0.9, -1.57)])
def test_narrow_bearing_tends_to_the_short_bearing(eps, angle):
    # any squeeze direction: the Gumbel (clipped) finite film against Ocvirk's dynamic half-Sommerfeld
    errors = [relative_error(ratio, eps, math.cos(angle), math.sin(angle), "short") for ratio in (0.1, 0.05, 0.025)]
    assert errors[0] > errors[1] > errors[2]      # converging as L/D -> 0 (down to the grid's 1e-3)
    assert errors[2] < 0.01, errors


@pytest.mark.parametrize("eps", [0.3, 0.6, 0.8, 0.9])
def test_wide_bearing_tends_to_the_long_bearing(eps):
    # steady load (W_r = 0): the periodic pressure is odd about the minimum film, so clipping is the
    # half-Sommerfeld cut of bearings.py; the end effect decays as D/L
    errors = [relative_error(ratio, eps, 0.0, -1.0, "long", n_axial=32) for ratio in (10.0, 20.0, 40.0)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.03, errors


def test_linear_pressure_of_a_wide_bearing_is_the_long_bearing_profile():
    # under squeeze and whirl the mid-plane pressure of L/D = 40, referenced to its value at the
    # maximum film, is Sommerfeld's periodic solution (bearings.py's, p(0) = 0)
    eps, wr, wt = 0.7, 0.6, -0.8
    grid = reynolds.ReynoldsGrid(eps, 40.0, 160, 32)
    mid = grid.linear(wr, wt)[:, 0]
    b = JournalBearing(R, 80.0 * R, C, MU, "long")
    ref = np.array([b.theory.pressure_at(b, eps, wr, wt, f) for f in grid.phi]) / (12.0 * MU * R ** 2 / C ** 3)
    assert np.max(np.abs((mid - mid[0]) - ref)) < 0.03 * np.max(np.abs(ref))


def test_reynolds_condition_pressure_is_nonnegative_and_holds_the_equation_where_positive():
    grid = reynolds.ReynoldsGrid(0.7, 0.5, 80, 8, periodic=False)
    p, _ = grid.psor(0.3, -1.0)
    assert p.min() >= 0.0 and p[0].max() == 0.0          # ambient at the maximum-film line
    # discrete residual of the Reynolds equation at the nodes with pressure: ~0 (complementarity)
    d2, z2 = grid.dxi ** 2, grid.dz ** 2
    a_p, a_m = grid.a_face[:, None], np.roll(grid.a_face, 1)[:, None]
    q = p[:, :-1]
    side = np.concatenate((p[:, 1:2], p[:, :-2]), axis=1) + p[:, 1:]
    lap = (a_p * (np.roll(p, -1, 0)[:, :-1] - q) - a_m * (q - np.roll(p, 1, 0)[:, :-1])) / d2 \
        + grid.b_node[:, None] * (side - 2.0 * q) / z2
    rhs = (0.3 * grid.rhs_c - 1.0 * grid.rhs_s)[:, None]
    residual = lap - rhs
    wet = q > 1e-6 * q.max()
    assert np.max(np.abs(residual[wet])) < 1e-6 * np.max(np.abs(rhs))
    # where the film is ruptured (not the ambient line phi = 0) the free equation would ask for
    # negative pressure: L P - rhs <= 0 there, L being the (negative definite) Reynolds operator
    dry = (q == 0.0)
    dry[0] = False
    assert dry.sum() > 0.2 * dry.size
    assert np.all(residual[dry] <= 1e-9 * np.max(np.abs(rhs)))


def test_pressure_is_homogeneous_of_degree_one_in_the_squeeze_velocity():
    for region in reynolds.REGIONS:
        a = reynolds.solve(0.5, 0.4, -0.9, 0.5, region, 80, 8)
        b = reynolds.solve(0.5, 1.2, -2.7, 0.5, region, 80, 8)
        assert b.force_r == pytest.approx(3 * a.force_r, rel=1e-6)
        assert b.p_max == pytest.approx(3 * a.p_max, rel=1e-6)
