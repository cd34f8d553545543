"""What an autopilot really flies: rounded corners, a speed profile through them, and the
sprayer's own on/off logic (metres, seconds, radians).

ArduCopter flies a waypoint mission without stopping at gentle corners: it turns on an arc
that cuts each corner, at a speed its lateral acceleration allows, and slows to a halt
where the path reverses. Flown in SITL at 2 m/s, a mission rounds corners by about 0.5 m.
Its sprayer (``AC_Sprayer``) pumps in proportion to ground speed and only above
``SPRAY_SPEED_MIN``: it stops after more than 1 s below it and starts again after 0.1 s
above it, so it pauses in tight turns.

The model: at every vertex sharper than the vehicle's turn threshold the path is replaced
by the arc tangent to both legs whose radius is the smaller of ``speed^2 /
lateral_acceleration`` (a turn at cruise speed) and the radius that cuts the corner by
``corner_cut`` (sharp turns are flown tighter and slower), and no larger than half of
either leg allows; on the arc the speed is ``sqrt(lateral_acceleration x radius)``. Where
the altitude changes the vehicle stops and climbs. A forward and a backward pass limit the
speed by ``acceleration``. The pump follows ``AC_Sprayer``'s rule on that speed profile,
gated by the mission's sprayer commands. Tracking error (about 0.4 m in SITL) is not
simulated; it belongs in the planning margin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from ..core.plan import Plan
from ..geometry.coverage import robust, sprayed_region
from ..geometry.footprint import reachable
from .flight import Vehicle


@dataclass(frozen=True)
class AutopilotModel:
    """Waypoint-following and sprayer behaviour; metres, seconds, m/s, m/s^2."""

    corner_cut: float = 0.5
    lateral_acceleration: float = 3.3  # makes a 90-degree turn at 2 m/s cut 0.5 m, as in SITL
    spray_speed_min: float = 1.0  # SPRAY_SPEED_MIN / 100
    shut_off_delay: float = 1.0
    turn_on_delay: float = 0.1
    step: float = 0.05  # sampling step along the flown path (m)


@dataclass(frozen=True)
class FlownPath:
    """Samples along the flown path: positions ``(M, 2)``, altitude, ground speed (m/s),
    time (s), whether the mission commands the sprayer and whether the pump runs."""

    points: np.ndarray
    altitudes: np.ndarray
    speed: np.ndarray
    time: np.ndarray
    commanded: np.ndarray
    pumping: np.ndarray
    corner_cut: float


@dataclass(frozen=True)
class FlownFigures:
    """Coverage the drone really achieves, beside the geometric plan's."""

    flight_time_s: float
    coverage_field: float
    coverage_reachable: float
    pump_paused_m: float  # sprayer commanded on but the pump stopped (m of path)
    pauses: int
    max_corner_cut_m: float


def _arc(vertex: np.ndarray, before: np.ndarray, after: np.ndarray, radius: float, samples: int):
    """Points of the arc of ``radius`` tangent to the legs ``before -> vertex -> after``."""
    a = (before - vertex) / np.hypot(*(before - vertex))
    b = (after - vertex) / np.hypot(*(after - vertex))
    half = math.acos(float(np.clip(a @ b, -1.0, 1.0))) / 2.0  # half the angle between the legs
    tangent = radius / math.tan(half)
    bisector = (a + b) / np.hypot(*(a + b))
    centre = vertex + bisector * radius / math.sin(half)
    start = vertex + a * tangent
    end = vertex + b * tangent
    s0 = math.atan2(*(start - centre)[::-1])
    s1 = math.atan2(*(end - centre)[::-1])
    sweep = (s1 - s0 + math.pi) % (2 * math.pi) - math.pi
    angles = s0 + sweep * np.linspace(0.0, 1.0, samples)
    return centre + radius * np.column_stack([np.cos(angles), np.sin(angles)])


def corner_stops(plan: Plan, min_turn_deg: float = 60.0) -> np.ndarray:
    """Waypoints where a mission should stop (a hold) so the vehicle passes exactly over
    them: sprayed turns sharper than ``min_turn_deg``, which a flown-through corner would
    cut and leave dry."""
    points, spray = plan.waypoints, plan.spray
    stops = np.zeros(len(points), bool)
    for k in range(1, len(points) - 1):
        a, b = points[k] - points[k - 1], points[k + 1] - points[k]
        if np.hypot(*a) <= 1e-9 or np.hypot(*b) <= 1e-9 or not (spray[k - 1] or spray[k]):
            continue
        turn = math.degrees(math.acos(float(np.clip(a @ b / (np.hypot(*a) * np.hypot(*b)), -1, 1))))
        stops[k] = turn > min_turn_deg
    return stops


