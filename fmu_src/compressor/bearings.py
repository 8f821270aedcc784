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

Thin films and contact: the Reynolds film is evaluated no closer to the wall than its theory's
``eccentricity_limit`` (0.995: h_min = 0.5 % of c, where the finite tables end and the closed forms
are still finite): beyond it the film keeps the force matrix of that eccentricity, while the
squeeze velocity is the journal's. The asperity contact of the rough surfaces (asperity.py,
Greenwood-Tripp) carries the load where the film cannot: it sets in at h_min = 6 sigma and grows
steeply (the stiffness is ~1e9 N/m at h = 0 in table1), so the film's limit is reached only under
the asperities' load. The contact force is radial, toward the journal centre; its friction acts
against the rotation beside the film's. ``h_min`` is the separation of the surfaces' mean planes
and may turn negative under heavy contact. A bearing without a contact model (``contact=None``:
smooth surfaces) stops at eccentricity 1 with MetalContactError; with one, only seizure stops it.
"""
from __future__ import annotations

from collections.abc import Mapping
import math
from typing import Any

import numpy as np

from . import films
from . import asperity
from .asperity import T_HIGH, AsperityContact, ContactState
from .declarations import BEARINGS, FilmValues
from .errors import InputError, MetalContactError, ParameterError, SeizureError
from .films.base import ForceMatrix
from .films.sommerfeld import TWO_PI, film_integrals, integrals_from_zero   # noqa: F401 (this module's public names)
from .parameters import register_check, register_choices

# the registry's theories, their regions, and {theory: its regions}: live views that follow
# films.register / films.unregister
BEARING_MODELS = films.THEORY_NAMES
FILM_REGIONS = films.REGION_NAMES
MODEL_REGIONS = films.THEORY_REGIONS
def _rotate(force, cr, sr):
    """(fx, fy) of the polar force (F_r, F_t), rotated by the attitude (cos cr, sin sr)."""
    fr, ft = force
    return fr * cr - ft * sr, fr * sr + ft * cr


# The films are thin-film (Reynolds) solutions: a radial clearance far below the journal radius.
# Plain journal bearings have c / R ~ 1e-3 (Shigley: c / R of 0.0005 to 0.003); beyond 1e-2 the
# lubrication approximation (film thickness << radius of curvature) fails.
MAX_CLEARANCE_RATIO = 1e-2


def film_choice_problems(model: Any, region: Any, model_key: str, region_key: str) -> list[str]:
    """Problems of a film theory's name and its cavitation region (named `model_key`, `region_key`)
    against the films registry: a registered theory, and a region it has."""
    theory = films.find(model)
    if theory is None:
        return [f"{model_key}: must be one of {list(BEARING_MODELS)}, got {model!r}"]
    if region not in FILM_REGIONS:
        return [f"{region_key}: must be one of {list(FILM_REGIONS)}, got {region!r}"]
    if region not in theory.regions:
        return [f"{region_key}: {region!r} does not apply to the {model} model (it has {list(theory.regions)})"]
    return []


def geometry_problems(radius: float, length: float, clearance: float, roughness: float, theory: films.FilmTheory,
                      keys: Mapping[str, str]) -> list[str]:
    """Problems of a bearing's geometry (m), each named by `keys` ("clearance", "roughness",
    "length": the name to give): the Reynolds film needs c / R <= MAX_CLEARANCE_RATIO, a journal
    centred in its bearing must be clear of its asperities (c above asperity.T_HIGH sigma, the
    combined roughness; 0: smooth), and the theory's L/D range (FilmTheory.check_geometry)."""
    problems = []
    if clearance > MAX_CLEARANCE_RATIO * radius:
        problems.append(f"{keys['clearance']}: {clearance:.4g} m is {clearance / radius:.3g} times the journal radius "
                        f"{radius:.4g} m; the Reynolds film needs a clearance far below the radius "
                        f"(c / R <= {MAX_CLEARANCE_RATIO:g}; journal bearings have c / R ~ 0.001)")
    if clearance <= T_HIGH * roughness:
        problems.append(f"{keys['clearance']}: {clearance:.4g} m is not above {T_HIGH:g} times {keys['roughness']} "
                        f"{roughness:.4g} m: the journal would ride on its asperities when centred")
    return problems + theory.check_geometry(length / (2.0 * radius), keys["length"])


