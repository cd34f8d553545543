"""Regions derived from the field and the footprint radius (ENU metres).

- ``M'  = erode(M, r)``: where the vehicle may fly so that a disc of radius ``r`` under it
  stays inside ``M``;
- ``open(M, r) = M' (+) disc(r)``: everything such a footprint can wet (sharp corners of
  ``M`` are out of reach).
"""

from __future__ import annotations

import heapq
import math

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from .polyline import cyclic_next, cyclic_previous, signed_area

QUAD_SEGS = 16
"""Segments per quarter circle in every buffer, so that areas compare like with like."""

OVERLAY_GRID_M = 1e-6
"""Snap-rounding grid (m) for overlays that GEOS cannot node, or gets wrong, in floating
point (OverlayNG with a fixed precision model is robust by construction)."""


def overlay(operation, a, b):
    """``operation(a, b)`` (a shapely set operation, element-wise on arrays) in floating
    point, or snap-rounded on the :data:`OVERLAY_GRID_M` grid where GEOS cannot node the
    inputs in floating point."""
    try:
        return operation(a, b)
    except shapely.errors.GEOSException:
        return operation(a, b, grid_size=OVERLAY_GRID_M)


def polygons_of(geometry: BaseGeometry) -> list[Polygon]:
    """The polygons of a Polygon or MultiPolygon (empty parts dropped)."""
    return [g for g in getattr(geometry, "geoms", [geometry]) if isinstance(g, Polygon) and not g.is_empty]


def convex_offset(ring: np.ndarray, distance: float) -> np.ndarray:
    """Exact inward offset of a convex counter-clockwise ring by ``distance`` (m): the
    vertices of the intersection of its edges' half-planes moved inwards, ``(k, 2)``, or an
    empty array when nothing is left.

    Each offset edge shrinks linearly as the distance grows; edges are dropped in the
    order in which they shrink to nothing (a heap of collapse distances, updated for the
    two neighbours of every dropped edge), which is the straight skeleton of a convex
    polygon. O(n log n); when no edge has shrunk to nothing by ``distance`` (the usual case:
    every offset edge still runs the way its edge does) the offset vertices are the
    neighbouring offset lines' crossings, computed at once.
    """
    ring = np.asarray(ring, float)
    d = cyclic_next(ring) - ring
    d /= np.hypot(d[:, 0], d[:, 1])[:, None]
    p, q = -d[:, 1], d[:, 0]  # inward unit normals
    level = p * ring[:, 0] + q * ring[:, 1]  # edge line i at offset t: normal_i . x = level_i + t
    moved = level + distance
    p0, q0, moved0 = cyclic_previous(p), cyclic_previous(q), cyclic_previous(moved)
    det = p0 * q - q0 * p
    with np.errstate(divide="ignore", invalid="ignore"):
        vertices = np.column_stack([(q * moved0 - q0 * moved) / det, (p0 * moved - p * moved0) / det])
    edges = cyclic_next(vertices) - vertices
    if np.all(np.isfinite(vertices)) and np.all(edges[:, 0] * d[:, 0] + edges[:, 1] * d[:, 1] >= 0.0):
        return vertices
    normal = np.column_stack([p, q])
    return _offset_by_collapse(d.tolist(), normal.tolist(), level.tolist(), distance)


