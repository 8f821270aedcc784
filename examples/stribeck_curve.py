"""Stribeck curve of Table 1's upper journal bearing: friction coefficient against the Hersey number.

    python examples/stribeck_curve.py [--out docs/figures/stribeck.png] [--load 85] [--points 61]

A steady load (N, along X) on the bearing of models/table1.toml with the finite film at its
L/D = 1/2 (Gumbel region) and its Greenwood-Tripp asperities; for each speed omega the static
equilibrium (bearing.equilibrium) and there the friction coefficient f = T / (R W), T the film +
asperity friction torque, and the asperities' share W_c / W of the load. Hersey number mu N / P
(N rev/s, P = W / (L D) Pa), Sommerfeld number S = (R/c)^2 mu N / P.

The asperity friction is regularised below the slip speed v_s (T_c ~ omega / sqrt(omega^2 +
(v_s / R)^2)); Table 1's 1 mm/s would pull f to zero below ~1 rad/s, where the asperities still
carry the load, so the curve is drawn with v_s = 1 um/s (--slip-speed) and Table 1's is shown
dashed beside it. Marked: the boundary coefficient mu_b and Raimondi & Boyd's friction variable
(R/c) f at L/D = 1/2 (ASLE Trans. 1, 1958; the rows of tests/test_reynolds.py), filled where
their Reynolds cavitation condition and our Gumbel film agree (eps <= 0.6, within 2 %:
tests/test_asperity.py), open where they part (eps 0.8, 0.9).

Prints the minimum of f, the Hersey number there, and the transition (half the load on the
asperities; lift-off, h_min = 6 sigma). Writes the PNG (docs/validation.md shows it) and, with
--csv, the curve. Takes ~10 s.
"""
import argparse
import csv
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")   # the scripts write files and open no window

import numpy as np                                              # noqa: E402
from scipy import optimize                                      # noqa: E402

from compressor import asperity                                 # noqa: E402
from compressor.parameters import load_parameters               # noqa: E402
from compressor.plotting import plt, save                       # noqa: E402
from compressor.system import bearing_from_parameters           # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
# Raimondi & Boyd, full journal bearing, L/D = 1/2: (eps, S, (R/c) f), as in tests/test_reynolds.py
RAIMONDI_BOYD_HALF = [(0.1, 4.31, 85.6), (0.2, 2.03, 40.9), (0.4, 0.779, 17.0), (0.6, 0.319, 8.10),
                      (0.8, 0.0923, 3.26), (0.9, 0.0313, 1.60)]
COMPARABLE_EPS = 0.6     # Gumbel and Reynolds conditions agree within 2 % up to here


def make_bearing(slip_speed):
    params = load_parameters("table1").with_values({
        "bearings.model": "finite", "bearings.region": "dynamic", "bearings.friction_slip_speed": slip_speed})
    return bearing_from_parameters(params, "upper")


def mean_pressure(bearing, load):
    """P = W / (L D) (Pa)."""
    return load / (bearing.length * 2.0 * bearing.radius)


def speed_of_hersey(bearing, load, hersey):
    """omega (rad/s) of a Hersey number mu N / P."""
    return 2.0 * math.pi * hersey * mean_pressure(bearing, load) / bearing.viscosity


def point(bearing, load, omega):
    """(Hersey number, f, W_c / W, eps, h_min / sigma) at the equilibrium of `load` (N) at omega (rad/s)."""
    x, y = bearing.equilibrium(load, 0.0, omega)
    state = bearing.film(x, y, 0.0, 0.0, omega)
    hersey = bearing.viscosity * omega / (2.0 * math.pi) / mean_pressure(bearing, load)
    return (hersey, state.friction_torque / (bearing.radius * load), state.contact_force / load,
            state.eccentricity, state.film_parameter)


def curve(bearing, load, speeds):
    return np.array([point(bearing, load, omega) for omega in speeds])


def figures(bearing, load):
    """The numbers docs/validation.md quotes: minimum of f (golden section in log omega), half
    load on the asperities, lift-off (h_min = T_HIGH sigma), all as Hersey numbers."""
    log_f = lambda lw: point(bearing, load, math.exp(lw))[1]                    # noqa: E731
    best = optimize.minimize_scalar(log_f, bracket=(math.log(5.0), math.log(30.0), math.log(200.0)),
                                    tol=1e-6)
    minimum = point(bearing, load, math.exp(best.x))
    half = optimize.brentq(lambda lw: point(bearing, load, math.exp(lw))[2] - 0.5,
                           math.log(0.1), math.log(100.0), xtol=1e-8)
    # lift-off: the equilibrium eccentricity where h_min = T_HIGH sigma
    eps_off = 1.0 - asperity.T_HIGH * bearing.contact.surface_roughness / bearing.clearance
    lift = optimize.brentq(lambda lw: point(bearing, load, math.exp(lw))[3] - eps_off,
                           math.log(1.0), math.log(1000.0), xtol=1e-10)
    return {"minimum": minimum, "half_contact": point(bearing, load, math.exp(half)),
            "lift_off": point(bearing, load, math.exp(lift))}


