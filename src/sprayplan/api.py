"""The public entry point: ``sprayplan.plan(polygon, radius=..., start=..., end=..., method=...)``."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache, partial

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry
from shapely.ops import nearest_points

from .core.field import Field
from .core.pattern import ASABE_CV_LIMIT, LateralPattern, effective_swath, uniform_pattern
from .core.plan import Plan
from .core.sprinkler import Paraboloid
from .errors import FieldError, FootprintTooLargeError, InputError
from .geometry.footprint import GroundFootprint
from .geometry.region import QUAD_SEGS, erode, polygons_of, simplify_inside, simplify_outside, vertex_count
from .planners import PlanRequest, check_options, get_planner, needs_convex, takes_spacing
from .vehicle.flight import Vehicle
from .vehicle.sorties import Resources

DEFAULT_METHOD = "spray"
DEFAULT_ALTITUDE_M = 5.0
DENSE_VERTICES = 500
"""A field (or a no-spray zone) with more vertices than this, such as a GNSS track of its
edge, is planned on a conservatively simplified copy (see :func:`_simplified`): every
wiggle of a noisy track is a reflex vertex the planner must route round (2000 such
vertices took a minute), and a convex track, which plans fast at any count, would give a
headland ring of as many waypoints (a smooth 300,000-fix track: 7,102 of them, flown in
twice the planned time by the ArduCopter model, which slows for every one)."""
ROUND_VERTICES = 100
"""A field of more vertices than this, and at most :data:`DENSE_VERTICES`, such as a circle
GIS software draws with 256, is planned on a copy simplified within at most
:data:`ROUND_LOSS` of its area (see :func:`_simplified`): ArduCopter plans each leg to stop
at the end of the next, so it crawls a ring of short legs (a plaza of radius 20 m drawn
with 256 vertices, r = 2.5 m, 4 m/s: 475 s in the ArduCopter model, 478 s in SITL; on 128
of its vertices, within 1 cm of its edge, 331 s for 0.03 % of its reachable coverage)."""
ROUND_LOSS = 1e-3
"""Share of a round field's area (:data:`ROUND_VERTICES`) its simplification may lose: the
band within ``ROUND_LOSS area / perimeter`` metres of its edge."""
SIMPLIFY_TOLERANCE_M = 0.05
"""Default for how far (m) a dense field is eroded (a zone grown) before it is simplified
within half as much: the band it may lose along each edge is at most twice this."""


def _point(value: object, name: str) -> np.ndarray | None:
    if value is None:
        return None
    if isinstance(value, Point):
        value = (value.x, value.y)
    try:
        point = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an (x, y) pair in metres, got {value!r}") from None
    if point.shape != (2,) or not np.all(np.isfinite(point)):
        raise InputError(f"{name} must be a finite (x, y) pair in metres, got {value!r}")
    return point


def _positive(value: object, name: str) -> float:
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(number) or number <= 0:
        raise InputError(f"{name} must be a positive finite number, got {value!r}")
    return number


def largest_radius(field: Field) -> tuple[float, np.ndarray]:
    """Radius (m) of the largest disc inside the part of the field to spray, and its
    centre (m)."""
    best = (0.0, np.asarray(field.parts[0].representative_point().coords[0]))
    for part in polygons_of(field.target):
        circle = shapely.maximum_inscribed_circle(part, tolerance=1e-6 * math.sqrt(part.area))
        if circle.length > best[0]:
            best = (float(circle.length), np.asarray(circle.coords[0]))
    return best


def plan(
    polygon: object,
    radius: float | None = None,
    start: object = None,
    end: object = None,
    method: str = DEFAULT_METHOD,
    *,
    altitude: float = DEFAULT_ALTITUDE_M,
    sprinkler: Paraboloid | None = None,
    speed: float | None = None,
    vehicle: Vehicle | None = None,
    allow_hover: bool = True,
    margin: float = 0.0,
    resources: Resources | None = None,
    refill: object = None,
    no_spray: object = (),
    simplify: float = SIMPLIFY_TOLERANCE_M,
    spacing: float | None = None,
    pattern: LateralPattern | None = None,
    swath_cv: float = ASABE_CV_LIMIT,
    **options: object,
) -> Plan:
    """Plan coverage of a field by a footprint of ``radius`` metres.

    ``polygon`` is a :class:`~sprayplan.core.field.Field`, a shapely Polygon (its interiors are
    obstacles, neither flown over nor sprayed) or MultiPolygon, or a sequence of ``(x, y)``
    metres (local ENU); ``no_spray`` polygons may be flown over but not sprayed. The
    footprint is a disc of ``radius`` metres (default 5 m), or, with ``sprinkler``, the
    paraboloid's ground ellipse at ``altitude`` (m): the ``spray`` planner then holds a
    heading and uses the whole ellipse, the others plan with its inscribed circle. ``start``
    and ``end`` are the take-off and landing points in metres; each defaults to the point of
    the eroded field nearest the field's first vertex. ``method`` names a registered
    planner; further keyword ``options`` go to it (``paper``, ``torres`` and ``choset`` need
    a convex field without holes or no-spray zones). When no footprint fits (nothing of the
    field to spray is left once eroded) the plan is a single hover point at its most
    interior point, unless ``allow_hover`` is false, which raises
    :class:`FootprintTooLargeError`. ``margin`` (m) is added to the erosion, for the
    autopilot's tracking and positioning error: the plan is made for the field shrunk by it
    (and no-spray zones grown by it) and judged on the whole field. With ``resources``
    (tank, battery, application rate) the plan is also cut into ``sorties`` that refill at
    ``refill`` (m; default the take-off point). Parts of the field that cannot be reached
    from the start without leaving the free region come back as ``plan.pieces``, each a
    mission of its own. A field or a no-spray zone of more than
    :data:`DENSE_VERTICES` vertices is planned on a copy simplified within ``simplify`` metres (0: never), the
    field inside the real one, the zones round the real ones; a field of more than
    :data:`ROUND_VERTICES` on one within at most ``simplify`` and :data:`ROUND_LOSS` of its
    area; a note says so.

    ``spacing`` (m) is the distance between lines for the planners that take one (``spray``,
    ``pieces``); ``None`` is the sprinkler's effective swath: the widest spacing at which
    overlapped passes of its lateral ``pattern`` (default: the footprint wetted uniformly)
    deposit with a coefficient of variation of at most ``swath_cv`` (ASABE S386.2's 25 %),
    never wider than the footprint. The paper's method and the baselines fly ``2 r`` apart.
    ``pattern`` is kept in the plan for the dose judge (:mod:`sprayplan.evaluate.dose`).
    """
    notes: list[str] = []
    field = Field.from_local(polygon)
    if no_spray:
        if isinstance(no_spray, BaseGeometry):
            no_spray = polygons_of(no_spray)
        field = Field.from_local(
            field.polygon, field.origin, field.name, no_spray=[*field.no_spray, *no_spray]
        )
    if not field.target.area:
        raise FieldError("the no-spray zones cover the whole field: nothing is left to spray")
    if needs_convex(method):
        field.require_convex(method)
    altitude = _positive(altitude, "altitude")
    footprint = None
    if sprinkler is not None:
        if not isinstance(sprinkler, Paraboloid):
            raise InputError(f"sprinkler must be a Paraboloid, got {type(sprinkler).__name__}")
        ellipse = sprinkler.footprint(altitude)
        footprint = GroundFootprint(ellipse.semi_axis_x, ellipse.semi_axis_y)
        if radius is not None and not math.isclose(float(radius), ellipse.inscribed_radius, rel_tol=1e-9):
            raise InputError(
                f"radius {radius} m contradicts the sprinkler's inscribed radius "
                f"{ellipse.inscribed_radius:.4g} m at {altitude:g} m; give one or the other"
            )
        radius = ellipse.inscribed_radius
    radius = _positive(5.0 if radius is None else radius, "footprint radius")
    if vehicle is None:
        vehicle = Vehicle() if speed is None else Vehicle(speed=_positive(speed, "speed"))
    planner = get_planner(method)
    check_options(method, options)
    if pattern is not None and not isinstance(pattern, LateralPattern):
        raise InputError(f"pattern must be a LateralPattern, got {type(pattern).__name__}")
    line_spacing, spacing_note = _line_spacing(method, spacing, pattern, swath_cv, radius, footprint)
    if spacing_note:
        notes.append(spacing_note)
    start_xy = _point(start, "start")
    end_xy = _point(end, "end")
    planning = _shrunk(_simplified(field, simplify, notes), margin)
    region = planning.eroded(radius)
    hover = partial(
        _hover_plan, field, radius, altitude, vehicle, method, start_xy, end_xy, notes, footprint=footprint
    )
    spray_region = planning.eroded(radius, target=True)
    if spray_region.is_empty or (planning.is_convex and len(planning.eroded_ring(radius)) < 3):
        if spray_region.is_empty and not allow_hover:
            raise FootprintTooLargeError(radius, largest_radius(planning)[0])
        return hover(spray_region)
    first_vertex = Point(planning.vertices[0])
    safe = region
    if footprint is not None:
        # the planner picks the heading; a point clear of the ellipse's long semi-axis is
        # safe for every heading
        any_heading = planning.eroded(max(footprint.semi_x, footprint.semi_y))
        safe = any_heading if not any_heading.is_empty else region
    default = np.asarray(nearest_points(safe, first_vertex)[0].coords[0])
    s = default if start_xy is None else start_xy
    e = default if end_xy is None else end_xy
    for name, point in (("start", start_xy), ("end", end_xy)):
        if point is not None and not region.covers(Point(point)) and region.distance(Point(point)) > 1e-6:
            notes.append(
                f"{name} point is {region.distance(Point(point)):.2f} m outside the eroded "
                f"field: the {name} leg leaves the safe region"
            )
    request = PlanRequest(
        planning,
        radius,
        s,
        e,
        vehicle,
        dict(options),
        footprint,
        altitude,
        start_xy is None,
        end_xy is None,
        line_spacing if takes_spacing(method) else None,
    )
    try:
        route = planner(request)
    except FootprintTooLargeError:
        if not allow_hover:
            raise
        return hover(region, why="the sprinkler's footprint fits the field at no heading")
    result = Plan(
        route.waypoints,
        route.spray,
        field,
        radius,
        altitude,
        vehicle.speed,
        method,
        tuple(notes) + tuple(route.notes),
        details=dict(route.details, margin=margin),
        footprint=route.footprint,
        altitudes=route.altitudes,
        pattern=pattern,
        spacing=line_spacing,
        pieces=tuple(
            Plan(
                piece.waypoints,
                piece.spray,
                field,
                radius,
                altitude,
                vehicle.speed,
                method,
                piece.notes,
                details=dict(piece.details, margin=margin),
                footprint=piece.footprint,
                altitudes=piece.altitudes,
                pattern=pattern,
                spacing=line_spacing,
            )
            for piece in route.pieces
        ),
    )
    if resources is not None:
        from .vehicle.sorties import split

        refill_xy = _point(refill, "refill")
        result = replace(
            result,
            sorties=split(result, resources, vehicle, refill_xy),
            pieces=tuple(replace(p, sorties=split(p, resources, vehicle, None)) for p in result.pieces),
        )
    return result


@lru_cache(maxsize=8)
def _uniform_swath_share(limit: float) -> float:
    """The effective swath of a uniformly wetted footprint over its width (the pattern's
    shape does not depend on its size)."""
    return effective_swath(uniform_pattern(1.0), limit).effective_swath / 2.0


def _line_spacing(
    method: str,
    spacing: object,
    pattern: LateralPattern | None,
    limit: float,
    radius: float,
    footprint: GroundFootprint | None,
) -> tuple[float, str | None]:
    """The line spacing (m) a plan is made for, and a note when the pattern's swath had to
    be narrowed to the footprint. The width across the lines is ``2 r``, or an ellipse's
    long axis, which the spray planner holds across them."""
    width = (footprint or GroundFootprint.circle(radius)).long_width
    if not takes_spacing(method):
        if spacing is not None and not math.isclose(float(spacing), 2.0 * radius, rel_tol=1e-9):
            raise InputError(
                f"the {method} planner flies its lines 2 r = {2.0 * radius:g} m apart, as the paper "
                "does; a spacing is for the spray and pieces planners"
            )
        return 2.0 * radius, None
    if spacing is not None:
        return _positive(spacing, "line spacing"), None
    try:
        limit = float(limit)
    except (TypeError, ValueError):
        raise InputError(f"swath CV limit must be a number, got {limit!r}") from None
    if pattern is None:
        return _uniform_swath_share(limit) * width, None
    swath = effective_swath(pattern, limit).effective_swath
    if swath <= width:
        return swath, None
    return width, (
        f"the pattern's effective swath {swath:.2f} m is wider than the footprint the plan keeps "
        f"complete ({width:.2f} m): lines are {width:.2f} m apart"
    )


def _metres(value: object, name: str) -> float:
    """``value`` as a finite number of metres >= 0, else :class:`InputError` naming ``name``."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number of metres, got {value!r}") from None
    if not math.isfinite(number) or number < 0:
        raise InputError(f"{name} must be a finite number of metres >= 0, got {value!r}")
    return number


