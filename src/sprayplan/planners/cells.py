"""Coverage of any field: non-convex, with obstacles (holes) and no-spray zones (ENU metres).

Regions, for a footprint of radius ``r`` (an ellipse is first mapped to its inscribed
circle, as in :mod:`.spray`):

- ``F = erode(field, r)`` (holes grown by ``r``): the *free region*, where the vehicle may
  fly, sprayer on or off, without its footprint touching an obstacle or leaving the field;
- ``S = erode(field − no-spray zones, r)`` (within ``F``): where it may fly with the sprayer on;
- ``I = erode(S, r)``: what a sprayed walk along all of ``S``'s boundary leaves dry.

The design is the convex spray planner's, generalised. Every ring of ``∂S`` (outer
boundary and the boundary round every grown obstacle or zone) is flown once, sprayer on:
that wets everything within ``r`` of it, which is all of ``open(target, r)`` outside
``I``. ``I`` is split into monotone cells (:func:`~sprayplan.geometry.decompose.monotone_cells`),
adjacent cells merged where one line direction still crosses their union once, and each
cell is swept by the fewest evenly spaced lines in its own best direction, each line only
as long as its strip needs. A line's segment in a monotone cell lies within ``r`` of the
cell, so inside ``S``; consecutive lines are joined by the shortest path inside ``S``.

Rings and cells are tasks; each can be flown several ways (a cell from any of its four
corners, a ring entered at any point). :func:`~sprayplan.geometry.tour.order_tasks` picks the order
and the ways (exactly for up to nine tasks), with transits as shortest paths inside ``F``
(:class:`~sprayplan.geometry.paths.ShortestPaths`), sprayer off. The decomposition is tried for the
region's dominant edge directions and the fastest plan by the flight-time model is kept.

Pieces of ``F`` that the start's piece cannot reach are planned the same way, each as a
mission of its own that takes off at its point nearest the start.

``pieces`` is the simpler alternative kept for measurement: the same rings, then every
line of one direction across all of ``I``, its pieces flown in sweep order with transits
between them.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LinearRing, LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import nearest_points

from ..errors import FootprintTooLargeError, InputError
from ..geometry.arcs import simplify_arcs
from ..geometry.decompose import monotone_cells, monotone_directions
from ..geometry.footprint import GroundFootprint, apply, apply_points
from ..geometry.paths import ShortestPaths
from ..geometry.polyline import PathBuilder, path_length
from ..geometry.region import erode, overlay, polygons_of
from ..geometry.ring import Ring
from ..geometry.sweep import SweepFrame, even_counts, even_offsets
from ..geometry.tour import Variant, order_tasks
from ..vehicle.flight import Vehicle, flight_time
from .base import PlanRequest, Route
from .common import OBJECTIVES, pick_route, spacing_share

DIRECTIONS = 4
"""Dominant edge directions of the region tried for the decomposition (and for each cell)."""
RING_ENTRY_SEPARATION_M = 0.5
"""Candidate ring entries closer than this to one another are one candidate."""


@dataclass(frozen=True, eq=False)
class Regions:
    """``F``, ``S`` and ``I`` (see the module's text) in the plane where the footprint is a
    circle of ``radius``, for lines at most ``spacing`` apart (``2 radius`` at the widest)."""

    free: BaseGeometry
    spray: BaseGeometry
    inner: BaseGeometry
    radius: float
    spacing: float


def regions(
    field: BaseGeometry, target: BaseGeometry, radius: float, spacing: float | None = None
) -> Regions:
    """The regions of ``field`` and its ``target`` for a footprint of ``radius`` and lines
    ``spacing`` apart (default ``2 radius``): ``I`` is ``S`` eroded by half the spacing."""
    spacing = 2.0 * radius if spacing is None else spacing
    free = erode(field, radius)
    spray = erode(target, radius)
    if not target.equals(field):
        # GEOS simplifies what it erodes by up to 1 % of r, so the two erosions may differ
        # by millimetres: where the sprayer may be on must lie where the vehicle may fly
        inside = overlay(shapely.intersection, spray, free)
        spray = shapely.union_all(polygons_of(inside))
    return Regions(free, spray, erode(spray, spacing / 2.0), radius, spacing)


def dominant_directions(region: BaseGeometry, count: int = DIRECTIONS) -> list[float]:
    """The ``count`` edge directions (rad in ``[0, pi)``) of ``region``'s rings with the most
    total edge length; directions within a microradian are one, represented exactly by its
    longest edge (so that lines stay parallel to the edges they follow)."""
    weights: dict[int, float] = {}
    exact: dict[int, tuple[float, float]] = {}
    for polygon in polygons_of(region):
        for ring in [polygon.exterior, *polygon.interiors]:
            d = np.diff(np.asarray(ring.coords), axis=0)
            lengths = np.hypot(d[:, 0], d[:, 1])
            angles = np.arctan2(d[:, 1], d[:, 0]) % math.pi
            for angle, length in zip(angles, lengths, strict=True):
                key = int(round(angle * 1e6)) % int(round(math.pi * 1e6))
                weights[key] = weights.get(key, 0.0) + float(length)
                if length > exact.get(key, (0.0, 0.0))[0]:
                    exact[key] = (float(length), float(angle))
    ranked = sorted(weights, key=weights.get, reverse=True)
    return [exact[k][1] for k in ranked[:count]] if ranked else [0.0]


def strip_segments(
    cell: BaseGeometry, angle: float, radius: float, spacing: float
) -> tuple[np.ndarray, np.ndarray]:
    """The fewest evenly spaced covering segments of ``cell`` in direction ``angle``, at
    most ``spacing`` apart: ends ``(L, 2)`` at low and high ``u``.

    Strip ``k`` (``|v - c_k| <= spacing / 2``) is covered by the segment ``[u0, u1]`` on
    ``v = c_k`` when every point ``q`` of the cell in it has ``u0 - h <= u_q <= u1 + h``,
    ``h = sqrt(r^2 - (v_q - c_k)^2)``; the bounds are extreme at vertices of the cell
    clipped to the strip. Each end lies within ``r`` of a cell point."""
    frame = SweepFrame((0.0, 0.0), angle)
    uv_cell = shapely.transform(cell, frame.to_frame)
    offsets, strips = _strips(uv_cell, spacing)
    lo, hi = [], []
    pieces = overlay(shapely.intersection, uv_cell, strips)
    for c, piece in zip(offsets, pieces, strict=True):
        points = shapely.get_coordinates(piece)
        if len(points) == 0:
            continue
        low, high = _covering_span(points, c, radius)
        lo.append((low, c))
        hi.append((high, c))
    if not lo:
        return np.empty((0, 2)), np.empty((0, 2))
    return frame.from_frame(np.array(lo)), frame.from_frame(np.array(hi))


def _strips(uv: BaseGeometry, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """The fewest evenly spaced offsets ``c_k`` across ``uv`` (a region in its sweep frame),
    at most ``spacing`` apart (:func:`~sprayplan.geometry.sweep.even_offsets`), and each
    one's strip ``|v - c_k| <= half`` the offsets' spacing (a hair wider), as boxes reaching
    past ``uv`` along ``u``."""
    v = shapely.get_coordinates(uv)[:, 1]
    offsets = even_offsets(float(v.min()), float(v.max()), spacing)
    half = (float(v.max()) - float(v.min())) / len(offsets) / 2.0
    u_min, _, u_max, _ = uv.bounds
    return offsets, shapely.box(u_min - 1.0, offsets - half - 1e-9, u_max + 1.0, offsets + half + 1e-9)


def _covering_span(points: np.ndarray, c: float, radius: float) -> tuple[float, float]:
    """The ``u`` span (low end first) on the line ``v = c`` whose footprints of ``radius``
    reach every point ``(K, 2)`` of its strip: ``u0 - h <= u_q <= u1 + h`` with
    ``h = sqrt(r^2 - (v_q - c)^2)``."""
    reach = np.sqrt(np.maximum(radius * radius - (points[:, 1] - c) ** 2, 0.0))
    u1, u0 = float((points[:, 0] - reach).max()), float((points[:, 0] + reach).min())
    return min(u0, u1), max(u0, u1)


@dataclass(frozen=True, eq=False)
class Cell:
    polygon: Polygon
    angle: float
    lo: np.ndarray
    hi: np.ndarray

    @property
    def lines(self) -> int:
        return len(self.lo)

    @property
    def line_length(self) -> float:
        return float(np.linalg.norm(self.hi - self.lo, axis=1).sum())


def _cell(polygon: Polygon, angle: float, radius: float, spacing: float) -> Cell:
    return Cell(polygon, angle, *strip_segments(polygon, angle, radius, spacing))


def _best_cell(
    polygon: Polygon, angles: list[float], radius: float, spacing: float, monotone: np.ndarray
) -> Cell:
    """The cell swept in its best direction: fewest lines, then least line length, among the
    directions of ``angles`` it is ``monotone`` in (booleans, one per direction: a cell of a
    decomposition counts as monotone in its direction, whatever its micrometre wiggles)."""
    if not monotone.any():
        raise ValueError("the cell is monotone in none of the directions")
    counts = _line_counts(shapely.get_coordinates(polygon), angles, spacing)
    fewest = counts[monotone].min()  # the line count needs only the cell's width
    options = [
        _cell(polygon, a, radius, spacing)
        for a, count, ok in zip(angles, counts, monotone, strict=True)
        if ok and count == fewest
    ]
    return min(options, key=lambda c: c.line_length)


def _line_counts(xy: np.ndarray, angles: list[float], spacing: float) -> np.ndarray:
    """Lines :func:`strip_segments` gives a cell of vertices ``xy`` in each direction of
    ``angles``."""
    v = np.stack([SweepFrame((0.0, 0.0), a).to_frame(xy)[:, 1] for a in angles])
    return even_counts(v.max(axis=1) - v.min(axis=1), spacing)


def _touching(a: Polygon, b: Polygon) -> float:
    """Length (m) of the boundary two cells share."""
    if not a.envelope.intersects(b.envelope):
        return 0.0
    return float(shapely.intersection(a.boundary, b.boundary).length)


def cells_of(
    inner: BaseGeometry, angle: float, angles: list[float], radius: float, spacing: float | None = None
) -> list[Cell]:
    """Monotone cells of ``inner`` for the decomposition direction ``angle``, each swept in
    its best direction of ``angles``; two touching cells are merged, longest contact first,
    while their union is monotone in some direction of ``angles`` and needs no more lines
    than the two apart."""
    order = [angle, *[a for a in angles if a != angle]]
    spacing = 2.0 * radius if spacing is None else spacing
    own = np.arange(len(order)) == 0  # a cell is monotone in its decomposition's direction
    cells = [
        _best_cell(p, order, radius, spacing, own | monotone_directions(p, order))
        for p in monotone_cells(inner, angle)
    ]
    contact = {
        (i, j): _touching(cells[i].polygon, cells[j].polygon)
        for i in range(len(cells))
        for j in range(i + 1, len(cells))
    }
    alive = set(range(len(cells)))
    while True:
        for (i, j), _ in sorted(contact.items(), key=lambda item: -item[1]):
            if contact[(i, j)] <= 1e-6 * radius:
                break
            try:
                union = shapely.union_all([cells[i].polygon, cells[j].polygon])
            except shapely.errors.GEOSException:  # GEOS cannot node them: keep the two apart
                union = None
            monotone = (
                monotone_directions(union, order)
                if isinstance(union, Polygon)
                else np.zeros(len(order), bool)
            )
            if not monotone.any():
                contact[(i, j)] = 0.0
                continue
            merged = _best_cell(union, order, radius, spacing, monotone)
            if merged.lines > cells[i].lines + cells[j].lines:
                contact[(i, j)] = 0.0
                continue
            cells.append(merged)
            k = len(cells) - 1
            alive -= {i, j}
            contact = {pair: c for pair, c in contact.items() if i not in pair and j not in pair}
            for m in alive:
                contact[(m, k)] = _touching(cells[m].polygon, merged.polygon)
            alive.add(k)
            break
        else:
            break
        if not contact or max(contact.values()) <= 1e-6 * radius:
            break
    return [cells[k] for k in sorted(alive)]


@dataclass(frozen=True, eq=False)
class Leg:
    """A stretch of a route: ``points`` flown in order, sprayer on or off."""

    points: np.ndarray
    spray: bool


@dataclass(frozen=True, eq=False)
class Task:
    """A ring or a cell and the ways to fly it: variant ``k`` enters at ``entries[k]``,
    leaves at ``exits[k]`` and flies ``legs[k]``."""

    entries: np.ndarray
    exits: np.ndarray
    legs: list[list[Leg]]
    kind: str


LINK_TOLERANCE = 0.005
"""How far (x radius) the vertices standing for an arc of ``S`` or ``F`` in the shortest
paths may lie from it (:func:`~sprayplan.geometry.arcs.coarse_ring`): a transit round an
arc is then at most a few times this longer, and far fewer vertices make it fast."""


class Links:
    """Shortest paths inside ``S`` (sprayed joins) and ``F`` (dry transits), made once per
    piece and shared by every direction and design (one when ``S`` is ``F``)."""

    def __init__(self, reg: Regions) -> None:
        tolerance = LINK_TOLERANCE * reg.radius
        self.free = ShortestPaths(reg.free, tolerance)
        self.spray = self.free if reg.spray.equals(reg.free) else ShortestPaths(reg.spray, tolerance)

    def joins(self, a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
        """Paths from each ``a[i]`` to ``b[i]`` inside ``S`` (through ``F`` where ``S`` does
        not join them)."""
        found = self.spray.paths(a, b)
        pairs = zip(a, b, found, strict=True)
        return [self.free.path(p, q) if path is None else path for p, q, path in pairs]

    def transits(self, a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
        """Dry paths inside ``F`` from each ``a[i]`` to ``b[i]``; ``ValueError`` where none
        exists."""
        found = self.free.paths(a, b)
        if any(path is None for path in found):
            raise ValueError("no path inside the free region joins these points")
        return found


def cell_task(cell: Cell, links: Links) -> Task:
    """The cell's lines flown back and forth, from either side and either end.

    Whatever the way, consecutive lines are joined at their low ends or at their high ends,
    so the ``2 (L - 1)`` joins are found once (those in sight of each other at once)."""
    count = cell.lines
    sides = np.stack([cell.lo, cell.hi])  # (2, L, 2)
    joins: dict[tuple[int, int], np.ndarray] = {}
    if count > 1:
        found = links.joins(sides[:, :-1].reshape(-1, 2), sides[:, 1:].reshape(-1, 2))
        for flat, path in enumerate(found):
            joins[divmod(flat, count - 1)] = path[1:-1]
    entries, exits, legs = [], [], []
    for reverse in (False, True):
        for first_forward in (True, False):
            order = range(count - 1, -1, -1) if reverse else range(count)
            forward = first_forward
            points: list[np.ndarray] = []
            previous = None
            for k in order:
                a, b = (cell.lo[k], cell.hi[k]) if forward else (cell.hi[k], cell.lo[k])
                if previous is not None:
                    side = 0 if forward else 1  # the side this line starts at, where the last ended
                    between = joins[(side, min(previous, k))]
                    points.extend(between if k > previous else between[::-1])
                points.extend([a, b])
                previous = k
                forward = not forward
            entries.append(points[0])
            exits.append(points[-1])
            legs.append([Leg(np.array(points), True)])
    return Task(np.array(entries), np.array(exits), legs, "cell")


def _rings_of(region: BaseGeometry) -> list[Ring]:
    """Every boundary ring of ``region``, walked with the region on the left."""
    rings = []
    for polygon in polygons_of(shapely.orient_polygons(region)):
        for ring in [polygon.exterior, *polygon.interiors]:
            xy = np.asarray(ring.coords)[:-1]
            if len(xy) >= 2:
                rings.append(Ring(xy))
    return rings


def _route(
    tasks: list[Task], links: Links, start: np.ndarray, end: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The tasks in their best order and ways, joined by dry transits inside ``F``."""
    points = [start, end]
    index: list[list[tuple[int, int]]] = []
    for task in tasks:
        rows = []
        for entry, exit_ in zip(task.entries, task.exits, strict=True):
            points.extend([entry, exit_])
            rows.append((len(points) - 2, len(points) - 1))
        index.append(rows)
    table, inverse = np.unique(np.round(np.array(points), 9), axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    distance = links.free.pairwise(table)[np.ix_(inverse, inverse)]
    variants = [
        [Variant(e, x, sum(path_length(leg.points) for leg in task.legs[k])) for k, (e, x) in enumerate(rows)]
        for task, rows in zip(tasks, index, strict=True)
    ]
    order, _ = order_tasks(variants, np.where(np.isfinite(distance), distance, 1e12), 0, 1)
    stops = [(tasks[t].entries[v], tasks[t].exits[v], tasks[t].legs[v]) for t, v in order]
    return _flown(links, start, end, stops)


def _flown(
    links: Links, start: np.ndarray, end: np.ndarray, stops: list[tuple[np.ndarray, np.ndarray, list[Leg]]]
) -> tuple[np.ndarray, np.ndarray]:
    """From ``start`` to each stop's entry, its legs to its exit, and on to ``end``: the
    dry transits between them inside ``F``, found together."""
    entries = np.array([entry for entry, _, _ in stops] + [end])
    exits = np.array([start] + [exit_ for _, exit_, _ in stops])
    transits = links.transits(exits, entries)
    path = PathBuilder(start)
    for transit, (_, _, legs) in zip(transits, stops, strict=False):
        path.extend(transit[1:], spray=False)
        for leg in legs:
            path.extend(leg.points, spray=leg.spray)
    path.extend(transits[-1][1:], spray=False)
    return path.build()


RING_NEIGHBOURS = 8
"""A ring is entered where it comes closest to at most this many other tasks (rings or
cells), the nearest ones: a route passes from a ring to one of its neighbours, and fewer
ways to fly each ring keep the order search fast on fields with many obstacles."""


class RingTasks:
    """The rings of ``∂S`` of one piece as tasks, for every candidate route of the piece:
    what does not depend on the route (the rings, how close each comes to the others, the
    ring point nearest a given point, the loop round a ring from a given point) is found
    once and kept."""

    def __init__(self, spray: BaseGeometry) -> None:
        self.rings = _rings_of(spray)
        self._lines = [LinearRing(r.vertices) for r in self.rings]
        self._others = [
            [line for j, line in enumerate(self._lines) if j != k] for k in range(len(self._lines))
        ]
        self._gaps = [
            [float(self._lines[k].distance(o)) for o in others] for k, others in enumerate(self._others)
        ]
        self._toward: dict[tuple[int, int], np.ndarray] = {}
        self._feet: dict[tuple[int, bytes], tuple[float, np.ndarray]] = {}
        self._loops: dict[tuple[int, float], np.ndarray] = {}

    def tasks(self, near: np.ndarray, groups: list[np.ndarray]) -> list[Task]:
        """A task per ring, entered where it comes closest to each point of ``near``, and to
        the nearest :data:`RING_NEIGHBOURS` of the other rings and of ``groups`` (the ends of
        another task), at the ring's point nearest a ring or a group's point nearest the
        ring."""
        points = np.vstack(groups) if groups else np.empty((0, 2))
        bounds = np.cumsum([0, *(len(g) for g in groups)])
        tasks = []
        for k in range(len(self.rings)):
            gaps = shapely.distance(self._lines[k], shapely.points(points))
            found = [(gap, j) for j, gap in enumerate(self._gaps[k])]
            found += [
                (float(gaps[lo:hi].min()), -1 - j) for j, (lo, hi) in enumerate(itertools.pairwise(bounds))
            ]
            closest = []
            for _, j in sorted(found)[:RING_NEIGHBOURS]:
                if j >= 0:
                    closest.append(self._nearest_to_ring(k, j))
                else:
                    lo = bounds[-1 - j]
                    closest.append(points[lo + int(np.argmin(gaps[lo : bounds[-j]]))])
            tasks.append(self._task(k, np.vstack([near, *closest]) if closest else near))
        return tasks

    def _nearest_to_ring(self, k: int, other: int) -> np.ndarray:
        """The point of ring ``k`` nearest the ``other``-th of the rest."""
        if (k, other) not in self._toward:
            point = nearest_points(self._lines[k], self._others[k][other])[0].coords[0]
            self._toward[(k, other)] = np.asarray(point)
        return self._toward[(k, other)]

    def _task(self, k: int, near: np.ndarray) -> Task:
        """Once round ring ``k``, sprayer on, entered (and left) at the ring points nearest
        each of ``near``."""
        ring = self.rings[k]
        keys = [(k, point.tobytes()) for point in near]
        missing = {key: point for key, point in zip(keys, near, strict=True) if key not in self._feet}
        if missing:
            found = ring.nearest_many(np.array(list(missing.values())))
            self._feet.update({key: (float(s), foot) for key, s, foot in zip(missing, *found, strict=True)})
        chosen: list[tuple[float, np.ndarray]] = []
        feet = np.empty((0, 2))
        for key in keys:
            s, foot = self._feet[key]
            if not len(feet) or np.hypot(*(feet - foot).T).min() > RING_ENTRY_SEPARATION_M:
                chosen.append((s, foot))
                feet = np.vstack([feet, foot])
        legs = []
        for s, foot in chosen:
            if (k, s) not in self._loops:
                loop = np.vstack([foot, ring.walk(s, None, True), foot])
                loop.setflags(write=False)
                self._loops[(k, s)] = loop
            legs.append([Leg(self._loops[(k, s)], True)])
        entries = np.array([f for _, f in chosen])
        return Task(entries, entries, legs, "ring")


SPLIT_PIECE_MIN = 0.01
"""Pieces of a cut line shorter than this many footprint radii are dropped (they wet next
to nothing that the rest does not)."""


def _lines_inside(cell: Cell, inside: BaseGeometry, radius: float) -> list[Cell]:
    """The cell's lines cut back to their stretches inside ``S`` (``inside``, prepared): a
    covering segment may overhang its chord by up to ``r`` to wet the strip's corners, which
    in a non-convex cell can cross a dent of ``S``, and a line may run past a grown
    obstacle. The cell keeps, of each cut line, the stretch running furthest through it;
    every other stretch becomes a cell of one line of its own (flown as a task like any
    other), so that no part of a strip is left dry."""
    if not cell.lines:
        return [cell]
    lines = shapely.linestrings(np.stack([cell.lo, cell.hi], axis=1))
    outside = np.flatnonzero(~shapely.covers(inside, lines))
    if not len(outside):
        return [cell]
    keep = np.ones(cell.lines, bool)
    lo, hi = cell.lo.copy(), cell.hi.copy()
    extra = []
    for k in outside:
        clipped = shapely.intersection(lines[k], inside)
        parts = [
            g
            for g in getattr(clipped, "geoms", [clipped])
            if isinstance(g, LineString) and g.length > SPLIT_PIECE_MIN * radius
        ]
        if not parts:  # nothing of it worth flying lies inside
            keep[k] = False
            continue
        parts.sort(key=lambda g: -g.intersection(cell.polygon).length)
        direction = cell.hi[k] - cell.lo[k]
        ends = []
        for part in parts:
            kept = shapely.get_coordinates(part)
            along = (kept - cell.lo[k]) @ direction
            ends.append((kept[np.argmin(along)], kept[np.argmax(along)]))
        lo[k], hi[k] = ends[0]
        extra += [Cell(cell.polygon, cell.angle, a[None], b[None]) for a, b in ends[1:]]
    return [Cell(cell.polygon, cell.angle, lo[keep], hi[keep]), *extra]


def cells_routes(reg: Regions, links: Links, rings: RingTasks, start, end, angles: list[float] | None = None):
    """Ring-and-cells routes of one piece of the free region, one per decomposition
    direction: ``(points, spray, details)`` in the plane."""
    angles = angles or dominant_directions(reg.inner if not reg.inner.is_empty else reg.spray)
    core = shapely.buffer(reg.spray, -1e-7, quad_segs=1)  # cut ends stay strictly inside
    shapely.prepare(core)
    for angle in angles:
        cells = cells_of(reg.inner, angle, angles, reg.radius, reg.spacing) if not reg.inner.is_empty else []
        cells = [piece for c in cells for piece in _lines_inside(c, core, reg.radius)]
        swept = [cell_task(c, links) for c in cells if c.lines]
        groups = [np.vstack([t.entries, t.exits]) for t in swept]
        tasks = rings.tasks(np.vstack([start, end]), groups) + swept
        points, spray = _route(tasks, links, start, end)
        details = {
            "design": "cells",
            "direction": angle,
            "cells": len(cells),
            "rings": len(tasks) - len(cells),
            "lines": int(sum(c.lines for c in cells)),
            "cell_directions": [c.angle for c in cells],
        }
        yield points, spray, details


def pieces_routes(
    reg: Regions, links: Links, rings: RingTasks, start, end, angles: list[float] | None = None
):
    """The rings, then one direction's lines over all of ``I`` in sweep order: ``(points,
    spray, details)`` in the plane."""
    angles = angles or dominant_directions(reg.inner if not reg.inner.is_empty else reg.spray)
    inside = shapely.buffer(reg.spray, 1e-7, quad_segs=1)
    for angle in angles:
        lines = _line_pieces(reg, angle, inside) if not reg.inner.is_empty else []
        ring_tasks = rings.tasks(
            np.vstack([start, end]), [np.array(piece) for line in lines for piece in line]
        )
        for reverse in (False, True):
            stops = [
                (ring.entries[0], ring.exits[0], ring.legs[0]) for ring in _nearest_first(ring_tasks, start)
            ]
            forward = True
            for line in lines[::-1] if reverse else lines:
                for a, b in line if forward else [(b, a) for a, b in line[::-1]]:
                    stops.append((a, b, [Leg(b[None], True)]))
                forward = not forward
            yield (
                *_flown(links, start, end, stops),
                {
                    "design": "pieces",
                    "direction": angle,
                    "lines": len(lines),
                    "pieces": sum(len(line) for line in lines),
                },
            )


def _nearest_first(rings: list[Task], here: np.ndarray) -> list[Task]:
    """Rings re-entered at the candidate nearest the previous exit, nearest ring first."""
    left = list(rings)
    ordered = []
    while left:
        best = min(left, key=lambda t: np.min(np.linalg.norm(t.entries - here, axis=1)))
        k = int(np.argmin(np.linalg.norm(best.entries - here, axis=1)))
        ordered.append(Task(best.entries[k : k + 1], best.exits[k : k + 1], [best.legs[k]], best.kind))
        here = best.exits[k]
        left.remove(best)
    return ordered


def _line_pieces(
    reg: Regions, angle: float, inside: BaseGeometry
) -> list[list[tuple[np.ndarray, np.ndarray]]]:
    """For each line across ``I``: its pieces ``(low-u end, high-u end)`` in ascending ``u``,
    each covering its strip component of ``I`` and clipped to ``S``."""
    frame = SweepFrame((0.0, 0.0), angle)
    uv = shapely.transform(reg.inner, frame.to_frame)
    offsets, strips = _strips(uv, reg.spacing)
    result = []
    for c, piece in zip(offsets, shapely.intersection(uv, strips), strict=True):
        line = []
        for component in polygons_of(piece):
            low, high = _covering_span(shapely.get_coordinates(component), c, reg.radius)
            a, b = frame.from_frame(np.array([[low, c], [high, c]]))
            segment = LineString([a, b]) if np.hypot(*(b - a)) > 1e-9 else Point(a)
            for a_end, b_end in _parts_inside(segment, inside):
                # ``inside`` is S grown by a hair, and S may stick out of F by as much: an end
                # 1e-7 m outside F can be joined to nothing
                line.append((_inside_point(reg.free, a_end), _inside_point(reg.free, b_end)))
        line.sort(key=lambda ab: float(frame.to_frame(ab[0])[0]))
        if line:
            result.append(line)
    return result


def _parts_inside(segment: BaseGeometry, inside: BaseGeometry) -> list[tuple[np.ndarray, np.ndarray]]:
    if inside.covers(segment):
        xy = shapely.get_coordinates(segment)
        return [(xy[0], xy[-1])]
    parts = []
    for piece in getattr(
        shapely.intersection(segment, inside), "geoms", [shapely.intersection(segment, inside)]
    ):
        xy = shapely.get_coordinates(piece)
        if len(xy):
            parts.append((xy[0], xy[-1]))
    return parts


ROUTES = {"cells": cells_routes, "pieces": pieces_routes}
ARC_TOLERANCE_M = 0.1
"""How far (m) outside an arc of the eroded boundary its fewer, longer legs may pass by
default: below the autopilot's tracking error, so the footprint loses nothing that matters."""
ARC_LEG_M = 1.0
"""Legs up to this long (m, in the plane) count as chords of an arc."""
ARC_SLACK_M = 1e-6
"""Relative slack (x radius) on the regions the simplified legs must lie in, for rounding."""
DESIGNS = ("best", *ROUTES)
"""``best`` tries both route designs and keeps the faster (see :func:`plan_general`)."""


@dataclass(frozen=True)
class _Plane:
    to_plane: np.ndarray
    from_plane: np.ndarray
    radius: float
    heading: float | None
    angles: list[float] | None  # line directions in the plane; None: the region's own


def _planes(request: PlanRequest, footprint: GroundFootprint) -> list[_Plane]:
    """The circle plane, or for an ellipse one plane per candidate heading (the long axis
    across lines parallel to one of the field's dominant edge directions)."""
    if footprint.is_circle:
        return [_Plane(np.eye(2), np.eye(2), footprint.semi_x, None, None)]
    planes = []
    for angle in dominant_directions(request.field.polygon):
        heading = angle + math.pi / 2.0 if footprint.semi_x > footprint.semi_y else angle
        oriented = GroundFootprint(footprint.semi_x, footprint.semi_y, heading % (2.0 * math.pi))
        t = oriented.to_circle_matrix()
        d = t @ np.array([math.cos(angle), math.sin(angle)])
        planes.append(
            _Plane(
                t,
                np.linalg.inv(t),
                oriented.inscribed_radius,
                oriented.heading,
                [math.atan2(d[1], d[0]) % math.pi],
            )
        )
    return planes


def _pieces_of(reg: Regions) -> list[Regions]:
    """The regions split by piece of ``F`` (only pieces with something to spray)."""
    free_parts = polygons_of(reg.free)
    spray_parts = polygons_of(reg.spray)
    inner_parts = polygons_of(reg.inner)

    def owner(part: Polygon, candidates: list[Polygon]) -> int:
        point = part.representative_point()
        return int(np.argmin([c.distance(point) for c in candidates]))

    spray_owner = [owner(p, free_parts) for p in spray_parts]
    inner_owner = [spray_owner[owner(p, spray_parts)] for p in inner_parts]
    pieces = []
    for k, free in enumerate(free_parts):
        sprays = [p for p, o in zip(spray_parts, spray_owner, strict=True) if o == k]
        if not sprays:
            continue
        inners = [p for p, o in zip(inner_parts, inner_owner, strict=True) if o == k]
        pieces.append(
            Regions(
                free,
                shapely.union_all(sprays),
                shapely.union_all(inners) if inners else Polygon(),
                reg.radius,
                reg.spacing,
            )
        )
    return pieces


def _inside_point(region: BaseGeometry, point: np.ndarray) -> np.ndarray:
    """``point`` if the region holds it, else the region's point nearest it."""
    if region.covers(Point(point)):
        return point
    return np.asarray(nearest_points(region, Point(point))[0].coords[0])


def _best(
    piece: Regions,
    design: str,
    plane: _Plane,
    start: np.ndarray,
    end: np.ndarray,
    vehicle: Vehicle,
    altitude: float,
    arc_tolerance: float,
    objective: str,
) -> tuple[float, float, np.ndarray, np.ndarray, dict]:
    """The best route of one piece by ``objective`` (as :func:`~.common.pick_route` picks),
    with its time (s) and length (m) on the ground; its arcs flown as fewer legs
    (:func:`~sprayplan.geometry.arcs.simplify_arcs`, within ``arc_tolerance`` metres)."""
    s_in, e_in = _inside_point(piece.free, start), _inside_point(piece.free, end)
    found = []
    designs = list(ROUTES) if design == "best" else [design]
    links, rings = Links(piece), RingTasks(piece.spray)
    routes = (
        route for name in designs for route in ROUTES[name](piece, links, rings, s_in, e_in, plane.angles)
    )
    spraying = shapely.buffer(piece.spray, ARC_SLACK_M * plane.radius, quad_segs=2)
    flying = shapely.buffer(piece.free, ARC_SLACK_M * plane.radius, quad_segs=2)
    simplified: dict = {}  # the routes fly the same arcs round the piece's rings
    for points, spray, details in routes:
        if arc_tolerance > 0:
            points, spray, _ = simplify_arcs(
                points, spray, np.zeros(len(points)), arc_tolerance, spraying, flying, ARC_LEG_M, simplified
            )
        if not np.array_equal(s_in, start):
            points, spray = np.vstack([start, points]), np.concatenate([[False], spray])
        if not np.array_equal(e_in, end):
            points, spray = np.vstack([points, end]), np.concatenate([spray, [False]])
        real = apply_points(plane.from_plane, points)
        found.append((flight_time(real, vehicle, altitude).total, path_length(real), real, spray, details))
    return pick_route(found, objective)


def plan_general(
    request: PlanRequest,
    design: str = "best",
    arc_tolerance: float = ARC_TOLERANCE_M,
    objective: str = "time",
) -> Route:
    """Coverage of any field by the ring-and-cells design or the ``pieces`` alternative,
    whichever flies faster (by ``objective`` ``length``: is shorter; ``design`` forces one);
    pieces of the free region the start cannot reach come back as ``Route.pieces``. Arcs
    round obstacles and reflex corners are flown as fewer, longer legs within
    ``arc_tolerance`` metres outside them (0: as drawn)."""
    if design not in DESIGNS:
        raise InputError(f"design must be one of {', '.join(DESIGNS)}, got {design!r}")
    if not (math.isfinite(arc_tolerance) and arc_tolerance >= 0):
        raise InputError(f"arc tolerance must be a number of metres >= 0, got {arc_tolerance!r}")
    footprint = request.footprint or GroundFootprint.circle(request.radius)
    share = spacing_share(request, footprint)
    best = None
    for plane in _planes(request, footprint):
        field = apply(plane.to_plane, request.field.polygon)
        target = apply(plane.to_plane, request.field.target)
        pieces = _pieces_of(regions(field, target, plane.radius, 2.0 * share * plane.radius))
        if not pieces:
            continue
        s, e = apply_points(plane.to_plane, np.vstack([request.start, request.end]))
        home = int(np.argmin([p.free.distance(Point(s)) for p in pieces]))
        tolerance = arc_tolerance * plane.radius / request.radius  # metres in the plane
        main = _best(
            pieces[home], design, plane, s, e, request.vehicle, request.altitude, tolerance, objective
        )
        others = []
        for k, piece in enumerate(pieces):
            if k != home:
                entry = _inside_point(piece.free, s)
                others.append(
                    _best(
                        piece,
                        design,
                        plane,
                        entry,
                        entry,
                        request.vehicle,
                        request.altitude,
                        tolerance,
                        objective,
                    )
                )
        rank = OBJECTIVES.index(objective)  # the time or the length of each found route
        total = main[rank] + sum(o[rank] for o in others)
        if best is None or total < best[0]:
            best = (total, plane, main, others)
    if best is None:
        raise FootprintTooLargeError(
            request.radius,
            request.radius,
            "nothing to spray is left once the field is eroded by the footprint",
        )
    _, plane, main, others = best
    flown = (
        footprint
        if plane.heading is None
        else GroundFootprint(footprint.semi_x, footprint.semi_y, plane.heading)
    )

    def route(found, notes=()) -> Route:
        _, _, real, spray, details = found
        details = dict(details)
        if plane.heading is not None:
            details["heading"] = plane.heading
        return Route(real, spray, tuple(notes), details, None, flown)

    notes = []
    if others:
        notes.append(
            f"the free region has {len(others) + 1} pieces and {len(others)} cannot be reached from "
            "the start without leaving it: each is planned as its own mission (plan.pieces), "
            "taking off at its point nearest the start"
        )
    result = route(main, notes)
    waypoints = result.waypoints.copy()
    waypoints[0], waypoints[-1] = request.start, request.end  # exact despite the round trip through the plane
    return Route(
        waypoints, result.spray, result.notes, result.details, None, flown, tuple(route(o) for o in others)
    )