def _offset_by_collapse(d: list, normal: list, level: list, distance: float) -> np.ndarray:
    """:func:`convex_offset` when edges collapse: the heap of collapse distances, in plain
    floats (a few microseconds per edge)."""
    n = len(d)

    def meet(a: int, b: int) -> tuple[float, float, float, float] | None:
        (pa, qa), (pb, qb) = normal[a], normal[b]
        det = pa * qb - qa * pb
        if abs(det) < 1e-14:
            return None
        la, lb = level[a], level[b]
        return (qb * la - qa * lb) / det, (pa * lb - pb * la) / det, (qb - qa) / det, (pa - pb) / det

    before = [(i - 1) % n for i in range(n)]
    after = [(i + 1) % n for i in range(n)]

    def collapse(i: int) -> float:
        start, end = meet(before[i], i), meet(i, after[i])
        if start is None or end is None:
            return -math.inf  # its neighbours are parallel: it is already gone
        dx, dy = d[i]
        length0 = (end[0] - start[0]) * dx + (end[1] - start[1]) * dy
        rate = (end[2] - start[2]) * dx + (end[3] - start[3]) * dy
        return math.inf if rate >= 0 else -length0 / rate

    alive = [True] * n
    version = [0] * n
    heap = [(collapse(i), i, 0) for i in range(n)]
    heapq.heapify(heap)
    count = n
    while heap:
        when, i, stamp = heapq.heappop(heap)
        if not alive[i] or stamp != version[i]:
            continue
        if when >= distance:
            break
        if count <= 3:
            return np.empty((0, 2))
        alive[i] = False
        count -= 1
        a, b = before[i], after[i]
        after[a], before[b] = b, a
        for j in (a, b):
            version[j] += 1
            heapq.heappush(heap, (collapse(j), j, version[j]))
    first = alive.index(True)
    vertices = []
    k = first
    while True:
        crossing = meet(before[k], k)
        if crossing is None:
            return np.empty((0, 2))
        vertices.append((crossing[0] + distance * crossing[2], crossing[1] + distance * crossing[3]))
        k = after[k]
        if k == first:
            return np.array(vertices)


def _is_convex(polygon: BaseGeometry) -> bool:
    return (
        isinstance(polygon, Polygon)
        and not polygon.interiors
        and polygon.area >= shapely.convex_hull(polygon).area * (1.0 - 1e-12)
    )


ARC_SAFETY = 1.0 / math.cos(math.pi / (4 * QUAD_SEGS))
"""Round a reflex corner GEOS puts the eroded boundary's vertices on the circle of radius
``r``, so its chords come closer (by 0.12 % of ``r``); eroding by ``r`` times this keeps
every chord ``r`` away."""


def segments_of(lines: BaseGeometry) -> np.ndarray:
    """``(K, 2)`` two-point linestrings, one per segment of a (multi)linestring, in order."""
    parts = [np.asarray(line.coords) for line in getattr(lines, "geoms", [lines])]
    ends = [np.stack([xy[:-1], xy[1:]], axis=1) for xy in parts if len(xy) > 1]
    return shapely.linestrings(np.concatenate(ends)) if ends else np.empty(0, object)


class _BoundaryDistance:
    """Distance (m) from points to the nearest segment of a boundary, through one tree of
    its segments (``shapely.distance`` to one geometry of ``N`` vertices costs ``O(N)`` per
    point)."""

    def __init__(self, lines: BaseGeometry) -> None:
        self._segments = segments_of(lines)
        self._tree = shapely.STRtree(self._segments)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """Distances of ``(M, 2)`` points."""
        (which, _), found = self._tree.query_nearest(
            shapely.points(points), return_distance=True, all_matches=False
        )
        result = np.full(len(points), np.inf)
        np.minimum.at(result, which, found)
        return result

    def least(self, points: np.ndarray, depth: float) -> float:
        """The least distance of ``(M, 2)`` points, or ``depth`` when none is nearer (only
        the pairs within ``depth`` are measured: four times faster when there are none)."""
        points = shapely.points(points)
        near, segment = self._tree.query(points, predicate="dwithin", distance=depth)
        if not len(near):
            return depth
        return min(depth, float(shapely.distance(points[near], self._segments[segment]).min()))


OVERSHOOT = 0.05
"""A round that corrects a shortfall adds this much more: GEOS's next erosion simplifies
again, a little elsewhere (about 0.4 % of the shortfall on a noisy GNSS boundary), and a
third erosion of a dense field costs as much as the first."""


DENSE_VERTICES = 1000
"""A polygon with more vertices than this (a GNSS trace of a field's edge) is eroded from a
copy simplified within :data:`DENSE_SIMPLIFY` of the distance: GEOS takes 0.35 s to erode
9,000 noisy fixes and 0.03 s for the copy; the shortfall is still measured on the real
boundary, and made up."""
DENSE_SIMPLIFY = 0.002
"""Share of the distance within which a dense polygon's copy is simplified (5 mm at 2.5 m)."""


