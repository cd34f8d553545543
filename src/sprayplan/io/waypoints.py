"""Mission Planner / QGroundControl plain-text missions: ``QGC WPL 110``.

One item per line, tab-separated: ``INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON ALT
AUTOCONTINUE``. Coordinates are written with 8 decimals (about 1 mm; pymavlink's own
``save()`` rounds to 6, about 11 cm). The same format carries fence and rally items.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from ..errors import InputError
from ..vehicle.mission import MissionItem
from .atomic import write_text

HEADER = "QGC WPL 110"


def _number(value: float) -> str:
    if math.isnan(value):
        return "nan"
    return f"{value:.8f}".rstrip("0").rstrip(".") if value != int(value) else f"{int(value)}"


def to_text(items: Sequence[MissionItem]) -> str:
    lines = [HEADER]
    for seq, item in enumerate(items):
        cells = [str(seq), str(item.current), str(item.frame), str(item.command)]
        cells += [_number(float(p)) for p in item.params]
        cells += [f"{item.x:.8f}", f"{item.y:.8f}", f"{item.z:.6f}", str(item.autocontinue)]
        lines.append("\t".join(cells))
    return "\n".join(lines) + "\n"


def write_items(items: Sequence[MissionItem], path: str | Path) -> Path:
    """Write mission (or fence, or rally) items as a ``QGC WPL 110`` file, atomically."""
    return write_text(path, to_text(items))


def read_items(path: str | Path) -> list[MissionItem]:
    """Mission items of a ``QGC WPL 110`` file (errors name the file and line)."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not UTF-8 text") from None
    if not lines or lines[0].strip() != HEADER:
        raise InputError(f"{path}:1: not a '{HEADER}' waypoint file")
    items = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip() or line.startswith("#"):
            continue
        cells = line.split()
        if len(cells) != 12:
            raise InputError(f"{path}:{number}: expected 12 values, got {len(cells)}")
        try:
            seq, current, frame, command = (int(c) for c in cells[:4])
            values = [float(c) for c in cells[4:11]]
            autocontinue = int(cells[11])
        except ValueError:
            raise InputError(f"{path}:{number}: a value is not a number") from None
        if any(math.isinf(v) for v in values):  # NaN is a legal "unused" parameter, infinity is not
            raise InputError(f"{path}:{number}: a value is infinite")
        if seq != len(items):
            raise InputError(f"{path}:{number}: item index {seq}, expected {len(items)}")
        items.append(
            MissionItem(
                command, frame, tuple(values[:4]), values[4], values[5], values[6], current, autocontinue
            )
        )
    if not items:
        raise InputError(f"{path}: no mission items")
    return items
