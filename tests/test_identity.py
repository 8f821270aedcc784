"""Outputs of every bundled case and every FMU are bit-identical to the stored ones
(tests/data/identity.npz): a restructuring of the code must not change a single bit. The store
changes only with a deliberate change of the model: python tests/regenerate_identity.py --confirm."""
import numpy as np
import pytest

import identity_cases


@pytest.fixture(scope="module")
def computed(system_dir):
    return identity_cases.run_all(system_dir)


@pytest.mark.parametrize("case", sorted(np.load(identity_cases.STORE).files))
def test_outputs_are_bit_identical_to_the_stored_ones(computed, case):
    stored = np.load(identity_cases.STORE)[case]
    got = computed[case]
    assert got.shape == stored.shape, f"{case}: {got.size} values, stored {stored.size}"
    differ = np.flatnonzero(got.view(np.uint64) != stored.view(np.uint64))
    assert differ.size == 0, (f"{case}: {differ.size} of {got.size} values differ, first at index {differ[0]}: "
                              f"{got[differ[0]]!r} vs stored {stored[differ[0]]!r}")


def test_the_store_holds_every_case_of_every_bundled_theory():
    # a theory added to the films registry has no stored outputs until they are regenerated on purpose
    theories = identity_cases.THEORIES
    expected = {f"library_{engine}_{theory}" for engine in identity_cases.LIBRARY_END for theory in theories}
    expected |= {f"fmu_{theory}" for theory in theories} | {"system"}
    assert set(np.load(identity_cases.STORE).files) == expected
