"""Host-side workarounds for pythonfmu 0.7.0 binaries in a Python process (fmpy).

Such a process sometimes aborts at interpreter exit ("corrupted double-linked list"), after all its
work is done: when fmpy unloads the binary (dlclose) and also when it stays loaded, in its
exit-time destructors (seen in about half of the test-suite runs, README, deployment). So:
`keep_fmu_libraries_loaded()` removes the unload, and `exit_now(status)` ends the process with its
status but without the interpreter's finalization, once output is flushed and files are closed.
"""
import os
import sys

import fmpy.fmi1


def keep_fmu_libraries_loaded():
    """Make fmpy's FMU.freeLibrary a no-op for this process."""
    fmpy.fmi1._FMU.freeLibrary = lambda self: None


def exit_now(status=0):
    """Flush stdout/stderr and leave with `status`, skipping finalization and C++ destructors."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(int(status))
