"""The field: the polygon to spray, in local ENU metres, with its geodetic origin.

Fields are validated once, when made: finite coordinates, at least three distinct
vertices per ring, no self-intersection, non-zero area of at least ``MIN_FIELD_AREA_M2``.
Holes are obstacles; no-spray zones may be flown over but not sprayed. Rings are stored as
given (orientation and first vertex) without repeated or collinear vertices;
:attr:`Field.vertices` gives the exterior counter-clockwise. The convex planners ask
:meth:`Field.require_convex`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

from ..errors import FieldError
from ..geometry.geodesy import GeodeticPoint, enu_to_geodetic, geodetic_to_enu, mean_point
from ..geometry.polyline import cyclic_next, cyclic_previous, signed_area
from ..geometry.region import convex_ring, erode, polygons_of

MIN_FIELD_AREA_M2 = 1.0
"""Smallest field a spraying drone is planned for; anything smaller is a drawing mistake."""

DENT_TOLERANCE_M = 1e-3
"""An inward dent shallower than this (far below GNSS accuracy) is smoothed out by
dropping its vertex; deeper ones make the field non-convex."""


def _ring_array(coords: object, what: str) -> np.ndarray:
    try:
        ring = np.asarray(coords, dtype=float)
    except (TypeError, ValueError) as exc:
        raise FieldError(f"{what}: vertices must be pairs of numbers ({exc})") from None
    if ring.ndim != 2 or ring.shape[1] != 2:
        raise FieldError(f"{what}: vertices must be (x, y) pairs, got an array of shape {ring.shape}")
    if not np.all(np.isfinite(ring)):
        raise FieldError(f"{what}: a vertex has a NaN or infinite coordinate")
    return ring


def _scale(ring: np.ndarray) -> float:
    """The ring's larger extent (m), at least 1 m: what its tolerances are relative to."""
    extent = ring.max(axis=0) - ring.min(axis=0)
    return max(float(extent.max()), 1.0)


def _drop_repeats(ring: np.ndarray) -> np.ndarray:
    step = ring - cyclic_previous(ring)
    keep = np.hypot(step[:, 0], step[:, 1]) > 1e-9 * _scale(ring)
    if len(ring) and not keep.any():
        return ring[:1]
    return ring[keep]


def _turn_offsets(ring: np.ndarray) -> np.ndarray:
    """Distance (m) of each vertex from the chord of its neighbours; > 0 means a reflex turn
    in a counter-clockwise ring."""
    return _offsets_from_chords(cyclic_previous(ring), ring, cyclic_next(ring))


def _offsets_from_chords(prev: np.ndarray, vertex: np.ndarray, nxt: np.ndarray) -> np.ndarray:
    chord = nxt - prev
    rel = vertex - prev
    length = np.maximum(np.hypot(chord[:, 0], chord[:, 1]), 1e-300)
    return (chord[:, 0] * rel[:, 1] - chord[:, 1] * rel[:, 0]) / length


def _drop_collinear(ring: np.ndarray) -> np.ndarray:
    """Drop vertices on the line through their neighbours and shallow inward dents, the
    first such vertex round the ring at a time until none is left (or three vertices).

    Outward (convex) vertices are kept however flat they are: dropping one would cut a
    corner off the field and move the plan's boundary. Dropping a vertex changes only its
    neighbours' offsets, so the walk steps back to them (a GNSS trace of 10,000 fixes
    drops a thousand dents)."""
    scale = _scale(ring)
    count = len(ring)
    if count <= 3:
        return ring
    offsets = _turn_offsets(ring).tolist()

    def removable(offset: float) -> bool:
        return abs(offset) <= 1e-9 * scale or 0 < offset <= DENT_TOLERANCE_M

    xs, ys = ring[:, 0].tolist(), ring[:, 1].tolist()

    def offset(a: int, b: int, c: int) -> float:  # _offsets_from_chords of one vertex, in floats
        chord_x, chord_y = xs[c] - xs[a], ys[c] - ys[a]
        rel_x, rel_y = xs[b] - xs[a], ys[b] - ys[a]
        return (chord_x * rel_y - chord_y * rel_x) / max(math.hypot(chord_x, chord_y), 1e-300)

    before = [count - 1, *range(count - 1)]
    after = [*range(1, count), 0]
    alive = [True] * count
    left = count
    i = 0
    while left > 3 and i < count:
        if not (alive[i] and removable(offsets[i])):
            i += 1
            continue
        alive[i] = False
        left -= 1
        u, w = before[i], after[i]
        after[u], before[w] = w, u
        offsets[u], offsets[w] = offset(before[u], u, w), offset(u, w, after[w])
        i = min(i, u, w)
    return ring[np.array(alive)]


