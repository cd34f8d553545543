"""KML (Google Earth): field polygons in, plans out. Coordinates are ``lon,lat[,alt]``.

The field is the first Placemark with a Polygon, every Polygon of it a part of the field
(a MultiGeometry: a field in several pieces); their inner rings are holes (obstacles), as
are Placemarks named ``obstacle ...``; Placemarks named ``no-spray ...`` are no-spray zones.
A plan is written as a Document with the field, its no-spray zones, the eroded field, and
for every mission the spray legs (green), the transit legs (grey), the whole path at its
altitudes above ground, and the start and end points.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..core.plan import Plan
from ..errors import InputError
from ..geometry.coverage import spray_runs
from ..geometry.footprint import erode
from ..geometry.region import polygons_of
from .atomic import write_text
from .shape import FieldShape, checked_latlon

NS = "http://www.opengis.net/kml/2.2"


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _find(node: ET.Element, name: str) -> ET.Element | None:
    return next((child for child in node.iter() if _local(child.tag) == name), None)


def _ring(element: ET.Element | None, text: str, path: Path, what: str) -> np.ndarray:
    coordinates = None if element is None else _find(element, "coordinates")
    if coordinates is None or not (coordinates.text or "").strip():
        raise InputError(f"{path}: the {what} has no <coordinates>")
    body = coordinates.text
    start = text.find(body)
    first_line = text.count("\n", 0, start) + 1 if start >= 0 else 0
    rows = []
    for match in re.finditer(r"\S+", body):
        line = first_line + body.count("\n", 0, match.start()) if first_line else 0
        where = f"{path}:{line}" if line else str(path)
        parts = match.group().split(",")
        try:
            lon, lat = float(parts[0]), float(parts[1])
        except (ValueError, IndexError):
            raise InputError(f"{where}: {match.group()!r} is not 'lon,lat[,alt]'") from None
        rows.append(checked_latlon(lat, lon, where + " (KML order is lon,lat)"))
    if len(rows) < 3:
        raise InputError(f"{path}: the {what} has {len(rows)} positions; a field needs at least 3")
    return np.array(rows)


ZONE_PREFIXES = {"no-spray": "no-spray", "no spray": "no-spray", "nospray": "no-spray", "obstacle": "hole"}
"""Placemarks whose name starts with one of these are no-spray zones or obstacles."""


def _placemarks(path: Path) -> tuple[str, list[tuple[str, list[ET.Element]]]]:
    """The file's text, and every Placemark with a Polygon: its name and its Polygons."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{path}: not UTF-8 text") from None
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise InputError(f"{path}: not valid XML ({exc})") from None
    found = []
    for placemark in (n for n in root.iter() if _local(n.tag) == "Placemark"):
        name_node = _find(placemark, "name")
        name = (name_node.text or "field").strip() if name_node is not None else "field"
        polygons = [n for n in placemark.iter() if _local(n.tag) == "Polygon"]
        if polygons:
            found.append((name, polygons))
    return text, found


def _role(name: str) -> str:
    lowered = name.lower()
    return next((role for prefix, role in ZONE_PREFIXES.items() if lowered.startswith(prefix)), "field")


def _outer(polygon: ET.Element, text: str, path: Path) -> np.ndarray:
    return _ring(_find(polygon, "outerBoundaryIs"), text, path, "outer boundary")


def _inner(polygon: ET.Element, text: str, path: Path) -> list[np.ndarray]:
    return [
        _ring(node, text, path, f"inner boundary {k}")
        for k, node in enumerate(n for n in polygon if _local(n.tag) == "innerBoundaryIs")
    ]


def read_field(path: Path) -> FieldShape:
    """The first Placemark with a Polygon not named as a zone is the field (each of its
    Polygons a part, their inner rings holes); Placemarks named ``obstacle ...`` are
    further holes, ``no-spray ...`` no-spray zones."""
    text, placemarks = _placemarks(path)
    field = None
    holes: list[np.ndarray] = []
    zones: list[np.ndarray] = []
    for name, polygons in placemarks:
        role = _role(name)
        if role == "hole":
            holes.extend(_outer(polygon, text, path) for polygon in polygons)
        elif role == "no-spray":
            zones.extend(_outer(polygon, text, path) for polygon in polygons)
        elif field is None:
            field = (name, polygons)
    if field is None:
        raise InputError(f"{path}: no Placemark with a Polygon; draw the field as a polygon")
    name, polygons = field
    outers = [_outer(polygon, text, path) for polygon in polygons]
    inner = [ring for polygon in polygons for ring in _inner(polygon, text, path)]
    return FieldShape(
        outers[0], tuple([*inner, *holes]), name, str(path), no_spray=tuple(zones), parts=tuple(outers[1:])
    )


