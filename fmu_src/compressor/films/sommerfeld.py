"""Closed-form film integrals the short (Ocvirk) and long (Sommerfeld) theories share.

The force of either theory integrates f(phi) / (1 + eps cos phi)^3 over an arc of the film angle
phi (measured from the maximum film in the direction of rotation), for f among 1, cos, cos^2, sin,
sin cos, sin^2; the long theory's pressure is such an integral from phi = 0. They are exact: the
cosine terms by the Sommerfeld substitution, the sine terms by u = cos phi. Also shared: the
half-Sommerfeld cut of a pressure profile to its region of positive pressure.
"""
import math

import numpy as np

TWO_PI = 2.0 * math.pi
FIXED_ARC = (0.0, math.pi)   # the region "fixed": the paper's converging half of the film


def _angle(eps: float, phi: float) -> tuple[float, float, float]:
    """cos phi, sin phi and the continuous Sommerfeld variable gamma(phi),
    tan(gamma/2) = sqrt((1-eps)/(1+eps)) tan(phi/2), from one cosine and sine of phi/2."""
    k = math.sqrt((1.0 - eps) / (1.0 + eps))
    half = 0.5 * phi
    ch, sh = math.cos(half), math.sin(half)
    g = 2.0 * (math.atan2(k * sh, ch) + TWO_PI * round(half / TWO_PI))
    return (ch - sh) * (ch + sh), 2.0 * sh * ch, g


def _antiderivatives(eps: float, phi: float) -> tuple[float, float, float, float, float]:
    """Antiderivatives at phi of f(phi) / (1 + eps cos phi)^3 for f = 1, cos, cos^2, sin, sin cos."""
    return _terms(eps, *_angle(eps, phi))


def _antiderivative_slopes(eps: float, phi: float) -> tuple[float, float, float, float, float]:
    """d/d(eps) at fixed phi of `_antiderivatives`."""
    return _slope_terms(eps, *_angle(eps, phi))


def _terms(eps: float, c: float, sn: float, g: float) -> tuple[float, float, float, float, float]:
    """The antiderivatives of f / (1 + eps cos phi)^3 (f = 1, cos, cos^2, sin, sin cos) at the angle
    of cosine c and sine sn whose Sommerfeld angle is g. Cosine terms use the Sommerfeld
    substitution, sine terms u = cos phi; none divides by eps, so they hold down to eps = 0."""
    s2 = 1.0 - eps * eps
    s = math.sqrt(s2)
    d = 1.0 + eps * c
    sg, cg = s * sn / d, (eps + c) / d
    s2g = 2.0 * sg * cg
    inv_s5 = 1.0 / (s2 * s2 * s)
    one = inv_s5 * (g - 2.0 * eps * sg + eps * eps * (0.5 * g + 0.25 * s2g))
    cos1 = inv_s5 * ((1.0 + eps * eps) * sg - eps * (0.5 * g + 0.25 * s2g) - eps * g)
    cos2 = inv_s5 * (0.5 * g + 0.25 * s2g - 2.0 * eps * sg + eps * eps * g)
    sin1 = -(c + 0.5 * eps * c * c) / (d * d)
    sincos = -(c * c) / (2.0 * d * d)
    return one, cos1, cos2, sin1, sincos


def _slope_terms(eps: float, c: float, sn: float, g: float) -> tuple[float, float, float, float, float]:
    """d/d(eps) at fixed angle of `_terms`: the antiderivatives of the eps-derivatives
    -3 f cos / (1 + eps cos)^4 of the integrands, from dgamma/deps = -sin / (s D), s = sqrt(1 - eps^2)."""
    s2 = 1.0 - eps * eps
    s = math.sqrt(s2)
    d = 1.0 + eps * c
    sg, cg = s * sn / d, (eps + c) / d
    s2g = 2.0 * sg * cg
    dg = -sn / (s * d)
    dsg = -sn * (eps + c) / (s * d * d)
    dcg = sn * sn / (d * d)
    ds2g = 2.0 * (dsg * cg + sg * dcg)
    inv_s5 = 1.0 / (s2 * s2 * s)
    dinv_s5 = 5.0 * eps * inv_s5 / s2
    half, dhalf = 0.5 * g + 0.25 * s2g, 0.5 * dg + 0.25 * ds2g
    one = g - 2.0 * eps * sg + eps * eps * half
    cos1 = (1.0 + eps * eps) * sg - eps * half - eps * g
    cos2 = half - 2.0 * eps * sg + eps * eps * g
    d_one = dg - 2.0 * sg - 2.0 * eps * dsg + 2.0 * eps * half + eps * eps * dhalf
    d_cos1 = 2.0 * eps * sg + (1.0 + eps * eps) * dsg - half - eps * dhalf - g - eps * dg
    d_cos2 = dhalf - 2.0 * sg - 2.0 * eps * dsg + 2.0 * eps * g + eps * eps * dg
    d3 = d * d * d
    return (dinv_s5 * one + inv_s5 * d_one, dinv_s5 * cos1 + inv_s5 * d_cos1,
            dinv_s5 * cos2 + inv_s5 * d_cos2, (1.5 * c * c + 0.5 * eps * c * c * c) / d3, c * c * c / d3)


