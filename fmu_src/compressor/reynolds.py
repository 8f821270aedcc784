"""Finite-length journal bearing: the 2-D Reynolds equation solved on the unwrapped film.

Frame and signs as in bearings.py: film angle phi from the maximum film in the direction of
rotation, h = c (1 + eps cos phi), the journal's motion enters through the effective squeeze
velocity W = v - (omega / 2) z x r with components (W_r, W_t) along and across the line of centres.
With Z = z / R (axial, -L/D <= Z <= L/D) and H = h / c the Reynolds equation (paper eq. 12) reads

    d/dphi (H^3 dP/dphi) + d/dZ (H^3 dP/dZ) = W_r cos phi + W_t sin phi,   p = (12 mu R^2 / c^3) P,

with ambient pressure P = 0 at both bearing ends Z = +-L/D. It is linear in W, so the pressure is
positively homogeneous of degree 1 in W under either cavitation condition:

* ``"dynamic"`` (Gumbel): the periodic solution with negative pressure clipped, the finite-length
  analogue of the dynamic half-Sommerfeld condition of bearings.py;
* ``"reynolds"`` (Swift-Stieber, as Raimondi & Boyd): the film starts at the maximum-film line with
  ambient pressure there (P = 0 at phi = 0 and 2 pi) and P >= 0 everywhere with the equation
  holding where P > 0 (P = 0 and dP/dn = 0 at film rupture): the complementarity problem, solved by
  projected successive over-relaxation (PSOR, Cryer's method) from the clipped linear solution.

Discretisation: finite volumes, second order, on a mapped circumferential grid
phi = xi + beta sin xi (uniform in xi, nodes crowded toward the minimum film at phi = pi, beta < 1
growing with eps) times a uniform axial grid on the half width 0 <= Z <= L/D (symmetric in Z: zero
gradient at the mid-plane). The linear periodic problem is solved directly: the axial operator is
diagonalised by the discrete cosine modes cos((k + 1/2) pi j / M), leaving one periodic tridiagonal
system per mode.

Force on the journal per unit W (dimensionless; times 12 mu R^4 / c^3 |W| gives N):
f_r = int int P cos phi dphi dZ, f_t = int int P sin phi dphi dZ (over the whole width).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

import numpy as np

from .errors import ConvergenceError, InputError

REGIONS = ("dynamic", "reynolds")
# grid of the direct solve used by the tables and the plots: circumferential cells, axial cells on
# the half width (tests/test_reynolds.py: forces converge at second order; at this grid they are
# within 1.2e-3 (eps 0.6), 2e-3 (0.95), 4e-3 (0.99) of the Richardson-extrapolated limit, L/D 0.5)
N_CIRC, N_AXIAL = 160, 16
# PSOR stops when the largest change of a sweep is below this fraction of the largest pressure
# (the error is then ~change / (1 - spectral radius), ~1e-7 here)
PSOR_TOLERANCE = 1e-9
PSOR_MAX_SWEEPS = 20000


@dataclass(frozen=True)
class FilmSolution:
    """Dimensionless pressure field of one state (p = 12 mu R^2 / c^3 * pressure).

    phi : film angles of the circumferential nodes (rad, from the maximum film), shape N.
    z : axial node positions Z = z / R on the half width, 0 .. L/D, shape M + 1.
    pressure : P at the nodes, shape N x (M + 1), zero at Z = L/D.
    force_r, force_t : int int P (cos phi, sin phi) dphi dZ over the whole width.
    p_max, phi_p_max : largest P (on the mid-plane) and its film angle (rad).
    sweeps : PSOR sweeps used (0 for the direct dynamic solve).
    """

    phi: np.ndarray
    z: np.ndarray
    pressure: np.ndarray
    force_r: float
    force_t: float
    p_max: float
    phi_p_max: float
    sweeps: int


def grid_stretch(eps: float) -> float:
    """beta of the circumferential mapping phi = xi + beta sin xi (node density 1 / (1 + beta cos xi))."""
    return 0.9 * eps


class ReynoldsGrid:
    """Discrete operator of one eccentricity and width on an n_circ x n_axial grid, with the two
    linear basis solutions P_c (right-hand side cos phi) and P_s (sin phi).

    length_ratio : L / D (the half width in Z = z / R).
    periodic : True for the full-film (Gumbel) problem, False for P = 0 at phi = 0 (Reynolds).
    """

    def __init__(self, eps: float, length_ratio: float, n_circ: int = N_CIRC, n_axial: int = N_AXIAL,
                 periodic: bool = True) -> None:
        if not (0.0 <= eps < 1.0):
            raise InputError(f"Reynolds solver: eccentricity ratio must be in [0, 1), got {eps!r}")
        if not (length_ratio > 0.0 and math.isfinite(length_ratio)):
            raise InputError(f"Reynolds solver: L/D must be a finite number > 0, got {length_ratio!r}")
        n, m = int(n_circ), int(n_axial)
        self.eps, self.length_ratio, self.n, self.m, self.periodic = eps, length_ratio, n, m, periodic
        beta = grid_stretch(eps)
        self.dxi = 2.0 * math.pi / n
        xi = self.dxi * np.arange(n)
        self.phi = xi + beta * np.sin(xi)
        self.dphi_dxi = 1.0 + beta * np.cos(xi)
        xi_half = xi + 0.5 * self.dxi                     # cell faces i + 1/2
        h_half = 1.0 + eps * np.cos(xi_half + beta * np.sin(xi_half))
        self.a_face = h_half ** 3 / (1.0 + beta * np.cos(xi_half))   # H^3 / phi' at the faces
        self.h3 = (1.0 + eps * np.cos(self.phi)) ** 3
        self.b_node = self.dphi_dxi * self.h3                         # phi' H^3 at the nodes
        self.dz = length_ratio / m
        self.z = self.dz * np.arange(m + 1)
        # axial modes cos(theta_k j), j = 0..m-1 (zero gradient at j = 0, zero at j = m)
        theta = (np.arange(m) + 0.5) * math.pi / m
        self.modes = np.cos(np.outer(np.arange(m), theta))            # [j, k]
        self.mode_eigen = -4.0 * np.sin(0.5 * theta) ** 2 / self.dz ** 2
        self.rhs_c = self.dphi_dxi * np.cos(self.phi)
        self.rhs_s = self.dphi_dxi * np.sin(self.phi)
        self.basis_c, self.basis_s = self._linear_solutions()

    def _linear_solutions(self):
        """P_c, P_s (N x (M + 1)): the linear problem for the right-hand sides cos phi, sin phi,
        one (periodic) tridiagonal system in phi per axial mode."""
        n, m, d2 = self.n, self.m, self.dxi ** 2
        upper, lower = self.a_face / d2, np.roll(self.a_face, 1) / d2   # couplings to i + 1, i - 1
        diag = -(upper + lower)[None, :] + self.mode_eigen[:, None] * self.b_node[None, :]   # (m, n)
        weights = np.linalg.solve(self.modes, np.ones(m))                 # constant in Z = sum of modes
        rhs = weights[:, None, None] * np.stack((self.rhs_c, self.rhs_s), axis=1)[None]   # (m, n, 2)
        if self.periodic:
            amplitudes = _cyclic_tridiagonal(lower, diag, upper, rhs)
        else:   # Reynolds: P = 0 at phi = 0, unknowns 1..n-1
            amplitudes = np.zeros_like(rhs)
            amplitudes[:, 1:] = _tridiagonal(lower[1:], diag[:, 1:], upper[1:], rhs[:, 1:])
        field = np.einsum("jk,kic->cij", self.modes, amplitudes)         # (2, n, m)
        out = np.zeros((2, n, m + 1))
        out[:, :, :m] = field
        return out[0], out[1]

    def linear(self, wr: float, wt: float) -> np.ndarray:
        """The linear (uncavitated) pressure for W = (wr, wt)."""
        return wr * self.basis_c + wt * self.basis_s

    # ------------------------------------------------------------------ integrals of a field
    def forces(self, p: np.ndarray) -> tuple[float, float]:
        """(f_r, f_t) = int int P (cos phi, sin phi) dphi dZ over the whole width."""
        axial = self.dz * (p[:, 0] + 2.0 * p[:, 1:-1].sum(axis=1) + p[:, -1])   # 2 x trapezoid on the half
        weight = axial * self.dphi_dxi * self.dxi
        return float(np.dot(weight, np.cos(self.phi))), float(np.dot(weight, np.sin(self.phi)))

    def peak(self, p: np.ndarray) -> tuple[float, float]:
        """Largest P on the mid-plane and its film angle: the vertex of the parabola (in xi) through
        the largest node and its two neighbours."""
        mid = p[:, 0]
        i = int(np.argmax(mid))
        top = float(mid[i])
        if top <= 0.0:
            return 0.0, 0.0
        lo, hi = float(mid[(i - 1) % self.n]), float(mid[(i + 1) % self.n])
        curv = lo - 2.0 * top + hi
        shift = min(max(0.5 * (lo - hi) / curv, -0.5), 0.5) if curv < 0.0 else 0.0
        xi = self.dxi * (i + shift)
        return top + 0.25 * (hi - lo) * shift, float((xi + grid_stretch(self.eps) * math.sin(xi)) % (2 * math.pi))

    def summary(self, p: np.ndarray) -> tuple[float, float, float, float]:
        """(f_r, f_t, p_max, phi_p_max) of a field."""
        return (*self.forces(p), *self.peak(p))

    # ------------------------------------------------------------------ complementarity (Reynolds)
    def psor(self, wr: float, wt: float, guess: np.ndarray | None = None) -> tuple[np.ndarray, int]:
        """Swift-Stieber pressure by projected SOR (red-black), from `guess` or the clipped linear
        solution; returns (P, sweeps)."""
        fields, sweeps = self.psor_batch(np.array([wr]), np.array([wt]), None if guess is None else guess[None])
        return fields[0], sweeps

    def psor_batch(self, wr: np.ndarray | Sequence[float], wt: np.ndarray | Sequence[float],
                   guess: np.ndarray | None = None) -> tuple[np.ndarray, int]:
        """`psor` for many squeeze velocities at once (arrays wr, wt of K values; guess K x N x
        (M + 1) or None): every sweep works on all of them, which numpy does faster than one by one;
        returns (P of K x N x (M + 1), sweeps until the last converged)."""
        n, m = self.n, self.m
        d2, z2 = self.dxi ** 2, self.dz ** 2
        a_plus, a_minus = self.a_face[:, None], np.roll(self.a_face, 1)[:, None]
        b = self.b_node[:, None]
        diag = -(a_plus + a_minus) / d2 - 2.0 * b / z2
        wr, wt = np.asarray(wr, float)[:, None, None], np.asarray(wt, float)[:, None, None]
        rhs = (wr * self.rhs_c[None, :, None] + wt * self.rhs_s[None, :, None]) * np.ones((1, 1, m))
        start = wr * self.basis_c[None] + wt * self.basis_s[None] if guess is None else guess
        p = np.maximum(start, 0.0)
        p[:, 0, :] = 0.0
        p[:, :, m] = 0.0
        # over-relaxation from the Jacobi spectral radius of the lowest mode (coefficients at their mean)
        am, bm = float(np.mean(self.a_face)), float(np.mean(self.b_node))
        low = am * 4.0 * math.sin(0.25 * self.dxi) ** 2 / d2 + bm * 4.0 * math.sin(0.25 * math.pi / m) ** 2 / z2
        rho = max(0.0, 1.0 - low / (2.0 * am / d2 + 2.0 * bm / z2))
        omega = 2.0 / (1.0 + math.sqrt(1.0 - rho * rho))
        # Gauss-Seidel value at a node: rhs' - (c_up P[i+1] + c_down P[i-1] + c_side (P[j+1] + P[j-1]))
        c_up, c_down, c_side = a_plus / (d2 * diag), a_minus / (d2 * diag), b / (z2 * diag)
        rhs = rhs / diag
        ii, jj = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
        colours = [((ii + jj) % 2 == c) & (ii > 0) for c in (0, 1)]
        pending = np.arange(len(p))     # fields still sweeping; a converged one leaves the batch
        work = p.copy()
        for sweep in range(1, PSOR_MAX_SWEEPS + 1):
            change = np.zeros(len(work))
            for mask in colours:
                q = work[:, :, :m]
                side = work[:, :, 1:m + 1].copy()
                side[:, :, 1:] += work[:, :, :m - 1]
                side[:, :, 0] += work[:, :, 1]                      # mirror at the mid-plane
                gs = rhs - c_up * np.roll(q, -1, axis=1) - c_down * np.roll(q, 1, axis=1) - c_side * side
                new = np.where(mask, np.maximum(q + omega * (gs - q), 0.0), q)
                change = np.maximum(change, np.max(np.abs(new - q), axis=(1, 2)))
                work[:, :, :m] = new
            done = change <= PSOR_TOLERANCE * np.max(work, axis=(1, 2))
            if done.any():
                p[pending[done]] = work[done]
                pending, work, rhs = pending[~done], work[~done], rhs[~done]
                if not len(pending):
                    return p, sweep
        raise ConvergenceError(f"Reynolds solver: PSOR did not converge in {PSOR_MAX_SWEEPS} sweeps "
                               f"(eps {self.eps}, L/D {self.length_ratio})")

    def solve(self, wr: float, wt: float, region: str = "dynamic", guess: np.ndarray | None = None) -> FilmSolution:
        """`FilmSolution` for W = (wr, wt) under the cavitation condition `region`."""
        if region == "dynamic":
            p, sweeps = np.maximum(self.linear(wr, wt), 0.0), 0
        else:
            p, sweeps = self.psor(wr, wt, guess)
        fr, ft = self.forces(p)
        top, where = self.peak(p)
        return FilmSolution(self.phi, self.z, p, fr, ft, top, where, sweeps)


def _tridiagonal(lower, diag, upper, rhs):
    """Thomas algorithm for a batch: row i reads lower[i] x[i-1] + diag[:, i] x[i] + upper[i] x[i+1]
    (lower[0] and upper[-1] unused); diag (batch, n), rhs (batch, n, k). Diagonally dominant here."""
    n = diag.shape[1]
    c_prime = np.empty(diag.shape)
    d_prime = np.empty(rhs.shape)
    c_prime[:, 0] = upper[0] / diag[:, 0]
    d_prime[:, 0] = rhs[:, 0] / diag[:, 0, None]
    for i in range(1, n):
        denom = diag[:, i] - lower[i] * c_prime[:, i - 1]
        c_prime[:, i] = upper[i] / denom
        d_prime[:, i] = (rhs[:, i] - lower[i] * d_prime[:, i - 1]) / denom[:, None]
    x = np.empty(rhs.shape)
    x[:, -1] = d_prime[:, -1]
    for i in range(n - 2, -1, -1):
        x[:, i] = d_prime[:, i] - c_prime[:, i, None] * x[:, i + 1]
    return x


def _cyclic_tridiagonal(lower, diag, upper, rhs):
    """Periodic tridiagonal batch (lower[0] couples row 0 to x[n-1], upper[-1] row n-1 to x[0]) by
    Sherman-Morrison on the Thomas algorithm."""
    gamma = -diag[:, 0]
    modified = diag.copy()
    modified[:, 0] -= gamma
    modified[:, -1] -= upper[-1] * lower[0] / gamma
    u = np.zeros(diag.shape + (1,))
    u[:, 0, 0] = gamma
    u[:, -1, 0] = upper[-1]
    both = _tridiagonal(lower, modified, upper, np.concatenate((rhs, u), axis=2))
    y, z = both[:, :, :-1], both[:, :, -1:]
    factor = (y[:, 0] + lower[0] * y[:, -1] / gamma[:, None]) / (1.0 + z[:, 0] + lower[0] * z[:, -1] / gamma[:, None])
    return y - factor[:, None, :] * z


def solve(eps: float, wr: float, wt: float, length_ratio: float, region: str = "dynamic", n_circ: int = N_CIRC,
          n_axial: int = N_AXIAL) -> FilmSolution:
    """Dimensionless film of one state: eccentricity eps, squeeze velocity (wr, wt) (any unit; P
    carries it), L / D; `region` "dynamic" (Gumbel) or "reynolds" (Swift-Stieber)."""
    if region not in REGIONS:
        raise InputError(f"Reynolds solver: region must be one of {REGIONS}, got {region!r}")
    grid = ReynoldsGrid(eps, length_ratio, n_circ, n_axial, periodic=(region == "dynamic"))
    return grid.solve(wr, wt, region)
