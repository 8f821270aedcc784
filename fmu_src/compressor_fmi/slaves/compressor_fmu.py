"""FMI 2.0 co-simulation adapter (pythonfmu) over the compressor library: no physics here.

Inputs, parameters and outputs are those of `compressor.interface`. The model is built in
exitInitializationMode from the bundled parameter set named by `parameter_set`, modified by every
FMU parameter whose value differs from its start value. Each doStep integrates the library model
with internal adaptive Newmark steps to the end of the communication step, inputs held constant.

Nothing here raises (see `compressor_fmi.guard`): a failure is logged in its own category with the value in
the message. A failed initialisation is fmi2Error. A step that cannot be done (contact, no
convergence, a bad input) is fmi2Discard with the last valid outputs and state in place; one after
which that state could not be restored is fmi2Error. The saved FMU state has a fixed size: it holds
the revolution in progress, not the completed ones (the FMU does not output them).
"""
from __future__ import annotations

from dataclasses import fields
from operator import itemgetter
from typing import Any

from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

from compressor import __version__
from compressor.errors import InputError, ParameterError
from compressor.interface import inputs, outputs, parameters
from compressor.model import CompressorModel
from compressor.system import Inputs
from compressor.parameters import load_parameters
from compressor_fmi.guard import GuardedSlave, check_communication_point


def _fmu_name(problem, fmu_parameters):
    """A parameter problem with the FMU parameter name in front of the parameter-set key."""
    for var in fmu_parameters:
        if any(problem.startswith(key + ":") for key in (var.key, *var.also) if key):
            return f"{var.name} ({problem})"
    return problem


