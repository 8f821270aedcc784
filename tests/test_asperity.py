"""Asperity contact (compressor/asperity.py) and the mixed-lubrication journal bearing it makes
(bearings.py): Greenwood-Tripp integrals, the contact force over the bearing, rest on the
asperities, and the Stribeck curve from boundary to full-film friction.

References
----------
Greenwood & Tripp: J. A. Greenwood and J. H. Tripp, "The contact of two nominally flat rough
surfaces", Proc. IMechE 185 (1970) 625-633; the integral of Gaussian asperity heights
F_n(t) = (1 / sqrt(2 pi)) integral_t^inf (s - t)^n exp(-s^2 / 2) ds from Greenwood & Williamson,
Proc. R. Soc. A 295 (1966) 300-319. Our references are independent quadratures of these
definitions (scipy.integrate.quad), not the module's own quadrature, and (for the many evaluations
of a root search) the parabolic-cylinder form F_n(t) = Gamma(n + 1) exp(-t^2 / 4) D_{-n-1}(t) /
sqrt(2 pi) (DLMF 12.5.1 with D_nu = U(-nu - 1/2, .)), itself checked against the quadrature here.
F_2 closed form and F_2(0) = 1/2: the second moment of the half-normal, (1/sqrt(2 pi)) int_0^inf
s^2 exp(-s^2/2) ds = 1/2 (analytic).
Raimondi & Boyd: A. A. Raimondi and J. Boyd, ASLE Transactions 1 (1958), full journal bearing,
L/D = 1/2, as reproduced in Shigley's Mechanical Engineering Design (ch. 12): the rows typed in
tests/test_reynolds.py (RAIMONDI_BOYD), compared as tests/test_finite_bearing.py does: the
friction variable (R/c) f = T / (c W) at the equilibrium of the load whose Sommerfeld number
S = (R/c)^2 mu N / P the row gives (P = W / (2 R L), N in rev/s).
Stribeck curve: R. Stribeck, "Die wesentlichen Eigenschaften der Gleit- und Rollenlager",
Z. VDI 46 (1902); the boundary limit f -> mu_b and the full-film limit as in Hamrock,
Fundamentals of Fluid Film Lubrication, ch. 1 (the Stribeck / Hersey curve against mu N / P).
"""
import functools
import math

import numpy as np
import pytest
from scipy import integrate, optimize, special

from compressor import asperity
from compressor.parameters import load_parameters
from compressor.system import bearing_from_parameters

from test_reynolds import RAIMONDI_BOYD

SQRT_2PI = math.sqrt(2.0 * math.pi)


@functools.lru_cache(maxsize=None)
def gw_integral(n, t):
    """F_n(t) by adaptive quadrature of its definition, with u = s - t:
    (1 / sqrt(2 pi)) int_0^inf u^n exp(-(u + t)^2 / 2) du, split at the peak of the Gaussian
    (u = -t) and cut 14 standard deviations beyond it (the rest is below e^-98 of the peak)."""
    peak = max(-t, 0.0)
    integrand = lambda u: u ** n * math.exp(-0.5 * (u + t) ** 2)   # noqa: E731
    parts = [(0.0, peak), (peak, peak + 14.0)] if peak > 0.0 else [(0.0, 14.0)]
    return sum(integrate.quad(integrand, a, b, epsabs=0.0, epsrel=1e-13, limit=200)[0] for a, b in parts) / SQRT_2PI


def gw_parabolic_cylinder(n, t):
    """F_n(t) = Gamma(n + 1) exp(-t^2 / 4) D_{-n-1}(t) / sqrt(2 pi) (DLMF 12.5.1), scipy.special.pbdv."""
    return special.gamma(n + 1.0) * math.exp(-0.25 * t * t) * special.pbdv(-n - 1.0, t)[0] / SQRT_2PI


def table1_bearing(**changes):
    """Table 1's upper bearing (models/table1.toml), with {'bearings.key': SI value} changes."""
    params = load_parameters("table1")
    if changes:
        params = params.with_values(changes)
    return bearing_from_parameters(params, "upper")