def fly(
    plan: Plan,
    vehicle: Vehicle | None = None,
    model: AutopilotModel | None = None,
    stops: np.ndarray | None = None,
    hold: float = 0.0,
) -> FlownPath:
    """Simulate the flight of ``plan`` (see the module's text); at waypoints flagged in
    ``stops`` the mission holds for ``hold`` seconds, so the vehicle stops there instead of
    rounding the corner."""
    vehicle = vehicle or Vehicle(speed=plan.speed)
    model = model or AutopilotModel()
    stops = np.zeros(len(plan.waypoints), bool) if stops is None else np.asarray(stops, bool)
    points, spray, altitudes = plan.waypoints, plan.spray, plan.altitudes
    v = vehicle.speed
    # flown geometry: pieces of (points, speed cap, altitude, commanded spray)
    pieces: list[tuple[np.ndarray, float, float, bool]] = []
    worst_cut = 0.0
    cursor = points[0]
    n = len(points)
    for k in range(n - 1):
        seg_end = points[k + 1]
        exit_point = seg_end
        arc = None
        if 0 < k + 1 < n - 1:
            after = points[k + 2]
            legs = (np.hypot(*(seg_end - points[k])), np.hypot(*(after - seg_end)))
            same_level = altitudes[k] == altitudes[k + 1] == altitudes[k + 2]
            if min(legs) > 1e-6 and same_level and not stops[k + 1]:
                d_in = (seg_end - points[k]) / legs[0]
                d_out = (after - seg_end) / legs[1]
                turn = math.acos(float(np.clip(d_in @ d_out, -1.0, 1.0)))
                if turn > vehicle.turn_threshold and turn < math.pi - 1e-6:
                    half = (math.pi - turn) / 2.0
                    cut_radius = model.corner_cut / (1.0 / math.sin(half) - 1.0)
                    radius = min(
                        v * v / model.lateral_acceleration, cut_radius, 0.5 * min(legs) * math.tan(half)
                    )
                    arc = _arc(seg_end, points[k], after, radius, max(3, int(math.degrees(turn) / 5)))
                    exit_point = arc[0]
                    worst_cut = max(worst_cut, radius * (1.0 / math.sin(half) - 1.0))
        pieces.append(
            (
                np.array([cursor, exit_point]),
                v,
                float(altitudes[k + 1]),
                bool(spray[k]),
                hold if stops[k + 1] else 0.0,
            )
        )
        if arc is not None:
            cap = min(v, math.sqrt(model.lateral_acceleration * _radius_of(arc)))
            middle = len(arc) // 2
            pieces.append((arc[: middle + 1], cap, float(altitudes[k + 1]), bool(spray[k]), 0.0))
            pieces.append((arc[middle:], cap, float(altitudes[k + 1]), bool(spray[k + 1]), 0.0))
            cursor = arc[-1]
        else:
            cursor = seg_end
    return _profile(pieces, float(altitudes[0]), vehicle, model, worst_cut)


