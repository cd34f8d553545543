"""What ArduCopter really flies: S-curve legs, blended corners, holds, take-off and landing,
and the sprayer's own on/off logic (metres, seconds; ENU).

The model follows ArduCopter's waypoint navigation (``AC_WPNav`` with ``AP_Math/SCurve``,
4.1 and later):

- each leg is a jerk-limited S-curve from rest to rest (:mod:`sprayplan.vehicle.scurve`),
  at the mission's speed and ``WPNAV_ACCEL``, ``WPNAV_JERK``, with the snap set by
  ``ATC_INPUT_TC``; a climb or descent on a leg is limited by ``WPNAV_SPEED_UP``,
  ``WPNAV_SPEED_DN`` and ``WPNAV_ACCEL_Z``;
- at a waypoint without a hold, the next leg starts while the current one is still braking,
  the two profiles added up (which rounds the corner), at the first moment when the turn's
  mid point would lie within ``WPNAV_RADIUS`` of the waypoint, slower than either leg's top
  speed and with a horizontal acceleration below the corner acceleration
  (``WPNAV_ACCEL_C``, twice ``WPNAV_ACCEL`` when 0); otherwise the vehicle stops there;
- a waypoint with a hold (``param1``, whole seconds) is reached at rest and left after
  the hold; a ``DO_`` command after a waypoint runs when that waypoint is complete. Coming
  to rest, the vehicle overshoots its target along the approach by ``stop_overshoot`` times
  the approach leg's top speed (SITL: 0.13 m at 2 m/s, 0.3 m at 4 m/s) and settles back; a
  mission therefore stops that much short of each held corner and then steps onto it
  (:func:`mission_path`), so that the vehicle rests on the corner and leaves from it, and
  so at the landing point when the last leg sprays;
- a leg that starts from rest starts late: the vehicle settles after stopping, and
  ``AC_WPNav`` slows its target while the vehicle lags it (its tracking-time scale, filtered
  over ``WPNAV_ACCEL / WPNAV_JERK`` seconds), most after a reversal, whose residual motion
  points backwards along the new leg. The delay, ``restart_delay + reversal_delay x ((1 -
  cos turn) / 2)^4``, is fitted to SITL flights;
- take-off (``NAV_TAKEOFF``) spools up, slews the throttle until the vehicle lifts off, and
  climbs at ``WPNAV_SPEED_UP``; landing (``NAV_LAND``) descends at ``LAND_SPEED`` and
  disarms after touch-down. The times the autopilot spends before lifting off and after
  touching down are measured in SITL (``benchmarks/sitl_calibration.py``);
- the sprayer (``AC_Sprayer``) pumps only while the mission has it on and the ground speed
  is above ``SPRAY_SPEED_MIN``: it stops after more than 1 s below it and starts again
  after 0.1 s above it.

Across the track, the vehicle follows its navigation target as ArduCopter's position
controller makes it: position and velocity feedback (``PSC_POSXY_P``, ``PSC_VELXY_P``)
with the target's velocity and acceleration fed forward, the acceleration answering with
a lag (the lean it needs takes ``tracking_lag`` seconds, fitted to SITL), so it swings a
little wide of its target in a blended corner; along the track ``AC_WPNav`` keeps the
target with the vehicle (its tracking-time scale), so the vehicle is taken to be where the
target is. GNSS error is not modelled; it belongs in the planning margin. Parameters take
ArduCopter's defaults and can be read from a parameter file (:meth:`AutopilotModel.from_params`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from functools import lru_cache

import numpy as np

from ..core.plan import Plan
from ..core.track import Track
from ..errors import InputError
from .flight import Vehicle
from .scurve import Limits, Profile, profile, snap_limit

TICK_S = 0.0025
"""ArduCopter's navigation loop period (400 Hz): the corner test runs once per tick."""
MAX_SAMPLES = 200_000
"""At most this many samples per flight: past about 3 hours of flight the sampling interval
grows beyond :attr:`AutopilotModel.step` (bounded work on a 100 km² field)."""

