"""compressor: dynamics of a hermetic reciprocating compressor (the library; docs/design.md).

The physics modules are imported with the package: each registers its checks of a parameter set
with compressor.parameters, which knows no physics itself.
"""
__version__ = "0.1.0"

from . import mechanism, rotor, loads, bearings, integrator, cylinder  # noqa: E402,F401  (their parameter checks)
