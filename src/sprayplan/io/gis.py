"""GIS files through GDAL (pyogrio): Shapefile (or a ``.zip`` of one), GeoPackage,
FlatGeobuf and GeoJSON FeatureCollections of many fields, in the CRS the file declares,
reprojected with pyproj to WGS84 ``(lat, lon)``; and GeoPackage layers written back.

Every polygon feature is a field unless a ``role`` attribute (any case) makes it a zone
(``obstacle``, ``water``, ``no-spray``, ... see :data:`~sprayplan.io.farm.ZONE_EFFECTS`);
inner rings are obstacles; a MultiPolygon is a field in several parts. Other geometries
(a written plan's paths and points) are skipped.
"""

from __future__ import annotations

import contextlib
import math
import warnings
from pathlib import Path

import numpy as np
import shapely

from ..errors import InputError
from .shape import ZONE_EFFECTS, FarmField, FieldShape, Zone

NAME_FIELDS = ("name", "field_name", "fieldname", "field", "designator", "title", "label")
"""Attributes tried, in order, for a field's name when ``--name-field`` is not given."""

ROLE_ALIASES = {"hole": "obstacle", "no_spray": "no-spray", "nospray": "no-spray", "field": "field"}
SKIPPED_ROLES = {"eroded field", "path", "start", "end"}
WGS84 = "EPSG:4326"
METRES_PER_DEGREE = 111_320.0


