"""Reproduce the paper's Figs. 4-7 with the library model; write PNG + CSV and a claims table.

    python examples/reproduce_paper.py [--out out/paper] [--revolutions 10]

Cases: CASES, one (bearing model, clearance) per line; REFERENCE is the paper's main case.
Fig. 4: journal orbits (upper, lower, lower zoomed): the reference model at every clearance, and
        every model at the reference clearance.
Fig. 5: upper-bearing film forces and minimum film thickness against crank angle (reference case).
Fig. 6: maximum film pressure against crank angle, with the cylinder pressure (reference case).
Fig. 7: every model against the reference model at the reference clearance: film forces, their
        difference, minimum film thickness.
Each case runs from bottom dead centre; the last full revolution from BDC to BDC is shown (periodic
state), crank angle in degrees after top dead centre. The ripples the discharge-valve opening
excites are measured (FFT) and named after the shaft mode they ring in (captions of Figs. 5, 6).
The finite-length bearing (2-D Reynolds at the paper's L/D = 0.5) runs beside short and long at
15 um; models.md compares the three per revolution.
"""
import argparse
import csv
import math
from multiprocessing import Pool
from pathlib import Path

import matplotlib
import numpy as np

from compressor.parameters import load_parameters
from compressor.plotting import RPM, UM, Orbit, angle_axis, caption, degrees_after_tdc, orbit_panel, plt, save
from compressor.results import last_revolution
from compressor.simulation import simulate
from compressor.system import CompressorSystem

matplotlib.use("Agg")   # the scripts write files and open no window

# (bearing model, radial clearance m) of each case, both bearings alike; add a line to add a case
CASES = [
    ("short", 15e-6),
    ("short", 12e-6),
    ("short", 10e-6),
    ("long", 15e-6),
    ("finite", 15e-6),
]
REFERENCE = CASES[0]       # the paper's main results (Figs. 4-6): short bearing, Table 1's 15 um
SIGNALS = ("crank_angle", "cylinder_pressure", "upper_x", "upper_y", "lower_x", "lower_y",
           "upper_force_x", "upper_force_y", "upper_h_min", "upper_p_max", "lower_h_min", "lower_p_max")
EXTRA = ("lower_force_x", "lower_force_y", "crank_speed")   # used by the figures, not written
OUTPUT_INTERVAL = 2e-5     # s: ~0.36 deg of crank angle, 15 samples per period of a 3 kHz ripple


def case_name(model, clearance):
    return f"{model}_{clearance * 1e6:.0f}um"


def case_params(model, clearance):
    return load_parameters("table1").replace(
        bearings__model=model, bearings__upper_clearance=clearance, bearings__lower_clearance=clearance)


def run_case(args):
    """Simulate one case; return its last BDC-to-BDC revolution (time order) and its summary row."""
    (model, clearance), t_end = args
    result = simulate(case_params(model, clearance), t_end=t_end, output_interval=OUTPUT_INTERVAL)
    m = last_revolution(result["crank_angle_total"])
    data = {"time": result.time[m], "crank_angle_deg": degrees_after_tdc(result["crank_angle"][m])}
    data.update({k: result[k][m] for k in SIGNALS + EXTRA})
    return case_name(model, clearance), data, result.revolutions[-1]


def write_csv(path, data):
    keys = ["crank_angle_deg"] + list(SIGNALS)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for row in zip(*(data[k] for k in keys)):
            w.writerow([f"{v:.9g}" for v in row])


