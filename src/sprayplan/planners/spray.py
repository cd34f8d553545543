"""The ``spray`` planner: the whole reachable region wetted, the vehicle always inside the
eroded field, and as little flying as that allows.

Why a ring: a footprint that stays inside the field ``M`` wets a point of the band between
the eroded field ``M'`` and the field's edge only from a point of ``M'`` within ``r`` of it,
and the band's outer edge only from ``M'``'s boundary itself. So every complete plan flies
(nearly) all of ``M'``'s frontier; the seed paper flies it twice (its frontier joins, then a
closing tour). Here it is flown once, as a closed headland ring, which wets everything
within ``r`` of the frontier: the band outside ``M'`` and a strip ``r`` deep inside it.

What the ring leaves dry is ``M'' = erode(M, 2 r)``. It is swept by the fewest lines at a
spacing of at most ``s`` (``request.spacing``: the sprinkler's effective swath by default,
at most ``2 r``), spread evenly over ``M`` eroded by ``r + s / 2`` so that the first lies a
spacing from the ring, each line only as long as its strip of ``M''`` needs
(:func:`~sprayplan.geometry.sweep.even_covering_lines`), so line ends stop short of the
ring instead of re-flying it; consecutive lines are joined by straight legs, which stay
inside ``M'`` because it is convex. Every point of ``open(M, r)`` is either within ``r`` of
``M'``'s frontier or in ``M''``, so coverage is complete up to floating point.
``design="contour"``, ``"hybrid"`` or ``"best"`` adds rings inside the ring
(:mod:`.contours`).

The route is chosen by the judge's flight-time model of the complete path, take-off and
landing legs included (the shortest of those within 1 % of the fastest; with
``objective="length"`` the shortest): every line direction parallel to an edge of ``M'``
or ``M''``, the four ways through the lines, both ring directions, and ring first or last;
the ring is entered where it costs least on the way from the previous point to the next.
By length the ring is also split (:mod:`.contours`): flown to a cut, out to the lines or
a spike over ``M''`` and back there, then on round.

``completion="dry-walk"`` is the alternative design, kept for measurement: the paper's
sweep (lines ``2 r`` apart over ``M'``, joined along the frontier), then only the stretches of
frontier its joins did not fly, linked by straight legs with the sprayer off.

Elliptical footprint (``A != B``): the vehicle holds one heading, the ellipse's long axis
across the lines. The map ``T`` that turns the ellipse into its inscribed circle turns the
problem into the circular one; it is solved there for each candidate direction and mapped
back, and the flight time is measured on the real path.

Corner finishing (``corner_altitude``): the footprint shrinks with ``sqrt(h)``, so at sharp
corners the vehicle drops to ``corner_altitude`` and flies a short V along the corner's own
eroded boundary, which wets the corner ``r`` could not reach; corners are finished where this
newly reaches at least ``corner_min_area`` m².
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from ..core.field import Field
from ..errors import FootprintTooLargeError, InputError
from ..geometry.calipers import extents
from ..geometry.footprint import GroundFootprint, apply, apply_points
from ..geometry.polyline import PathBuilder, cyclic_next, drop_zero_segments, path_length, signed_area
from ..geometry.ragged import owners_and_places, ranges
from ..geometry.region import convex_ring, erode
from ..geometry.ring import Ring
from ..geometry.sweep import SweepFrame, even_counts, even_covering_lines, frontier_body, spaced_offsets
from ..vehicle.flight import Vehicle, flight_time, flight_times, least_flight_time
from .base import PlanRequest, Route, register
from .cells import ARC_TOLERANCE_M, plan_general
from .common import (
    TIME_TOLERANCE,
    Pass,
    objective_option,
    passes,
    pick_route,
    pickable,
    spacing_share,
    sweep_variants,
)
from .contours import ContourRoutes, contour_routes
from .paper import ShortestFrontierRoute

COMPLETIONS = ("ring", "dry-walk")
CONVEX_DESIGNS = ("ring", "hybrid", "contour", "best")
"""On a convex field: the headland ring and lines (the default), inner rings then lines
(:mod:`.contours`), as many rings as fit, or every one of them, the fastest flown. The
contour designs plan three to five times as long for a path 1 % shorter on the paper's
polygons at r = 2.5 m (none is the fastest at 5 m), so they are asked for."""
CONTOUR_DIRECTIONS = 1
"""Line directions tried for what the contour and hybrid designs' rings leave."""
UNIFORM_ELLIPSE_ANGLES = 24  # candidate headings for an elliptical footprint, plus the field's edges
EXACT_DIRECTIONS = 12
EXACT_POINTS = 60_000
"""Line directions whose routes are all built and timed: at most ``EXACT_DIRECTIONS``, and
no more than keep the batch of routes (sixteen per direction, each as long as the ring and
the lines) within ``EXACT_POINTS`` points, at least two; the others are ranked out by
:func:`line_direction_estimates`. On a ring of many short edges the directions differ little,
so few need timing."""