PARAMETERS = {
    "WPNAV_ACCEL": ("wpnav_accel", 0.01),
    "WPNAV_ACCEL_C": ("wpnav_accel_c", 0.01),
    "WPNAV_JERK": ("wpnav_jerk", 1.0),
    "WPNAV_RADIUS": ("wpnav_radius", 0.01),
    "WPNAV_SPEED_UP": ("wpnav_speed_up", 0.01),
    "WPNAV_SPEED_DN": ("wpnav_speed_dn", 0.01),
    "WPNAV_ACCEL_Z": ("wpnav_accel_z", 0.01),
    "ATC_INPUT_TC": ("input_tc", 1.0),
    "PSC_POSXY_P": ("psc_posxy_p", 1.0),
    "PSC_VELXY_P": ("psc_velxy_p", 1.0),
    "LAND_SPEED": ("land_speed", 0.01),
    "SPRAY_SPEED_MIN": ("spray_speed_min", 0.01),
}
"""ArduCopter parameters the model reads, with the factor from their units to SI."""


@dataclass(frozen=True)
class AutopilotModel:
    """ArduCopter's navigation and sprayer settings (SI units; ArduCopter's defaults) and
    the times measured in SITL around take-off and landing."""

    wpnav_accel: float = 2.5
    wpnav_accel_c: float = 0.0  # 0: twice wpnav_accel
    wpnav_jerk: float = 1.0
    wpnav_radius: float = 2.0
    wpnav_speed_up: float = 2.5
    wpnav_speed_dn: float = 1.5
    wpnav_accel_z: float = 1.0
    input_tc: float = 0.15
    land_speed: float = 0.5
    spray_speed_min: float = 1.0  # SPRAY_SPEED_MIN / 100
    shut_off_delay: float = 1.0
    turn_on_delay: float = 0.1
    takeoff_delay: float = 3.2  # MISSION_START to lift-off (spool-up, TKOFF_SLEW_TIME), SITL
    landing_delay: float = 2.6  # touch-down to disarmed (land detector), SITL
    psc_posxy_p: float = 1.0
    psc_velxy_p: float = 2.0
    tracking_lag: float = 0.2  # s, the acceleration's lag behind its command, SITL
    stop_overshoot: float = 0.06  # s: overshoot of a held stop per m/s of approach speed, SITL
    restart_delay: float = 0.09  # every start from rest after a stop (s), SITL
    reversal_delay: float = 0.99  # more for a start back the way it came (s, x ((1 - cos turn) / 2)^4), SITL
    step: float = 0.05  # sampling interval of the flight (s)

    @classmethod
    def from_params(cls, values: dict[str, float], **overrides) -> AutopilotModel:
        """The model for a vehicle's parameters (ArduPilot names and units, as in a
        Mission Planner ``.param`` file, which lists every parameter: those the model does
        not use are passed over), with ``overrides`` of the model's own fields."""
        unknown = sorted(set(overrides) - {field.name for field in fields(cls)})
        if unknown:
            raise InputError(f"the autopilot model has no setting {', '.join(unknown)}")
        settings = {
            name: float(values[key]) * scale for key, (name, scale) in PARAMETERS.items() if key in values
        }
        return cls(**{**settings, **overrides})

    @property
    def corner_acceleration(self) -> float:
        return self.wpnav_accel_c if self.wpnav_accel_c > 0 else 2.0 * self.wpnav_accel


@dataclass(frozen=True)
class FlownPath:
    """Samples of the flight from ``MISSION_START`` to disarming: positions ``(M, 2)`` (m,
    ENU), altitude (m), ground speed (m/s), time (s), whether the mission commands the
    sprayer and whether the pump runs; the largest distance by which the path passes a
    waypoint (m), and when each plan waypoint was complete (s)."""

    points: np.ndarray
    altitudes: np.ndarray
    speed: np.ndarray
    time: np.ndarray
    commanded: np.ndarray
    pumping: np.ndarray
    corner_cut: float
    reached: np.ndarray

    @property
    def track(self) -> Track:
        return Track(self.time, self.points, self.altitudes, self.pumping)

    def with_pump(self, model: AutopilotModel) -> FlownPath:
        """The same flight with the pump run by ``model``'s sprayer settings."""
        return replace(self, pumping=pump(self.speed, self.time, self.commanded, model))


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


