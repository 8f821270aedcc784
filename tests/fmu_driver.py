"""Drive compressor.fmu step by step in this process and print a JSON report (statuses, log, outputs).

Tests that must survive a crash of the FMU run this in a subprocess:
    python fmu_driver.py FMU '{"start": {...}, "inputs": {...}, "steps": N, "step": h}'
"start" values are set before initialisation, "inputs" after it, before the first doStep.
"""
from ctypes import byref
import json
import sys

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy
from fmpy.simulation import apply_start_values


def run(path, settings):
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="probe")
    log = []

    def logger(env, name, status, category, message):
        log.append([status, category.decode(), message.decode()])

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = defaultCallbacks.allocateMemory
    callbacks.freeMemory = defaultCallbacks.freeMemory
    addLoggerProxy(byref(callbacks))   # the logger is variadic: fmpy's proxy formats the message
    report = {"init": 0, "steps_done": 0, "step_status": 0}
    fmu.instantiate(callbacks=callbacks, loggingOn=True)
    apply_start_values(fmu, md, settings.get("start", {}))
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    try:
        fmu.exitInitializationMode()
    except FMICallException as exc:
        report["init"] = exc.status
    apply_start_values(fmu, md, settings.get("inputs", {}))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    t, h = 0.0, settings.get("step", 1e-3)
    for _ in range(settings.get("steps", 1)):
        try:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        except FMICallException as exc:
            report["step_status"] = exc.status
            break
        t += h
        report["steps_done"] += 1
    names = settings.get("outputs", ["upper_h_min", "crank_speed", "upper_eccentricity"])
    report["outputs"] = dict(zip(names, fmu.getReal([vrs[n] for n in names])))
    report["time"] = t
    fmu.terminate()
    fmu.freeInstance()
    report["log"] = log
    report["freed"] = True
    return report


if __name__ == "__main__":
    print(json.dumps(run(sys.argv[1], json.loads(sys.argv[2]))))