register_choices("bearings.model", lambda: BEARING_MODELS)
register_choices("bearings.region", lambda: FILM_REGIONS)


@register_check
def _parameter_problems(v: Mapping[str, Any]) -> list[str]:
    """A parameter set's bearings: the film theory and its region, and each bearing's geometry."""
    problems = film_choice_problems(v["bearings.model"], v["bearings.region"], "bearings.model", "bearings.region")
    if problems:
        return problems
    theory = films.get(v["bearings.model"])
    for side in BEARINGS:
        radius = v[f"bearings.{side}_radius"]
        if 2.0 * radius < v["shaft.diameter"] * 0.5:
            problems.append(f"bearings.{side}_radius is implausibly small for the shaft diameter")
        problems += geometry_problems(radius, v[f"bearings.{side}_length"], v[f"bearings.{side}_clearance"],
                                      v[f"bearings.{side}_surface_roughness"], theory,
                                      {"clearance": f"bearings.{side}_clearance",
                                       "roughness": f"bearings.{side}_surface_roughness",
                                       "length": f"bearings.{side}_length (with {side}_radius)"})
    return problems


def _bisect(below, lo, hi):
    """(lo, hi) adjacent floats with below(lo) true and below(hi) false, from such a bracket: the
    answer does not depend on the bracket."""
    while True:
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:
            return lo, hi
        if below(mid):
            lo = mid
        else:
            hi = mid