# t = h / sigma over the whole tabulated range [T_LOW, T_HIGH): the table's nodes, their midpoints
# (where cubic Hermite interpolation is worst) and points at random offsets
_NODES = asperity.T_LOW + asperity.T_STEP * np.arange(0, int((asperity.T_HIGH - asperity.T_LOW) / asperity.T_STEP), 9)
_RANDOM = np.random.default_rng(7).uniform(asperity.T_LOW, asperity.T_HIGH, 120)
FILM_PARAMETERS = np.concatenate((_NODES, _NODES + 0.5 * asperity.T_STEP, _RANDOM, [asperity.T_HIGH - 1e-9]))


# ---------------------------------------------------------------------------------------------- 1
def test_greenwood_tripp_integrals_match_quadrature_over_the_tabulated_range():
    """F_5/2 (table), its slope dF_5/2/dt = -5/2 F_3/2 and F_2 (closed form) against quadrature of
    the definition, to 10x what is measured (F_5/2 1.6e-11, slope 3.1e-9, F_2 2.1e-12)."""
    assert FILM_PARAMETERS.min() >= asperity.T_LOW and FILM_PARAMETERS.max() < asperity.T_HIGH
    for t in FILM_PARAMETERS:
        t = float(t)
        value, slope = asperity.f52(t)
        assert value == pytest.approx(gw_integral(2.5, t), rel=2e-10, abs=0.0), t
        assert slope == pytest.approx(-2.5 * gw_integral(1.5, t), rel=3e-8, abs=0.0), t
        assert asperity.f2(t) == pytest.approx(gw_integral(2.0, t), rel=2e-11, abs=0.0), t
        # the second reference (test 3's) against the first: measured 3e-9 near T_HIGH, 8e-11 below 5
        assert gw_parabolic_cylinder(2.5, t) == pytest.approx(gw_integral(2.5, t), rel=1e-8, abs=0.0), t


def test_the_table_quadrature_is_converged_at_its_panel_count():
    """The table's quadrature (asperity.QUADRATURE_PANELS panels) against 8x the panels, at every
    node: the same to rounding (measured 3e-15), so the cheaper count changes nothing."""
    t = asperity.T_LOW + asperity.T_STEP * np.arange(asperity.table().count)
    for n in (2.5, 1.5):
        fine = asperity.integral_quadrature(n, t, panels=8 * asperity.QUADRATURE_PANELS)
        assert np.abs(asperity.integral_quadrature(n, t) / fine - 1.0).max() < 1e-13, n


def test_no_asperity_pressure_at_or_beyond_t_high_and_f2_at_zero_is_one_half():
    """Beyond T_HIGH the model takes p_c = 0 (asperity.py); F_2(0) = 1/2 analytically."""
    for t in (asperity.T_HIGH, asperity.T_HIGH + 1e-12, 7.0, 75.0, math.inf):
        assert asperity.f52(t) == (0.0, 0.0)
    assert asperity.f2(0.0) == 0.5
    # and what the cut leaves out is small: F_5/2(T_HIGH) / F_5/2(0) < 1e-10 (asperity.py's claim)
    assert gw_integral(2.5, asperity.T_HIGH) / gw_integral(2.5, 0.0) < 1e-10


# ---------------------------------------------------------------------------------------------- 2
def greenwood_tripp_scale(eta_beta_sigma, sigma_over_beta, composite_modulus):
    """K E' of Greenwood & Tripp's nominal pressure K E' F_5/2(h / sigma), written here from the
    paper's K = (16 sqrt(2) / 15) pi (eta beta sigma)^2 sqrt(sigma / beta): not the module's."""
    return 16.0 * math.sqrt(2.0) / 15.0 * math.pi * eta_beta_sigma ** 2 * math.sqrt(sigma_over_beta) * composite_modulus


# table1's contact (models/table1.toml: eta beta sigma 0.04, sigma / beta 0.001, E' 78 GPa), which no
# test here changes: every reference pressure below is K E' from these numbers, so a constant of
# asperity.py that is off (K, E', a factor of the arc) fails them
TABLE1_SCALE = greenwood_tripp_scale(0.04, 0.001, 78e9)


def test_the_contact_pressure_scale_is_greenwood_and_tripps():
    assert table1_bearing().contact.pressure_scale == pytest.approx(TABLE1_SCALE, rel=1e-14)


