"""GeoJSON (RFC 7946): field polygons in, plans out. Positions are ``[lon, lat(, alt)]``."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..core.plan import Plan
from ..errors import InputError
from ..evaluate import Figures
from ..geometry.footprint import erode
from ..geometry.region import polygons_of
from .atomic import write_text
from .shape import FieldShape, checked_latlon, number_pair, short

COORDINATE_DECIMALS = 8
"""1e-8 degrees is about 1 mm."""


def _ring(positions: object, source: str, ring_no: int) -> np.ndarray:
    if not isinstance(positions, list) or len(positions) < 3:
        raise InputError(f"{source}: ring {ring_no} needs at least 3 positions")
    rows = []
    for k, position in enumerate(positions):
        where = f"{source}: ring {ring_no}, position {k}"
        lon, lat = number_pair(position, where, "lon, lat")
        rows.append(checked_latlon(lat, lon, where + " (GeoJSON order is lon, lat)"))
    return np.array(rows)


ROLES = {
    "field": "field",
    "obstacle": "hole",
    "hole": "hole",
    "no-spray": "no-spray",
    "no_spray": "no-spray",
    "nospray": "no-spray",
}
"""Feature ``role`` property values read (absent: the field); the plans' own helper
polygons (``eroded field``) are skipped so that a written plan reads back as its field."""
SKIPPED_ROLES = {"eroded field"}


def _members(node: dict, key: str, source: str, kind: str) -> list:
    value = node.get(key)
    if value is None:
        return []
    if not isinstance(value, list):
        raise InputError(f"{source}: the {kind}'s {key!r} must be a list, got {short(value)}")
    return value


def _shapes(node: object, source: str) -> list[tuple[list, str, str, tuple | None]]:
    """Every Polygon and MultiPolygon in a GeoJSON object: its polygons' coordinate arrays,
    with its feature's name, role (see :data:`ROLES`) and the origin a plan's field carries."""
    if not isinstance(node, dict):
        raise InputError(f"{source}: expected a GeoJSON object, got {short(node)}")
    if "type" not in node:
        raise InputError(f"{source}: not a GeoJSON object (no 'type'): {short(node)}")
    kind = node["type"]
    if kind == "FeatureCollection":
        found = []
        for feature in _members(node, "features", source, kind):
            found.extend(_shapes(feature, source))
        return found
    if kind == "Feature":
        geometry = node.get("geometry")
        if geometry is None:
            return []
        properties = node.get("properties") or {}
        if not isinstance(properties, dict):
            raise InputError(f"{source}: a feature's 'properties' must be an object, got {short(properties)}")
        name = str(properties.get("name", "field"))
        role = str(properties.get("role", "field")).strip().lower()
        shapes = _shapes(geometry, source)
        if not shapes or role in SKIPPED_ROLES:
            return []
        if role not in ROLES:
            raise InputError(
                f"{source}: feature {name!r} has role {role!r}; use one of {', '.join(sorted(ROLES))} "
                "(or no role for the field)"
            )
        origin = _origin(properties.get("origin_latlon"), source)
        return [(polygons, name, ROLES[role], origin) for polygons, *_ in shapes]
    if kind == "Polygon":
        return [([_members(node, "coordinates", source, kind)], "field", "field", None)]
    if kind == "MultiPolygon":
        polygons = _members(node, "coordinates", source, kind)
        return [(polygons, "field", "field", None)] if polygons else []
    if kind == "GeometryCollection":
        found = []
        for geometry in _members(node, "geometries", source, kind):
            found.extend(_shapes(geometry, source))
        return found
    return []


def _origin(value: object, source: str) -> tuple[float, float] | None:
    """The ``origin_latlon`` a plan's field feature carries (the frame it was planned in)."""
    if value is None:
        return None
    lat, lon = number_pair(value, f"{source}: origin_latlon", "lat, lon")
    return checked_latlon(lat, lon, f"{source}: origin_latlon")


def _document(path: Path) -> object:
    source = str(path)
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise InputError(f"{source}: not UTF-8 text; save the GeoJSON as UTF-8") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{source}: invalid JSON at line {exc.lineno}: {exc.msg}") from None


