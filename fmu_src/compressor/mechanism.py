"""Piston - connecting rod - crank: kinematics (paper eqs. 1-4) and Newton-Euler rows (eqs. 5-10).

Frame and signs (paper, Fig. 2): inertial X, Y, Z with Z along the shaft. The crank centre C is
the crank node of the shaft, displaced by (xC, yC) and tilted by beta about X, then Gamma about
Y1; theta turns the crank about Z2 from X toward Y. The crank pin sits at
R = T_beta^T T_Gamma^T T_theta^T (rc, 0, -hp) from C. The piston slides on the X axis; top dead
centre is theta = 0, where xB = rc + l is largest. The constraint (eq. 1) is
xB = Rx + xC + l cos(alpha), l sin(alpha) = Ry + yC.

Forces: FA acts from the crank on the rod at the crank pin, FB from the rod on the piston at the
wrist pin, N from the cylinder wall on the piston (y, z), fcz is the axial (thrust) reaction on
the crank, the gas force acts on the piston along X (negative: toward the crank). The wrist pin
floats axially (fBz = 0) and the rod follows the crank pin axially.

Unknowns of the mechanism, in this order (paper eq. 13):
    fBx, fBy, fBz, Ny, Nz, fAx, fAy, fAz, fcz, theta'', xB'', alpha''
and the crank-node accelerations xC'', yC'', beta'', Gamma'' shared with the rotor.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from .parameters import Parameters, register_check

N_UNKNOWNS = 12
I_FB, I_N, I_FA, I_THETA, I_XB, I_ALPHA = 0, 3, 5, 9, 10, 11  # where fB, N, fA, theta'', xB'', alpha'' start
ROW_TORQUE = 11   # the torque balance among the 12 mechanism equations (the theta'' row)


@register_check
def _parameter_problems(v: Mapping[str, Any]) -> list[str]:
    """A slider-crank that can be assembled: a crank shorter than the rod, the rod's centre of mass on it."""
    problems = []
    if v["mechanism.crank_radius"] >= v["mechanism.rod_length"]:
        problems.append("mechanism.crank_radius must be smaller than mechanism.rod_length "
                        f"({v['mechanism.crank_radius']} >= {v['mechanism.rod_length']} m)")
    if v["mechanism.rod_cm_from_crank_pin"] > v["mechanism.rod_length"]:
        problems.append("mechanism.rod_cm_from_crank_pin must lie on the rod (<= rod_length)")
    return problems


def piston_area(params: Parameters) -> float:
    """Piston area A_p = pi D^2 / 4 (m^2) of a parameter set."""
    return math.pi * params.mechanism.piston_diameter ** 2 / 4.0


def _rot_x(c, s, order, v):
    """Order-th derivative of the rotation about X (cos c, sin s) applied to vector v."""
    x, y, z = v
    if order == 0:
        return (x, c * y - s * z, s * y + c * z)
    if order == 1:
        return (0.0, -s * y - c * z, c * y - s * z)
    return (0.0, -c * y + s * z, -s * y - c * z)


def _rot_y(c, s, order, v):
    """Order-th derivative of the rotation about Y applied to vector v."""
    x, y, z = v
    if order == 0:
        return (c * x + s * z, y, -s * x + c * z)
    if order == 1:
        return (-s * x + c * z, 0.0, -c * x - s * z)
    return (-c * x - s * z, 0.0, s * x - c * z)


@dataclass(frozen=True)
class CrankState:
    """Crank angle and crank-centre motion: positions (rad, m) and rates (rad/s, m/s)."""

    theta: float
    dtheta: float
    xc: float = 0.0
    yc: float = 0.0
    beta: float = 0.0
    gamma: float = 0.0
    dxc: float = 0.0
    dyc: float = 0.0
    dbeta: float = 0.0
    dgamma: float = 0.0