def contact_pressure(contact, t, cut=True, integral=gw_integral):
    """Nominal asperity pressure (Pa), F_5/2 from `integral`: as the model defines it (`cut`),
    K E' (F_5/2(t) - F_5/2(T_HIGH)) below T_HIGH and zero from there on, or the plain
    Greenwood-Tripp K E' F_5/2(t); K E' is table1's, written here (TABLE1_SCALE)."""
    if not cut:
        return TABLE1_SCALE * integral(2.5, t)
    if t >= asperity.T_HIGH:
        return 0.0
    return TABLE1_SCALE * (integral(2.5, t) - integral(2.5, asperity.T_HIGH))


def contact_force(contact, eps, cut=True, integral=gw_integral):
    """W = 2 R L int_0^pi p_c(h(psi)) cos psi dpsi with h = c (1 - eps cos psi), by quad; the
    point where h / sigma = T_HIGH (where the model's p_c ends) is a break of the integrand."""
    ratio = contact.clearance / contact.surface_roughness

    def integrand(psi):
        return contact_pressure(contact, ratio * (1.0 - eps * math.cos(psi)), cut, integral) * math.cos(psi)

    edge = (1.0 - asperity.T_HIGH / ratio) / eps
    breaks = [0.0, math.acos(edge), math.pi] if -1.0 < edge < 1.0 else [0.0, math.pi]
    total = sum(integrate.quad(integrand, a, b, epsabs=0.0, epsrel=1e-11, limit=200)[0]
                for a, b in zip(breaks[:-1], breaks[1:]))
    return 2.0 * contact.radius * contact.length * total


CONTACT_FILM_PARAMETERS = [-6.0, -4.0, -2.0, -1.0, -0.3, 0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 5.5, 5.9]


def contact_normal_load(contact, eps, integral=gw_integral):
    """N = 2 R L int_0^pi p_c(h(psi)) dpsi, the contact pressure over the contact area, by quad."""
    ratio = contact.clearance / contact.surface_roughness
    edge = (1.0 - asperity.T_HIGH / ratio) / eps
    breaks = [0.0, math.acos(edge), math.pi] if -1.0 < edge < 1.0 else [0.0, math.pi]
    total = sum(integrate.quad(lambda psi: contact_pressure(contact, ratio * (1.0 - eps * math.cos(psi)), True, integral),
                               a, b, epsabs=0.0, epsrel=1e-11, limit=200)[0] for a, b in zip(breaks[:-1], breaks[1:]))
    return 2.0 * contact.radius * contact.length * total


@pytest.mark.parametrize("roughness, film_parameter, excess", [
    (0.2e-6, 0.3, (0.002, 0.004)),    # table1's bearing resting on its asperities: N 0.3 % above W
    (0.2e-6, -1.0, (0.003, 0.005)),
    (1.5e-6, 1.0, (0.015, 0.03)),     # a rough bearing: its contact arc is wider, N 2 % above W
])
def test_the_asperity_friction_acts_on_the_pressure_over_the_contact_area(roughness, film_parameter, excess):
    """T_c = R mu_b N s(omega) with N = 2 R L int p_c dpsi (asperity.py), not mu_b times the
    resultant W: against quad of the pressure, and N above W by what the arc's width says."""
    contact = table1_bearing(**{"bearings.upper_surface_roughness": roughness}).contact
    eps = 1.0 - film_parameter * roughness / contact.clearance
    state = contact.state(eps)
    normal = contact_normal_load(contact, eps)
    omega = 300.0
    sign = omega / math.hypot(omega, contact.friction_slip_speed / contact.radius)
    torque = contact.friction(state, omega)[0]
    assert torque == pytest.approx(contact.radius * contact.boundary_friction * normal * sign, rel=1e-7)
    assert excess[0] < normal / contact_force(contact, eps) - 1.0 < excess[1]


@pytest.mark.parametrize("film_parameter", CONTACT_FILM_PARAMETERS)
def test_contact_force_is_the_pressure_integrated_over_the_bearing(film_parameter):
    """AsperityContact.state's 16-point Gauss-Legendre force against quad of the definition
    (p_c cut at T_HIGH, as asperity.py defines it), relative 3e-7 (measured: 3e-8 at t = -6, where
    the contact arc is widest, 3e-9 at -4, < 6e-11 from t = -2 on)."""
    contact = table1_bearing().contact
    eps = 1.0 - film_parameter * contact.surface_roughness / contact.clearance
    state = contact.state(eps)
    assert state.film_parameter == pytest.approx(film_parameter, rel=1e-12, abs=1e-12)
    assert state.force == pytest.approx(contact_force(contact, eps), rel=3e-7, abs=0.0)
    assert state.pressure_max == pytest.approx(contact_pressure(contact, film_parameter), rel=1e-12, abs=0.0)


