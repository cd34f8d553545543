"""Telemetry logs (``.tlog``): the MAVLink stream a ground station records, read with
pymavlink. What :mod:`sprayplan.vehicle.resume` needs of one: where the vehicle was when it
last flew its mission in AUTO, and which mission item it was flying to.

ArduCopter's AUTO is ``custom_mode`` 3; positions come from ``GLOBAL_POSITION_INT``, the item
from ``MISSION_CURRENT``, the mode from the autopilot's ``HEARTBEAT``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..vehicle.mavlink import mavlink, mavutil

COPTER_AUTO = 3


@dataclass(frozen=True)
class MissionStop:
    """Where an AUTO mission was left: position (degrees), the mission item it was flying
    to, and the log's time of it (s, the vehicle's clock)."""

    lat: float
    lon: float
    item: int | None
    time_s: float


def read_mission_stop(path: str | Path) -> MissionStop:
    """The last position (and mission item) of the log while the vehicle flew in AUTO."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    try:
        log = mavutil.mavlink_connection(str(path), dialect="ardupilotmega")
    except Exception as exc:  # pymavlink raises bare exceptions for unreadable files
        raise InputError(f"{path}: not a MAVLink telemetry log ({exc})") from None
    auto = False
    item = None
    stop = None
    seen = 0
    try:
        while True:
            try:
                message = log.recv_match(type=["HEARTBEAT", "GLOBAL_POSITION_INT", "MISSION_CURRENT"])
            except Exception as exc:
                raise InputError(f"{path}: the log is damaged after {seen} messages ({exc})") from None
            if message is None:
                break
            seen += 1
            kind = message.get_type()
            if kind == "HEARTBEAT" and message.type != mavlink.MAV_TYPE_GCS and message.autopilot != 8:
                auto = message.custom_mode == COPTER_AUTO
            elif kind == "MISSION_CURRENT":
                item = int(message.seq)
            elif kind == "GLOBAL_POSITION_INT" and auto and message.relative_alt > 500:
                stop = MissionStop(message.lat / 1e7, message.lon / 1e7, item, message.time_boot_ms / 1000.0)
    finally:
        log.close()
    if stop is None:
        raise InputError(
            f"{path}: the log has no position of the vehicle flying its mission in AUTO; give the point "
            "where spraying stopped with --at LAT,LON"
        )
    return stop
