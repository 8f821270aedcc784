"""Slider-crank mechanism: exact kinematics and forces with the crank centre held fixed, and the
tilting kinematics against the paper's eqs. (3)-(4)."""
import math

import numpy as np
import pytest

from compressor.mechanism import CrankState, Mechanism, I_FA, I_FB, I_N, I_XB, I_ALPHA
from compressor.parameters import load_parameters

PARAMS = load_parameters("table1")
MECH = Mechanism.from_parameters(PARAMS)
RC, L = MECH.crank_radius, MECH.rod_length


def exact_slider_crank(theta, w):
    """Closed-form slider-crank at constant speed w (rad/s), crank centre fixed, TDC at theta = 0."""
    s, c = math.sin(theta), math.cos(theta)
    root = math.sqrt(L ** 2 - (RC * s) ** 2)
    x = RC * c + root
    v = -RC * w * s - RC ** 2 * w * s * c / root
    a = (-RC * w ** 2 * c - RC ** 2 * w ** 2 * (c * c - s * s) / root
         - RC ** 4 * w ** 2 * (s * c) ** 2 / root ** 3)
    alpha = math.asin(RC * s / L)
    dalpha = RC * w * c / (L * math.cos(alpha))
    ddalpha = (-RC * w ** 2 * s + L * math.sin(alpha) * dalpha ** 2) / (L * math.cos(alpha))
    return x, v, a, alpha, dalpha, ddalpha


@pytest.mark.parametrize("theta", np.linspace(0.0, 2 * math.pi, 13))
def test_fixed_crank_kinematics_are_the_exact_slider_crank(theta):
    w = 313.0
    u, kin, _ = MECH.solve_rigid(theta, w, 0.0, gas_force=-500.0)
    x, v, a, alpha, dalpha, ddalpha = exact_slider_crank(theta, w)
    assert kin.xb == pytest.approx(x, abs=1e-15)
    assert kin.dxb == pytest.approx(v, rel=1e-12, abs=1e-12)
    assert u[I_XB] == pytest.approx(a, rel=1e-10, abs=1e-8)
    assert kin.alpha == pytest.approx(alpha, abs=1e-15)
    assert kin.dalpha == pytest.approx(dalpha, rel=1e-12, abs=1e-12)
    assert u[I_ALPHA] == pytest.approx(ddalpha, rel=1e-10, abs=1e-6)


def kinetic_energy(theta, w):
    x, v, _, alpha, dalpha, _ = exact_slider_crank(theta, w)
    lb = L - MECH.rod_cm_from_crank_pin  # wrist pin to rod centre of mass
    vg = np.array([v + lb * math.sin(alpha) * dalpha, lb * math.cos(alpha) * dalpha])
    return 0.5 * MECH.piston_mass * v ** 2 + 0.5 * MECH.rod_mass * vg @ vg + 0.5 * MECH.rod_inertia * dalpha ** 2


@pytest.mark.parametrize("theta", np.linspace(0.1, 6.2, 9))
def test_fixed_crank_torque_satisfies_the_power_balance(theta):
    # torque power = rate of kinetic energy of piston + rod - power of the gas force
    w, gas = 313.0, -450.0
    _, kin, torque = MECH.solve_rigid(theta, w, 0.0, gas_force=gas)
    dt = 1e-7
    dke = (kinetic_energy(theta + w * dt, w) - kinetic_energy(theta - w * dt, w)) / (2 * dt)
    assert torque * w == pytest.approx(dke - gas * kin.dxb, rel=1e-6, abs=1e-6)