def claims(runs):
    """The paper's claims beside what this model shows: list of (claim, ours, holds)."""
    s, lg = runs[case_name(*REFERENCE)], runs[case_name("long", REFERENCE[1])]
    deg = s["crank_angle_deg"]
    ratio = s["upper_p_max"].max() / s["cylinder_pressure"].max()
    at_h = deg[np.argmin(s["upper_h_min"])]
    at_p = deg[np.argmax(s["upper_p_max"])]
    short_cases = [c for c in CASES if c[0] == "short"]
    radius = {c: np.hypot(runs[case_name(*c)]["upper_x"], runs[case_name(*c)]["upper_y"]).max() * UM
              for c in short_cases}
    corr = np.corrcoef(s["upper_force_x"], s["cylinder_pressure"])[0, 1]
    h_short, h_long = s["upper_h_min"].min(), lg["upper_h_min"].min()
    away = np.abs(deg) > 90.0          # the half revolution around BDC, away from the load peak
    away_long = np.abs(lg["crank_angle_deg"]) > 90.0   # the long run's own samples of it
    sizes = [radius[c] for c in short_cases]
    return [
        ("max film pressure > 6x cylinder pressure", f"{ratio:.1f}x (upper bearing)", ratio > 6),
        ("min film thickness near TDC, just after it", f"at {at_h:.0f} deg after TDC", 0 < at_h < 60),
        ("delay between max pressure and min film", f"p_max at {at_p:.1f} deg, h_min at {at_h:.1f} deg "
         f"after TDC ({at_h - at_p:.0f} deg later)", at_h - at_p > 5),
        ("smaller orbits for smaller clearance", ", ".join(
            f"{c[1] * UM:.0f} um: {radius[c]:.1f} um ({radius[c] / (c[1] * UM):.2f} c)" for c in short_cases),
         all(a > b for a, b in zip(sizes, sizes[1:]))),
        ("X force follows the cylinder pressure", f"correlation {corr:.3f}", corr > 0.9),
        ("short/long min film thickness differ ~20 %", f"short {h_short * 1e6:.2f} um, long {h_long * 1e6:.2f} um "
         f"({(h_long / h_short - 1) * 100:+.0f} %)", 0.1 < abs(h_long / h_short - 1) < 0.3),
        ("long bearing: thicker film away from the peak", "mean h_min 90..270 deg: "
         f"short {np.mean(s['upper_h_min'][away]) * 1e6:.2f} um, long {np.mean(lg['upper_h_min'][away_long]) * 1e6:.2f} um",
         np.mean(lg["upper_h_min"][away_long]) > np.mean(s["upper_h_min"][away])),
    ]


# ---------------------------------------------------------------------- the ripples and their mode
def model_table(runs, lasts):
    """Markdown table short / long / finite (15 um) of the last revolution, per bearing, and the
    finite model's verdict on the paper's ~20 % short-vs-long difference of the minimum film."""
    names = tuple(case_name(model, REFERENCE[1]) for model in ("short", "long", "finite"))
    lines = ["| per revolution | " + " | ".join(n.split("_")[0] for n in names) + " |", "|---|---|---|---|"]
    for b in ("upper", "lower"):
        peak = {n: np.hypot(runs[n][f"{b}_force_x"], runs[n][f"{b}_force_y"]).max() for n in names}
        for label, values in (("h_min (um)", {n: lasts[n][f"{b}_h_min"] * 1e6 for n in names}),
                              ("p_max (MPa)", {n: lasts[n][f"{b}_p_max"] / 1e6 for n in names}),
                              ("orbit radius (um)", {n: lasts[n][f"{b}_max_orbit_radius"] * 1e6 for n in names}),
                              ("peak film force (N)", peak)):
            fin = values[names[2]]
            cells = [f"{values[n]:.3g} ({values[n] / fin - 1:+.0%})" if n != names[2] else f"{fin:.3g}"
                     for n in names]
            lines.append(f"| {b} {label} | " + " | ".join(cells) + " |")
    h = {n: lasts[n]["upper_h_min"] for n in names}
    lines.append("")
    lines.append(f"Upper minimum film: long/short {h[names[1]] / h[names[0]] - 1:+.0%} (the paper: ~20 %); "
                 f"against the finite film at L/D = 0.5, short {h[names[0]] / h[names[2]] - 1:+.0%}, "
                 f"long {h[names[1]] / h[names[2]] - 1:+.0%}.")
    return lines


def dominant_frequency(t, y, f_min):
    """Frequency (Hz) of the largest spectral peak of y(t) above f_min (uniform samples): cubic trend
    removed, Hann window, FFT zero-padded 64x so the peak is located within a fraction of 1/T."""
    y = y - np.polyval(np.polyfit(t - t[0], y, 3), t - t[0])
    n = 64 * len(y)
    freq = np.fft.rfftfreq(n, t[1] - t[0])
    amp = np.abs(np.fft.rfft(y * np.hanning(len(y)), n))
    amp[freq < f_min] = 0.0
    return float(freq[np.argmax(amp)])


