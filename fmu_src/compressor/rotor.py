"""Flexible shaft by beam finite elements (paper eq. 11): M q'' + (D + Omega G) q' + K q = Q.

Frame and signs: the shaft lies on the Z axis. Each node has 4 DOF (x, y, rot_x, rot_y): lateral
displacements (m) and rotations about X and Y (rad), so that dx/dz = rot_y and dy/dz = -rot_x.
Elements are Rayleigh beams (Euler-Bernoulli bending with rotary inertia) with cubic Hermite
shape functions and the distributed gyroscopic matrix (Nelson & McVaugh 1976); the motor rotor
and the crank are rigid disks at their nodes. Damping is stiffness-proportional material
damping D = b K. Gyroscopic terms: Id rot_x'' + Ip Omega rot_y' = M_x, Id rot_y'' - Ip Omega rot_x' = M_y.
"""
from dataclasses import dataclass
import math

import numpy as np

DOF_PER_NODE = 4
_GAUSS_Z, _GAUSS_W = np.polynomial.legendre.leggauss(4)


@dataclass(frozen=True)
class Disk:
    """Rigid disk at a node: mass (kg), diametral and polar inertia (kg m^2)."""

    node: int
    mass: float
    transverse_inertia: float
    polar_inertia: float


def _hermite(xi, length):
    """Cubic Hermite shape functions for (w1, w1', w2, w2') and their first/second z-derivatives."""
    n = np.array([1 - 3 * xi ** 2 + 2 * xi ** 3, length * (xi - 2 * xi ** 2 + xi ** 3),
                  3 * xi ** 2 - 2 * xi ** 3, length * (-xi ** 2 + xi ** 3)])
    dn = np.array([-6 * xi + 6 * xi ** 2, length * (1 - 4 * xi + 3 * xi ** 2),
                   6 * xi - 6 * xi ** 2, length * (-2 * xi + 3 * xi ** 2)]) / length
    ddn = np.array([-6 + 12 * xi, length * (-4 + 6 * xi), 6 - 12 * xi, length * (-2 + 6 * xi)]) / length ** 2
    return n, dn, ddn


def element_matrices(length, diameter, youngs_modulus, density):
    """Mass, stiffness and gyroscopic (per unit Omega) matrices of one shaft element (8x8 each).

    Element DOF order: (x1, y1, rot_x1, rot_y1, x2, y2, rot_x2, rot_y2).
    """
    area = math.pi * diameter ** 2 / 4.0
    inertia = math.pi * diameter ** 4 / 64.0
    m = np.zeros((8, 8))
    k = np.zeros((8, 8))
    g = np.zeros((8, 8))
    for zq, wq in zip(_GAUSS_Z, _GAUSS_W):
        xi = 0.5 * (zq + 1.0)
        w = 0.5 * wq * length
        n, dn, ddn = _hermite(xi, length)
        # x-z plane: x = n . (x1, rot_y1, x2, rot_y2); y-z plane: y = n . (y1, -rot_x1, y2, -rot_x2)
        ux, uy = np.zeros(8), np.zeros(8)
        ux[[0, 3, 4, 7]] = n
        uy[[1, 2, 5, 6]] = n * np.array([1, -1, 1, -1])
        ry = np.zeros(8)          # rot_y = dx/dz
        ry[[0, 3, 4, 7]] = dn
        rx = np.zeros(8)          # rot_x = -dy/dz
        rx[[1, 2, 5, 6]] = -dn * np.array([1, -1, 1, -1])
        cx, cy = np.zeros(8), np.zeros(8)
        cx[[0, 3, 4, 7]] = ddn
        cy[[1, 2, 5, 6]] = ddn * np.array([1, -1, 1, -1])
        m += w * density * (area * (np.outer(ux, ux) + np.outer(uy, uy))
                            + inertia * (np.outer(rx, rx) + np.outer(ry, ry)))
        k += w * youngs_modulus * inertia * (np.outer(cx, cx) + np.outer(cy, cy))
        g += w * density * 2.0 * inertia * (np.outer(rx, ry) - np.outer(ry, rx))
    return m, k, g


