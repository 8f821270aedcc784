"""The declarations (compressor/declarations.py) as the rest of the code reads them: one name per
field, every bundled set within its plausible ranges, the reference page written from them."""
from pathlib import Path

import pytest

from compressor import declarations, kernel_contract, variables_page
from compressor.errors import ParameterError
from compressor.interface import all_variables, cylinder_variables, motor_variables
from compressor.parameters import load_parameters, models_dir

ROOT = Path(__file__).resolve().parents[1]


def test_the_reference_page_is_the_one_the_declarations_write():
    page = (ROOT / "docs" / "variables.md").read_text()
    assert page == variables_page.markdown(), "docs/variables.md is stale: python -m compressor.variables_page > docs/variables.md"


@pytest.mark.parametrize("variables", [all_variables, motor_variables, cylinder_variables])
def test_every_fmu_variable_has_one_name_a_unit_and_a_description(variables):
    table = variables()
    names = [v.name for v in table]
    assert len(names) == len(set(names))
    for v in table:
        assert v.description, v.name
        assert (v.unit != "") == (v.type == "Real"), v.name


def test_each_kernel_field_has_one_name_per_record():
    for record in kernel_contract.RECORDS.values():
        assert len(record.names) == len(set(record.names)), record.group


@pytest.mark.parametrize("name", sorted(p.stem for p in models_dir().glob("*.toml")))
def test_every_bundled_set_lies_within_the_plausible_ranges(name):
    params = load_parameters(name)   # refused otherwise, naming the key
    for p in declarations.PARAMETERS:
        if p.plausible is not None:
            for key in p.keys():
                assert p.plausible[0] <= params.values[key] <= p.plausible[1], key


@pytest.mark.parametrize("key", ["bearings.viscosity", "mechanism.crank_mass", "motor_rotor.unbalance"])
def test_an_absurd_value_is_refused_naming_its_key_and_range(key):
    absurd = 1e300
    with pytest.raises(ParameterError) as info:
        load_parameters("table1").with_values({key: absurd})
    (problem,) = info.value.problems
    assert problem.startswith(f"{key}: 1e+300 ") and "outside the plausible range" in problem
