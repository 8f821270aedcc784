"""compressor.fmu in a non-Python host (a C program): what a pythonfmu FMU needs there.

pythonfmu's binary calls into libpython without linking it, so a C host must preload libpython;
numpy and the library then come from that interpreter's site-packages. Results must equal fmpy's.
"""
import os
from pathlib import Path
import subprocess
import sysconfig
import zipfile

import numpy as np
from fmpy import read_model_description, simulate_fmu

HOST_SOURCE = Path(__file__).resolve().parents[1] / "examples" / "c_host" / "fmi2_host.c"
LIBPYTHON = os.path.join(sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("INSTSONAME"))


def test_c_host_needs_libpython_and_then_matches_fmpy(fmu_path, tmp_path):
    host = tmp_path / "fmi2_host"
    subprocess.run(["cc", "-O1", "-o", str(host), str(HOST_SOURCE), "-ldl"], check=True)
    unzipped = tmp_path / "fmu"
    zipfile.ZipFile(fmu_path).extractall(unzipped)
    md = read_model_description(fmu_path)
    names = ["crank_speed", "upper_x", "upper_h_min_step"]
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    cmd = [str(host), str(unzipped), md.coSimulation.modelIdentifier, md.guid, "0.004", "0.001"] + \
          [str(vrs[n]) for n in names]
    bare = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert bare.returncode == 3 and "undefined symbol" in bare.stderr
    env = dict(os.environ, LD_PRELOAD=LIBPYTHON)
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
    rows = np.array([[float(v) for v in line.split(",")] for line in done.stdout.split()])
    assert rows.shape == (4, 1 + len(names)), done.stderr[-2000:]
    ref = simulate_fmu(fmu_path, stop_time=0.004, output_interval=0.001)
    for k, name in enumerate(names, start=1):
        np.testing.assert_array_equal(rows[:, k], ref[name][1:])
    # Known, documented limitation: pythonfmu finalises the interpreter in fmi2FreeInstance, and
    # numpy's bundled libgfortran then aborts in its exit handler: the results above are complete.
    assert done.returncode in (0, -6), done.stderr[-2000:]
