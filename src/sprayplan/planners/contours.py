"""Contour rings on a convex field: rings inside the headland ring, then lines over what
they leave (ENU metres in the plane where the footprint is a circle of radius ``r``).

The headland ring runs on ``M'``'s frontier. Ring ``j`` runs on ``M'`` offset inwards by
the sum of the steps before it, each step at most the line spacing ``s``: a ring wets a
band ``r`` wide either side, so two rings ``d`` apart wet all between them along their
edges when ``d <= 2 r``; at a corner of interior angle ``a`` the point on the bisector
between the two rings' vertices is at most ``r`` from one of them only when
``d <= r (1 + sin(a / 2))``, so each step is the smaller of ``s`` and that for the sharpest
corner of the rings either side of it (an edge that vanishes on the way in merges two
corners into a sharper one). Inside the last ring, what its band does not reach,
``erode(last, r)``, is swept by lines (spread over ``erode(last, s / 2)``, as the spray
planner spreads its lines inside the headland ring), unless nothing is left.

A route flies the rings from the outside in and then the lines, or the lines and then the
rings from the inside out, each ring once round from where the last one was left (its
point nearest), the steps between rings and the legs to and from the lines with the
sprayer off; or it splits the frontier ring, leaving it at a cut for the inner rings and
the lines and coming back there to fly the rest, so that the way in and the way back out
cross the rings mid-edge instead of along a corner's bisector. Such a route leaves each
inner ring open at the cut, entering it ahead of its point nearest the cut and leaving it
as far behind, on a diagonal from the last, as far as the excursion still wets all of
``M''`` that the closed rings wet (measured on the buffers' polygons, the opening found by
bisection): where the rings' far sides or the diagonals wet what the left-out arcs did
(a field not much wider than its rings), that saves most of the steps in. Split, the
headland ring alone (no inner ring) is cut at its point nearest the middle of ``M''`` or at
either end of ``M''``'s length, for the lines, or for a *spike*: one straight leg from the
cut towards the middle of ``M''``, as short as its footprint wets all of ``M''`` (exactly,
see :func:`_spike_tip`), and straight back. Where ``M''`` lies within a footprint's width of
one line from the cut (a field little deeper than ``2 r``) the frontier and the spike are
the whole route, where lines would cost their joins and the way back from the last.

``k`` inner rings then lines is the *hybrid*; as many rings as fit, the *contour* design.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import shapely

from ..geometry.calipers import min_width_edge
from ..geometry.coverage import sprayed_region
from ..geometry.polyline import cyclic_next, cyclic_previous, drop_zero_segments, signed_area
from ..geometry.region import QUAD_SEGS, convex_offset, overlay
from ..geometry.ring import Ring
from ..geometry.sweep import even_covering_lines
from ..vehicle.flight import Vehicle, flight_times
from .common import passes, sweep_variants

HYBRID_RINGS = (1, 2)
"""Inner ring counts tried for the hybrid design, besides as many as fit (the contour design)."""
MAX_RING_POINTS = 20_000
"""Most vertices the contour design's rings may hold together (a large field of many edges
would otherwise give routes too long to time)."""


def corner_step(ring: np.ndarray, radius: float) -> float:
    """The widest step inwards (m) from the convex counter-clockwise ``ring`` whose offset
    ring leaves no point between them farther than ``radius`` from both, at its sharpest
    corner: ``r (1 + sin(a / 2))``."""
    before = ring - cyclic_previous(ring)
    after = cyclic_next(ring) - ring
    turn = np.arctan2(
        before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0], np.einsum("ij,ij->i", before, after)
    )
    sharpest = math.pi - float(np.max(np.abs(turn)))  # interior angle
    return radius * (1.0 + math.sin(sharpest / 2.0))


def inner_rings(m1: np.ndarray, radius: float, spacing: float) -> list[np.ndarray]:
    """Rings inside ``m1`` (``M'``'s frontier), each at most ``spacing`` and at most
    :func:`corner_step` of either ring inside the last, while one fits."""
    rings = []
    outer = np.asarray(m1, float)
    tiny = 1e-9 * max(float(np.ptp(outer, axis=0).max()), 1.0) ** 2
    while True:
        step = min(spacing, corner_step(outer, radius))
        inner = convex_offset(outer, step)
        for _ in range(8):  # the inner ring's own sharpest corner bounds the step too
            if len(inner) < 3 or corner_step(inner, radius) >= step * (1.0 - 1e-9):
                break
            step = corner_step(inner, radius)
            inner = convex_offset(outer, step)
        if len(inner) < 3 or abs(signed_area(inner)) <= tiny:
            break
        rings.append(inner)
        outer = inner
    return rings


def _lines(last: np.ndarray, radius: float, spacing: float, angle: float):
    """The lines over what the ring ``last`` leaves, in direction ``angle``: ends at low and
    high ``u``, or ``None`` when its band reaches everything inside it."""
    cover = convex_offset(last, radius)
    place = convex_offset(last, spacing / 2.0)
    if len(cover) < 3 or len(place) < 3:
        return None
    lo, hi, _, _ = even_covering_lines(place, np.array([angle]), radius, spacing, cover)
    return lo, hi


def _ring_blocks(rings: list[Ring], here: np.ndarray) -> dict[bool, tuple[np.ndarray, np.ndarray]]:
    """Each ring once round, entered at its point nearest where the path is (``here``, then
    each ring's entry), for both ring directions (``ccw`` keys): points ``(m, 2)`` from the
    first entry, and ``sprayed[i]`` for the step from point ``i`` to the next (``(m,)``;
    the step onto the next ring, and onto what follows the last, off)."""
    entries = []  # (arc length, point) where each ring is entered
    for ring in rings:
        entries.append(ring.nearest(here))
        here = entries[-1][1]
    blocks = {}
    for ccw in (True, False):
        points, sprayed = [], []
        for ring, (s_entry, entry) in zip(rings, entries, strict=True):
            loop = np.vstack([entry, ring.walk(s_entry, None, ccw), entry])
            points.append(loop)
            sprayed.append(np.append(np.ones(len(loop) - 1, bool), False))
        blocks[ccw] = (np.concatenate(points), np.concatenate(sprayed))
    return blocks


OPENING_SEARCH_STEPS = 7
"""Halvings of the search for how far the inner rings may be left open at the cut."""
OPENING_SLACK = 1e-6
"""Share of ``M''`` an opening may leave dry that the unopened rings wet (the buffers that
measure it are polygons within 0.1 % of ``r`` of the discs)."""


def _splits(
    rings: list[Ring], here: np.ndarray, last: np.ndarray, m2: np.ndarray, radius: float
) -> list[tuple[dict[bool, tuple], np.ndarray | None]]:
    """The frontier split for the inner rings (:func:`_split_blocks`); without inner rings,
    split at each of :func:`_headland_cuts`, each with the tip of the spike from its cut
    that wets ``M''`` (the convex ``m2``; :func:`_spike_tip`, ``None`` where none does or
    there are inner rings)."""
    inner = shapely.Polygon(m2) if len(m2) >= 3 else shapely.Polygon()
    if len(rings) > 1:
        following = cyclic_next(last)
        k = int(np.argmax(np.hypot(*(following - last).T)))
        cut = rings[0].nearest(0.5 * (last[k] + following[k]))
        return [(_split_blocks(rings, here, cut, inner, radius), None)]
    field = shapely.Polygon(rings[0].vertices)
    return [
        (_split_blocks(rings, here, cut, inner, radius), _spike_tip(inner, cut[1], field, radius))
        for cut in _headland_cuts(rings[0], inner, radius)
    ]


def _headland_cuts(front: Ring, inner: shapely.Geometry, radius: float) -> list[tuple[float, np.ndarray]]:
    """Where to split the headland ring ``front`` when no inner ring fits (arc lengths and
    points): its point nearest the middle of ``M''`` (``inner``), and the two ends of the
    line through that middle along ``M''``'s length (across its thinnest width), where a
    spike or one line over a long ``M''`` starts."""
    middle = _middle(inner, front.vertices)
    cuts = [front.nearest(middle)]
    hull = shapely.convex_hull(inner)
    if isinstance(hull, shapely.Polygon) and hull.area > 0.0:
        ring = np.asarray(shapely.orient_polygons(hull).exterior.coords)[:-1]
        edge, _ = min_width_edge(ring)
        along = cyclic_next(ring)[edge] - ring[edge]
        reach = 2.0 * float(np.ptp(front.vertices, axis=0).max()) / float(np.hypot(*along))
        chord = shapely.intersection(
            shapely.Polygon(front.vertices),
            shapely.linestrings([middle - reach * along, middle + reach * along]),
        )
        ends = shapely.get_coordinates(chord)
        if len(ends):
            order = (ends - middle) @ along
            cuts += [front.nearest(ends[np.argmin(order)]), front.nearest(ends[np.argmax(order)])]
    unique: list[tuple[float, np.ndarray]] = []
    for s_cut, cut in cuts:
        if all(np.hypot(*(cut - other)) > 1e-6 * radius for _, other in unique):
            unique.append((s_cut, cut))
    return unique


def _split_blocks(
    rings: list[Ring],
    here: np.ndarray,
    cut: tuple[float, np.ndarray],
    inner_m2: shapely.Geometry,
    radius: float,
) -> dict[bool, tuple]:
    """The rings with the frontier ``rings[0]`` flown in two parts: from its point nearest
    ``here`` to the ``cut`` (its arc length and point), the inner rings from there, and from
    the cut round to the first point again. With inner rings the cut is the frontier point
    nearest the middle of the innermost ring's longest edge, so that the way in and the way
    back out cross the rings' edges, not their corners (a step between corners is
    ``1 / sin(a / 2)`` times longer); the inner rings are left open there as far as
    :func:`_widest_openings` finds, each entered diagonally from the last
    (:func:`_opened_excursion`). For both directions (``ccw`` keys): ``(head, on)``,
    ``(block, on)`` and ``(tail, on)``, each's points and ``sprayed`` flags as
    :func:`_ring_blocks` gives them (the way back out to the cut is dry: spraying it would
    wet its strip twice; ``inner_m2`` is ``M''``, a polygon)."""
    front = rings[0]
    s_cut, cut = cut
    s_in, entry = front.nearest(here)
    feet = [_foot(ring, cut) for ring in rings[1:]]
    openings = _widest_openings(rings, feet, cut, inner_m2, radius)
    split = {}
    for ccw in (True, False):
        head = np.vstack([entry, front.walk(s_in, s_cut, ccw), cut])
        tail = np.vstack([cut, front.walk(s_cut, s_in, ccw), entry])
        inner = _opened_excursion(rings, feet, cut, openings[ccw], ccw)[1:]
        # on the way in to the first ring too; dry from the excursion's last point onwards
        on_head, on_inner = _onward_step(np.ones(len(head), bool), np.ones(len(inner), bool), False)
        on_tail = np.append(np.ones(len(tail) - 1, bool), False)
        split[ccw] = ((head, on_head), (inner, on_inner), (tail, on_tail))
    return split


def _middle(region: shapely.Geometry, fallback: np.ndarray) -> np.ndarray:
    """The centre (m) of ``region``'s smallest enclosing circle, or of ``fallback``'s
    points when the region is empty."""
    if region.is_empty:
        return np.mean(fallback, axis=0)
    return np.asarray(shapely.centroid(shapely.minimum_bounding_circle(region)).coords[0])


def _spike_tip(
    inner: shapely.Geometry, origin: np.ndarray, field: shapely.Geometry, radius: float
) -> np.ndarray | None:
    """The end of the shortest straight leg from ``origin`` towards the middle of the convex
    ``inner`` (``M''``) whose footprint of ``radius`` (m) wets all of it, the leg inside the
    convex ``field`` (``M'``); ``None`` where no leg that way does (or none is needed).

    The footprint swept along a leg is a stadium, a convex set: it holds the polygon when it
    holds the polygon's vertices. A vertex at ``p`` along the leg's direction and ``d``
    across it is held when ``|d| <= r`` and the leg reaches ``p - sqrt(r^2 - d^2)`` (or, at
    ``p < 0``, behind ``origin``, when it lies within ``r`` of ``origin``), so the shortest
    leg is the longest of those reaches: exact, for the true disc."""
    if inner.is_empty or inner.area <= 0.0:
        return None
    towards = _middle(inner, origin[None]) - origin
    span = float(np.hypot(*towards))
    if span <= 1e-9 * radius:
        return None
    u = towards / span
    rel = shapely.get_coordinates(shapely.get_exterior_ring(inner)) - origin
    along, across = rel @ u, rel @ np.array([-u[1], u[0]])
    if np.any(np.abs(across) > radius) or np.any((along < 0.0) & (np.hypot(along, across) > radius)):
        return None  # wider than the footprint, or behind the leg's start beyond its reach
    length = float(np.max(along - np.sqrt(np.maximum(radius * radius - across * across, 0.0))))
    tip = origin + length * u
    if length <= 1e-9 * radius or field.distance(shapely.Point(tip)) > 1e-9 * radius:
        return None
    return tip


def _onward_step(head_on: np.ndarray, inner_on: np.ndarray, sprayed: bool) -> tuple[np.ndarray, np.ndarray]:
    """A split route's flags (copies) with the step on from the excursion's last point (the
    inner rings' last, or the cut where there are none) set to ``sprayed``: dry onto lines,
    sprayed onto a spike."""
    head_on, inner_on = head_on.copy(), inner_on.copy()
    if len(inner_on):
        inner_on[-1] = sprayed
    else:
        head_on[-1] = sprayed
    return head_on, inner_on


def _opened_excursion(
    rings: list[Ring], feet: list[tuple[float, float]], cut: np.ndarray, opening: float, ccw: bool
) -> np.ndarray:
    """From the frontier point ``cut`` round every inner ring ``rings[1:]`` but an arc of
    twice ``opening`` metres, at most its edge's, centred on its point nearest ``cut``
    (``feet[k]``: its arc length on ring ``k + 1`` and how far it is from the edge's ends):
    into each ring that far ahead of the point, round to as far behind it, on to the next
    ring; the points, every step sprayed. The legs between rings cross the left-out arcs
    diagonally."""
    points = [cut]
    for ring, (s_foot, room) in zip(rings[1:], feet, strict=True):
        ahead = min(opening, room) if ccw else -min(opening, room)
        s_a, s_b = s_foot + ahead, s_foot - ahead
        walk = ring.walk(s_a, s_b if ahead != 0.0 else None, ccw)  # not open: once round
        points.extend([ring.point_at(s_a)[None], walk, ring.point_at(s_b)[None]])
    return np.vstack(points)


def _foot(ring: Ring, point: np.ndarray) -> tuple[float, float]:
    """The arc length of ``ring``'s point nearest ``point`` and how far (m) that is from
    the nearer end of its edge."""
    s_foot, _ = ring.nearest(point)
    edge = ring.edge_at(s_foot)
    return float(s_foot), float(min(s_foot - ring.cumulative[edge], ring.cumulative[edge + 1] - s_foot))


def _widest_openings(
    rings: list[Ring],
    feet: list[tuple[float, float]],
    cut: np.ndarray,
    inner: shapely.Geometry,
    radius: float,
) -> dict[bool, float]:
    """For each direction (``ccw`` keys), the widest opening (m, see
    :func:`_opened_excursion`) found whose excursion still wets all of ``M''`` (the convex
    polygon ``inner``) that the unopened one wets, up to :data:`OPENING_SLACK`; each ring is open at
    most within its own edge at the cut. A bisection, after a test of its finest opening
    (most rings wet ground beyond them that nothing else wets); the other way round tried
    first at the opening found one way (the two excursions are near mirror images)."""
    if inner.area <= 0.0 or not feet:
        return {True: 0.0, False: 0.0}

    def dry(opening: float, ccw: bool) -> shapely.Geometry:
        excursion = _opened_excursion(rings, feet, cut, opening, ccw)
        wet = shapely.buffer(shapely.linestrings(excursion), radius, quad_segs=QUAD_SEGS)
        if not shapely.is_valid(wet):  # GEOS's buffer of a polyline may self-intersect
            wet = sprayed_region(excursion, np.ones(len(excursion) - 1, bool), radius)
        return overlay(shapely.difference, inner, wet)

    closed = dry(0.0, True)  # what the lines wet, and slivers the buffers' polygons leave
    allowed = OPENING_SLACK * inner.area

    def wets(opening: float, ccw: bool) -> bool:
        return bool(overlay(shapely.difference, dry(opening, ccw), closed).area <= allowed)

    room = max(room for _, room in feet)
    least = room * 0.5**OPENING_SEARCH_STEPS  # the bisection's resolution
    found: dict[bool, float] = {}
    for ccw in (True, False):
        if found and wets(found[True], ccw):
            found[ccw] = found[True]
            continue
        if not wets(least, ccw):  # a ring's band is all that wets the ground beyond it
            found[ccw] = 0.0
            continue
        lo, hi = least, room
        for _ in range(OPENING_SEARCH_STEPS - 1):
            middle = 0.5 * (lo + hi)
            lo, hi = (middle, hi) if wets(middle, ccw) else (lo, middle)
        found[ccw] = lo
    return found


@dataclass(frozen=True, eq=False)
class ContourRoutes:
    """Hybrid and contour routes laid out one after another in the plane: route ``k`` is
    ``points[first[k] : first[k] + size[k]]``, the sprayer on the step from point ``i`` to
    the next where ``sprayed[i]``; ``details[k]`` is what a plan reports of it."""

    points: np.ndarray
    sprayed: np.ndarray
    first: np.ndarray
    size: np.ndarray
    details: list[dict]

    def route(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """Route ``k``: ``(points, spray, altitudes, details)``, zero-length steps removed."""
        a, b = int(self.first[k]), int(self.first[k] + self.size[k])
        points, spray, altitudes = drop_zero_segments(
            self.points[a:b], self.sprayed[a : b - 1], np.full(b - a, np.nan)
        )
        return points, spray, altitudes, dict(self.details[k])


def _details(
    design: str,
    inner: int,
    lines: int,
    angle: float | None,
    ring_first: bool,
    split: bool,
    spike: bool = False,
) -> dict:
    """What a plan reports of a route with ``inner`` inner rings."""
    return {
        "lines": lines,
        "direction": angle,
        "rings": inner + 1,
        "design": design,
        "ring_first": ring_first,
        "split_frontier": split,
        "spike": spike,
    }


def rings_time(rings: list[np.ndarray], vehicle: Vehicle) -> np.ndarray:
    """Least flight time (s) of the first ``j + 1`` rings, for each ``j``: each flown once
    round from a vertex, on the ground (a route enters a ring anywhere, which splits an
    edge and can only add a stop)."""
    loops = np.concatenate([np.vstack([ring, ring[:1]]) for ring in rings])
    owner = np.repeat(np.arange(len(rings)), [len(ring) + 1 for ring in rings])
    times, _ = flight_times(loops, owner, vehicle, 0.0)
    return np.cumsum(times)


def contour_routes(
    m1: np.ndarray,
    radius: float,
    spacing: float,
    angles: list[float],
    s: np.ndarray,
    e: np.ndarray,
    rank: Callable[[np.ndarray, list[float]], list[float]],
    vehicle: Vehicle,
    budget: float = math.inf,
    design: str = "best",
    split_frontier: bool = False,
) -> ContourRoutes | None:
    """Every hybrid and contour route (``None`` when none is left): the rings from the
    outside in then the lines, or the lines then the rings from the inside out, either way
    round; the lines inside the last ring in the directions of ``angles`` that ``rank(region,
    angles)`` keeps for that region, each of the four ways through them. Ring counts whose
    rings alone take longer than ``budget`` seconds on the ground (a route to beat) are
    left out; ``design`` keeps the ``hybrid`` counts, the ``contour`` one, or both (``best``).
    ``split_frontier`` adds the routes that split the frontier ring and leave the inner rings
    open (shorter, but the calibrated ArduCopter model flies them slower: more of their
    turns need a hold), and, for ``ring`` and ``best``, those that split the headland ring
    alone (no inner ring), for the lines or a spike."""
    every = inner_rings(m1, radius, spacing)
    hybrid = {k for k in HYBRID_RINGS if k < len(every)} if design in ("hybrid", "best") else set()
    contour = {len(every)} if design in ("contour", "best") else set()
    counts = sorted((hybrid | contour) - {0})
    if split_frontier and design in ("ring", "best"):
        counts = [0, *counts]  # the headland ring alone, split for what it leaves
    if sum(len(r) for r in every) > MAX_RING_POINTS:
        counts = [k for k in counts if k in HYBRID_RINGS]
    if counts and math.isfinite(budget):
        least = rings_time([m1, *every[: max(counts)]], vehicle)
        counts = [k for k in counts if least[k] <= budget]
    if not counts:
        return None
    start, end = np.reshape(s, (1, 2)), np.reshape(e, (1, 2))
    layouts = [(True, False), (False, False)] + ([(True, True)] if split_frontier else [])
    pieces, flags, details = [], [], []
    for k in counts:
        rings = [Ring(m1), *(Ring(r) for r in every[:k])]
        last = every[k - 1] if k else m1
        place = convex_offset(last, spacing / 2.0)
        chosen = rank(place, angles) if len(place) >= 3 else angles[:1]
        sweeps = [(angle, _lines(last, radius, spacing, angle)) for angle in chosen]
        sweeps = [(a, found) for a, found in sweeps if found is not None] or [(None, None)]
        inward = _ring_blocks(rings, start[0]) if k else {}  # the headland ring alone: split only
        splits = _splits(rings, start[0], last, convex_offset(m1, radius), radius) if split_frontier else []
        outward: dict[tuple, dict] = {}  # by the point the lines leave off: few distinct ones

        name = "ring" if k == 0 else "contour" if k == len(every) else "hybrid"
        for angle, found in sweeps:
            for reverse, first_forward in list(sweep_variants()) if found is not None else [(False, True)]:
                lines = [] if found is None else passes(*found, reverse, first_forward)
                ends = np.array([p for line in lines for p in (line.entry, line.exit)]).reshape(-1, 2)
                on_lines = np.arange(len(ends)) < len(ends) - 1  # lines and joins; off the last
                for first_rings, split in layouts:
                    if k == 0 and not split:
                        continue  # the ring design's own routes
                    for ccw, (blocks, _) in itertools.product(
                        (True, False), splits if split else [(None, None)]
                    ):
                        if split:
                            (head, head_on), (block, on), (tail, tail_on) = blocks[ccw]
                            route = [start, head, block, ends, tail, end]
                            sprayed = [[False], head_on, on, on_lines, tail_on, [False]]
                        elif first_rings:
                            block, on = inward[ccw]
                            route, sprayed = [start, block, ends, end], [[False], on, on_lines, [False]]
                        else:
                            here = ends[-1] if len(ends) else start[0]
                            key = tuple(np.round(here, 9))
                            if key not in outward:
                                outward[key] = _ring_blocks(rings[::-1], here)
                            block, on = outward[key][ccw]
                            route, sprayed = [start, ends, block, end], [[False], on_lines, on, [False]]
                        pieces.append(np.concatenate(route))
                        flags.append(np.concatenate(sprayed).astype(bool))
                        details.append(_details(name, k, len(lines), angle, first_rings, split))
        for ccw, (blocks, tip) in itertools.product((True, False), splits):
            if tip is not None:  # sprayed out to the spike's tip, dry back to the cut
                (head, head_on), (block, on), (tail, tail_on) = blocks[ccw]
                head_on, on = _onward_step(head_on, on, True)
                pieces.append(np.concatenate([start, head, block, tip[None], tail, end]))
                flags.append(np.concatenate([[False], head_on, on, [False], tail_on, [False]]).astype(bool))
                details.append(_details(name, k, 0, None, True, True, spike=True))
    if not pieces:
        return None
    size = np.array([len(p) for p in pieces])
    return ContourRoutes(np.concatenate(pieces), np.concatenate(flags), np.cumsum(size) - size, size, details)
