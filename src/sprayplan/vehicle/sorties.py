"""Tank and battery: cut a plan into sorties that come back to refill and resume.

Walking the route, liquid is used on sprayed legs (an application rate in L/ha over the
plan's line spacing, to which a pump proportional to ground speed is set, or over the
footprint's width across the leg for a plan without one; or a fixed flow in L/min while the
pump runs) and flight
time on every leg: ArduCopter's, as the autopilot model calibrated on SITL times it
(:func:`~sprayplan.vehicle.autopilot.mission_time`), take-off and landing included, holding
where the default mission holds (:func:`~sprayplan.vehicle.holds.needed_holds`, 1 s). A sortie ends
where either would run out, keeping the reserve, with the transit back to the refill point
counted (a shortest path round obstacles, inside the eroded field); the next sortie takes
off there, flies back to the cut point with the sprayer off, and resumes the route exactly
where the last one stopped. The number of sorties is the greedy minimum (each sortie goes
as far as it can); among cuts that keep that number, the one nearest the refill point is
taken (a line end or ring vertex within the last stretch before the limit), which shortens
the dead-head flying, and both senses of a closed route are tried.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from shapely.geometry import Point

from ..core.plan import Plan
from ..errors import InputError
from ..geometry.coverage import excursion, spray_runs, sprayed_region
from ..geometry.footprint import erode
from ..geometry.paths import ShortestPaths
from ..geometry.polyline import path_length
from .autopilot import AutopilotModel, mission_path, mission_time, schedule
from .flight import Vehicle, trapezoid_time
from .holds import needed_holds

M2_PER_HA = 10_000.0
DEFAULT_HOLD_S = 1.0  # the mission's default hold where a corner needs one
MAX_CUT_CANDIDATES = 8  # earlier cuts tried per sortie, nearest the refill point first


@dataclass(frozen=True)
class Resources:
    """What one sortie may use: ``tank`` litres, ``battery`` minutes of which ``reserve``
    minutes are kept, and liquid at ``rate`` L/ha or ``flow`` L/min (one of the two)."""

    tank: float | None = None
    battery: float | None = None
    reserve: float = 2.0
    rate: float | None = None
    flow: float | None = None

    def __post_init__(self) -> None:
        for name in ("tank", "battery", "rate", "flow"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise InputError(f"{name} must be a positive number, got {value!r}")
        if not (math.isfinite(self.reserve) and self.reserve >= 0):
            raise InputError(f"reserve must be a number of minutes >= 0, got {self.reserve!r}")
        if self.tank is not None and (self.rate is None) == (self.flow is None):
            raise InputError("a tank needs exactly one of an application rate (L/ha) or a pump flow (L/min)")
        if self.battery is not None and self.battery * 60.0 <= self.reserve * 60.0:
            raise InputError(
                f"battery {self.battery:g} min leaves nothing above the {self.reserve:g} min reserve"
            )

    @property
    def usable_seconds(self) -> float:
        return math.inf if self.battery is None else (self.battery - self.reserve) * 60.0


@dataclass(frozen=True, eq=False)
class Sortie:
    """One flight: its own plan (take-off at the refill point, back there to land), the
    liquid (L) and time (s) it uses, its distance (m), the area it sprays (m^2), and the
    stretch of the original route it covers (arc lengths, m)."""

    plan: Plan
    liquid: float
    time: float
    distance: float
    sprayed_area: float
    route_from: float
    route_to: float


def _swath_widths(points: np.ndarray, plan: Plan) -> np.ndarray:
    """Width (m) over which each segment delivers the application rate: the plan's line
    spacing (the pump releases the same litres per metre on every leg), else the
    footprint's width across the segment (twice its support across it)."""
    if plan.spacing is not None:
        return np.full(len(points) - 1, float(plan.spacing))
    footprint = plan.footprint
    d = np.diff(points, axis=0)
    length = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)
    normal = np.column_stack([-d[:, 1], d[:, 0]]) / length[:, None]
    c, s = math.cos(footprint.heading), math.sin(footprint.heading)
    along_x = normal @ np.array([c, s])
    along_y = normal @ np.array([-s, c])
    return 2.0 * np.sqrt((footprint.semi_x * along_x) ** 2 + (footprint.semi_y * along_y) ** 2)


