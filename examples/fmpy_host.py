"""Host-side workaround for pythonfmu 0.7.0 binaries under fmpy: keep them loaded.

A process that unloaded such a binary (fmpy's freeInstance calls dlclose) sometimes aborts at
interpreter exit with "corrupted double-linked list" after all its work is done (README,
deployment). The scripts here call `keep_fmu_libraries_loaded()` first so that they exit cleanly.
"""
import fmpy.fmi1


def keep_fmu_libraries_loaded():
    """Make fmpy's FMU.freeLibrary a no-op for this process."""
    fmpy.fmi1._FMU.freeLibrary = lambda self: None
