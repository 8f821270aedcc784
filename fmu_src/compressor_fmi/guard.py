"""Base of the project's pythonfmu slaves: failures are logged and reported, never raised.

The FMU's own binary (fmi2/, see runtime.py) maps a slave method's result to the FMI status:
None or True is fmi2OK; False from do_step is fmi2Discard (nothing was done, the instance is
unchanged: the host may retry with a smaller step or other inputs), False elsewhere and
Fmi2Status.error are fmi2Error (the instance is unusable). Slaves built on `GuardedSlave` log every
failure with status Error in its own category and return such a result instead of raising.
Messages reach the host as data (never as a printf format).
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from compressor.errors import CompressorError, ConvergenceError, InputError, MetalContactError, ParameterError
from compressor.parameters import load_parameters

if TYPE_CHECKING:
    from compressor.interface import Variable

_TYPES = {"Real": Real, "Boolean": Boolean, "String": String, "Enumeration": Integer}   # an Enumeration travels as an Integer
_CATEGORY = {InputError: "logInput", ParameterError: "logParameter", MetalContactError: "logContact",
             ConvergenceError: "logConvergence"}


def check_communication_point(current_time: float, step_size: float, own_time: float) -> None:
    """InputError unless a doStep from `current_time` (s) by `step_size` (s) is one a slave at
    `own_time` (s) can take: finite, a step > 0, at its own time (within 1e-9 relative)."""
    if not (math.isfinite(current_time) and math.isfinite(step_size) and step_size > 0.0):
        raise InputError(f"doStep needs a finite time and a step > 0, got t = {current_time!r} s, "
                         f"step {step_size!r} s")
    if abs(current_time - own_time) > 1e-9 * max(1.0, abs(current_time)):
        raise InputError(f"doStep at t = {current_time!r} s but the FMU is at t = {own_time!r} s")


class GuardedSlave(Fmi2Slave):
    """Fmi2Slave with a value table for inputs/parameters and failure reporting through the FMI log."""

    log_categories = {
        **Fmi2Slave.log_categories,
        "logInput": "Rejected input values (not finite, out of range).",
        "logParameter": "Invalid parameters or parameter set.",
        "logContact": "Seizure: asperity contact pressure at the seizure limit (or smooth surfaces touching).",
        "logConvergence": "Time integration that could not converge.",
        "logInternal": "Unexpected internal errors.",
        "logSetup": "What an instance runs: its parameter set, film theory, cavitation region and gas.",
    }

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._values = {}
        self._starts = {}
        self._initialized = False   # whether initialization has ended (the slave sets it)
        self._host_set = set()      # the variables the host has set since: deliberate values, not echoed starts
        # this FMU's own models/: the library package may have been imported from another FMU
        # (Python caches modules per process) whose folder the host has since deleted
        self.models = Path(self.resources) / "models" if self.resources else None

    def register_value(self, var: Variable) -> None:
        """Register an input or parameter `compressor.interface.Variable` held in the value table."""
        self._values[var.name] = var.start
        self._starts[var.name] = var.start

        def setter(value, name=var.name):
            self._values[name] = value
            if self._initialized:
                self._host_set.add(name)

        causality = Fmi2Causality.input if var.kind == "input" else Fmi2Causality.parameter
        variability = Fmi2Variability.continuous if var.kind == "input" else Fmi2Variability.fixed
        self.register_variable(_TYPES[var.type](
            var.name, causality=causality, variability=variability, description=var.description,
            getter=lambda n=var.name: self._values[n], setter=setter))

    def get_real(self, vrs: Sequence[int]) -> list[float]:
        """pythonfmu's get_real without its per-variable type dispatch: hosts read every output
        after every step (all of them, ~40 % of the adapter's own time per step)."""
        getters = self.__dict__.get("_real_getters")
        if getters is None:   # variables are all registered by now
            getters = self._real_getters = {vr: v.getter for vr, v in self.vars.items() if isinstance(v, Real)}
        try:
            return [float(getters[vr]()) for vr in vrs]
        except KeyError as exc:
            raise TypeError(f"Variable with valueReference={exc.args[0]} is not of type Real!") from None

    def register_output(self, var: Variable, getter: Callable[[], float]) -> None:
        real = Real(var.name, causality=Fmi2Causality.output, description=var.description, getter=getter)
        self.register_variable(real)
        self.__dict__.setdefault("_outputs", []).append((real.value_reference, getter))

    # the FMU's binary keeps a copy of these outputs (runtime.py, fmi2/python_core.c)
    def cached_outputs(self) -> tuple[int, ...]:
        """Value references of the Real outputs whose values the FMU's binary may keep: after each
        exitInitializationMode, doStep and setFMUstate that succeeds it takes `output_values()` in
        one call and answers fmi2GetReal of these from its copy; any other call into the slave (a
        setter above all) makes it ask the getters again until the next of those. So an output may be
        cached if its getter returns what `output_values()` gave until one of those calls: true of
        values that change only in them, and of direct feedthrough, since every setter invalidates
        the copy. Default: every output of `register_output`."""
        return tuple(vr for vr, _ in self.__dict__.get("_outputs", ()))

    def output_values(self) -> Sequence[float]:
        """The current values of `cached_outputs()`, in that order: what their getters return now."""
        return [getter() for _, getter in self.__dict__.get("_outputs", ())]

    def log_error(self, message: object, category: str = "logStatusError") -> None:
        self.log(str(message), Fmi2Status.error, category)

    def log_warning(self, message: object, category: str = "logStatusWarning") -> None:
        self.log(str(message), Fmi2Status.warning, category)

    def report(self, exc: Exception, where: str) -> None:
        """Log an exception with the category of its kind; non-model exceptions as internal errors."""
        category = next((c for t, c in _CATEGORY.items() if isinstance(exc, t)), "logInternal")
        if not isinstance(exc, CompressorError):
            exc = f"internal error ({type(exc).__name__}): {exc}"
        self.log_error(f"{where}: {exc}", category)


class FeedthroughSlave(GuardedSlave):
    """A companion FMU: its outputs are a library function of its inputs (and of a state a subclass
    keeps), read on demand.

    Subclasses give `variables(models)` (their interface table), `build(params)` (the library object
    from the validated parameters), `check(obj)` (raise InputError for unusable inputs) and
    `evaluate(obj)` (the outputs' values: {name: value}), evaluated once for the values and the state
    they are read at (a subclass with a state counts its changes in `_revision`). While the inputs are
    unusable the last valid values are kept.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._table = self.variables(self.models)
        self._last = {}
        for var in self._table:
            if var.kind == "output":
                self._last[var.name] = 0.0
                self.register_output(var, lambda name=var.name: self._output(name))
            else:
                self.register_value(var)
        self._object = None
        self._revision = 0          # the subclass's state changes (a doStep, a restored state)
        self._evaluated_at = None   # (values, revision) of the last evaluation

    def _output(self, name: str) -> float:
        at = (tuple(self._values.values()), self._revision)
        if self._object is not None and at != self._evaluated_at:
            try:
                self.check(self._object)
                self._last = self.evaluate(self._object)
                self._evaluated_at = at
            except (InputError, ValueError, ArithmeticError):   # unusable inputs, a solve that failed: the
                pass                                            # last values; doStep reports it
        return self._last[name]

    def _set_fmu_state(self, state):
        """pythonfmu's restore (each value through its setter), for a state of exactly this slave's
        variables; anything else is refused (False, logged) and the current values stay (pythonfmu's
        own would set an attribute for every unknown key)."""
        names = {var.name for var in self.vars.values()}
        if not isinstance(state, dict) or set(state) != names:
            self.report(InputError("the state's variables are not this FMU's"), "setFMUstate")
            return False
        rebuild = self._object is not None and any(state[var.name] != self._values[var.name]
                                                    for var in self._table if var.kind == "parameter")
        kept = super()._get_fmu_state() if rebuild else None
        super()._set_fmu_state(state)
        self._revision += 1
        if rebuild:   # a state of an instance with other parameters: their library object
            try:
                self._object = self._built()
            except Exception as exc:
                super()._set_fmu_state(kept)
                self.report(exc, "setFMUstate")
                return False
        return True

    def _built(self):
        """The library object of the current parameter values (an Enumeration's value as its item's name)."""
        values = {var.key: var.item_name(self._values[var.name]) if var.type == "Enumeration" else self._values[var.name]
                  for var in self._table if var.key}
        return self.build(load_parameters("table1", models=self.models).with_values(
            {key: value for key, value in values.items() if value is not None}))   # None: table1's own choice

    def exit_initialization_mode(self) -> bool:
        try:
            self._object = self._built()
            self._revision += 1
        except Exception as exc:
            self.report(exc, "initialization")
            return False
        return True

    def do_step(self, current_time: float, step_size: float) -> bool:
        try:
            self.check(self._object)
        except InputError as exc:
            self.report(exc, f"doStep from t = {current_time:.9g} s")
            return False
        return True
