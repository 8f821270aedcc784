"""Cubic convolution (Catmull-Rom) on a uniform grid, which the finite film's impedance tables and
the refrigerants' property tables read by (the kernel's `cubic_weights`, film_finite.c)."""


def catmull_rom(t: float) -> tuple[float, float, float, float, float, float, float, float]:
    """The weights of the 4 nodes around t in [0, 1] (the second and third are the interval's ends)
    and their derivatives in t: C1, exact for quadratics."""
    t2 = t * t
    t3 = t2 * t
    return (-0.5 * t3 + t2 - 0.5 * t, 1.5 * t3 - 2.5 * t2 + 1.0, -1.5 * t3 + 2.0 * t2 + 0.5 * t, 0.5 * t3 - 0.5 * t2,
            -1.5 * t2 + 2.0 * t - 0.5, 4.5 * t2 - 5.0 * t, -4.5 * t2 + 4.0 * t + 0.5, 1.5 * t2 - t)
