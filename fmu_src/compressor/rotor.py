"""Flexible shaft by beam finite elements (paper eq. 11): M q'' + (D + Omega G) q' + K q = Q.

Frame and signs: the shaft lies on the Z axis. Each node has 4 DOF (x, y, rot_x, rot_y): lateral
displacements (m) and rotations about X and Y (rad), so that dx/dz = rot_y and dy/dz = -rot_x.
Elements are Rayleigh beams (Euler-Bernoulli bending with rotary inertia) with cubic Hermite
shape functions and the distributed gyroscopic matrix (Nelson & McVaugh 1976); the motor rotor
and the crank are rigid disks at their nodes. Damping is stiffness-proportional material
damping D = b K. Gyroscopic terms: Id rot_x'' + Ip Omega rot_y' = M_x, Id rot_y'' - Ip Omega rot_x' = M_y.

`ReducedRotor` is the same shaft by Craig-Bampton component-mode synthesis (shaft.reduction =
"craig_bampton"): the 4 DOFs of the nodes the system couples to stay physical, the interior ones
are replaced by the static constraint modes and a number of fixed-interface normal modes.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .parameters import register_check, register_choices

if TYPE_CHECKING:
    from .parameters import Parameters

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


def element_matrices(length: float, diameter: float, youngs_modulus: float,
                     density: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


class _Modes:
    """Natural-frequency analyses of a shaft's matrices (mass, stiffness, damping, gyroscopic, ndof)."""

    def natural_frequencies(self, speed: float = 0.0, fixed_dofs: Sequence[int] | np.ndarray = (),
                            support_stiffness: Mapping[int, float] | None = None,
                            count: int | None = None) -> tuple[np.ndarray, np.ndarray]:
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

    def campbell(self, speeds: Iterable[float], **kwargs: Any) -> np.ndarray:
        """Natural frequencies (Hz) for each speed (rad/s): array (len(speeds), modes)."""
        rows = [self.natural_frequencies(s, **kwargs)[0] for s in speeds]
        width = min(len(r) for r in rows)
        return np.array([r[:width] for r in rows])


class Rotor(_Modes):
    """Assembled shaft: node positions z (m), uniform diameter (m), material, disks.

    stiffness_damping : b of D = b K (s).
    """

    def __init__(self, z_nodes: Sequence[float] | np.ndarray, diameter: float, youngs_modulus: float, density: float,
                 disks: Iterable[Disk] = (), stiffness_damping: float = 0.0) -> None:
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
        self.stiffness_damping = stiffness_damping
        self.damping = stiffness_damping * self.stiffness
        shaft_length = self.z[-1] - self.z[0]
        self.shaft_polar_inertia = density * math.pi * diameter ** 4 / 32.0 * shaft_length
        self.shaft_mass = density * math.pi * diameter ** 2 / 4.0 * shaft_length

    def dof(self, node: int, direction: int) -> int:
        """Global index of DOF direction (0 x, 1 y, 2 rot_x, 3 rot_y) at a node."""
        return DOF_PER_NODE * node + direction

    def iterate_scale(self, clearance: float, span: float) -> np.ndarray:
        """Per-DOF scale of the corrector's iterate changes (m, rad): the clearance for displacements,
        clearance / span (bearing span, m) for rotations."""
        scale = np.full(self.ndof, clearance)
        scale[2::4] = clearance / span
        scale[3::4] = clearance / span
        return scale

    @property
    def full(self) -> Rotor:
        """The shaft with every physical DOF: itself (a `ReducedRotor`'s is the one it reduces)."""
        return self

    def expand(self, q: np.ndarray) -> np.ndarray:
        """Physical DOFs (all nodes) of the coordinates q: q itself."""
        return q

    def rigid_coordinates(self, q_physical: Sequence[float] | np.ndarray) -> np.ndarray:
        """Coordinates of a rigid-body shape given at all physical DOFs: itself."""
        return np.array(q_physical, dtype=float)


# the two bending planes of the round shaft: (x, rot_y) and (y, rot_x), uncoupled in M and K
_PLANES = ((0, 3), (1, 2))
REDUCTIONS = ("full", "craig_bampton")
STATIONS = ("motor_z", "lower_bearing_z", "upper_bearing_z", "crank_z")   # the nodes the system couples to
register_choices("shaft.reduction", lambda: REDUCTIONS)


