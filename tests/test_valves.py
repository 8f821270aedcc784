"""The reed valves and the nozzle flow through them (compressor/valves.py) against closed forms.

References: the clamped-free beam's first bending mode lambda_1 L = 1.87510 and its tip stiffness
3 E I / L^3 (Blevins, Formulas for Natural Frequency and Mode Shape, table 8-1); isentropic flow of an
ideal gas from rest, written here from its elementary relations (p rho^-kappa = const, h0 - h = v^2 / 2),
not from the module's formula.
"""
import math

import pytest

from compressor.parameters import load_parameters
from compressor.valves import NOZZLE_LINEAR_RANGE, ReedValve, ValveMotion, critical_ratio, nozzle_flow

PARAMS = load_parameters("lbp_r134a")


@pytest.mark.parametrize("name", ["suction", "discharge"])
def test_the_reeds_stiffness_and_frequency_are_the_cantilevers(name):
    """k = 3 E I / L^3 and f1 = 1.8751^2 / (2 pi) sqrt(E I / (rho A L^4)) from the set's geometry (each
    written out here): catches a wrong power of L or t, or the effective mass of another mode shape."""
    v = vars(PARAMS.valves)
    length, width, thickness = (v[f"{name}_reed_{k}"] for k in ("length", "width", "thickness"))
    e, rho = v["reed_youngs_modulus"], v["reed_density"]
    bending = e * width * thickness ** 3 / 12.0
    reed = ReedValve.from_parameters(PARAMS, name)
    assert reed.stiffness == pytest.approx(3.0 * bending / length ** 3, rel=1e-14)
    f1 = 1.87510407 ** 2 / (2.0 * math.pi) * math.sqrt(bending / (rho * width * thickness * length ** 4))
    assert reed.natural_frequency / (2.0 * math.pi) == pytest.approx(f1, rel=1e-8)
    # the effective mass is 3 / (lambda_1 L)^4 = 0.2427 of the free reed's mass
    assert reed.mass / (rho * width * thickness * length) == pytest.approx(0.24267, rel=1e-4)


@pytest.mark.parametrize("name", ["suction", "discharge"])
def test_a_free_reed_swings_at_its_natural_frequency(name):
    """Released between seat and stopper without gas force or damping, the stepped reed's period is
    2 pi / w1 to the Newmark rule's period error (w h)^2 / 12 (here 1e-4): catches a step whose
    mass, stiffness or Newmark terms are off, which the closed-form test above does not see."""
    v = vars(PARAMS.valves)
    reed = ReedValve(name, *(v[f"{name}_{k}"] for k in ("port_diameter", "reed_length", "reed_width",
                                                         "reed_thickness", "max_lift", "flow_coefficient",
                                                         "force_coefficient")), 0.0, 0.0,
                     v["reed_youngs_modulus"], v["reed_density"], v["reed_error_scale"])
    w1 = reed.natural_frequency
    h = 0.035 / w1                                   # w h = 0.035: period error 1e-4
    # about the static lift of a constant opening force, so that it never reaches seat or stopper
    force = reed.stiffness * 0.5 * reed.max_lift
    motion = ValveMotion(0.75 * reed.max_lift, 0.0, (force - reed.stiffness * 0.75 * reed.max_lift) / reed.mass)
    crossings, t, previous = [], 0.0, motion.lift - 0.5 * reed.max_lift
    while len(crossings) < 6:
        motion = reed.step(motion, force, h)
        t += h
        now = motion.lift - 0.5 * reed.max_lift
        if previous > 0.0 >= now:
            crossings.append(t - h * now / (now - previous))
        previous = now
        assert 0.0 < motion.lift < reed.max_lift
    period = (crossings[-1] - crossings[0]) / (len(crossings) - 1)
    assert period == pytest.approx(2.0 * math.pi / w1, rel=3e-4)


