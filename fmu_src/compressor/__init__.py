"""compressor: dynamics of a hermetic reciprocating compressor (see README)."""