def plot(path, bearing, load, main, table1, marks):
    mu_b = bearing.contact.boundary_friction
    r_over_c = bearing.radius / bearing.clearance
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    ax.loglog(main[:, 0], main[:, 1], color="C0", lw=1.8, label=r"$f$, slip speed 1 µm/s")
    ax.loglog(table1[:, 0], table1[:, 1], color="C0", lw=1.0, ls="--", alpha=0.7,
              label=r"$f$, Table 1's slip speed 1 mm/s")
    ax.axhline(mu_b, color="k", lw=0.9, ls=":", label=rf"boundary $\mu_b$ = {mu_b:g}")
    pressure = mean_pressure(bearing, load)
    for k, (eps, sommerfeld, friction_variable) in enumerate(RAIMONDI_BOYD_HALF):
        hersey = sommerfeld / r_over_c ** 2
        comparable = eps <= COMPARABLE_EPS
        ax.plot(hersey, friction_variable / r_over_c, "s", ms=6, color="C3",
                mfc="C3" if comparable else "none",
                label=("Raimondi & Boyd, L/D = 1/2" if k == 0 else None))
        ax.annotate(rf"$\varepsilon$ {eps:g}", (hersey, friction_variable / r_over_c), textcoords="offset points",
                    xytext=(5, -10), fontsize=7, color="C3")
    hersey_min, f_min = marks["minimum"][0], marks["minimum"][1]
    ax.plot(hersey_min, f_min, "v", color="C0", ms=7)
    ax.annotate(f"min f = {f_min:.4f}\nat {hersey_min:.2e}", (hersey_min, f_min), textcoords="offset points",
                xytext=(8, -18), fontsize=8, ha="left")
    ax.set_xlabel(r"Hersey number $\mu N / P$  (N rev/s, P = W / (L D))")
    ax.set_ylabel(r"friction coefficient $f = T / (R W)$")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_ylim(2e-4, 0.6)
    share_ax = ax.twinx()
    share_ax.semilogx(main[:, 0], main[:, 2], color="C2", lw=1.4, label=r"contact share $W_c / W$")
    share_ax.axvline(marks["lift_off"][0], color="C2", lw=0.8, ls="--", alpha=0.7)
    share_ax.text(marks["lift_off"][0], 0.5, r" lift-off, $h_{min} = 6\sigma$", color="C2", fontsize=7, rotation=90,
                  va="center", ha="right")
    share_ax.set_ylim(-0.02, 1.02)
    share_ax.set_ylabel(r"contact share $W_c / W$", color="C2")
    share_ax.tick_params(axis="y", colors="C2")
    lines = ax.get_legend_handles_labels()
    more = share_ax.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], fontsize=8, loc="lower left")
    ax.set_title(f"Stribeck curve, Table 1 upper bearing (finite film, L/D = {bearing.length_ratio:g}), "
                 f"W = {load:g} N, P = {pressure / 1e3:.0f} kPa", fontsize=9)
    return save(fig, path)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "figures" / "stribeck.png")
    parser.add_argument("--csv", type=Path, default=None, help="also write the curve here")
    parser.add_argument("--load", type=float, default=85.0, help="steady load (N), the paper's preload")
    parser.add_argument("--points", type=int, default=61)
    parser.add_argument("--slip-speed", type=float, default=1e-6, help="friction slip speed (m/s)")
    args = parser.parse_args(argv)
    bearing = make_bearing(args.slip_speed)
    speeds = np.geomspace(speed_of_hersey(bearing, args.load, 1e-11), speed_of_hersey(bearing, args.load, 3e-5),
                          args.points)
    main_curve = curve(bearing, args.load, speeds)
    table1_curve = curve(make_bearing(load_parameters("table1").bearings.friction_slip_speed), args.load, speeds)
    marks = figures(bearing, args.load)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    written = [plot(args.out, bearing, args.load, main_curve, table1_curve, marks)]
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            out = csv.writer(fh)
            out.writerow(["omega_rad_s", "hersey", "friction_coefficient", "contact_share", "eccentricity",
                          "film_parameter", "friction_coefficient_table1_slip"])
            for omega, row, row1 in zip(speeds, main_curve, table1_curve):
                out.writerow([f"{omega:.6g}", *(f"{v:.6g}" for v in row), f"{row1[1]:.6g}"])
        written.append(args.csv)
    mu_b = bearing.contact.boundary_friction
    print(f"boundary end: Hersey {main_curve[0, 0]:.3g}, f / mu_b = {main_curve[0, 1] / mu_b:.4f}, "
          f"contact share {main_curve[0, 2]:.4f}")
    for name, (hersey, f, share, eps, lam) in marks.items():
        print(f"{name}: Hersey {hersey:.4g} (S = {hersey * (bearing.radius / bearing.clearance) ** 2:.4g}, "
              f"omega = {speed_of_hersey(bearing, args.load, hersey):.4g} rad/s), f = {f:.5f}, "
              f"contact share {share:.4g}, eps {eps:.5f}, h_min / sigma {lam:.3f}")
    for eps, sommerfeld, friction_variable in RAIMONDI_BOYD_HALF:
        omega = speed_of_hersey(bearing, args.load, sommerfeld / (bearing.radius / bearing.clearance) ** 2)
        _, f, _, e, _ = point(bearing, args.load, omega)
        ours = f * bearing.radius / bearing.clearance
        print(f"Raimondi & Boyd eps {eps:g}, S {sommerfeld:g}: (R/c) f = {ours:.4g} against {friction_variable:g} "
              f"({100 * (ours / friction_variable - 1):+.2f} %), eps {e:.4f}")
    for path in written:
        print("wrote", path)


if __name__ == "__main__":
    main()