class JournalBearing:
    """A plain journal bearing whose film is computed by the film theory `model` names, with the
    asperity contact `contact` of its rough surfaces.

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
    contact : the `AsperityContact` of the surfaces, or None for smooth surfaces (no contact model:
        eccentricity 1 is metal contact).
    name : used in error messages.
    """

    # forward-difference step of the film stiffness, as a fraction of the clearance: the force is
    # smooth on that scale (e/c changes by 1e-6) and the difference keeps ~10 digits
    STIFFNESS_STEP = 1e-6

    def __init__(self, radius: float, length: float, clearance: float, viscosity: float,
                 model: str = "short", region: str = "dynamic", contact: AsperityContact | None = None,
                 name: str = "bearing") -> None:
        problems = [f"{name}.{key} must be a finite number > 0, got {value!r}" for key, value in (
            ("radius", radius), ("length", length), ("clearance", clearance), ("viscosity", viscosity))
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0)]
        problems += film_choice_problems(model, region, f"{name}.model", f"{name}.region")
        if not problems:
            theory = films.get(model)
            problems += geometry_problems(radius, length, clearance, contact.surface_roughness if contact else 0.0,
                                          theory, {"clearance": f"{name}.clearance", "roughness": f"{name}.surface_roughness",
                                                   "length": name})
        if problems:
            raise ParameterError(problems, source=name)
        self.theory: films.FilmTheory = theory
        self.radius = float(radius)
        self.length = float(length)
        self.clearance = float(clearance)
        self.viscosity = float(viscosity)
        self.model = model
        self.region = region
        self.contact = contact
        self.eccentricity_limit = theory.eccentricity_limit
        self.name = name
        self.table: Any = theory.table_for(self.length_ratio, region)

    @property
    def length_ratio(self) -> float:
        """L / D."""
        return self.length / (2.0 * self.radius)

    @property
    def region_code(self) -> int:
        """The kernel's code of its cavitation region (films.REGION_CODES)."""
        return films.REGION_CODES[self.region]

    # ------------------------------------------------------------------ geometry of the state
    def _polar(self, x, y, vx, vy, omega):
        """Eccentricity (the journal's and the film's, at most eccentricity_limit), attitude, unit
        vectors and the (W_r, W_t) components of W (m/s)."""
        for label, value in (("x", x), ("y", y), ("vx", vx), ("vy", vy), ("omega", omega)):
            if not math.isfinite(value):
                raise InputError(f"{self.name}: journal {label} is not finite ({value!r})")
        e = math.sqrt(x * x + y * y)   # as the kernel's (no overflow at these scales)
        eps = e / self.clearance
        if eps >= 1.0 and self.contact is None:
            raise MetalContactError(f"{self.name}: eccentricity ratio {eps:.6g} >= 1 with smooth surfaces "
                                    "(no asperity contact model): the film has vanished")
        att = math.atan2(y, x)
        cr, sr = (x / e, y / e) if e > 0.0 else (1.0, 0.0)
        wx = vx + 0.5 * omega * y
        wy = vy - 0.5 * omega * x
        return eps, min(eps, self.eccentricity_limit), att, cr, sr, wx * cr + wy * sr, -wx * sr + wy * cr

    def on_asperities(self, x: float, y: float) -> bool:
        """Whether the asperities touch at the journal position (x, y) (m): h_min < T_HIGH sigma."""
        return self.contact is not None and self.clearance - math.hypot(x, y) < T_HIGH * self.contact.surface_roughness

    def contact_state(self, eps: float) -> ContactState:
        """The asperity contact at eccentricity ratio eps (none without a contact model)."""
        if self.contact is None:
            return ContactState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, math.inf)
        return self.contact.state(eps)

    # ------------------------------------------------------------------ forces
    def _force_matrix(self, eps: float, wr: float, wt: float) -> ForceMatrix:
        """2x2 matrix B = dF/dW, (B_rr, B_rt, B_tr, B_tt), on the region for this W (N s/m)."""
        return self.theory.force_matrix(self, eps, wr, wt)

    def _polar_force(self, eps, matrix, wr, wt):
        """(F_r, F_t) of the film from its force matrix (N)."""
        return self.theory.polar_force(self, eps, matrix, wr, wt)

    def _film_force(self, x, y, vx, vy, omega):
        """Film force (fx, fy) alone (N)."""
        _, eps_f, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        return _rotate(self._polar_force(eps_f, self._force_matrix(eps_f, wr, wt), wr, wt), cr, sr)

    def _friction(self, eps_f, omega, film_ft, contact):
        """(film + asperity, asperity) friction torque on the journal (N m, against omega)."""
        asperity = self.contact.friction(contact, omega)[0] if contact.normal or contact.area else 0.0
        return self.theory.friction(self, eps_f, omega, film_ft) + asperity, asperity

    def force(self, x: float, y: float, vx: float, vy: float, omega: float) -> tuple[float, float]:
        """Film + asperity contact force on the journal (fx, fy) in N."""
        eps, eps_f, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        fr, ft = self._polar_force(eps_f, self._force_matrix(eps_f, wr, wt), wr, wt)
        return _rotate((fr - self.contact_state(eps).force, ft), cr, sr)

    def loads(self, x: float, y: float, vx: float, vy: float, omega: float) -> tuple[float, float, float]:
        """Film + contact force (fx, fy) in N and the friction torque on the journal (N m, against omega)."""
        eps, eps_f, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        fr, ft = self._polar_force(eps_f, self._force_matrix(eps_f, wr, wt), wr, wt)
        contact = self.contact_state(eps)
        fx, fy = _rotate((fr - contact.force, ft), cr, sr)
        return fx, fy, self._friction(eps_f, omega, ft, contact)[0]

    def jacobian(self, x: float, y: float, vx: float, vy: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """Stiffness K = -dF/dr and damping C = -dF/dv of film and contact (N/m, N s/m), 2x2 arrays.

        Film: F = R(att) F_p(eps, W_p), W_p = R^T W, W = v - (omega/2) z x r, with dF_p/dW_p = B
        exactly (the region's ends carry zero pressure, or are fixed), so C = -R B R^T. K in
        closed form where the theory gives dB/deps (`FilmTheory.force_matrix_slope`):
        dF/datt = R (J F_p - B J W_p) (J the quarter turn), dF/deps = R (dB/deps) W_p, and W's own
        dependence on r, -(omega/2) z x r; else, and at the centre (att undefined), by forward
        differences of F. Contact: the radial force -W(e) e_r, K = W' e_r e_r^T + (W / e) e_t e_t^T
        with W' = dW/de exact.
        """
        eps, eps_f, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        matrix = self._force_matrix(eps_f, wr, wt)
        brr, brt, btr, btt = matrix
        # G = R B R^T with R the rotation by the attitude: dF/dv, the damping's negative
        g00 = cr * cr * brr - cr * sr * (brt + btr) + sr * sr * btt
        g01 = cr * sr * (brr - btt) + cr * cr * brt - sr * sr * btr
        g10 = cr * sr * (brr - btt) + cr * cr * btr - sr * sr * brt
        g11 = sr * sr * brr + cr * sr * (brt + btr) + cr * cr * btt
        damping = np.array([[-g00, -g01], [-g10, -g11]])
        fr, ft = self._polar_force(eps_f, matrix, wr, wt)
        slope = self.theory.force_matrix_slope(self, eps_f, wr, wt) if eps > 0.0 else None
        if slope is None:
            stiffness = self._film_stiffness_numerical(x, y, vx, vy, omega, _rotate((fr, ft), cr, sr))
        else:
            turn = _rotate((-ft + brr * wt - brt * wr, fr + btr * wt - btt * wr), cr, sr)
            srr, srt, str_, stt = slope if eps_f == eps else (0.0, 0.0, 0.0, 0.0)
            radial = _rotate((srr * wr + srt * wt, str_ * wr + stt * wt), cr, sr)
            r, half = eps * self.clearance, 0.5 * omega
            stiffness = -np.array([
                [-turn[0] * sr / r + radial[0] * cr / self.clearance - half * g01,
                 turn[0] * cr / r + radial[0] * sr / self.clearance + half * g00],
                [-turn[1] * sr / r + radial[1] * cr / self.clearance - half * g11,
                 turn[1] * cr / r + radial[1] * sr / self.clearance + half * g10]])
        contact = self.contact_state(eps)
        if contact.force:
            radial, tangential = contact.stiffness, contact.force / (eps * self.clearance)
            stiffness[0, 0] += radial * cr * cr + tangential * sr * sr
            stiffness[0, 1] += (radial - tangential) * cr * sr
            stiffness[1, 0] += (radial - tangential) * cr * sr
            stiffness[1, 1] += radial * sr * sr + tangential * cr * cr
        return stiffness, damping

    def _film_stiffness_numerical(self, x, y, vx, vy, omega, f0):
        """-dF/dr of the film alone by forward differences from its force f0 at (x, y) (N/m)."""
        stiffness = np.empty((2, 2))
        step = self.STIFFNESS_STEP * self.clearance
        for j in range(2):
            fp = self._film_force(x + (step if j == 0 else 0.0), y + (step if j == 1 else 0.0), vx, vy, omega)
            stiffness[0, j] = -(fp[0] - f0[0]) / step
            stiffness[1, j] = -(fp[1] - f0[1]) / step
        return stiffness

    def friction_slopes(self, x: float, y: float, omega: float) -> tuple[float, float, float]:
        """Slopes of the asperity friction torque in omega (N m s) and in the journal position x, y
        (N m / m) at (x, y) (m): what the contact adds to the torque balance's tangent (without the
        position slopes the corrector cycles on a slowly turning crank). Left out: the film's
        friction slopes (~2e-4 of the motor's)."""
        r = math.hypot(x, y)
        contact = self.contact_state(r / self.clearance)
        if not (contact.normal or contact.area):
            return 0.0, 0.0, 0.0
        _, d_omega, d_e = self.contact.friction(contact, omega)
        return d_omega, d_e * x / r, d_e * y / r

    def contact_figures(self, x: float, y: float, omega: float) -> tuple[float, float, float, float]:
        """Asperity contact force (N), nominal contact pressure at the minimum film (Pa), film
        parameter h_min / sigma and asperity friction torque (N m) at the journal position (x, y) (m)."""
        contact = self.contact_state(math.hypot(x, y) / self.clearance)
        torque = self.contact.friction(contact, omega)[0] if contact.normal or contact.area else 0.0
        return contact.force, contact.pressure_max, contact.film_parameter, torque

    # ------------------------------------------------------------------ pressure and film results
    def extremes(self, x: float, y: float, vx: float, vy: float, omega: float) -> tuple[float, float]:
        """Minimum film thickness (m) and maximum film pressure (Pa) only."""
        eps, eps_f, _, _, _, wr, wt = self._polar(x, y, vx, vy, omega)
        return self.clearance * (1.0 - eps), self.theory.p_max(self, eps_f, wr, wt)[0]

    def film(self, x: float, y: float, vx: float, vy: float, omega: float) -> FilmValues:
        """Forces, eccentricity, minimum film, maximum pressure, friction and contact: `FilmValues`."""
        eps, eps_f, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        fr, ft = self._polar_force(eps_f, self._force_matrix(eps_f, wr, wt), wr, wt)
        contact = self.contact_state(eps)
        fx, fy = _rotate((fr - contact.force, ft), cr, sr)
        friction, asperity = self._friction(eps_f, omega, ft, contact)
        return FilmValues(fx, fy, eps, self.clearance * (1.0 - eps), self.theory.p_max(self, eps_f, wr, wt)[0], friction,
                          contact.force, contact.pressure_max, contact.film_parameter, asperity)

    def angles(self, x: float, y: float, vx: float, vy: float, omega: float) -> tuple[float, float, float]:
        """Absolute angles (rad, from X toward Y, in [0, 2 pi)) of the line of centres (the attitude),
        of the minimum film (on it) and of the maximum film pressure."""
        _, eps_f, att, _, _, wr, wt = self._polar(x, y, vx, vy, omega)
        phi_p = self.theory.p_max(self, eps_f, wr, wt)[1]
        return att, att % TWO_PI, (att + math.pi + phi_p) % TWO_PI

    def pressure(self, x: float, y: float, vx: float, vy: float, omega: float,
                 n_circ: int = 181, n_axial: int = 21) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Film pressure field on a grid for plots.

        Returns (angle, z, p): absolute angles (rad, from X toward Y, shape n_circ), axial
        positions (m, shape n_axial) and the pressure (Pa, shape n_axial x n_circ).
        """
        _, eps_f, att, _, _, wr, wt = self._polar(x, y, vx, vy, omega)
        phi, z, p = self.theory.pressure(self, eps_f, wr, wt, n_circ, n_axial)
        return (att + math.pi + phi) % TWO_PI, z, p

    # ------------------------------------------------------------------ static equilibrium
    def static_load(self, eps: float, omega: float) -> float:
        """Magnitude of the steady film + contact force (N) at eccentricity eps and speed omega (rad/s)."""
        x = eps * self.clearance
        fx, fy = self.force(x, 0.0, 0.0, 0.0, omega)
        return math.hypot(fx, fy)

    def equilibrium(self, load_x: float, load_y: float, omega: float) -> tuple[float, float]:
        """Static journal position (x, y) in m where film and asperities carry the load (load_x,
        load_y) in N at the speed omega >= 0 (rad/s); at rest the asperities alone."""
        load = math.hypot(load_x, load_y)
        if not (math.isfinite(load) and math.isfinite(omega)):
            raise InputError(f"{self.name}: load and speed must be finite")
        if load == 0.0:
            return 0.0, 0.0
        if omega < 0.0:
            raise InputError(f"{self.name}: a steady load needs omega >= 0 (got {omega!r} rad/s)")
        if self.contact is None:
            if omega == 0.0:
                raise InputError(f"{self.name}: smooth surfaces carry no load at rest (no asperity contact model)")
            hi = 1.0 - 1e-9
        else:   # up to seizure
            lo, hi = 0.0, 1.0 - asperity.T_LOW * self.contact.surface_roughness / self.clearance
            hi = _bisect(lambda eps: not self.contact.seizes(eps), lo, hi)[0]
        if self.static_load(hi, omega) < load:   # not carried before seizure
            if self.contact is None:
                raise MetalContactError(f"{self.name}: the film cannot carry {load:.4g} N at {omega:.4g} rad/s "
                                        "before eccentricity 1 (smooth surfaces)")
            raise SeizureError(self.name, self.clearance * (1.0 - hi) / self.contact.surface_roughness,
                               self.contact.state(hi).pressure_max, self.contact.seizure_pressure)
        eps = _bisect(lambda eps: self.static_load(eps, omega) < load, 0.0, hi)[1]
        fx, fy = self.force(eps * self.clearance, 0.0, 0.0, 0.0, omega)
        # the force must point against the load: rotate the displacement accordingly
        turn = math.atan2(-load_y, -load_x) - math.atan2(fy, fx)
        return eps * self.clearance * math.cos(turn), eps * self.clearance * math.sin(turn)