@dataclass(frozen=True)
class Kinematics:
    """Positions and velocities that follow from the constraint (eqs. 1, 3).

    pin : crank-pin position from the crank centre (m, 3); jac : d pin / d(theta, beta, Gamma);
    conv : velocity-product part of the pin acceleration (m/s^2, 3);
    xb, dxb : piston position (m) and velocity (m/s); alpha, dalpha : rod angle (rad, rad/s).
    """

    pin: np.ndarray
    jac: np.ndarray
    conv: np.ndarray
    xb: float
    dxb: float
    alpha: float
    dalpha: float


class Mechanism:
    """Slider-crank with a moving, tilting crank centre (geometry and masses in SI).

    crank_radius, rod_length (between pin centres), pin_offset (axial, crank node to rod plane) (m);
    piston_area (m^2); piston_mass, rod_mass, crank_mass (kg); rod_cm_from_crank_pin (m);
    rod_inertia about the rod's centre of mass (kg m^2); crank_cm_offset (m, along the crank,
    negative toward the counterweight). The names are those of the parameter file's [mechanism];
    the paper's symbols rc, l, hp, Ap, mp, mcr, la, icr, mc, ec are read-only aliases.
    """

    def __init__(self, crank_radius: float, rod_length: float, pin_offset: float, piston_area: float,
                 piston_mass: float, rod_mass: float, rod_cm_from_crank_pin: float, rod_inertia: float,
                 crank_mass: float, crank_cm_offset: float) -> None:
        self.crank_radius = crank_radius
        self.rod_length = rod_length
        self.pin_offset = pin_offset
        self.piston_area = piston_area
        self.piston_mass = piston_mass
        self.rod_mass = rod_mass
        self.rod_cm_from_crank_pin = rod_cm_from_crank_pin
        self.rod_inertia = rod_inertia
        self.crank_mass = crank_mass
        self.crank_cm_offset = crank_cm_offset

    # the paper's symbols, read-only
    rc = property(lambda self: self.crank_radius, doc="crank_radius (m)")
    l = property(lambda self: self.rod_length, doc="rod_length (m)")  # noqa: E741
    hp = property(lambda self: self.pin_offset, doc="pin_offset (m)")
    area = property(lambda self: self.piston_area, doc="piston_area (m^2)")
    mp = property(lambda self: self.piston_mass, doc="piston_mass (kg)")
    mcr = property(lambda self: self.rod_mass, doc="rod_mass (kg)")
    la = property(lambda self: self.rod_cm_from_crank_pin, doc="rod_cm_from_crank_pin (m)")
    icr = property(lambda self: self.rod_inertia, doc="rod_inertia (kg m^2)")
    mc = property(lambda self: self.crank_mass, doc="crank_mass (kg)")
    ec = property(lambda self: self.crank_cm_offset, doc="crank_cm_offset (m)")

    @classmethod
    def from_parameters(cls, params: Parameters) -> Mechanism:
        m = params.mechanism
        return cls(m.crank_radius, m.rod_length, m.pin_offset, piston_area(params),
                   m.piston_mass, m.rod_mass, m.rod_cm_from_crank_pin, m.rod_inertia, m.crank_mass,
                   m.crank_cm_offset)

    # ------------------------------------------------------------------ kinematics
    def kinematics(self, s: CrankState) -> Kinematics:
        """Constraint kinematics for a `CrankState` (eqs. 1 and 3)."""
        # R = X(beta) Y(Gamma) Z(theta) r0; derivatives of each rotation applied right to left
        ct, st = math.cos(s.theta), math.sin(s.theta)
        cb, sb = math.cos(s.beta), math.sin(s.beta)
        cg, sg = math.cos(s.gamma), math.sin(s.gamma)
        rc = self.crank_radius
        z0 = (rc * ct, rc * st, -self.pin_offset)        # Z(theta) r0 and its theta-derivatives
        z1 = (-rc * st, rc * ct, 0.0)
        z2 = (-rc * ct, -rc * st, 0.0)

        def xyz(i, j, zk):
            return _rot_x(cb, sb, i, _rot_y(cg, sg, j, zk))

        pin = np.array(xyz(0, 0, z0))
        jac = np.array([xyz(0, 0, z1), xyz(1, 0, z0), xyz(0, 1, z0)]).T
        wt, wb, wg = s.dtheta, s.dbeta, s.dgamma
        terms = ((xyz(0, 0, z2), wt * wt), (xyz(2, 0, z0), wb * wb), (xyz(0, 2, z0), wg * wg),
                 (xyz(1, 0, z1), 2.0 * wt * wb), (xyz(0, 1, z1), 2.0 * wt * wg), (xyz(1, 1, z0), 2.0 * wb * wg))
        conv = np.array([sum(vec[k] * w for vec, w in terms) for k in range(3)])
        vel = jac @ np.array([wt, wb, wg])
        sin_a = (pin[1] + s.yc) / self.rod_length
        if abs(sin_a) >= 1.0:
            raise ValueError("crank pin out of reach of the connecting rod")
        alpha = math.asin(sin_a)
        cos_a = math.cos(alpha)
        dalpha = (vel[1] + s.dyc) / (self.rod_length * cos_a)
        xb = pin[0] + s.xc + self.rod_length * cos_a
        dxb = vel[0] + s.dxc - self.rod_length * sin_a * dalpha
        return Kinematics(pin, jac, conv, xb, dxb, alpha, dalpha)

    # ------------------------------------------------------------------ Newton-Euler rows
    def rows(self, s: CrankState, kin: Kinematics, gas_force: float, torque: float,
             polar_inertia: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Mechanism rows of the global system (paper eq. 10) and their coupling to the crank node.

        Returns (a_mm, a_mc, rhs, c_cm, rhs_c):
        a_mm (12x12) and a_mc (12x4) multiply the mechanism unknowns and the crank-node
        accelerations (xC'', yC'', beta'', Gamma'') in the 12 mechanism equations with right-hand
        side rhs; c_cm (4x12) is what the mechanism unknowns add to the four crank-node equations of
        the rotor (pin force and moment, eccentric crank mass), rhs_c their right-hand side.
        gas_force on the piston along X (N), torque on the shaft (N m), polar_inertia of the whole
        rotating assembly about the shaft axis (kg m^2).
        """
        a = np.zeros((N_UNKNOWNS, N_UNKNOWNS))
        a_mc = np.zeros((N_UNKNOWNS, 4))
        rhs = np.zeros(N_UNKNOWNS)
        sa, ca = math.sin(kin.alpha), math.cos(kin.alpha)
        da2 = kin.dalpha ** 2
        lb = self.rod_length - self.rod_cm_from_crank_pin  # wrist pin to rod centre of mass
        st, ct = math.sin(s.theta), math.cos(s.theta)
        rx, ry, rz = kin.pin
        fbx, fby, fbz, ny, nz, fax, fay, faz, fcz, tdd, xdd, add = range(N_UNKNOWNS)
        # piston (eq. 9): mp xB'' = fBx + gas; 0 = fBy + Ny; 0 = fBz + Nz
        a[0, xdd], a[0, fbx] = self.piston_mass, -1.0
        rhs[0] = gas_force
        a[1, fby], a[1, ny] = -1.0, -1.0
        a[2, fbz], a[2, nz] = -1.0, -1.0
        # rod forces (eq. 7): mcr a_G = FA - FB, a_G from the wrist-pin side
        a[3, xdd], a[3, add], a[3, fax], a[3, fbx] = self.rod_mass, self.rod_mass * lb * sa, -1.0, 1.0
        rhs[3] = -self.rod_mass * lb * ca * da2
        a[4, add], a[4, fay], a[4, fby] = self.rod_mass * lb * ca, -1.0, 1.0
        rhs[4] = self.rod_mass * lb * sa * da2
        # rod axially follows the crank pin: mcr Rz'' = fAz - fBz
        a[5, faz], a[5, fbz] = -1.0, 1.0
        a[5, tdd] = self.rod_mass * kin.jac[2, 0]
        a_mc[5, 2], a_mc[5, 3] = self.rod_mass * kin.jac[2, 1], self.rod_mass * kin.jac[2, 2]
        rhs[5] = -self.rod_mass * kin.conv[2]
        # rod moment about its centre of mass (eq. 8); the rod turns by -alpha about +Z
        a[6, add] = self.rod_inertia
        a[6, fax], a[6, fay] = -self.rod_cm_from_crank_pin * sa, -self.rod_cm_from_crank_pin * ca
        a[6, fbx], a[6, fby] = -lb * sa, -lb * ca
        # constraint accelerations (eq. 4): xB'' + l sin(a) a'' - R''x - xC'' = conv_x - l cos(a) a'^2
        a[7, xdd], a[7, add] = 1.0, self.rod_length * sa
        a[7, tdd] = -kin.jac[0, 0]
        a_mc[7, 0], a_mc[7, 2], a_mc[7, 3] = -1.0, -kin.jac[0, 1], -kin.jac[0, 2]
        rhs[7] = kin.conv[0] - self.rod_length * ca * da2
        #                              l cos(a) a'' - R''y - yC'' = conv_y + l sin(a) a'^2
        a[8, add] = self.rod_length * ca
        a[8, tdd] = -kin.jac[1, 0]
        a_mc[8, 1], a_mc[8, 2], a_mc[8, 3] = -1.0, -kin.jac[1, 1], -kin.jac[1, 2]
        rhs[8] = kin.conv[1] + self.rod_length * sa * da2
        # floating wrist pin: no axial force
        a[9, fbz] = 1.0
        # crank axial balance: thrust reaction carries the axial pin force
        a[10, fcz], a[10, faz] = 1.0, -1.0
        # torque balance about the shaft axis (eq. 6, z): I theta'' + mc ec (e_perp . aC) + (R x FA)z = Tz
        a[ROW_TORQUE, tdd] = polar_inertia
        mc, ec = self.crank_mass, self.crank_cm_offset
        a_mc[ROW_TORQUE, 0], a_mc[ROW_TORQUE, 1] = -mc * ec * st, mc * ec * ct
        a[ROW_TORQUE, fay], a[ROW_TORQUE, fax] = rx, -ry
        rhs[ROW_TORQUE] = torque
        # what the mechanism adds to the crank-node equations of the rotor: +FA (the node feels -FA)
        # and the eccentric crank mass (its centripetal part on the right-hand side)
        c_cm = np.zeros((4, N_UNKNOWNS))
        rhs_c = np.zeros(4)
        c_cm[0, fax], c_cm[1, fay] = 1.0, 1.0
        c_cm[0, tdd], c_cm[1, tdd] = -mc * ec * st, mc * ec * ct
        rhs_c[0] = mc * ec * s.dtheta ** 2 * ct
        rhs_c[1] = mc * ec * s.dtheta ** 2 * st
        # moment of FA about the crank node: (R x FA)_x, (R x FA)_y
        c_cm[2, fay], c_cm[2, faz] = -rz, ry
        c_cm[3, fax], c_cm[3, faz] = rz, -rx
        return a, a_mc, rhs, c_cm, rhs_c

    def solve_rigid(self, theta: float, dtheta: float, ddtheta: float, gas_force: float,
                    polar_inertia: float = 0.0) -> tuple[np.ndarray, Kinematics, float]:
        """Forces for a crank centre held fixed and a prescribed crank motion.

        Returns (unknowns, kinematics, torque): the 12 unknowns with theta'' = ddtheta and the
        shaft torque (N m) this motion needs (from the torque row).
        """
        s = CrankState(theta, dtheta)
        kin = self.kinematics(s)
        a, _, rhs, _, _ = self.rows(s, kin, gas_force, 0.0, polar_inertia)
        torque_row = a[ROW_TORQUE].copy()
        a[ROW_TORQUE] = 0.0
        a[ROW_TORQUE, I_THETA] = 1.0
        rhs[ROW_TORQUE] = ddtheta
        u = np.linalg.solve(a, rhs)
        return u, kin, float(torque_row @ u)