@pytest.mark.parametrize("film_parameter", CONTACT_FILM_PARAMETERS)
def test_contact_stiffness_is_the_slope_of_the_force(film_parameter):
    """state().stiffness = dW/de against a central difference of the force in e = eps c (step
    1e-6 c: truncation ~1e-9, rounding ~1e-9), relative 4e-7 (measured: 4e-8 at most, at t = 5.9 and -6)."""
    contact = table1_bearing().contact
    c = contact.clearance
    e = (1.0 - film_parameter * contact.surface_roughness / c) * c
    step = 1e-6 * c
    difference = (contact.state((e + step) / c).force - contact.state((e - step) / c).force) / (2.0 * step)
    assert contact.state(e / c).stiffness == pytest.approx(difference, rel=4e-7, abs=0.0)


@pytest.mark.parametrize("shear_strength", [0.0, 50e6])
@pytest.mark.parametrize("omega", [0.05, 3.0])
@pytest.mark.parametrize("film_parameter", [-1.0, 0.5, 2.0, 4.0])
def test_friction_slopes_are_the_derivatives_of_the_friction_torque(film_parameter, omega, shear_strength):
    """friction_slopes() (the corrector's tangent of the torque balance) against central differences
    of the asperity friction torque in omega (step 1e-6 omega) and in the journal position x, y
    (step 1e-6 c) at a journal 40 degrees off the x axis, with and without a boundary shear
    strength (its real contact area's slope dA_r/de = 2 F_1 ...): relative 1e-5 (truncation ~1e-9)."""
    bearing = table1_bearing(**{"bearings.upper_boundary_shear_strength": shear_strength})
    c = bearing.clearance
    r = (1.0 - film_parameter * bearing.contact.surface_roughness / c) * c
    x, y = r * math.cos(math.radians(40.0)), r * math.sin(math.radians(40.0))

    def torque(x, y, w):
        return bearing.contact_figures(x, y, w)[3]

    dw, dx = 1e-6 * omega, 1e-6 * c
    expected = ((torque(x, y, omega + dw) - torque(x, y, omega - dw)) / (2.0 * dw),
                (torque(x + dx, y, omega) - torque(x - dx, y, omega)) / (2.0 * dx),
                (torque(x, y + dx, omega) - torque(x, y - dx, omega)) / (2.0 * dx))
    assert bearing.friction_slopes(x, y, omega) == pytest.approx(expected, rel=1e-5, abs=0.0)


# ---------------------------------------------------------------------------------------------- 3
@functools.lru_cache(maxsize=None)
def resting_eccentricity(load):
    """eps where the uncut Greenwood-Tripp force (quad over the bearing of the parabolic-cylinder
    F_5/2) equals `load` (N): bisection between h_min = 6 sigma (no contact) and h_min = -4 sigma
    (~ 1.4e4 N on table1's bearing)."""
    contact = table1_bearing().contact
    ratio = contact.clearance / contact.surface_roughness
    return optimize.bisect(lambda eps: contact_force(contact, eps, False, gw_parabolic_cylinder) - load,
                           1.0 - 6.0 / ratio, 1.0 + 4.0 / ratio, xtol=1e-11, rtol=1e-14)


