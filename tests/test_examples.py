"""The example scripts run from any folder, write the files they say they wrote, and what they write is
physically sound: geometric identities of the film (h_min = c - e), the case's clearance being the one
simulated, and top dead centre where the gas cycle puts it (the discharge valve closes there).

Each script runs in its own process, from a temporary folder, with short runs.
"""
import csv
import math
from pathlib import Path
import re
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from compressor.parameters import load_parameters

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


# the cases reproduce_paper.py runs: Fig. 4's clearances with the short bearing, Fig. 7's long bearing
# and the finite-length one at Table 1's 15 um, both bearings alike; the first is the reference
PAPER_CASES = {"short_15um": 15e-6, "short_12um": 12e-6, "short_10um": 10e-6, "long_15um": 15e-6, "finite_15um": 15e-6}


def run_script(name, args, cwd, check=True):
    proc = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)
    if check:
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return proc


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return {k: np.array([float(r[i]) for r in rows[1:]]) for i, k in enumerate(rows[0])}, rows


def test_reproduce_paper_from_another_folder(tmp_path):
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    out = tmp_path / "paper"
    proc = run_script("reproduce_paper.py", ["--out", out, "--revolutions", 2], cwd)
    # it says where it wrote, and wrote exactly that
    m = re.search(r"wrote (\d+) files to (.+):\n((?:  .+\n)+)", proc.stdout)
    assert m and Path(m.group(2)) == out.resolve()
    names = [line.strip() for line in m.group(3).splitlines()]
    assert len(names) == int(m.group(1))
    expected = {f"{case}_last_revolution.csv" for case in PAPER_CASES} | {
        "revolution_summary.csv", "claims.md", "models.md", "fig4_orbits.png", "fig5_forces_film.png", "fig6_max_pressure.png",
        "fig7_short_vs_long.png"}
    assert set(names) == expected and all((out / n).is_file() for n in names)
    assert not list(cwd.iterdir())          # nothing written into the current folder
    for png in out.glob("*.png"):
        assert min(Image.open(png).info["dpi"]) >= 149.9
    # the summary: per-revolution extremes of each case inside its clearance, and the paper's Fig. 4
    # (section 4): "the damping effect of the oil film decreases as the clearance of the journal
    # increases": the largest eccentricity of each journal grows from 10 to 12 to 15 um
    with open(out / "revolution_summary.csv", newline="") as fh:
        rows = {r["case"]: r for r in csv.DictReader(fh)}
    for case, clearance in PAPER_CASES.items():
        r = rows[case]
        for b in ("upper", "lower"):
            h, e = float(r[f"{b}_h_min"]), float(r[f"{b}_max_orbit_radius"])
            assert 0.0 < h < clearance and 0.0 < e < clearance
    for b in ("upper", "lower"):
        eccentricity = [float(rows[f"short_{um}um"][f"{b}_max_orbit_radius"]) / (um * 1e-6) for um in (10, 12, 15)]
        assert eccentricity == sorted(eccentricity), (b, eccentricity)
    # the reference case's revolution: crank angle -180..180 deg in time order, TDC at 0 where the
    # ideal discharge valve closes (cylinder at discharge pressure before, re-expanding after)
    data, _ = read_csv(out / "short_15um_last_revolution.csv")
    deg = data["crank_angle_deg"]
    assert deg[0] < -179.0 and deg[-1] > 179.0 and np.all(np.diff(deg) > 0.0)
    pd = load_parameters("table1").gas.discharge_pressure
    before, after = data["cylinder_pressure"][deg < 0.0][-1], data["cylinder_pressure"][deg > 10.0][0]
    assert math.isclose(before, pd, rel_tol=1e-9) and after < 0.9 * pd
    claims = (out / "claims.md").read_text().splitlines()
    assert len(claims) == 2 + 7
    assert "kHz" in proc.stdout and "bending mode" in proc.stdout


def test_run_default_experiment_takes_parameter_set_and_out(tmp_path, fmu_path):
    # a user's own parameter set: table1 with 12 um clearances, given by a path relative to the cwd
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    text = (ROOT / "models" / "table1.toml").read_text()
    own = text.replace('upper_clearance = "15 um"', 'upper_clearance = "12 um"').replace(
        'lower_clearance = "15 um"', 'lower_clearance = "11 um"')
    assert own != text
    (cwd / "mine.toml").write_text(own)
    out = tmp_path / "results"
    proc = run_script("run_default_experiment.py",
                      ["--fmu", fmu_path, "--parameter-set", "mine.toml", "--out", out, "--stop-time", 0.1], cwd)
    written = [Path(p.split(" (")[0]) for p in re.findall(r"^wrote (.+)$", proc.stdout, re.M)]
    assert written == [out.resolve() / "compressor_default.csv", out.resolve() / "orbits.png"]
    assert all(p.is_file() for p in written) and not list(cwd.glob("*.csv"))
    assert min(Image.open(written[1]).info["dpi"]) >= 149.9
    data, _ = read_csv(written[0])
    assert math.isclose(data["time"][-1], 0.1, rel_tol=1e-9)
    # the FMU ran the set's clearances: e / eps = c at every sample (eccentricity is e / c)
    for b, c in (("upper", 12e-6), ("lower", 11e-6)):
        eps = data[f"{b}_eccentricity"]
        moving = eps > 0.1
        assert np.count_nonzero(moving) > 100
        np.testing.assert_allclose(np.hypot(data[f"{b}_x"], data[f"{b}_y"])[moving] / eps[moving], c, rtol=1e-9)
        h = data[f"{b}_h_min_step"][1:]
        assert np.all((h > 0.0) & (h < c))