def read_polygons(path: Path) -> list[np.ndarray]:
    """The outer ring of every Placemark polygon in the file."""
    text, placemarks = _placemarks(path)
    if not placemarks:
        raise InputError(f"{path}: no Placemark with a Polygon")
    return [_outer(polygon, text, path) for _, polygons in placemarks for polygon in polygons]


def _coordinates(latlon: np.ndarray, altitudes: np.ndarray | None = None) -> str:
    alts = np.zeros(len(latlon)) if altitudes is None else altitudes
    return " ".join(f"{lon:.8f},{lat:.8f},{alt:.3f}" for (lat, lon), alt in zip(latlon, alts, strict=True))


def _sub(parent: ET.Element, tag: str, text: str | None = None, **attrs) -> ET.Element:
    node = ET.SubElement(parent, f"{{{NS}}}{tag}", attrs)
    if text is not None:
        node.text = text
    return node


def _style(document: ET.Element, name: str, colour: str, width: float, fill: str | None = None) -> None:
    style = _sub(document, "Style", id=name)
    line = _sub(style, "LineStyle")
    _sub(line, "color", colour)
    _sub(line, "width", f"{width:g}")
    poly = _sub(style, "PolyStyle")
    _sub(poly, "color", fill or "00000000")
    _sub(poly, "fill", "1" if fill else "0")


def _polygon_placemark(document: ET.Element, plan: Plan, geometry, name: str, style: str) -> None:
    """One Placemark for a Polygon, or for a MultiPolygon's parts in a MultiGeometry."""
    placemark = _sub(document, "Placemark")
    _sub(placemark, "name", name)
    _sub(placemark, "styleUrl", f"#{style}")
    parts = polygons_of(geometry)
    parent = placemark if len(parts) == 1 else _sub(placemark, "MultiGeometry")
    for polygon in parts:
        shape = _sub(parent, "Polygon")
        _sub(shape, "altitudeMode", "clampToGround")
        for tag, ring in [
            ("outerBoundaryIs", polygon.exterior),
            *[("innerBoundaryIs", h) for h in polygon.interiors],
        ]:
            boundary = _sub(_sub(shape, tag), "LinearRing")
            _sub(boundary, "coordinates", _coordinates(plan.field.to_geodetic(np.asarray(ring.coords))))


def _line_placemark(
    document: ET.Element,
    plan: Plan,
    points: list[np.ndarray],
    name: str,
    style: str,
    altitudes: list[np.ndarray] | None = None,
) -> None:
    placemark = _sub(document, "Placemark")
    _sub(placemark, "name", name)
    _sub(placemark, "styleUrl", f"#{style}")
    group = _sub(placemark, "MultiGeometry")
    for k, run in enumerate(points):
        line = _sub(group, "LineString")
        _sub(line, "altitudeMode", "relativeToGround")
        alts = None if altitudes is None else altitudes[k]
        _sub(line, "coordinates", _coordinates(plan.field.to_geodetic(run), alts))


def plan_to_kml(plan: Plan) -> str:
    root = ET.Element(f"{{{NS}}}kml")
    document = _sub(root, "Document")
    _sub(document, "name", f"sprayplan: {plan.field.name} ({plan.method})")
    _style(document, "field", "ffb4771f", 2, "40b4771f")
    _style(document, "eroded", "ff2827d6", 1)
    _style(document, "spray", "ff2ca02c", 4)
    _style(document, "transit", "ff808080", 2)
    _style(document, "path", "ff000000", 1)
    _style(document, "nospray", "ff0000ff", 2, "400000ff")
    _polygon_placemark(document, plan, plan.field.polygon, "field", "field")
    for k, zone in enumerate(plan.field.no_spray, start=1):
        _polygon_placemark(document, plan, zone, f"no-spray zone {k}", "nospray")
    eroded = erode(plan.field.polygon, plan.footprint)
    if not eroded.is_empty:
        _polygon_placemark(document, plan, eroded, "eroded field (safe for the vehicle)", "eroded")
    missions = plan.missions
    for number, mission in enumerate(missions, start=1):
        label = "" if len(missions) == 1 else f" (mission {number})"
        segments = np.arange(len(mission.spray))
        _line_placemark(
            document, plan, spray_runs(mission.waypoints, mission.spray), f"spray legs{label}", "spray"
        )
        transit = [mission.waypoints[k : k + 2] for k in segments[~mission.spray]]
        _line_placemark(document, plan, transit, f"transit legs (sprayer off){label}", "transit")
        _line_placemark(
            document, plan, [mission.waypoints], f"flight path{label}", "path", [mission.altitudes]
        )
        for name, point in (("start", mission.start), ("end", mission.end)):
            placemark = _sub(document, "Placemark")
            _sub(placemark, "name", name + label)
            _sub(_sub(placemark, "Point"), "coordinates", _coordinates(plan.field.to_geodetic(point)))
    ET.register_namespace("", NS)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_plan(plan: Plan, path: str | Path) -> Path:
    return write_text(path, plan_to_kml(plan))