def _simplified(field: Field, tolerance: object, notes: list[str]) -> Field:
    """``field`` with each dense polygon simplified conservatively: the field inside the real
    one (within ``tolerance`` metres of it where convex, ``2 tolerance`` otherwise:
    :func:`~sprayplan.geometry.region.simplify_inside`; a round field within less, see
    :func:`_simplified_round`), each no-spray zone round the real one within ``2
    tolerance``; what was done is added to ``notes``."""
    tolerance = _metres(tolerance, "simplify tolerance")
    before = vertex_count(field.polygon)
    dense = before > DENSE_VERTICES
    round_field = ROUND_VERTICES < before <= DENSE_VERTICES
    zone_counts = [vertex_count(z) for z in field.no_spray]
    if tolerance == 0 or not (dense or round_field or any(c > DENSE_VERTICES for c in zone_counts)):
        return field
    if dense:
        polygon, within = simplify_inside(field.polygon, tolerance)
    elif round_field:
        polygon, within = _simplified_round(field.polygon, tolerance)
    else:
        polygon, within = field.polygon, 0.0
    zones = tuple(
        simplify_outside(z, tolerance) if count > DENSE_VERTICES else z
        for z, count in zip(field.no_spray, zone_counts, strict=True)
    )
    after = vertex_count(polygon)
    if after >= before:  # an erosion that dropped no vertex would only lose ground
        polygon, after = field.polygon, before
    else:
        why = (
            f"simplify tolerance {tolerance:g} m"
            if dense
            else f"at most {ROUND_LOSS:.1%} of its area, so that ArduCopter does not crawl its short edges"
        )
        notes.append(
            f"the field's {before} vertices were simplified to {after} for planning, inside the "
            f"field and within {within:.2g} m of its edge ({why})"
        )
    for k, (count, simple) in enumerate(zip(zone_counts, zones, strict=True)):
        if vertex_count(simple) < count:
            notes.append(
                f"no-spray zone {k + 1}'s {count} vertices were simplified to "
                f"{vertex_count(simple)}, round the zone and within {2 * tolerance:g} m of it"
            )
    return Field(polygon, field.origin, field.name, zones)


