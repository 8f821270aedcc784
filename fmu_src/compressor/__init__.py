"""compressor: dynamics of a hermetic reciprocating compressor (see README)."""

__version__ = "0.1.0"
