"""Drop observations for fitting the sprinkler: CSV ``x,y,z`` in metres.

``x``, ``y`` are horizontal offsets from the nozzle's ground point along the sprinkler's
axes, ``z`` the drop's height above ground. A header line is optional.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .csvfield import read_columns


def read_drops(path: str | Path) -> np.ndarray:
    """Drops ``(n, 3)`` in metres."""
    return read_columns(path, ("x", "y", "z"), "drop")
