"""Hostile FMI call sequences against an FMU, one per process, reported as JSON.

    python fmi_sequences.py FMU SEQUENCE

prints {"statuses": [...], "log": [[status, category, message], ...], "values": {...}} where
statuses are the FMI statuses of the sequence's calls in order (None for a NULL from
fmi2Instantiate). A crash of the FMU ends the process without a report: the test fails.
"""
from ctypes import byref, c_char, c_double, c_int, c_size_t, c_uint, c_void_p, create_string_buffer
import json
import math
from pathlib import Path
import sys
import tempfile
import urllib.parse

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy


HEADER = 16   # of a serialized state: magic, mode, last successful time (fmi2_entry.c serial_header)


class Host:
    """A host that records the status of every call instead of stopping at the first failure."""

    def __init__(self, path, folder=None):
        self.md = read_model_description(path)
        self.folder = extract(path, unzipdir=folder)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.folder,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="hostile")
        self.log, self.statuses = [], []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(
            lambda env, name, status, category, message: self.log.append([status, category.decode(), message.decode()]))
        self.callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self.callbacks.freeMemory = defaultCallbacks.freeMemory
        addLoggerProxy(byref(self.callbacks))
        self.c = None

    def uri(self, form="file:///"):
        path = Path(self.folder, "resources").as_posix()
        return {"file:///": "file://" + urllib.parse.quote(path), "file:/": "file:" + path,
                "localhost": "file://localhost" + path, "plain": path}[form]

    def instantiate(self, uri=None, guid=None):
        self.c = self.fmu.fmi2Instantiate(b"hostile", 1, (guid or self.md.guid).encode(),
                                          (uri or self.uri()).encode(), byref(self.callbacks), 0, 0)
        self.statuses.append(None if not self.c else 0)
        return bool(self.c)

    def call(self, name, *args):
        try:
            status = getattr(self.fmu, name)(self.c, *args)
        except FMICallException as exc:
            status = exc.status
        self.statuses.append(status)
        return status

    def get_real(self, names_or_vrs):
        vrs = [self.vr.get(n, n) for n in names_or_vrs]
        values = (c_double * len(vrs))()
        self.call("fmi2GetReal", (c_uint * len(vrs))(*vrs), len(vrs), values)
        return list(values)

    def set_real(self, names_or_vrs, values):
        vrs = [self.vr.get(n, n) for n in names_or_vrs]
        return self.call("fmi2SetReal", (c_uint * len(vrs))(*vrs), len(vrs), (c_double * len(vrs))(*values))

    def get_boolean(self, names):
        vrs = [self.vr[n] for n in names]
        return self.call("fmi2GetBoolean", (c_uint * len(vrs))(*vrs), len(vrs), (c_int * len(vrs))())

    def init(self):
        self.instantiate()
        self.call("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0)
        self.call("fmi2EnterInitializationMode")
        self.call("fmi2ExitInitializationMode")

    def step(self, t, h=1e-3):
        return self.call("fmi2DoStep", c_double(t), c_double(h), 1)

    def end(self):
        self.call("fmi2Terminate")
        self.fmu.fmi2FreeInstance(self.c)


def unknown_reference_twice_then_step(h):
    h.init()
    h.get_real([9999])
    h.get_real([9999])
    h.step(0.0)
    h.end()


def wrong_types(h):
    h.init()
    h.get_real(["use_torque_input"])           # a Boolean read as Real
    h.get_boolean(["upper_h_min"])             # a Real read as Boolean
    h.set_real(["upper_h_min"], [1.0])         # an output
    h.step(0.0)
    h.end()


def fixed_parameter_after_initialisation(h):
    h.init()
    h.set_real(["upper_clearance"], [9e-6])
    h.values = {"upper_clearance": h.get_real(["upper_clearance"])[0]}
    h.step(0.0)
    h.end()


def calls_out_of_order(h):
    h.instantiate()
    h.step(0.0)                                 # before initialisation
    h.call("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0)
    h.call("fmi2EnterInitializationMode")
    h.call("fmi2ExitInitializationMode")
    h.call("fmi2ExitInitializationMode")        # twice
    h.step(0.0)
    h.call("fmi2Terminate")
    h.step(1e-3)                                # after terminate
    h.fmu.fmi2FreeInstance(h.c)


def many_errors_then_a_run(h, count="100"):
    """`count` refused calls (getReal of an unknown value reference), then 5 steps."""
    h.init()
    for _ in range(int(count)):
        h.get_real([9999])
    h.statuses = h.statuses[:4]
    for k in range(5):
        h.step(k * 1e-3)
    h.values = dict(zip(["upper_h_min", "crank_speed"], h.get_real(["upper_h_min", "crank_speed"])))
    h.end()


def _state_bytes(h, payload):
    return (c_char * len(payload)).from_buffer_copy(payload)


def bad_state_bytes(h):
    """Garbage, a header of another kind, a valid header with undecodable bytes, a decodable state
    that does not fit: each refused, and the instance steps on from where it was."""
    h.init()
    h.step(0.0)
    state = c_void_p()
    h.call("fmi2GetFMUstate", byref(state))
    size = c_size_t()
    h.call("fmi2SerializedFMUstateSize", state, byref(size))
    good = create_string_buffer(size.value)
    h.call("fmi2SerializeFMUstate", state, good, size)
    header = bytes(good.raw[:HEADER])
    before = h.get_real(["upper_x"])
    for payload in (b"garbage!garbage!", b"\0" * 4 + good.raw[4:], header + b"\xff\xfe{not json",
                    header + b'{"values": {}, "out": {}}'):
        restored = c_void_p()
        if h.call("fmi2DeSerializeFMUstate", _state_bytes(h, payload), len(payload), byref(restored)) == 0:
            h.call("fmi2SetFMUstate", restored)
            h.call("fmi2FreeFMUstate", byref(restored))
    h.values = {"unchanged": h.get_real(["upper_x"]) == before}
    h.call("fmi2FreeFMUstate", byref(state))
    h.step(1e-3)
    h.end()


def _serialized(h):
    """The bytes of a serialized state of the instance now."""
    state, size = c_void_p(), c_size_t()
    h.call("fmi2GetFMUstate", byref(state))
    h.call("fmi2SerializedFMUstateSize", state, byref(size))
    data = create_string_buffer(size.value)
    h.call("fmi2SerializeFMUstate", state, data, size)
    h.call("fmi2FreeFMUstate", byref(state))
    return data.raw


def foreign_state(h):
    """A state that decodes but holds other variables (and an attribute of the slave): refused,
    and the instance steps on."""
    h.init()
    h.step(0.0)
    payload = _serialized(h)[:HEADER] + b'{"_object": 5, "unknown": 1}'
    restored = c_void_p()
    h.call("fmi2DeSerializeFMUstate", _state_bytes(h, payload), len(payload), byref(restored))
    h.call("fmi2SetFMUstate", restored)
    h.call("fmi2FreeFMUstate", byref(restored))
    h.step(1e-3)
    h.end()


def nan_state(h):
    """A serialized state of this instance with a NaN in the journal positions: refused, and the
    instance steps on from where it was."""
    h.init()
    h.step(0.0)
    data = _serialized(h)
    state = json.loads(data[HEADER:])
    state["model"]["integrator"]["x"][1] = math.nan
    payload = data[:HEADER] + json.dumps(state).encode()
    before = h.get_real(["upper_x"])
    restored = c_void_p()
    h.call("fmi2DeSerializeFMUstate", _state_bytes(h, payload), len(payload), byref(restored))
    h.call("fmi2SetFMUstate", restored)
    h.call("fmi2FreeFMUstate", byref(restored))
    h.values = {"unchanged": h.get_real(["upper_x"]) == before}
    h.step(1e-3)
    h.end()


def resource_locations(h):
    """Every legal URI form of the resources folder (this one has a space, so percent-encoding
    matters), then a missing folder and a remote host: NULL with a message, never a crash."""
    for form in ("file:///", "file:/", "localhost", "plain"):
        if h.instantiate(h.uri(form)):
            h.fmu.fmi2FreeInstance(h.c)
    h.instantiate("file:///no/such/folder")
    h.instantiate("file://elsewhere/" + h.uri("plain"))
    h.instantiate(guid="{00000000-0000-0000-0000-000000000000}")


def state_size_over_time(h):
    """The serialized state's size at 0.05 s and at 1 s."""
    h.init()
    sizes = {}
    t = 0.0
    for stop in (0.05, 1.0):
        while t < stop - 1e-12:
            h.step(t, 0.01)
            t += 0.01
        state, size = c_void_p(), c_size_t()
        h.call("fmi2GetFMUstate", byref(state))
        h.call("fmi2SerializedFMUstateSize", state, byref(size))
        sizes[str(stop)] = size.value
        h.call("fmi2FreeFMUstate", byref(state))
    h.end()
    h.statuses = sorted(set(h.statuses), key=str)
    h.values = sizes


def two_builds(h, other_path):
    """This build, another build of the same FMU while this one is freed, this one again; then the
    other while this one lives: refused. `values` holds each run's final upper_x."""
    other = Host(other_path)
    other.log, other.statuses = h.log, h.statuses
    runs = []
    for host in (h, other, h):
        host.init()
        host.step(0.0, 0.01)
        runs.append(host.get_real(["upper_x"])[0])
        host.log.append([0, "run", f"end of run {len(runs)}"])
        host.end()
    h.init()
    other.instantiate()
    h.end()
    h.values = {"runs": runs}


SEQUENCES = {f.__name__: f for f in (unknown_reference_twice_then_step, wrong_types, fixed_parameter_after_initialisation,
                                     calls_out_of_order, many_errors_then_a_run, bad_state_bytes, resource_locations,
                                     state_size_over_time, two_builds, foreign_state, nan_state)}

if __name__ == "__main__":
    with tempfile.TemporaryDirectory(prefix="fmu with space ") as tmp:
        host = Host(sys.argv[1], folder=tmp)
        host.values = {}
        SEQUENCES[sys.argv[2]](host, *sys.argv[3:])
        print(json.dumps({"statuses": host.statuses, "log": host.log, "values": host.values}))