@dataclass(frozen=True, eq=False)
class _Leg:
    profile: Profile
    direction: np.ndarray  # unit vector, (3,) east, north, up
    start: float  # mission time the leg begins (s)
    waypoint: int  # plan index of its destination


def _leg_limits(delta: np.ndarray, speed: float, model: AutopilotModel) -> Limits:
    """Limits along a leg that climbs or descends: each axis within its own limit
    (``kinematic_limit``)."""
    horizontal = math.hypot(delta[0], delta[1])
    length = math.hypot(horizontal, delta[2])
    jerk = model.wpnav_jerk
    snap = snap_limit(jerk, model.input_tc)
    if abs(delta[2]) <= 1e-9 * length:
        return Limits(speed, model.wpnav_accel, jerk, snap)
    up = delta[2] > 0
    vertical_speed = model.wpnav_speed_up if up else model.wpnav_speed_dn
    cos, sin = horizontal / length, abs(delta[2]) / length
    limit_speed = min(speed / cos if cos > 1e-9 else math.inf, vertical_speed / sin)
    limit_accel = min(model.wpnav_accel / cos if cos > 1e-9 else math.inf, model.wpnav_accel_z / sin)
    return Limits(limit_speed, limit_accel, jerk, snap)


def _overlap(this: _Leg, after: _Leg, model: AutopilotModel) -> float | None:
    """How long (s) before ``this`` leg ends the ``after`` leg starts (ArduCopter's corner
    test, tick by tick), or ``None`` when the vehicle stops at the waypoint."""
    da, db = this.direction, after.direction
    if da[2] == 0.0 and db[2] == 0.0:  # level legs: only the angle between them matters
        cos = float(np.clip(da @ db, -1.0, 1.0))
        return _level_overlap(this.profile, after.profile, cos, model)
    return _overlap_of(this.profile, da, after.profile, db, model)


@lru_cache(maxsize=65536)
def _level_overlap(p: Profile, q: Profile, cos: float, model: AutopilotModel) -> float | None:
    """:func:`_overlap` of two level legs turning by ``acos(cos)``, once per pair (the
    profiles are cached, so a route timed again and again asks the same pairs)."""
    sin = math.sqrt(max(0.0, 1.0 - cos * cos))
    return _overlap_of(p, np.array([1.0, 0.0, 0.0]), q, np.array([cos, sin, 0.0]), model)


def _overlap_of(
    p: Profile, da: np.ndarray, q: Profile, db: np.ndarray, model: AutopilotModel
) -> float | None:
    first = max(p.decel_start, p.duration - q.accel_end)
    ticks = np.arange(math.ceil(first / TICK_S) * TICK_S, p.duration, TICK_S)
    # the test passes within the first few ticks nearly always: tried a growing chunk at a time
    start, size = 0, 32
    while start < len(ticks):
        remaining = p.duration - ticks[start : start + size]
        pos_a, vel_a, acc_a = p.at(p.duration - remaining / 2.0)
        pos_b, vel_b, acc_b = q.at(remaining / 2.0)
        pos = np.outer(pos_a - p.length, da) + np.outer(pos_b, db)
        vel = np.outer(vel_a, da) + np.outer(vel_b, db)
        acc = np.outer(acc_a, da) + np.outer(acc_b, db)
        ok = (
            (np.linalg.norm(pos, axis=1) < model.wpnav_radius)
            & (np.linalg.norm(vel, axis=1) < min(p.peak_speed, q.peak_speed))
            & (np.hypot(acc[:, 0], acc[:, 1]) < model.corner_acceleration)
            & (np.abs(acc[:, 2]) < model.wpnav_accel_z)
        )
        hits = np.flatnonzero(ok)
        if len(hits):
            return float(remaining[hits[0]])
        start, size = start + size, 4 * size
    return None


