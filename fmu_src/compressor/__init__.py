"""compressor: dynamics of a hermetic reciprocating compressor (the library; docs/design.md).

The physics modules are imported with the package: each registers its checks of a parameter set
with compressor.parameters, which knows no physics itself.
"""
__version__ = "0.1.0"

from . import mechanism, rotor, loads, bearings, integrator, cylinder  # noqa: E402,F401  (their parameter checks)


def __getattr__(name: str):
    """`compressor.operating_point` (periodic.py), imported on first use: it needs the whole model."""
    if name == "operating_point":
        from .periodic import operating_point
        return operating_point
    raise AttributeError(f"module 'compressor' has no attribute {name!r}")
