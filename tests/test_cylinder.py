"""The real-gas cylinder (compressor/cylinder.py, kernel/cylinder.c) against its limits, its
conservation laws and the other engine.

References: the polytropic cylinder of the paper's reproduction (loads.GasCycle), which an ideal gas
of the polytrope's exponent with ideal valves and no heat must reproduce; the ideal compressor's
cycle (isentropic compression and re-expansion at ideal valves: isentropic efficiency 1, volumetric
efficiency 1 - c ((p_d / p_s)^(1 / kappa) - 1) of the clearance ratio c for an ideal gas). Runs on
the native engine unless the test is of the engines' agreement.
"""
import math

import numpy as np
import pytest

from compressor.declarations import SUMMARY_NAMES
from compressor.errors import InputError, ParameterError
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor.refrigerants import PropertyRangeError

# the table1 polytrope's lines, the shell at the suction pressure as in the real-gas cylinder
POLYTROPE = {"gas.suction_pressure": 1.1e5, "gas.discharge_pressure": 15e5, "gas.shell_pressure": 1.1e5}
IDEAL_GAS = {**POLYTROPE, "gas.model": "real", "gas.refrigerant": "ideal", "gas.heat_transfer": "adiabatic"}


def run(name, changes, t_end, interval=1e-3, engine="native"):
    """(model, [outputs at each interval]) of a run of set `name` with `changes` (SI) to t_end (s)."""
    model = CompressorModel(load_parameters(name, overrides={"integrator.engine": engine, **changes}))
    samples = []
    for k in range(1, int(round(t_end / interval)) + 1):
        model.advance_to(k * interval)
        samples.append(model.outputs())
    return model, samples


def test_ideal_valves_and_an_ideal_gas_of_the_polytropes_exponent_reproduce_the_polytrope():
    """Over two revolutions the cylinder pressure is the polytropic model's within 2e-3 of p_d (measured
    4.2e-4, at the discharge valve's closing near top dead centre, where the two find the closing a step
    apart) and 5e-4 rms (measured 8e-5); the last revolution's indicated work within 2e-3 (measured
    8.3e-4: the polytrope's leak is taken at the step's end, the control volume's by the trapezoidal
    rule). Catches a wrong sign or factor in the energy equation, a kappa that is not the exponent, a
    leak that is not the polytrope's, a valve that opens or closes elsewhere."""
    poly, real = (run("table1", changes, 0.04, 1e-4)[1] for changes in (POLYTROPE, IDEAL_GAS))
    a = np.array([s["cylinder_pressure"] for s in poly])
    b = np.array([s["cylinder_pressure"] for s in real])
    assert np.max(np.abs(a - b)) < 2e-3 * 15e5
    assert np.sqrt(np.mean((a - b) ** 2)) < 5e-4 * 15e5
    assert real[-1]["indicated_power"] == pytest.approx(poly[-1]["indicated_power"], rel=2e-3)


@pytest.mark.parametrize("refrigerant", ["ideal", "R134a"])
def test_an_adiabatic_cylinder_without_leak_at_ideal_valves_is_isentropic(refrigerant):
    """No heat, no leak, ideal valves: compression and re-expansion are isentropic, the valves take and
    deliver at the lines' pressures, so W_ind = M_d (h(p_d, s_s) - h_s) (the clearance's re-expansion
    gives its work back): isentropic efficiency 1 within 1e-3 (measured 1.1e-4 for both) in the fourth
    revolution. For R134a this holds only if the table's entropy, enthalpy and the cylinder's energy
    balance agree: a table whose s is off, or a work term on another volume, fails it."""
    changes = {**IDEAL_GAS, "gas.refrigerant": refrigerant, "gas.piston_clearance": 0.0}
    if refrigerant == "R134a":
        changes.update({"gas.suction_temperature": 305.35})
    model, samples = run("table1", changes, 0.1, 0.02)
    assert model.tracker.rows[-1][0] >= 3
    assert samples[-1]["isentropic_efficiency"] == pytest.approx(1.0, abs=1e-3)
    assert samples[-1]["leak_mass_flow"] == 0.0


def test_the_volumetric_efficiency_of_ideal_valves_is_the_clearance_formula():
    """An ideal gas at ideal valves, no heat, no leak: the gas left at top dead centre re-expands
    isentropically to p_s, so of the swept volume V_s the cylinder takes in suction gas over
    (V_BDC - V_TDC (p_d / p_s)^(1 / kappa)) / V_s = 1 - c ((p_d / p_s)^(1 / kappa) - 1) at nominal
    extremes. The crank centre is not still: the gas force at top dead centre pushes the journals 12 um
    into their clearance, so the run's extreme volumes (from its piston positions) are used, which put
    the effective clearance ratio at 0.031 against the set's 0.030 (measured within 4e-6 of the formula)."""
    changes = {**IDEAL_GAS, "gas.piston_clearance": 0.0}
    params = load_parameters("table1", overrides=changes)
    model, _ = run("table1", changes, 0.08, 0.02)
    positions = []
    for k in range(1, 2001):   # the fifth revolution, finely: the extremes to 1e-8 m
        model.advance_to(0.08 + k * 1e-5)
        positions.append(model.outputs()["piston_position"])
    gas = model.system.gas
    v_tdc, v_bdc = gas.volume_at(max(positions)), gas.volume_at(min(positions))
    kappa = params.gas.polytropic_exponent
    formula = (v_bdc - v_tdc * (15e5 / 1.1e5) ** (1.0 / kappa)) / gas.swept
    assert v_tdc / gas.swept == pytest.approx(0.031, abs=5e-4)
    assert model.outputs()["volumetric_efficiency"] == pytest.approx(formula, rel=1e-4)


