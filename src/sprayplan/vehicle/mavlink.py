"""pymavlink, imported for MAVLink 2 (mission types, MISSION_ITEM_INT).

pymavlink picks its protocol version from the ``MAVLINK20`` environment variable when it
is first imported, so this module sets it before the import; every other module imports
``mavlink`` from here.
"""

from __future__ import annotations

import os

os.environ.setdefault("MAVLINK20", "1")

from pymavlink import mavutil  # noqa: E402

mavlink = mavutil.mavlink

__all__ = ["mavlink", "mavutil"]
