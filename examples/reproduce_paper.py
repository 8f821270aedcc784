"""Reproduce the paper's Figs. 4-7 with the library model; write PNG + CSV and a claims table.

    python examples/reproduce_paper.py [--out out/paper] [--revolutions 10]

Fig. 4: orbits of the upper and lower journal for clearances 15, 12, 10 um (short bearing).
Fig. 5: upper-bearing film forces and minimum film thickness against crank angle.
Fig. 6: maximum film pressure against crank angle (with the cylinder pressure).
Fig. 7: short against long bearing: (a) film forces, (b) minimum film thickness.
Each case runs from the initial conditions; the last full revolution is shown (periodic state).
The finite-length bearing (2-D Reynolds at the paper's L/D = 0.5) runs beside short and long at
15 um; models.md compares the three per revolution.
"""
import argparse
import csv
import math
from multiprocessing import Pool
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from compressor.parameters import load_parameters  # noqa: E402
from compressor.simulation import simulate  # noqa: E402

CASES = {  # name -> (bearing model, clearance m)
    "short_15um": ("short", 15e-6), "short_12um": ("short", 12e-6), "short_10um": ("short", 10e-6),
    "long_15um": ("long", 15e-6), "finite_15um": ("finite", 15e-6),
}
SIGNALS = ("crank_angle", "cylinder_pressure", "upper_x", "upper_y", "lower_x", "lower_y",
           "upper_force_x", "upper_force_y", "upper_h_min", "upper_p_max", "lower_h_min", "lower_p_max",
           "lower_force_x", "lower_force_y")


def run_case(args):
    name, t_end = args
    model, clearance = CASES[name]
    params = load_parameters("table1").replace(
        bearings__model=model, bearings__upper_clearance=clearance, bearings__lower_clearance=clearance)
    result = simulate(params, t_end=t_end, output_interval=2e-5)
    last = result.revolutions[-1]
    m = (result.time >= last["t_start"]) & (result.time <= last["t_end"])
    order = np.argsort(result["crank_angle"][m])
    return name, {k: result[k][m][order] for k in SIGNALS}, last


def write_csv(path, data):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(data))
        for row in zip(*data.values()):
            w.writerow([f"{v:.9g}" for v in row])


def claims(runs):
    """The paper's claims beside what this model shows: list of (claim, ours, holds)."""
    s, lg = runs["short_15um"], runs["long_15um"]
    deg = np.degrees(s["crank_angle"])
    ratio = s["upper_p_max"].max() / s["cylinder_pressure"].max()
    after_tdc = lambda a: (a + 180.0) % 360.0 - 180.0   # degrees after top dead centre, in [-180, 180)
    at_h = after_tdc(deg[np.argmin(s["upper_h_min"])])
    at_p = after_tdc(deg[np.argmax(s["upper_p_max"])])
    radius = {n: np.hypot(r["upper_x"], r["upper_y"]).max() * 1e6 for n, r in runs.items()}
    clear = {n: CASES[n][1] * 1e6 for n in runs}
    corr = np.corrcoef(s["upper_force_x"], s["cylinder_pressure"])[0, 1]
    h_short, h_long = s["upper_h_min"].min(), lg["upper_h_min"].min()
    mid = (deg > 90) & (deg < 270)
    thicker = np.mean(lg["upper_h_min"][mid]) > np.mean(s["upper_h_min"][mid])
    return [
        ("max film pressure > 6x cylinder pressure", f"{ratio:.1f}x (upper bearing)", ratio > 6),
        ("min film thickness near TDC, just after it", f"at {at_h:.0f} deg after TDC", 0 < at_h < 60),
        ("delay between max pressure and min film", f"p_max at {at_p:.1f} deg, h_min at {at_h:.1f} deg "
         f"after TDC ({at_h - at_p:.0f} deg later)", at_h - at_p > 5),
        ("smaller orbits for smaller clearance", ", ".join(
            f"{clear[n]:.0f} um: {radius[n]:.1f} um ({radius[n] / clear[n]:.2f} c)" for n in
            ("short_15um", "short_12um", "short_10um")),
         radius["short_15um"] > radius["short_12um"] > radius["short_10um"]),
        ("X force follows the cylinder pressure", f"correlation {corr:.3f}", corr > 0.9),
        ("short/long min film thickness differ ~20 %", f"short {h_short * 1e6:.2f} um, long {h_long * 1e6:.2f} um "
         f"({(h_long / h_short - 1) * 100:+.0f} %)", 0.1 < abs(h_long / h_short - 1) < 0.3),
        ("long bearing: thicker film away from the peak", "mean h_min 90..270 deg: "
         f"short {np.mean(s['upper_h_min'][mid]) * 1e6:.2f} um, long {np.mean(lg['upper_h_min'][mid]) * 1e6:.2f} um",
         thicker),
    ]