@register_check
def _parameter_problems(v: Mapping[str, Any]) -> list[str]:
    """A shaft that can be meshed: its stations on it, distinct, the bearings in order; as many
    Craig-Bampton modes (x/y pairs) as its interior DOFs allow."""
    problems = []
    for station in STATIONS:
        if v[f"shaft.{station}"] > v["shaft.length"]:
            problems.append(f"shaft.{station} lies beyond the shaft end "
                            f"({v[f'shaft.{station}']} > {v['shaft.length']} m)")
    if not v["shaft.lower_bearing_z"] < v["shaft.upper_bearing_z"]:
        problems.append("shaft.lower_bearing_z must be below shaft.upper_bearing_z")
    stations = [v[f"shaft.{s}"] for s in STATIONS]
    if len(set(stations)) < 4:
        problems.append("shaft stations (motor, bearings, crank) must be at distinct positions")
    if v["shaft.reduction"] == "craig_bampton":
        modes = v["shaft.fixed_interface_modes"]
        interior = interior_dof_count(v["shaft.length"], stations, v["shaft.max_element_length"])
        if modes % 2:
            problems.append(f"shaft.fixed_interface_modes must be even for the craig_bampton reduction (the round "
                            f"shaft's modes come in x/y pairs), got {modes}")
        if modes > interior:
            problems.append(f"shaft.fixed_interface_modes: {modes} modes asked, but the shaft mesh has only {interior} "
                            "interior DOFs (nodes other than motor, bearings and crank) to reduce")
    return problems


def _mass_normal_modes(mass, stiffness):
    """Eigenvalues w^2 (rad^2/s^2, ascending) and mass-normalised vectors of K phi = w^2 M phi."""
    lower = np.linalg.cholesky(mass)
    inv = np.linalg.inv(lower)
    w2, vectors = np.linalg.eigh(inv @ stiffness @ inv.T)
    return w2, inv.T @ vectors