@contextlib.contextmanager
def _gdal(path: Path, doing: str = "read"):
    """GDAL's errors as one-line input errors naming the file, its warnings kept quiet
    (the error says what matters)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            yield
        except _errors() as exc:
            raise InputError(f"{path}: cannot be {doing} as a GIS file ({_first_line(exc)})") from None


def _errors():
    import pyogrio.errors as e

    return (e.DataSourceError, e.DataLayerError, e.FieldError, e.GeometryError, e.FeatureError, e.CRSError)


def _source(path: Path) -> str:
    """What GDAL opens: a zipped Shapefile through its virtual file system."""
    return f"/vsizip/{path}" if path.suffix.lower() == ".zip" else str(path)


def _layer(path: Path, layer: str | None) -> str | None:
    import pyogrio

    with _gdal(path):
        layers = [str(name) for name, _ in pyogrio.list_layers(_source(path))]
    if layer is not None:
        if layer not in layers:
            raise InputError(f"{path}: no layer {layer!r}; its layers are {', '.join(layers)}")
        return layer
    if len(layers) > 1:
        raise InputError(f"{path}: has {len(layers)} layers ({', '.join(layers)}); choose one with --layer")
    if not layers:
        raise InputError(f"{path}: has no layer")
    return None


def _first_line(exc: Exception) -> str:
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


def _to_wgs84(geometries: np.ndarray, crs: str, path: Path) -> np.ndarray:
    from pyproj import CRS, Transformer
    from pyproj.exceptions import CRSError

    try:
        source = CRS.from_user_input(crs)
    except CRSError as exc:
        raise InputError(f"{path}: unknown CRS {crs!r} ({_first_line(exc)})") from None
    if source.equals(CRS.from_user_input("OGC:CRS84")):
        return geometries
    transformer = Transformer.from_crs(source, WGS84, always_xy=True)

    def lonlat(xy: np.ndarray) -> np.ndarray:
        lon, lat = transformer.transform(xy[:, 0], xy[:, 1], errcheck=True)
        return np.column_stack([lon, lat])

    try:
        return shapely.transform(geometries, lonlat)
    except Exception as exc:  # pyproj raises plain ProjError for points outside the CRS
        raise InputError(f"{path}: coordinates do not convert from {crs} to WGS84 ({exc})") from None


def _latlon(ring) -> np.ndarray:
    return np.asarray(ring.coords)[:, 1::-1][:-1].copy()


def _column(columns: list[str], wanted: str | None, candidates: tuple[str, ...], path: Path, what: str):
    lower = {c.lower(): c for c in columns}
    if wanted is not None:
        if wanted not in columns and wanted.lower() not in lower:
            raise InputError(
                f"{path}: no attribute {wanted!r} for {what}; its attributes are {', '.join(columns)}"
            )
        return wanted if wanted in columns else lower[wanted.lower()]
    return next((lower[c] for c in candidates if c in lower), None)


def _role(value: object, path: Path, key: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)) or str(value).strip() == "":
        return "field"
    role = str(value).strip().lower()
    role = ROLE_ALIASES.get(role, role)
    if role not in ZONE_EFFECTS and role not in SKIPPED_ROLES and role != "field":
        raise InputError(
            f"{path}: feature {key} has role {value!r}; use field, {', '.join(ZONE_EFFECTS)} "
            "(or no role for a field)"
        )
    return role


def _plain(value: object) -> object:
    """An attribute value as a plain Python scalar (``None`` for a missing one)."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def read_gis_fields(
    path: Path,
    layer: str | None = None,
    crs: str | None = None,
    name_field: str | None = None,
    reach_m: float = 0.0,
) -> list[FarmField]:
    """The fields of a GIS file (see the module's docstring), each with the zones that touch
    it or come within ``reach_m`` metres; ``crs`` is used only for a file that declares none."""
    from pyogrio import raw

    layer = _layer(path, layer)
    with _gdal(path):
        meta, fids, wkb, columns_data = raw.read(_source(path), layer=layer, force_2d=True, return_fids=True)
    declared = meta.get("crs")
    if declared is None and crs is None:
        raise InputError(
            f"{path}: declares no coordinate reference system (a Shapefile without its .prj); "
            "give it with --crs, e.g. --crs EPSG:32633"
        )
    if declared is not None and crs is not None:
        from pyproj import CRS

        if not CRS.from_user_input(declared).equals(CRS.from_user_input(crs)):
            raise InputError(f"{path}: declares {declared}, which --crs {crs} contradicts; drop --crs")
    try:
        geometries = shapely.from_wkb(wkb)
    except shapely.errors.GEOSException as exc:
        raise InputError(f"{path}: a geometry is corrupt ({_first_line(exc)})") from None
    geometries = _to_wgs84(geometries, declared or crs, path)
    columns = [str(c) for c in meta["fields"]]
    name_column = _column(columns, name_field, NAME_FIELDS, path, "the field's name")
    role_column = _column(columns, None, ("role",), path, "roles")
    stem = path.stem
    fields: list[tuple[str, object, dict]] = []
    zones: list[Zone] = []
    for k, geometry in enumerate(geometries):
        key = str(fids[k]) if fids is not None else str(k + 1)
        attributes = {c: _plain(columns_data[j][k]) for j, c in enumerate(columns)}
        if geometry is None:
            raise InputError(
                f"{path}: feature {key} has no geometry (a damaged or truncated file, or a feature "
                "never drawn); draw it or delete it"
            )
        if geometry.is_empty or geometry.geom_type not in ("Polygon", "MultiPolygon"):
            continue
        role = _role(attributes.get(role_column) if role_column else None, path, key)
        if role in SKIPPED_ROLES:
            continue
        if role == "field":
            fields.append((key, geometry, attributes))
        else:
            zones.extend(Zone(role, _latlon(p.exterior)) for p in getattr(geometry, "geoms", [geometry]))
    zone_shapes = [shapely.Polygon(z.ring[:, ::-1]) for z in zones]
    tree = shapely.STRtree(zone_shapes)
    result = []
    for key, geometry, attributes in fields:
        polygons = list(getattr(geometry, "geoms", [geometry]))
        lat = abs(float(geometry.centroid.y))
        reach_deg = (reach_m + 1.0) / (METRES_PER_DEGREE * max(math.cos(math.radians(min(lat, 89.0))), 1e-3))
        near = sorted(int(i) for i in tree.query(geometry, predicate="dwithin", distance=reach_deg))
        name = attributes.get(name_column) if name_column else None
        shape = FieldShape(
            _latlon(polygons[0].exterior),
            tuple(_latlon(h) for p in polygons for h in p.interiors),
            str(name) if name not in (None, "") else f"{stem} {key}",
            f"{path} (feature {key})",
            parts=tuple(_latlon(p.exterior) for p in polygons[1:]),
        )
        result.append(FarmField(key, shape, tuple(zones[i] for i in near), attributes))
    return result


def write_layers(path: str | Path, layers: list[tuple[str, list, dict[str, list]]]) -> Path:
    """Write a GeoPackage of ``(layer name, shapely geometries in lon/lat, columns)``
    layers atomically; a column's values are numbers, strings or ``None``."""
    from pyogrio import raw

    from .atomic import atomic_path

    with atomic_path(path, suffix=Path(path).suffix) as tmp:
        tmp.unlink()  # GDAL makes the GeoPackage itself
        for k, (name, geometries, columns) in enumerate(layers):
            fields = list(columns)
            data = [_column_array(columns[c]) for c in fields]
            kinds = {g.geom_type for g in geometries if g is not None}
            kind = kinds.pop() if len(kinds) == 1 else "Unknown"
            raw.write(
                str(tmp),
                np.array([None if g is None else shapely.to_wkb(g) for g in geometries], dtype=object),
                data,
                fields,
                layer=name,
                driver="GPKG",
                geometry_type=kind,
                crs=WGS84,
                append=k > 0,
            )
    return Path(path)


def _column_array(values: list) -> np.ndarray:
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return np.array([np.nan if v is None else float(v) for v in values])
    return np.array(["" if v is None else str(v) for v in values], dtype=object)
