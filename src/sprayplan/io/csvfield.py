"""CSV field outlines: one vertex per line, ``lat,lon`` degrees.

A header naming the columns (``lat``/``latitude`` and ``lon``/``lng``/``longitude``) is
optional and may put longitude first; without one the order is ``lat,lon``. Blank lines
and lines starting with ``#`` are skipped; further columns (altitude) are ignored.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import InputError
from .shape import FieldShape, checked_latlon

LAT_NAMES = {"lat", "latitude"}
LON_NAMES = {"lon", "lng", "long", "longitude"}


def _text_lines(path: Path) -> list[str]:
    try:
        return Path(path).read_text(encoding="utf-8-sig").splitlines()
    except UnicodeDecodeError:
        raise InputError(f"{path}: not UTF-8 text; save the file as UTF-8") from None


def numeric_rows(path: Path, min_columns: int) -> tuple[list[str] | None, list[tuple[int, list[str]]]]:
    """Header (if any) and data rows ``(line number, cells)`` of a small CSV file."""
    header = None
    rows = []
    for number, line in enumerate(_text_lines(path), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        cells = [c.strip() for c in next(csv.reader([stripped]))]
        if header is None and not rows:
            try:
                float(cells[0])
            except ValueError:
                header = [c.lower() for c in cells]
                continue
        if len(cells) < min_columns:
            raise InputError(f"{path}:{number}: expected {min_columns} columns, got {len(cells)}")
        rows.append((number, cells))
    return header, rows


def read_columns(path: str | Path, names: tuple[str, ...], what: str) -> np.ndarray:
    """The columns ``names`` of a small numeric CSV file ``(n, len(names))``: by its header
    where it has one (a header line is optional), else the first columns in that order;
    ``what`` names a row in the error when there is none."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    header, rows = numeric_rows(path, len(names))
    cols = list(range(len(names)))
    if header is not None:
        try:
            cols = [header.index(name) for name in names]
        except ValueError:
            raise InputError(f"{path}:1: header {header} must name columns {', '.join(names)}") from None
    values = [[parse_number(cells[c], f"{path}:{number}") for c in cols] for number, cells in rows]
    if not values:
        raise InputError(f"{path}: no {what} rows found")
    return np.array(values)


def parse_number(text: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{where}: {text!r} is not a number") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise InputError(f"{where}: {text!r} is not a finite number")
    return value


def read_field(path: Path) -> FieldShape:
    header, rows = numeric_rows(path, 2)
    lat_col, lon_col = 0, 1
    if header is not None:
        lat_hits = [k for k, name in enumerate(header) if name in LAT_NAMES]
        lon_hits = [k for k, name in enumerate(header) if name in LON_NAMES]
        if not lat_hits or not lon_hits:
            raise InputError(f"{path}:1: header {header} does not name lat and lon columns")
        lat_col, lon_col = lat_hits[0], lon_hits[0]
    points = []
    for number, cells in rows:
        where = f"{path}:{number}"
        if max(lat_col, lon_col) >= len(cells):
            raise InputError(f"{where}: missing the lat or lon column")
        lat = parse_number(cells[lat_col], where)
        lon = parse_number(cells[lon_col], where)
        points.append(checked_latlon(lat, lon, where))
    if len(points) < 3:
        raise InputError(f"{path}: {len(points)} vertices; a field needs at least 3")
    return FieldShape(np.array(points), (), Path(path).stem, str(path))