def route_piece(plan: Plan, s0: float, s1: float, holds: np.ndarray | None = None):
    """The route between arc lengths ``s0`` and ``s1``: points, spray flags, altitudes, and
    with the route's ``holds`` (s per waypoint) the holds of the piece's waypoints (none at
    its two cut ends)."""
    steps = np.hypot(*np.diff(plan.waypoints, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(steps)])

    def at(s: float) -> tuple[np.ndarray, float, int]:
        k = min(int(np.searchsorted(cum, s, side="right")) - 1, len(steps) - 1)
        while k > 0 and steps[k] <= 1e-12 and cum[k] >= s:
            k -= 1
        t = 0.0 if steps[k] <= 1e-12 else (s - cum[k]) / steps[k]
        point = plan.waypoints[k] + t * (plan.waypoints[k + 1] - plan.waypoints[k])
        return point, float(plan.altitudes[k + 1] if t > 0 else plan.altitudes[k]), k

    p0, a0, k0 = at(s0)
    p1, a1, k1 = at(s1)
    inner = np.arange(k0 + 1, k1 + 1)
    points = np.vstack([p0, plan.waypoints[inner], p1])
    altitudes = np.concatenate([[a0], plan.altitudes[inner], [a1]])
    spray = plan.spray[np.arange(k0, k1 + 1)]
    if holds is None:
        return points, spray, altitudes
    return points, spray, altitudes, np.concatenate([[0.0], holds[inner], [0.0]])


@dataclass(frozen=True, eq=False)
class _Setting:
    """The route and what the search needs of it: vertex arc lengths (m) and the
    cumulative flight time (s) and liquid (L) at each vertex."""

    plan: Plan
    resources: Resources
    vehicle: Vehicle
    refill: np.ndarray
    total: float
    at_s: np.ndarray
    at_time: np.ndarray
    at_liquid: np.ndarray
    holds: np.ndarray  # s held at each route waypoint
    model: AutopilotModel
    links: ShortestPaths | None = None  # transits round obstacles, for fields that are not convex


def _setting(plan: Plan, resources: Resources, vehicle: Vehicle, refill: np.ndarray) -> _Setting:
    points, spray = plan.waypoints, plan.spray
    lengths = np.hypot(*np.diff(points, axis=0).T)
    model = AutopilotModel()
    holds = needed_holds(plan, DEFAULT_HOLD_S, model)
    path = mission_path(points, spray, plan.altitudes, vehicle.speed, holds, model)
    reached = schedule(path.points, path.altitudes, vehicle.speed, path.holds, model).reached[path.last_of()]
    times = np.diff(reached)
    if resources.rate is not None:
        liquid = lengths * _swath_widths(points, plan) * spray * resources.rate / M2_PER_HA
    elif resources.flow is not None:
        liquid = times * spray * resources.flow / 60.0
    else:
        liquid = np.zeros(len(lengths))
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    links = field_links(plan)
    return _Setting(
        plan,
        resources,
        vehicle,
        refill,
        float(cum[-1]),
        cum,
        reached - reached[0],
        np.concatenate([[0.0], np.cumsum(liquid)]),
        holds,
        model,
        links,
    )


def field_links(plan: Plan) -> ShortestPaths | None:
    """Shortest paths inside the plan's eroded field, for fields that are not convex
    (``None``: straight lines stay inside)."""
    return None if plan.field.is_convex else ShortestPaths(erode(plan.field.polygon, plan.footprint))