def _rings(coordinates: object, source: str) -> list[np.ndarray]:
    if not isinstance(coordinates, list) or not coordinates:
        raise InputError(f"{source}: a polygon has no coordinates")
    return [_ring(ring, source, k) for k, ring in enumerate(coordinates)]


def read_field(path: Path) -> FieldShape:
    """The field of a GeoJSON Polygon, MultiPolygon (a field in several parts), Feature or
    FeatureCollection, with its inner rings and any features of role ``obstacle`` as holes
    and of role ``no-spray`` as no-spray zones."""
    source = str(path)
    shapes = _shapes(_document(path), source)
    fields = [s for s in shapes if s[2] == "field"]
    if not fields:
        raise InputError(f"{source}: no Polygon found; draw the field as a polygon")
    if len(fields) > 1:
        raise InputError(
            f"{source}: contains {len(fields)} field polygons; sprayplan plans one field at a "
            "time, so keep one per file (a field in several parts is one MultiPolygon; mark "
            "obstacles and no-spray zones with a 'role' property)"
        )
    polygons, name, _, origin = fields[0]
    rings = [_rings(coordinates, source) for coordinates in polygons]
    holes = [*(hole for polygon in rings for hole in polygon[1:]), *_outer_rings(shapes, source, "hole")]
    zones = tuple(_outer_rings(shapes, source, "no-spray"))
    parts = tuple(polygon[0] for polygon in rings[1:])
    return FieldShape(rings[0][0], tuple(holes), name, source, no_spray=zones, parts=parts, origin=origin)


def _outer_rings(shapes: list, source: str, role: str | None = None) -> list[np.ndarray]:
    """The outer ring of every polygon of the ``shapes`` of ``role`` (``None``: any)."""
    return [
        _rings(coordinates, source)[0]
        for polygons, _, shape_role, _ in shapes
        if role is None or shape_role == role
        for coordinates in polygons
    ]


def read_polygons(path: Path) -> list[np.ndarray]:
    """The outer ring of every polygon in the file, whatever its role."""
    source = str(path)
    shapes = _shapes(_document(path), source)
    if not shapes:
        raise InputError(f"{source}: no Polygon found")
    return _outer_rings(shapes, source)


def _lonlat(latlon: np.ndarray) -> list[list[float]]:
    return [
        [round(float(lon), COORDINATE_DECIMALS), round(float(lat), COORDINATE_DECIMALS)]
        for lat, lon in latlon
    ]


def _polygon_feature(plan: Plan, geometry, role: str) -> dict:
    """A Polygon (or MultiPolygon) feature with its holes."""

    def rings(polygon) -> list:
        coords = [np.asarray(polygon.exterior.coords), *[np.asarray(h.coords) for h in polygon.interiors]]
        return [_lonlat(plan.field.to_geodetic(r)) for r in coords]

    parts = polygons_of(geometry)
    shape = (
        {"type": "Polygon", "coordinates": rings(parts[0])}
        if len(parts) == 1
        else {"type": "MultiPolygon", "coordinates": [rings(p) for p in parts]}
    )
    return {"type": "Feature", "properties": {"role": role}, "geometry": shape}


def _mission_features(plan: Plan, mission: Plan, number: int, figures: Figures | None) -> list[dict]:
    properties = {
        "role": "path",
        "mission": number,
        "method": mission.method,
        "radius_m": mission.radius,
        "altitude_m": mission.altitude,
        "speed_mps": mission.speed,
        "spray": [bool(s) for s in mission.spray],
        "altitudes_m": [float(h) for h in mission.altitudes],
        "footprint": {
            "semi_x_m": mission.footprint.semi_x,
            "semi_y_m": mission.footprint.semi_y,
            "heading_deg_enu": None
            if mission.footprint.is_circle
            else math.degrees(mission.footprint.heading),
        },
        "notes": list(mission.notes),
    }
    if figures is not None and number == 1:
        properties["figures"] = figures.as_dict()  # of the whole plan, every mission included
    features = [
        {
            "type": "Feature",
            "properties": properties,
            "geometry": {
                "type": "LineString",
                "coordinates": _lonlat(plan.field.to_geodetic(mission.waypoints)),
            },
        }
    ]
    for role, point in (("start", mission.start), ("end", mission.end)):
        features.append(
            {
                "type": "Feature",
                "properties": {"role": role, "mission": number},
                "geometry": {"type": "Point", "coordinates": _lonlat(plan.field.to_geodetic(point))[0]},
            }
        )
    return features