@dataclass(frozen=True)
class Plane:
    """The plane where the footprint is a circle of radius ``radius``: ``to_plane`` maps
    ground vectors there, ``from_plane`` back; ``heading`` is the vehicle's yaw (rad) for an
    elliptical footprint, ``None`` for a circle."""

    to_plane: np.ndarray
    from_plane: np.ndarray
    radius: float
    heading: float | None


@dataclass(frozen=True, eq=False)
class Regions:
    """Field, ``M'`` (ring), the lines' region ``m2`` and what they must wet, ``M''``
    (``cover``), in the circle plane; no lines (both empty) where ``M''`` is empty."""

    field: Polygon
    m1: np.ndarray
    ring: Ring
    m2: np.ndarray
    cover: np.ndarray


def _regions(field: Polygon | Field, radius: float, spacing: float) -> Regions:
    """``M'`` and ``M''`` of a polygon (or of a :class:`Field`, whose erosions are cached)
    for lines ``spacing`` m apart. The ring wets ``M'`` to a depth ``r``; the lines must
    wet the rest, ``M'' = erode(M, 2 r)``, but are spread over ``M`` eroded by ``r +
    spacing / 2`` (the same at the widest spacing ``2 r``), so that the first lies a spacing
    from the ring; their ends are cut to what ``M''`` needs, which keeps them in ``M'``."""
    inner = radius + spacing / 2.0
    if isinstance(field, Field):
        m1, m2, cover = field.eroded_ring(radius), field.eroded_ring(inner), field.eroded_ring(2.0 * radius)
    else:
        m1, m2 = convex_ring(erode(field, radius)), convex_ring(erode(field, inner))
        cover = convex_ring(erode(field, 2.0 * radius))
    field = field.polygon if isinstance(field, Field) else field
    if len(cover) < 3 or len(m2) < 3:
        return Regions(field, m1, Ring(m1), np.empty((0, 2)), np.empty((0, 2)))
    return Regions(field, m1, Ring(m1), m2, cover)


def _edge_angles(ring: np.ndarray) -> list[float]:
    if len(ring) < 3:
        return []
    d = cyclic_next(ring) - ring
    return [float(a) for a in np.arctan2(d[:, 1], d[:, 0]) % math.pi]


def _unique_angles(angles: list[float]) -> list[float]:
    result: list[float] = []
    for a in sorted(a % math.pi for a in angles):
        if not result or a - result[-1] > 1e-9:
            result.append(a)
    if len(result) > 1 and math.pi - result[-1] + result[0] <= 1e-9:
        result.pop()
    return result


