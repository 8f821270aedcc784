"""Fluid-film forces of a plain journal bearing from the Reynolds equation (paper section 2.3).

Frame and signs
---------------
Fixed bearing axes X, Y. The journal turns at ``omega`` > 0 from X toward Y. The journal centre
``(x, y)`` (m) and its velocity ``(vx, vy)`` (m/s) are taken relative to the bearing centre. The
line of centres points along the displacement, at the absolute angle ``attitude`` = atan2(y, x).
The film angle ``phi`` is measured from the point of maximum film thickness in the direction of
rotation, so that (paper, section 2.3)

    h = c (1 + eps cos phi),   eps = e / c,

and the minimum film lies at phi = pi, in the direction of the displacement.

Reynolds equation (paper eq. 12) for a journal whose centre moves: it depends on the motion only
through the effective squeeze velocity W = v - (omega / 2) z x r,

    (1/R^2) d/dphi (h^3 dp/dphi) + d/dz (h^3 dp/dz) = 12 mu (W_r cos phi + W_t sin phi),
    W_r = c deps/dt,   W_t = c eps (dphi_att/dt - omega / 2),

W_r, W_t being the components of W along and across the line of centres.

The film theories, each a module of films/ behind one interface (films/base.py) and named in the
registry of films/__init__.py; ``model`` chooses one:

* ``"short"`` (Ocvirk): the circumferential term is dropped,
  p = 6 mu (L^2/4 - z^2) (-(W_r cos phi + W_t sin phi)) / h^3.
* ``"finite"``: the whole equation at the bearing's L/D, solved by reynolds.py and read from the
  impedance tables of film_tables.py (force and p_max are |W| times tabulated functions of eps
  and the direction of W); regions ``"dynamic"`` (Gumbel: the periodic solution, negative
  pressure clipped) and ``"reynolds"`` (Swift-Stieber, film from the maximum-film line).
* ``"long"`` (Sommerfeld): the axial term is dropped; the periodic (full-Sommerfeld) solution,
  referenced to ambient pressure at the maximum film (phi = 0), is
  p = (12 mu R^2 / c^3) [W_r A_s - W_t (A_c + 3 eps A_1 / (2 + eps^2))],
  A_f(phi) = integral_0^phi f(phi') / (1 + eps cos phi')^3 dphi'.

Half-Sommerfeld conditions: the force is the integral of the pressure over the positive region.

* ``"fixed"``: the paper's choice, the converging half 0 <= phi <= pi from the maximum film.
* ``"dynamic"``: the arc where the pressure of wedge plus squeeze is actually positive, which
  is what clipping negative pressure means; it equals the fixed half for a steady load.

All short and long film integrals are closed-form (Sommerfeld substitution, films/sommerfeld.py),
so their forces are exact for both theories and regions.

Viscous friction torque on the journal, resisting its rotation (FilmTheory.friction, every
Reynolds theory's): the shear mu omega R / h + (h / 2R) dp/dphi of the journal surface integrated
over it. The Couette part is taken over the whole film, cavitated or not (as Raimondi & Boyd), and
the pressure part integrates by parts to e F_t / 2 with F_t the film force across the line of
centres:

    T = 2 pi mu omega R^3 L / (c sqrt(1 - eps^2)) + e F_t / 2.

Left out: the shear of the journal's translation (~|v| / (omega R) ~ 2e-3 of T here).

Contact model: a minimum film thinner than `contact_thickness` (the combined surface roughness,
below which the film cannot separate the surfaces) or eccentricity reaching 1 raises
`MetalContactError`; the model has no asperity-contact forces.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from . import films
from .errors import InputError, MetalContactError, ParameterError
from .films.base import ForceMatrix
from .films.sommerfeld import TWO_PI, film_integrals, integrals_from_zero   # noqa: F401 (this module's public names)

# the registry's theories, their regions, and {theory: its regions}: live views that follow
# films.register / films.unregister
BEARING_MODELS = films.THEORY_NAMES
FILM_REGIONS = films.REGION_NAMES
MODEL_REGIONS = films.THEORY_REGIONS
# forward-difference step of the film stiffness, as a fraction of the clearance: the force is
# smooth on that scale (e/c changes by 1e-6) and the difference keeps ~10 digits
STIFFNESS_STEP = 1e-6


@dataclass(frozen=True)
class FilmState:
    """Fluid-film result for one journal position and velocity.

    fx, fy : film force on the journal in the bearing frame (N).
    eccentricity : e / c (1).
    attitude : absolute angle of the line of centres, from X toward Y (rad).
    h_min : minimum film thickness (m), at the absolute angle ``angle_h_min`` (rad).
    p_max : maximum film pressure (Pa), at the absolute angle ``angle_p_max`` (rad).
    friction_torque : viscous torque of the film on the journal, against omega (N m).
    """

    fx: float
    fy: float
    eccentricity: float
    attitude: float
    h_min: float
    p_max: float
    angle_p_max: float
    angle_h_min: float
    friction_torque: float


def _rotate(force, cr, sr):
    """(fx, fy) of the polar force (F_r, F_t), rotated by the attitude (cos cr, sin sr)."""
    fr, ft = force
    return fr * cr - ft * sr, fr * sr + ft * cr


# The films are thin-film (Reynolds) solutions: a radial clearance far below the journal radius.
# Plain journal bearings have c / R ~ 1e-3 (Shigley: c / R of 0.0005 to 0.003); beyond 1e-2 the
# lubrication approximation (film thickness << radius of curvature) fails.
MAX_CLEARANCE_RATIO = 1e-2


def clearance_problems(clearance: float, radius: float, contact_thickness: float, key: str,
                       contact_key: str) -> list[str]:
    """Problems of a radial clearance (m, named `key`) against its journal radius (m) and the
    contact film (m, named `contact_key`): the Reynolds film needs c / R <= MAX_CLEARANCE_RATIO, and
    a journal centred in its bearing must not touch."""
    problems = []
    if clearance > MAX_CLEARANCE_RATIO * radius:
        problems.append(f"{key}: {clearance:.4g} m is {clearance / radius:.3g} times the journal radius "
                        f"{radius:.4g} m; the Reynolds film needs a clearance far below the radius "
                        f"(c / R <= {MAX_CLEARANCE_RATIO:g}; journal bearings have c / R ~ 0.001)")
    if clearance <= contact_thickness:
        problems.append(f"{key}: {clearance:.4g} m is not above {contact_key} {contact_thickness:.4g} m: "
                        "the journal would touch when centred")
    return problems


class JournalBearing:
    """A plain journal bearing whose film is computed by the film theory `model` names.

    Parameters
    ----------
    radius : journal radius R (m).
    length : bearing width L (m).
    clearance : radial clearance c (m).
    viscosity : dynamic viscosity of the oil mu (Pa.s).
    model : a theory of the films registry: ``"short"`` (Ocvirk), ``"long"`` (Sommerfeld) or
        ``"finite"`` (2-D Reynolds, L/D in [0.1, 2]), or one registered with films.register.
    region : cavitation condition, ``"dynamic"`` (default; half-Sommerfeld / Gumbel), ``"fixed"``
        (the paper's 0..pi; short and long) or ``"reynolds"`` (Swift-Stieber; finite).
    contact_thickness : minimum film thickness (m) below which the film counts as metal contact
        (at least the theory's least contact film, e.g. the finite tables' end).
    name : used in error messages.
    """

    def __init__(self, radius: float, length: float, clearance: float, viscosity: float,
                 model: str = "short", region: str = "dynamic", contact_thickness: float = 0.0,
                 name: str = "bearing") -> None:
        problems = []
        for key, value in (("radius", radius), ("length", length), ("clearance", clearance), ("viscosity", viscosity)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                problems.append(f"{name}.{key} must be a finite number > 0, got {value!r}")
        theory = films.find(model)
        if theory is None:
            problems.append(f"{name}.model must be one of {BEARING_MODELS}, got {model!r}")
        if region not in FILM_REGIONS:
            problems.append(f"{name}.region must be one of {FILM_REGIONS}, got {region!r}")
        elif theory is not None and region not in theory.regions:
            problems.append(f"{name}.region {region!r} does not apply to the {model} model "
                            f"(it has {theory.regions})")
        if not problems:
            problems += clearance_problems(clearance, radius, contact_thickness, f"{name}.clearance",
                                           f"{name}.contact_thickness")
        if theory is not None and not problems:
            problems += theory.check_geometry(length / (2.0 * radius), name)
        if problems:
            raise ParameterError(problems, source=name)
        self.theory: films.FilmTheory = theory
        self.radius = float(radius)
        self.length = float(length)
        self.clearance = float(clearance)
        self.viscosity = float(viscosity)
        self.model = model
        self.region = region
        self.contact_thickness = max(float(contact_thickness), theory.least_contact(self.clearance))
        self.name = name
        self.table: Any = theory.table_for(self.length_ratio, region)

    @property
    def length_ratio(self) -> float:
        """L / D."""
        return self.length / (2.0 * self.radius)

    # ------------------------------------------------------------------ geometry of the state
    def _polar(self, x, y, vx, vy, omega):
        """Eccentricity, attitude, unit vectors and the (W_r, W_t) components of W (m/s)."""
        for label, value in (("x", x), ("y", y), ("vx", vx), ("vy", vy), ("omega", omega)):
            if not math.isfinite(value):
                raise InputError(f"{self.name}: journal {label} is not finite ({value!r})")
        e = math.hypot(x, y)
        eps = e / self.clearance
        if eps >= 1.0:
            raise MetalContactError(eps, self.name)
        if self.clearance - e < self.contact_thickness:
            raise MetalContactError(eps, self.name, self.clearance - e, self.contact_thickness)
        att = math.atan2(y, x)
        cr, sr = math.cos(att), math.sin(att)
        wx = vx + 0.5 * omega * y
        wy = vy - 0.5 * omega * x
        return eps, att, cr, sr, wx * cr + wy * sr, -wx * sr + wy * cr

    # ------------------------------------------------------------------ forces
    def _force_matrix(self, eps: float, wr: float, wt: float) -> ForceMatrix:
        """2x2 matrix B = dF/dW, (B_rr, B_rt, B_tr, B_tt), on the region for this W (N s/m)."""
        return self.theory.force_matrix(self, eps, wr, wt)

    def _polar_force(self, eps, matrix, wr, wt):
        """(F_r, F_t) of the state from its force matrix (N)."""
        return self.theory.polar_force(self, eps, matrix, wr, wt)

    def force(self, x: float, y: float, vx: float, vy: float, omega: float) -> tuple[float, float]:
        """Film force on the journal (fx, fy) in N."""
        eps, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        return _rotate(self._polar_force(eps, self._force_matrix(eps, wr, wt), wr, wt), cr, sr)

    def loads(self, x: float, y: float, vx: float, vy: float, omega: float) -> tuple[float, float, float]:
        """Film force (fx, fy) in N and the friction torque on the journal (N m, against omega)."""
        eps, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        polar = self._polar_force(eps, self._force_matrix(eps, wr, wt), wr, wt)
        fx, fy = _rotate(polar, cr, sr)
        return fx, fy, self.theory.friction(self, eps, omega, polar[1])

    def jacobian(self, x: float, y: float, vx: float, vy: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """Stiffness K = -dF/dr and damping C = -dF/dv of the film (N/m, N s/m), 2x2 arrays.

        F = F(eps, W) with W = v - (omega/2) z x r, so dF/dv = B exactly (the region boundary carries
        zero pressure, or is fixed); dF/dr by forward differences of F, a coordinate stepped back
        toward the centre where the forward step would reach the contact film (a chord tangent
        for the integrator: its accuracy sets the convergence rate, not the result).
        """
        eps, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        matrix = self._force_matrix(eps, wr, wt)
        brr, brt, btr, btt = matrix
        # damping = -R B R^T with R the rotation by the attitude
        b00 = cr * cr * brr - cr * sr * (brt + btr) + sr * sr * btt
        b01 = cr * sr * (brr - btt) + cr * cr * brt - sr * sr * btr
        b10 = cr * sr * (brr - btt) + cr * cr * btr - sr * sr * brt
        b11 = sr * sr * brr + cr * sr * (brt + btr) + cr * cr * btt
        damping = np.array([[-b00, -b01], [-b10, -b11]])
        f0 = _rotate(self._polar_force(eps, matrix, wr, wt), cr, sr)
        stiffness = np.empty((2, 2))
        forward = STIFFNESS_STEP * self.clearance
        for j, r in enumerate((x, y)):
            dx, dy = (forward, 0.0) if j == 0 else (0.0, forward)
            outward_into_contact = r > 0.0 and self.clearance - math.hypot(x + dx, y + dy) <= self.contact_thickness
            step = -forward if outward_into_contact else forward
            fp = self.force(x + (step if j == 0 else 0.0), y + (step if j == 1 else 0.0), vx, vy, omega)
            stiffness[0, j] = -(fp[0] - f0[0]) / step
            stiffness[1, j] = -(fp[1] - f0[1]) / step
        return stiffness, damping

    # ------------------------------------------------------------------ pressure and film results
    def extremes(self, x: float, y: float, vx: float, vy: float, omega: float) -> tuple[float, float]:
        """Minimum film thickness (m) and maximum film pressure (Pa) only."""
        eps, _, _, _, wr, wt = self._polar(x, y, vx, vy, omega)
        return self.clearance * (1.0 - eps), self.theory.p_max(self, eps, wr, wt)[0]

    def film(self, x: float, y: float, vx: float, vy: float, omega: float) -> FilmState:
        """Forces, eccentricity, attitude, minimum film and maximum pressure: a `FilmState`."""
        eps, att, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        polar = self._polar_force(eps, self._force_matrix(eps, wr, wt), wr, wt)
        fx, fy = _rotate(polar, cr, sr)
        p_max, phi_p = self.theory.p_max(self, eps, wr, wt)
        return FilmState(
            fx=fx,
            fy=fy,
            eccentricity=eps,
            attitude=att,
            h_min=self.clearance * (1.0 - eps),
            p_max=p_max,
            angle_p_max=(att + math.pi + phi_p) % TWO_PI,
            angle_h_min=att % TWO_PI,
            friction_torque=self.theory.friction(self, eps, omega, polar[1]),
        )

    def pressure(self, x: float, y: float, vx: float, vy: float, omega: float,
                 n_circ: int = 181, n_axial: int = 21) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pressure field on a grid for plots.

        Returns (angle, z, p): absolute angles (rad, from X toward Y, shape n_circ), axial
        positions (m, shape n_axial) and the pressure (Pa, shape n_axial x n_circ).
        """
        eps, att, _, _, wr, wt = self._polar(x, y, vx, vy, omega)
        phi, z, p = self.theory.pressure(self, eps, wr, wt, n_circ, n_axial)
        return (att + math.pi + phi) % TWO_PI, z, p

    # ------------------------------------------------------------------ static equilibrium
    def static_load(self, eps: float, omega: float) -> float:
        """Magnitude of the steady film force (N) at eccentricity eps and speed omega (rad/s)."""
        x = eps * self.clearance
        fx, fy = self.force(x, 0.0, 0.0, 0.0, omega)
        return math.hypot(fx, fy)

    def equilibrium(self, load_x: float, load_y: float, omega: float) -> tuple[float, float]:
        """Static journal position (x, y) in m where the film carries the load (load_x, load_y) in N."""
        load = math.hypot(load_x, load_y)
        if not (math.isfinite(load) and math.isfinite(omega)):
            raise InputError(f"{self.name}: load and speed must be finite")
        if load == 0.0:
            return 0.0, 0.0
        if omega <= 0.0:
            raise InputError(f"{self.name}: a steady load needs omega > 0 (got {omega!r} rad/s)")
        lo, hi = 0.0, 1.0 - max(self.contact_thickness / self.clearance, 1e-12) * (1.0 + 1e-9)
        if self.static_load(hi, omega) < load:  # not carried before contact
            raise MetalContactError(hi, self.name, self.clearance * (1.0 - hi), self.contact_thickness)
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if self.static_load(mid, omega) < load:
                lo = mid
            else:
                hi = mid
            if hi - lo < 1e-15:
                break
        eps = 0.5 * (lo + hi)
        fx, fy = self.force(eps * self.clearance, 0.0, 0.0, 0.0, omega)
        # the film force must point against the load: rotate the displacement accordingly
        turn = math.atan2(-load_y, -load_x) - math.atan2(fy, fx)
        return eps * self.clearance * math.cos(turn), eps * self.clearance * math.sin(turn)
