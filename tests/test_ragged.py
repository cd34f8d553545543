"""Index arithmetic for ragged arrays against the plain loop it replaces."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from sprayplan.geometry.ragged import owners_and_places, ranges

sizes = st.lists(st.integers(0, 6), max_size=12)


@given(sizes)
def test_owners_and_places_number_every_run_from_zero(run_sizes):
    owner, place = owners_and_places(np.array(run_sizes, int))
    expected = [(k, j) for k, size in enumerate(run_sizes) for j in range(size)]
    assert list(zip(owner.tolist(), place.tolist(), strict=True)) == expected


@given(st.lists(st.tuples(st.integers(-50, 50), st.integers(0, 6)), max_size=12))
def test_ranges_concatenate_the_aranges(pairs):
    starts = np.array([a for a, _ in pairs], int)
    lengths = np.array([n for _, n in pairs], int)
    expected = [a + j for a, n in pairs for j in range(n)]
    assert ranges(starts, lengths).tolist() == expected
