"""The platforms an FMU gets binaries for, and the compilers that make them.

linux64 is this build's own platform and always built; win64 is cross-compiled with mingw-w64
where its compiler is found ($CC_WIN64, else x86_64-w64-mingw32-gcc on PATH).
"""
from __future__ import annotations

import os
import shlex
import shutil
import sys

PLATFORM = "linux64"           # this build's own platform, always built
WIN64 = "win64"                # cross-compiled when a mingw-w64 compiler is found
MINGW = "x86_64-w64-mingw32-gcc"
SUFFIX = {PLATFORM: ".so", WIN64: ".dll"}


def core_file(platform: str) -> str:
    """The Python core's file name beside the FMI binary on `platform`."""
    return "python_core" + SUFFIX[platform]


def cross_compiler() -> list[str] | None:
    """The win64 cross compiler command ($CC_WIN64, else x86_64-w64-mingw32-gcc on PATH), or None."""
    compiler = shlex.split(os.environ.get("CC_WIN64", "")) or [shutil.which(MINGW)]
    return compiler if compiler[0] else None


def platforms() -> list[str]:
    """The platforms this build makes binaries for: linux64, and win64 with a cross compiler."""
    if cross_compiler():
        return [PLATFORM, WIN64]
    print("build_fmu.py: linux64 only; for win64 binaries too, install the mingw-w64 cross compiler "
          "(apt-get install gcc-mingw-w64-x86-64)", file=sys.stderr)
    return [PLATFORM]