@pytest.mark.parametrize("load", [85.0, 300.0])
@pytest.mark.parametrize("direction_deg", [0.0, 130.0])
def test_journal_at_rest_sits_on_its_asperities(load, direction_deg):
    """At omega = 0 (no film: W = v - (omega/2) z x r = 0) the asperities alone carry a steady
    load: the equilibrium's contact force equals the load within 1e-12 (measured ~1e-14) and
    points against it; the film force there is zero; the eccentricity is the root of
    W_c(eps) = load found independently (relative 1e-6; measured 5e-12). 85 N is the paper's preload
    (eps = 0.99600, h_min = 0.30 sigma, p_c = 6.7 MPa); 300 N sinks the mean planes into each other
    (eps = 1.00507, h_min = -0.38 sigma, 22 MPa)."""
    bearing = table1_bearing()
    c = bearing.clearance
    angle = math.radians(direction_deg)
    load_x, load_y = load * math.cos(angle), load * math.sin(angle)
    x, y = bearing.equilibrium(load_x, load_y, 0.0)
    e = math.hypot(x, y)
    # the journal moves along the load, onto the asperities
    assert (x / e, y / e) == pytest.approx((math.cos(angle), math.sin(angle)), abs=1e-9)
    state = bearing.film(x, y, 0.0, 0.0, 0.0)
    assert state.contact_force == pytest.approx(load, rel=1e-12)
    fx, fy = bearing.force(x, y, 0.0, 0.0, 0.0)
    assert (fx, fy) == pytest.approx((-load_x, -load_y), rel=1e-12, abs=1e-12 * load)
    contact_x, contact_y = -state.contact_force * x / e, -state.contact_force * y / e
    assert abs(fx - contact_x) + abs(fy - contact_y) <= 1e-12 * load        # film force: zero
    assert (state.force_x, state.force_y) == (fx, fy)
    assert state.friction_torque == 0.0                                        # no sliding, no friction
    assert e / c == pytest.approx(resting_eccentricity(load), rel=1e-6)
    if load == 85.0:   # the resting state docs/model.md gives (models/table1.toml's bearing)
        assert e / c == pytest.approx(0.99600, abs=5e-6) and state.contact_pressure == pytest.approx(6.7e6, rel=0.01)


SHORT_CHANGES = {"bearings.friction_slip_speed": 1e-6}   # s(omega) ~ 1 on every speed below (see the Stribeck test)


def short_bearing_closed_form(bearing, eps, omega):
    """A steady journal's short-bearing (Ocvirk) film over its converging half, from the closed forms
    of Hamrock, Fundamentals of Fluid Film Lubrication, ch. 10 (U = omega R): the load along and
    across the line of centres, W_r = mu U L^3 eps^2 / (c^2 (1 - eps^2)^2) and W_t = pi mu U L^3 eps /
    (4 c^2 (1 - eps^2)^1.5), and the friction torque on the journal, 2 pi mu omega R^3 L / (c sqrt(1 -
    eps^2)) + e W_t / 2 (Couette over the whole film, the pressure's part by parts). One factor eps
    of the loads is the journal's whirl velocity, eps c omega / 2; the rest is the film's geometry,
    which beyond the film's eccentricity limit (0.995) stays that of the limit (bearings.py)."""
    mu, r, l, c = bearing.viscosity, bearing.radius, bearing.length, bearing.clearance
    u, film = omega * r, min(eps, 0.995)
    w_r = mu * u * l ** 3 * eps * film / (c ** 2 * (1.0 - film ** 2) ** 2)
    w_t = math.pi * mu * u * l ** 3 * eps / (4.0 * c ** 2 * (1.0 - film ** 2) ** 1.5)
    torque = 2.0 * math.pi * mu * omega * r ** 3 * l / (c * math.sqrt(1.0 - film ** 2)) + 0.5 * film * c * w_t
    return w_r, w_t, torque


def steady_state(bearing, load, omega):
    """(eps, film parameter, friction coefficient) of a steady `load` (N) at `omega` (rad/s), found
    here: the eccentricity where film (closed form) and asperities (quad, K E' of TABLE1_SCALE)
    carry the load together, |(W_r + W_c, W_t)| = load, by bisection; f = (film torque + R mu_b N
    s(omega)) / (R load)."""
    contact = bearing.contact
    ratio = contact.clearance / contact.surface_roughness

    def carried(eps):
        w_r, w_t, _ = short_bearing_closed_form(bearing, eps, omega)
        return math.hypot(w_r + contact_force(contact, eps, True, gw_parabolic_cylinder), w_t)

    eps = optimize.bisect(lambda e: carried(e) - load, 1e-6, 1.0 + 4.0 / ratio, xtol=1e-13, rtol=1e-15)
    sign = omega / math.hypot(omega, contact.friction_slip_speed / contact.radius) if omega else 0.0
    asperity_torque = contact.radius * contact.boundary_friction * contact_normal_load(contact, eps, gw_parabolic_cylinder) * sign
    torque = short_bearing_closed_form(bearing, eps, omega)[2] + asperity_torque
    return eps, ratio * (1.0 - eps), torque / (contact.radius * load)


