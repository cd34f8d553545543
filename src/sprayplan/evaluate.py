"""The judge: figures of a plan computed from geometry alone.

Inputs are the waypoint polyline, the per-segment spray flags, the field polygon and the
footprint (a disc of radius ``r``, or an ellipse at a fixed heading), never anything a
planner says about itself. The footprint is swept along every sprayed segment; where a
plan changes altitude, the footprint scales with ``sqrt(altitude / nominal altitude)``
(the paraboloid's law). Areas are in m^2, distances in m, times in s. Buffers use
:data:`~sprayplan.region.QUAD_SEGS` segments per quarter circle, the same as the regions
they are compared with.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry

from .flight import Vehicle, flight_time
from .footprint import GroundFootprint
from .footprint import erode as erode_by
from .footprint import reachable as reachable_by
from .footprint import sweep as sweep_by
from .plan import Plan
from .polyline import heading_changes, path_length
from .region import OVERLAY_GRID_M

TURN_THRESHOLD_DEG = 10.0
"""A vertex where the heading changes by more than this counts as a turn."""

EXCURSION_STEP_M = 0.01
"""Sampling step along path pieces outside a region; exact at vertices (and so exact for
convex regions, where the distance is largest at a vertex)."""

EXCURSION_SAMPLES = 200_000
"""At most this many samples per path: on paths of more than 2 km outside a region the step
grows beyond :data:`EXCURSION_STEP_M` (a 230 km sliver field took 24 GB at 1 cm)."""


def _sampling_step(geometry: BaseGeometry) -> float:
    return max(EXCURSION_STEP_M, geometry.length / EXCURSION_SAMPLES)


def robust(operation, a: BaseGeometry, b: BaseGeometry) -> BaseGeometry:
    """``operation(a, b)`` (a shapely set operation), checked against the same operation
    with snap rounding on a 1 µm grid, OverlayNG's fully robust mode. GEOS 3.14 has been
    seen to return a wrong floating-point overlay without raising (an empty intersection of
    a footprint and the field inside it, an empty one again once the shells were
    reoriented), so where the two differ by more than the grid can explain the snapped
    result is taken; a floating-point topology exception falls back to it too."""
    try:
        snapped = operation(a, b, grid_size=OVERLAY_GRID_M)
    except shapely.errors.GEOSException:  # mixed-dimension input: floating point only
        return operation(a, b)
    try:
        exact = operation(a, b)
    except shapely.errors.GEOSException:
        return snapped
    slack = 4.0 * OVERLAY_GRID_M * (a.length + b.length + shapely.get_num_coordinates([a, b]).sum()) + 1e-12
    if abs(exact.area - snapped.area) > slack or abs(exact.length - snapped.length) > slack:
        return snapped
    return exact


@dataclass(frozen=True)
class Figures:
    """Every figure of the judge (DESIGN.md, "How a plan is judged")."""

    excursion_outside_field_m: float
    excursion_outside_eroded_m: float
    off_target_area_m2: float
    coverage_field: float
    coverage_reachable: float
    efficiency: float
    path_length_m: float
    sprayed_length_m: float
    turns: int
    flight_time_s: float
    field_area_m2: float
    reachable_area_m2: float
    sprayed_area_m2: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def spray_runs(waypoints: np.ndarray, spray: np.ndarray) -> list[np.ndarray]:
    """Maximal runs of consecutive sprayed segments, as point arrays."""
    return [waypoints[a : b + 1] for a, b in _runs(np.asarray(spray, bool))]


def _runs(flags: np.ndarray, keys: np.ndarray | None = None) -> list[tuple[int, int]]:
    """``(first, last + 1)`` segment index ranges of consecutive true ``flags`` with the
    same ``keys``."""
    runs = []
    k, n = 0, len(flags)
    while k < n:
        if not flags[k]:
            k += 1
            continue
        j = k
        while j < n and flags[j] and (keys is None or keys[j] == keys[k]):
            j += 1
        runs.append((k, j))
        k = j
    return runs


def _as_line(points: np.ndarray) -> BaseGeometry:
    if len(points) == 1 or np.all(np.linalg.norm(points - points[0], axis=1) <= 1e-12):
        return Point(points[0])
    return LineString(points)


STRAIGHT_ON = 1e-12
"""A vertex where a polyline turns by less than this (rad) goes straight on."""


def _straightened(points: np.ndarray) -> np.ndarray:
    """A polyline of distinct consecutive points ``(n, 2)`` without the vertices where it
    goes straight on (the swept footprint of the two segments is that of the one they
    make): the autopilot model samples its flights every few centimetres, and sweeping
    thousands of collinear steps one by one is what made judging a flight slow."""
    if len(points) < 3:
        return points
    a, b = points[1:-1] - points[:-2], points[2:] - points[1:-1]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]
    straight = (dot > 0.0) & (np.abs(cross) <= STRAIGHT_ON * dot)
    return points[np.concatenate([[True], ~straight, [True]])]


def _swept(run: BaseGeometry, footprint: GroundFootprint) -> BaseGeometry:
    """Footprint swept along one run: the union of the footprint swept along each of its
    segments, which is the Minkowski sum exactly. GEOS's buffer of a whole polyline is not
    trusted: GEOS 3.14 has been seen to fill the inside of an all but closed headland ring
    (wetting an obstacle there), to drop 10 m² beside a route that retraces a frontier
    stretch, and to return invalid shapes for lawnmower turns."""
    coords = shapely.get_coordinates(run)
    moves = np.linalg.norm(np.diff(coords, axis=0), axis=1) > 1e-12
    if not moves.any():
        return sweep_by(Point(coords[0]), footprint)
    coords = _straightened(np.concatenate([coords[:1], coords[1:][moves]]))
    segments = shapely.linestrings(np.stack([coords[:-1], coords[1:]], axis=1))
    shapes = sweep_by(segments, footprint)
    try:
        return shapely.union_all(shapes)
    except shapely.errors.GEOSException:
        return shapely.union_all(shapes, grid_size=OVERLAY_GRID_M)


def _as_footprint(footprint: float | GroundFootprint) -> GroundFootprint:
    if isinstance(footprint, GroundFootprint):
        return footprint
    return GroundFootprint.circle(float(footprint))


def segment_altitudes(altitudes: np.ndarray) -> np.ndarray:
    """Altitude of each segment: its ends' common altitude, the higher one where it climbs
    or descends (the larger, more conservative footprint)."""
    altitudes = np.asarray(altitudes, float)
    return np.maximum(altitudes[:-1], altitudes[1:])


def sprayed_region(
    waypoints: np.ndarray,
    spray: np.ndarray,
    footprint: float | GroundFootprint,
    altitudes: np.ndarray | None = None,
    nominal_altitude: float | None = None,
) -> BaseGeometry:
    """Ground wetted by the footprint swept along the sprayed segments."""
    waypoints = np.asarray(waypoints, float)
    footprint = _as_footprint(footprint)
    flags = np.asarray(spray, bool)
    seg_alt = None if altitudes is None else segment_altitudes(altitudes)
    shapes = []
    for a, b in _runs(flags, seg_alt):
        run = _as_line(waypoints[a : b + 1])
        scaled = footprint if seg_alt is None else footprint.at_altitude(seg_alt[a], nominal_altitude)
        shapes.append(_swept(run, scaled))
    return shapely.union_all(shapes) if shapes else Polygon()


def _samples(path: BaseGeometry, region: BaseGeometry) -> np.ndarray:
    """Path vertices, plus points every :data:`EXCURSION_STEP_M` (or more, see
    :data:`EXCURSION_SAMPLES`) on the parts outside ``region``."""
    points = [shapely.get_coordinates(path)]
    outside = robust(shapely.difference, path, region)
    if not outside.is_empty:
        points.append(shapely.get_coordinates(shapely.segmentize(outside, _sampling_step(outside))))
    return np.concatenate(points)


def excursion(waypoints: np.ndarray, region: BaseGeometry) -> float:
    """Largest distance (m) of any point of the polyline outside ``region``."""
    return _excursion_of(_as_line(np.asarray(waypoints, float)), region)


def _excursion_of(path: BaseGeometry, region: BaseGeometry) -> float:
    if region.is_empty:
        return math.inf
    samples = _samples(path, region)
    return float(shapely.distance(shapely.points(samples), region).max())


def footprint_overhang(path: BaseGeometry, field: BaseGeometry, radius: float) -> float:
    """Largest distance (m) by which a disc of ``radius`` centred on the path leaves the
    field: ``r`` minus the point's depth inside the field (used where no footprint fits,
    so the eroded field is empty and the distance to it is undefined)."""
    samples = shapely.points(shapely.get_coordinates(shapely.segmentize(path, _sampling_step(path))))
    inside = shapely.covers(field, samples)
    depth = shapely.distance(samples, field.boundary)
    signed = np.where(inside, depth, -shapely.distance(samples, field))
    return float(max(0.0, (radius - signed).max()))


def _eroded_excursion(
    waypoints: np.ndarray,
    field: BaseGeometry,
    footprint: GroundFootprint,
    altitudes: np.ndarray | None,
    nominal_altitude: float | None,
) -> float:
    """Largest distance of the path outside the field eroded by the footprint flown at
    each segment's altitude."""
    seg_alt = np.full(len(waypoints) - 1, np.nan) if altitudes is None else segment_altitudes(altitudes)
    worst = 0.0
    for level in np.unique(seg_alt) if altitudes is not None else [np.nan]:
        chosen = np.flatnonzero(seg_alt == level) if altitudes is not None else np.arange(len(seg_alt))
        scaled = footprint if np.isnan(level) else footprint.at_altitude(level, nominal_altitude)
        lines = [_as_line(waypoints[k : k + 2]) for k in chosen]
        path = shapely.union_all(lines) if len(lines) > 1 else lines[0]
        region = erode_by(field, scaled)
        if region.is_empty:
            worst = max(worst, footprint_overhang(path, field, scaled.inscribed_radius))
        else:
            worst = max(worst, _excursion_of(path, region))
    return worst


