"""A measured lateral deposit pattern: CSV ``offset_m,deposit``.

One row per sample along a string or a line of cards laid across the flight line:
``offset_m`` is the signed distance (m) from the track, left of the direction of travel
positive; ``deposit`` the amount caught there, in any unit (it is normalised). Several passes
over one string may repeat offsets; they are averaged. A header line is optional.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .csvfield import read_columns


def read_pattern_samples(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Offsets (m) and deposits of a pattern test."""
    values = read_columns(path, ("offset_m", "deposit"), "pattern")
    return values[:, 0], values[:, 1]