def _deep_enough(polygon: BaseGeometry, radius: float) -> BaseGeometry:
    """GEOS's erosion of a non-convex polygon, made conservative: every point at least
    ``radius`` from the boundary. The distance is raised by :data:`ARC_SAFETY` for the
    chords round reflex corners, and by any shortfall (GEOS simplifies its input by up to
    1 % of the distance), plus :data:`OVERSHOOT` of it, until there is none (three rounds at
    most). The shortfall is measured both ways, which together give the distance between
    the two boundaries: the eroded vertices' depths, and the polygon's own vertices'
    distances to the eroded boundary, whose chords may pass closer than their ends. A dense
    polygon is eroded from a simplified copy (see :data:`DENSE_VERTICES`). Parts whose
    interior point is not ``radius`` deep are GEOS artefacts and dropped."""
    boundary = shapely.boundary(polygon)
    depth_of = _BoundaryDistance(boundary)
    corners = shapely.get_coordinates(boundary)
    source = polygon
    if len(corners) > DENSE_VERTICES:
        source = shapely.simplify(polygon, DENSE_SIMPLIFY * radius)
    distance = radius * ARC_SAFETY
    for _ in range(3):
        eroded = shapely.buffer(source, -distance, quad_segs=QUAD_SEGS)
        if eroded.is_empty:
            return Polygon()
        vertices = radius * ARC_SAFETY - depth_of.least(shapely.get_coordinates(eroded), radius * ARC_SAFETY)
        chords = radius - _BoundaryDistance(shapely.boundary(eroded)).least(corners, radius)
        shortfall = max(vertices, chords)
        if shortfall <= 1e-9 * radius:
            break
        distance += shortfall * (1.0 + OVERSHOOT)
    parts = polygons_of(eroded)
    depths = depth_of(shapely.get_coordinates([p.representative_point() for p in parts]))
    kept = [p for p, d in zip(parts, depths, strict=True) if d >= radius * (1.0 - 1e-6)]
    if len(kept) == len(parts):
        return eroded
    return shapely.union_all(kept) if kept else Polygon()


def erode(polygon: BaseGeometry, radius: float) -> BaseGeometry:
    """The field eroded by ``radius`` metres (may be empty).

    GEOS's negative buffer simplifies its input by 1 % of the distance and can fail
    outright: an empty result for a thin hexagon whose inradius exceeds the distance, or a
    spurious inverted sliver for a rhombus eroded just past its inradius. For a convex
    polygon the exact offset (:func:`convex_offset`) decides: nothing when it is empty,
    GEOS's result when that is valid and within 1 % of the exact area (so plans agree with
    a plain ``buffer(-r)`` check) and inside the exact polygon, the exact polygon
    otherwise: never larger than the exact erosion. Other polygons get GEOS's result made conservative
    (:func:`_deep_enough`).
    """
    if polygon.is_empty:
        return Polygon()
    if isinstance(polygon, MultiPolygon):
        return shapely.union_all([erode(part, radius) for part in polygon.geoms])
    if _is_convex(polygon):
        eroded = shapely.buffer(polygon, -radius, quad_segs=QUAD_SEGS)
        exact = convex_offset(np.asarray(shapely.orient_polygons(polygon).exterior.coords)[:-1], radius)
        if len(exact) < 3:
            return Polygon()
        exact_polygon = Polygon(exact)
        if (
            isinstance(eroded, Polygon)
            and eroded.is_valid
            and eroded.area >= 0.99 * signed_area(exact)
            and _inside(np.asarray(eroded.exterior.coords), exact_polygon)
        ):
            return eroded
        return exact_polygon
    return _deep_enough(polygon, radius)


def _inside(points: np.ndarray, polygon: Polygon) -> bool:
    """Whether every point lies in ``polygon`` grown by 1e-9 of its size: GEOS's offset
    can poke a sliver past the exact one."""
    minx, miny, maxx, maxy = polygon.bounds
    grown = shapely.buffer(polygon, 1e-9 * max(maxx - minx, maxy - miny, 1.0), join_style="mitre")
    shapely.prepare(grown)
    return bool(shapely.intersects_xy(grown, points[:, 0], points[:, 1]).all())


def reachable(polygon: BaseGeometry, radius: float) -> BaseGeometry:
    """Morphological opening of the field by a disc of ``radius`` metres."""
    return shapely.buffer(erode(polygon, radius), radius, quad_segs=QUAD_SEGS)


