"""What a vehicle keeps of an uploaded mission item, so that read-back compares like with like.

ArduPilot does not store MAVLink items as sent: ``AP_Mission`` packs each into a small
``Mission_Command`` and rebuilds the item from it on download
(``mavlink_int_to_mission_cmd`` / ``mission_cmd_to_mavlink_int``). What comes back:

- only commands stored with a location (waypoints, take-off, landing, loiters, home, ROI)
  keep their frame, latitude, longitude and altitude; every other command comes back in frame
  0 (``MAV_FRAME_GLOBAL``) with ``x = y = z = 0``;
- altitudes are kept in centimetres;
- each command keeps its own parameters and no others (a waypoint's hold time, a whole
  number of seconds; the sprayer's on/off; a speed change's type, speed and throttle; a
  yaw's angle in whole degrees, rate, direction and whether it is relative; a landing's
  abort altitude and its yaw direction as a flag of +1 or -1); the rest come back as 0;
- ``current`` is never kept, and fence and rally items come back with ``autocontinue`` 0;
- fence vertices keep their vertex count, latitude and longitude; the fence return point
  its latitude and longitude; a rally point its position and its altitude in whole metres;
- item 0 of a mission is home, which the autopilot replaces with its own.

Other autopilots (PX4) are held to the item as sent, save the home row. :func:`difference`
names the first field that differs, or returns ``None``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .mavlink import mavlink
from .mission import MissionItem

LOCATION_COMMANDS = frozenset(
    {
        mavlink.MAV_CMD_NAV_WAYPOINT,
        mavlink.MAV_CMD_NAV_LOITER_UNLIM,
        mavlink.MAV_CMD_NAV_LOITER_TURNS,
        mavlink.MAV_CMD_NAV_LOITER_TIME,
        mavlink.MAV_CMD_NAV_LAND,
        mavlink.MAV_CMD_NAV_TAKEOFF,
        mavlink.MAV_CMD_NAV_LOITER_TO_ALT,
        mavlink.MAV_CMD_NAV_SPLINE_WAYPOINT,
        mavlink.MAV_CMD_DO_SET_HOME,
        mavlink.MAV_CMD_DO_SET_ROI,
        mavlink.MAV_CMD_DO_LAND_START,
    }
)
"""ArduPilot's ``stored_in_location``: the commands whose frame and position it keeps."""


def _whole(value: float) -> float:
    """A parameter ArduPilot stores in an integer field (C truncation towards zero)."""
    return float(math.trunc(value)) if math.isfinite(value) else 0.0


def _flag(value: float) -> float:
    return -1.0 if value < 0 else 1.0


_ARDUPILOT_PARAMS = {
    mavlink.MAV_CMD_NAV_WAYPOINT: lambda p: (_whole(p[0]), 0.0, 0.0, 0.0),
    mavlink.MAV_CMD_NAV_TAKEOFF: lambda p: (_whole(p[0]), 0.0, 0.0, 0.0),
    mavlink.MAV_CMD_NAV_LAND: lambda p: (_whole(p[0]), 0.0, 0.0, _flag(p[3])),
    mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH: lambda p: (0.0, 0.0, 0.0, 0.0),
    mavlink.MAV_CMD_DO_SPRAYER: lambda p: (_whole(p[0]), 0.0, 0.0, 0.0),
    mavlink.MAV_CMD_DO_CHANGE_SPEED: lambda p: (_whole(p[0]), p[1], _whole(p[2]), 0.0),
    mavlink.MAV_CMD_CONDITION_YAW: lambda p: (_whole(p[0]), _whole(p[1]), _whole(p[2]), _whole(p[3])),
    mavlink.MAV_CMD_DO_SET_SERVO: lambda p: (_whole(p[0]), _whole(p[1]), 0.0, 0.0),
}


@dataclass(frozen=True)
class Kept:
    """The fields of an item that the vehicle reads back (``None``: not compared)."""

    command: int
    frame: int | None
    params: tuple[float, float, float, float] | None
    x: int | None
    y: int | None
    z: float | None
    z_step: float  # resolution of the stored altitude (m)


def kept(item: MissionItem, mission_type: int, ardupilot: bool) -> Kept:
    """What of ``item`` a vehicle keeps (see the module's text)."""
    x, y = item.int_coordinates()
    if not ardupilot:
        return Kept(item.command, item.frame, item.params, x, y, item.z, 1e-4)
    if mission_type == mavlink.MAV_MISSION_TYPE_FENCE:
        if item.command == mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT:
            return Kept(item.command, None, None, x, y, None, 0.0)
        return Kept(item.command, None, (_whole(item.params[0]), 0.0, 0.0, 0.0), x, y, None, 0.0)
    if mission_type == mavlink.MAV_MISSION_TYPE_RALLY:
        return Kept(item.command, item.frame, None, x, y, float(round(item.z)), 1.0)
    params = _ARDUPILOT_PARAMS.get(item.command)
    kept_params = None if params is None else tuple(float(v) for v in params(item.params))
    if item.command in LOCATION_COMMANDS:
        return Kept(item.command, item.frame, kept_params, x, y, item.z, 0.01)
    return Kept(item.command, mavlink.MAV_FRAME_GLOBAL, kept_params, 0, 0, 0.0, 0.01)


def difference(item: MissionItem, message, mission_type: int, ardupilot: bool, seq: int) -> str | None:
    """The first field in which the read-back ``message`` (a ``MISSION_ITEM_INT``) differs
    from what the vehicle should keep of ``item``, as a sentence; ``None`` if none does."""
    want = kept(item, mission_type, ardupilot)
    checks = [("command", want.command, message.command), ("frame", want.frame, message.frame)]
    checks += [("latitude (1e-7 deg)", want.x, message.x), ("longitude (1e-7 deg)", want.y, message.y)]
    for name, mine, theirs in checks:
        if mine is not None and mine != theirs:
            return f"item {seq}: {name} {theirs} on the vehicle, {mine} expected"
    if want.z is not None and abs(want.z - message.z) > want.z_step + 1e-6 * max(1.0, abs(want.z)):
        return f"item {seq}: altitude {message.z:g} m on the vehicle, {want.z:g} m expected"
    if want.params is None:
        return None
    theirs = (message.param1, message.param2, message.param3, message.param4)
    for k, (a, b) in enumerate(zip(want.params, theirs, strict=True)):
        if math.isnan(a) and math.isnan(b):
            continue
        if not math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-4):
            return f"item {seq}: param{k + 1} {b:g} on the vehicle, {a:g} expected"
    return None
