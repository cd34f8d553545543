"""Vehicle limits and flight-time models (metres, seconds, radians).

Two models:

- :func:`turn_cost` is the seed paper's planning cost (its authors' code): distance over
  speed plus heading change over yaw rate;
- :func:`flight_time` is the judge's model of a multicopter flying waypoint to waypoint:
  a trapezoidal speed profile (accelerate, cruise, brake) between full stops, a full stop
  and a yaw in place at every turn sharper than ``turn_threshold``, gentler vertices flown
  through at speed, and a vertical take-off and landing at ``vertical_speed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geometry.polyline import cyclic_next, cyclic_previous, heading_changes, segment_lengths, turns_between

MOVING_M = 1e-9
"""Segments shorter than this (m) are no move: they neither take time nor turn the vehicle."""
TURN_MARGIN = 1e-9
"""Turns (rad) this close to ``turn_threshold`` are not counted as sure stops in a bound:
rounding may put them either side of it."""


@dataclass(frozen=True)
class Vehicle:
    """Flight limits: speeds in m/s, acceleration in m/s^2, angles in rad."""

    speed: float = 2.0
    acceleration: float = 1.0
    yaw_rate: float = math.radians(90.0)
    vertical_speed: float = 1.0
    turn_threshold: float = math.radians(10.0)

    def __post_init__(self) -> None:
        for name in ("speed", "acceleration", "yaw_rate", "vertical_speed"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InputError(f"vehicle {name.replace('_', ' ')} must be a positive number, got {value!r}")
        if not (0 <= self.turn_threshold < math.pi):
            raise InputError(f"turn threshold must be in [0, pi) rad, got {self.turn_threshold!r}")


def turn_cost(points: np.ndarray, speed: float, yaw_rate: float) -> float:
    """Seed-paper cost (s): path length / speed + total heading change / yaw rate."""
    return float(segment_lengths(points).sum() / speed + heading_changes(points).sum() / yaw_rate)


def trapezoid_time(distance: np.ndarray, speed: float, acceleration: float) -> np.ndarray:
    """Time (s) to fly ``distance`` (m) from rest to rest with the given limits."""
    distance = np.asarray(distance, float)
    ramp = speed * speed / acceleration
    return np.where(
        distance >= ramp,
        distance / speed + speed / acceleration,
        2.0 * np.sqrt(np.maximum(distance, 0.0) / acceleration),
    )


@dataclass(frozen=True)
class FlightTime:
    """Modelled flight time split by phase, all in seconds."""

    horizontal: float
    yaw: float
    vertical: float

    @property
    def total(self) -> float:
        return self.horizontal + self.yaw + self.vertical


def _trapezoid_position_time(d: np.ndarray, run: np.ndarray, speed: float, acceleration: float) -> np.ndarray:
    """Time (s) at distance ``d`` (m) into a rest-to-rest run of length ``run`` (m)."""
    d = np.minimum(np.maximum(d, 0.0), run)
    peak = np.minimum(speed, np.sqrt(acceleration * run))  # top speed reached in this run
    ramp = peak * peak / (2.0 * acceleration)  # accelerating (and braking) distance
    accel = np.sqrt(2.0 * np.maximum(d, 0.0) / acceleration)
    cruise = peak / acceleration + (d - ramp) / np.maximum(peak, 1e-12)
    total = 2.0 * peak / acceleration + np.maximum(run - 2.0 * ramp, 0.0) / np.maximum(peak, 1e-12)
    left = np.maximum(run - d, 0.0)
    brake = total - np.sqrt(2.0 * left / acceleration)
    return np.where(d <= ramp, accel, np.where(d <= run - ramp, cruise, brake))


def _timeline(points: np.ndarray, vehicle: Vehicle, altitudes: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per segment: horizontal time (its part of its run's trapezoid), yaw time (the turn
    in place before it, at a full stop) and climb time, all in seconds."""
    steps = segment_lengths(points)
    n = len(steps)
    climbs = np.abs(np.diff(altitudes)) if len(altitudes) > 1 else np.empty(0)
    moving = np.flatnonzero(steps > MOVING_M)
    horizontal = np.zeros(n)
    yaw = np.zeros(n)
    if len(moving):
        lengths = steps[moving]
        turns = heading_changes(points)  # at the joints between consecutive moving segments
        stop = turns > vehicle.turn_threshold
        if len(climbs):  # a climb between two horizontal moves also stops the vehicle
            climbed = np.concatenate([[0.0], np.cumsum(climbs)])
            stop |= climbed[moving[1:] + 1] - climbed[moving[:-1] + 1] > 1e-9
        run_id = np.concatenate([[0], np.cumsum(stop)])
        runs = np.bincount(run_id, weights=lengths)
        start_of_run = np.concatenate([[0.0], np.cumsum(runs)])[run_id]
        through = np.cumsum(lengths) - start_of_run  # distance into the run at each segment's end
        ends_run = np.concatenate([stop, [True]])
        through[ends_run] = runs[run_id[ends_run]]  # exact ends: the square roots of the
        # accelerating and braking times would magnify rounding
        run_length = runs[run_id]
        t_end = _trapezoid_position_time(through, run_length, vehicle.speed, vehicle.acceleration)
        begun = np.where(np.concatenate([[True], stop]), 0.0, through - lengths)
        t_start = _trapezoid_position_time(begun, run_length, vehicle.speed, vehicle.acceleration)
        horizontal[moving] = t_end - t_start
        yaw[moving[1:]] = np.where(stop, turns, 0.0) / vehicle.yaw_rate
    climb = climbs / vehicle.vertical_speed if len(climbs) else np.zeros(n)
    return horizontal, yaw, climb