def _radius_of(arc: np.ndarray) -> float:
    chord = np.hypot(*(arc[-1] - arc[0]))
    mid = arc[len(arc) // 2]
    sagitta = np.hypot(*(mid - (arc[0] + arc[-1]) / 2))
    return float((chord * chord / 4 + sagitta * sagitta) / (2 * sagitta)) if sagitta > 1e-12 else math.inf


MAX_SAMPLES = 200_000


def _profile(
    pieces, start_altitude: float, vehicle: Vehicle, model: AutopilotModel, worst_cut: float
) -> FlownPath:
    total_length = sum(float(np.hypot(*np.diff(p[0], axis=0).T).sum()) for p in pieces)
    step = max(model.step, total_length / MAX_SAMPLES)  # long missions: coarser samples, bounded work
    xs, caps, alts, cmd, holds = [], [], [], [], []
    previous_alt = start_altitude
    for polyline, cap, altitude, commanded, hold in pieces:
        lengths = np.hypot(*np.diff(polyline, axis=0).T)
        total = float(lengths.sum())
        count = max(1, int(math.ceil(total / step)))
        s = np.linspace(0.0, total, count + 1)
        cumulative = np.concatenate([[0.0], np.cumsum(lengths)])
        x = np.column_stack(
            [np.interp(s, cumulative, polyline[:, 0]), np.interp(s, cumulative, polyline[:, 1])]
        )
        climb = altitude != previous_alt
        cap_array = np.full(len(x), cap)
        if climb:
            cap_array[0] = 0.0  # stop to climb or descend
        hold_array = np.zeros(len(x))
        if hold > 0:
            cap_array[-1] = 0.0  # stop at the waypoint and wait
            hold_array[-1] = hold
        previous_alt = altitude
        holds.append(hold_array)
        xs.append(x)
        caps.append(cap_array)
        alts.append(np.full(len(x), altitude))
        cmd.append(np.full(len(x), commanded))
    x = np.concatenate(xs)
    cap = np.concatenate(caps)
    altitude = np.concatenate(alts)
    commanded = np.concatenate(cmd)
    cap[0] = cap[-1] = 0.0
    ds = np.hypot(*np.diff(x, axis=0).T)
    speed = cap.copy()
    a = vehicle.acceleration
    for i in range(1, len(x)):
        speed[i] = min(speed[i], math.sqrt(speed[i - 1] ** 2 + 2 * a * ds[i - 1]))
    for i in range(len(x) - 2, -1, -1):
        speed[i] = min(speed[i], math.sqrt(speed[i + 1] ** 2 + 2 * a * ds[i]))
    mean = (speed[:-1] + speed[1:]) / 2.0
    with np.errstate(divide="ignore", invalid="ignore"):
        dt = np.where(ds > 0, ds / np.maximum(mean, 1e-9), 0.0)
    # between two samples where the vehicle stands (holds a few centimetres apart) it still
    # moves: accelerating and braking takes 2 sqrt(ds / a), the most any sample pair can take
    dt = np.minimum(dt, 2.0 * np.sqrt(ds / a))
    climbs = np.abs(np.diff(altitude)) / vehicle.vertical_speed
    waits = np.concatenate(holds)[:-1]
    time = np.concatenate([[0.0], np.cumsum(dt + climbs + waits)])
    pumping = _pump(speed, time, commanded, model)
    return FlownPath(x, altitude, speed, time, commanded, pumping, worst_cut)


def _pump(speed: np.ndarray, time: np.ndarray, commanded: np.ndarray, model: AutopilotModel) -> np.ndarray:
    """AC_Sprayer's state machine on the sampled speed profile."""
    on = np.zeros(len(speed), bool)
    spraying = False
    over_since = under_since = None
    for i in range(len(speed)):
        if not commanded[i]:
            spraying, over_since, under_since = False, None, None
        elif speed[i] >= model.spray_speed_min:
            under_since = None
            if not spraying:
                over_since = time[i] if over_since is None else over_since
                if time[i] - over_since > model.turn_on_delay:
                    spraying, over_since = True, None
        else:
            over_since = None
            if spraying:
                under_since = time[i] if under_since is None else under_since
                if time[i] - under_since > model.shut_off_delay:
                    spraying, under_since = False, None
        on[i] = spraying
    return on


def flown_figures(
    plan: Plan,
    vehicle: Vehicle | None = None,
    model: AutopilotModel | None = None,
    stops: np.ndarray | None = None,
    hold: float = 0.0,
) -> FlownFigures:
    """Coverage and time of the simulated flight (holds as in :func:`fly`)."""
    flown = fly(plan, vehicle, model, stops, hold)
    spray = flown.pumping[:-1] & flown.pumping[1:]
    wet = sprayed_region(flown.points, spray, plan.footprint, flown.altitudes, plan.altitude)
    field = plan.field.target
    reach = reachable(field, plan.footprint)
    covered = robust(shapely.intersection, wet, field).area
    covered_reach = robust(shapely.intersection, wet, reach).area
    ds = np.hypot(*np.diff(flown.points, axis=0).T)
    lost = flown.commanded[:-1] & ~spray
    starts = np.flatnonzero(lost & ~np.concatenate([[False], lost[:-1]]))
    vertical = 2.0 * plan.altitude / (vehicle or Vehicle(speed=plan.speed)).vertical_speed
    return FlownFigures(
        flight_time_s=float(flown.time[-1]) + vertical,
        coverage_field=covered / field.area,
        coverage_reachable=covered_reach / reach.area if reach.area > 0 else 1.0,
        pump_paused_m=float(ds[lost].sum()),
        pauses=int(len(starts)),
        max_corner_cut_m=flown.corner_cut,
    )


def recommend_spray_speed_min(
    plan: Plan,
    vehicle: Vehicle | None = None,
    model: AutopilotModel | None = None,
    stops: np.ndarray | None = None,
    hold: float = 0.0,
    tolerance: float = 1e-3,
) -> tuple[float, FlownFigures]:
    """The largest ``SPRAY_SPEED_MIN`` (m/s, from 1.0 down) whose flight loses less than
    ``tolerance`` of reachable coverage against the flight with the pump never pausing."""
    model = model or AutopilotModel()
    best = flown_figures(plan, vehicle, _with(model, spray_speed_min=0.0), stops, hold)
    for candidate in (1.0, 0.8, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1):
        figures = flown_figures(plan, vehicle, _with(model, spray_speed_min=candidate), stops, hold)
        if figures.coverage_reachable >= best.coverage_reachable - tolerance:
            return candidate, figures
    return 0.0, best


def _with(model: AutopilotModel, **changes) -> AutopilotModel:
    from dataclasses import replace

    return replace(model, **changes)