def held_journal_modes(params, speed):
    """Shaft modes with both journals held in X and Y (the film's damping holds them at these
    frequencies): (damped frequencies Hz, function f -> (part of the shaft that carries most of the
    kinetic energy of the undamped mode nearest f, that share))."""
    shaft = CompressorSystem(params).shaft
    rotor = shaft.rotor.full   # every physical DOF, also with shaft.reduction = "craig_bampton"
    held = [rotor.dof(node, d) for node in (shaft.lower_node, shaft.upper_node) for d in (0, 1)]
    freqs, _ = rotor.natural_frequencies(speed, fixed_dofs=held)
    free = np.setdiff1d(np.arange(rotor.ndof), held)
    mass = rotor.mass[np.ix_(free, free)]
    w2, vectors = np.linalg.eig(np.linalg.solve(mass, rotor.stiffness[np.ix_(free, free)]))
    undamped = np.sqrt(np.abs(w2.real)) / (2.0 * math.pi)
    z = rotor.z[free // 4]
    parts = {"crank-overhang": z > rotor.z[shaft.upper_node], "motor-overhang": z < rotor.z[shaft.lower_node]}
    parts["between-bearings"] = ~(parts["crank-overhang"] | parts["motor-overhang"])

    def where(f):
        v = vectors[:, np.argmin(np.abs(undamped - f))].real
        energy = v * (mass @ v)
        shares = {name: energy[m].sum() / energy.sum() for name, m in parts.items()}
        name = max(shares, key=shares.get)
        return name, shares[name]
    return freqs, where


def ripple(run, params, window, signal):
    """Frequency (Hz) of the ripple in `signal` over the samples `window`, the held-journal shaft mode
    nearest to it, and the film's stiffness and damping (upper bearing, first sample of the window)."""
    t = run["time"]
    span = t[window][-1] - t[window][0]
    f = dominant_frequency(t[window], run[signal][window], f_min=2.0 / span)
    freqs, where = held_journal_modes(params, float(np.mean(run["crank_speed"])))
    f_mode = float(freqs[np.argmin(np.abs(freqs - f))])
    mode, share = where(f_mode)
    i = int(np.argmax(window))
    upper = CompressorSystem(params).bearings[0]
    vx, vy = np.gradient(run["upper_x"], t), np.gradient(run["upper_y"], t)
    stiffness, damping = upper.jacobian(run["upper_x"][i], run["upper_y"][i], vx[i], vy[i], run["crank_speed"][i])
    return {"start_deg": float(run["crank_angle_deg"][i]), "end_deg": float(run["crank_angle_deg"][window][-1]),
            "signal": signal, "frequency": f, "mode": mode, "energy_share": share, "mode_frequency": f_mode,
            "film_damping": damping[0, 0], "film_stiffness": stiffness[0, 0]}


def ripples(run, params):
    """The ripple the discharge-valve opening excites (upper film force, opening to TDC) and the slow
    wave of the lower bearing (its film force, 45 deg after TDC to BDC, after the load peak)."""
    deg = run["crank_angle_deg"]
    opened = (run["cylinder_pressure"] >= params.gas.discharge_pressure * (1.0 - 1e-9)) & (deg < 0.0)
    return {"discharge": ripple(run, params, opened, "upper_force_x"),
            "slow": ripple(run, params, deg > 45.0, "lower_force_x")}


def ripple_text(r):
    d, s = r["discharge"], r["slow"]
    return (f"Ripples after the discharge-valve opening ({d['start_deg']:.0f}°): {d['frequency'] / 1e3:.2f} kHz "
            f"(FFT of the upper F_x from the opening to TDC), the shaft's {d['mode']} bending mode "
            f"({d['mode_frequency'] / 1e3:.2f} kHz with the journals held, {d['energy_share']:.0%} of its kinetic "
            f"energy above the upper bearing). The film's damping holds the journals at this frequency: "
            f"C_xx = {d['film_damping']:.1e} N s/m, {d['film_damping'] * 2 * math.pi * d['frequency']:.0e} N/m "
            f"against a film stiffness of {d['film_stiffness']:.0e} N/m. The slower waves, strongest in the lower "
            f"bearing: {s['frequency'] / 1e3:.2f} kHz (lower F_x, {s['start_deg']:.0f}° to {s['end_deg']:.0f}°), "
            f"the {s['mode']} mode ({s['mode_frequency'] / 1e3:.2f} kHz, {s['energy_share']:.0%} of its energy "
            f"below the lower bearing).")


# ---------------------------------------------------------------------- figures
def describe(model, clearance, run):
    return f"{model}, c = {clearance * UM:.0f} µm, {np.mean(run['crank_speed']) * RPM:.0f} rpm"


def orbit(run, bearing, model, clearance):
    return Orbit(run[f"{bearing}_x"], run[f"{bearing}_y"], run["crank_angle_deg"], run[f"{bearing}_h_min"],
                 clearance, describe(model, clearance, run))


def fig4(runs, out):
    rows = [("short bearing at each clearance", [c for c in CASES if c[0] == REFERENCE[0]]),
            (f"each bearing model at c = {REFERENCE[1] * UM:.0f} µm", [c for c in CASES if c[1] == REFERENCE[1]])]
    rows = [(title, cases) for title, cases in rows if cases]
    fig, axes = plt.subplots(len(rows), 3, figsize=(18, 7.2 * len(rows)), squeeze=False,
                             layout="constrained")
    for (title, cases), row in zip(rows, axes):
        colors = [f"C{k}" for k in range(len(cases))]
        for ax, bearing, zoom in zip(row, ("upper", "lower", "lower"), (False, False, True)):
            orbits = [orbit(runs[case_name(*c)], bearing, *c) for c in cases]
            orbit_panel(ax, orbits, colors, f"{bearing} bearing{' (zoomed)' if zoom else ''}: {title}", zoom=zoom)
    fig.suptitle("Fig. 4: journal orbits over the last revolution (journal centre in its bearing; "
                 "upper = crank side)")
    caption(fig, "Dashed circles: the clearance of each case (same colour). The shaft turns from X toward Y "
                 "(counter-clockwise); forward whirl is the same sense. The gas force acts toward −X; near TDC it drives the upper "
                 "journal toward −X, where its film is thinnest just after TDC (star). The lower bearing's orbit "
                 "is a few µm wide: see the zoomed panels.")
    return save(fig, out / "fig4_orbits.png")


def fig5(run, ripple, out):
    deg = run["crank_angle_deg"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 7.5), sharex=True, layout="constrained")
    a1.plot(deg, run["upper_force_x"], label="F_x (along the piston)")
    a1.plot(deg, run["upper_force_y"], label="F_y")
    a1.set(title=f"Fig. 5: upper bearing film force and minimum film ({describe(*REFERENCE, run)})",
           ylabel="film force on the journal (N)")
    a1.legend(loc="upper left", fontsize=8)
    a2.plot(deg, run["upper_h_min"] * UM, color="C2")
    k = int(np.argmin(run["upper_h_min"]))
    a2.plot(deg[k], run["upper_h_min"][k] * UM, "*", color="C2", ms=12, mec="k", mew=0.5,
            label=f"h_min {run['upper_h_min'][k] * UM:.2f} µm at {deg[k]:+.0f}°")
    a2.set(xlabel="crank angle (deg after TDC)", ylabel="minimum film thickness (µm)", ylim=(0, None))
    a2.legend(loc="upper left", fontsize=8)
    events = [(ripple["discharge"]["start_deg"], "discharge valve opens")]
    angle_axis(a1, events)
    angle_axis(a2, events)
    caption(fig, ripple_text(ripple))
    return save(fig, out / "fig5_forces_film.png")