@pytest.mark.parametrize("omega", [0.0, 1e-3, 0.3, 3.0, 10.0, 30.0, 100.0, 300.0])
def test_steady_load_sharing_of_film_and_asperities_against_closed_forms(omega):
    """Table1's upper bearing (short film) under the 85 N preload, at rest, through mixed
    lubrication, across the Stribeck minimum and in full film: the eccentricity, film parameter and
    friction coefficient of `JournalBearing.equilibrium` against `steady_state`, which takes the film
    from Ocvirk's closed forms and the asperities from its own quadrature of Greenwood & Tripp (not
    the model's arcs, tables or K). Measured agreement: eps 1e-12, f 1e-9."""
    bearing = table1_bearing(**SHORT_CHANGES)
    x, y = bearing.equilibrium(STRIBECK_LOAD, 0.0, omega)
    film = bearing.film(x, y, 0.0, 0.0, omega)
    eps, film_parameter, f = steady_state(bearing, STRIBECK_LOAD, omega)
    assert film.eccentricity == pytest.approx(eps, rel=1e-9)
    assert film.film_parameter == pytest.approx(film_parameter, rel=1e-6, abs=1e-9)
    assert film.friction_torque / (bearing.radius * STRIBECK_LOAD) == pytest.approx(f, rel=1e-6, abs=1e-12)


def test_the_steady_friction_coefficient_has_its_stribeck_minimum_between_boundary_and_full_film():
    """The independent steady states of the test above: f falls from the boundary value mu_b (the
    asperities carry the load at 1e-3 rad/s, measured f 0.0985) to a minimum in mixed lubrication
    (measured 6.3e-4 at 10 rad/s, film parameter 3.8) and rises again in full film, where the
    asperities carry nothing (film parameter above 6)."""
    bearing = table1_bearing(**SHORT_CHANGES)
    speeds = [1e-3, 0.3, 3.0, 10.0, 30.0, 100.0, 300.0]
    states = [steady_state(bearing, STRIBECK_LOAD, w) for w in speeds]
    friction = [f for _, _, f in states]
    assert friction[0] == pytest.approx(bearing.contact.boundary_friction, rel=0.02)
    low = int(np.argmin(friction))
    assert 0 < low < len(speeds) - 1 and states[low][1] < asperity.T_HIGH < states[-1][1]


# ---------------------------------------------------------------------------------------------- 4
STRIBECK_LOAD = 85.0           # N, the paper's preload on each journal
# The finite film at Table 1's L/D = 1/2 (Gumbel region, tables ~0.5 s when not cached). The
# asperity friction is regularised below friction_slip_speed (1 mm/s in Table 1, omega_s =
# 0.125 rad/s): there it falls to zero with the speed, which would hide the boundary plateau,
# since the film carries the last per cent of the load only below ~0.05 rad/s. The curve is
# therefore taken with a slip speed of 1 um/s (omega_s = 1.25e-4 rad/s, s(omega) > 0.99998 on it).
STRIBECK_CHANGES = {"bearings.model": "finite", "bearings.region": "dynamic", "bearings.friction_slip_speed": 1e-6}
# L/D = 1/2 rows of Raimondi & Boyd (Reynolds condition) where our Gumbel (half-Sommerfeld) film
# is comparable: eps <= 0.6. At 0.8 and 0.9 the cavitation conditions part (+3.5 %, +5.8 %
# measured); those rows are checked with the Reynolds region in the slow test below.
FULL_FILM_ROWS = [row for row in RAIMONDI_BOYD[0.5] if row[0] <= 0.6]


def hersey_speed(bearing, load, sommerfeld):
    """omega (rad/s) of a Sommerfeld number S = (R/c)^2 mu N / P at a steady load (N)."""
    pressure = load / (bearing.length * 2.0 * bearing.radius)
    return 2.0 * math.pi * sommerfeld * pressure / (bearing.viscosity * (bearing.radius / bearing.clearance) ** 2)