def clean_ring(coords: object, what: str = "field polygon", require_convex: bool = True) -> np.ndarray:
    """Validate a polygon ring and return it open, without repeated or collinear vertices,
    in the given orientation and starting at the first given vertex where it survives.

    The orientation is kept because GEOS's erosion of a ring depends (slightly) on it: a
    field flown as given erodes exactly like the polygon its user checks against.

    Raises :class:`FieldError` naming the problem: too few or non-finite vertices,
    self-intersection, zero or tiny area, or (when ``require_convex``) a reflex vertex.
    """
    return _cleaned(coords, what, require_convex)[0]


def clean_polygon(coords: object, what: str = "field polygon", require_convex: bool = True) -> Polygon:
    """The polygon of :func:`clean_ring`'s ring, validated as there."""
    return _cleaned(coords, what, require_convex)[1]


def _cleaned(coords: object, what: str, require_convex: bool) -> tuple[np.ndarray, Polygon]:
    """:func:`clean_ring`'s ring and its polygon (the one validated when nothing changed)."""
    raw = _ring_array(coords, what)
    if len(raw) >= 2 and (raw[0] == raw[-1]).all():
        raw = raw[:-1]
    ring = _drop_repeats(raw)
    if len(ring) < 3:
        raise FieldError(f"{what} has {len(ring)} distinct vertices; a field needs at least 3")
    spread = np.linalg.svd(ring - ring.mean(axis=0), compute_uv=False)
    if spread[-1] <= 1e-9 * spread[0]:
        raise FieldError(f"{what} is degenerate: its vertices lie on one line (area 0)")
    polygon = Polygon(ring)
    if not polygon.is_valid:
        reason = shapely.is_valid_reason(polygon)
        if "Self-intersection" in reason or "Ring Self-intersection" in reason:
            where = reason[reason.find("[") :] if "[" in reason else ""
            raise FieldError(
                f"{what} is self-intersecting {where}: its edges cross; list the vertices in "
                "order along the boundary"
            )
        raise FieldError(f"{what} is not a valid polygon ({reason})")
    signed = signed_area(ring)
    area = abs(signed)
    if area < MIN_FIELD_AREA_M2:
        raise FieldError(
            f"{what} is too small: {area:.3g} m^2 < {MIN_FIELD_AREA_M2:g} m^2; "
            "check the units (metres) or the coordinates"
        )
    first_ring = ring
    first = ring[0].copy()
    clockwise = signed < 0
    if clockwise:
        ring = ring[::-1]
    ring = _drop_collinear(ring)
    if require_convex:
        offsets = _turn_offsets(ring)
        if np.any(offsets > DENT_TOLERANCE_M):
            worst = int(np.argmax(offsets))
            x, y = ring[worst]
            raise FieldError(
                f"{what} is not convex: the boundary turns inward by {offsets[worst]:.3g} m at "
                f"vertex ({x:.3f}, {y:.3f}); this planner needs a convex field"
            )
    if clockwise:
        ring = ring[::-1]
    matches = np.flatnonzero((ring[:, 0] == first[0]) & (ring[:, 1] == first[1]))
    if len(matches) and matches[0]:
        ring = np.concatenate((ring[matches[0] :], ring[: matches[0]]))
    elif len(ring) == len(first_ring):  # no vertex dropped: the polygon validated is this one
        return ring, polygon
    return ring, Polygon(ring)


def _rings_of(polygon: object) -> tuple[object, list[object]]:
    """Exterior and hole rings of a shapely Polygon, or a sequence of ``(x, y)`` as the exterior."""
    if isinstance(polygon, Polygon):
        if polygon.is_empty:
            raise FieldError("field polygon is empty")
        return np.asarray(polygon.exterior.coords), [np.asarray(h.coords) for h in polygon.interiors]
    if isinstance(polygon, shapely.Geometry):
        raise FieldError(f"field must be a Polygon or MultiPolygon, got a {polygon.geom_type}")
    return polygon, []