@pytest.fixture(scope="module")
def settled_lbp():
    """lbp_r134a (reed valves, Annand's heat, the leak) after 25 revolutions: the sums of the last ten
    revolutions' summary rows, the last row and the last outputs. The error-controlled steps fall
    differently in each revolution and the reeds' impacts follow them, so that the discharged mass per
    revolution spreads by 7e-4 over the last ten: ten revolutions average that out."""
    model, samples = run("lbp_r134a", {}, 0.5, 0.01)
    rows = [dict(zip(SUMMARY_NAMES, r)) for r in model.tracker.rows[-10:]]
    return {k: sum(r[k] for r in rows) for k in rows[0]}, rows, samples[-1]


def test_mass_is_conserved_over_periodic_revolutions(settled_lbp):
    """Suction inflow = discharge outflow + leak within 1e-4 of the flow over ten revolutions (measured
    1.4e-6): the cylinder's mass repeats, and the totals integrate what its balance took."""
    total, rows, _ = settled_lbp
    assert rows[-1]["revolution"] >= 20
    assert abs(total["suction_mass"] - total["discharge_mass"] - total["leak_mass"]) < 1e-4 * total["suction_mass"]
    assert total["leak_mass"] > 0.0 and total["discharge_mass"] > 0.0


def test_energy_is_conserved_over_periodic_revolutions(settled_lbp):
    """Indicated work + heat = enthalpy carried out - in, within 0.5 % over ten revolutions (measured
    7.6e-6)."""
    total, _, _ = settled_lbp
    carried = total["discharge_energy"] + total["leak_energy"] - total["suction_energy"]
    assert total["indicated_work"] + total["heat"] == pytest.approx(carried, rel=5e-3)
    assert total["heat"] != 0.0


def test_the_lbp_rating_point_gives_a_household_compressors_figures(settled_lbp):
    """The R134a LBP set: a mass flow of ~3 kg/h (6.2 cm3 swept, volumetric efficiency 0.5..0.75 at
    pressure ratio 12.8), discharge at 100..150 C, an isentropic efficiency 0.7..0.95 and a shaft power
    above the indicated one (the bearings' friction): the ranges of such compressors' data sheets."""
    *_, out = settled_lbp
    assert 2.0 / 3600 < out["mass_flow"] < 4.5 / 3600
    assert 0.5 < out["volumetric_efficiency"] < 0.75
    assert 373.15 < out["discharge_temperature"] < 423.15
    assert 0.7 < out["isentropic_efficiency"] < 0.95
    assert out["shaft_power"] > out["indicated_power"] > 0.0


ENGINE_CASES = {
    "R134a reeds": ("lbp_r134a", {}),
    "R600a ideal valves": ("lbp_r600a", {"valves.model": "ideal"}),
    "ideal gas, heat, reeds": ("table1", {**IDEAL_GAS, "gas.heat_transfer": "annand", "valves.model": "reed"}),
}


@pytest.mark.parametrize("case", ENGINE_CASES)
def test_both_engines_take_the_same_steps_and_agree(case):
    """The C kernel and the Python reference over two revolutions: the same steps and rejections, and
    every output within 1e-8 of its largest magnitude over the run (the issue's bound; measured 1e-11,
    the ideal valves' flows 1e-9: the cylinder's Newton stops at a residual of 1e-12, at an iterate each
    engine reaches by its own rounding), the first revolution's figures (the totals, their interpolation
    at the crossing) among them."""
    name, changes = ENGINE_CASES[case]
    native_model, native = run(name, changes, 0.045, 1e-3, "native")
    python_model, python = run(name, changes, 0.045, 1e-3, "python")
    assert native_model.engine == "native"
    assert (native_model.state.steps, native_model.state.rejected) == (python_model.state.steps,
                                                                        python_model.state.rejected)
    for key in native[0]:
        a, b = np.array([s[key] for s in native]), np.array([s[key] for s in python])
        scale = np.max(np.abs(b))
        assert np.max(np.abs(a - b)) <= 1e-8 * scale, key
    assert python_model.tracker.rows and python[-1]["mass_flow"] > 0.0 and python[-1]["shaft_power"] > 0.0
    for a, b in zip(native_model.tracker.rows[-1], python_model.tracker.rows[-1]):
        assert a == pytest.approx(b, rel=1e-8, abs=1e-15)