def _simplified_round(polygon: BaseGeometry, tolerance: float) -> tuple[BaseGeometry, float]:
    """:func:`~sprayplan.geometry.region.simplify_inside` within ``tolerance`` metres, or less
    so that the band it may lose along the edge is at most :data:`ROUND_LOSS` of the area."""
    band = min(tolerance, ROUND_LOSS * polygon.area / polygon.length)
    simple, within = simplify_inside(polygon, band)
    if within > band:  # not convex: the bound is twice the tolerance
        simple, within = simplify_inside(polygon, band / 2.0)
    return simple, within


def _shrunk(field: Field, margin: object) -> Field:
    """The field the planner works in: the field eroded by the safety ``margin`` (m)."""
    margin = _metres(margin, "margin")
    if margin == 0:
        return field
    inner = erode(field.polygon, margin)
    if inner.is_empty or inner.area < 1e-6 * field.polygon.area:
        raise FieldError(f"a margin of {margin:g} m leaves nothing of the field; use a smaller margin")
    zones = tuple(shapely.buffer(zone, margin, quad_segs=QUAD_SEGS) for zone in field.no_spray)
    return Field(inner, field.origin, field.name, zones)


def _hover_plan(
    field, radius, altitude, vehicle, method, start_xy, end_xy, notes, region, why=None, footprint=None
) -> Plan:
    """A single hover point at the most interior point of the part to spray (inside the
    eroded ``region`` when it is a mere sliver), sprayer on there only."""
    max_radius, centre = largest_radius(field)
    if not region.is_empty and why is None:
        middle = region.centroid if region.covers(region.centroid) else region.representative_point()
        centre = np.asarray(middle.coords[0])
    reason = (
        why or f"no footprint of radius {radius:.3f} m fits inside the field (largest {max_radius:.3f} m)"
    )
    notes = [*notes, f"{reason}: single hover point at the field's most interior point"]
    s = centre if start_xy is None else start_xy
    e = centre if end_xy is None else end_xy
    waypoints, spray = _hover_path(np.array([s, centre, centre, e]), np.array([False, True, False]))
    return Plan(
        waypoints,
        spray,
        field,
        radius,
        altitude,
        vehicle.speed,
        method,
        tuple(notes),
        hover=True,
        footprint=footprint,
    )


def _hover_path(waypoints: np.ndarray, spray: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Keep the hover segment even though it has zero length; drop other repeats."""
    keep_points = [waypoints[0]]
    keep_spray = []
    for point, flag in zip(waypoints[1:], spray, strict=True):
        if flag or np.linalg.norm(point - keep_points[-1]) > 1e-9:
            keep_points.append(point)
            keep_spray.append(flag)
    return np.array(keep_points), np.array(keep_spray, bool)
