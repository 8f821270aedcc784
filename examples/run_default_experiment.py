"""Simulate compressor.fmu's default experiment with fmpy; write the results CSV and an orbit plot.

Outputs are sampled every 0.2 ms (the default experiment's 1 ms, fmpy's cap of 1000 rows, gives
only 20 points per revolution: too coarse for an orbit); the extremes over each sample are in the
*_h_min_step and *_p_max_step outputs either way. Works from any folder: the FMU is found next to
this repository's build (`python build_fmu.py`) unless --fmu names one.

    python examples/run_default_experiment.py [--fmu PATH] [--parameter-set NAME_OR_PATH] [--out DIR]
                                              [--stop-time S]
"""
import math

from fmpy import read_model_description, simulate_fmu
from fmpy.util import write_csv
import matplotlib
import numpy as np

from compressor.plotting import RPM, UM, Orbit, degrees_after_tdc, orbit_panel, plt, save
from compressor.results import last_revolution
from fmu_example import parameter_set_value, setup

matplotlib.use("Agg")   # the scripts write files and open no window

OUTPUT_INTERVAL = 2e-4   # s


def plot_orbits(result, params, label, path):
    """Orbits of the last BDC-to-BDC revolution: upper, lower, and the lower bearing zoomed."""
    last = last_revolution(result["crank_angle_total"])
    angle = degrees_after_tdc(result["crank_angle"][last])
    rpm = np.mean(result["crank_speed"][last]) * RPM
    b = params.bearings
    fig, axes = plt.subplots(1, 3, figsize=(18, 7.4), layout="constrained")
    for ax, bearing, zoom in zip(axes, ("upper", "lower", "lower"), (False, False, True)):
        clearance = getattr(b, f"{bearing}_clearance")
        orbit = Orbit(result[f"{bearing}_x"][last], result[f"{bearing}_y"][last], angle,
                      result[f"{bearing}_h_min_step"][last], clearance,
                      f"{b.model}, c = {clearance * UM:.0f} µm, {rpm:.0f} rpm")
        orbit_panel(ax, [orbit], ["C0"], f"{bearing} bearing{' (zoomed)' if zoom else ''}", zoom=zoom)
    t = result["time"][last]
    fig.suptitle(f"{label}: journal orbits over the last revolution (t = {t[0]:.3f}..{t[-1]:.3f} s), "
                 f"{b.model} bearings, {b.region} film region, {rpm:.0f} rpm")
    return save(fig, path)


def main(argv=None):
    args, fmu, params, out = setup(__doc__.splitlines()[0], "table1", argv,
                                   stop_time_help="simulated time (s; default: the FMU's default experiment)")
    md = read_model_description(str(fmu))
    stop = args.stop_time if args.stop_time is not None else md.defaultExperiment.stopTime
    result = simulate_fmu(str(fmu), stop_time=stop, output_interval=OUTPUT_INTERVAL,
                          start_values={"parameter_set": parameter_set_value(args.parameter_set)})
    csv_path = out / "compressor_default.csv"
    write_csv(str(csv_path), result)
    png_path = plot_orbits(result, params, f"{fmu.name}, parameter set {params.name}", out / "orbits.png")
    t, speed = result["time"], result["crank_speed"]
    last = last_revolution(result["crank_angle_total"])
    print(f"{fmu}: parameter set {args.parameter_set}, {params.bearings.model} bearings, t = {t[0]:g}..{t[-1]:g} s")
    print(f"mean speed (last revolution) {np.mean(speed[last]) * 60 / (2 * math.pi):.1f} rpm")
    for b in ("upper", "lower"):
        print(f"{b}: min film {np.min(result[f'{b}_h_min_step'][last]) * 1e6:.3f} um, "
              f"max film pressure {np.max(result[f'{b}_p_max_step'][last]) / 1e6:.2f} MPa, "
              f"max orbit radius {np.max(np.hypot(result[f'{b}_x'], result[f'{b}_y'])[last]) * 1e6:.2f} um")
    print(f"wrote {csv_path} ({len(t)} rows)")
    print(f"wrote {png_path}")


if __name__ == "__main__":
    main()
