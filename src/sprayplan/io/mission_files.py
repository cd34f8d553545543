"""Mission files read back for an upload: what each file holds for the vehicle, by suffix."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..vehicle.mavlink import mavlink


def read_upload(path: str | Path) -> list[tuple[int, list]]:
    """``[(MAV_MISSION_TYPE, items), ...]`` of a ``.plan`` (mission, fence and rally), a
    ``.waypoints`` (a mission, or a fence when every item is a fence item) or a ``.fence``."""
    from .qgcplan import read_missions
    from .waypoints import read_items

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".plan":
        return read_missions(path)
    if suffix in (".waypoints", ".fence"):
        items = read_items(path)
        fence = suffix == ".fence" or all(5000 <= i.command < 5100 for i in items)
        return [(mavlink.MAV_MISSION_TYPE_FENCE if fence else mavlink.MAV_MISSION_TYPE_MISSION, items)]
    raise InputError(f"{path}: upload takes a .waypoints, .fence or .plan file")