def segment_times(points: np.ndarray, vehicle: Vehicle, altitudes: np.ndarray | None = None) -> np.ndarray:
    """Time (s) spent on each segment in :func:`flight_time`'s model (take-off and landing
    excluded); they add up to its total less the vertical legs at the ends."""
    points = np.asarray(points, float)
    altitudes = np.zeros(len(points)) if altitudes is None else np.asarray(altitudes, float)
    horizontal, yaw, climb = _timeline(points, vehicle, altitudes)
    return horizontal + yaw + climb


def flight_time(
    points: np.ndarray, vehicle: Vehicle, altitude: float = 0.0, altitudes: np.ndarray | None = None
) -> FlightTime:
    """Modelled time to take off to ``altitude`` (m), fly ``points`` and land.

    With per-waypoint ``altitudes`` the vehicle stops wherever the altitude changes and
    climbs or descends vertically at ``vertical_speed``; take-off and landing go to the
    first and from the last waypoint's altitude.
    """
    points = np.asarray(points, float)
    if altitudes is None:
        altitudes = np.full(len(points), float(altitude))
    altitudes = np.asarray(altitudes, float)
    horizontal, yaw, climb = _timeline(points, vehicle, altitudes)
    ends = max(float(altitudes[0]), 0.0) + max(float(altitudes[-1]), 0.0)
    return FlightTime(
        float(horizontal.sum()), float(yaw.sum()), float(climb.sum()) + ends / vehicle.vertical_speed
    )


def moving_length(points: np.ndarray) -> float:
    """Length (m) of a polyline's moves: its steps longer than :data:`MOVING_M`."""
    steps = segment_lengths(points)
    return float(steps[steps > MOVING_M].sum())


def least_flight_time(
    length: float, vehicle: Vehicle, altitude: float = 0.0, loop: np.ndarray | None = None
) -> float:
    """A lower bound (s) of :func:`flight_time` for any path of ``length`` metres flown at
    ``altitude`` (m): the whole length at cruise speed (a run from rest to rest never beats
    it), no yaw, and the take-off and landing. ``length`` counts the moves the model flies
    (see :func:`moving_length`): steps no longer than :data:`MOVING_M` take no time.

    With ``loop``, an open vertex ring ``(n, 2)`` (m) that the path flies once round,
    joining and leaving it at one point, the bound adds what the loop's own corners cost:
    every vertex sharper than ``turn_threshold`` is a stop with its yaw, and the stretch of
    loop between two such stops a run from rest to rest, save the one vertex (and its two
    stretches) where the path may join the loop. More stops elsewhere only add time (a run's
    time is concave in its length, so splitting it never saves any)."""
    bound = length / vehicle.speed + 2.0 * max(float(altitude), 0.0) / vehicle.vertical_speed
    if loop is None or len(loop) < 3:
        return bound
    edges = cyclic_next(loop) - loop
    turn = turns_between(cyclic_previous(edges), edges)
    stops = np.flatnonzero(turn > vehicle.turn_threshold + TURN_MARGIN)
    if len(stops) < 2:
        return bound
    position = np.concatenate([[0.0], np.cumsum(np.hypot(edges[:, 0], edges[:, 1]))])
    arcs = np.diff(np.append(position[stops], position[stops[0]] + position[-1]))
    penalty = trapezoid_time(arcs, vehicle.speed, vehicle.acceleration) - arcs / vehicle.speed
    yaw = turn[stops] / vehicle.yaw_rate
    # stop k lies between the stretches k - 1 and k
    joined = np.max(cyclic_previous(penalty) + penalty + yaw)
    return bound + float(penalty.sum() + yaw.sum() - joined)


def flight_times(
    points: np.ndarray, groups: np.ndarray, vehicle: Vehicle, altitude: float
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`flight_time` totals (s) and lengths (m) of many polylines at one ``altitude``
    (m) at once: ``points`` ``(N, 2)`` holds them one after another, ``groups`` ``(N,)``
    numbers each point's polyline ``0, 1, ...`` in ascending order. The same model, segment
    for segment; used to rank many candidate routes without building each one."""
    points = np.asarray(points, float)
    groups = np.asarray(groups)
    count = int(groups[-1]) + 1 if len(groups) else 0
    step = points[1:] - points[:-1]
    same = groups[1:] == groups[:-1]
    length = np.hypot(step[:, 0], step[:, 1])
    moving = np.flatnonzero(same & (length > MOVING_M))
    step, length, owner = step[moving], length[moving], groups[1:][moving]
    a, b = step[:-1], step[1:]
    turn = np.abs(np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]))
    joint = owner[1:] == owner[:-1]
    stop = joint & (turn > vehicle.turn_threshold)
    run = np.concatenate([[0], np.cumsum(stop | ~joint)])[: len(length)]
    runs = np.bincount(run, weights=length)
    run_owner = np.zeros(len(runs), int)
    run_owner[run] = owner
    horizontal = np.bincount(run_owner, trapezoid_time(runs, vehicle.speed, vehicle.acceleration), count)
    yaw = np.bincount(owner[1:], np.where(stop, turn, 0.0), count) / vehicle.yaw_rate
    vertical = 2.0 * max(float(altitude), 0.0) / vehicle.vertical_speed
    return horizontal + yaw + vertical, np.bincount(owner, length, count)
