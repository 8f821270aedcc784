"""Units accepted in parameter files: each maps to (factor to SI, dimension name).

A dimensional value in a file is written as a string "number unit", e.g. "15 um" or "2990 rpm",
and converted to SI here; a unit of the wrong dimension is an error reported by the loader. A
decimal factor is written as a decimal string and applied in decimal arithmetic, so that a
decimal quantity converts to the float nearest its exact SI value ("1.1 bar" is 110000.0, not
1.1 x 1e5 = 110000.00000000001): two values written alike compare equal, and a host's 110000 equals
the file's "1.1 bar". Only the factors that are not decimal (rpm, deg) are floats. A temperature
in degrees Celsius ("32.2 degC") is its kelvin value, the offset 273.15 added exactly.
"""
from decimal import Decimal, InvalidOperation
import math

UNITS = {
    # length
    "m": ("1", "length"), "cm": ("1e-2", "length"), "mm": ("1e-3", "length"), "um": ("1e-6", "length"),
    # mass
    "kg": ("1", "mass"), "g": ("1e-3", "mass"),
    # mass moment of inertia
    "kg.m2": ("1", "inertia"), "g.cm2": ("1e-7", "inertia"), "kg.mm2": ("1e-6", "inertia"),
    # unbalance (mass times eccentricity)
    "kg.m": ("1", "unbalance"), "g.mm": ("1e-6", "unbalance"),
    # pressure and elastic modulus
    "Pa": ("1", "pressure"), "kPa": ("1e3", "pressure"), "MPa": ("1e6", "pressure"),
    "GPa": ("1e9", "pressure"), "bar": ("1e5", "pressure"),
    # dynamic viscosity
    "Pa.s": ("1", "viscosity"), "mPa.s": ("1e-3", "viscosity"), "cP": ("1e-3", "viscosity"),
    # density
    "kg/m3": ("1", "density"),
    # angular speed
    "rad/s": ("1", "angular_speed"), "rpm": (2.0 * math.pi / 60.0, "angular_speed"),
    # speed
    "m/s": ("1", "speed"), "mm/s": ("1e-3", "speed"),
    # force, torque
    "N": ("1", "force"), "N.m": ("1", "torque"),
    # time
    "s": ("1", "time"), "ms": ("1e-3", "time"), "us": ("1e-6", "time"), "ns": ("1e-9", "time"),
    # angle
    "rad": ("1", "angle"), "deg": (math.pi / 180.0, "angle"),
    # temperature: kelvin, or degrees Celsius (an offset, added exactly)
    "K": ("1", "temperature"), "degC": ("1", "temperature"),
    # specific gas constant
    "J/(kg.K)": ("1", "gas_constant"),
}
OFFSETS = {"degC": "273.15"}   # SI value = number x factor + offset


def parse_quantity(text: str) -> tuple[float, str]:
    """Split "number unit" into (SI value, dimension); raises ValueError with the reason."""
    parts = str(text).split()
    if len(parts) != 2:
        raise ValueError(f"expected 'number unit', got {text!r}")
    number, unit = parts
    if unit not in UNITS:
        raise ValueError(f"unknown unit {unit!r} (known: {', '.join(UNITS)})")
    try:
        exact = Decimal(number)
    except InvalidOperation:
        raise ValueError(f"{number!r} is not a number (in {text!r})") from None
    factor, dimension = UNITS[unit]
    if isinstance(factor, str):   # decimal: the exact product (and offset), rounded once
        return float(exact * Decimal(factor) + Decimal(OFFSETS.get(unit, "0"))), dimension
    return float(exact) * factor, dimension


def si_factor(unit: str) -> float:
    """The factor from `unit` to SI, as a float (for plots and tables)."""
    return float(UNITS[unit][0])