@dataclass(frozen=True)
class Flight:
    """One mission's path: waypoints ``(N, 2)`` m, spray flags ``(N - 1,)``, and per-waypoint
    altitudes (m; ``None``: the nominal altitude throughout)."""

    waypoints: np.ndarray
    spray: np.ndarray
    altitudes: np.ndarray | None = None


def evaluate_path(
    waypoints: np.ndarray,
    spray: np.ndarray,
    field: BaseGeometry,
    footprint: float | GroundFootprint,
    altitude: float = 0.0,
    vehicle: Vehicle | None = None,
    altitudes: np.ndarray | None = None,
    target: BaseGeometry | None = None,
) -> Figures:
    """All figures of a path over ``field`` (metres; its holes are outside it) for a
    footprint (a radius in metres, or a :class:`GroundFootprint`) at the nominal
    ``altitude``; ``altitudes`` (per waypoint) scale it where the plan flies higher or
    lower. ``target`` is what is to be sprayed (default the field; the field less its
    no-spray zones): coverage is measured on it and spray outside it is off target."""
    return evaluate_flights(
        [Flight(waypoints, spray, altitudes)], field, footprint, altitude, vehicle, target
    )


def evaluate_flights(
    flights: list[Flight],
    field: BaseGeometry,
    footprint: float | GroundFootprint,
    altitude: float = 0.0,
    vehicle: Vehicle | None = None,
    target: BaseGeometry | None = None,
) -> Figures:
    """The figures of several missions over one field, as one plan: the ground they wet
    together; the worst excursion of any; total length, turns and flight time."""
    footprint = _as_footprint(footprint)
    vehicle = vehicle or Vehicle()
    target = field if target is None else target
    wets, excursions, eroded, lengths, sprayed, turns, times = [], [], [], [], [], [], []
    for flight in flights:
        waypoints = np.asarray(flight.waypoints, float)
        spray = np.asarray(flight.spray, bool)
        altitudes = flight.altitudes
        if altitudes is not None and np.allclose(altitudes, altitude):
            altitudes = None
        wets.append(sprayed_region(waypoints, spray, footprint, altitudes, altitude))
        excursions.append(excursion(waypoints, field))
        eroded.append(_eroded_excursion(waypoints, field, footprint, altitudes, altitude))
        lengths.append(path_length(waypoints))
        sprayed.append(sum(path_length(run) for run in spray_runs(waypoints, spray)))
        turns.append(int(np.count_nonzero(heading_changes(waypoints) > math.radians(TURN_THRESHOLD_DEG))))
        times.append(flight_time(waypoints, vehicle, altitude, altitudes).total)
    wet = shapely.union_all(wets) if len(wets) > 1 else wets[0]
    reach = reachable_by(target, footprint)
    target_area = target.area
    reach_area = reach.area
    covered = robust(shapely.intersection, wet, target).area
    covered_reach = robust(shapely.intersection, wet, reach).area if reach_area > 0 else 0.0
    length = float(sum(lengths))
    swath = 2.0 * footprint.inscribed_radius
    swath_area = swath * length if length > 0 else footprint.area()
    return Figures(
        excursion_outside_field_m=max(excursions),
        excursion_outside_eroded_m=max(eroded),
        off_target_area_m2=float(robust(shapely.difference, wet, target).area),
        coverage_field=covered / target_area,
        coverage_reachable=covered_reach / reach_area if reach_area > 0 else 1.0,
        efficiency=covered / swath_area,
        path_length_m=length,
        sprayed_length_m=float(sum(sprayed)),
        turns=int(sum(turns)),
        flight_time_s=float(sum(times)),
        field_area_m2=float(target_area),
        reachable_area_m2=float(reach_area),
        sprayed_area_m2=float(wet.area),
    )


def evaluate(plan: Plan, vehicle: Vehicle | None = None) -> Figures:
    """All figures of ``plan`` and its pieces (every mission it flies) over the field and
    its target; the vehicle defaults to the plan's cruise speed."""
    vehicle = vehicle or Vehicle(speed=plan.speed)
    flights = [Flight(m.waypoints, m.spray, m.altitudes) for m in plan.missions]
    return evaluate_flights(
        flights, plan.field.polygon, plan.footprint, plan.altitude, vehicle, plan.field.target
    )


__all__ = [
    "Figures",
    "Flight",
    "evaluate",
    "evaluate_flights",
    "evaluate_path",
    "excursion",
    "sprayed_region",
]
