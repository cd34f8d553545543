"""QGroundControl ``.plan`` files (JSON): plans out, field polygons in.

Keys and versions follow QGroundControl's loaders (PlanMasterController, MissionController
``_loadJsonMissionFileV2``, SimpleMissionItem/MissionItem, GeoFenceController,
QGCFencePolygon, RallyPointController): ``fileType`` "Plan", ``version`` 1; ``mission``
version 2 with ``firmwareType``, ``vehicleType``, ``cruiseSpeed``, ``hoverSpeed``,
``plannedHomePosition`` and ``items`` (SimpleItems with 7 ``params``); ``geoFence`` version
2 with ``polygons`` (each version 1, ``inclusion``, ``polygon`` of ``[lat, lon]``) and
``circles``; ``rallyPoints`` version 2 with ``points`` of ``[lat, lon, alt]``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..core.plan import Plan
from ..errors import InputError
from ..vehicle.geofence import geofence
from ..vehicle.mavlink import mavlink
from ..vehicle.mission import Mission
from .atomic import write_text
from .shape import FieldShape, checked_latlon, number_pair, short

FIRMWARE_TYPES = {"ardupilot": mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, "px4": mavlink.MAV_AUTOPILOT_PX4}
ALTITUDE_MODE_RELATIVE = 1  # QGroundControlQmlGlobal::AltitudeModeRelative


def _json_number(value: float) -> float | None:
    return None if math.isnan(value) else value


def plan_document(plan: Plan, mission: Mission) -> dict:
    """The plan as a QGroundControl plan document."""
    items = []
    for seq, item in enumerate(mission.items[1:], start=1):  # QGC keeps home outside the items
        params = [*item.params, item.x, item.y, item.z]
        entry = {
            "type": "SimpleItem",
            "autoContinue": bool(item.autocontinue),
            "command": item.command,
            "doJumpId": seq,
            "frame": item.frame,
            "params": [_json_number(float(p)) for p in params],
        }
        if item.frame == mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT:
            entry.update(
                {"AMSLAltAboveTerrain": None, "Altitude": item.z, "AltitudeMode": ALTITUDE_MODE_RELATIVE}
            )
        items.append(entry)
    fence = geofence(plan, mission.firmware)
    inclusion, exclusions = fence.inclusion, fence.exclusions
    polygons = [{"version": 1, "inclusion": True, "polygon": inclusion.tolist()}]
    polygons += [{"version": 1, "inclusion": False, "polygon": ring.tolist()} for ring in exclusions]
    home = list(mission.home)
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "sprayplan",
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARE_TYPES[mission.firmware],
            "vehicleType": mavlink.MAV_TYPE_QUADROTOR,
            "cruiseSpeed": plan.speed,
            "hoverSpeed": plan.speed,
            "globalPlanAltitudeMode": ALTITUDE_MODE_RELATIVE,
            "plannedHomePosition": home,
            "items": items,
        },
        "geoFence": {
            "version": 2,
            "circles": [],
            "polygons": polygons,
            "breachReturn": [home[0], home[1], plan.altitude],
        },
        "rallyPoints": {"version": 2, "points": [[home[0], home[1], plan.altitude]]},
    }


def write_plan(plan: Plan, mission: Mission, path: str | Path) -> Path:
    return write_text(path, json.dumps(plan_document(plan, mission), indent=2) + "\n")


def _member(node: dict, key: str, kind: type, source: str):
    """``node[key]`` when it is a ``kind`` (an empty one when absent or null)."""
    value = node.get(key)
    if value is None:
        return kind()
    if not isinstance(value, kind):
        raise InputError(f"{source}: {key!r} must be a JSON {kind.__name__}, got {short(value)}")
    return value


def _ring(points: object, source: str, what: str) -> np.ndarray:
    if not isinstance(points, list) or len(points) < 3:
        raise InputError(f"{source}: {what} needs at least 3 vertices")
    rows = []
    for k, point in enumerate(points):
        where = f"{source}: {what}, vertex {k}"
        lat, lon = number_pair(point, where, "lat, lon")
        rows.append(checked_latlon(lat, lon, where + " (.plan order is lat, lon)"))
    return np.array(rows)


def read_field(path: Path) -> FieldShape:
    """The field of a ``.plan``: its inclusion geofence polygons (several: a field in parts;
    exclusion polygons become holes), else the polygon of its first survey item."""
    source = str(path)
    try:
        document = json.loads(Path(path).read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise InputError(f"{source}: not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{source}: invalid JSON at line {exc.lineno}: {exc.msg}") from None
    if not isinstance(document, dict) or document.get("fileType") != "Plan":
        raise InputError(f"{source}: not a QGroundControl plan (fileType is not 'Plan')")
    fence = _member(document, "geoFence", dict, source)
    polygons = [p for p in _member(fence, "polygons", list, source) if isinstance(p, dict)]
    inclusions = [p for p in polygons if p.get("inclusion") is True]
    if inclusions:
        outers = [
            _ring(p.get("polygon"), source, f"inclusion fence polygon {k}") for k, p in enumerate(inclusions)
        ]
        holes = tuple(
            _ring(p.get("polygon"), source, f"exclusion fence polygon {k}")
            for k, p in enumerate(q for q in polygons if q.get("inclusion") is False)
        )
        return FieldShape(outers[0], holes, Path(path).stem, source, parts=tuple(outers[1:]))
    items = _member(_member(document, "mission", dict, source), "items", list, source)
    for k, item in enumerate(items):
        if isinstance(item, dict) and item.get("type") == "ComplexItem" and "polygon" in item:
            return FieldShape(
                _ring(item["polygon"], source, f"survey item {k} polygon"), (), Path(path).stem, source
            )
    raise InputError(f"{source}: no inclusion geofence polygon and no survey polygon to use as the field")


def _float(value: object) -> float:
    return math.nan if value is None else float(value)


def read_missions(path: str | Path) -> list[tuple[int, list]]:
    """The mission, geofence and rally points of a ``.plan`` as ``(mission_type, items)``
    lists for upload (SimpleItems only)."""
    from ..vehicle.mission import MissionItem

    source = str(path)
    try:
        document = json.loads(Path(path).read_text(encoding="utf-8"))
        mission = document["mission"]
        home = mission["plannedHomePosition"]
        items = [
            MissionItem(
                mavlink.MAV_CMD_NAV_WAYPOINT,
                mavlink.MAV_FRAME_GLOBAL,
                x=float(home[0]),
                y=float(home[1]),
                z=float(home[2]),
                current=1,
            )
        ]
        for k, entry in enumerate(mission["items"]):
            if entry.get("type") != "SimpleItem":
                raise InputError(
                    f"{source}: mission item {k} is a {entry.get('type')}; only SimpleItems upload"
                )
            p = [_float(v) for v in entry["params"]]
            items.append(
                MissionItem(
                    int(entry["command"]),
                    int(entry["frame"]),
                    tuple(p[:4]),
                    p[4],
                    p[5],
                    p[6],
                    0,
                    int(bool(entry.get("autoContinue", True))),
                )
            )
        result = [(mavlink.MAV_MISSION_TYPE_MISSION, items)]
        fence = []
        for polygon in (document.get("geoFence") or {}).get("polygons", []):
            command = (
                mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
                if polygon["inclusion"]
                else mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION
            )
            ring = polygon["polygon"]
            fence += [
                MissionItem(
                    command,
                    mavlink.MAV_FRAME_GLOBAL,
                    (float(len(ring)), 0, 0, 0),
                    float(lat),
                    float(lon),
                    0.0,
                )
                for lat, lon in ring
            ]
        if fence:
            result.append((mavlink.MAV_MISSION_TYPE_FENCE, fence))
        rally = [
            MissionItem(
                mavlink.MAV_CMD_NAV_RALLY_POINT,
                mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                x=float(p[0]),
                y=float(p[1]),
                z=float(p[2]),
            )
            for p in (document.get("rallyPoints") or {}).get("points", [])
        ]
        if rally:
            result.append((mavlink.MAV_MISSION_TYPE_RALLY, rally))
        return result
    except FileNotFoundError:
        raise InputError(f"{source}: no such file") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{source}: invalid JSON at line {exc.lineno}: {exc.msg}") from None
    except (KeyError, TypeError, ValueError, IndexError, OverflowError, AttributeError) as exc:
        raise InputError(
            f"{source}: not a complete QGroundControl plan ({type(exc).__name__}: {exc})"
        ) from None