def test_run_default_experiment_reports_a_missing_fmu_and_a_bad_set(tmp_path):
    proc = run_script("run_default_experiment.py", ["--fmu", tmp_path / "none.fmu"], tmp_path, check=False)
    assert proc.returncode != 0 and "no FMU at" in proc.stderr and "build_fmu.py" in proc.stderr
    fmu = tmp_path / "compressor.fmu"
    fmu.write_bytes(b"")
    proc = run_script("run_default_experiment.py", ["--fmu", fmu, "--parameter-set", "no_such_set"], tmp_path,
                      check=False)
    assert proc.returncode != 0 and "no parameter set 'no_such_set'" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_run_startup_writes_speed_film_parameter_and_contact_against_time(tmp_path, fmu_path):
    """The start-up from rest through the FMU: the CSV has the columns it plots; the journals start
    on their asperities (contact force = the 85 N preload) and the film lifts them within the run;
    the contact work only grows."""
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    out = tmp_path / "start"
    proc = run_script("run_startup.py", ["--fmu", fmu_path, "--out", out, "--stop-time", 0.15], cwd)
    assert f"wrote {out / 'startup.csv'}" in proc.stdout and (out / "startup.png").is_file()
    data, _ = read_csv(out / "startup.csv")
    for b in ("upper", "lower"):
        assert data[f"{b}_contact_force"][0] == pytest.approx(85.0, rel=1e-3)
        assert data[f"{b}_contact_force"][-1] == 0.0
        assert np.all(np.diff(data[f"{b}_contact_work"]) >= 0.0)
    assert data["crank_speed"][-1] > 100.0
    assert not list(cwd.iterdir())


def test_stribeck_curve_writes_its_figure_and_curve(tmp_path):
    """examples/stribeck_curve.py (the figure of docs/validation.md) from another folder: it writes
    the PNG and CSV it names, and the curve runs from the boundary coefficient (0.1 in Table 1) to
    full film; the physics is tested in tests/test_asperity.py."""
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    png, table = tmp_path / "figs" / "stribeck.png", tmp_path / "stribeck.csv"
    proc = run_script("stribeck_curve.py", ["--out", png, "--csv", table, "--points", 13], cwd)
    written = [Path(p) for p in re.findall(r"^wrote (.+)$", proc.stdout, re.M)]
    assert written == [png.resolve(), table.resolve()] and all(p.is_file() for p in written)
    assert not list(cwd.iterdir())
    assert min(Image.open(png).info["dpi"]) >= 149.9
    data, rows = read_csv(table)
    assert len(rows) == 1 + 13 and np.all(np.diff(data["hersey"]) > 0.0)
    assert 0.95 <= data["friction_coefficient"][0] / 0.1 <= 1.05 and data["contact_share"][-1] == 0.0
    assert data["friction_coefficient"].min() < 0.005
    assert re.search(r"^minimum: Hersey [0-9.e+-]+ .*f = 0\.00", proc.stdout, re.M)


def test_run_cycle_pulls_the_loop_down_from_equalized_pressures(tmp_path, fmu_path):
    """One second of the loop: it starts at R134a's saturation pressure at 32 C on both sides (CoolProp,
    within 1e-9), the compressor then drives the condenser up and the evaporator down, draws a positive
    mass flow from its first revolution on and the capillary returns liquid; the CSV holds the figure's
    columns and the figure its 150 dpi."""
    CP = pytest.importorskip("CoolProp.CoolProp")
    out = tmp_path / "cycle"
    proc = run_script("run_cycle.py", ["--fmu", fmu_path, "--out", out, "--stop-time", 1.0], tmp_path)
    assert "wrote" in proc.stdout
    data, rows = read_csv(out / "cycle_lbp_r134a.csv")
    equalized = CP.PropsSI("P", "T", 305.15, "Q", 0, "R134a")
    assert data["evaporator_pressure"][0] == pytest.approx(equalized, rel=1e-9)
    assert data["condenser_pressure"][0] == pytest.approx(equalized, rel=1e-9)
    assert data["condenser_pressure"][-1] > 1.5 * equalized and data["evaporator_pressure"][-1] < 0.8 * equalized
    assert np.all(data["mass_flow"][data["time"] > 0.05] > 0.0) and data["capillary_mass_flow"][-1] > 0.0
    assert np.all(data["suction_temperature"] >= 305.35 - 1e-9)
    assert min(Image.open(out / "cycle_lbp_r134a.png").info["dpi"]) >= 149.9


def test_real_gas_cylinder_draws_the_cycles_and_tabulates_the_loads(tmp_path):
    """A short settle: the figure and the table are written, with the three cylinders; the polytrope's
    and the ideal valves' peak pressure is the discharge line's, the reeds' overshoots it by over 5 %."""
    out = tmp_path / "rgc"
    proc = run_script("real_gas_cylinder.py", ["--out", out, "--settle", 0.06], tmp_path)
    assert "wrote" in proc.stdout and (out / "cylinder_pv.png").is_file()
    table = (out / "bearing_loads.md").read_text().splitlines()
    assert [line.split("|")[1].strip() for line in table[2:]] == ["polytrope", "real gas, ideal valves",
                                                                  "real gas, reed valves"]
    peaks = [float(line.split("|")[2]) for line in table[2:]]
    discharge = load_parameters("lbp_r134a").gas.discharge_pressure / 1e5
    assert peaks[0] == pytest.approx(discharge, abs=0.005) and peaks[1] < discharge * 1.001
    assert peaks[2] > 1.05 * discharge   # the discharge reed opens late and overshoots
    assert min(Image.open(out / "cylinder_pv.png").info["dpi"]) >= 149.9
