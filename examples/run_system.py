"""Run the system compressor + motor + cylinder two ways and compare with the standalone compressor.

    python examples/run_system.py [--stop 0.2] [--step 1e-4] [--study] [--out out/system]

1. compressor_system.ssp with fmpy's SSP runner (its own fixed-step Jacobi loop);
2. the Gauss-Seidel master of compressor_hosts.cosim_master (rollback on rejected steps);
3. compressor.fmu alone, driven by the same motor curve and gas cycle internally.
Writes the three results as CSV, a comparison plot, and prints the per-revolution agreement.
--study adds the communication-step table (1e-5 .. 1e-3 s) of the README (slow: minutes).
Needs the FMUs and the SSP built first: python build_fmu.py.
"""
import argparse
import math
from pathlib import Path

from fmpy import simulate_fmu
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd
from fmpy.util import write_csv
import matplotlib
import numpy as np

from compressor.parameters import load_parameters
from compressor.plotting import UM, plt, save
from compressor.results import last_revolution_summary
from compressor_hosts.cosim_master import RECORDED, GaussSeidelMaster

matplotlib.use("Agg")   # the scripts write files and open no window

ROOT = Path(__file__).resolve().parents[1]
STUDY_STEPS = (1e-5, 3e-5, 1e-4, 3e-4, 1e-3)


def fmu(name):
    return str(ROOT / f"{name}.fmu")


def standalone(stop):
    """The compressor alone with its internal motor curve and gas cycle, sampled every 1e-5 s."""
    return simulate_fmu(fmu("compressor"), stop_time=stop, output_interval=1e-5, output=list(RECORDED))


def coupled(stop, step):
    system = GaussSeidelMaster(fmu("compressor"), fmu("motor"), fmu("cylinder"))
    try:
        return system.run(stop, step), system.rejected
    finally:
        system.free()


def run_ssp(stop, step):
    ssp = str(ROOT / "compressor_system.ssp")
    parameters = read_ssd(ssp).system.parameterBindings[0].parameterValues[0]
    return simulate_ssp(ssp, stop_time=stop, step_size=step, parameter_set=parameters)


def errors(result, reference):
    a, b = last_revolution_summary(result), last_revolution_summary(reference)
    return {k: a[k] / b[k] - 1.0 for k in a}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=0.2)
    parser.add_argument("--step", type=float, default=1e-4)
    parser.add_argument("--study", action="store_true")
    parser.add_argument("--out", default="out/system")
    args = parser.parse_args(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    alone = standalone(args.stop)
    master, rejected = coupled(args.stop, args.step)
    ssp = run_ssp(args.stop, args.step)
    write_csv(str(out / "standalone.csv"), alone)
    write_csv(str(out / "master.csv"), master)
    write_csv(str(out / "ssp.csv"), ssp)
    err = errors(master, alone)
    print(f"master (Gauss-Seidel, {args.step:g} s, {rejected} rejected steps) vs standalone, last revolution: "
          + ", ".join(f"{k} {v * 100:+.3f} %" for k, v in err.items()))
    speed_ssp = np.mean(ssp["compressor.crank_speed"][ssp["time"] > args.stop / 2])
    speed_alone = np.mean(alone["crank_speed"][alone["time"] > args.stop / 2])
    print(f"SSP runner (Jacobi, {args.step:g} s): mean speed {speed_ssp * 30 / math.pi:.1f} rpm "
          f"vs standalone {speed_alone * 30 / math.pi:.1f} rpm")
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for res, label, prefix in ((alone, "standalone", ""), (master, "master", ""), (ssp, "SSP", "compressor.")):
        axes[0].plot(res["time"], res[prefix + "crank_speed"] * 30 / math.pi, label=label)
        axes[1].plot(res["time"], res[prefix + "upper_h_min_step"] * 1e6, label=label)
        late = res["time"] > args.stop - 0.021
        axes[2].plot(res[prefix + "upper_x"][late] * 1e6, res[prefix + "upper_y"][late] * 1e6, label=label)
    bearings = load_parameters("table1").bearings   # the FMUs' default set
    clearance = bearings.upper_clearance * UM
    axes[2].add_patch(plt.Circle((0.0, 0.0), clearance, fill=False, ls="--", color="0.35"))
    axes[2].text(0.0, -clearance, f"clearance {clearance:.0f} µm", ha="center", va="bottom", fontsize=8, color="0.35")
    axes[0].set(xlabel="time (s)", ylabel="speed (rpm)")
    axes[1].set(xlabel="time (s)", ylabel="upper min film over step (µm)")
    axes[2].set(xlabel="x (µm)", ylabel="y (µm)", aspect="equal", xlim=(-1.1 * clearance, 1.1 * clearance),
                ylim=(-1.1 * clearance, 1.1 * clearance),
                title=f"upper orbit, last revolution (table1: {bearings.model}, c = {clearance:.0f} µm)")
    for ax in axes:
        ax.legend()
        ax.grid(True, alpha=0.35)
    fig.tight_layout()
    written = [out / "standalone.csv", out / "master.csv", out / "ssp.csv", save(fig, out / "system.png")]
    if args.study:
        lines = ["| communication step | h_min error | p_max error | mean speed error | rejected |", "|---|---|---|---|---|"]
        for step in STUDY_STEPS:
            res, rej = coupled(args.stop, step)
            e = errors(res, alone)
            lines.append(f"| {step:g} s | {e['upper_h_min'] * 100:+.3f} % | {e['upper_p_max'] * 100:+.2f} % | "
                         f"{e['mean_speed'] * 100:+.4f} % | {rej} |")
        (out / "communication_step_study.md").write_text("\n".join(lines) + "\n")
        written.append(out / "communication_step_study.md")
        print("\n".join(lines))
    print(f"wrote {', '.join(p.name for p in written)} to {out}")


if __name__ == "__main__":
    main()
