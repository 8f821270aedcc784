"""Exceptions of the compressor model, one per kind of failure a user must be told about."""


class CompressorError(Exception):
    """Base class: every failure of the model that is the user's to fix or to know about."""


class ParameterError(CompressorError, ValueError):
    """A parameter file or value is invalid; `problems` lists every problem found, with key names."""

    def __init__(self, problems, source="parameters"):
        self.problems = list(problems)
        self.source = source
        super().__init__(f"{source}: " + "; ".join(self.problems))


class MetalContactError(CompressorError):
    """The film vanished: eccentricity reached 1, or the minimum film fell below the contact thickness."""

    def __init__(self, eccentricity, bearing="bearing", film=None, contact=None):
        self.eccentricity = float(eccentricity)
        self.bearing = bearing
        if film is None:
            what = f"eccentricity ratio {self.eccentricity:.6g} >= 1, the film has vanished"
        else:
            what = (f"minimum film {film * 1e6:.4g} um below the contact thickness {contact * 1e6:.4g} um "
                    f"(eccentricity ratio {self.eccentricity:.6g})")
        super().__init__(f"{bearing}: {what}: metal contact; the load is too high or the clearance "
                         "too small for a full film")


class InputError(CompressorError, ValueError):
    """An input value is not finite or outside its physical range."""


class ConvergenceError(CompressorError):
    """The time integration could not converge even at the smallest allowed step."""
