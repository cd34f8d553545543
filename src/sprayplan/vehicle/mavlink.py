"""pymavlink, imported for MAVLink 2 (mission types, MISSION_ITEM_INT).

pymavlink picks its protocol version from the ``MAVLINK20`` environment variable when it
is first imported, so this module sets it before the import; every other module imports
``mavlink`` (the ArduPilot dialect's messages and enums) and ``mavutil`` from here.
``mavutil`` (connections and logs, and every dialect: 0.1 s) is imported only when first
asked for: writing a mission file needs just the dialect.
"""

from __future__ import annotations

import os
from types import ModuleType

os.environ.setdefault("MAVLINK20", "1")

from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

__all__ = ["mavlink", "mavutil"]  # noqa: F822 (mavutil: from __getattr__)


def __getattr__(name: str) -> ModuleType:
    if name == "mavutil":
        from pymavlink import mavutil

        return mavutil
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
