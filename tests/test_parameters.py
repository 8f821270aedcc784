"""Parameter files: the bundled set loads, and a broken file reports every problem at once."""
import math
import re

import pytest

from compressor.errors import ParameterError
from compressor.parameters import load_parameters, models_dir


def test_table1_has_the_papers_values_in_si():
    p = load_parameters("table1")
    assert p.mechanism.crank_radius == pytest.approx(7.5e-3)
    assert p.bearings.upper_clearance == pytest.approx(15e-6)
    assert p.bearings.viscosity == pytest.approx(0.005)
    assert p.operation.initial_speed == pytest.approx(2990 * 2 * math.pi / 60)
    assert p.operation.preload_x == pytest.approx(85.0)
    assert math.pi * p.mechanism.piston_diameter ** 2 / 4 == pytest.approx(415.5e-6, rel=1e-3)


def test_a_broken_file_reports_all_problems_with_key_names(tmp_path):
    text = (models_dir() / "table1.toml").read_text()
    text = text.replace('upper_clearance = "15 um"', 'upper_clearance = "-15 um"')
    text = text.replace('viscosity = "0.005 Pa.s"', 'viscosity = "0.005 kg"')
    text = text.replace('rod_length = "28 mm"', 'rod_length = "5 mm"')
    text = text.replace('piston_mass = "43 g"', 'piston_mass = 0.043')
    text = re.sub(r"^lower_length = .*\n", "", text, flags=re.M)
    text = text.replace('[motor]\n', '[motor]\nfrequency = "50 Hz"\n')
    path = tmp_path / "broken.toml"
    path.write_text(text)
    with pytest.raises(ParameterError) as info:
        load_parameters(path)
    problems = "\n".join(info.value.problems)
    assert "bearings.upper_clearance: must be >0" in problems
    assert "bearings.viscosity: wrong unit in '0.005 kg'" in problems
    assert "mechanism.piston_mass: needs a unit" in problems
    assert "bearings.lower_length: missing" in problems
    assert "motor.frequency: unknown key" in problems
    assert len(info.value.problems) == 5
    # once the single-value problems are mended, the geometry is checked
    fixed = text.replace('"-15 um"', '"15 um"').replace('"0.005 kg"', '"0.005 Pa.s"')
    fixed = fixed.replace("piston_mass = 0.043", 'piston_mass = "43 g"').replace('frequency = "50 Hz"\n', "")
    fixed = fixed.replace('lower_clearance', 'lower_length = "8 mm"\nlower_clearance', 1)
    path.write_text(fixed)
    with pytest.raises(ParameterError, match="crank_radius must be smaller than mechanism.rod_length"):
        load_parameters(path)


def test_unknown_set_and_invalid_toml_are_clear(tmp_path):
    with pytest.raises(ParameterError, match="no parameter set 'nosuch'.*table1"):
        load_parameters("nosuch")
    bad = tmp_path / "bad.toml"
    bad.write_text("[mechanism\ncrank_radius = 1")
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_parameters(bad)


def test_overrides_are_validated():
    p = load_parameters("table1")
    assert p.replace(bearings__upper_clearance=12e-6).bearings.upper_clearance == 12e-6
    with pytest.raises(ParameterError) as info:
        p.with_values({"bearings.upper_clearance": 0.0, "bearings.model": "medium", "nope.x": 1.0})
    assert len(info.value.problems) == 3


def test_a_file_from_before_the_engine_key_still_loads_and_a_bad_engine_is_named(tmp_path):
    text = re.sub(r"^engine = .*\n", "", (models_dir() / "table1.toml").read_text(), flags=re.M)
    older = tmp_path / "older.toml"
    older.write_text(text)
    assert load_parameters(older).integrator.engine == "native"
    older.write_text(text.replace("[integrator]\n", '[integrator]\nengine = "fortran"\n'))
    with pytest.raises(ParameterError, match=r"integrator.engine: must be one of \['native', 'python'\]"):
        load_parameters(older)


def test_a_file_with_the_removed_tangent_refresh_key_is_refused_naming_it(tmp_path):
    text = (models_dir() / "table1.toml").read_text().replace('step_growth = 1.25', 'tangent_refresh = 1\nstep_growth = 1.25')
    (tmp_path / "old.toml").write_text(text)
    with pytest.raises(ParameterError, match=r"integrator\.tangent_refresh: unknown key"):
        load_parameters(tmp_path / "old.toml")


def test_the_finite_model_is_accepted_with_its_regions_and_its_l_over_d_range():
    p = load_parameters("table1")
    assert p.replace(bearings__model="finite").bearings.model == "finite"
    assert p.replace(bearings__model="finite", bearings__region="reynolds").bearings.region == "reynolds"
    with pytest.raises(ParameterError, match="bearings.region: 'fixed' does not apply to the finite model"):
        p.replace(bearings__model="finite", bearings__region="fixed")
    with pytest.raises(ParameterError, match="bearings.region: 'reynolds' does not apply to the short model"):
        p.replace(bearings__region="reynolds")
    with pytest.raises(ParameterError, match=r"bearings.lower_length \(with lower_radius\): L/D = 2.5 outside the finite model's range"):
        p.replace(bearings__model="finite", bearings__lower_length=40e-3)


@pytest.mark.parametrize("clearance, says", [
    (1e12, "1e+12 m is outside the plausible range [1e-07 m, 0.001 m] of its radial clearance"),   # a hostile host's value
    (0.2e-3, "is 0.025 times the journal radius 0.008 m"),         # c / R = 2.5 %: no longer a thin film
    (1e-6, "is not above 6 times bearings.upper_surface_roughness 2e-07 m"),
])
def test_a_clearance_out_of_the_films_range_is_refused_naming_it(clearance, says):
    with pytest.raises(ParameterError) as info:
        load_parameters("table1").with_values({"bearings.upper_clearance": clearance})
    assert [p for p in info.value.problems if p.startswith("bearings.upper_clearance: ") and says in p], info.value.problems
    assert not any("lower_clearance" in p for p in info.value.problems)


def test_the_largest_clearance_of_a_thin_film_is_accepted():
    assert load_parameters("table1").with_values({"bearings.upper_clearance": 80e-6}).bearings.upper_clearance == 80e-6


def test_decimal_quantities_convert_to_the_float_nearest_their_exact_si_value(tmp_path):
    """'1.1 bar' is 110000.0 (1.1 x 1e5 in floats is 110000.00000000001): a host that sets
    discharge_pressure = 110000 against a suction pressure written "1.1 bar" is not refused, and
    equal pressures written alike compare equal."""
    from compressor.units import parse_quantity
    assert parse_quantity("1.1 bar") == (110000.0, "pressure")
    assert parse_quantity("2.5 kg.mm2") == (2.5e-6, "inertia") and parse_quantity("7.5 mm") == (0.0075, "length")
    assert parse_quantity("2990 rpm")[0] == 2990 * 2 * math.pi / 60   # not decimal: the float factor
    p = load_parameters("table1")
    assert p.gas.suction_pressure == 110000.0
    assert p.with_values({"gas.discharge_pressure": 110000.0}).gas.discharge_pressure == p.gas.suction_pressure
    with pytest.raises(ValueError, match="'1,1' is not a number"):
        parse_quantity("1,1 bar")
