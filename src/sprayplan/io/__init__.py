"""Readers and writers of every file format, one module per format, and atomic writes.

:func:`read_field` picks the reader by the file's suffix.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ..core.field import Field
from ..errors import InputError
from .shape import FieldShape, field_from_shape

READERS = {
    ".geojson": "geojson",
    ".json": "geojson",
    ".csv": "csvfield",
    ".kml": "kml",
    ".poly": "poly",
    ".plan": "qgcplan",
}


def _reader(path: Path):
    from importlib import import_module

    module_name = READERS.get(path.suffix.lower())
    if module_name is None:
        from .farm import FARM_ONLY_SUFFIXES

        known = sorted({*READERS, *FARM_ONLY_SUFFIXES})
        raise InputError(f"{path}: unknown field file type {path.suffix!r}; use one of " + ", ".join(known))
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    return import_module(f"{__name__}.{module_name}")


def read_field_shape(path: str | Path) -> FieldShape:
    """Read a field outline (degrees) from a file, chosen by suffix."""
    return _reader(Path(path)).read_field(Path(path))


def read_zones(path: str | Path) -> list:
    """Every polygon's outer ring in a file (``(lat, lon)`` rows): no-spray zones drawn as
    polygons in any field format."""
    path = Path(path)
    from .farm import FARM_ONLY_SUFFIXES, read_farm

    if path.suffix.lower() in FARM_ONLY_SUFFIXES:
        return [ring for f in read_farm(path) for ring in (f.shape.exterior, *(z.ring for z in f.zones))]
    reader = _reader(path)
    if hasattr(reader, "read_polygons"):
        return reader.read_polygons(path)
    return [reader.read_field(path).exterior]


def read_field(
    path: str | Path,
    no_spray: str | Path | None = None,
    layer: str | None = None,
    crs: str | None = None,
    buffers: dict[str, float] | None = None,
    select: str | None = None,
) -> Field:
    """Read and validate a field from a file, with the polygons of a ``no_spray`` file as
    no-spray zones; the local origin is the field's vertices' mean. A farm file (Shapefile,
    GeoPackage, FlatGeobuf, ISOXML) must hold one field, or ``select`` names (or numbers)
    one; its zones are widened by ``buffers`` (metres per zone kind)."""
    from .farm import FARM_ONLY_SUFFIXES, read_one, to_field

    zones = tuple(read_zones(no_spray)) if no_spray is not None else ()
    if Path(path).suffix.lower() in FARM_ONLY_SUFFIXES or buffers or select is not None:
        reach = max((buffers or {}).values(), default=0.0)
        farm = read_one(path, layer=layer, crs=crs, reach_m=reach, select=select)
        farm = replace(farm, shape=replace(farm.shape, no_spray=(*farm.shape.no_spray, *zones)))
        return to_field(farm, buffers)
    return field_from_shape(read_field_shape(path), zones)


__all__ = ["FieldShape", "field_from_shape", "read_field", "read_field_shape", "read_zones"]
