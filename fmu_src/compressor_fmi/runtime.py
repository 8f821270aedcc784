"""The Python side of the FMU's own native binary (fmi2/python_core.c): opens this FMU's pythonfmu
slave and answers the core's calls with plain status codes, never an exception.

python_core.c runs this file afresh at every fmi2Instantiate (it is not imported, so no copy of it
from another FMU is ever reused) and calls `open_slave`. Python keeps modules per process: the
library code this FMU carries in its resources folder is imported once and shared by the later
instances of the same code; code of another build (or from a folder the host has since deleted)
is replaced only when no live instance uses it, and refused otherwise. The FMU's modules are found
by a finder on `sys.meta_path` that serves exactly the top-level names the FMU carries from its
resources folder, so the folder shadows nothing else of the host's. A host that uses the library
itself too imports it before the first FMU: the FMU then shares the host's copy (the same files
where the FMU carries files); imported after, it would find the FMU's copy, which holds only the
modules an FMU imports.

Status codes (RESULTS, below; core_api.h's core_result): 0 OK, 1 Warning, 2 Discard (not done, retry
possible), 3 Error (the instance is unusable).

The output cache: after each exitInitializationMode, doStep and setFMUstate that succeeds,
python_core.c takes the current values of the slave's `cached_outputs()` in one call (the
slave's `output_values()`) and answers fmi2GetReal of them from its copy, without entering
Python, until the next call into the slave other than a getter or a state query.
COMPRESSOR_FMU_NO_OUTPUT_CACHE=1 in the environment of the process when an instance is created
turns the cache off for that instance (the benchmark's old path, benchmarks/fmu_overhead.py).
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
import hashlib
import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import inspect
import os
from pathlib import Path
import sys
import types
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from compressor_fmi.guard import GuardedSlave

# The codes this file and the core exchange, declared once: each table numbers its names in order,
# and the build generates the core's C enums (core_codes.h) from CODE_TABLES.
RESULTS = ("ok", "warning", "discard", "error")   # a call's outcome (core_result)
OK, WARNING, DISCARD, ERROR = range(len(RESULTS))
TYPES = ("Real", "Integer", "Boolean", "String")   # a variable's type (core_type)
CAUSALITIES = ("parameter", "calculatedParameter", "input", "output", "local", "independent")
VARIABILITIES = ("constant", "fixed", "tunable", "discrete", "continuous")
CODE_TABLES = {   # C type: (enumerator prefix, names)
    "core_result": ("CORE", RESULTS), "core_type": ("CORE", TYPES),
    "core_causality": ("CAUSALITY", CAUSALITIES), "core_variability": ("VARIABILITY", VARIABILITIES),
}
NOT_OURS = {"pythonfmu"}   # pythonfmu is a dependency, used as the host has it
REGISTRY = "_compressor_fmu_code"         # sys.modules entry: where this process's FMU code came from
NO_CACHE = "COMPRESSOR_FMU_NO_OUTPUT_CACHE"   # set to 1: every fmi2GetReal asks the slave (benchmarks)


def _project_modules(resources):
    """Top-level module names this FMU carries: its packages and modules, not pythonfmu's."""
    names = {p.stem for p in resources.glob("*.py")}
    names |= {p.parent.name for p in resources.glob("*/__init__.py")}
    return sorted(names - NOT_OURS)


def _files(folder, name):
    """The source files of module `name` in `folder` (a package: its .py, .c and .h files), relative."""
    package = folder / name
    if package.is_dir():
        return sorted(f.relative_to(folder) for pattern in ("*.py", "*.c", "*.h") for f in package.rglob(pattern)
                      if "__pycache__" not in f.parts)
    return [Path(f"{name}.py")]


def _digest(folder, files):
    """A hash of the source `files` (relative paths) in `folder`; None if any is missing (a deleted
    folder, or a loaded package without a module this FMU carries)."""
    h = hashlib.sha256()
    for f in files:
        try:
            h.update(f.as_posix().encode() + b"\0" + (folder / f).read_bytes())
        except OSError:
            return None
    return h.hexdigest()


def _loaded_folder(name):
    """The folder module `name` (imported) came from, or None."""
    origin = getattr(sys.modules.get(name), "__file__", None)
    if not origin:
        return None
    path = Path(origin)
    return path.parent.parent if path.name == "__init__.py" else path.parent