class ReducedRotor(_Modes):
    """A `Rotor` reduced by Craig-Bampton component-mode synthesis (Craig & Bampton 1968).

    The 4 DOFs of each of `boundary_nodes` stay physical; holding them fixed cuts the shaft into
    interior segments (runs of nodes between boundary nodes, or beyond the last one). Each
    segment's motion is its static constraint modes (the segment's static shape for a unit
    motion of one adjacent boundary DOF, Psi = -K_ii^-1 K_ib) plus its fixed-interface normal
    modes (the segment's own modes with the boundary held, mass-normalised). Of these, the
    `modes` lowest over all segments are kept, as x/y pairs of the round shaft (so `modes` is
    even): q_physical = T q. The matrices are T^T M T, T^T K T, T^T G T and D = b T^T K T (the
    stiffness-proportional damping stays exact); the blocks the theory makes exact are set so
    (modal mass I, modal stiffness diag(w^2), no stiffness coupling of modes and boundary).
    Constraint modes reproduce rigid-body motion exactly, so a rigid shape has modal coordinates 0.

    Coordinates are ordered along the shaft: each boundary node's 4 DOFs, with each segment's
    kept modes (x1, y1, x2, y2, ... by ascending frequency) between the boundary nodes that hold
    it; the matrices stay banded, as the full ones (order="modes_last" puts all modes after the
    boundary DOFs instead, for comparison). `full` is the full shaft, `transformation` T.
    """

    def __init__(self, rotor: Rotor, boundary_nodes: Sequence[int], modes: int, order: str = "along_shaft") -> None:
        if order not in ("along_shaft", "modes_last"):
            raise ValueError(f"unknown order {order!r}")
        boundary = sorted(set(int(n) for n in boundary_nodes))
        if not boundary or boundary[0] < 0 or boundary[-1] >= rotor.n_nodes:
            raise ValueError(f"boundary nodes {boundary_nodes} are not nodes of the shaft (0..{rotor.n_nodes - 1})")
        segments, run = [], []
        for node in range(rotor.n_nodes):
            if node in boundary:
                if run:
                    segments.append(run)
                run = []
            else:
                run.append(node)
        if run:
            segments.append(run)
        interior_dofs = DOF_PER_NODE * (rotor.n_nodes - len(boundary))
        if not (isinstance(modes, int) and 0 <= modes <= interior_dofs and modes % 2 == 0):
            raise ValueError(f"fixed-interface modes must be an even number from 0 to the {interior_dofs} "
                             f"interior DOFs, got {modes!r}")
        x_dofs = np.array([DOF_PER_NODE * n + d for n in range(rotor.n_nodes) for d in _PLANES[0]])
        y_dofs = np.array([DOF_PER_NODE * n + d for n in range(rotor.n_nodes) for d in _PLANES[1]])
        for matrix in (rotor.mass, rotor.stiffness):
            if np.any(matrix[np.ix_(x_dofs, y_dofs)] != 0.0):
                raise ValueError("the shaft's bending planes are coupled in M or K: not a round shaft")
        m_full, k_full = rotor.mass, rotor.stiffness
        # each segment's fixed-interface modes per plane, by ascending frequency
        planar = []   # per segment, per plane (x, y): (its DOFs, w^2 ascending, mass-normalised vectors)
        for seg in segments:
            per_plane = []
            for plane in _PLANES:
                dofs = np.array([DOF_PER_NODE * n + d for n in seg for d in plane])
                w2, vectors = _mass_normal_modes(m_full[np.ix_(dofs, dofs)], k_full[np.ix_(dofs, dofs)])
                per_plane.append((dofs, w2, vectors))
            planar.append(per_plane)
        ranked = sorted((w2, s, k) for s, per_plane in enumerate(planar) for k, w2 in enumerate(per_plane[0][1]))
        kept = [0] * len(segments)   # modes kept per segment and plane: the lowest x-plane frequencies
        for _, s, _ in ranked[:modes // 2]:
            kept[s] += 1
        # columns of T: boundary DOFs (4 per node) and kept modes, with where they sit along the shaft
        columns, where = [], []   # (kind, data), position key
        for node in boundary:
            for d in range(DOF_PER_NODE):
                columns.append(("boundary", DOF_PER_NODE * node + d))
                where.append((node, 0))
        for s, seg in enumerate(segments):
            for k in range(kept[s]):
                for p in range(2):
                    columns.append(("mode", (s, p, k)))
                    where.append((seg[0] - 0.5, 2 * k + p) if order == "along_shaft" else (rotor.n_nodes, len(where)))
        ranking = sorted(range(len(columns)), key=lambda c: where[c])
        columns = [columns[c] for c in ranking]
        n_full, n = rotor.ndof, len(columns)
        t = np.zeros((n_full, n))
        col_of = {}
        for c, (kind, data) in enumerate(columns):
            col_of[data] = c
            if kind == "boundary":
                t[data, c] = 1.0
        for s, seg in enumerate(segments):   # constraint modes: a segment's static shape for each adjacent boundary DOF
            interior = np.array([DOF_PER_NODE * n + d for n in seg for d in range(DOF_PER_NODE)])
            ends = [node for node in (seg[0] - 1, seg[-1] + 1) if node in boundary]
            adjacent = np.array([DOF_PER_NODE * node + d for node in ends for d in range(DOF_PER_NODE)])
            psi = -np.linalg.solve(k_full[np.ix_(interior, interior)], k_full[np.ix_(interior, adjacent)])
            for j, dof in enumerate(adjacent):
                t[interior, col_of[int(dof)]] = psi[:, j]
            for p in range(2):
                dofs, _, vectors = planar[s][p]
                for k in range(kept[s]):
                    t[dofs, col_of[(s, p, k)]] = vectors[:, k]
        is_mode = np.array([kind == "mode" for kind, _ in columns], dtype=bool)
        mode_idx, bound_idx = np.flatnonzero(is_mode), np.flatnonzero(~is_mode)
        mass = t.T @ m_full @ t
        stiffness = t.T @ k_full @ t
        gyro = t.T @ rotor.gyroscopic @ t
        mass, stiffness, gyro = 0.5 * (mass + mass.T), 0.5 * (stiffness + stiffness.T), 0.5 * (gyro - gyro.T)
        w2 = np.array([planar[data[0]][data[1]][1][data[2]] for kind, data in columns if kind == "mode"])
        mass[np.ix_(mode_idx, mode_idx)] = np.eye(len(mode_idx))
        stiffness[np.ix_(mode_idx, mode_idx)] = np.diag(w2)
        stiffness[np.ix_(mode_idx, bound_idx)] = 0.0
        stiffness[np.ix_(bound_idx, mode_idx)] = 0.0
        self.full = rotor
        self.transformation = t
        self.boundary_nodes = tuple(boundary)
        self.modal = is_mode
        self.modal_frequencies = np.sqrt(w2) / (2.0 * math.pi)   # Hz, of the modal coordinates in order
        self.mass, self.stiffness, self.gyroscopic = mass, stiffness, gyro
        self.stiffness_damping = rotor.stiffness_damping
        self.damping = rotor.stiffness_damping * stiffness
        self.ndof = n
        self.z, self.n_nodes, self.disks = rotor.z, rotor.n_nodes, rotor.disks
        self.shaft_polar_inertia, self.shaft_mass = rotor.shaft_polar_inertia, rotor.shaft_mass
        self._dof = {data: c for c, (kind, data) in enumerate(columns) if kind == "boundary"}

    def dof(self, node: int, direction: int) -> int:
        """Index of DOF direction (0 x, 1 y, 2 rot_x, 3 rot_y) at a boundary node."""
        try:
            return self._dof[DOF_PER_NODE * node + direction]
        except KeyError:
            raise ValueError(f"node {node} is interior to the reduced shaft (boundary nodes "
                             f"{self.boundary_nodes}): its motion is expand(q)") from None

    def iterate_scale(self, clearance: float, span: float) -> np.ndarray:
        """Per-coordinate scale of the corrector's iterate changes: boundary DOFs as the full shaft's
        (clearance, clearance / span for rotations); a modal coordinate the amplitude at which the
        mode's largest nodal displacement (x or y) is one clearance (sqrt(kg) m)."""
        full = self.full.iterate_scale(clearance, span)
        scale = np.empty(self.ndof)
        for dof, c in self._dof.items():
            scale[c] = full[dof]
        translations = np.concatenate([np.arange(d, self.full.ndof, DOF_PER_NODE) for d in (0, 1)])
        peak = np.max(np.abs(self.transformation[translations][:, self.modal]), axis=0)
        scale[self.modal] = clearance / peak
        return scale

    def expand(self, q: np.ndarray) -> np.ndarray:
        """Physical DOFs (all nodes, the full rotor's order) of the reduced coordinates q: T q."""
        return self.transformation @ q

    def rigid_coordinates(self, q_physical: Sequence[float] | np.ndarray) -> np.ndarray:
        """Reduced coordinates of a rigid-body shape given at all physical DOFs: its boundary values,
        modal coordinates 0 (exact: the constraint modes reproduce rigid-body motion)."""
        q_physical = np.asarray(q_physical, dtype=float)
        q = np.zeros(self.ndof)
        for dof, c in self._dof.items():
            q[c] = q_physical[dof]
        return q


@dataclass(frozen=True)
class CompressorShaft:
    """The compressor's rotor model and the node numbers of its stations."""

    rotor: Rotor
    motor_node: int
    lower_node: int
    upper_node: int
    crank_node: int


def mesh_stations(length: float, stations: Iterable[float], max_element_length: float) -> np.ndarray:
    """Node positions from 0 to `length` (m) through all `stations`, elements <= max_element_length."""
    points = sorted(set([0.0, float(length)] + [float(s) for s in stations]))
    z = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(1, math.ceil((b - a) / max_element_length - 1e-9))
        z.extend(a + (b - a) * np.arange(1, n + 1) / n)
    return np.array(z)


def shaft_from_parameters(params: Parameters) -> CompressorShaft:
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
    if sh.reduction == "craig_bampton":   # the nodes the system couples to stay physical
        rotor = ReducedRotor(rotor, [node[s] for s in stations], sh.fixed_interface_modes)
    return CompressorShaft(rotor, node[sh.motor_z], node[sh.lower_bearing_z],
                           node[sh.upper_bearing_z], node[sh.crank_z])


def interior_dof_count(length: float, stations: Sequence[float], max_element_length: float) -> int:
    """DOFs of the mesh's nodes other than the (distinct) stations: at most that many
    fixed-interface modes can be kept."""
    return DOF_PER_NODE * (len(mesh_stations(length, stations, max_element_length)) - len(set(stations)))
