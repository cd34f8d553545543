"""ISO 11783-10 task data (ISOXML ``TASKDATA.XML``): one field per partfield ``PFD``.

A partfield's polygons ``PLN`` (attribute ``A``: the polygon type) hold line strings ``LSG``
(``A``: 1 exterior, 2 interior) of points ``PNT`` (``C`` north = latitude, ``D`` east =
longitude, WGS84 degrees). The partfield boundary (type 1, or the main field, type 9, when
there is none) is the field, its interior rings obstacles; water surfaces, buildings,
roads, obstacles, buffer zones and windbreaks become zones (:data:`POLYGON_KINDS`); other
polygon types (treatment zones, headlands, flags) do not change where the drone may spray.

The XML is parsed by defusedxml, which refuses entity expansion and external entities
(a "billion laughs" file is refused before it grows).
"""

from __future__ import annotations

from pathlib import Path
from xml.etree.ElementTree import Element, ParseError

import numpy as np

from ..errors import InputError
from .shape import FarmField, FieldShape, Zone, checked_latlon

BOUNDARY, MAINFIELD = "1", "9"
POLYGON_KINDS = {
    "3": "water",
    "4": "building",
    "5": "road",
    "6": "obstacle",
    "11": "buffer",
    "12": "windbreak",
}
EXTERIOR, INTERIOR = "1", "2"
MAX_BYTES = 200 * 2**20
"""Larger task data is not a field boundary file; refused before parsing."""


def _number(element: Element, key: str, where: str) -> float:
    text = element.get(key)
    if text is None:
        if element.get("J") is not None:
            raise InputError(f"{where}: coordinates in a binary file ({element.get('J')}) are not read")
        raise InputError(f"{where}: the point has no attribute {key}")
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{where}: {key}={text!r} is not a number") from None


def _ring(line: Element, where: str) -> np.ndarray:
    rows = []
    for k, point in enumerate(line.iter("PNT")):
        at = f"{where}, point {k + 1}"
        rows.append(checked_latlon(_number(point, "C", at), _number(point, "D", at), at))
    if len(rows) < 3:
        raise InputError(f"{where}: a polygon's line string needs at least 3 points, has {len(rows)}")
    return np.array(rows)


def _rings(polygon: Element, kind: str, where: str) -> list[np.ndarray]:
    return [
        _ring(line, f"{where}, line string {k + 1}")
        for k, line in enumerate(polygon.findall("LSG"))
        if line.get("A") == kind
    ]


def _parse(path: Path) -> Element:
    import defusedxml.ElementTree as safe_xml
    from defusedxml import DefusedXmlException

    if path.stat().st_size > MAX_BYTES:
        raise InputError(f"{path}: {path.stat().st_size / 2**20:.0f} MB is too large for task data")
    try:
        return safe_xml.parse(path, forbid_dtd=False).getroot()
    except DefusedXmlException as exc:
        raise InputError(f"{path}: refused, the XML declares entities ({type(exc).__name__})") from None
    except ParseError as exc:
        raise InputError(f"{path}: not well-formed XML ({exc})") from None


def read_partfields(path: Path) -> list[FarmField]:
    """Every partfield of a ``TASKDATA.XML`` with a boundary, as a field with its zones."""
    root = _parse(path)
    if root.tag != "ISO11783_TaskData":
        raise InputError(f"{path}: not ISOXML task data (root element {root.tag!r}, not ISO11783_TaskData)")
    fields = []
    for k, partfield in enumerate(root.iter("PFD")):
        key = partfield.get("A") or f"PFD{k + 1}"
        name = partfield.get("C") or key
        where = f"{path}: partfield {key}"
        polygons = partfield.findall("PLN")
        boundaries = [p for p in polygons if p.get("A") == BOUNDARY] or [
            p for p in polygons if p.get("A") == MAINFIELD
        ]
        outers, holes = [], []
        for j, polygon in enumerate(boundaries):
            outers += _rings(polygon, EXTERIOR, f"{where}, boundary {j + 1}")
            holes += _rings(polygon, INTERIOR, f"{where}, boundary {j + 1}")
        if not outers:
            continue  # a partfield without a boundary (guidance lines only) is not a field
        zones = []
        for j, polygon in enumerate(polygons):
            kind = POLYGON_KINDS.get(polygon.get("A", ""))
            if kind is not None:
                label = polygon.get("B") or f"polygon {j + 1}"
                zones += [Zone(kind, ring) for ring in _rings(polygon, EXTERIOR, f"{where}, {label}")]
        shape = FieldShape(
            outers[0], tuple(holes), name, f"{path} (partfield {key})", parts=tuple(outers[1:])
        )
        attributes = {"PFD": key, "designator": name, "code": partfield.get("B")}
        fields.append(FarmField(key, shape, tuple(zones), attributes))
    return fields
