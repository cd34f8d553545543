"""MAVLink mission items built from a plan: the one list every exporter and the uploader use.

Frames and units are MAVLink's: latitude and longitude in degrees, altitude in metres
above home (``MAV_FRAME_GLOBAL_RELATIVE_ALT``), speeds in m/s, headings in degrees from
north. The plan's first waypoint is the take-off point and its last the landing point.

ArduPilot (``firmware="ardupilot"``): home row, ``NAV_TAKEOFF``, ``DO_CHANGE_SPEED``, a
``CONDITION_YAW`` when the plan holds a heading, one ``NAV_WAYPOINT`` per waypoint with
``DO_SPRAYER`` on where a spray leg starts and off where it ends (a ``DO`` command runs
when the vehicle reaches the waypoint before it), then ``NAV_LAND`` straight down at the
end point (or ``NAV_RETURN_TO_LAUNCH``). At corners the flight would otherwise cut where it
matters (:func:`mission_holds`) the mission holds for 1 s (``param1``): it stops short of
the corner by the vehicle's overshoot, holds, and steps onto the corner
(:func:`~sprayplan.vehicle.autopilot.mission_path`).

PX4 has no ``DO_SPRAYER``: the pump is switched with ``DO_SET_ACTUATOR`` on a configurable
actuator (1..6, value 1 on, -1 off), and a held heading goes into each waypoint's yaw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..core.plan import Plan
from ..errors import InputError
from .autopilot import corner_stops, mission_path
from .geofence import geofence
from .holds import HeldFlight, holds_and_flight
from .mavlink import mavlink

FIRMWARES = ("ardupilot", "px4")
HOLD_POLICIES = ("needed", "sharp")
GLOBAL_FRAMES = frozenset(
    {
        mavlink.MAV_FRAME_GLOBAL,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
        mavlink.MAV_FRAME_GLOBAL_INT,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
    }
)
"""Frames in which ``x``, ``y`` are latitude and longitude."""
END_ACTIONS = ("land", "rtl")


@dataclass(frozen=True)
class MissionItem:
    """One MAVLink mission item; ``params`` are param1..param4, ``x``/``y`` degrees (or 0)."""

    command: int
    frame: int
    params: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    current: int = 0
    autocontinue: int = 1

    def int_coordinates(self) -> tuple[int, int]:
        """``x``, ``y`` as ``MISSION_ITEM_INT`` carries them: degrees times 1e7 in a global
        frame, the numbers themselves (params 5 and 6) otherwise."""
        if self.frame in GLOBAL_FRAMES:
            return int(round(self.x * 1e7)), int(round(self.y * 1e7))
        if not (math.isfinite(self.x) and math.isfinite(self.y)):
            raise InputError(
                f"item (command {self.command}) has a non-finite param5/param6, which MISSION_ITEM_INT "
                "cannot carry; for a PX4 pump choose an actuator 1..4, or load the .plan in QGroundControl"
            )
        return int(round(self.x)), int(round(self.y))


@dataclass(frozen=True)
class MissionOptions:
    """How a plan becomes a mission."""

    firmware: str = "ardupilot"
    actuator: int = 1  # PX4 DO_SET_ACTUATOR output for the pump (1..6)
    end_action: str = "land"
    home_altitude: float = 0.0  # home's altitude above mean sea level (m), for the home row
    corner_hold: float = 1.0  # s held where the policy says (0: fly through every corner)
    hold_at: str = "needed"  # "needed": where the flight would lose coverage; "sharp": every sprayed turn
    corner_hold_turn: float = 30.0  # degrees: "sharp" holds at sprayed turns sharper than this

    def __post_init__(self) -> None:
        if self.firmware not in FIRMWARES:
            raise InputError(f"firmware must be one of {', '.join(FIRMWARES)}, got {self.firmware!r}")
        if self.end_action not in END_ACTIONS:
            raise InputError(f"end action must be one of {', '.join(END_ACTIONS)}, got {self.end_action!r}")
        if not (isinstance(self.actuator, int) and 1 <= self.actuator <= 6):
            raise InputError(f"PX4 actuator index must be 1..6, got {self.actuator!r}")
        if not (math.isfinite(self.corner_hold) and self.corner_hold >= 0):
            raise InputError(f"corner hold must be a number of seconds >= 0, got {self.corner_hold!r}")
        if self.firmware == "ardupilot" and self.corner_hold != int(self.corner_hold):
            raise InputError(
                f"ArduPilot holds at a waypoint for whole seconds; --corner-hold {self.corner_hold:g} "
                f"would be cut to {int(self.corner_hold)} s: use a whole number"
            )
        if self.hold_at not in HOLD_POLICIES:
            raise InputError(f"hold policy must be one of {', '.join(HOLD_POLICIES)}, got {self.hold_at!r}")


@dataclass(frozen=True)
class Mission:
    """Mission items (with sequence numbers equal to their index) and where each plan
    waypoint ended up (``waypoint_items[k]`` is the index of plan waypoint ``k``'s item)."""

    items: tuple[MissionItem, ...]
    waypoint_items: tuple[int, ...]
    firmware: str
    home: tuple[float, float, float]
    details: dict = field(default_factory=dict)


def compass_heading(enu_angle: float) -> float:
    """ENU angle (rad, from east, counter-clockwise) to a compass heading (deg from north)."""
    return (90.0 - math.degrees(enu_angle)) % 360.0


def _sprayer(on: bool, options: MissionOptions) -> MissionItem:
    if options.firmware == "ardupilot":
        return MissionItem(
            mavlink.MAV_CMD_DO_SPRAYER, mavlink.MAV_FRAME_MISSION, (1.0 if on else 0.0, 0, 0, 0)
        )
    values = [math.nan] * 6
    values[options.actuator - 1] = 1.0 if on else -1.0
    return MissionItem(
        mavlink.MAV_CMD_DO_SET_ACTUATOR,
        mavlink.MAV_FRAME_MISSION,
        tuple(values[:4]),
        values[4],
        values[5],
        0.0,
    )


def build_mission(plan: Plan, options: MissionOptions | None = None) -> Mission:
    """The plan as MAVLink mission items (see the module's text)."""
    options = options or MissionOptions()
    path = mission_path(plan.waypoints, plan.spray, plan.altitudes, plan.speed, mission_holds(plan, options))
    latlon = plan.field.to_geodetic(path.points)
    altitudes = path.altitudes
    heading = None if plan.footprint.is_circle else round(compass_heading(plan.footprint.heading), 6)
    rel = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT
    start_lat, start_lon = latlon[0]
    home = (float(start_lat), float(start_lon), float(options.home_altitude))
    items = [
        MissionItem(
            mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_FRAME_GLOBAL, x=home[0], y=home[1], z=home[2], current=1
        ),
        MissionItem(mavlink.MAV_CMD_NAV_TAKEOFF, rel, x=home[0], y=home[1], z=float(altitudes[0])),
        MissionItem(
            mavlink.MAV_CMD_DO_CHANGE_SPEED, mavlink.MAV_FRAME_MISSION, (1.0, float(plan.speed), -1.0, 0.0)
        ),
    ]
    if heading is not None and options.firmware == "ardupilot":
        items.append(
            MissionItem(mavlink.MAV_CMD_CONDITION_YAW, mavlink.MAV_FRAME_MISSION, (heading, 0.0, 0.0, 0.0))
        )
    point_items = [1]  # the take-off climbs at waypoint 0
    spraying = False
    yaw = heading if (heading is not None and options.firmware == "px4") else 0.0
    last = len(path.points) - 1
    for k in range(1, len(path.points)):
        wanted = bool(path.spray[k - 1])
        if wanted != spraying:
            items.append(_sprayer(wanted, options))  # runs on reaching waypoint k-1
            spraying = wanted
        lat, lon = latlon[k]
        point_items.append(len(items))
        hold = float(path.holds[k])
        items.append(
            MissionItem(
                mavlink.MAV_CMD_NAV_WAYPOINT,
                rel,
                (hold, 0.0, 0.0, yaw),
                float(lat),
                float(lon),
                float(altitudes[k]),
            )
        )
    if spraying:
        items.append(_sprayer(False, options))  # on reaching the end point
    end_lat, end_lon = latlon[last]
    if options.end_action == "land":
        items.append(MissionItem(mavlink.MAV_CMD_NAV_LAND, rel, x=float(end_lat), y=float(end_lon), z=0.0))
    else:
        items.append(MissionItem(mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH, rel))
    waypoint_items = np.asarray(point_items)[path.last_of()]  # each plan waypoint's item
    return Mission(
        tuple(items),
        tuple(int(i) for i in waypoint_items),
        options.firmware,
        home,
        {
            "heading_deg": heading,
            "spray_commands": sum(
                1 for i in items if i.command in (mavlink.MAV_CMD_DO_SPRAYER, mavlink.MAV_CMD_DO_SET_ACTUATOR)
            ),
        },
    )


def mission_holds(plan: Plan, options: MissionOptions) -> np.ndarray:
    """Seconds the mission holds at each plan waypoint (its ``param1``): ``corner_hold``
    where the flight would otherwise lose coverage or spray amiss
    (:func:`~sprayplan.vehicle.holds.needed_holds`, ``hold_at="needed"``) or at every
    sprayed turn sharper than ``corner_hold_turn`` (``"sharp"``); 0 elsewhere."""
    if options.corner_hold <= 0:
        return np.zeros(len(plan.waypoints))
    if options.hold_at == "needed":
        return _needed_holds(plan, float(options.corner_hold))[0].copy()
    return np.where(corner_stops(plan, options.corner_hold_turn), float(options.corner_hold), 0.0)


def mission_flight(plan: Plan, options: MissionOptions) -> HeldFlight | None:
    """The autopilot model's flight of the mission with :func:`mission_holds`, the pump
    never pausing, and the ground it wets, where finding the holds flew it already
    (``None`` otherwise)."""
    if options.corner_hold <= 0 or options.hold_at != "needed":
        return None
    return _needed_holds(plan, float(options.corner_hold))[1]


@lru_cache(maxsize=4)
def _needed_holds(plan: Plan, hold: float) -> tuple[np.ndarray, HeldFlight | None]:
    """:func:`~sprayplan.vehicle.holds.holds_and_flight`, once per plan (plans are immutable
    and hashed by identity): every mission file written from a plan and its flown figures
    hold at the same corners (a few plans kept: each keeps its flight's samples)."""
    return holds_and_flight(plan, hold)


def fence_items(plan: Plan, home_altitude: float = 0.0) -> list[MissionItem]:
    """ArduPilot's geofence (:func:`~sprayplan.vehicle.geofence.geofence`) as
    mission-protocol fence items: return point, inclusion vertices, exclusion vertices
    (``param1`` is each polygon's vertex count)."""
    fence = geofence(plan, "ardupilot")
    inclusion, exclusions = fence.inclusion, fence.exclusions
    lat, lon = plan.field.to_geodetic(plan.start)[0]
    items = [
        MissionItem(
            mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT,
            mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
            x=float(lat),
            y=float(lon),
            z=float(plan.altitude),
        )
    ]
    for command, polygons in (
        (mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, [inclusion]),
        (mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION, exclusions),
    ):
        for ring in polygons:
            for vlat, vlon in ring:
                items.append(
                    MissionItem(
                        command,
                        mavlink.MAV_FRAME_GLOBAL,
                        (float(len(ring)), 0, 0, 0),
                        float(vlat),
                        float(vlon),
                        0.0,
                    )
                )
    return items


def rally_items(plan: Plan) -> list[MissionItem]:
    """One rally point at the take-off point (home), at the flight altitude."""
    lat, lon = plan.field.to_geodetic(plan.start)[0]
    return [
        MissionItem(
            mavlink.MAV_CMD_NAV_RALLY_POINT,
            mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
            x=float(lat),
            y=float(lon),
            z=float(plan.altitude),
        )
    ]
