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

All short and long film integrals are closed-form (Sommerfeld substitution), so their forces are
exact for both theories and regions.

Viscous friction torque on the journal, resisting its rotation (every model): the shear
mu omega R / h + (h / 2R) dp/dphi of the journal surface integrated over it. The Couette part is
taken over the whole film, cavitated or not (as Raimondi & Boyd), and the pressure part
integrates by parts to e F_t / 2 with F_t the film force across the line of centres:

    T = 2 pi mu omega R^3 L / (c sqrt(1 - eps^2)) + e F_t / 2.

Left out: the shear of the journal's translation (~|v| / (omega R) ~ 2e-3 of T here).

Contact model: a minimum film thinner than `contact_thickness` (the combined surface roughness,
below which the film cannot separate the surfaces) or eccentricity reaching 1 raises
`MetalContactError`; the model has no asperity-contact forces.
"""
from dataclasses import dataclass
import math

import numpy as np

from . import film_tables, reynolds
from .errors import InputError, MetalContactError, ParameterError

BEARING_MODELS = ("short", "long", "finite")
# forward-difference step of the film stiffness, as a fraction of the clearance: the force is
# smooth on that scale (e/c changes by 1e-6) and the difference keeps ~10 digits
STIFFNESS_STEP = 1e-6
FILM_REGIONS = ("dynamic", "fixed", "reynolds")
# cavitation conditions each model has
MODEL_REGIONS = {"short": ("dynamic", "fixed"), "long": ("dynamic", "fixed"), "finite": reynolds.REGIONS}
TWO_PI = 2.0 * math.pi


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


def _sommerfeld_angle(eps, phi):
    """Continuous Sommerfeld variable gamma(phi): tan(gamma/2) = sqrt((1-eps)/(1+eps)) tan(phi/2)."""
    k = math.sqrt((1.0 - eps) / (1.0 + eps))
    half = 0.5 * phi
    return 2.0 * (math.atan2(k * math.sin(half), math.cos(half)) + TWO_PI * round(half / TWO_PI))


def _antiderivatives(eps, phi):
    """Antiderivatives at phi of f(phi) / (1 + eps cos phi)^3 for f = 1, cos, cos^2, sin, sin cos.

    Cosine terms use the Sommerfeld substitution, sine terms u = cos phi; none divides by eps,
    so they hold down to eps = 0.
    """
    s2 = 1.0 - eps * eps
    s = math.sqrt(s2)
    c, sn = math.cos(phi), math.sin(phi)
    d = 1.0 + eps * c
    g = _sommerfeld_angle(eps, phi)
    sg, cg = s * sn / d, (eps + c) / d
    s2g = 2.0 * sg * cg
    inv_s5 = 1.0 / (s2 * s2 * s)
    one = inv_s5 * (g - 2.0 * eps * sg + eps * eps * (0.5 * g + 0.25 * s2g))
    cos1 = inv_s5 * ((1.0 + eps * eps) * sg - eps * (0.5 * g + 0.25 * s2g) - eps * g)
    cos2 = inv_s5 * (0.5 * g + 0.25 * s2g - 2.0 * eps * sg + eps * eps * g)
    sin1 = -(c + 0.5 * eps * c * c) / (d * d)
    sincos = -(c * c) / (2.0 * d * d)
    return one, cos1, cos2, sin1, sincos


def integrals_from_zero(eps, phi):
    """film_integrals(eps, 0, phi) with the antiderivatives at 0 in closed form (one evaluation less)."""
    one, cos1, cos2, sin1, sincos = _antiderivatives(eps, phi)
    d0 = (1.0 + eps) ** 2
    sin1 += (1.0 + 0.5 * eps) / d0
    sincos += 0.5 / d0
    return one, cos1, cos2, sin1, sincos, one - cos2


def film_integrals(eps, a, b):
    """Integrals over a <= phi <= b of f / (1 + eps cos phi)^3, f in (1, cos, cos^2, sin, sin cos, sin^2)."""
    fa = _antiderivatives(eps, a)
    fb = _antiderivatives(eps, b)
    one, cos1, cos2, sin1, sincos = (vb - va for va, vb in zip(fa, fb))
    return one, cos1, cos2, sin1, sincos, one - cos2


def _force_xy(matrix, wr, wt, cr, sr):
    """(fx, fy) from (F_r, F_t) = B (W_r, W_t), rotated by the attitude (cos cr, sin sr)."""
    brr, brt, btr, btt = matrix
    fr = brr * wr + brt * wt
    ft = btr * wr + btt * wt
    return fr * cr - ft * sr, fr * sr + ft * cr


class JournalBearing:
    """A plain journal bearing with an analytical Reynolds solution.

    Parameters
    ----------
    radius : journal radius R (m).
    length : bearing width L (m).
    clearance : radial clearance c (m).
    viscosity : dynamic viscosity of the oil mu (Pa.s).
    model : ``"short"`` (Ocvirk), ``"long"`` (Sommerfeld) or ``"finite"`` (2-D Reynolds, L/D in [0.1, 2]).
    region : cavitation condition, ``"dynamic"`` (default; half-Sommerfeld / Gumbel), ``"fixed"``
        (the paper's 0..pi; short and long) or ``"reynolds"`` (Swift-Stieber; finite).
    contact_thickness : minimum film thickness (m) below which the film counts as metal contact.
    name : used in error messages.
    """

    def __init__(self, radius, length, clearance, viscosity, model="short", region="dynamic",
                 contact_thickness=0.0, name="bearing"):
        problems = []
        for key, value in (("radius", radius), ("length", length), ("clearance", clearance), ("viscosity", viscosity)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                problems.append(f"{name}.{key} must be a finite number > 0, got {value!r}")
        if model not in BEARING_MODELS:
            problems.append(f"{name}.model must be one of {BEARING_MODELS}, got {model!r}")
        if region not in FILM_REGIONS:
            problems.append(f"{name}.region must be one of {FILM_REGIONS}, got {region!r}")
        elif model in MODEL_REGIONS and region not in MODEL_REGIONS[model]:
            problems.append(f"{name}.region {region!r} does not apply to the {model} model "
                            f"(it has {MODEL_REGIONS[model]})")
        if model == "finite" and not problems:
            problems += film_tables.check_ratio(length / (2.0 * radius), name)
        if problems:
            raise ParameterError(problems, source=name)
        self.radius = float(radius)
        self.length = float(length)
        self.clearance = float(clearance)
        self.viscosity = float(viscosity)
        self.model = model
        self.region = region
        self.contact_thickness = float(contact_thickness)
        if model == "finite":   # its tables end at EPS_MAX: contact comes no later (a parameter file
            # asking for less is refused, film_tables.check_contact)
            self.contact_thickness = max(self.contact_thickness, film_tables.least_contact(self.clearance))
        self.name = name
        self.table = film_tables.table_for(self.length_ratio, region) if model == "finite" else None

    @property
    def length_ratio(self):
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

    # ------------------------------------------------------------------ long-bearing pressure
    def _long_constant(self):
        return 12.0 * self.viscosity * self.radius ** 2 / self.clearance ** 3

    def _long_pressure(self, eps, wr, wt, phi):
        """Full-Sommerfeld long-bearing pressure at film angle phi (Pa), p(0) = 0."""
        one, cos1, _, sin1, _, _ = integrals_from_zero(eps, phi)
        kappa = 3.0 * eps / (2.0 + eps * eps)
        return self._long_constant() * (wr * sin1 - wt * (cos1 + kappa * one))

    def _long_extrema(self, eps, wr, wt):
        """Film angles in [0, 2 pi) where dp/dphi = 0 for the long bearing (0 or 2 of them)."""
        kappa = 3.0 * eps / (2.0 + eps * eps)
        # dp/dphi ~ W_r sin phi - W_t cos phi - kappa W_t = amp sin(phi - delta) - kappa W_t
        amp = math.hypot(wr, wt)
        if amp == 0.0 or abs(kappa * wt) >= amp:
            return []
        delta = math.atan2(wt, wr)
        base = math.asin(kappa * wt / amp)
        return [(delta + base) % TWO_PI, (delta + math.pi - base) % TWO_PI]

    # ------------------------------------------------------------------ region of positive pressure
    def _region(self, eps, wr, wt):
        """Film-angle interval (a, b) over which the pressure is integrated."""
        if self.region == "fixed":
            return 0.0, math.pi
        if self.model == "short":
            # p ~ -(W_r cos phi + W_t sin phi) > 0 on a half circle centred opposite to W.
            a = math.atan2(wt, wr) + 0.5 * math.pi
            return a, a + math.pi
        return self._long_positive_arc(eps, wr, wt)

    def _long_positive_arc(self, eps, wr, wt):
        """Arc where the long-bearing full-Sommerfeld pressure is positive; p(0) = 0 bounds it."""
        ext = sorted(self._long_extrema(eps, wr, wt))
        if len(ext) < 2:
            # p is monotone-free: no second zero; p >= 0 or p <= 0 everywhere.
            if self._long_pressure(eps, wr, wt, math.pi) > 0.0:
                return 0.0, TWO_PI
            return 0.0, 0.0
        lo, hi = ext
        # The arc (lo, hi) does not contain 0; p is monotone there and its zero is the second root.
        p_lo = self._long_pressure(eps, wr, wt, lo)
        p_hi = self._long_pressure(eps, wr, wt, hi)
        if p_lo * p_hi > 0.0:
            return (0.0, TWO_PI) if p_lo > 0.0 else (0.0, 0.0)
        root = self._bisect_long_zero(eps, wr, wt, lo, hi, p_lo, p_hi)
        if p_lo > 0.0:  # positive from 0 up to the root
            return 0.0, root
        return root, TWO_PI

    def _bisect_long_zero(self, eps, wr, wt, lo, hi, p_lo, p_hi):
        """Zero of the monotone long-bearing pressure on (lo, hi), p(lo) = p_lo and p(hi) = p_hi of
        opposite signs, by Newton's method safeguarded by bisection. It stops where the pressure is
        below 1e-14 of its extremes: near a double root (the zero close to an extremum) Newton is only
        linear, and the film force no longer depends on where exactly the vanishing pressure ends."""
        kconst = self._long_constant()
        kappa = 3.0 * eps / (2.0 + eps * eps)
        negligible = 1e-14 * max(abs(p_lo), abs(p_hi))
        a, b, fa = lo, hi, p_lo
        x = 0.5 * (a + b)
        for _ in range(60):
            fx = self._long_pressure(eps, wr, wt, x)
            if abs(fx) <= negligible:
                return x
            if (fx > 0.0) == (fa > 0.0):
                a, fa = x, fx
            else:
                b = x
            # Newton step from x with dp/dphi known in closed form, kept inside (a, b)
            d = 1.0 + eps * math.cos(x)
            dp = kconst * (wr * math.sin(x) - wt * math.cos(x) - kappa * wt) / d ** 3
            nx = x - fx / dp if dp != 0.0 else 0.5 * (a + b)
            if not (a < nx < b):
                nx = 0.5 * (a + b)
            if abs(nx - x) < 1e-13:
                return nx
            x = nx
        return x

    # ------------------------------------------------------------------ forces
    def _finite_force_matrix(self, eps, wr, wt):
        """B = dF/dW of the tabulated finite film: F = |W| f(eps, alpha) with alpha the direction of
        W, so dF/dW_r = f cos alpha - f' sin alpha, dF/dW_t = f sin alpha + f' cos alpha (f' = df/dalpha)
        and B W = F exactly (homogeneity of degree 1)."""
        alpha = math.atan2(wt, wr)
        value, slope = film_tables.evaluate(self.table, eps, alpha)
        k = 12.0 * self.viscosity * self.radius ** 4 / self.clearance ** 3
        ca, sa = math.cos(alpha), math.sin(alpha)
        fr, ft, dfr, dft = k * value[0], k * value[1], k * slope[0], k * slope[1]
        return (fr * ca - dfr * sa, fr * sa + dfr * ca, ft * ca - dft * sa, ft * sa + dft * ca)

    def _force_matrix(self, eps, wr, wt):
        """2x2 matrix B with (F_r, F_t) = B (W_r, W_t) on the region for this W (N s/m)."""
        if self.model == "finite":
            return self._finite_force_matrix(eps, wr, wt)
        a, b = self._region(eps, wr, wt)
        one, cos1, cos2, sin1, sincos, sin2 = film_integrals(eps, a, b)
        if self.model == "short":
            k = -self.viscosity * self.radius * self.length ** 3 / self.clearance ** 3
            return (k * cos2, k * sincos, k * sincos, k * sin2)
        # long: integrate by parts, F_r = R L ([p sin] - int p' sin), F_t = R L ([-p cos] + int p' cos)
        kk = self._long_constant()
        kappa = 3.0 * eps / (2.0 + eps * eps)
        rl = self.radius * self.length

        def boundary(phi):
            if phi == 0.0:
                return 0.0, 0.0
            o, c1, _, s1, _, _ = integrals_from_zero(eps, phi)
            return kk * s1, -kk * (c1 + kappa * o)  # dp/dW_r, dp/dW_t at phi

        pa_r, pa_t = boundary(a)
        pb_r, pb_t = boundary(b)
        sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
        # p' = kk (W_r sin - W_t cos - kappa W_t) / D^3
        brr = rl * ((pb_r * sb - pa_r * sa) - kk * sin2)
        brt = rl * ((pb_t * sb - pa_t * sa) - kk * (-sincos - kappa * sin1))
        btr = rl * (-(pb_r * cb - pa_r * ca) + kk * sincos)
        btt = rl * (-(pb_t * cb - pa_t * ca) + kk * (-cos2 - kappa * cos1))
        return (brr, brt, btr, btt)

    def force(self, x, y, vx, vy, omega):
        """Film force on the journal (fx, fy) in N."""
        eps, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        return _force_xy(self._force_matrix(eps, wr, wt), wr, wt, cr, sr)

    def _friction(self, eps, omega, matrix, wr, wt):
        """Friction torque (N m, against omega) from the force matrix of the state (see the module)."""
        couette = TWO_PI * self.viscosity * omega * self.radius ** 3 * self.length / (
            self.clearance * math.sqrt(1.0 - eps * eps))
        f_t = matrix[2] * wr + matrix[3] * wt
        return couette + 0.5 * eps * self.clearance * f_t

    def loads(self, x, y, vx, vy, omega):
        """Film force (fx, fy) in N and the friction torque on the journal (N m, against omega)."""
        eps, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        matrix = self._force_matrix(eps, wr, wt)
        fx, fy = _force_xy(matrix, wr, wt, cr, sr)
        return fx, fy, self._friction(eps, omega, matrix, wr, wt)

    def jacobian(self, x, y, vx, vy, omega):
        """Stiffness K = -dF/dr and damping C = -dF/dv of the film (N/m, N s/m), 2x2 arrays.

        F = B(r) W with W = v - (omega/2) z x r, so dF/dv = B exactly (the region boundary carries
        zero pressure, or is fixed); dF/dr by forward differences of F, a coordinate stepped back
        toward the centre where the forward step would reach the contact film (a chord tangent
        for the integrator: its accuracy sets the convergence rate, not the result).
        """
        eps, _, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        brr, brt, btr, btt = self._force_matrix(eps, wr, wt)
        # damping = -R B R^T with R the rotation by the attitude
        b00 = cr * cr * brr - cr * sr * (brt + btr) + sr * sr * btt
        b01 = cr * sr * (brr - btt) + cr * cr * brt - sr * sr * btr
        b10 = cr * sr * (brr - btt) + cr * cr * btr - sr * sr * brt
        b11 = sr * sr * brr + cr * sr * (brt + btr) + cr * cr * btt
        damping = np.array([[-b00, -b01], [-b10, -b11]])
        f0 = _force_xy((brr, brt, btr, btt), wr, wt, cr, sr)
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
    def _pressure_profile(self, eps, wr, wt, phi):
        """Mid-plane pressure (Pa) at film angles phi (array), zero outside the region."""
        a, b = self._region(eps, wr, wt)
        phi = np.asarray(phi, dtype=float)
        inside = ((phi - a) % TWO_PI <= (b - a) + 1e-12) if b - a < TWO_PI else np.ones(phi.shape, bool)
        if b - a <= 0.0:
            inside = np.zeros(phi.shape, bool)
        d3 = (1.0 + eps * np.cos(phi)) ** 3
        if self.model == "short":
            p = (1.5 * self.viscosity * self.length ** 2 / self.clearance ** 3) * (
                -(wr * np.cos(phi) + wt * np.sin(phi))) / d3
        else:
            p = np.array([self._long_pressure(eps, wr, wt, float(f)) for f in phi.ravel()]).reshape(phi.shape)
        p = np.where(inside, p, 0.0)
        if self.region == "dynamic":
            p = np.maximum(p, 0.0)
        return p

    def _p_max(self, eps, wr, wt):
        """Maximum pressure (Pa) and its film angle."""
        if self.model == "finite":
            amp = math.hypot(wr, wt)
            value, _ = film_tables.evaluate(self.table, eps, math.atan2(wt, wr))
            scale = 12.0 * self.viscosity * self.radius ** 2 / self.clearance ** 3
            return max(scale * amp * value[2], 0.0), math.atan2(value[4], value[3]) % TWO_PI
        a, b = self._region(eps, wr, wt)
        if b - a <= 0.0:
            return 0.0, 0.0
        if self.model == "long":
            cands = [a, b] + [f for f in self._long_extrema(eps, wr, wt)
                              if (f - a) % TWO_PI <= (b - a)]
            vals = [self._long_pressure(eps, wr, wt, f) if f not in (0.0,) else 0.0 for f in cands]
            i = int(np.argmax(vals))
            return max(vals[i], 0.0), cands[i] % TWO_PI
        # short: p ~ g / D^3 with g = -(W_r cos + W_t sin); coarse grid, then Newton on the
        # stationarity numerator N = g' D + 3 eps g sin (N' = -g D + 2 eps g' sin + 3 eps g cos)
        scale = 1.5 * self.viscosity * self.length ** 2 / self.clearance ** 3
        best, phi = -math.inf, a
        for k in range(9):
            f = a + (b - a) * k / 8.0
            val = -(wr * math.cos(f) + wt * math.sin(f)) / (1.0 + eps * math.cos(f)) ** 3
            if val > best:
                best, phi = val, f
        for _ in range(20):
            c, sn = math.cos(phi), math.sin(phi)
            d = 1.0 + eps * c
            g = -(wr * c + wt * sn)
            gp = wr * sn - wt * c
            n = gp * d + 3.0 * eps * g * sn
            dn = -g * d + 2.0 * eps * gp * sn + 3.0 * eps * g * c
            if dn >= 0.0:
                break  # not near a maximum: keep the grid point
            step = n / dn
            phi = min(max(phi - step, a), b)
            if abs(step) < 1e-12:
                break
        c, sn = math.cos(phi), math.sin(phi)
        value = scale * -(wr * c + wt * sn) / (1.0 + eps * c) ** 3
        return max(value, scale * best, 0.0), phi % TWO_PI

    def extremes(self, x, y, vx, vy, omega):
        """Minimum film thickness (m) and maximum film pressure (Pa) only."""
        eps, _, _, _, wr, wt = self._polar(x, y, vx, vy, omega)
        return self.clearance * (1.0 - eps), self._p_max(eps, wr, wt)[0]

    def film(self, x, y, vx, vy, omega):
        """Forces, eccentricity, attitude, minimum film and maximum pressure: a `FilmState`."""
        eps, att, cr, sr, wr, wt = self._polar(x, y, vx, vy, omega)
        matrix = self._force_matrix(eps, wr, wt)
        fx, fy = _force_xy(matrix, wr, wt, cr, sr)
        p_max, phi_p = self._p_max(eps, wr, wt)
        return FilmState(
            fx=fx,
            fy=fy,
            eccentricity=eps,
            attitude=att,
            h_min=self.clearance * (1.0 - eps),
            p_max=p_max,
            angle_p_max=(att + math.pi + phi_p) % TWO_PI,
            angle_h_min=att % TWO_PI,
            friction_torque=self._friction(eps, omega, matrix, wr, wt),
        )

    def pressure(self, x, y, vx, vy, omega, n_circ=181, n_axial=21):
        """Pressure field on a grid for plots.

        Returns (angle, z, p): absolute angles (rad, from X toward Y, shape n_circ), axial
        positions (m, shape n_axial) and the pressure (Pa, shape n_axial x n_circ).
        """
        eps, att, _, _, wr, wt = self._polar(x, y, vx, vy, omega)
        if self.model == "finite":
            return self._finite_pressure(eps, att, wr, wt, n_circ, n_axial)
        phi = np.linspace(0.0, TWO_PI, n_circ)
        z = np.linspace(-0.5 * self.length, 0.5 * self.length, n_axial)
        mid = self._pressure_profile(eps, wr, wt, phi)
        if self.model == "short":
            shape = 1.0 - (2.0 * z / self.length) ** 2  # parabolic in z, 1 at mid-plane
        else:
            shape = np.ones_like(z)
        return (att + math.pi + phi) % TWO_PI, z, shape[:, None] * mid[None, :]

    def _finite_pressure(self, eps, att, wr, wt, n_circ, n_axial):
        """The finite film by a direct solve (reynolds.py's grid), linearly resampled on the plot grid."""
        s = reynolds.solve(eps, wr, wt, self.length_ratio, self.region)
        scale = 12.0 * self.viscosity * self.radius ** 2 / self.clearance ** 3
        phi = np.linspace(0.0, TWO_PI, n_circ)
        z = np.linspace(-0.5 * self.length, 0.5 * self.length, n_axial)
        ring_phi = np.append(s.phi, TWO_PI)
        ring = np.vstack((s.pressure, s.pressure[:1]))          # periodic in phi
        along = np.array([np.interp(phi, ring_phi, ring[:, j]) for j in range(ring.shape[1])])   # (M + 1, n_circ)
        depth = np.abs(z) / self.radius / (s.z[1] - s.z[0])     # in axial cells from the mid-plane
        j = np.minimum(depth.astype(int), len(s.z) - 2)
        w = (depth - j)[:, None]
        p = (1.0 - w) * along[j] + w * along[j + 1]
        return (att + math.pi + phi) % TWO_PI, z, scale * p

    # ------------------------------------------------------------------ static equilibrium
    def static_load(self, eps, omega):
        """Magnitude of the steady film force (N) at eccentricity eps and speed omega (rad/s)."""
        x = eps * self.clearance
        fx, fy = self.force(x, 0.0, 0.0, 0.0, omega)
        return math.hypot(fx, fy)

    def equilibrium(self, load_x, load_y, omega):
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
