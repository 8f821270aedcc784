"""Outputs of every bundled case and every FMU are bit-identical to the stored ones
(tests/data/identity.npz): a restructuring of the code must not change a single bit. The store
changes only with a deliberate change of the model: python tests/regenerate_identity.py --confirm.
A column the store does not hold (a new output) is not compared; every stored column is."""
import numpy as np
import pytest

import identity_cases

STORED = identity_cases.stored()


@pytest.fixture(scope="module")
def computed(system_dir):
    return identity_cases.run_all(system_dir)


@pytest.mark.parametrize("case", sorted(STORED))
def test_outputs_are_bit_identical_to_the_stored_ones(computed, case):
    assert case in computed, f"the store has {case}, the cases do not"
    for column, stored in STORED[case].items():
        assert column in computed[case], f"{case}: the stored column {column} is not computed any more"
        got = np.asarray(computed[case][column], dtype=float)
        assert got.shape == stored.shape, f"{case}/{column}: {got.size} values, stored {stored.size}"
        differ = np.flatnonzero(got.view(np.uint64) != stored.view(np.uint64))
        assert differ.size == 0, (f"{case}/{column}: {differ.size} of {got.size} values differ, first at index "
                                  f"{differ[0]}: {got.flat[differ[0]]!r} vs stored {stored.flat[differ[0]]!r}")


def test_the_store_holds_every_case_of_every_bundled_theory_the_contact_regime_and_the_real_gas():
    # a theory added to the films registry has no stored outputs until they are regenerated on purpose
    theories = identity_cases.THEORIES
    expected = {f"library_{engine}_{theory}" for engine in identity_cases.LIBRARY_END for theory in theories}
    expected |= {f"library_native_{case}" for case in identity_cases.CONTACT} | {"library_python_startup"}
    expected |= {f"library_native_{case}" for case in identity_cases.REAL_GAS} | {"library_python_lbp_r134a"}
    expected |= {f"fmu_{theory}" for theory in theories} | {"fmu_startup", "fmu_lbp_r134a", "system"}
    assert set(STORED) == expected
    # the contact regime is covered: the journals of the stored start-up ride their asperities
    assert np.min(STORED["library_native_startup"]["upper_film_parameter"]) < 1.0
    assert np.max(STORED["library_native_thin_oil"]["upper_contact_force"]) > 1.0
    # the real gas is: its reeds open and it pumps
    assert np.max(STORED["library_native_lbp_r134a"]["discharge_valve_lift"]) > 0.0
    assert np.max(STORED["fmu_lbp_r134a"]["mass_flow"]) > 0.0