def test_a_reed_rebounds_from_its_seat_with_the_restitution_and_rests_where_it_is_held():
    """The rebound is e times the velocity the reed meets its seat with, v0^2 + 2 a (0 - x0) at the
    step's mean acceleration: a reed a hair above its seat under the closing force of 14 bar
    (33 N) rebounds at ~1 cm/s, not at the 20 m/s of the step end's velocity h F / m (which put
    spurious lifts into the suction stroke and made the mass flow depend on the step by 4 %)."""
    reed = ReedValve.from_parameters(PARAMS, "discharge")
    h = 5e-5
    closing = ValveMotion(1e-6, -2.0, 0.0)            # arriving fast: crosses the seat within the step
    bounced = reed.step(closing, -1.0, h)
    assert bounced.lift == 0.0
    beta, gamma = reed.BETA, reed.GAMMA                # the unbounded step's acceleration
    xp, vp = closing.lift + h * closing.rate, closing.rate
    a = (-1.0 - reed.stiffness * xp - reed.damping * vp) / (reed.mass + gamma * h * reed.damping
                                                            + beta * h * h * reed.stiffness)
    impact = math.sqrt(closing.rate ** 2 + 2.0 * (0.5 * a) * (0.0 - closing.lift))
    assert bounced.rate == pytest.approx(reed.restitution * impact, rel=1e-12) and bounced.rate > 0.0
    hair = reed.step(ValveMotion(1e-9, 0.0, 0.0), -33.0, h)
    assert hair.lift == 0.0 and 0.0 < hair.rate < 2e-2
    # on its seat and pushed into it: it stays at rest
    assert reed.step(ValveMotion(0.0, 0.0, 0.0), -1.0, h) == (0.0, 0.0, 0.0)
    # against its stopper the same, mirrored
    hit = reed.step(ValveMotion(reed.max_lift - 1e-6, 2.0, 0.0), 1.0, h)
    assert hit.lift == reed.max_lift and hit.rate < 0.0
    assert reed.step(ValveMotion(reed.max_lift, 0.0, 0.0), 10.0, h) == (reed.max_lift, 0.0, 0.0)


def _elementary_flow(area, p0, rho0, kappa, p):
    """Isentropic expansion from rest: T/T0 = (p/p0)^((kappa-1)/kappa), rho = rho0 (p/p0)^(1/kappa),
    v = sqrt(2 (h0 - h)) with h = kappa/(kappa-1) p/rho: mass flow A rho v."""
    rho = rho0 * (p / p0) ** (1.0 / kappa)
    enthalpy_drop = kappa / (kappa - 1.0) * (p0 / rho0 - p / rho)
    return area * rho * math.sqrt(2.0 * enthalpy_drop)


@pytest.mark.parametrize("kappa", [1.1, 1.3, 0.85])
@pytest.mark.parametrize("ratio", [0.95, 0.8, 0.7])
def test_unchoked_nozzle_flow_is_isentropic_expansion(kappa, ratio):
    """Above the critical ratio the flow is that of the elementary isentropic relations, also for the
    kappa < 1 of a dense real vapour (R134a at 15 bar: rho c^2 / p = 0.82)."""
    if ratio < critical_ratio(kappa):
        pytest.skip("choked")
    area, p0, rho0 = 2e-5, 15e5, 60.0
    assert nozzle_flow(area, p0, rho0, kappa, ratio * p0) == pytest.approx(
        _elementary_flow(area, p0, rho0, kappa, ratio * p0), rel=1e-12)


@pytest.mark.parametrize("kappa", [1.1, 1.4])
def test_choked_flow_is_the_largest_isentropic_flow_and_holds_below_the_critical_ratio(kappa):
    area, p0, rho0 = 1e-5, 10e5, 40.0
    critical = critical_ratio(kappa)
    # the closed form of choked flow: A sqrt(kappa p0 rho0) (2 / (kappa + 1))^((kappa + 1) / (2 (kappa - 1)))
    choked = area * math.sqrt(kappa * p0 * rho0) * (2.0 / (kappa + 1.0)) ** ((kappa + 1.0) / (2.0 * (kappa - 1.0)))
    assert nozzle_flow(area, p0, rho0, kappa, 0.5 * critical * p0) == pytest.approx(choked, rel=1e-12)
    assert nozzle_flow(area, p0, rho0, kappa, 0.01 * p0) == pytest.approx(choked, rel=1e-12)
    # the critical ratio is where the elementary flow peaks
    around = [_elementary_flow(area, p0, rho0, kappa, r * p0) for r in (critical * 0.999, critical, critical * 1.001)]
    assert around[1] > around[0] and around[1] > around[2]
    assert around[1] == pytest.approx(choked, rel=1e-12)


def test_small_differences_flow_as_bernoulli_and_linearly_at_the_smallest():
    area, p0, rho0, kappa = 1e-5, 1e5, 5.0, 1.1
    dp = 0.01 * p0   # the incompressible limit A sqrt(2 rho dp); compressibility lowers it by 0.7 % at dp = 1 % p
    incompressible = area * math.sqrt(2 * rho0 * dp)
    assert 0.99 * incompressible < nozzle_flow(area, p0, rho0, kappa, p0 - dp) < incompressible
    bound = NOZZLE_LINEAR_RANGE * p0   # below the bound: linear in dp, continuous at it
    at = nozzle_flow(area, p0, rho0, kappa, p0 - bound)
    assert nozzle_flow(area, p0, rho0, kappa, p0 - 0.25 * bound) == pytest.approx(0.25 * at, rel=1e-12)
    assert nozzle_flow(area, p0, rho0, kappa, p0 - bound * (1 + 1e-9)) == pytest.approx(at, rel=1e-8)
    assert nozzle_flow(area, p0, rho0, kappa, p0) == 0.0 and nozzle_flow(area, p0, rho0, kappa, 2 * p0) == 0.0
