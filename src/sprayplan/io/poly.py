"""Mission Planner polygon files (``.poly``): one ``lat lon`` vertex per line.

Lines starting with ``#`` are comments; the closing point may be repeated or not.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from .csvfield import _text_lines, parse_number
from .shape import FieldShape, checked_latlon


def read_field(path: Path) -> FieldShape:
    points = []
    for number, line in enumerate(_text_lines(path), start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        cells = text.replace(",", " ").split()
        where = f"{path}:{number}"
        if len(cells) < 2:
            raise InputError(f"{where}: expected 'lat lon', got {text!r}")
        lat, lon = parse_number(cells[0], where), parse_number(cells[1], where)
        points.append(checked_latlon(lat, lon, where))
    if len(points) < 3:
        raise InputError(f"{path}: {len(points)} vertices; a field needs at least 3")
    return FieldShape(np.array(points), (), Path(path).stem, str(path))
