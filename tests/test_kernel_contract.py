"""The contract between native.py and the C kernel is written once (compressor/kernel_contract.py)
and checked field by field: a kernel compiled with another contract is refused, with a message
naming the first field that differs."""
import dataclasses
import re

import pytest

from compressor import declarations, kernel_contract, native


def test_the_loaded_kernel_reports_exactly_the_python_contract():
    lib = native.load_library()
    assert native.reported_contract(lib) == kernel_contract.expected()
    sizes = {(g, n): o for g, n, o, s in kernel_contract.expected() if n == "SIZE"}
    # the records of the model's fields have the sizes of their declarations
    totals, cylinder = len(declarations.TOTAL_FIELDS), len(declarations.CYLINDER_FIELDS)
    assert sizes[("row", "SIZE")] == len(declarations.SUMMARY_FIELDS) == 16 + totals == 28
    assert sizes[("film", "SIZE")] == len(declarations.FilmValues._fields) == 10
    assert sizes[("output", "SIZE")] == len(declarations.EVALUATION_FIELDS) + 2 * 10
    assert sizes[("cylinder", "SIZE")] == cylinder == 25 and sizes[("totals", "SIZE")] == totals == 12
    # the inputs, the polytropic gas (2), the real gas (its record), the lines (3 each)
    assert sizes[("input", "SIZE")] == len(declarations.INPUTS) + 2 + cylinder + 2 * 3
    assert sizes[("fail", "SIZE")] == 12 and sizes[("tangent", "SIZE")] == 22


def test_a_python_table_with_two_fields_swapped_is_refused_naming_the_first(monkeypatch):
    lib = native.load_library()   # compiled from the table as it is
    fields = list(kernel_contract.CONFIG.fields)
    names = [f.name for f in fields]
    i, j = names.index("crank_radius"), names.index("rod_length")
    fields[i], fields[j] = fields[j], fields[i]
    monkeypatch.setitem(kernel_contract.RECORDS, "config", dataclasses.replace(kernel_contract.CONFIG, fields=tuple(fields)))
    problem = kernel_contract.first_difference(native.reported_contract(lib))
    assert problem is not None and f"config.crank_radius at offset {i}" in problem and "config.rod_length" in problem


def _enum_line(header, name):
    """The one line of the generated header that declares enumerator `name`."""
    found = re.findall(rf"^    {name},.*\n", header, flags=re.M)
    assert len(found) == 1, name
    return found[0]


def test_a_kernel_built_from_a_header_with_two_fields_swapped_is_refused_at_load(tmp_path):
    header = kernel_contract.header()
    a, b = _enum_line(header, "ST_REV_INDEX"), _enum_line(header, "ST_REV_T_START")
    swapped = header.replace(a, "@").replace(b, a).replace("@", b)
    target = tmp_path / "swapped.so"
    native.compile_kernel(target, header=swapped)
    with pytest.raises(native.KernelUnavailable, match=re.escape("state.rev_index at offset 7")) as info:
        native._open(target)
    assert "state.rev_index at offset 6" in str(info.value)   # what kernel_contract.py has


def test_a_code_table_that_differs_is_named():
    reported = [f if f[:2] != ("failure", "seizure") else ("failure", "seizure", 9, 0)
                for f in kernel_contract.expected()]
    assert "failure.seizure at offset 9" in kernel_contract.first_difference(reported)


def test_the_generated_header_names_every_field_once():
    header = kernel_contract.header()
    for record in kernel_contract.RECORDS.values():
        for f in record.fields:
            _enum_line(header, f"{record.prefix}_{f.name.upper()}")
