"""Compressor maps (compressor.map): the map file checked, each point an operating point of the
detailed model, the AHRI 540 fit reproducing its points within its reported residuals, and every
point's powers balanced."""
import json
import math

import numpy as np
import pytest
from CoolProp.CoolProp import PropsSI

import compressor
from compressor.errors import ParameterError
from compressor.map import evaluate_ahri, parse_map, run_map
from compressor.parameters import load_parameters
from compressor.periodic import Periodicity

SMALL = {"base": "lbp_r134a", "evaporating": ["-30 degC", "-25 degC", "-20 degC", "-15 degC"],
         "condensing": ["40 degC", "50 degC", "60 degC"], "return_gas": "32.2 degC", "liquid": "32.2 degC",
         "duration": "1 s"}


def test_a_broken_map_file_reports_every_problem_with_its_key():
    broken = {"base": "table1", "evaporating": ["-25 degC", "40 degC"], "condensing": ["30 degC"],
              "liquid": "30 degC", "subcooling": "5 K", "speed": "50 Hz"}
    with pytest.raises(ParameterError) as info:
        parse_map(broken)
    problems = info.value.problems
    for text in ("speed: unknown key", "base: 'table1' does not run a refrigerant",
                 "evaporating: every evaporating temperature must lie below every condensing one",
                 "return_gas: missing", "liquid: give the liquid's temperature or a subcooling",
                 "evaporating, condensing: 2 points, the AHRI 540 polynomial's 10 coefficients"):
        assert any(p.startswith(text) for p in problems), (text, problems)


@pytest.fixture(scope="module")
def small_map(tmp_path_factory):
    out = tmp_path_factory.mktemp("map")
    content = run_map(parse_map(SMALL), out, workers=2, progress=False)
    return content, out


def test_each_point_is_the_detailed_models_operating_point(small_map):
    """Two points of the map recomputed by compressor.operating_point at their dew pressures, with
    the map's return gas and cap: the same mass flow and shaft power to the last bits (the same
    code, in a Dask worker there); and the point's capacity m (h(p_s, T_return) - h_liquid)."""
    content, _ = small_map
    assert len(content["points"]) == 12 and all(p["status"] == "ok" for p in content["points"])
    for point in (content["points"][0], content["points"][-1]):
        params = load_parameters("lbp_r134a").with_values({
            "gas.suction_pressure": point["suction_pressure"], "gas.discharge_pressure": point["discharge_pressure"],
            "gas.suction_temperature": 305.35})
        again = compressor.operating_point(params, Periodicity(max_time=1.0))
        assert again.figures["mass_flow"] == point["mass_flow"]
        assert again.figures["shaft_power"] == point["shaft_power"]
        assert point["suction_pressure"] == pytest.approx(PropsSI("P", "T", point["evaporating"] + 273.15, "Q", 1,
                                                                  "R134a"), rel=1e-12)
        h_in = PropsSI("H", "P", point["suction_pressure"], "T", 305.35, "R134a")
        h_liquid = PropsSI("H", "P", point["discharge_pressure"], "T", 305.35, "R134a")
        assert point["capacity"] == pytest.approx(point["mass_flow"] * (h_in - h_liquid), rel=1e-12)


def test_the_mass_flow_follows_the_pressure_ratio(small_map):
    """At a fixed evaporating temperature the mass flow falls as the condensing one rises (the
    re-expansion of the clearance volume's gas: the volumetric efficiency falls with the pressure
    ratio), and it rises with the evaporating temperature (denser suction gas)."""
    content, _ = small_map
    flow = np.array([p["mass_flow"] for p in content["points"]]).reshape(4, 3)
    efficiency = np.array([p["volumetric_efficiency"] for p in content["points"]]).reshape(4, 3)
    assert np.all(np.diff(flow, axis=1) < 0.0) and np.all(np.diff(flow, axis=0) > 0.0)
    assert np.all(np.diff(efficiency, axis=1) < 0.0)


def test_the_ahri_fit_reproduces_its_points_within_its_reported_residuals(small_map):
    """The polynomial of map.json at each point gives the point's value plus its stated residual
    (to rounding), and the largest residual is small: the detailed model's map is smooth (measured
    1.4e-2 on the mass flow and 7.9e-3 on the power over the 20 points of models/maps/lbp_r134a.toml;
    12 points here, 10 coefficients)."""
    content, out = small_map
    stored = json.loads((out / "map.json").read_text())
    for quantity in ("mass_flow", "shaft_power"):
        fit = stored["ahri540"][quantity]
        assert len(fit["coefficients"]) == 10 and fit["unit"] in ("kg/s", "W") and len(fit["residuals"]) == 12
        for residual in fit["residuals"]:
            value = evaluate_ahri(fit["coefficients"], residual["evaporating"], residual["condensing"])
            assert value == pytest.approx(residual["value"] * (1.0 + residual["relative"]), rel=1e-9)
        assert 0.0 < fit["largest_relative_residual"] < 3e-2
    header = (out / "map.csv").read_text().splitlines()[0]
    assert header.startswith("evaporating (degC),condensing (degC),suction_pressure (Pa)")


def test_every_points_shaft_power_is_its_indicated_power_and_the_bearings_friction(small_map):
    """Per point: shaft power = indicated power + both bearings' friction power + the films' work on
    the orbits (~0.35 % of the shaft power, test_periodic.py): the remainder after the friction is
    positive and below 1 % of the shaft power."""
    content, _ = small_map
    assert len(content["points"]) == 12
    for point in content["points"]:
        rest = point["shaft_power"] - point["indicated_power"] - point["upper_friction_power"] - point["lower_friction_power"]
        assert 0.0 < rest < 1e-2 * point["shaft_power"], point
        assert math.isfinite(point["cop"]) and 1.0 < point["cop"] < 5.0
