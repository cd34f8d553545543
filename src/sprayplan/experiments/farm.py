"""A synthetic farm: many real-looking fields round one place, for batch runs and their
benchmark. Fields are irregular quadrilaterals to hexagons of a given area range, some
L-shaped, some with round obstacles (ponds, pylons, trees), laid out on a grid so that
none overlaps another; all in WGS84."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import shapely
from shapely import affinity

from ..geometry.geodesy import GeodeticPoint, enu_to_geodetic
from ..io.gis import write_layers

CENTRE = GeodeticPoint(48.0, 15.0)
"""Lower Austria's farmland: where the farm lies unless told."""


def _outline(rng: np.random.Generator, area_m2: float) -> shapely.Polygon:
    """An irregular field of about ``area_m2`` centred on the origin (metres)."""
    aspect = rng.uniform(1.0, 3.0)
    width, height = math.sqrt(area_m2 * aspect), math.sqrt(area_m2 / aspect)
    sides = int(rng.integers(4, 7))
    angles = (
        np.sort(rng.uniform(0, 2 * math.pi, sides))
        if sides > 4
        else np.array([0.25, 0.75, 1.25, 1.75]) * math.pi
    )
    corners = np.column_stack([np.cos(angles), np.sin(angles)]) * rng.uniform(0.85, 1.0, (sides, 1))
    polygon = shapely.Polygon(corners * (width / 2, height / 2) * math.sqrt(2)).convex_hull
    if rng.random() < 0.2:  # an L: a corner taken by a neighbour's plot
        x0, y0, x1, y1 = polygon.bounds
        polygon = polygon.difference(shapely.box(x0 + 0.6 * (x1 - x0), y0 + 0.6 * (y1 - y0), x1, y1))
    polygon = affinity.scale(polygon, *(math.sqrt(area_m2 / polygon.area),) * 2, origin=(0, 0))
    return affinity.rotate(polygon, rng.uniform(0, 180), origin=(0, 0))


def _obstacles(rng: np.random.Generator, field: shapely.Polygon) -> list[shapely.Polygon]:
    room = field.buffer(-25.0)
    found = []
    for _ in range(int(rng.integers(1, 3))):
        if room.is_empty:
            break
        x0, y0, x1, y1 = room.bounds
        for _attempt in range(20):
            point = shapely.Point(rng.uniform(x0, x1), rng.uniform(y0, y1))
            if room.contains(point):
                found.append(point.buffer(rng.uniform(4.0, 12.0), quad_segs=4))
                room = room.difference(found[-1].buffer(25.0))
                break
    return found


def synthetic_farm(
    count: int,
    seed: int = 2026,
    area_ha: tuple[float, float] = (1.0, 20.0),
    obstacle_share: float = 0.25,
    centre: GeodeticPoint = CENTRE,
) -> list[tuple[str, shapely.Polygon]]:
    """``count`` fields ``(name, polygon)``, polygons in ``(lon, lat)`` degrees with their
    obstacles as holes; the same ``seed`` gives the same farm."""
    rng = np.random.default_rng(seed)
    pitch = 3.2 * math.sqrt(area_ha[1] * 1e4)  # the largest field and a lane between
    columns = math.ceil(math.sqrt(count))

    def lonlat(xy: np.ndarray) -> np.ndarray:
        lat, lon = enu_to_geodetic(xy[:, 0], xy[:, 1], centre)
        return np.column_stack([lon, lat])

    fields = []
    for k in range(count):
        outline = _outline(rng, rng.uniform(*area_ha) * 1e4)
        if rng.random() < obstacle_share:
            holes = _obstacles(rng, outline)
            outline = shapely.Polygon(outline.exterior, [h.exterior for h in holes]) if holes else outline
        offset = ((k % columns) - columns / 2) * pitch, ((k // columns) - columns / 2) * pitch
        placed = affinity.translate(outline, *offset)
        fields.append((f"field {k + 1:04d}", shapely.transform(placed, lonlat)))
    return fields


def write_farm(
    path: str | Path, fields: list[tuple[str, shapely.Polygon]], extra: dict | None = None
) -> Path:
    """The fields as a GeoPackage layer ``fields`` with their ``name`` (and ``extra``
    columns, a list of values each)."""
    columns = {"name": [name for name, _ in fields], **(extra or {})}
    return write_layers(path, [("fields", [polygon for _, polygon in fields], columns)])