def stribeck_point(bearing, load, omega):
    """(Hersey number mu N / P, friction coefficient f = T / (R W), contact share W_c / W,
    eccentricity) of the bearing at the equilibrium of the load (N) along X at omega (rad/s)."""
    x, y = bearing.equilibrium(load, 0.0, omega)
    state = bearing.film(x, y, 0.0, 0.0, omega)
    pressure = load / (bearing.length * 2.0 * bearing.radius)
    hersey = bearing.viscosity * omega / (2.0 * math.pi) / pressure
    return hersey, state.friction_torque / (bearing.radius * load), state.contact_force / load, state.eccentricity


def stribeck_curve(bearing, load, speeds):
    return np.array([stribeck_point(bearing, load, omega) for omega in speeds])


STRIBECK_SPEEDS = np.geomspace(0.02, 2.0e4, 49)     # rad/s: Hersey number 2.4e-11 .. 2.4e-5


def test_stribeck_curve_from_boundary_to_full_film_friction():
    """Friction coefficient of the steadily loaded bearing over six decades of the Hersey number:
    the boundary coefficient mu_b where the asperities carry the load, Raimondi & Boyd's friction
    variable where the film does (within 2 %, at the Sommerfeld numbers of their rows), one
    minimum between, and the contact share of the load falling monotonically from ~1 to 0."""
    bearing = table1_bearing(**STRIBECK_CHANGES)
    mu_b = bearing.contact.boundary_friction
    curve = stribeck_curve(bearing, STRIBECK_LOAD, STRIBECK_SPEEDS)
    hersey, friction, share = curve[:, 0], curve[:, 1], curve[:, 2]
    assert math.log10(hersey[-1] / hersey[0]) >= 4.0
    # boundary end: the asperities carry > 99 % of the load, f -> mu_b
    assert share[0] > 0.99
    assert 0.95 <= friction[0] / mu_b <= 1.05
    # full-film end: no contact at all
    assert share[-1] == 0.0
    # the contact share falls monotonically, strictly while there is contact
    assert np.all(np.diff(share) <= 0.0)
    touching = share[:-1] > 0.0
    assert np.all(np.diff(share)[touching] < 0.0)
    # exactly one minimum: f falls, then rises
    slope_sign = np.sign(np.diff(friction))
    assert np.all(slope_sign != 0.0)
    assert np.count_nonzero(slope_sign[1:] != slope_sign[:-1]) == 1
    assert slope_sign[0] < 0.0 < slope_sign[-1]
    lowest = int(np.argmin(friction))
    assert 0 < lowest < len(friction) - 1
    assert friction[lowest] < 0.05 * mu_b
    # full film: Raimondi & Boyd's friction variable (R/c) f at their Sommerfeld numbers
    for eps, sommerfeld, _, friction_variable in FULL_FILM_ROWS:
        omega = hersey_speed(bearing, STRIBECK_LOAD, sommerfeld)
        assert STRIBECK_SPEEDS[0] < omega < STRIBECK_SPEEDS[-1]
        _, f, contact_share, eccentricity = stribeck_point(bearing, STRIBECK_LOAD, omega)
        assert contact_share == 0.0
        assert eccentricity == pytest.approx(eps, abs=0.02), sommerfeld
        assert bearing.radius / bearing.clearance * f == pytest.approx(friction_variable, rel=0.02), sommerfeld


@pytest.mark.slow
def test_stribeck_full_film_end_matches_raimondi_and_boyd_under_their_reynolds_condition():
    """All six L/D = 1/2 rows of Raimondi & Boyd (eps 0.1 .. 0.9) with the film of their cavitation
    condition (Swift-Stieber, the finite model's 'reynolds' region: its table takes ~70 s to build
    on a cold cache), within 2 %, on the same table1 bearing with its asperities (measured: within
    0.3 %, eccentricity within 0.003)."""
    bearing = table1_bearing(**dict(STRIBECK_CHANGES, **{"bearings.region": "reynolds"}))
    for eps, sommerfeld, _, friction_variable in RAIMONDI_BOYD[0.5]:
        _, f, contact_share, eccentricity = stribeck_point(bearing, STRIBECK_LOAD,
                                                           hersey_speed(bearing, STRIBECK_LOAD, sommerfeld))
        assert contact_share == 0.0
        assert eccentricity == pytest.approx(eps, abs=0.01), sommerfeld
        assert bearing.radius / bearing.clearance * f == pytest.approx(friction_variable, rel=0.02), sommerfeld
