"""Ground a footprint wets along a path, and how far a path strays from a region (ENU
metres, m^2).

The footprint (a disc of radius ``r``, or an ellipse at a fixed heading) is swept along
every sprayed segment; where a path changes altitude, the footprint scales with
``sqrt(altitude / nominal altitude)`` (the paraboloid's law). Buffers use
:data:`~sprayplan.geometry.region.QUAD_SEGS` segments per quarter circle, the same as the
regions they are compared with. Every overlay is checked against the same overlay with
snap rounding (:func:`robust`): GEOS has been seen to get some wrong without raising.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.base import BaseGeometry

from .footprint import GroundFootprint, kept_results
from .footprint import sweep as sweep_by
from .region import OVERLAY_GRID_M, segments_of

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


def spray_runs(waypoints: np.ndarray, spray: np.ndarray) -> list[np.ndarray]:
    """Maximal runs of consecutive sprayed segments, as point arrays."""
    return [waypoints[a : b + 1] for a, b in flag_runs(np.asarray(spray, bool))]


def flag_runs(flags: np.ndarray, keys: np.ndarray | None = None) -> list[tuple[int, int]]:
    """``(first, last + 1)`` segment index ranges of consecutive true ``flags`` with the
    same ``keys``."""
    steps = np.flatnonzero(np.asarray(flags, bool))
    if not len(steps):
        return []
    apart = np.diff(steps) > 1
    if keys is not None:
        keys = np.asarray(keys)
        apart |= keys[steps[1:]] != keys[steps[:-1]]
    breaks = np.flatnonzero(apart) + 1
    starts = steps[np.concatenate([[0], breaks])]
    ends = steps[np.concatenate([breaks - 1, [len(steps) - 1]])] + 1
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


def as_line(points: np.ndarray) -> BaseGeometry:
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


SWEPT_PIECE = 1000
"""A run of more points than this (a flown track's) is swept in pieces that begin at the
multiples of it, each kept (:func:`_swept`): the runs of one flight's pump under different
``SPRAY_SPEED_MIN`` differ where it paused, and share every other piece."""


@kept_results(maxsize=512)
def _swept(run: BaseGeometry, footprint: GroundFootprint, tolerance: float = 0.0) -> BaseGeometry:
    """Footprint swept along one run: the union of the footprint swept along each of its
    segments, which is the Minkowski sum exactly (kept for the last runs asked: see
    :data:`SWEPT_PIECE`). GEOS's buffer of a whole polyline is not
    trusted: GEOS 3.14 has been seen to fill the inside of an all but closed headland ring
    (wetting an obstacle there), to drop 10 m² beside a route that retraces a frontier
    stretch, and to return invalid shapes for lawnmower turns. With ``tolerance`` (m) the
    run is first simplified (Douglas-Peucker): a sampled track of thousands of points is
    swept as the few hundred that stay within ``tolerance`` of it."""
    if tolerance > 0:
        run = shapely.simplify(run, tolerance, preserve_topology=False)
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


def as_footprint(footprint: float | GroundFootprint) -> GroundFootprint:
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
    tolerance: float = 0.0,
) -> BaseGeometry:
    """Ground wetted by the footprint swept along the sprayed segments (each sprayed run, or
    piece of a long one, within ``tolerance`` metres, see :func:`_swept`; exactly by
    default)."""
    waypoints = np.asarray(waypoints, float)
    footprint = as_footprint(footprint)
    flags = np.asarray(spray, bool)
    seg_alt = None if altitudes is None else segment_altitudes(altitudes)
    shapes = []
    for a, b in flag_runs(flags, seg_alt):
        scaled = footprint if seg_alt is None else footprint.at_altitude(seg_alt[a], nominal_altitude)
        cuts = [a, *range((a // SWEPT_PIECE + 1) * SWEPT_PIECE, b, SWEPT_PIECE), b]
        for first, last in zip(cuts[:-1], cuts[1:], strict=True):
            shapes.append(_swept(as_line(waypoints[first : last + 1]), scaled, tolerance))
    return shapely.union_all(shapes) if shapes else Polygon()


def _samples(path: BaseGeometry, region: BaseGeometry) -> np.ndarray:
    """Path vertices, plus points every :data:`EXCURSION_STEP_M` (or more, see
    :data:`EXCURSION_SAMPLES`) on the parts outside ``region``."""
    points = [shapely.get_coordinates(path)]
    lines = segments_of(path)
    if not len(lines):
        return np.concatenate(points)
    shapely.prepare(region)
    leaving = lines[~shapely.covers(region, lines)]  # only these can have points outside
    if not len(leaving):
        return np.concatenate(points)
    outside = robust(shapely.difference, shapely.multilinestrings(leaving), region)
    if not outside.is_empty:
        points.append(shapely.get_coordinates(shapely.segmentize(outside, _sampling_step(outside))))
    return np.concatenate(points)


def excursion(waypoints: np.ndarray, region: BaseGeometry) -> float:
    """Largest distance (m) of any point of the polyline outside ``region``."""
    return excursion_of(as_line(np.asarray(waypoints, float)), region)


def excursion_of(path: BaseGeometry, region: BaseGeometry) -> float:
    if region.is_empty:
        return math.inf
    samples = _samples(path, region)
    shapely.prepare(region)
    # a point intersects a polygon where the polygon covers it; no point geometries to build
    outside = samples[~shapely.intersects_xy(region, samples[:, 0], samples[:, 1])]
    return float(shapely.distance(shapely.points(outside), region).max()) if len(outside) else 0.0


def footprint_overhang(path: BaseGeometry, field: BaseGeometry, radius: float) -> float:
    """Largest distance (m) by which a disc of ``radius`` centred on the path leaves the
    field: ``r`` minus the point's depth inside the field (used where no footprint fits,
    so the eroded field is empty and the distance to it is undefined)."""
    samples = shapely.points(shapely.get_coordinates(shapely.segmentize(path, _sampling_step(path))))
    inside = shapely.covers(field, samples)
    depth = shapely.distance(samples, field.boundary)
    signed = np.where(inside, depth, -shapely.distance(samples, field))
    return float(max(0.0, (radius - signed).max()))