def _restart_delay(before: np.ndarray, after: np.ndarray, model: AutopilotModel) -> float:
    """How late (s) a leg starts from rest after the vehicle stopped at the end of one
    going ``before`` (unit vectors, 3D)."""
    reversal = (1.0 - float(np.clip(before @ after, -1.0, 1.0))) / 2.0
    return model.restart_delay + model.reversal_delay * reversal**4


def _vertical(height: float, speed: float, model: AutopilotModel) -> Profile:
    return profile(height, Limits(speed, model.wpnav_accel_z, 5.0, snap_limit(5.0, model.input_tc)))


@dataclass(frozen=True, eq=False)
class Schedule:
    """When each part of a mission flies (s from ``MISSION_START``): the legs with their
    start times, when each waypoint is complete, the climb and the descent, when the
    landing starts and when the motors stop."""

    legs: tuple[_Leg, ...]
    reached: np.ndarray
    climb: Profile
    descent: Profile
    landing_start: float
    total: float


OVERSHOOT_SETTLE_S = 0.4
"""Time (s) the overshoot of a stop takes to peak; it settles back over a few times this."""
SETTLED = 50.0
"""After this many :data:`OVERSHOOT_SETTLE_S` an overshoot is below 1e-19 of itself: the
samples after are left alone (a long mission's hundreds of stops each touched all of them)."""
MAX_COMPENSATION = 0.4
"""A held waypoint is moved back along its approach by at most this share of the leg."""
FINAL_STOP_HOLD_S = 1.0
"""The hold (s, ArduPilot's shortest) that makes the vehicle stop short of the landing point
when it arrives spraying."""


@dataclass(frozen=True, eq=False)
class MissionPath:
    """The waypoints a mission commands (m, ``(M, 2)``), their altitudes, holds (s) and the
    spray flag of each leg, and which plan waypoint each stands for (``waypoint``)."""

    points: np.ndarray
    altitudes: np.ndarray
    holds: np.ndarray
    spray: np.ndarray
    waypoint: np.ndarray

    def last_of(self) -> np.ndarray:
        """For each plan waypoint, the index of the last mission point standing for it."""
        last = np.zeros(int(self.waypoint.max()) + 1, int)
        last[self.waypoint] = np.arange(len(self.waypoint))
        return last


def mission_path(
    waypoints: np.ndarray,
    spray: np.ndarray,
    altitudes: np.ndarray,
    speed: float,
    holds: np.ndarray | None,
    model: AutopilotModel | None = None,
) -> MissionPath:
    """The mission for a path: every plan waypoint, but each held inner waypoint flown as
    a stop short of it along its approach by the overshoot the vehicle will make
    (``stop_overshoot`` times the approach leg's top speed, at most
    :data:`MAX_COMPENSATION` of the leg), held there, and then the waypoint itself, so that
    the vehicle comes to rest on the corner and its next leg starts from it (ArduPilot
    starts a leg from the last commanded waypoint, so moving the corner alone would skew the
    next leg by the overshoot). The short leg between the two takes the approach's spray
    flag: the sprayer switches where the plan does, on the corner. The vehicle stops at the
    last waypoint too, to land: reached with the sprayer on, it is flown the same way
    (held :data:`FINAL_STOP_HOLD_S`), so that the overshoot does not spray past it."""
    model = model or AutopilotModel()
    n = len(waypoints)
    holds = np.zeros(n) if holds is None else np.asarray(holds, float)
    points, heights, waits, flags, index = [waypoints[0]], [altitudes[0]], [holds[0]], [], [0]
    for k in range(1, n):
        shift = 0.0
        final = k == n - 1 and bool(spray[k - 1])
        if (final or k < n - 1 and holds[k] > 0) and model.stop_overshoot > 0:
            delta = np.append(waypoints[k] - waypoints[k - 1], altitudes[k] - altitudes[k - 1])
            length = float(np.linalg.norm(delta))
            horizontal = float(np.hypot(delta[0], delta[1]))
            if horizontal > 1e-6:
                peak = profile(length, _leg_limits(delta, speed, model)).peak_speed * horizontal / length
                shift = min(model.stop_overshoot * peak, MAX_COMPENSATION * horizontal)
        if shift > 1e-3:
            stop = waypoints[k] - shift * delta[:2] / horizontal
            points += [stop, waypoints[k]]
            heights += [altitudes[k], altitudes[k]]
            waits += [max(holds[k], FINAL_STOP_HOLD_S), holds[k]] if final else [holds[k], 0.0]
            flags += [spray[k - 1], spray[k - 1]]
            index += [k, k]
        else:
            points.append(waypoints[k])
            heights.append(altitudes[k])
            waits.append(holds[k])
            flags.append(spray[k - 1])
            index.append(k)
    return MissionPath(
        np.array(points), np.array(heights), np.array(waits), np.array(flags, bool), np.array(index)
    )


