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
    """The journal eccentricity reached 1: the fluid film vanished (metal-to-metal contact)."""

    def __init__(self, eccentricity, bearing="bearing"):
        self.eccentricity = float(eccentricity)
        self.bearing = bearing
        super().__init__(
            f"{bearing}: eccentricity ratio {self.eccentricity:.6g} >= 1, the film has vanished "
            "(metal contact); the load is too high or the clearance too small for this model"
        )


class InputError(CompressorError, ValueError):
    """An input value is not finite or outside its physical range."""


class ConvergenceError(CompressorError):
    """The time integration could not converge even at the smallest allowed step."""
