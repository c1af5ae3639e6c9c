"""The compiled enumerator against the Python generator, row by row and in order (docs/spec.md §4)."""

import numpy as np
import pytest

from verifier.engine.animals import animal_cells
from verifier.world.enumerate import fixed_configurations, mirror_classes
from verifier.world.grid import unpack


@pytest.mark.parametrize("mirror", [False, True])
@pytest.mark.parametrize("n", range(1, 9))
def test_same_animals_in_same_order(n, mirror):
    source = mirror_classes if mirror else fixed_configurations
    expected = [[list(cell) for cell in unpack(mask)] for mask in source(n)]
    got = animal_cells(n, mirror)
    assert got.shape == (len(expected), n, 2)
    assert got.dtype == np.int8
    assert got.tolist() == expected


@pytest.mark.parametrize("n, fixed, up_to_mirror", [(9, 77359, 38797), (10, 362671, 181530)])
def test_counts_match_oeis(n, fixed, up_to_mirror):
    assert len(animal_cells(n, False)) == fixed
    assert len(animal_cells(n, True)) == up_to_mirror


def test_rejects_out_of_range():
    for n in (0, 15):
        with pytest.raises(ValueError):
            animal_cells(n, False)
