"""The contract between native.py and the C kernel is written once (compressor/kernel_contract.py)
and checked field by field: a kernel compiled with another contract is refused, with a message
naming the first field that differs."""
import re

import pytest

from compressor import kernel_contract, native


def test_the_loaded_kernel_reports_exactly_the_python_contract():
    lib = native.load_library()
    assert native.reported_contract(lib) == kernel_contract.expected()
    sizes = {(g, n): o for g, n, o, s in kernel_contract.expected() if n == "SIZE"}
    assert sizes[("output", "SIZE")] == 25 and sizes[("row", "SIZE")] == 16 and sizes[("fail", "SIZE")] == 10
    assert sizes[("tangent", "SIZE")] == 22


def test_a_python_table_with_two_fields_swapped_is_refused_naming_the_first(monkeypatch):
    lib = native.load_library()   # compiled from the table as it is
    config = list(kernel_contract.CONFIG)
    i, j = config.index(("crank_radius", 1)), config.index(("rod_length", 1))
    config[i], config[j] = config[j], config[i]
    monkeypatch.setitem(kernel_contract.RECORDS, "config", ("CFG", tuple(config)))
    problem = kernel_contract.first_difference(native.reported_contract(lib))
    assert problem is not None and "config.crank_radius at offset 1" in problem and "config.rod_length" in problem


def test_a_kernel_built_from_a_header_with_two_fields_swapped_is_refused_at_load(tmp_path):
    header = kernel_contract.header()
    a, b = "    ST_REV_INDEX,\n", "    ST_REV_T_START,\n"
    assert header.count(a) == 1 and header.count(b) == 1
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
    for group, (prefix, table) in kernel_contract.RECORDS.items():
        for name, _ in table:
            assert len(re.findall(rf"^    {prefix}_{name.upper()},", header, flags=re.M)) == 1, (group, name)