class FmuCodeFinder(importlib.abc.MetaPathFinder):
    """Finds a top-level module an FMU carries in the resources folder that provides it (the most
    recently opened first); submodules come from their package's own path."""

    def __init__(self) -> None:
        self.folders = {}   # top-level module name -> resources folders, most recent first

    def find_spec(self, fullname: str, path: Sequence[str] | None = None,
                  target: types.ModuleType | None = None) -> importlib.machinery.ModuleSpec | None:
        if path is not None:
            return None
        for folder in self.folders.get(fullname, ()):
            spec = importlib.machinery.PathFinder.find_spec(fullname, [str(folder)])
            if spec is not None:
                return spec
        return None

    def provide(self, folder: Path, names: Iterable[str]) -> None:
        """Serve `names` from `folder` too, ahead of the folders that served them before."""
        for name in names:
            folders = self.folders.setdefault(name, [])
            if folder not in folders:
                folders.insert(0, folder)

    def withdraw(self, folder: Path) -> None:
        """Serve nothing more from `folder`."""
        for name, folders in list(self.folders.items()):
            if folder in folders:
                folders.remove(folder)
            if not folders:
                del self.folders[name]


def _registry():
    """Process-wide: the digests of the modules FMUs imported, by (name, folder), the live
    instances per resources folder, and the finder of the FMUs' code (first on sys.meta_path)."""
    reg = sys.modules.get(REGISTRY)
    if reg is None:
        reg = sys.modules[REGISTRY] = types.ModuleType(REGISTRY)
        reg.digests, reg.live = {}, {}
    if not hasattr(reg, "finder"):   # a registry of a build that served its code through sys.path
        reg.finder = FmuCodeFinder()
        sys.meta_path.insert(0, reg.finder)
    return reg


def _use_code(resources, names):
    """Make `names` importable from this FMU's resources; identical code already imported (from a
    folder that still exists: the same files where this FMU carries files) is shared, other code is
    replaced when no instance uses it."""
    reg = _registry()
    carried = {name: _files(resources, name) for name in names}
    wanted = {name: _digest(resources, carried[name]) for name in names}
    stale = []
    for name in names:
        folder = _loaded_folder(name)
        if folder is None:
            continue
        current = reg.digests.get((name, folder)) if folder.is_dir() else None
        if current is None and folder.is_dir():   # a host's import: the same code where this FMU has code
            current = _digest(folder, carried[name])
        if current != wanted[name]:
            stale.append((name, folder))
    if stale:
        foreign = [f"{name} from {folder}" for name, folder in stale if (name, folder) not in reg.digests]
        if foreign:
            raise RuntimeError(f"this process imported {', '.join(foreign)}, which differs from this FMU's build: "
                               "run this FMU in its own process, or import the same version")
        if any(reg.live.values()):
            raise RuntimeError(f"another build of this FMU is in use in this process ({', '.join(str(f) for f in reg.live)}): "
                               "free its instances first, or run this one in its own process")
        ours = {name for name, _ in reg.digests}
        for module in list(sys.modules):   # earlier FMUs' code nobody uses any more: replace it
            if module.split(".")[0] in ours:
                del sys.modules[module]
        reg.digests.clear()
    reg.finder.provide(resources, names)
    importlib.invalidate_caches()
    for name in names:   # those not imported yet come from here (the slave's imports): ours to replace later
        if name not in sys.modules:
            reg.digests[(name, resources)] = wanted[name]


def _slave_class(module_name):
    """The pythonfmu slave class the FMU's module defines."""
    from pythonfmu import Fmi2Slave
    module = importlib.import_module(module_name)
    found = [c for _, c in inspect.getmembers(module, inspect.isclass)
             if issubclass(c, Fmi2Slave) and c.__module__ == module.__name__ and not inspect.isabstract(c)]
    if len(found) != 1:
        raise RuntimeError(f"{module_name} defines {len(found)} pythonfmu slave classes, expected one")
    return found[0]


def open_slave(resources: str | os.PathLike[str], instance_name: str, visible: int) -> Bridge:
    """The Bridge over a new slave of the FMU in `resources` (a folder path); raises with the reason."""
    if importlib.util.find_spec("numpy") is None:
        raise RuntimeError(f"Python {sys.version.split()[0]} at {sys.executable or sys.prefix} has no numpy: install "
                           f"it there ('{sys.executable or 'python'} -m pip install numpy') or point the FMU at a Python "
                           "that has it with COMPRESSOR_FMU_PYTHON=/path/to/python")
    resources = Path(resources)
    module_name = (resources / "slavemodule.txt").read_text().strip()
    _use_code(resources, _project_modules(resources))
    try:
        slave = _slave_class(module_name)(instance_name=instance_name, resources=str(resources), visible=bool(visible))
    except Exception:   # the folder is no longer served unless an instance of it lives (the digests
        # of modules imported from it stay: they describe what is loaded)
        if resources not in _registry().live:
            _registry().finder.withdraw(resources)
        raise
    return Bridge(slave, resources)