def interior_lines(
    regions: Regions, angle: float, radius: float, max_spacing: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """Evenly spaced segments over the lines' region in direction ``angle``, at most
    ``max_spacing`` m apart, covering ``M''``: their ends ``(L, 2)`` at low and high ``u``,
    and the spacing (m)."""
    lo, hi, _, spacing = even_covering_lines(
        regions.m2, np.array([angle]), radius, max_spacing, regions.cover
    )
    return lo, hi, float(spacing[0])


def _corner_area(angle: float, radius: float) -> float:
    """Area (m²) of a convex corner of interior ``angle`` (rad) that no disc of ``radius``
    inside the polygon reaches."""
    half = angle / 2.0
    return radius * radius * (1.0 / math.tan(half) - (math.pi - angle) / 2.0)


def corner_detours(
    regions: Regions, radius: float, corner_radius: float, min_area: float
) -> dict[int, np.ndarray]:
    """Low passes into the field's corners, keyed by the ``M'`` vertex they start from.

    For a corner ``C`` of interior angle ``alpha`` the pass runs along the boundary of the
    field eroded by the smaller ``corner_radius``: from where the ring's own footprint stops
    wetting the edge, into the corner's eroded vertex, and out along the other edge."""
    field = convex_ring(regions.field)
    deeper = erode(regions.field, corner_radius)
    n = len(field)
    detours: dict[int, np.ndarray] = {}
    for k in range(n):
        c = field[k]
        e_prev = field[k - 1] - c
        e_next = field[(k + 1) % n] - c
        e_prev /= np.hypot(*e_prev)
        e_next /= np.hypot(*e_next)
        alpha = math.acos(float(np.clip(e_prev @ e_next, -1.0, 1.0)))
        if alpha >= math.pi - 1e-9:
            continue
        if _corner_area(alpha, radius) - _corner_area(alpha, corner_radius) < min_area:
            continue
        bisector = e_prev + e_next
        bisector /= np.hypot(*bisector)
        tip = c + bisector * corner_radius / math.sin(alpha / 2.0)
        reach = (radius - corner_radius) / math.tan(alpha / 2.0)
        legs = []
        for direction in (e_prev, e_next):
            end = tip + reach * direction
            clipped = shapely.intersection(LineString([tip, end]), deeper)
            coords = shapely.get_coordinates(clipped)
            legs.append(coords[np.argmax(np.linalg.norm(coords - tip, axis=1))] if len(coords) else tip)
        anchor_guess = c + bisector * radius / math.sin(alpha / 2.0)
        anchor = int(np.argmin(np.linalg.norm(regions.m1 - anchor_guess, axis=1)))
        detours[anchor] = np.array([legs[0], tip, legs[1]])
    return detours


@dataclass(frozen=True)
class Levels:
    """Nominal and corner-finishing altitudes (m); NaN corner altitude: no finishing."""

    nominal: float
    corner: float = math.nan


def _fly_ring(
    path: PathBuilder, ring: Ring, s_entry: float, ccw: bool, detours: dict[int, np.ndarray], levels: Levels
) -> None:
    """Once round the ring from ``s_entry`` back to it, sprayer on, with corner detours."""
    entry = ring.point_at(s_entry)

    def visit(index: int) -> None:
        vertex = ring.vertices[index]
        path.extend(vertex, spray=True)
        if index in detours:
            path.extend(vertex, spray=False, altitude=levels.corner)  # descend
            path.extend(detours[index], spray=True, altitude=levels.corner)
            path.extend(vertex, spray=True, altitude=levels.corner)
            path.extend(vertex, spray=False)  # climb back

    path.extend(entry, spray=False)
    at_vertex = ring.vertex_at(s_entry)
    if at_vertex is not None:
        visit(at_vertex)
    for index in ring.walk_indices(s_entry, None, ccw):
        visit(int(index))
    path.extend(entry, spray=True)


def _fly_lines(path: PathBuilder, lines: list[Pass]) -> None:
    for k, line in enumerate(lines):
        path.extend(line.entry, spray=k > 0)  # transit to the first line, joins sprayed
        path.extend(line.exit, spray=True)


def _ring_route(
    ring: Ring, lines: list[Pass], ring_first: bool, ccw: bool, s_x: float, s, e, detours, levels
):
    """One ring-and-lines route: ``(points, spray, altitudes)`` in the plane."""
    path = PathBuilder(s)
    if ring_first:
        _fly_ring(path, ring, s_x, ccw, detours, levels)
        _fly_lines(path, lines)
    else:
        _fly_lines(path, lines)
        _fly_ring(path, ring, s_x, ccw, detours, levels)
    path.extend(e, spray=False)
    return path.build_profile()


def _details(lines: int, angle: float | None, spacing: float | None, ring_first: bool) -> dict:
    details = {"lines": lines, "direction": angle, "ring_first": ring_first}
    return details if spacing is None else dict(details, spacing=spacing)


def ring_routes(
    regions: Regions, angles: list[float], s, e, detours, levels: Levels, radius: float, max_spacing: float
):
    """Every ring-and-lines route: ``(points, spray, altitudes, details)`` in the plane."""
    ring = regions.ring
    if len(regions.m2) == 0:
        s_x, _ = ring.best_waypoint(s, e)
        for ccw in (True, False):
            yield (
                *_ring_route(ring, [], True, ccw, s_x, s, e, detours, levels),
                _details(0, None, None, True),
            )
        return
    for angle in angles:
        lo, hi, spacing = interior_lines(regions, angle, radius, max_spacing)
        for reverse, first_forward in sweep_variants():
            lines = passes(lo, hi, reverse, first_forward)
            for ring_first in (True, False):
                a, b = (s, lines[0].entry) if ring_first else (lines[-1].exit, e)
                s_x, _ = ring.best_waypoint(a, b)
                for ccw in (True, False):
                    route = _ring_route(ring, lines, ring_first, ccw, s_x, s, e, detours, levels)
                    yield (*route, _details(len(lines), angle, spacing, ring_first))


def line_direction_estimates(
    m2: np.ndarray, angles: np.ndarray, max_spacing: float, vehicle: Vehicle
) -> np.ndarray:
    """Closed-form estimate (s) of flying the interior lines over ``M''`` in each direction
    ``angles`` (rad): ``L`` lines spread over the width ``w`` across the direction (the
    fewest at spacing ``<= max_spacing``), their total length about ``area / (w / L)``, each
    line a run from rest to rest, each join a short run between two stops with a half turn
    of yaw."""
    low, high = extents(m2, np.asarray(angles, float) + math.pi / 2.0)
    width = np.maximum(high - low, 1e-12)
    lines = even_counts(width, max_spacing)
    spacing = width / lines
    area = abs(signed_area(m2))
    along = area / spacing / vehicle.speed + lines * vehicle.speed / vehicle.acceleration
    joins = (lines - 1) * (2.0 * np.sqrt(spacing / vehicle.acceleration) + math.pi / vehicle.yaw_rate)
    return along + joins


def promising_directions(
    m2: np.ndarray, ring_vertices: int, angles: list[float], max_spacing: float, vehicle: Vehicle
) -> list[float]:
    """The line directions (rad) of lowest estimated time worth timing exactly (see
    :data:`EXACT_POINTS`), in their given order."""
    route_points = 16 * (ring_vertices + 4 + 4 * math.ceil(float(np.ptp(m2, axis=0).max()) / max_spacing))
    count = max(2, min(EXACT_DIRECTIONS, EXACT_POINTS // route_points))
    return fastest_directions(m2, angles, max_spacing, vehicle, count)


def fastest_directions(
    m2: np.ndarray, angles: list[float], max_spacing: float, vehicle: Vehicle, count: int
) -> list[float]:
    """The ``count`` line directions (rad) of ``angles`` of lowest estimated time over the
    convex ``m2`` (:func:`line_direction_estimates`), in their given order."""
    if len(angles) <= count:
        return angles
    estimate = line_direction_estimates(m2, np.asarray(angles), max_spacing, vehicle)
    keep = np.sort(np.argsort(estimate, kind="stable")[:count])
    return [angles[k] for k in keep]


@dataclass(frozen=True, eq=False)
class TimedRoutes:
    """Ring-and-lines routes laid out one after another and timed at once: per route its
    flight time (s), length (m), where its points start in ``points`` (ground ENU, ``(N,
    2)``) and how many there are, and the details a plan reports; ``sprayed[i]`` is the
    sprayer on the segment from point ``i`` to the next."""

    times: np.ndarray
    lengths: np.ndarray
    first: np.ndarray
    size: np.ndarray
    points: np.ndarray
    sprayed: np.ndarray
    angle: np.ndarray
    lines: np.ndarray
    spacing: np.ndarray
    ring_first: np.ndarray

    def route(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """Route ``k``: ``(points, spray, altitudes, details)``, zero-length steps removed."""
        a = int(self.first[k])
        b = a + int(self.size[k])
        points, spray, altitudes = drop_zero_segments(
            self.points[a:b], self.sprayed[a : b - 1], np.full(b - a, np.nan)
        )
        details = _details(
            int(self.lines[k]), float(self.angle[k]), float(self.spacing[k]), bool(self.ring_first[k])
        )
        return points, spray, altitudes, details


def timed_ring_routes(
    regions: Regions, angles: list[float], s, e, plane: Plane, vehicle, altitude: float, max_spacing: float
) -> TimedRoutes:
    """Every ring-and-lines route over ``angles`` laid out and timed at once; the routes are
    those of :func:`ring_routes` without corner passes, their times :func:`flight_time`'s.

    Routes are index ranges into one pool of points (take-off, landing, every direction's
    lines in each sweep variant's flight order, every ring loop), so the whole batch is a
    fixed number of array operations however many directions there are. Route order:
    direction, ring direction (counter-clockwise first), ring first then last, sweep variant
    (as :func:`~.common.sweep_variants`)."""
    ring = regions.ring
    lo, hi, counts, spacing = even_covering_lines(
        regions.m2, np.asarray(angles, float), plane.radius, max_spacing, regions.cover
    )
    total = len(lo)
    # the lines in flight order, per direction and variant: entry and exit of each
    block = np.repeat(counts, 4)  # (direction, variant) blocks of lines
    owner, place = owners_and_places(block)
    direction, variant = owner // 4, owner % 4
    reverse, first_forward = variant >= 2, variant % 2 == 0
    line = (np.cumsum(counts) - counts)[direction] + np.where(reverse, counts[direction] - 1 - place, place)
    forward = (place % 2 == 0) == first_forward  # flown from its low-u end
    ends = np.column_stack([np.where(forward, line, line + total), np.where(forward, line + total, line)])
    sequences = np.concatenate([lo, hi])[ends.ravel()]  # (2 * 4 * total, 2)
    block_start = np.cumsum(block) - block
    first_entry = sequences[2 * block_start]
    last_exit = sequences[2 * (block_start + block) - 1]
    # where the ring is entered: on the way from the start to the first line (ring first)
    # or from the last line to the end (ring last); rows: direction, variant, first/last
    froms = np.stack([np.broadcast_to(s, last_exit.shape), last_exit], axis=1).reshape(-1, 2)
    tos = np.stack([first_entry, np.broadcast_to(e, first_entry.shape)], axis=1).reshape(-1, 2)
    entry, _ = ring.best_waypoints(froms, tos)
    loops = np.concatenate([ring.loops(entry, ccw).reshape(-1, 2) for ccw in (True, False)])
    pool = np.concatenate([np.reshape(s, (1, 2)), np.reshape(e, (1, 2)), sequences, loops])
    loop_size = len(ring.vertices) + 2
    a, ccw_index, last_index, v = np.indices((len(angles), 2, 2, 4)).reshape(4, -1)
    ring_first = last_index == 0
    loop_start = 2 + len(sequences) + ((ccw_index * len(entry)) + (a * 4 + v) * 2 + last_index) * loop_size
    line_start = 2 + 2 * block_start[a * 4 + v]
    line_size = 2 * counts[a]
    part_start = np.where(ring_first, [loop_start, line_start], [line_start, loop_start])
    part_size = np.where(
        ring_first, [np.full_like(a, loop_size), line_size], [line_size, np.full_like(a, loop_size)]
    )
    ones = np.ones_like(a)
    index = ranges(
        np.column_stack([np.zeros_like(a), *part_start, ones]).ravel(),
        np.column_stack([ones, *part_size, ones]).ravel(),
    )
    points = apply_points(plane.from_plane, pool[index])
    sizes = 2 + part_size.sum(axis=0)
    first = np.cumsum(sizes) - sizes
    # sprayer on within the ring and the lines, off on the legs between them and the ends
    sprayed = np.ones(len(points), bool)
    sprayed[np.concatenate([first, first + part_size[0], first + sizes - 2, first + sizes - 1])] = False
    times, lengths = flight_times(points, np.repeat(np.arange(len(sizes)), sizes), vehicle, altitude)
    return TimedRoutes(
        times,
        lengths,
        first,
        sizes,
        points,
        sprayed,
        np.asarray(angles, float)[a],
        counts[a],
        spacing[a],
        ring_first,
    )


def dry_walk_routes(
    regions: Regions, angles: list[float], s, e, detours, levels: Levels, radius: float, max_spacing: float
):
    """The paper's sweep, then the unflown frontier stretches: ``(points, spray, altitudes,
    details)`` in the plane."""
    ring = regions.ring
    m1 = regions.m1
    swept = False
    for angle in angles:
        frame = SweepFrame((0.0, 0.0), angle)
        v = frame.to_frame(m1)[:, 1]
        offsets = float(v.min()) + spaced_offsets(float(v.max() - v.min()), max_spacing)
        if len(offsets) == 0:
            continue
        swept = True
        for first_forward in (True, False):
            body = frontier_body(m1, frame, offsets, first_forward)
            for reverse in (False, True):
                b = body[::-1] if reverse else body
                flown = _joins_flown(ring, b)
                missing = _complement(flown, ring.perimeter)
                s_last = ring.nearest(b[-1])[0]
                for ccw in (True, False):
                    path = PathBuilder(s)
                    path.extend(b[:1], spray=False)
                    path.extend(b[1:], spray=True)
                    for start, length in _visit_order(missing, s_last, ccw, ring.perimeter):
                        a, z = (start, start + length) if ccw else (start + length, start)
                        path.extend(ring.point_at(a), spray=False)
                        _walk_arc(path, ring, a, z, ccw, detours, levels)
                    path.extend(e, spray=False)
                    yield (
                        *path.build_profile(),
                        {"lines": len(offsets), "direction": angle, "ring_first": False},
                    )
    if not swept:  # no line fits: the frontier alone covers the eroded field
        thin = Regions(regions.field, m1, ring, np.empty((0, 2)), np.empty((0, 2)))
        yield from ring_routes(thin, angles, s, e, detours, levels, radius, max_spacing)


def _joins_flown(ring: Ring, body: np.ndarray) -> list[tuple[float, float]]:
    """Counter-clockwise ``(start, length)`` frontier stretches a sweep body flies: its
    segments that run along the ring (their midpoints lie on it), as opposed to its lines."""
    stretches = []
    for a, b in zip(body[:-1], body[1:], strict=True):
        length = float(np.hypot(*(b - a)))
        if length <= 1e-9:
            continue
        middle = (a + b) / 2.0
        if np.hypot(*(ring.nearest(middle)[1] - middle)) > 1e-7:
            continue  # a flight line across the field
        s_a, s_b = ring.nearest(a)[0], ring.nearest(b)[0]
        ccw = abs(ring.arc(s_a, s_b, True) - length) <= 1e-6 * max(1.0, length)
        stretches.append((s_a, length) if ccw else (s_b, length))
    return stretches


def _complement(intervals: list[tuple[float, float]], perimeter: float) -> list[tuple[float, float]]:
    """Counter-clockwise ``(start, length)`` stretches of the ring not in ``intervals``."""
    marks = []
    for start, length in intervals:
        a = start % perimeter
        b = a + length
        if b <= perimeter:
            marks.append((a, b))
        else:
            marks.extend([(a, perimeter), (0.0, b - perimeter)])
    marks.sort()
    gaps = []
    cursor = 0.0
    for a, b in marks:
        if a > cursor + 1e-9:
            gaps.append((cursor, a - cursor))
        cursor = max(cursor, b)
    if cursor < perimeter - 1e-9:
        gaps.append((cursor, perimeter - cursor))
    if len(gaps) >= 2 and gaps[0][0] <= 1e-9 and abs(gaps[-1][0] + gaps[-1][1] - perimeter) <= 1e-9:
        first, last = gaps[0], gaps.pop()
        gaps[0] = (last[0], last[1] + first[1])
    return gaps


def _visit_order(gaps, s_from: float, ccw: bool, perimeter: float):
    def ahead(gap):
        start, length = gap
        point = start if ccw else start + length
        return ((point - s_from) if ccw else (s_from - point)) % perimeter

    return sorted(gaps, key=ahead)


def _walk_arc(path: PathBuilder, ring: Ring, a: float, z: float, ccw: bool, detours, levels: Levels) -> None:
    whole = abs(abs(z - a) - ring.perimeter) <= 1e-9 * max(ring.perimeter, 1.0)
    for index in ring.walk_indices(a, None if whole else z, ccw):
        vertex = ring.vertices[int(index)]
        path.extend(vertex, spray=True)
        if int(index) in detours:
            path.extend(vertex, spray=False, altitude=levels.corner)
            path.extend(detours[int(index)], spray=True, altitude=levels.corner)
            path.extend(vertex, spray=True, altitude=levels.corner)
            path.extend(vertex, spray=False)
    path.extend(ring.point_at(z), spray=True)


def _plane(footprint: GroundFootprint, line_angle: float) -> Plane:
    if footprint.is_circle:
        return Plane(np.eye(2), np.eye(2), footprint.semi_x, None)
    # long axis across the lines: the nose points across them when x is the long axis
    heading = line_angle + math.pi / 2.0 if footprint.semi_x > footprint.semi_y else line_angle
    oriented = GroundFootprint(footprint.semi_x, footprint.semi_y, heading % (2.0 * math.pi))
    t = oriented.to_circle_matrix()
    return Plane(t, np.linalg.inv(t), oriented.inscribed_radius, oriented.heading)


@register(
    "spray",
    options=("completion", "corner_altitude", "corner_min_area", "design", "arc_tolerance", "objective"),
    spacing=True,
)
def plan_spray(request: PlanRequest) -> Route:
    """Complete, safe and short coverage (see the module's text); fields that are not convex
    or have holes or no-spray zones go to :func:`.cells.plan_general`."""
    options = dict(request.options)
    completion = options.pop("completion", "ring")
    objective = objective_option(options.pop("objective", "time"))
    if completion not in COMPLETIONS:
        raise InputError(f"completion must be one of {', '.join(COMPLETIONS)}, got {completion!r}")
    footprint = request.footprint or GroundFootprint.circle(request.radius)
    levels = Levels(request.altitude)
    corner_altitude = options.pop("corner_altitude", None)
    min_area = float(options.pop("corner_min_area", 0.25))
    if corner_altitude is not None:
        corner_altitude = float(corner_altitude)
        if not (0.0 < corner_altitude < request.altitude):
            raise InputError(
                f"corner altitude must be between 0 and the flight altitude {request.altitude:g} m, "
                f"got {corner_altitude!r}"
            )
        levels = Levels(request.altitude, corner_altitude)
    if not request.field.is_convex:
        if completion != "ring" or corner_altitude is not None:
            raise InputError(
                "completion dry-walk and corner finishing work on convex fields only; this field is "
                "not convex or has holes or no-spray zones"
            )
        return plan_general(
            request,
            str(options.pop("design", "best")),
            _metres(options.pop("arc_tolerance", ARC_TOLERANCE_M)),
            objective,
        )
    field = request.field.polygon
    routes = ring_routes if completion == "ring" else dry_walk_routes
    share = spacing_share(request, footprint)
    design = str(options.pop("design", "ring"))
    if design not in CONVEX_DESIGNS:
        raise InputError(
            f"design on a convex field must be one of {', '.join(CONVEX_DESIGNS)}, got {design!r}"
        )
    if design != "ring" and (completion != "ring" or corner_altitude is not None):
        raise InputError(f"design {design} flies the ring completion without corner finishing")

    if footprint.is_circle:
        regions = _regions(request.field, footprint.semi_x, 2.0 * share * footprint.semi_x)
        angles = _unique_angles(_edge_angles(regions.m1) + _edge_angles(regions.m2))
        groups = [(_plane(footprint, 0.0), regions, angles)]
    else:
        edge_angles = _edge_angles(request.field.vertices)
        uniform = [k * math.pi / UNIFORM_ELLIPSE_ANGLES for k in range(UNIFORM_ELLIPSE_ANGLES)]
        groups = []
        for angle in _unique_angles(edge_angles + uniform):
            plane = _plane(footprint, angle)
            mapped = apply(plane.to_plane, field)
            regions = _regions(mapped, plane.radius, 2.0 * share * plane.radius)
            if len(regions.m1) < 3:
                continue
            d = plane.to_plane @ np.array([math.cos(angle), math.sin(angle)])
            groups.append((plane, regions, [math.atan2(d[1], d[0]) % math.pi]))

    if not groups:
        raise FootprintTooLargeError(
            request.radius,
            request.radius,
            f"footprint ellipse {footprint.semi_x:.3f} x {footprint.semi_y:.3f} m (at no heading)",
        )
    first_vertex = request.field.vertices[0]
    candidates = []
    for plane, regions, angles in groups:
        max_spacing = 2.0 * share * plane.radius  # in the plane
        s = apply_points(plane.to_plane, request.start.reshape(1, 2))[0]
        e = apply_points(plane.to_plane, request.end.reshape(1, 2))[0]
        if request.start_is_default or request.end_is_default:
            anchor = apply_points(plane.to_plane, first_vertex.reshape(1, 2))[0]
            _, nearest = regions.ring.nearest(anchor)
            s = nearest if request.start_is_default else s
            e = nearest if request.end_is_default else e
        detours = {}
        if corner_altitude is not None:
            corner_radius = plane.radius * math.sqrt(corner_altitude / request.altitude)
            area_scale = abs(np.linalg.det(plane.from_plane))
            detours = corner_detours(regions, plane.radius, corner_radius, min_area / area_scale)
        # the paper's own route structure bounds the length: never fly further than it
        bounded = completion == "ring" and plane.heading is None and not detours and share == 1.0
        frontier = ShortestFrontierRoute(regions.m1, plane.radius, s, e) if bounded else None
        longest = frontier.length * (1.0 + 1e-12) if frontier else math.inf
        ring_wanted = design in ("ring", "best")
        if design in ("hybrid", "contour"):
            found = _contour_candidates(
                request, regions, plane, angles, s, e, max_spacing, math.inf, design, objective
            )
            candidates += found
            ring_wanted = not found  # no inner ring fits: the headland ring and lines
        if ring_wanted and completion == "ring" and not detours and len(regions.m2):
            chosen = promising_directions(regions.m2, len(regions.m1), angles, max_spacing, request.vehicle)
            timed = timed_ring_routes(
                regions, chosen, s, e, plane, request.vehicle, request.altitude, max_spacing
            )
            allowed = timed.lengths <= longest
            if allowed.any():
                near = allowed & pickable(timed.times, timed.times[allowed].min(), objective)
                for k in np.flatnonzero(near).tolist():
                    candidates.append((float(timed.times[k]), float(timed.lengths[k]), (timed, k, plane)))
        elif ring_wanted:
            for points, spray, altitudes, details in routes(
                regions, angles, s, e, detours, levels, plane.radius, max_spacing
            ):
                real = apply_points(plane.from_plane, points)
                nominal = np.where(np.isnan(altitudes), request.altitude, altitudes)
                cost = flight_time(real, request.vehicle, request.altitude, nominal).total
                candidates.append(
                    (cost, path_length(real), (real, spray, altitudes, details, plane, len(detours)))
                )
        if design == "best" or (ring_wanted and objective == "length"):  # the ring split, too
            fastest = min((c[0] for c in candidates), default=math.inf)
            candidates += _contour_candidates(
                request,
                regions,
                plane,
                angles,
                s,
                e,
                max_spacing,
                fastest,
                design if design == "best" else "ring",
                objective,
            )
        if frontier is not None:
            candidates = [c for c in candidates if c[1] <= longest]
            fastest = min((c[0] for c in candidates), default=math.inf)
            # it is the longest candidate left: flown only if it is the fastest, or the only one
            if objective == "length":
                useful = not candidates
            else:
                useful = (
                    least_flight_time(frontier.length, request.vehicle, request.altitude, regions.m1)
                    < fastest
                )
            if useful:
                points, spray = frontier.build()
                cost = flight_time(points, request.vehicle, request.altitude).total
                details = {"lines": None, "direction": None, "ring_first": None, "design": "frontier"}
                payload = (points, spray, np.full(len(points), np.nan), details, plane, 0)
                candidates.append((cost, path_length(points), payload))
    payload = pick_route(candidates, objective)[2]
    if isinstance(payload[0], TimedRoutes):
        timed, k, plane = payload
        payload = (*timed.route(k), plane, 0)  # laid out on the ground already
    elif isinstance(payload[0], ContourRoutes):
        contours, k, plane = payload
        points, spray, altitudes, details = contours.route(k)
        payload = (apply_points(plane.from_plane, points), spray, altitudes, details, plane, 0)
    real, spray, altitudes, details, plane, corners = payload
    if not request.start_is_default:
        real[0] = request.start  # exact despite the round trip through the plane
    if not request.end_is_default:
        real[-1] = request.end
    flown = (
        footprint
        if plane.heading is None
        else GroundFootprint(footprint.semi_x, footprint.semi_y, plane.heading)
    )
    details = dict(details, corner_passes=corners)
    details.setdefault("design", completion)
    if plane.heading is not None:
        details["heading"] = plane.heading
        details["direction"] = (
            None if details["direction"] is None else _real_angle(plane, details["direction"])
        )
    return Route(real, spray, (), details, altitudes, flown)


def _contour_candidates(
    request: PlanRequest,
    regions: Regions,
    plane: Plane,
    angles: list[float],
    s: np.ndarray,
    e: np.ndarray,
    max_spacing: float,
    fastest: float,
    design: str,
    objective: str = "time",
) -> list[tuple]:
    """The hybrid and contour routes (:mod:`.contours`) within :data:`TIME_TOLERANCE` of the
    fastest of them and of ``fastest`` (s, a route already found), as candidates; every one
    by ``objective`` ``length``."""
    if objective == "length":
        fastest = math.inf
    vertical = flight_time(np.zeros((2, 2)), request.vehicle, request.altitude).total
    keep = partial(
        fastest_directions, max_spacing=max_spacing, vehicle=request.vehicle, count=CONTOUR_DIRECTIONS
    )
    budget = fastest * (1.0 + TIME_TOLERANCE) - vertical  # on the ground: less take-off and landing
    contours = contour_routes(
        regions.m1,
        plane.radius,
        max_spacing,
        angles,
        s,
        e,
        keep,
        request.vehicle,
        budget,
        design,
        split_frontier=objective == "length",
    )
    if contours is None:
        return []
    owner = np.repeat(np.arange(len(contours.size)), contours.size)
    real = apply_points(plane.from_plane, contours.points)
    times, lengths = flight_times(real, owner, request.vehicle, request.altitude)
    near = pickable(times, min(times.min(), fastest), objective)
    return [(float(times[k]), float(lengths[k]), (contours, k, plane)) for k in np.flatnonzero(near).tolist()]


def _real_angle(plane: Plane, angle: float) -> float:
    d = plane.from_plane @ np.array([math.cos(angle), math.sin(angle)])
    return math.atan2(d[1], d[0]) % math.pi


@register("pieces", options=("arc_tolerance", "objective"), spacing=True)
def plan_pieces(request: PlanRequest) -> Route:
    """The simpler alternative for any field: headland rings, then lines of one direction
    across the whole field, their pieces flown in sweep order (see :mod:`.cells`)."""
    options = dict(request.options)
    return plan_general(
        request,
        "pieces",
        _metres(options.pop("arc_tolerance", ARC_TOLERANCE_M)),
        objective_option(options.pop("objective", "time")),
    )


def _metres(value: object) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"arc tolerance must be a number of metres, got {value!r}") from None