def build_field_geometry(
    polygon: object, holes: Sequence[object] = (), require_convex: bool = False, parts: Sequence[object] = ()
):
    """The field's geometry: the exterior (or the parts of a MultiPolygon), with the outer
    rings ``parts`` of further parts, less its holes (obstacles), validated ring by ring.

    Holes may touch or cross the boundary (the field then gets a notch) and may cut the field
    into pieces (a MultiPolygon); a hole that leaves nothing is refused, as is one entirely
    outside the field, and parts that overlap."""
    shapes = list(polygon.geoms) if isinstance(polygon, shapely.MultiPolygon) else [polygon]
    shapes.extend(parts)
    outers, inner = [], []
    for k, shape in enumerate(shapes):
        exterior, shape_holes = _rings_of(shape)
        what = "field polygon" if len(shapes) == 1 else f"field part {k + 1}"
        convex = require_convex and not shape_holes and len(shapes) == 1
        outers.append(clean_polygon(exterior, what, require_convex=convex))
        inner.extend(shape_holes)
    outer = outers[0] if len(outers) == 1 else shapely.union_all(outers)
    if len(outers) > 1 and outer.area < sum(o.area for o in outers) * (1.0 - 1e-9):
        raise FieldError("the field's parts overlap; merge them into one polygon")
    rings = [*inner, *holes]
    if not rings:
        return outer
    cut = []
    for k, ring in enumerate(rings):
        hole = clean_polygon(_rings_of(ring)[0], f"hole {k + 1}", require_convex=False)
        if not hole.intersects(outer):
            raise FieldError(
                f"hole {k + 1} lies entirely outside the field; remove it or fix its coordinates"
            )
        cut.append(hole)
    remaining = shapely.difference(outer, shapely.union_all(cut))
    parts = [p for p in polygons_of(remaining) if p.area >= MIN_FIELD_AREA_M2 * 1e-3]
    if not parts or remaining.area < MIN_FIELD_AREA_M2:
        raise FieldError("the holes cover the whole field: nothing is left to spray")
    if len(parts) == 1:
        return parts[0]
    first = Point(np.asarray(outers[0].exterior.coords[0]))
    return shapely.MultiPolygon(sorted(parts, key=first.distance))  # the part of the first vertex first