@pytest.mark.parametrize("engine", ["native", "python"])
def test_a_gas_state_beyond_the_table_stops_the_run_naming_the_refrigerant_and_the_limit(engine):
    """Suction gas at 107 C compressed 12.8-fold reaches 469 K isentropically, and the reeds' overpressure
    takes the cylinder's gas past T_MAX = 473.15 K: the step fails with the table's own error (an
    InputError: the FMU's Discard), in either engine, never an extrapolated number."""
    model = CompressorModel(load_parameters("lbp_r134a", overrides={"integrator.engine": engine,
                                                                     "gas.heat_transfer": "adiabatic",
                                                                     "gas.suction_temperature": 380.0}))
    with pytest.raises(PropertyRangeError, match=r"R134a: the state rho = .* lies above the table's T_MAX = 473.15 K"):
        model.advance_to(0.04)


def test_a_suction_state_below_the_dew_point_is_refused_naming_the_refrigerant():
    model = CompressorModel(load_parameters("lbp_r134a"))
    model.inputs.suction_temperature = 240.0   # the dew point at 1.148 bar is 249.85 K
    with pytest.raises(InputError, match=r"suction_temperature = 240 K.*R134a.*dew point"):
        model.advance_to(1e-3)
    model.inputs.suction_temperature = 450.0   # its isentrope to the discharge pressure leaves the table
    with pytest.raises(InputError, match=r"R134a: p = 1.4698e\+06 Pa, s = .* lies above the table's T_MAX"):
        model.advance_to(1e-3)
    model.inputs.suction_temperature = 305.35
    model.advance_to(1e-3)   # the model stays usable
    model.inputs.suction_pressure = 20e5
    with pytest.raises(InputError, match="suction_pressure .* is above discharge_pressure"):
        model.advance_to(2e-3)


def test_a_reed_set_needs_its_valves_geometry_and_a_polytropic_set_does_not(tmp_path):
    text = (load_parameters.__globals__["models_dir"]() / "table1.toml").read_text()
    start, end = text.index("suction_port_diameter"), text.index("reed_density")
    lean = text[:start] + text[text.index("\n", end) + 1:]
    (tmp_path / "lean.toml").write_text(lean)
    assert load_parameters(tmp_path / "lean.toml").valves.suction_port_diameter is None
    with pytest.raises(ParameterError, match=r"valves.suction_port_diameter: missing \(needed with valves.model = 'reed'\)"):
        load_parameters(tmp_path / "lean.toml", overrides={"valves.model": "reed"})


def test_the_bundled_rating_pressures_are_the_refrigerants_dew_pressures():
    """The LBP sets' line pressures are CoolProp's dew pressures at -23.3 C and 54.4 C within 1e-4 (the
    files quote them to five digits): catches a set whose pressures belong to another fluid or point."""
    CP = pytest.importorskip("CoolProp.CoolProp")
    for name, fluid in (("lbp_r134a", "R134a"), ("lbp_r600a", "IsoButane")):
        g = load_parameters(name).gas
        assert g.suction_pressure == pytest.approx(CP.PropsSI("P", "T", 249.85, "Q", 1, fluid), rel=1e-4)
        assert g.discharge_pressure == pytest.approx(CP.PropsSI("P", "T", 327.55, "Q", 1, fluid), rel=1e-4)
        assert g.suction_temperature == pytest.approx(305.35, abs=1e-12)
        assert math.isclose(g.suction_temperature - 273.15, 32.2, rel_tol=1e-12)


@pytest.mark.parametrize("engine", ["native", "python"])
def test_a_restored_real_gas_run_replays_bit_for_bit(engine):
    """Snapshot, advance, restore and advance again to the same time: every output the same bits (the
    Newton's first iterate comes from the step's own state, never from a solve of the run undone)."""
    model = CompressorModel(load_parameters("lbp_r134a", overrides={"integrator.engine": engine}))
    model.advance_to(0.004)
    saved = model.snapshot()
    model.advance_to(0.0047)
    first = model.outputs()
    model.restore(saved)
    model.advance_to(0.0047)
    assert model.outputs() == first


def test_a_saved_real_gas_state_restores_after_the_lines_moved():
    """get_state after the host moved the suction pressure is set_state's too: the real gas's record is
    what is checked, not the polytropic slot it does not use."""
    model = CompressorModel(load_parameters("lbp_r134a"))
    model.advance_to(0.004)
    model.inputs.suction_pressure = 1.3e5
    state = model.get_state()
    other = CompressorModel(load_parameters("lbp_r134a"))
    other.set_state(state)
    assert other.inputs.suction_pressure == 1.3e5 and other.outputs() == model.outputs()


def test_the_revolution_figures_are_the_revolutions_own_not_the_inputs_after_it():
    """Lines moved at a communication point without a new revolution leave the last revolution's mass
    flow, efficiencies and discharge temperature as they were (they come from its totals alone)."""
    model = CompressorModel(load_parameters("lbp_r134a"))
    model.advance_to(0.05)
    names = ("mass_flow", "volumetric_efficiency", "isentropic_efficiency", "discharge_temperature")
    before = {n: model.outputs()[n] for n in names}
    model.inputs.suction_pressure, model.inputs.discharge_pressure = 1.6e5, 10e5
    assert {n: model.outputs()[n] for n in names} == before