def mission_time(
    waypoints: np.ndarray,
    spray: np.ndarray,
    altitudes: np.ndarray,
    speed: float,
    holds: np.ndarray | None = None,
    model: AutopilotModel | None = None,
) -> float:
    """Seconds from ``MISSION_START`` to disarming of the mission for a path
    (:func:`mission_path`, :func:`schedule`)."""
    path = mission_path(waypoints, spray, altitudes, speed, holds, model)
    return schedule(path.points, path.altitudes, speed, path.holds, model).total


def schedule(
    waypoints: np.ndarray,
    altitudes: np.ndarray,
    speed: float,
    holds: np.ndarray | None = None,
    model: AutopilotModel | None = None,
) -> Schedule:
    """The timing of ArduCopter's flight of a mission through ``waypoints`` ``(N, 2)`` (m)
    at ``altitudes`` (m) and ``speed`` (m/s), holding ``holds[k]`` seconds at waypoint
    ``k`` (see the module's text); nothing is sampled, so it is cheap enough to time many
    candidate missions."""
    model = model or AutopilotModel()
    n = len(waypoints)
    holds = np.zeros(n) if holds is None else np.asarray(holds, float)
    points3 = np.column_stack([waypoints, altitudes])
    climb = _vertical(max(float(points3[0, 2]), 1e-3), model.wpnav_speed_up, model)
    clock = model.takeoff_delay + climb.duration
    reached = np.zeros(n)
    reached[0] = clock
    legs: list[_Leg] = []
    previous: _Leg | None = None
    last_direction: np.ndarray | None = None
    for k in range(1, n):
        delta = points3[k] - points3[k - 1]
        length = float(np.linalg.norm(delta))
        if length <= 1e-6:  # a repeated waypoint: its hold only
            clock = (previous.start + previous.profile.duration if previous else clock) + holds[k]
            reached[k] = clock
            previous = None  # the vehicle stands here: the next leg starts from rest
            continue
        direction = delta / length
        leg = _Leg(profile(length, _leg_limits(delta, speed, model)), direction, clock, k)
        overlap = None
        if previous is not None and holds[previous.waypoint] == 0.0 and previous.waypoint < n - 1:
            overlap = _overlap(previous, leg, model)
            end = previous.start + previous.profile.duration
            if overlap is not None:
                leg = replace(leg, start=end - overlap)
                reached[previous.waypoint] = end - overlap / 2.0
            else:
                reached[previous.waypoint] = end
                leg = replace(leg, start=end)
        if overlap is None and last_direction is not None:
            leg = replace(leg, start=leg.start + _restart_delay(last_direction, direction, model))
        legs.append(leg)
        previous = leg
        last_direction = direction
        clock = leg.start + leg.profile.duration + holds[k]
        reached[k] = clock
    descent = _vertical(max(float(points3[-1, 2]), 1e-3), model.land_speed, model)
    total = clock + descent.duration + model.landing_delay
    return Schedule(tuple(legs), reached, climb, descent, clock, total)


