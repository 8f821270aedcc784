"""Where the package keeps what it computes once per machine: compiled kernels, film tables.

$XDG_CACHE_HOME/compressor-fmu, or ~/.cache/compressor-fmu when that variable is unset or empty
(the XDG base-directory rule).
"""
from __future__ import annotations

import os
from pathlib import Path


def user_cache() -> Path:
    """The package's folder in the user's cache (not created here)."""
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "compressor-fmu"