class compressor(GuardedSlave):  # noqa: N801 - the class name is the FMU's modelIdentifier
    author = "compressor-fmu developers"
    description = ("Hermetic reciprocating compressor: piston-rod-crank multibody model, finite-element "
                   "shaft and short, long or finite-length journal-bearing films, Newmark predictor-corrector")
    version = __version__
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3, tolerance=1e-6)

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)   # pythonfmu names the model after the class
        table1 = load_parameters("table1", models=self.models)   # start values, read once
        self._parameters = parameters(table1)
        for var in inputs(table1) + self._parameters:
            self.register_value(var)
        self._out = {var.name: 0.0 for var in outputs()}
        for var in outputs():
            self.register_output(var, lambda n=var.name: self._out[n])
        self._out_values = itemgetter(*self._out)   # all outputs, in the order registered
        self._input_names = tuple(field.name for field in fields(Inputs))
        self._model = None
        self._set_inputs = {}   # the input values of the chosen parameter set, once the model is built
        self._failure = None
        self._tolerance = None
        self._start_time = 0.0
        self._warned = set()   # the inputs already warned about for leaving their plausible range

    # ------------------------------------------------------------------ model set-up
    def _build_model(self):
        """The library model for the current parameters: the named set, changed FMU parameters applied
        (an Enumeration's value as the name of its item)."""
        params = load_parameters(self._values["parameter_set"], models=self.models)
        changes, problems = {}, []
        for var in self._parameters:
            value = self._values[var.name]
            if not var.key or value == self._starts[var.name]:
                continue
            if var.type == "Enumeration":
                try:
                    value = var.item_name(value)
                except ValueError as exc:
                    problems.append(f"{var.name} ({var.key}: {exc})")
                    continue
            changes.update({key: value for key in (var.key, *var.also)})
        if problems:
            raise ParameterError(problems, source=params.name)
        if self._tolerance:
            changes["integrator.tolerance"] = float(self._tolerance)
        try:
            params = params.with_values(changes)
        except ParameterError as exc:
            raise ParameterError([_fmu_name(p, self._parameters) for p in exc.problems], source=exc.source) from exc
        model = CompressorModel(params, t0=self._start_time, keep_revolutions=1)   # memory flat over a long run
        self._set_inputs = dict(vars(model.inputs))   # the chosen set's own input values
        gas = (f"gas 'real' ({params.gas.refrigerant}, {params.valves.model} valves)" if params.gas.model == "real"
               else "gas 'polytropic'")
        self.log(f"parameter set {params.name!r} ({self._values['parameter_set']}), film theory "
                 f"{params.bearings.model!r}, cavitation region {params.bearings.region!r}, {gas}, {model.engine} engine",
                 Fmi2Status.ok, "logSetup")
        return model

    def _apply_inputs(self):
        """FMU inputs (and the two use_*_input parameters, same names) onto the model. One still at its
        start value (table1's) that the host has not set since initialization takes the chosen parameter
        set's own value, as an unchanged FMU parameter does: a set's preload and line pressures are not
        replaced by table1's start values that a host echoes before initialization; a value the host sets
        later (a cycle moving the pressures) is taken even where it equals them."""
        inp, values, starts, own, host_set = (self._model.inputs, self._values, self._starts, self._set_inputs,
                                              self._host_set)
        for name in self._input_names:
            value = values[name]
            setattr(inp, name, value if value != starts[name] or name in host_set else own[name])

    def setup_experiment(self, start_time: float | None, stop_time: float | None, tolerance: float | None) -> None:
        # the host's tolerance, when it gives one, sets the corrector tolerance (fmpy passes the
        # DefaultExperiment's 1e-6); without one the parameter set's integrator.tolerance holds
        self._start_time = start_time if start_time is not None else 0.0
        self._tolerance = tolerance

    def exit_initialization_mode(self) -> bool:
        try:
            self._model = self._build_model()
            if self._model.kernel_problem:
                self.log_warning(self._model.kernel_problem)
            self._apply_inputs()
            self._model.inputs.check()
            self._model.reset()
            self._out = self._model.outputs()
            self._failure = None
            self._initialized = True
        except Exception as exc:   # reported, never raised: fmi2Error with the reason logged
            self._failure = str(exc)
            self.report(exc, "initialization")
            return False
        return True

    def output_values(self) -> tuple[float, ...]:
        """Every output, in the order registered (cached_outputs): what the getters return now."""
        return self._out_values(self._out)

    # ------------------------------------------------------------------ stepping
    def do_step(self, current_time: float, step_size: float) -> bool | Fmi2Status:
        if self._model is None or self._failure:
            self.log_error(f"doStep refused: the instance is unusable ({self._failure or 'not initialised'})")
            return Fmi2Status.error
        saved = None
        try:
            saved = self._model.snapshot()
            check_communication_point(current_time, step_size, self._model.time)
            self._apply_inputs()
            self._warn_implausible(current_time)
            self._model.advance_to(current_time + step_size)
            self._out = self._model.outputs()
            return True
        except Exception as exc:
            try:
                if saved is not None:
                    self._model.restore(saved)
            except Exception as restore:  # keep going: the report below says what failed first
                self._failure = f"could not restore the state after a failed step: {restore}"
            self.report(exc, f"doStep from t = {current_time!r} s, step {step_size!r} s")
            return Fmi2Status.error if self._failure else False

    def _warn_implausible(self, t):
        """Log a warning, once per input, for an input in use outside its plausible range."""
        for name, text in self._model.inputs.implausible().items():
            if name not in self._warned:
                self._warned.add(name)
                self.log_warning(f"t = {t!r} s: {text}; it runs on, warned once", "logInput")

    # ------------------------------------------------------------------ whole-state save/restore
    def _get_fmu_state(self):
        return {"values": dict(self._values), "host_set": sorted(self._host_set), "out": dict(self._out),
                "failure": self._failure,
                "model": self._model.get_state(with_history=False) if self._model is not None else None,
                "start_time": self._start_time, "tolerance": self._tolerance}

    def _set_fmu_state(self, state):
        """Restore a state of `_get_fmu_state`; one that does not fit this FMU is refused (False,
        logged) and the current state stays."""
        try:
            values, out = dict(state["values"]), dict(state["out"])
            if set(values) != set(self._values) or set(out) != set(self._out):
                raise InputError("the state's variables are not this FMU's")
            host_set = set(state.get("host_set", ()))
            if not host_set <= set(values):
                raise InputError("the state's variables are not this FMU's")
            kept = (self._values, self._start_time, self._tolerance, self._host_set)
            self._values, self._host_set = values, host_set
            self._start_time, self._tolerance = state["start_time"], state["tolerance"]
            try:
                # the model depends on the parameters and the tolerance, not on the (continuous) inputs
                model = self._model
                if state["model"] is not None:
                    if (model is None or self._tolerance != kept[2]
                            or any(values[v.name] != kept[0][v.name] for v in self._parameters)):
                        model = self._build_model()
                    model.set_state(state["model"])
            except Exception:
                self._values, self._start_time, self._tolerance, self._host_set = kept
                raise
            self._model, self._out, self._failure = model, out, state["failure"]
            return True
        except Exception as exc:
            self.report(exc if isinstance(exc, InputError) else InputError(f"not a state of this FMU: {exc!r}"),
                        "setFMUstate")
            return False
