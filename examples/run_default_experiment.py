"""Simulate compressor.fmu's default experiment with fmpy; write the results CSV and an orbit plot.

Outputs are sampled every 0.2 ms (the default experiment's 1 ms, fmpy's cap of 1000 rows, gives
only 20 points per revolution: too coarse for an orbit); the extremes over each sample are in the
*_h_min_step and *_p_max_step outputs either way.

    python examples/run_default_experiment.py [--fmu compressor.fmu] [--out out]
"""
import argparse
import math
from pathlib import Path
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.util import write_csv  # noqa: E402
sys.path.insert(0, str(Path(__file__).resolve().parent))
from fmpy_host import exit_now, keep_fmu_libraries_loaded  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default="compressor.fmu")
    parser.add_argument("--out", default="out")
    args = parser.parse_args(argv)
    keep_fmu_libraries_loaded()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    md = read_model_description(args.fmu)
    result = simulate_fmu(args.fmu, output_interval=2e-4)
    write_csv(str(out / "compressor_default.csv"), result)
    clearance = {v.name: float(v.start) for v in md.modelVariables if v.name.endswith("_clearance")}
    t = result["time"]
    speed = result["crank_speed"]
    last = t > t[-1] - 2 * math.pi / speed[-1]
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    for ax, bearing in zip(axes, ("upper", "lower")):
        c = clearance[f"{bearing}_clearance"] * 1e6
        ax.plot(result[f"{bearing}_x"][last] * 1e6, result[f"{bearing}_y"][last] * 1e6)
        ax.add_patch(plt.Circle((0, 0), c, fill=False, ls="--", color="grey"))
        ax.set(title=f"{bearing} bearing orbit, last revolution", xlabel="x (um)", ylabel="y (um)",
               xlim=(-1.1 * c, 1.1 * c), ylim=(-1.1 * c, 1.1 * c), aspect="equal")
    fig.tight_layout()
    fig.savefig(out / "orbits.png", dpi=100)
    print(f"{out / 'compressor_default.csv'}: {len(t)} rows, t = {t[0]:g}..{t[-1]:g} s")
    print(f"{out / 'orbits.png'}")
    print(f"mean speed (last revolution) {np.mean(speed[last]) * 60 / (2 * math.pi):.1f} rpm")
    for b in ("upper", "lower"):
        print(f"{b}: min film {np.min(result[f'{b}_h_min_step'][last]) * 1e6:.3f} um, "
              f"max film pressure {np.max(result[f'{b}_p_max_step'][last]) / 1e6:.2f} MPa, "
              f"max orbit radius {np.max(np.hypot(result[f'{b}_x'], result[f'{b}_y'])[last]) * 1e6:.2f} um")


if __name__ == "__main__":
    main()
    exit_now(0)   # pythonfmu binaries can abort the interpreter at exit (fmpy_host)
