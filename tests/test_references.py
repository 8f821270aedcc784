"""CI validation of FMU outputs against the committed references (models/crosscheck/, Cross-Check layout).

Regenerate on purpose only: python tests/regenerate_references.py --confirm
"""
from pathlib import Path

from reference_check import case_files, compare, reference, run_case


def test_compressor_default_experiment_matches_its_reference(fmu_path):
    opts, inputs = case_files("compressor")
    result = run_case("compressor", Path(fmu_path).parent, opts, inputs)
    problems = compare(result, reference("compressor"))
    assert not problems, "\n".join(problems)


def test_finite_bearing_default_experiment_matches_its_reference(fmu_path):
    opts, inputs = case_files("finite")
    result = run_case("finite", Path(fmu_path).parent, opts, inputs)
    problems = compare(result, reference("finite"))
    assert not problems, "\n".join(problems)


def test_start_from_rest_matches_its_reference(fmu_path):
    """The bundled `startup` set through the FMU: from rest on the asperities up to speed."""
    opts, inputs = case_files("startup")
    result = run_case("startup", Path(fmu_path).parent, opts, inputs)
    problems = compare(result, reference("startup"))
    assert not problems, "\n".join(problems)


def test_system_matches_its_reference(system_dir):
    opts, inputs = case_files("system")
    problems = compare(run_case("system", system_dir, opts, inputs), reference("system"))
    assert not problems, "\n".join(problems)


def test_a_changed_clearance_fails_the_check_naming_the_signal_and_the_deviation(fmu_path):
    opts, inputs = case_files("compressor")
    result = run_case("compressor", Path(fmu_path).parent, opts, inputs,
                      start_values={"upper_clearance": 14e-6}, stop_time=0.2)
    problems = compare(result, reference("compressor"), stop_time=0.2)
    assert any(p.startswith("upper_h_min_step: revolution") and "%" in p for p in problems), problems
    # the lower bearing's clearance did not change: its film is not named
    assert not any(p.startswith("lower_h_min_step") for p in problems), problems
