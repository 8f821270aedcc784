"""The real-gas cylinder against the polytrope at the LBP rating point: the p-V diagram and the reeds'
lifts over one revolution, and what the valves change in the bearings' loads (plot + table).

Three cylinders between the same lines (R134a at -23.3 C / 54.4 C, return gas at 32.2 C, the shell at
the suction pressure), each after 0.3 s of running, on the library's native engine:
- "polytrope": the paper's model, p V^1.1 = const between the lines with ideal valves (table1);
- "real gas, ideal valves": the control volume with R134a's table and Annand's heat, ideal valves;
- "real gas, reed valves": lbp_r134a, the reeds of table1's [valves].
Writes cylinder_pv.png (p-V, pressure and lifts against the crank angle) and bearing_loads.md (per
revolution: each bearing's smallest film and largest pressure, the mass flow, the powers). Works from
any folder.

    python examples/real_gas_cylinder.py [--out DIR] [--settle S]
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib
import matplotlib.ticker
import numpy as np

from compressor.declarations import SUMMARY_NAMES
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor.plotting import plt, save

matplotlib.use("Agg")   # the scripts write files and open no window

LBP = load_parameters("lbp_r134a").gas   # the rating point's lines
CASES = {   # name -> (parameter set, changes)
    "polytrope": ("table1", {"gas.suction_pressure": LBP.suction_pressure, "gas.discharge_pressure": LBP.discharge_pressure,
                             "gas.shell_pressure": LBP.suction_pressure}),
    "real gas, ideal valves": ("lbp_r134a", {"valves.model": "ideal"}),
    "real gas, reed valves": ("lbp_r134a", {}),
}
SAMPLE = 1e-5   # s: the revolution's sampling


def one_revolution(name: str, changes: dict, settle: float) -> tuple[dict, dict]:
    """(the last completed revolution's summary row, samples of the next revolution) of a set."""
    model = CompressorModel(load_parameters(name, overrides=changes))
    model.advance_to(settle)
    names = ("crank_angle", "piston_position", "cylinder_pressure", "suction_valve_lift", "discharge_valve_lift",
             "upper_h_min", "lower_h_min", "upper_p_max", "lower_p_max")
    samples = {n: [] for n in names}
    period = 2.0 * math.pi / model.outputs()["crank_speed"]
    for k in range(1, int(period / SAMPLE) + 2):
        model.advance_to(settle + k * SAMPLE)
        out = model.outputs()
        for n in names:
            samples[n].append(out[n])
    row = dict(zip(SUMMARY_NAMES, model.tracker.rows[-1]))
    row.update({k: out[k] for k in ("mass_flow", "indicated_power", "shaft_power", "volumetric_efficiency",
                                    "isentropic_efficiency", "discharge_temperature")})
    volume = [model.system.gas.volume_at(x) for x in samples["piston_position"]]
    return row, {**{n: np.array(v) for n, v in samples.items()}, "volume": np.array(volume)}


def plot(runs: dict, path: Path) -> Path:
    """p-V (log-log), and the pressure and the reeds' lifts against the crank angle."""
    fig = plt.figure(figsize=(11, 9), layout="constrained")
    grid = fig.add_gridspec(2, 2)
    pv, angle, lifts = fig.add_subplot(grid[:, 0]), fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])
    styles = {"polytrope": ("0.4", "--"), "real gas, ideal valves": ("C0", "-"), "real gas, reed valves": ("C3", "-")}
    for label, (_, s) in runs.items():
        color, line = styles[label]
        pv.loglog(s["volume"] * 1e6, s["cylinder_pressure"] / 1e5, color=color, ls=line, label=label)
        degrees = np.degrees(s["crank_angle"])
        order = np.argsort(degrees)
        angle.plot(degrees[order], s["cylinder_pressure"][order] / 1e5, color=color, ls=line, label=label)
        if label == "real gas, reed valves":
            lifts.plot(degrees[order], s["suction_valve_lift"][order] * 1e3, "C0", label="suction reed")
            lifts.plot(degrees[order], s["discharge_valve_lift"][order] * 1e3, "C3", label="discharge reed")
    for line in (LBP.suction_pressure, LBP.discharge_pressure):
        pv.axhline(line / 1e5, color="0.7", lw=0.8)
        angle.axhline(line / 1e5, color="0.7", lw=0.8)
    for axis, ticks in ((pv.xaxis, (0.2, 0.5, 1, 2, 5)), (pv.yaxis, (1, 2, 5, 10, 15))):
        axis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        axis.set_ticks(ticks)
    pv.set_xlabel("cylinder volume (cm3)")
    pv.set_ylabel("cylinder pressure (bar)")
    pv.legend()
    angle.set_ylabel("cylinder pressure (bar)")
    angle.legend(fontsize=8)
    lifts.set_ylabel("reed lift (mm)")
    lifts.set_xlabel("crank angle (deg, 0 = top dead centre)")
    lifts.legend()
    for ax in (pv, angle, lifts):
        ax.grid(alpha=0.3, which="both")
    for ax in (angle, lifts):
        ax.set_xlim(0, 360)
        ax.set_xticks(range(0, 361, 60))
    fig.suptitle("Table 1 compressor at the R134a LBP point: real gas and reeds against the polytrope")
    return save(fig, path)


def table(runs: dict) -> str:
    """The bearings' per-revolution extremes and the cylinder's figures, and each against the polytrope."""
    base = runs["polytrope"][0]
    lines = ["| cylinder | peak cylinder pressure (bar) | upper h_min (um) | upper p_max (MPa) | lower h_min (um) "
             "| lower p_max (MPa) | mass flow (kg/h) | indicated power (W) | shaft power (W) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for label, (row, samples) in runs.items():
        cells = [f"{np.max(samples['cylinder_pressure']) / 1e5:.2f}"]
        for key, scale in (("upper_h_min", 1e6), ("upper_p_max", 1e-6), ("lower_h_min", 1e6), ("lower_p_max", 1e-6)):
            change = "" if label == "polytrope" else f" ({row[key] / base[key] - 1:+.1%})"
            cells.append(f"{row[key] * scale:.3f}{change}")
        cells += [f"{row['mass_flow'] * 3600:.3f}", f"{row['indicated_power']:.1f}", f"{row['shaft_power']:.1f}"]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out", help="output folder (default: ./out)")
    parser.add_argument("--settle", type=float, default=0.3, help="running time before the revolution drawn (s)")
    args = parser.parse_args(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    runs = {label: one_revolution(name, changes, args.settle) for label, (name, changes) in CASES.items()}
    png = plot(runs, out / "cylinder_pv.png")
    text = table(runs)
    (out / "bearing_loads.md").write_text(text)
    print(text)
    print(f"wrote {png}")
    print(f"wrote {out / 'bearing_loads.md'}")


if __name__ == "__main__":
    main()