def transit(links: ShortestPaths | None, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The way from ``a`` to ``b`` (both ends included): straight in a convex field, the
    shortest path inside the eroded field round obstacles otherwise (straight where an end
    lies outside it)."""
    if links is not None and links.covers(a) and links.covers(b):
        try:
            return links.path(a, b)
        except ValueError:
            pass
    return np.array([a, b], float)


def _transit(setting: _Setting, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return transit(setting.links, a, b)


def _transit_length(setting: _Setting, a: np.ndarray, b: np.ndarray) -> float:
    return path_length(_transit(setting, a, b))


def _sortie_path(setting: _Setting, s0: float, s1: float, first: bool, last: bool):
    """Take-off point, transit to the route at ``s0``, the route to ``s1``, transit home:
    points, spray flags, altitudes and holds (s)."""
    plan = setting.plan
    points, spray, altitudes, holds = route_piece(plan, s0, s1, setting.holds)
    head = [] if first else list(_transit(setting, setting.refill, points[0])[:-1])
    tail = [] if last else list(_transit(setting, points[-1], setting.refill)[1:])
    h = plan.altitude
    all_points = np.vstack([*head, points, *tail]) if (head or tail) else points
    flags = np.concatenate([[False] * len(head), spray, [False] * len(tail)])
    alts = np.concatenate([[h] * len(head), altitudes, [h] * len(tail)])
    waits = np.concatenate([[0.0] * len(head), holds, [0.0] * len(tail)])
    return all_points, flags.astype(bool), alts, waits


def _usage(
    setting: _Setting, points: np.ndarray, spray: np.ndarray, altitudes: np.ndarray, holds: np.ndarray
) -> tuple[float, float]:
    """Liquid (L) and flight time (s) of one sortie path, exactly."""
    plan, resources = setting.plan, setting.resources
    path = mission_path(points, spray, altitudes, setting.vehicle.speed, holds, setting.model)
    timing = schedule(path.points, path.altitudes, setting.vehicle.speed, path.holds, setting.model)
    if resources.rate is not None:
        lengths = np.hypot(*np.diff(points, axis=0).T)
        widths = _swath_widths(points, plan)
        liquid = float((lengths * widths * spray).sum()) * resources.rate / M2_PER_HA
    elif resources.flow is not None:
        liquid = float((np.diff(timing.reached) * path.spray).sum()) * resources.flow / 60.0
    else:
        liquid = 0.0
    return liquid, timing.total


def _estimate(setting: _Setting, s0: float, s1: float, first: bool) -> tuple[float, float]:
    """Fast, slightly pessimistic liquid and time of a sortie: the route's own cumulative
    figures, transits as straight rest-to-rest legs, a stop more at each end of the piece."""
    v, a = setting.vehicle.speed, setting.vehicle.acceleration
    liquid = float(
        np.interp(s1, setting.at_s, setting.at_liquid) - np.interp(s0, setting.at_s, setting.at_liquid)
    )
    time = float(np.interp(s1, setting.at_s, setting.at_time) - np.interp(s0, setting.at_s, setting.at_time))
    ends = mission_time(
        np.zeros((2, 2)), np.zeros(1, bool), np.full(2, setting.plan.altitude), v, None, setting.model
    )
    time += ends + 2.0 * v / a
    last = s1 >= setting.total - 1e-9
    for s, needed in ((s0, not first), (s1, not last)):
        if needed:
            point = route_piece(setting.plan, s, s)[0][0]
            distance = _transit_length(setting, point, setting.refill)
            time += float(trapezoid_time(np.array([distance]), v, a)[0]) + math.pi / setting.vehicle.yaw_rate
    return liquid, time


def _within(setting: _Setting, liquid: float, time: float) -> bool:
    tank = setting.resources.tank
    return (tank is None or liquid <= tank + 1e-9) and time <= setting.resources.usable_seconds + 1e-9


def _fits(setting: _Setting, s0: float, s1: float, first: bool) -> bool:
    last = s1 >= setting.total - 1e-9
    return _within(setting, *_usage(setting, *_sortie_path(setting, s0, s1, first, last)))


def _bisect(ok, lo: float, hi: float, tolerance: float = 1e-4) -> float:
    """The largest ``x`` in ``[lo, hi]`` with ``ok(x)``, assuming ``ok(lo)``."""
    while hi - lo > tolerance:
        middle = (lo + hi) / 2.0
        if ok(middle):
            lo = middle
        else:
            hi = middle
    return lo


def _furthest_estimate(setting: _Setting, s0: float, first: bool) -> float:
    if _within(setting, *_estimate(setting, s0, setting.total, first)):
        return setting.total
    return _bisect(lambda s: _within(setting, *_estimate(setting, s0, s, first)), s0, setting.total)


def _furthest(setting: _Setting, s0: float, first: bool) -> float:
    """The furthest route position a sortie starting at ``s0`` can reach: found on the fast
    estimate, then confirmed (and pulled back if needed) on the exact flight model."""
    if _fits(setting, s0, setting.total, first):
        return setting.total
    limit = _furthest_estimate(setting, s0, first)
    if not _fits(setting, s0, limit, first):
        limit = _bisect(lambda s: _fits(setting, s0, s, first), s0, limit, 1e-3)
    if limit <= s0 + 1e-6:
        raise InputError(
            "one sortie cannot even reach the route and come back: a bigger tank or battery, or a "
            "refill point closer to the field, is needed"
        )
    return limit


def _greedy_count(setting: _Setting, s0: float, first: bool) -> int:
    """Sorties needed from ``s0`` to the end, each going as far as the estimate allows."""
    count = 0
    while s0 < setting.total - 1e-9:
        following = _furthest_estimate(setting, s0, first)
        if following <= s0 + 1e-6:
            return 10**9
        s0, first = following, False
        count += 1
    return count


def _cut_candidates(setting: _Setting, s0: float, limit: float) -> list[float]:
    """The limit and the route's vertices in the last third of the stretch before it."""
    steps = np.hypot(*np.diff(setting.plan.waypoints, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(steps)])
    floor = limit - (limit - s0) / 3.0
    vertices = [float(s) for s in cum if floor <= s < limit - 1e-6 and s > s0 + 1e-6]
    return [limit, *vertices]


def _split_route(setting: _Setting) -> list[tuple[float, float]]:
    pieces = []
    s0, first = 0.0, True
    while s0 < setting.total - 1e-9:
        limit = _furthest(setting, s0, first)
        if limit >= setting.total - 1e-9:
            pieces.append((s0, setting.total))
            break
        needed = 1 + _greedy_count(setting, limit, False)
        best = limit
        limit_point = route_piece(setting.plan, limit, limit)[0][0]
        best_distance = _transit_length(setting, limit_point, setting.refill)
        nearer = []
        for cut in _cut_candidates(setting, s0, limit)[1:]:
            point = route_piece(setting.plan, cut, cut)[0][0]
            distance = _transit_length(setting, point, setting.refill)
            if distance < best_distance - 1e-9:
                nearer.append((distance, cut))
        for distance, cut in sorted(nearer)[:MAX_CUT_CANDIDATES]:  # nearest first: the first that works wins
            if 1 + _greedy_count(setting, cut, False) <= needed:
                best, best_distance = cut, distance
                break
        pieces.append((s0, best))
        s0, first = best, False
    return pieces


def _reversed(plan: Plan) -> Plan:
    return replace(
        plan,
        waypoints=plan.waypoints[::-1].copy(),
        spray=plan.spray[::-1].copy(),
        altitudes=plan.altitudes[::-1].copy(),
    )


def split(
    plan: Plan, resources: Resources, vehicle: Vehicle | None = None, refill: np.ndarray | None = None
) -> tuple[Sortie, ...]:
    """Cut ``plan`` into sorties (see the module's text). ``refill`` (m, local) defaults to
    the plan's take-off point and must lie inside the field."""
    vehicle = vehicle or Vehicle(speed=plan.speed)
    refill = np.asarray(plan.start if refill is None else refill, float)
    if not plan.field.polygon.buffer(1e-9).covers(Point(refill)):
        raise InputError(
            "the refill point is outside the field, where the geofence would stop the drone; "
            "choose a point inside the field"
        )
    candidates = [plan]
    if np.allclose(plan.start, plan.end) and np.allclose(refill, plan.start):
        candidates.append(_reversed(plan))
    best = None
    for route in candidates:
        setting = _setting(route, resources, vehicle, refill)
        pieces = _split_route(setting)
        deadhead = sum(
            _deadhead(setting, a, b, k == 0, k == len(pieces) - 1) for k, (a, b) in enumerate(pieces)
        )
        # the plan's own sense unless the other saves a sortie or dead-head flying (more
        # than a millimetre: the same path reversed sums its legs in another order)
        key = (len(pieces), deadhead)
        if best is None or key[0] < best[0][0] or (key[0] == best[0][0] and deadhead < best[0][1] - 1e-3):
            best = (key, setting, pieces)
    _, setting, pieces = best
    return tuple(_sortie(setting, a, b, k == 0, k == len(pieces) - 1) for k, (a, b) in enumerate(pieces))


def _deadhead(setting: _Setting, s0: float, s1: float, first: bool, last: bool) -> float:
    points, spray, _, _ = _sortie_path(setting, s0, s1, first, last)
    lengths = np.hypot(*np.diff(points, axis=0).T)
    return float(lengths[~spray].sum())


def _sortie(setting: _Setting, s0: float, s1: float, first: bool, last: bool) -> Sortie:
    points, spray, altitudes, holds = _sortie_path(setting, s0, s1, first, last)
    liquid, time = _usage(setting, points, spray, altitudes, holds)
    plan = setting.plan
    wet = sprayed_region(points, spray, plan.footprint, altitudes, plan.altitude)
    sub = Plan(
        points,
        spray,
        plan.field,
        plan.radius,
        plan.altitude,
        plan.speed,
        plan.method,
        plan.notes,
        details=dict(plan.details),
        footprint=plan.footprint,
        altitudes=altitudes,
    )
    return Sortie(sub, liquid, time, path_length(points), float(wet.area), s0, s1)


def transit_excursion(sortie: Sortie) -> float:
    """Largest distance (m) of the sortie's transit legs outside the eroded field."""
    region = erode(sortie.plan.field.polygon, sortie.plan.footprint)
    legs = [run for run in spray_runs(sortie.plan.waypoints, ~sortie.plan.spray)]
    return max((excursion(leg, region) for leg in legs), default=0.0)
