"""Where the package keeps what it computes once per machine: compiled kernels, film and refrigerant tables, written atomically.

$XDG_CACHE_HOME/compressor-fmu, or ~/.cache/compressor-fmu when that variable is unset or empty
(the XDG base-directory rule).
"""
from __future__ import annotations

import os
from pathlib import Path
import tempfile

import numpy as np


def user_cache() -> Path:
    """The package's folder in the user's cache (not created here)."""
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "compressor-fmu"


def save_npz(path: Path, **arrays: object) -> None:
    """Write `arrays` (np.savez) to `path` in its existing folder under a temporary name, renamed into
    place: a reader sees the whole file or none, and parallel writers are safe. Readable by every
    user of a shared install (mkstemp's file is 0600). OSError where the folder is not writable."""
    fd, tmp = tempfile.mkstemp(suffix=".npz", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **arrays)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):   # a write that failed midway
            os.remove(tmp)