def plan_to_geojson(plan: Plan, figures: Figures | None = None) -> dict:
    """The plan as a FeatureCollection: field (holes as inner rings), no-spray zones, eroded
    field, and for every mission its path (with spray flags and, on the first, the plan's
    figures as properties), start and end."""
    features = [_polygon_feature(plan, plan.field.polygon, "field")]
    origin = plan.field.origin
    features[0]["properties"]["origin_latlon"] = [origin.lat, origin.lon]
    features += [_polygon_feature(plan, zone, "no-spray") for zone in plan.field.no_spray]
    eroded = erode(plan.field.polygon, plan.footprint)
    if not eroded.is_empty:
        features.append(_polygon_feature(plan, eroded, "eroded field"))
    for number, mission in enumerate(plan.missions, start=1):
        features += _mission_features(plan, mission, number, figures)
    return {"type": "FeatureCollection", "features": features}


def write_plan(plan: Plan, path: str | Path, figures: Figures | None = None) -> Path:
    """Write the plan as GeoJSON, atomically: one feature a line (an indented dense field
    boundary would take a line per number, and Python's indenting encoder ten times as long)."""
    features = plan_to_geojson(plan, figures)["features"]
    lines = ",\n".join(json.dumps(feature) for feature in features)
    return write_text(path, '{"type": "FeatureCollection", "features": [\n' + lines + "\n]}\n")


def read_plan(path: str | Path) -> Plan:
    """A plan as :func:`write_plan` wrote it: its field (in the frame it was planned in),
    every mission's path, spray flags, altitudes, footprint and speed (its pieces after the
    first). Figures are not read: the judge computes them again."""
    from ..core.plan import Plan
    from ..geometry.footprint import GroundFootprint
    from .shape import field_from_shape

    source = str(path)
    document = _document(Path(path))
    field = field_from_shape(read_field(Path(path)))
    features = document.get("features", []) if isinstance(document, dict) else []
    paths = [
        f
        for f in features
        if isinstance(f, dict)
        and isinstance(f.get("properties"), dict)
        and f["properties"].get("role") == "path"
    ]
    if not paths:
        raise InputError(
            f"{source}: no path in the file; give a plan written by 'sprayplan plan -o PLAN.geojson'"
        )
    missions = []
    for feature in sorted(paths, key=lambda f: f["properties"].get("mission", 1)):
        properties = feature["properties"]
        coordinates = (feature.get("geometry") or {}).get("coordinates")
        if not isinstance(coordinates, list) or len(coordinates) < 2:
            raise InputError(f"{source}: a path needs at least two positions")
        latlon = np.array([number_pair(c, f"{source}: path", "lon, lat")[::-1] for c in coordinates])
        try:
            spray = np.array(properties["spray"], bool)
            altitudes = np.array(properties["altitudes_m"], float)
            shape = properties["footprint"]
            heading = shape["heading_deg_enu"]
            footprint = GroundFootprint(
                float(shape["semi_x_m"]),
                float(shape["semi_y_m"]),
                0.0 if heading is None else math.radians(heading),
            )
            missions.append(
                Plan(
                    field.to_local(latlon),
                    spray,
                    field,
                    float(properties["radius_m"]),
                    float(properties["altitude_m"]),
                    float(properties["speed_mps"]),
                    str(properties["method"]),
                    tuple(properties.get("notes", ())),
                    footprint=footprint,
                    altitudes=altitudes,
                )
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"{source}: the path's properties are incomplete or malformed ({exc})") from None
    first, *rest = missions
    return replace(first, pieces=tuple(rest))


def field_to_geojson(latlon: np.ndarray, name: str = "field") -> dict:
    """A field outline (``(lat, lon)`` rows, open ring) as a GeoJSON Feature."""
    ring = _lonlat(np.vstack([latlon, latlon[:1]]))
    return {
        "type": "Feature",
        "properties": {"name": name},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }
