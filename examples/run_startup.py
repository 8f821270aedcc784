"""Switch the compressor on from rest through compressor.fmu: speed, film parameter h_min/sigma,
asperity contact force and contact work of both bearings against time (plot + CSV).

The default case is the bundled `startup` set: pressures equalized at 4 bar, the journals resting
on their asperities under the preload; the motor's start winding accelerates the crank, the films
lift the journals off their asperities within the first revolutions, and the compressor runs up
to speed. `--parameter-set stall` starts against the full pressure difference instead: the crank
stalls in the compression stroke and rocks on the gas; as the gas leaks past the piston the motor
creeps it forward on its asperities, and after ~11 s over top dead centre. Works from any
folder; the FMU is this repository's build (`python build_fmu.py`) unless --fmu names one.

    python examples/run_startup.py [--fmu PATH] [--parameter-set NAME_OR_PATH] [--out DIR] [--stop-time S]
"""

from fmpy import simulate_fmu
from fmpy.util import write_csv
import matplotlib
import numpy as np

from compressor.plotting import RPM, plt, save
from fmu_example import parameter_set_value, setup

matplotlib.use("Agg")   # the scripts write files and open no window

OUTPUT_INTERVAL = 1e-3   # s: the extremes over each interval are in the *_film_parameter outputs
COLUMNS = ("crank_speed", *(f"{b}_{k}" for b in ("upper", "lower")
                           for k in ("film_parameter", "contact_force", "contact_work", "friction_torque")))


def plot_startup(result, label, path):
    """Speed, film parameter, contact force and contact work of both bearings against time."""
    t = result["time"]
    fig, axes = plt.subplots(4, 1, figsize=(10, 11), sharex=True, layout="constrained")
    axes[0].plot(t, result["crank_speed"] * RPM, "k")
    axes[0].set_ylabel("crank speed (rpm)")
    for bearing, color in (("upper", "C0"), ("lower", "C3")):
        axes[1].plot(t, result[f"{bearing}_film_parameter"], color, label=f"{bearing} bearing")
        axes[2].plot(t, result[f"{bearing}_contact_force"], color)
        axes[3].plot(t, result[f"{bearing}_contact_work"] * 1e3, color)
    axes[1].axhline(3.0, color="0.5", ls=":", lw=1)
    axes[1].text(t[-1], 3.0, " h/σ = 3", va="bottom", ha="right", color="0.4")
    axes[1].set_yscale("log")
    axes[1].set_ylabel("film parameter h_min/σ (1)")
    axes[1].legend()
    axes[2].set_ylabel("asperity contact force (N)")
    axes[3].set_ylabel("asperity friction work (mJ)")
    axes[3].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(label)
    return save(fig, path)


def main(argv=None):
    args, fmu, params, out = setup(__doc__.splitlines()[0], "startup", argv, stop_time=0.6)
    result = simulate_fmu(str(fmu), stop_time=args.stop_time, output_interval=OUTPUT_INTERVAL,
                          start_values={"parameter_set": parameter_set_value(args.parameter_set)}, output=["crank_speed", *COLUMNS[1:]])
    csv_path = out / f"{params.name}.csv"
    write_csv(str(csv_path), result)
    png_path = plot_startup(result, f"{fmu.name}, parameter set {params.name}", out / f"{params.name}.png")
    speed = result["crank_speed"]
    print(f"{fmu}: parameter set {params.name}, t = 0..{result['time'][-1]:g} s")
    print(f"final speed {speed[-1] * RPM:.0f} rpm (largest {np.max(speed) * RPM:.0f} rpm)")
    for b in ("upper", "lower"):
        lifted = np.nonzero(result[f"{b}_contact_force"] == 0.0)[0]
        when = f"off its asperities from t = {result['time'][lifted[0]]:.3f} s" if len(lifted) else "on its asperities throughout"
        print(f"{b}: {when}; smallest h/sigma {np.min(result[f'{b}_film_parameter']):.3g}, "
              f"contact work {result[f'{b}_contact_work'][-1] * 1e3:.3g} mJ")
    print(f"wrote {csv_path} ({len(speed)} rows)")
    print(f"wrote {png_path}")


if __name__ == "__main__":
    main()
