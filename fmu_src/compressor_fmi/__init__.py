"""compressor_fmi: the compressor library as FMI 2.0 co-simulation FMUs.

slaves/ holds the pythonfmu adapters (no physics), guard.py their failure reporting, runtime.py and
fmi2/ the FMU's own binary and its Python side; build.py packs them (`python build_fmu.py`);
cosim_master.py couples the three FMUs. Of this package only `guard`, `runtime` and this file travel inside an FMU.
"""