@dataclass(frozen=True, eq=False)
class Field:
    """A validated field in ENU metres: ``polygon`` (a Polygon or, where holes cut it apart,
    a MultiPolygon) whose holes are obstacles, neither flown over nor sprayed;
    ``no_spray`` zones that may be flown over with the sprayer off; and, when it came from
    geodetic coordinates, the ``origin`` of the local frame."""

    polygon: BaseGeometry
    origin: GeodeticPoint | None = None
    name: str = "field"
    no_spray: tuple[Polygon, ...] = ()

    @classmethod
    def from_local(
        cls,
        polygon: object,
        origin: GeodeticPoint | None = None,
        name: str = "field",
        require_convex: bool = False,
        holes: Sequence[object] = (),
        no_spray: Sequence[object] = (),
        parts: Sequence[object] = (),
    ) -> Field:
        """Validate a polygon given in local ENU metres (sequence of pairs or shapely);
        ``holes`` and ``no_spray`` are further polygons (obstacles, zones not to spray),
        ``parts`` the outer rings of further parts of a field in several pieces."""
        if isinstance(polygon, Field):
            return polygon
        geometry = build_field_geometry(polygon, holes, require_convex, parts)
        zones = tuple(
            clean_polygon(_rings_of(z)[0], f"no-spray zone {k + 1}", require_convex=False)
            for k, z in enumerate(no_spray)
        )
        return cls(geometry, origin, name, zones)

    @classmethod
    def from_geodetic(
        cls,
        latlon: Sequence[Sequence[float]] | np.ndarray,
        origin: GeodeticPoint | None = None,
        name: str = "field",
        require_convex: bool = False,
        holes: Sequence[np.ndarray] = (),
        no_spray: Sequence[np.ndarray] = (),
        parts: Sequence[np.ndarray] = (),
    ) -> Field:
        """Field from ``(lat, lon)`` degrees (holes, no-spray zones and the outer rings of
        further ``parts`` likewise); the origin defaults to the mean of the outer rings'
        vertices."""
        outers = [np.asarray(rows, dtype=float) for rows in (latlon, *parts)]
        for k, rows in enumerate(outers):
            if rows.ndim != 2 or rows.shape[1] != 2 or len(rows) == 0:
                what = "field" if k == 0 else f"field part {k + 1}"
                raise FieldError(f"{what} needs a list of (lat, lon) vertices")
        if origin is None:
            origin = mean_point(np.concatenate(outers))

        def local(rows: np.ndarray) -> np.ndarray:
            rows = np.asarray(rows, float)
            east, north = geodetic_to_enu(rows[:, 0], rows[:, 1], origin)
            return np.column_stack([east, north])

        return cls.from_local(
            local(outers[0]),
            origin,
            name,
            require_convex,
            [local(h) for h in holes],
            [local(z) for z in no_spray],
            [local(rows) for rows in outers[1:]],
        )

    def eroded(self, radius: float, target: bool = False) -> BaseGeometry:
        """The field (or, with ``target``, the part to spray) eroded by ``radius`` metres,
        computed once per radius (a field is immutable)."""
        cache = self.__dict__.setdefault("_eroded", {})
        key = (float(radius), bool(target and self.no_spray))
        if key not in cache:
            cache[key] = erode(self.target if key[1] else self.polygon, radius)
        return cache[key]

    def eroded_ring(self, radius: float) -> np.ndarray:
        """Counter-clockwise open vertex ring of the (convex) field eroded by ``radius``
        metres, fewer than three rows when little or nothing is left; computed once per
        radius and read-only."""
        cache = self.__dict__.setdefault("_eroded_rings", {})
        key = float(radius)
        if key not in cache:
            ring = convex_ring(self.eroded(radius))
            ring.flags.writeable = False
            cache[key] = ring
        return cache[key]

    @property
    def parts(self) -> list[Polygon]:
        return polygons_of(self.polygon)

    @property
    def target(self) -> BaseGeometry:
        """What is to be sprayed: the field less its no-spray zones."""
        if not self.no_spray:
            return self.polygon
        return shapely.difference(self.polygon, shapely.union_all(self.no_spray))

    @cached_property
    def is_convex(self) -> bool:
        """A single convex polygon without holes or no-spray zones."""
        polygon = self.polygon
        return (
            isinstance(polygon, Polygon)
            and not polygon.interiors
            and not self.no_spray
            and polygon.area >= shapely.convex_hull(polygon).area * (1.0 - 1e-9)
        )

    def require_convex(self, method: str) -> None:
        if not self.is_convex:
            raise FieldError(
                f"method {method} needs a convex field without holes or no-spray zones; "
                "use method spray, which plans any field"
            )

    @cached_property
    def vertices(self) -> np.ndarray:
        """Exterior ring ``(n, 2)`` in metres, counter-clockwise, open, starting at the first
        given vertex (of the first part); read-only."""
        exterior = self.parts[0].exterior
        ring = np.asarray(exterior.coords)[:-1]
        if not exterior.is_ccw:
            ring = cyclic_previous(ring[::-1])
        ring.flags.writeable = False
        return ring

    def to_geodetic(self, xy: np.ndarray) -> np.ndarray:
        """Local ENU metres ``(n, 2)`` to ``(lat, lon)`` degrees ``(n, 2)``."""
        if self.origin is None:
            raise FieldError("this field has no geodetic origin; give one to export coordinates")
        xy = np.asarray(xy, float).reshape(-1, 2)
        lat, lon = enu_to_geodetic(xy[:, 0], xy[:, 1], self.origin)
        return np.column_stack([lat, lon])

    def to_local(self, latlon: np.ndarray) -> np.ndarray:
        """``(lat, lon)`` degrees ``(n, 2)`` to local ENU metres ``(n, 2)``."""
        if self.origin is None:
            raise FieldError("this field has no geodetic origin; give coordinates in metres")
        latlon = np.asarray(latlon, float).reshape(-1, 2)
        east, north = geodetic_to_enu(latlon[:, 0], latlon[:, 1], self.origin)
        return np.column_stack([east, north])