def fly(
    plan: Plan,
    vehicle: Vehicle | None = None,
    model: AutopilotModel | None = None,
    holds: np.ndarray | None = None,
) -> FlownPath:
    """Simulate ArduCopter flying ``plan``'s mission (see the module's text): take off at
    the first waypoint, fly every waypoint, holding ``holds[k]`` seconds at waypoint ``k``
    (the mission's ``param1``; :func:`sprayplan.vehicle.mission.mission_holds`), land at
    the last."""
    vehicle = vehicle or Vehicle(speed=plan.speed)
    model = model or AutopilotModel()
    path = mission_path(plan.waypoints, plan.spray, plan.altitudes, vehicle.speed, holds, model)
    timing = schedule(path.points, path.altitudes, vehicle.speed, path.holds, model)
    legs, climb, descent = timing.legs, timing.climb, timing.descent
    reached = timing.reached[path.last_of()]  # when each plan waypoint is complete
    landing_start, total = timing.landing_start, timing.total
    points3 = np.column_stack([path.points, path.altitudes])
    step = max(model.step, total / MAX_SAMPLES)
    time = np.arange(math.ceil(total / step) + 1) * step
    position = np.tile(points3[0], (len(time), 1))
    velocity = np.zeros((len(time), 3))
    acceleration = np.zeros((len(time), 3))
    finished = np.zeros((len(time) + 1, 3))  # legs done by each sample, summed below
    for leg in legs:
        # time is uniform: the leg is under way over one slice of samples, done after it
        first = int(np.searchsorted(time, leg.start, side="right"))
        end = int(np.searchsorted(time, leg.start + leg.profile.duration, side="left"))
        t = time[first:end] - leg.start
        s, v, a = leg.profile.at(t)
        position[first:end] += np.outer(s, leg.direction)
        velocity[first:end] += np.outer(v, leg.direction)
        acceleration[first:end] += np.outer(a, leg.direction)
        finished[end] += leg.profile.length * leg.direction
    position += np.cumsum(finished, axis=0)[:-1]
    if model.tracking_lag > 0:
        position[:, :2] += _cross_track(time, position[:, :2], velocity[:, :2], acceleration[:, :2], model)
    for leg in legs:  # the overshoot of every stop at a held waypoint, onto its corner
        corner = path.waypoint[leg.waypoint]
        if path.holds[leg.waypoint] > 0 and corner > 0:
            overshoot = np.hypot(*(plan.waypoints[corner] - path.points[leg.waypoint]))
            stop = leg.start + leg.profile.duration
            bump = slice(
                int(np.searchsorted(time, stop, side="right")),
                int(np.searchsorted(time, stop + SETTLED * OVERSHOOT_SETTLE_S, side="right")),
            )
            after = time[bump] - stop
            shape = after / OVERSHOOT_SETTLE_S * np.exp(1.0 - after / OVERSHOOT_SETTLE_S)
            unit = leg.direction[:2] / max(np.hypot(*leg.direction[:2]), 1e-12)
            # onto the corner, never past it: where the next leg runs on the same way (a
            # final stop before landing on the corner) the settling tail would carry it beyond
            short = (plan.waypoints[corner] - position[bump, :2]) @ unit
            position[bump, :2] += np.outer(np.minimum(overshoot * shape, np.maximum(short, 0.0)), unit)
    rising = time < reached[0]
    lift = np.clip(time[rising] - model.takeoff_delay, 0.0, None)
    position[rising, 2] = climb.at(lift)[0] if climb.length > 1e-3 else 0.0
    falling = time > landing_start
    drop = descent.at(time[falling] - landing_start)[0]
    position[falling, 2] = np.maximum(points3[-1, 2] - drop, 0.0)
    speed = np.hypot(velocity[:, 0], velocity[:, 1])
    commanded = _commanded(plan.spray, reached, time)
    pumping = pump(speed, time, commanded, model)
    cut = _corner_cut(plan.waypoints, position[:, :2], reached, time)
    return FlownPath(position[:, :2], position[:, 2], speed, time, commanded, pumping, cut, reached)