Integrals = tuple[float, float, float, float, float, float]   # f = 1, cos, cos^2, sin, sin cos, sin^2


def integrals_from_zero(eps: float, phi: float) -> Integrals:
    """film_integrals(eps, 0, phi) with the antiderivatives at 0 in closed form (one evaluation less)."""
    one, cos1, cos2, sin1, sincos = _antiderivatives(eps, phi)
    d0 = (1.0 + eps) ** 2
    sin1 += (1.0 + 0.5 * eps) / d0
    sincos += 0.5 / d0
    return one, cos1, cos2, sin1, sincos, one - cos2


def film_integrals(eps: float, a: float, b: float) -> Integrals:
    """Integrals over a <= phi <= b of f / (1 + eps cos phi)^3, f in (1, cos, cos^2, sin, sin cos, sin^2)."""
    fa = _antiderivatives(eps, a)
    fb = _antiderivatives(eps, b)
    one, cos1, cos2, sin1, sincos = (vb - va for va, vb in zip(fa, fb))
    return one, cos1, cos2, sin1, sincos, one - cos2


def _half_turn(eps: float, ca: float, sa: float, terms) -> Integrals:
    """`terms` over the half turn [a, a + pi] from a's cosine ca and sine sa: the end's are -ca, -sa,
    and the Sommerfeld angle gains 2 atan2(s, -eps sin a) over it (tan of half the gain
    -s / (eps sin a), from the tangent's subtraction formula), so no angle is needed."""
    gain = 2.0 * math.atan2(math.sqrt(1.0 - eps * eps), -eps * sa)
    fa = terms(eps, ca, sa, 0.0)
    fb = terms(eps, -ca, -sa, gain)
    one, cos1, cos2, sin1, sincos = (vb - va for va, vb in zip(fa, fb))
    return one, cos1, cos2, sin1, sincos, one - cos2


def half_turn_integrals(eps: float, ca: float, sa: float) -> Integrals:
    """`film_integrals` over [a, a + pi], a given by its cosine ca and sine sa."""
    return _half_turn(eps, ca, sa, _terms)


def half_turn_slopes(eps: float, ca: float, sa: float) -> Integrals:
    """`integral_slopes` over [a, a + pi], a given by its cosine ca and sine sa."""
    return _half_turn(eps, ca, sa, _slope_terms)


def integral_slopes(eps: float, a: float, b: float) -> Integrals:
    """d/d(eps) of `film_integrals` (eps, a, b) at fixed a, b."""
    fa = _antiderivative_slopes(eps, a)
    fb = _antiderivative_slopes(eps, b)
    one, cos1, cos2, sin1, sincos = (vb - va for va, vb in zip(fa, fb))
    return one, cos1, cos2, sin1, sincos, one - cos2


def slopes_from_zero(eps: float, phi: float) -> Integrals:
    """d/d(eps) of `integrals_from_zero` (eps, phi) at fixed phi."""
    one, cos1, cos2, sin1, sincos = _antiderivative_slopes(eps, phi)
    d1 = (1.0 + eps) ** 3
    return one, cos1, cos2, sin1 - (1.5 + 0.5 * eps) / d1, sincos - 1.0 / d1, one - cos2


def on_region(p: np.ndarray, phi: np.ndarray, a: float, b: float, region: str) -> np.ndarray:
    """The pressure profile p at film angles phi kept on the region a <= phi <= b (zero outside);
    for the ``"dynamic"`` region also clipped to its positive part."""
    inside = ((phi - a) % TWO_PI <= (b - a) + 1e-12) if b - a < TWO_PI else np.ones(phi.shape, bool)
    if b - a <= 0.0:
        inside = np.zeros(phi.shape, bool)
    p = np.where(inside, p, 0.0)
    if region == "dynamic":
        p = np.maximum(p, 0.0)
    return p
