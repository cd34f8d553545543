"""Farm data: files of many fields (Shapefile, GeoPackage, FlatGeobuf, GeoJSON
FeatureCollection, ISOXML ``TASKDATA.XML``), each field with its zones (obstacles, water
surfaces, roads, ...) and attributes, and the buffer zones a pesticide label prescribes.

A zone's *kind* says what the drone does there (:data:`ZONE_EFFECTS`): ``hole`` kinds are
obstacles (neither flown over nor sprayed), ``no-spray`` kinds are flown over with the
sprayer off. ``buffers`` (metres per kind, e.g. ``{"water": 5}``) widen zones of a kind
into no-spray ground round them, measured in the field's local ENU frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..core.field import Field
from ..errors import InputError
from ..geometry.geodesy import GeodeticPoint, enu_to_geodetic, geodetic_to_enu, mean_point
from .shape import ZONE_EFFECTS, FarmField, FieldShape, field_from_shape

GIS_SUFFIXES = (".shp", ".zip", ".gpkg", ".fgb", ".geojson", ".json")
ISOXML_SUFFIXES = (".xml",)
FARM_ONLY_SUFFIXES = (".shp", ".zip", ".gpkg", ".fgb", ".xml")
"""Formats only the farm readers read (GeoJSON has its own single-field reader too)."""


def parse_buffers(items: list[str]) -> dict[str, float]:
    """``["water=5", ...]`` to ``{"water": 5.0}``, each kind known and each width >= 0 m."""
    buffers = {}
    for item in items:
        kind, sep, value = item.partition("=")
        kind = kind.strip().lower()
        if not sep or kind not in ZONE_EFFECTS:
            raise InputError(
                f"--buffer {item!r}: expected KIND=METRES with KIND one of {', '.join(ZONE_EFFECTS)}"
            )
        try:
            width = float(value)
        except ValueError:
            raise InputError(f"--buffer {item!r}: {value!r} is not a number of metres") from None
        if not np.isfinite(width) or width < 0:
            raise InputError(f"--buffer {item!r}: the width must be a finite number of metres >= 0")
        buffers[kind] = width
    return buffers


def _buffered(ring: np.ndarray, width: float, origin: GeodeticPoint) -> np.ndarray:
    """The ``(lat, lon)`` ring widened by ``width`` metres (its outer ring), in ENU metres."""
    east, north = geodetic_to_enu(ring[:, 0], ring[:, 1], origin)
    grown = Polygon(np.column_stack([east, north])).buffer(width, quad_segs=8)
    if grown.geom_type != "Polygon":
        grown = shapely.convex_hull(grown)
    xy = np.asarray(grown.exterior.coords)[:-1]
    lat, lon = enu_to_geodetic(xy[:, 0], xy[:, 1], origin)
    return np.column_stack([lat, lon])


def to_field(farm: FarmField, buffers: dict[str, float] | None = None) -> Field:
    """The plannable field: the outline's holes and no-spray zones with the zones added as
    their kind says, each widened by its kind's buffer (metres)."""
    return field_from_shape(complete_shape(farm, buffers))


def complete_shape(farm: FarmField, buffers: dict[str, float] | None = None) -> FieldShape:
    """The farm field's outline with its zones made holes and no-spray zones as their kind
    says, each widened by its kind's buffer (metres), in degrees (see :func:`to_field`)."""
    buffers = buffers or {}
    shape = farm.shape
    origin = (
        GeodeticPoint(*shape.origin)
        if shape.origin is not None
        else mean_point(np.concatenate([shape.exterior, *shape.parts]))
    )
    outline = shapely.union_all([Polygon(r[:, ::-1]) for r in (shape.exterior, *shape.parts)])
    holes, no_spray = list(shape.holes), list(shape.no_spray)
    for zone in farm.zones:
        width = buffers.get(zone.kind, 0.0)
        on_field = Polygon(zone.ring[:, ::-1]).intersects(outline)
        if ZONE_EFFECTS[zone.kind] == "hole" and on_field:
            holes.append(zone.ring)  # not flown over; a buffer only keeps the spray away
        if width > 0:
            grown = _buffered(zone.ring, width, origin)
            if Polygon(grown[:, ::-1]).intersects(outline):  # a zone beside the field counts by it
                no_spray.append(grown)
        elif ZONE_EFFECTS[zone.kind] == "no-spray" and on_field:
            no_spray.append(zone.ring)
    return FieldShape(
        shape.exterior,
        tuple(holes),
        shape.name,
        shape.source,
        no_spray=tuple(no_spray),
        parts=shape.parts,
        origin=(origin.lat, origin.lon),
    )


def read_farm(
    path: str | Path,
    layer: str | None = None,
    crs: str | None = None,
    name_field: str | None = None,
    reach_m: float = 0.0,
) -> list[FarmField]:
    """Every field in a file, in file order. GIS files (:data:`GIS_SUFFIXES`) and ISOXML
    (``.xml``) may hold many; the single-field formats give one. Zones of a GIS file are
    given to each field they touch or come within ``reach_m`` metres of."""
    path = Path(path)
    suffix = path.suffix.lower()
    if not path.exists():
        raise InputError(f"{path}: no such file")
    if suffix in ISOXML_SUFFIXES:
        from .isoxml import read_partfields

        return read_partfields(path)
    if suffix in GIS_SUFFIXES:
        from .gis import read_gis_fields

        return read_gis_fields(path, layer=layer, crs=crs, name_field=name_field, reach_m=reach_m)
    from . import read_field_shape

    return [FarmField("1", read_field_shape(path))]


def read_one(
    path: str | Path,
    layer: str | None = None,
    crs: str | None = None,
    reach_m: float = 0.0,
    select: str | None = None,
) -> FarmField:
    """The one field of a farm file, or the one named (or of id) ``select``; a file of
    several fields and no choice is refused with their names."""
    fields = read_farm(path, layer=layer, crs=crs, reach_m=reach_m)
    names = ", ".join(repr(f.name) for f in fields[:5]) + (", ..." if len(fields) > 5 else "")
    if select is not None:
        chosen = [f for f in fields if select in (f.name, f.key)]
        if len(chosen) != 1:
            found = "no field" if not chosen else f"{len(chosen)} fields"
            raise InputError(f"{path}: {found} named or numbered {select!r}; its fields: {names}")
        return chosen[0]
    if len(fields) != 1:
        raise InputError(
            f"{path}: holds {len(fields)} fields ({names}); choose one with --select NAME, or plan "
            "them all with 'sprayplan batch'"
            if fields
            else f"{path}: holds no field polygon"
        )
    return fields[0]