def _cross_track(time, target, velocity, acceleration, model: AutopilotModel) -> np.ndarray:
    """How far (m, ``(M, 2)``) the vehicle is beside its target, chasing it across the
    track (``(M, 2)`` target position, velocity and acceleration at the uniform ``time``
    samples): per axis the acceleration ``a`` answers ``kv (kp (x_t - x) + v_t - v) + a_t``
    with the lag ``tau``, a linear system run over the whole flight at once as three
    digital filters; of the difference only the part across the target's direction of
    travel is kept."""
    step = float(time[1] - time[0])
    filters = _chase_filters(model.psc_posxy_p, model.psc_velxy_p, model.tracking_lag, step)
    offset = target - target[0]  # from rest at the start
    chased = target[0] + _filtered(filters, (offset, velocity, acceleration))
    speed = np.hypot(velocity[:, 0], velocity[:, 1])
    moving = speed > 0.05
    normal = np.zeros_like(target)
    normal[moving] = np.column_stack([-velocity[moving, 1], velocity[moving, 0]]) / speed[moving, None]
    across = np.einsum("ij,ij->i", chased - target, normal)
    return normal * across[:, None]


RESPONSE_LEFT = 1e-20
"""The filters run in the frequency domain over enough zeros past the flight that this share
of their impulse response is left to wrap round (below rounding)."""


def _filtered(filters: tuple, inputs: tuple) -> np.ndarray:
    """The sum of the digital filters ``b_k / a`` (one denominator) each run over its input
    ``inputs[k]`` ``(M, ...)`` from rest (as the sum of ``scipy.signal.lfilter``'s):
    ``sum_i a_i y[n - i] = sum_k sum_i b_k,i u_k[n - i]``, the numerators convolved in time
    and the denominator divided out in the frequency domain (numpy's FFT) over zeros past
    the end until the response has decayed (:data:`RESPONSE_LEFT`, from its slowest pole),
    so that the circular solution is the causal one: ``scipy.signal`` takes 0.7 s to
    import, longer than the flight to model. A response that outlasts the flight (a chase
    barely damped, or unstable: ``tau kp >= 1``) is run in time by ``scipy.signal.lfilter``,
    whose recurrence is the definition: an unstable one grows every rounding error, and
    LAPACK's banded solve, which pivots, grew them otherwise (2e-7 m apart in 2,000 steps)."""
    a = filters[0][1]
    length = len(inputs[0])
    rhs = np.zeros(np.shape(inputs[0]))
    for (b, denominator), u in zip(filters, inputs, strict=True):
        if not np.array_equal(denominator, a):
            raise ValueError("the filters summed must share their denominator")
        columns = np.reshape(u, (length, -1))
        rhs += np.column_stack([np.convolve(c, b)[:length] for c in columns.T]).reshape(rhs.shape)
    slowest = float(np.abs(np.roots(a)).max()) if len(a) > 1 else 0.0
    if slowest >= 1.0:
        tail = np.inf  # the response never decays
    elif slowest > 0.0:
        tail = np.log(RESPONSE_LEFT) / np.log(slowest)
    else:
        tail = len(a)
    if tail > length:
        from scipy.signal import lfilter

        return lfilter([1.0], a, rhs, axis=0)
    size = 1 << int(np.ceil(np.log2(length + tail)))
    flat = np.reshape(rhs, (length, -1))
    spectrum = np.fft.rfft(flat, size, axis=0) / np.fft.rfft(a, size)[:, None]
    return np.fft.irfft(spectrum, size, axis=0)[:length].reshape(rhs.shape)


def _expm(matrix: np.ndarray) -> np.ndarray:
    """The exponential of a small square matrix: scaled by a power of two to a norm of at
    most 1/2, its Taylor series to 20 terms (the remainder below 1e-24), squared back."""
    norm = float(np.abs(matrix).sum(axis=0).max())
    squarings = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0 else 0
    scaled = matrix / 2.0**squarings
    term = np.eye(len(matrix))
    total = term.copy()
    for k in range(1, 21):
        term = term @ scaled / k
        total += term
    for _ in range(squarings):
        total = total @ total
    return total


