"""ArduPilot geofence files.

- ``.fen``: Mission Planner's polygon fence file: one ``lat lon`` per line, the return
  point first, then the inclusion polygon closed on its first vertex (pymavlink's
  ``MAVFenceLoader`` reads it);
- ``.fence``: the mission-protocol fence (ArduPilot 4.0+, ``FENCE_TYPE`` polygon): fence
  items in ``QGC WPL 110`` text, an inclusion polygon for the field and an exclusion polygon
  for each hole, as MAVProxy's ``fence load`` reads it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.plan import Plan
from ..vehicle.geofence import geofence
from ..vehicle.mission import fence_items
from .atomic import write_text
from .waypoints import write_items


def write_fen(plan: Plan, path: str | Path) -> Path:
    inclusion = geofence(plan, "ardupilot").inclusion
    home = plan.field.to_geodetic(plan.start)[0]
    rows = np.vstack([home, inclusion, inclusion[:1]])
    return write_text(path, "".join(f"{lat:.8f} {lon:.8f}\n" for lat, lon in rows))


def write_fence(plan: Plan, path: str | Path) -> Path:
    return write_items(fence_items(plan), path)