def _status(value, false_means):
    """A slave method's return as a status: None/True OK, False `false_means`, or its Fmi2Status."""
    if value is None or value is True:
        return OK
    if value is False:
        return false_means
    return int(value)


class Bridge:
    """The slave as python_core.c calls it: statuses, value lists and log tuples."""

    def __init__(self, slave: GuardedSlave, resources: Path) -> None:
        self.slave = slave
        self.queue = slave.log_queue
        self._resources = resources
        self._cached = () if os.environ.get(NO_CACHE, "") not in ("", "0") else tuple(slave.cached_outputs())
        live = _registry().live
        live[resources] = live.get(resources, 0) + 1

    # -------------------------------------------------------------- plumbing
    def drain(self) -> list[tuple[int, str, str]]:
        """The queued log messages as (status, category, text), and an empty queue."""
        items = [(int(m.status), str(m.category), str(m.msg)) for m in self.queue]
        del self.queue[:]
        return items

    def _call(self, where, method, *args, false_means=ERROR):
        try:
            return _status(method(*args), false_means)
        except Exception as exc:   # the slave should not raise; if it does, the instance is unusable
            self._error(where, exc)
            return ERROR

    def _error(self, where, exc, what="internal error"):
        from pythonfmu.enums import Fmi2Status
        category = "logInternal" if what == "internal error" else "logStatusError"
        self.slave.log(f"{where}: {what} ({type(exc).__name__}): {exc}", Fmi2Status.error, category)

    def variables(self) -> list[tuple[int, int, int, int]]:
        """(value reference, type, causality, variability) of every variable, by value reference."""
        table = []
        for vr, var in sorted(self.slave.vars.items()):
            causality = var.causality.name if var.causality is not None else "local"
            variability = var.variability.name if var.variability is not None else "continuous"
            table.append((vr, TYPES.index(type(var).__name__), CAUSALITIES.index(causality),
                          VARIABILITIES.index(variability)))
        return table

    def cached_outputs(self) -> list[int]:
        """Value references of the outputs python_core.c keeps a copy of (none: it keeps none),
        taking their values from the slave's `output_values()`; if that raises, it keeps no copy
        and asks the getters at fmi2GetReal, which report the failure there as they always did."""
        return list(self._cached)

    # -------------------------------------------------------------- the FMI calls
    def setup(self, start: float, stop: float | None, tolerance: float | None) -> int:
        return self._call("fmi2SetupExperiment", self.slave.setup_experiment, start, stop, tolerance)

    def enter(self) -> int:
        return self._call("fmi2EnterInitializationMode", self.slave.enter_initialization_mode)

    def exit(self) -> int:
        return self._call("fmi2ExitInitializationMode", self.slave.exit_initialization_mode)

    def do_step(self, t: float, h: float) -> int:
        """_call("fmi2DoStep", self.slave.do_step, t, h, false_means=DISCARD), written out: it
        runs at every communication step."""
        try:
            result = self.slave.do_step(t, h)
        except Exception as exc:
            self._error("fmi2DoStep", exc)
            return ERROR
        return OK if result is None or result is True else DISCARD if result is False else int(result)

    def terminate(self) -> int:
        return self._call("fmi2Terminate", self.slave.terminate)

    def set(self, type_code: int, vrs: Sequence[int], values: Sequence[float | int | bool | str]) -> int:
        setter = getattr(self.slave, f"set_{TYPES[type_code].lower()}")
        return self._call("fmi2Set" + TYPES[type_code], setter, vrs, values)

    def get_state(self) -> dict[str, Any]:
        return self.slave._get_fmu_state()

    def set_state(self, state: dict[str, Any]) -> int:
        return self._call("fmi2SetFMUstate", self.slave._set_fmu_state, state)

    def to_bytes(self, state: dict[str, Any]) -> bytes:
        return self.slave._fmu_state_to_bytes(state)

    def from_bytes(self, data: bytes) -> dict[str, Any] | None:
        """The state in `data`, or None (logged) for bytes that are not one of this FMU's states."""
        try:
            return self.slave._fmu_state_from_bytes(bytes(data))
        except Exception as exc:
            self._error("fmi2DeSerializeFMUstate", exc, "the bytes are not a state of this FMU")
            return None

    def free(self) -> None:
        """Forget the slave; after the last instance of a folder, its code is no longer served."""
        reg = _registry()
        reg.live[self._resources] -= 1
        if not reg.live[self._resources]:
            del reg.live[self._resources]
            reg.finder.withdraw(self._resources)
        self.slave = None
