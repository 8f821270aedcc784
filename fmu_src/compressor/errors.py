"""Exceptions of the compressor model, one per kind of failure a user must be told about."""
from __future__ import annotations

from collections.abc import Iterable
import math


class CompressorError(Exception):
    """Base class: every failure of the model that is the user's to fix or to know about."""


class ParameterError(CompressorError, ValueError):
    """A parameter file or value is invalid; `problems` lists every problem found, with key names."""

    def __init__(self, problems: Iterable[str], source: str = "parameters") -> None:
        self.problems = list(problems)
        self.source = source
        super().__init__(f"{source}: " + "; ".join(self.problems))


class MetalContactError(CompressorError):
    """The surfaces could not be kept apart: base class of the contact failures."""


class SeizureError(MetalContactError):
    """The asperities seize: the nominal contact pressure reached the seizure limit (the softer
    surface's hardness), or the film fell below the contact model's range."""

    def __init__(self, bearing: str, film_parameter: float, pressure: float, limit: float) -> None:
        self.bearing = bearing
        self.film_parameter = float(film_parameter)
        self.pressure = float(pressure)
        self.limit = float(limit)
        if math.isfinite(self.pressure):
            what = (f"asperity contact pressure {self.pressure / 1e6:.4g} MPa reached the seizure limit "
                    f"{self.limit / 1e6:.4g} MPa")
        else:
            what = "the film is below the range of the asperity contact model"
        super().__init__(f"{bearing}: seizure at film parameter h_min/sigma = {self.film_parameter:.4g}: {what}; "
                         "the load is too high for this clearance, oil and surface finish")


class InputError(CompressorError, ValueError):
    """An input value is not finite or outside its physical range."""


class ConvergenceError(CompressorError):
    """The time integration could not converge even at the smallest allowed step."""
