"""The Python runtime a self-contained FMU carries for each platform (resources/python/<platform>/),
which the FMU's binary prefers: the target then needs no Python (docs/windows.md).

linux64: this build's Python (its executable, shared libpython, the standard library pruned of
what an FMU never imports, numpy and pythonfmu); win64: python.org's embeddable CPython,
signature-checked, with numpy and pythonfmu from their pinned wheels (windows_python.py).
"""
from __future__ import annotations

from collections.abc import Iterator
import fnmatch
import functools
from pathlib import Path
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile

from compressor_build.platforms import PLATFORM, WIN64

# (file or bytes, name in the FMU): what an FMU's zip receives
Carried = tuple[Path | bytes, str]

RUNTIME_FOLDER = "resources/python"   # + /<platform>/: a self-contained FMU's Python runtime
CARRIED = {   # per platform: the carried runtime's executable and shared library, relative to its folder
    PLATFORM: (f"bin/python{sys.version_info.major}.{sys.version_info.minor}",
               f"lib/{sysconfig.get_config_var('INSTSONAME')}"),
    WIN64: ("python.exe", "python{nodot}.dll"),
}
# of the standard library: what an FMU never imports (and the static libpython of config-*)
STDLIB_LEFT_OUT = ("test", "tests", "idlelib", "tkinter", "turtledemo", "ensurepip", "lib2to3", "pydoc_data",
                   "site-packages", "config-*", "venv", "distutils", "unittest", "ctypes/test", "sqlite3/test",
                   "*.opt-1.pyc", "*.opt-2.pyc", "turtle.py", "__phello__")
# of the embeddable Windows runtime: modules an FMU never imports (TLS, SQLite, installer, sound, GUI)
EMBED_LEFT_OUT = ("sqlite3.dll", "_sqlite3.pyd", "libssl-3.dll", "_ssl.pyd", "_msi.pyd", "winsound.pyd",
                  "pythonw.exe")


def tree(root: str | Path, prefix: str, left_out: tuple[str, ...] = ()) -> Iterator[tuple[Path, str]]:
    """(file, name in the FMU) for every file under `root`, skipping the glob patterns `left_out`
    (matched against each path relative to root and its last part)."""
    root = Path(root)
    for path in sorted(root.rglob("*")):
        relative = path.relative_to(root).as_posix()
        parts = relative.split("/")
        if any(fnmatch.fnmatch(part, pattern) or fnmatch.fnmatch(relative, pattern)
               for pattern in left_out for part in parts):
            continue
        if path.is_file():
            yield path, f"{prefix}/{relative}"


def _site_package(module: str, prefix: str) -> Iterator[tuple[Path, str]]:
    """The installed package `module` (and its wheel's .libs folder) for site-packages `prefix`."""
    folder = Path(__import__(module).__file__).resolve().parent
    yield from tree(folder, f"{prefix}/{module}", ("tests", "__pycache__", "*.pyi"))
    libs = folder.with_name(f"{module}.libs")
    if libs.is_dir():
        yield from tree(libs, f"{prefix}/{module}.libs")


def _stripped(path: Path) -> Path | bytes:
    """A shared library's bytes without its symbol tables (strip --strip-unneeded), if strip is
    there: the build's libpython carries ~18 MB of debugging data no FMU needs."""
    tool = shutil.which("strip")
    if not tool:
        return path
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / path.name
        if subprocess.run([tool, "--strip-unneeded", "-o", str(out), str(path)], capture_output=True).returncode:
            return path
        return out.read_bytes()


def _linux_runtime() -> Iterator[Carried]:
    """This build's Python as a self-contained FMU carries it: its executable (for its prefix), its
    shared libpython, its standard library pruned of what an FMU never imports, numpy (with its
    .libs) and pythonfmu, laid out as an installation (bin/, lib/, lib/python3.X/site-packages)."""
    prefix = f"{RUNTIME_FOLDER}/{PLATFORM}"
    program, library = CARRIED[PLATFORM]
    libdir = Path(sysconfig.get_config_var("LIBDIR"))
    if not (libdir / Path(library).name).is_file():
        raise SystemExit(f"--self-contained needs a shared libpython; {libdir / Path(library).name} is missing")
    yield Path(sysconfig.get_config_var("BINDIR")) / Path(program).name, f"{prefix}/{program}"
    yield _stripped(libdir / Path(library).name), f"{prefix}/{library}"
    stdlib = f"{prefix}/lib/python{sys.version_info.major}.{sys.version_info.minor}"
    for path, name in tree(sysconfig.get_paths()["stdlib"], stdlib, STDLIB_LEFT_OUT):
        yield (_stripped(path) if path.suffix == ".so" else path), name
    for module in ("numpy", "pythonfmu"):
        yield from _site_package(module, f"{stdlib}/site-packages")


def _windows_runtime() -> Iterator[Carried]:
    """python.org's embeddable CPython (signature-checked) with numpy and pythonfmu from their
    pinned wheels in Lib/site-packages, which its ._pth file names."""
    from compressor_build.windows_python import PINS, download, unpacked, verify_signatures
    embed = unpacked("embed")
    verify_signatures(embed)
    prefix = f"{RUNTIME_FOLDER}/{WIN64}"
    nodot = PINS["python_version"].replace(".", "")
    for path, name in tree(embed, prefix, EMBED_LEFT_OUT):
        if not name.endswith("._pth"):
            yield path, name
    yield ("\n".join([f"python{nodot}.zip", ".", "Lib\\site-packages"]) + "\n").encode(), \
        f"{prefix}/python{nodot}._pth"
    for kind in ("numpy", "pythonfmu"):
        with zipfile.ZipFile(download(kind)) as wheel:
            for item in wheel.infolist():
                if not item.is_dir() and ".dist-info/" not in item.filename and "/tests/" not in item.filename:
                    yield wheel.read(item), f"{prefix}/Lib/site-packages/{item.filename}"


@functools.cache
def carried_runtime(platform: str) -> tuple[Carried, ...]:
    """(file or bytes, name in the FMU) of the Python runtime a self-contained FMU carries for
    `platform`: collected (stripped, signature-checked) once per build, shared by the three FMUs."""
    return tuple(_linux_runtime() if platform == PLATFORM else _windows_runtime())
