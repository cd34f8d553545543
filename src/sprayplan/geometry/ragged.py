"""Index arithmetic for ragged arrays: many variable-length runs laid out one after another."""

from __future__ import annotations

import numpy as np


def owners_and_places(sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For runs of ``sizes`` laid end to end: the run each element belongs to and its place
    in that run (both ``(sum(sizes),)``)."""
    sizes = np.asarray(sizes, int)
    owner = np.repeat(np.arange(len(sizes)), sizes)
    return owner, np.arange(len(owner)) - (np.cumsum(sizes) - sizes)[owner]


def ranges(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """The indices ``starts[k], ..., starts[k] + lengths[k] - 1`` for every ``k``, in order."""
    owner, place = owners_and_places(lengths)
    return np.asarray(starts, int)[owner] + place