def fig6(run, ripple, out):
    deg = run["crank_angle_deg"]
    fig, ax = plt.subplots(figsize=(9, 4.8), layout="constrained")
    ax.plot(deg, run["upper_p_max"] / 1e5, label="upper bearing p_max")
    ax.plot(deg, run["lower_p_max"] / 1e5, label="lower bearing p_max")
    ax.plot(deg, run["cylinder_pressure"] / 1e5, label="cylinder pressure")
    ratio = run["upper_p_max"].max() / run["cylinder_pressure"].max()
    ax.set(title=f"Fig. 6: maximum film pressure ({describe(*REFERENCE, run)})", xlabel="crank angle (deg after TDC)",
           ylabel="pressure (bar)", ylim=(0, None))
    ax.legend(loc="upper right", fontsize=8, title=f"peak p_max = {ratio:.1f} x peak cylinder pressure",
              title_fontsize=8)
    angle_axis(ax, [(ripple["discharge"]["start_deg"], "discharge valve opens")])
    caption(fig, ripple_text(ripple))
    return save(fig, out / "fig6_max_pressure.png")


def fig7(runs, out):
    cases = [c for c in CASES if c[1] == REFERENCE[1]]
    ref = runs[case_name(*REFERENCE)]
    deg = ref["crank_angle_deg"]
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(9, 10), sharex=True, gridspec_kw={"height_ratios": [3, 2, 3]},
                                      layout="constrained")
    for k, case in enumerate(cases):
        r = runs[case_name(*case)]
        d = r["crank_angle_deg"]
        style = dict(color=f"C{k}", lw=2.2 if case == REFERENCE else 1.3)
        a1.plot(d, r["upper_force_x"], label=f"F_x {case[0]}", **style)
        a1.plot(d, r["upper_force_y"], ls="--", label=f"F_y {case[0]}", **style)
        a3.plot(d, r["upper_h_min"] * UM, label=describe(*case, r), **style)
        if case != REFERENCE:
            a2.plot(deg, np.interp(deg, d, r["upper_force_x"]) - ref["upper_force_x"],
                    label=f"F_x {case[0]} − {REFERENCE[0]}", **style)
            a2.plot(deg, np.interp(deg, d, r["upper_force_y"]) - ref["upper_force_y"], ls="--",
                    label=f"F_y {case[0]} − {REFERENCE[0]}", **style)
    a1.set(title=f"Fig. 7: bearing models compared, upper bearing, c = {REFERENCE[1] * UM:.0f} µm",
           ylabel="film force (N)")
    a2.set(ylabel=f"difference to {REFERENCE[0]} (N)")
    a3.set(xlabel="crank angle (deg after TDC)", ylabel="minimum film thickness (µm)", ylim=(0, None))
    for ax in (a1, a2, a3):
        angle_axis(ax)
        ax.legend(loc="upper left", fontsize=8, ncol=2)
    caption(fig, "The film carries the same load whatever the model (top: the curves cover each other; middle: "
                 "their difference), but needs a very different film thickness to do it (bottom).")
    return save(fig, out / "fig7_short_vs_long.png")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/paper", help="output folder (default: out/paper)")
    parser.add_argument("--revolutions", type=int, default=10, help="revolutions simulated per case")
    args = parser.parse_args(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    t_end = args.revolutions * 2 * math.pi / 311.0
    with Pool(2) as pool:
        results = pool.map(run_case, [(case, t_end) for case in CASES])
    runs = {name: data for name, data, _ in results}
    written = []
    for name, data, _ in results:
        written.append(out / f"{name}_last_revolution.csv")
        write_csv(written[-1], data)
    written.append(out / "revolution_summary.csv")
    with open(written[-1], "w", newline="") as fh:
        w = csv.writer(fh)
        keys = list(results[0][2])
        w.writerow(["case"] + keys)
        for name, _, last in results:
            w.writerow([name] + [f"{last[k]:.9g}" for k in keys])
    ref = runs[case_name(*REFERENCE)]
    ripple = ripples(ref, case_params(*REFERENCE))
    written += [fig4(runs, out), fig5(ref, ripple, out), fig6(ref, ripple, out), fig7(runs, out)]
    rows = claims(runs)
    lines = ["| paper's claim | this model | holds |", "|---|---|---|"]
    lines += [f"| {c} | {o} | {'yes' if h else 'no'} |" for c, o, h in rows]
    written.append(out / "claims.md")
    written[-1].write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    table = model_table(runs, {name: last for name, _, last in results})
    written.append(out / "models.md")
    written[-1].write_text("\n".join(table) + "\n")
    print("\n" + "\n".join(table))
    print(ripple_text(ripple))
    print(f"wrote {len(written)} files to {out}:")
    for path in written:
        print(f"  {path.name}")


if __name__ == "__main__":
    main()
