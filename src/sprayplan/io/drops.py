"""Drop observations for fitting the sprinkler: CSV ``x,y,z`` in metres.

``x``, ``y`` are horizontal offsets from the nozzle's ground point along the sprinkler's
axes, ``z`` the drop's height above ground. A header line is optional.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from .csvfield import numeric_rows, parse_number


def read_drops(path: str | Path) -> np.ndarray:
    """Drops ``(n, 3)`` in metres."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    header, rows = numeric_rows(path, 3)
    cols = [0, 1, 2]
    if header is not None:
        try:
            cols = [header.index(name) for name in ("x", "y", "z")]
        except ValueError:
            raise InputError(f"{path}:1: header {header} must name columns x, y, z") from None
    drops = [[parse_number(cells[c], f"{path}:{number}") for c in cols] for number, cells in rows]
    if not drops:
        raise InputError(f"{path}: no drop rows found")
    return np.array(drops)
