"""ArduCopter's jerk-limited speed profile along one straight leg (metres, seconds).

ArduCopter (4.1 and later) flies each leg of a waypoint mission along an S-curve
(``AP_Math/SCurve``): from rest it raises its acceleration with a jerk that itself rises
and falls as a raised cosine (the "snap" limit), accelerates, cruises, and brakes the same
way to rest at the destination. The limits are the leg's maximum speed ``WPNAV_SPEED``,
acceleration ``WPNAV_ACCEL``, jerk ``WPNAV_JERK`` and a snap derived from the attitude
controller's time constant ``ATC_INPUT_TC``; a leg too short to reach the speed peaks
lower. This module computes the profile's segment durations the way ``SCurve`` does for a
start from rest, and evaluates position, speed and acceleration at any times.

The acceleration phase is seven segments: jerk rising (raised cosine, ``tj``), jerk
constant (``t2``), jerk falling (``tj``), acceleration constant (``t4``), then the mirror
image that brings the acceleration back to zero; the braking phase mirrors the whole
acceleration phase in time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

RISE, CONSTANT, FALL = 0, 1, 2


@dataclass(frozen=True)
class Limits:
    """Speed (m/s), acceleration (m/s^2), jerk (m/s^3) and snap (m/s^4) limits of a leg."""

    speed: float
    acceleration: float
    jerk: float
    snap: float


def snap_limit(jerk: float, input_tc: float) -> float:
    """ArduCopter's snap limit (m/s^4) for a jerk limit (m/s^3) and ``ATC_INPUT_TC`` (s):
    the jerk may change as fast as the vehicle can change its lean, halved for margin."""
    return 0.5 * jerk * math.pi / (2.0 * max(input_tc, 0.1))


def _acceleration_phase(limits: Limits, half_length: float) -> tuple[float, float, float, float]:
    """``(jerk, tj, t2, t4)`` of the acceleration from rest within ``half_length`` metres
    (``SCurve::calculate_path`` with no initial speed)."""
    sm, jm, am, vm, length = limits.snap, limits.jerk, limits.acceleration, limits.speed, half_length
    if min(sm, jm, am, vm, length) <= 0:
        return 0.0, 0.0, 0.0, 0.0
    tj = jm * math.pi / (2.0 * sm)
    at = min(am, vm / (2.0 * tj), length / (4.0 * tj * tj))
    if at <= 0:
        return 0.0, 0.0, 0.0, 0.0
    if at < jm * tj:
        # too little room or speed for the full jerk pulse: shorten it
        tj = min(
            tj,
            (length * math.pi / (8.0 * sm)) ** 0.25,
            (vm * math.pi / (4.0 * sm)) ** (1 / 3),
            math.sqrt(am * math.pi / (2.0 * sm)),
        )
        jm = 2.0 * sm * tj / math.pi
        am = jm * tj
        if vm <= 2.0 * am * tj or length <= 4.0 * am * tj * tj:
            return jm, tj, 0.0, 0.0
        return jm, tj, 0.0, _constant_acceleration_time(am, jm, tj, vm, length)
    if vm < am * tj + am * am / jm or length < (am**3 + 2.0 * am * am * jm * tj) / (jm * jm) + am * tj * tj:
        # the acceleration never levels off: the largest peak the speed and length allow
        root = math.sqrt((4.0 * vm + jm * tj * tj) / jm)
        by_speed = max(-0.5 * jm * (tj + root), -0.5 * jm * (tj - root))
        q = jm * jm * tj * tj / 9.0
        y = jm * jm * length / 2.0 - 8.0 / 27.0 * jm**3 * tj**3 + jm * tj * (jm * jm * tj * tj) / 3.0
        x = math.sqrt(max(y * y - q**3, 0.0)) + y
        cube = math.copysign(abs(x) ** (1 / 3), x)
        by_length = -2.0 / 3.0 * jm * tj + (q / cube if cube else 0.0) + cube
        am = min(am, by_speed, by_length)
        return jm, tj, max(am / jm - tj, 0.0), 0.0
    return jm, tj, am / jm - tj, _constant_acceleration_time(am, jm, tj, vm, length)


def _constant_acceleration_time(am: float, jm: float, tj: float, vm: float, length: float) -> float:
    """Time (s) at constant acceleration: until the speed or the half length is used up."""
    by_speed = (vm - am * tj - am * am / jm) / am
    disc = (
        am**4 / 4.0 + am * am * jm * jm * tj * tj / 4.0 + 2.0 * am * jm * jm * length + am**3 * jm * tj / 2.0
    )
    base = -1.5 * am * am - 1.5 * am * jm * tj
    by_length = max(
        (base + math.sqrt(max(disc, 0.0))) / (am * jm), (base - math.sqrt(max(disc, 0.0))) / (am * jm)
    )
    return max(min(by_speed, by_length), 0.0)


def _segments_at(kinds, s, durations, jerks, a0, v0, p0):
    """Acceleration, speed and position ``s`` seconds into a jerk segment, for samples each
    in its own segment (``kinds``, ``durations``, ``jerks`` and the segment's starting
    state ``a0``, ``v0``, ``p0`` per sample): constant jerk, or for a rise or fall the jerk
    eased in or out along half a cosine."""
    base_a = a0
    base_v = v0 + a0 * s
    base_p = p0 + v0 * s + 0.5 * a0 * s * s
    plain = (kinds == CONSTANT) | (durations <= 0)
    with np.errstate(divide="ignore", invalid="ignore"):  # the plain segments' rows are not used
        k = durations / math.pi
        half = 0.5 * jerks
        phase = s / k
        sign = np.where(kinds == RISE, -1.0, 1.0)
        a = base_a + half * (s + sign * k * np.sin(phase))
        v = base_v + half * (0.5 * s * s - sign * k * k * (np.cos(phase) - 1.0))
        p = base_p + half * (s**3 / 6.0 + sign * k * k * (s - k * np.sin(phase)))
    return (
        np.where(plain, base_a + jerks * s, a),
        np.where(plain, base_v + 0.5 * jerks * s * s, v),
        np.where(plain, base_p + jerks * s**3 / 6.0, p),
    )


@dataclass(frozen=True, eq=False)
class Profile:
    """A rest-to-rest S-curve over ``length`` metres: segment kinds, durations and jerks,
    and the state (acceleration, speed, position) at each segment's start."""

    length: float
    kinds: tuple[int, ...]
    durations: np.ndarray
    jerks: np.ndarray
    starts: np.ndarray  # (k + 1,) start time of each segment, the last the end
    states: np.ndarray  # (k, 3) a, v, p at each segment's start
    peak_speed: float

    @property
    def duration(self) -> float:
        return float(self.starts[-1])

    @property
    def accel_end(self) -> float:
        """Time (s) the acceleration phase ends (``SCurve::time_accel_end``)."""
        return float(self.starts[7])

    @property
    def decel_start(self) -> float:
        """Time (s) the braking phase starts (``SCurve::time_decel_start``)."""
        return float(self.starts[8])

    def at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position (m), speed (m/s) and acceleration (m/s^2) along the leg at times ``t``
        (s; clamped to the profile)."""
        t = np.clip(np.asarray(t, float), 0.0, self.duration)
        index = np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.kinds) - 1)
        a, v, p = _segments_at(
            np.asarray(self.kinds)[index],
            t - self.starts[index],
            self.durations[index],
            self.jerks[index],
            *self.states[index].T,
        )
        return np.minimum(p, self.length), np.maximum(v, 0.0), a


@lru_cache(maxsize=4096)
def profile(length: float, limits: Limits) -> Profile:
    """The rest-to-rest S-curve over ``length`` metres (``SCurve::add_segments``); the same
    leg asked for again (a route timed piece by piece) is computed once."""
    jm, tj, t2, t4 = _acceleration_phase(limits, 0.5 * length)
    accel = [(RISE, tj, jm), (CONSTANT, t2, jm), (FALL, tj, jm), (CONSTANT, t4, 0.0)]
    accel += [(RISE, tj, -jm), (CONSTANT, t2, -jm), (FALL, tj, -jm)]
    decel = [(RISE, tj, -jm), (CONSTANT, t2, -jm), (FALL, tj, -jm), (CONSTANT, t4, 0.0)]
    decel += [(RISE, tj, jm), (CONSTANT, t2, jm), (FALL, tj, jm)]
    segments = [*accel, (CONSTANT, 0.0, 0.0), *decel]  # the cruise's duration is found below
    kinds = tuple(k for k, _, _ in segments)
    durations = np.array([d for _, d, _ in segments])
    jerks = np.array([j for _, _, j in segments])
    # each segment's change from rest (the cruise's is none), then chained from its start state
    changes = _segments_at(np.array(kinds), durations, durations, jerks, 0.0, 0.0, 0.0)
    da, dv, dp = (change.tolist() for change in changes)
    states = [(0.0, 0.0, 0.0)]
    for i, d in enumerate(durations.tolist()):
        a, v, p = states[-1]
        if i == len(accel):
            peak, accel_distance = v, p
            d = durations[i] = max(0.0, (length - 2.0 * accel_distance) / peak) if peak > 0 else 0.0
        states.append((a + da[i], v + a * d + dv[i], p + v * d + 0.5 * a * d * d + dp[i]))
    return Profile(
        float(length),
        kinds,
        durations,
        jerks,
        np.concatenate([[0.0], np.cumsum(durations)]),
        np.array(states[:-1]),
        float(peak),
    )