def convex_ring(polygon: BaseGeometry) -> np.ndarray:
    """Counter-clockwise open vertex ring ``(n, 2)`` of a convex polygon, without repeats.

    Returns fewer than three rows when the polygon is degenerate (a point or a segment).
    """
    if polygon.is_empty:
        return np.empty((0, 2))
    if not isinstance(polygon, Polygon):
        polygon = shapely.convex_hull(polygon)
        if not isinstance(polygon, Polygon):
            return np.asarray(shapely.get_coordinates(polygon)).reshape(-1, 2)[:2]
    ring = np.asarray(shapely.orient_polygons(polygon).exterior.coords)[:-1]
    scale = max(float(np.ptp(ring, axis=0).max()), 1.0) if len(ring) else 1.0
    keep = np.linalg.norm(ring - cyclic_previous(ring), axis=1) > 1e-9 * scale
    return ring[keep]


def vertex_count(geometry: BaseGeometry) -> int:
    """Vertices of a polygonal geometry's rings (each ring's closing repeat not counted)."""
    return sum(len(r.coords) - 1 for p in polygons_of(geometry) for r in [p.exterior, *p.interiors])


def simplify_inside(polygon: BaseGeometry, tolerance: float) -> tuple[BaseGeometry, float]:
    """A polygon with fewer vertices that lies inside ``polygon`` (m), and how far (m) at
    most its boundary lies from the polygon's: a polygon without holes simplified
    (Douglas-Peucker) within ``tolerance`` on its own vertices where their chords lie inside
    it (always where it is convex); any other eroded by ``tolerance``, then simplified
    (topology kept) within half of it, which moves no point of a ring further than that
    (``2 tolerance``). ``polygon`` itself (and 0) when neither lies inside it (checked)."""
    if isinstance(polygon, Polygon) and not polygon.interiors:
        own = simplified_ring(polygon, tolerance)
        if _lies_inside(own, polygon):
            return own, tolerance
    # GEOS's plain erosion: the result is checked to lie inside, so it need not be conservative
    inner = shapely.buffer(polygon, -tolerance, quad_segs=QUAD_SEGS)
    simplified = shapely.simplify(inner, tolerance / 2.0, preserve_topology=True)
    return (simplified, 2.0 * tolerance) if _lies_inside(simplified, polygon) else (polygon, 0.0)


def _lies_inside(simplified: BaseGeometry, polygon: BaseGeometry) -> bool:
    return not simplified.is_empty and simplified.is_valid and polygon.covers(simplified)


def simplified_ring(polygon: Polygon, tolerance: float) -> Polygon:
    """``polygon``'s shell simplified on its own vertices within ``tolerance`` (m), either
    side of it (unchecked: it may cross itself): Douglas-Peucker on the ring as two open
    chains between its westmost and eastmost vertices, both kept. GEOS simplifies a closed
    ring and then drops its start vertex too when that lies within ``tolerance`` of its new
    neighbours' chord, which moves the vertices dropped before it up to twice as far
    (0.025 m at 0.023 m on a 2,674-fix track)."""
    ring = shapely.get_coordinates(polygon.exterior)[:-1]
    west, east = sorted((int(np.argmin(ring[:, 0])), int(np.argmax(ring[:, 0]))))
    if west == east:
        return polygon
    chains = (ring[west : east + 1], np.concatenate([ring[east:], ring[: west + 1]]))
    kept = [
        shapely.get_coordinates(shapely.simplify(LineString(chain), tolerance, preserve_topology=False))[:-1]
        for chain in chains
    ]
    vertices = np.concatenate(kept)
    return Polygon(vertices) if len(vertices) >= 3 else polygon


def simplify_outside(polygon: BaseGeometry, tolerance: float) -> BaseGeometry:
    """A polygon with fewer vertices that contains ``polygon`` (m), within ``2 tolerance``
    of it (grown by ``tolerance``, then simplified within half of it); ``polygon`` when not
    (checked)."""
    grown = shapely.buffer(polygon, tolerance, quad_segs=QUAD_SEGS)
    simplified = shapely.simplify(grown, tolerance / 2.0, preserve_topology=True)
    if simplified.is_empty or not simplified.is_valid or not simplified.covers(polygon):
        return polygon
    return simplified