class Rotor:
    """Assembled shaft: node positions z (m), uniform diameter (m), material, disks.

    stiffness_damping : b of D = b K (s).
    """

    def __init__(self, z_nodes, diameter, youngs_modulus, density, disks=(), stiffness_damping=0.0):
        self.z = np.asarray(z_nodes, dtype=float)
        if np.any(np.diff(self.z) <= 0.0):
            raise ValueError("rotor node positions must increase strictly")
        self.n_nodes = len(self.z)
        self.ndof = DOF_PER_NODE * self.n_nodes
        n = self.ndof
        self.mass = np.zeros((n, n))
        self.stiffness = np.zeros((n, n))
        self.gyroscopic = np.zeros((n, n))
        for i, le in enumerate(np.diff(self.z)):
            me, ke, ge = element_matrices(le, diameter, youngs_modulus, density)
            sl = slice(DOF_PER_NODE * i, DOF_PER_NODE * (i + 2))
            self.mass[sl, sl] += me
            self.stiffness[sl, sl] += ke
            self.gyroscopic[sl, sl] += ge
        self.disks = tuple(disks)
        for d in self.disks:
            j = DOF_PER_NODE * d.node
            self.mass[j, j] += d.mass
            self.mass[j + 1, j + 1] += d.mass
            self.mass[j + 2, j + 2] += d.transverse_inertia
            self.mass[j + 3, j + 3] += d.transverse_inertia
            self.gyroscopic[j + 2, j + 3] += d.polar_inertia
            self.gyroscopic[j + 3, j + 2] -= d.polar_inertia
        self.damping = stiffness_damping * self.stiffness
        shaft_length = self.z[-1] - self.z[0]
        self.shaft_polar_inertia = density * math.pi * diameter ** 4 / 32.0 * shaft_length
        self.shaft_mass = density * math.pi * diameter ** 2 / 4.0 * shaft_length

    def dof(self, node, direction):
        """Global index of DOF direction (0 x, 1 y, 2 rot_x, 3 rot_y) at a node."""
        return DOF_PER_NODE * node + direction

    def natural_frequencies(self, speed=0.0, fixed_dofs=(), support_stiffness=None, count=None):
        """Damped natural frequencies (Hz) at shaft speed `speed` (rad/s), by ascending undamped frequency.

        fixed_dofs : global DOF indices held at zero (pinned supports);
        support_stiffness : {dof: stiffness N/m} springs to ground (linearised bearings).
        Returns (frequencies Hz, damping ratios) of the modes with positive frequency.
        """
        k = self.stiffness.copy()
        for dof, value in (support_stiffness or {}).items():
            k[dof, dof] += value
        free = np.setdiff1d(np.arange(self.ndof), np.asarray(fixed_dofs, dtype=int))
        m = self.mass[np.ix_(free, free)]
        k = k[np.ix_(free, free)]
        c = (self.damping + speed * self.gyroscopic)[np.ix_(free, free)]
        n = len(free)
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        minv = np.linalg.inv(m)
        a[n:, :n] = -minv @ k
        a[n:, n:] = -minv @ c
        lam = np.linalg.eigvals(a)
        lam = lam[lam.imag > 1e-6]
        order = np.argsort(np.abs(lam))  # heavily damped high FE modes go to the end
        lam = lam[order]
        freq = lam.imag / (2.0 * math.pi)
        zeta = -lam.real / np.abs(lam)
        if count is not None:
            freq, zeta = freq[:count], zeta[:count]
        return freq, zeta

    def campbell(self, speeds, **kwargs):
        """Natural frequencies (Hz) for each speed (rad/s): array (len(speeds), modes)."""
        rows = [self.natural_frequencies(s, **kwargs)[0] for s in speeds]
        width = min(len(r) for r in rows)
        return np.array([r[:width] for r in rows])


@dataclass(frozen=True)
class CompressorShaft:
    """The compressor's rotor model and the node numbers of its stations."""

    rotor: Rotor
    motor_node: int
    lower_node: int
    upper_node: int
    crank_node: int


def mesh_stations(length, stations, max_element_length):
    """Node positions from 0 to `length` (m) through all `stations`, elements <= max_element_length."""
    points = sorted(set([0.0, float(length)] + [float(s) for s in stations]))
    z = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(1, math.ceil((b - a) / max_element_length - 1e-9))
        z.extend(a + (b - a) * np.arange(1, n + 1) / n)
    return np.array(z)


def shaft_from_parameters(params):
    """Build the compressor shaft (motor rotor and crank as disks) from a parameter set."""
    sh, mr, me = params.shaft, params.motor_rotor, params.mechanism
    stations = (sh.motor_z, sh.lower_bearing_z, sh.upper_bearing_z, sh.crank_z)
    z = mesh_stations(sh.length, stations, sh.max_element_length)
    node = {s: int(np.argmin(np.abs(z - s))) for s in stations}
    disks = (
        Disk(node[sh.motor_z], mr.mass, mr.transverse_inertia, mr.polar_inertia),
        Disk(node[sh.crank_z], me.crank_mass, me.crank_transverse_inertia, me.crank_polar_inertia),
    )
    rotor = Rotor(z, sh.diameter, sh.youngs_modulus, sh.density, disks, sh.stiffness_damping)
    return CompressorShaft(rotor, node[sh.motor_z], node[sh.lower_bearing_z],
                           node[sh.upper_bearing_z], node[sh.crank_z])
