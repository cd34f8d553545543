"""Readers and writers of every file format, one module per format, and atomic writes.

:func:`read_field` picks the reader by the file's suffix.
"""

from __future__ import annotations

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
        raise InputError(
            f"{path}: unknown field file type {path.suffix!r}; use one of " + ", ".join(sorted(READERS))
        )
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
    reader = _reader(path)
    if hasattr(reader, "read_polygons"):
        return reader.read_polygons(path)
    return [reader.read_field(path).exterior]


def read_field(path: str | Path, no_spray: str | Path | None = None) -> Field:
    """Read and validate a field from a file, with the polygons of a ``no_spray`` file as
    no-spray zones; the local origin is the field's vertices' mean."""
    zones = tuple(read_zones(no_spray)) if no_spray is not None else ()
    return field_from_shape(read_field_shape(path), zones)


__all__ = ["FieldShape", "field_from_shape", "read_field", "read_field_shape", "read_zones"]