def model_table(runs, lasts):
    """Markdown table short / long / finite (15 um) of the last revolution, per bearing, and the
    finite model's verdict on the paper's ~20 % short-vs-long difference of the minimum film."""
    names = ("short_15um", "long_15um", "finite_15um")
    lines = ["| per revolution | " + " | ".join(n.split("_")[0] for n in names) + " |", "|---|---|---|---|"]
    for b in ("upper", "lower"):
        peak = {n: np.hypot(runs[n][f"{b}_force_x"], runs[n][f"{b}_force_y"]).max() for n in names}
        for label, values in (("h_min (um)", {n: lasts[n][f"{b}_h_min"] * 1e6 for n in names}),
                              ("p_max (MPa)", {n: lasts[n][f"{b}_p_max"] / 1e6 for n in names}),
                              ("orbit radius (um)", {n: lasts[n][f"{b}_max_orbit_radius"] * 1e6 for n in names}),
                              ("peak film force (N)", peak)):
            fin = values["finite_15um"]
            cells = [f"{values[n]:.3g} ({values[n] / fin - 1:+.0%})" if n != "finite_15um" else f"{fin:.3g}"
                     for n in names]
            lines.append(f"| {b} {label} | " + " | ".join(cells) + " |")
    h = {n: lasts[n]["upper_h_min"] for n in names}
    lines.append("")
    lines.append(f"Upper minimum film: long/short {h['long_15um'] / h['short_15um'] - 1:+.0%} (the paper: ~20 %); "
                 f"against the finite film at L/D = 0.5, short {h['short_15um'] / h['finite_15um'] - 1:+.0%}, "
                 f"long {h['long_15um'] / h['finite_15um'] - 1:+.0%}.")
    return lines


def plot(runs, out):
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    for ax, b in zip(axes, ("upper", "lower")):
        for name, style in (("short_15um", "-."), ("short_12um", "--"), ("short_10um", "-")):
            r = runs[name]
            ax.plot(r[f"{b}_x"] * 1e6, r[f"{b}_y"] * 1e6, style, label=name.split("_")[1])
        ax.add_patch(plt.Circle((0, 0), 15, fill=False, color="grey", lw=0.5))
        ax.set(title=f"Fig. 4: {b} bearing orbits (short)", xlabel="x (um)", ylabel="y (um)",
               xlim=(-16, 16), ylim=(-16, 16), aspect="equal")
        ax.legend()
    fig.savefig(out / "fig4_orbits.png", dpi=100)
    s, lg = runs["short_15um"], runs["long_15um"]
    deg = np.degrees(s["crank_angle"])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    a1.plot(deg, s["upper_force_x"], label="F_x")
    a1.plot(deg, s["upper_force_y"], label="F_y")
    a1.set(title="Fig. 5: upper bearing (short, 15 um)", ylabel="film force (N)")
    a1.legend()
    a2.plot(deg, s["upper_h_min"] * 1e6)
    a2.set(xlabel="crank angle (deg, 0 = TDC)", ylabel="min film thickness (um)")
    fig.savefig(out / "fig5_forces_film.png", dpi=100)
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(deg, s["upper_p_max"] / 1e5, label="upper bearing p_max")
    ax.plot(deg, s["lower_p_max"] / 1e5, label="lower bearing p_max")
    ax.plot(deg, s["cylinder_pressure"] / 1e5, label="cylinder pressure")
    ax.set(title="Fig. 6: maximum film pressure", xlabel="crank angle (deg)", ylabel="pressure (bar)")
    ax.legend()
    fig.savefig(out / "fig6_max_pressure.png", dpi=100)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    dl = np.degrees(lg["crank_angle"])
    for r, d, label in ((s, deg, "short"), (lg, dl, "long")):
        a1.plot(d, r["upper_force_x"], label=f"F_x {label}")
        a1.plot(d, r["upper_force_y"], "--", label=f"F_y {label}")
        a2.plot(d, r["upper_h_min"] * 1e6, label=label)
    a1.set(title="Fig. 7: short vs long bearing (upper, 15 um)", ylabel="film force (N)")
    a2.set(xlabel="crank angle (deg)", ylabel="min film thickness (um)")
    a1.legend()
    a2.legend()
    fig.savefig(out / "fig7_short_vs_long.png", dpi=100)
    plt.close("all")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/paper")
    parser.add_argument("--revolutions", type=int, default=10)
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t_end = args.revolutions * 2 * math.pi / 311.0
    with Pool(2) as pool:
        results = pool.map(run_case, [(name, t_end) for name in CASES])
    runs = {name: data for name, data, _ in results}
    for name, data, _ in results:
        write_csv(out / f"{name}_last_revolution.csv", data)
    with open(out / "revolution_summary.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        keys = list(results[0][2])
        w.writerow(["case"] + keys)
        for name, _, last in results:
            w.writerow([name] + [f"{last[k]:.9g}" for k in keys])
    plot(runs, out)
    rows = claims(runs)
    lines = ["| paper's claim | this model | holds |", "|---|---|---|"]
    lines += [f"| {c} | {o} | {'yes' if h else 'no'} |" for c, o, h in rows]
    (out / "claims.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    table = model_table(runs, {name: last for name, _, last in results})
    (out / "models.md").write_text("\n".join(table) + "\n")
    print("\n" + "\n".join(table))


if __name__ == "__main__":
    main()