@lru_cache(maxsize=8)
def _chase_filters(kp: float, kv: float, tau: float, step: float) -> tuple:
    """The chase (position out of target position, velocity and acceleration in) as three
    discrete transfer functions ``(b, a)`` for samples ``step`` seconds apart (zero-order
    hold: the augmented matrix's exponential; numerators as ``scipy.signal.ss2tf`` finds
    them, ``poly(A - B_k C) + (D_k - 1) poly(A)``)."""
    a_matrix = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-kv * kp / tau, -kv / tau, -1.0 / tau]])
    b_matrix = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [kv * kp / tau, kv / tau, 1.0 / tau]])
    c_matrix = np.array([[1.0, 0.0, 0.0]])
    augmented = np.zeros((6, 6))
    augmented[:3, :3], augmented[:3, 3:] = a_matrix, b_matrix
    exponential = _expm(augmented * step)
    ad, bd = exponential[:3, :3], exponential[:3, 3:]
    denominator = np.poly(ad)
    result = []
    for k in range(3):
        numerator = np.poly(ad - np.outer(bd[:, k], c_matrix[0])) - denominator  # D_k = 0
        result.append((numerator, denominator))
    return tuple(result)


def _commanded(spray: np.ndarray, reached: np.ndarray, time: np.ndarray) -> np.ndarray:
    """The sprayer as the mission sets it: the flag of segment ``k`` from the moment
    waypoint ``k`` is complete (its ``DO_SPRAYER`` runs then) until waypoint ``k + 1`` is."""
    segment = np.searchsorted(reached, time, side="right") - 1
    inside = (segment >= 0) & (segment < len(spray))
    return np.where(inside, np.asarray(spray, bool)[np.clip(segment, 0, len(spray) - 1)], False)


def _corner_cut(waypoints: np.ndarray, path: np.ndarray, reached: np.ndarray, time: np.ndarray) -> float:
    """Largest distance (m) between an inner waypoint and the flown path near the moment
    it was complete."""
    worst = 0.0
    # the samples within 5 s of each moment, found in the sorted times
    first = np.searchsorted(time, reached - 5.0, side="left")
    stop = np.searchsorted(time, reached + 5.0, side="right")
    for k in range(1, len(waypoints) - 1):
        window = slice(first[k], stop[k])
        near = np.abs(time[window] - reached[k]) <= 5.0
        if near.any():
            worst = max(worst, float(np.min(np.hypot(*(path[window][near] - waypoints[k]).T))))
    return worst


def pump(speed: np.ndarray, time: np.ndarray, commanded: np.ndarray, model: AutopilotModel) -> np.ndarray:
    """AC_Sprayer's state machine on the sampled speed profile: while commanded, the pump
    starts once the speed has stayed at or above ``spray_speed_min`` for more than
    ``turn_on_delay`` and stops once it has stayed below for more than ``shut_off_delay``;
    it stops at once when the command ends. Run stretch by stretch of the speed being over
    or under (the state carries only from one stretch to the next)."""
    on = np.zeros(len(speed), bool)
    commanded = np.asarray(commanded, bool)
    over = np.asarray(speed) >= model.spray_speed_min
    # stretches of one command and one side of the threshold: (first, last + 1)
    change = np.flatnonzero((np.diff(commanded) != 0) | (np.diff(over) != 0)) + 1
    bounds = np.concatenate([[0], change, [len(speed)]])
    spraying = False
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        if not commanded[a]:
            spraying = False
            continue
        since = time[a:b] - time[a]
        if over[a] and not spraying:
            started = np.flatnonzero(since > model.turn_on_delay)
            if len(started):
                on[a + started[0] : b] = True
                spraying = True
        elif not over[a] and spraying:
            stopped = np.flatnonzero(since > model.shut_off_delay)
            on[a : b if not len(stopped) else a + stopped[0]] = True
            spraying = not len(stopped)
        else:
            on[a:b] = spraying
    return on