@pytest.mark.parametrize("theta", [0.3, 1.7, 4.0])
def test_fixed_crank_pin_forces_balance_piston_and_rod(theta):
    w, gas = 313.0, -450.0
    u, kin, _ = MECH.solve_rigid(theta, w, 0.0, gas_force=gas)
    _, _, a, alpha, dalpha, ddalpha = exact_slider_crank(theta, w)
    lb = L - MECH.rod_cm_from_crank_pin
    ag = np.array([a + lb * (math.sin(alpha) * ddalpha + math.cos(alpha) * dalpha ** 2),
                   lb * (math.cos(alpha) * ddalpha - math.sin(alpha) * dalpha ** 2)])
    # piston + rod: FA + N + gas = mp aB + mcr aG
    fa = u[I_FA:I_FA + 2]
    assert fa[0] + gas == pytest.approx(MECH.piston_mass * a + MECH.rod_mass * ag[0], rel=1e-10)
    assert fa[1] + u[I_N] == pytest.approx(MECH.rod_mass * ag[1], rel=1e-9, abs=1e-9)
    # massless-rod limit: the side force is the rod force times tan(alpha)
    light = Mechanism(RC, L, MECH.pin_offset, MECH.piston_area, MECH.piston_mass, 1e-12, MECH.rod_cm_from_crank_pin,
                      1e-18, MECH.crank_mass, MECH.crank_cm_offset)
    u0, _, _ = light.solve_rigid(theta, 0.0, 0.0, gas_force=gas)
    assert u0[I_N] == pytest.approx(-gas * math.tan(alpha), rel=1e-6)
    assert u0[I_FB + 2] == 0.0


def paper_v_a(s, qdd):
    """The paper's v1, v2 (eq. 3) and a1, a2 (eq. 4) without the rod terms and crank-centre terms."""
    rc, hp = RC, MECH.pin_offset
    st, ct = math.sin(s.theta), math.cos(s.theta)
    sb, cb = math.sin(s.beta), math.cos(s.beta)
    sg, cg = math.sin(s.gamma), math.cos(s.gamma)
    t1, b1, g1 = s.dtheta, s.dbeta, s.dgamma
    t2, b2, g2 = qdd
    v1 = -rc * (g1 * sg * ct + t1 * cg * st) - hp * g1 * cg
    v2 = (rc * b1 * (cb * sg * ct - sb * st) + rc * t1 * (cb * ct - sb * sg * st)
          + g1 * (rc * sb * cg * ct - hp * sb * sg) + b1 * hp * cb * cg)
    a1 = (-rc * g2 * sg * ct + g1 ** 2 * (hp * sg - rc * cg * ct) + 2 * rc * t1 * g1 * sg * st
          - rc * t1 ** 2 * cg * ct - hp * g2 * cg - rc * t2 * cg * st)
    a2 = (-rc * t1 ** 2 * (cb * st + sb * sg * ct) - b1 ** 2 * (rc * cb * st + rc * sb * sg * ct + hp * sb * cg)
          - g1 ** 2 * (rc * sb * sg * ct + hp * sb * cg) + b2 * (hp * cb * cg - rc * sb * st + rc * cb * sg * ct)
          + g2 * (rc * sb * cg * ct - hp * sb * sg) - 2 * rc * t1 * b1 * (sb * ct + cb * sg * st)
          + 2 * b1 * g1 * (rc * cb * cg * ct - hp * cb * sg) - 2 * rc * t1 * g1 * sb * cg * st
          + rc * t2 * (cb * ct - sb * sg * st))
    return v1, v2, a1, a2


@pytest.mark.parametrize("seed", range(5))
def test_tilting_crank_pin_kinematics_match_the_paper(seed):
    rng = np.random.default_rng(seed)
    s = CrankState(theta=rng.uniform(0, 2 * math.pi), dtheta=rng.uniform(200, 400),
                   beta=rng.uniform(-0.05, 0.05), gamma=rng.uniform(-0.05, 0.05),
                   dbeta=rng.uniform(-20, 20), dgamma=rng.uniform(-20, 20))
    qdd = rng.uniform(-1e4, 1e4, 3)
    kin = MECH.kinematics(s)
    vel = kin.jac @ np.array([s.dtheta, s.dbeta, s.dgamma])
    acc = kin.jac @ qdd + kin.conv
    v1, v2, a1, a2 = paper_v_a(s, qdd)
    assert vel[0] == pytest.approx(v1, rel=1e-12, abs=1e-12)
    assert vel[1] == pytest.approx(v2, rel=1e-12, abs=1e-12)
    assert acc[0] == pytest.approx(a1, rel=1e-10, abs=1e-9)
    assert acc[1] == pytest.approx(a2, rel=1e-10, abs=1e-9)
