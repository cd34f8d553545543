"""Polylines with per-segment spray flags (ENU metres, radians)."""

from __future__ import annotations

import numpy as np

_DUPLICATE_M = 1e-9


def drop_zero_segments(
    points: np.ndarray, spray: np.ndarray, altitudes: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray] | tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Remove segments of zero length (and, with ``altitudes``, no climb or descent); a
    single point stays as a two-point hover segment."""
    points = np.asarray(points, float)
    spray = np.asarray(spray, bool)
    if len(points) < 2:
        return (points, spray) if altitudes is None else (points, spray, np.asarray(altitudes, float))
    moves = segment_lengths(points) > _DUPLICATE_M
    if altitudes is not None:
        altitudes = np.asarray(altitudes, float)
        nominal = np.isnan(altitudes)  # NaN stands for the nominal altitude
        with np.errstate(invalid="ignore"):
            climbs = np.abs(np.diff(altitudes)) > _DUPLICATE_M
        moves |= climbs | (nominal[:-1] != nominal[1:])
    # a sprayed segment standing alone (a hover that sprays) is kept even without length
    alone = spray & ~np.concatenate([[False], spray[:-1]]) & ~np.concatenate([spray[1:], [False]])
    moves |= alone
    if not moves.any():
        idx = np.array([0, len(points) - 1])
        flags = np.array([bool(spray.any())])
    else:
        idx = np.concatenate([[0], np.flatnonzero(moves) + 1])
        flags = spray[moves]
    if altitudes is None:
        return points[idx], flags
    return points[idx], flags, altitudes[idx]


def cyclic_next(values: np.ndarray) -> np.ndarray:
    """Each element's successor round a cyclic sequence (``np.roll(values, -1, axis=0)``,
    without its overhead: this sits in the planners' hot loops)."""
    return np.concatenate((values[1:], values[:1]))


def cyclic_previous(values: np.ndarray) -> np.ndarray:
    """Each element's predecessor round a cyclic sequence (``np.roll(values, 1, axis=0)``)."""
    return np.concatenate((values[-1:], values[:-1]))


def signed_area(ring: np.ndarray) -> float:
    """Signed area (m²) of an open vertex ring ``(n, 2)``: positive counter-clockwise."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, cyclic_next(y)) - np.dot(cyclic_next(x), y))


def segment_lengths(points: np.ndarray) -> np.ndarray:
    """Length (m) of each segment of a polyline ``(N, 2)``: ``(N - 1,)``."""
    points = np.asarray(points, float)
    step = points[1:] - points[:-1]
    return np.hypot(step[:, 0], step[:, 1])


def path_length(points: np.ndarray) -> float:
    """Length (m) of a polyline."""
    return float(segment_lengths(points).sum())


def heading_changes(points: np.ndarray) -> np.ndarray:
    """Absolute heading change (rad, in [0, pi]) at each interior vertex, ignoring
    zero-length segments."""
    points = np.asarray(points, float)
    d = np.diff(points, axis=0)
    d = d[np.hypot(d[:, 0], d[:, 1]) > _DUPLICATE_M]
    if len(d) < 2:
        return np.empty(0)
    a, b = d[:-1], d[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = np.einsum("ij,ij->i", a, b)
    return np.abs(np.arctan2(cross, dot))


def turns_between(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Heading change (rad, in [0, pi]) from direction ``u`` to ``w`` (rows ``(k, 2)``); 0
    where either is a point, as a polyline's zero-length segments do not turn it."""
    cross = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    dot = u[:, 0] * w[:, 0] + u[:, 1] * w[:, 1]
    moving = (np.hypot(u[:, 0], u[:, 1]) > _DUPLICATE_M) & (np.hypot(w[:, 0], w[:, 1]) > _DUPLICATE_M)
    return np.where(moving, np.abs(np.arctan2(cross, dot)), 0.0)


class PathBuilder:
    """Accumulates a polyline, the spray flag of every segment it adds and, optionally,
    each point's altitude (m; NaN stands for the plan's nominal altitude)."""

    def __init__(self, start: np.ndarray, altitude: float = np.nan) -> None:
        self._points: list[np.ndarray] = [np.asarray(start, float).reshape(1, 2)]
        self._counts: list[int] = [1]
        self._spray: list[bool] = []  # per piece after the start
        self._altitudes: list[float] = [altitude]  # per piece, the start's first

    def extend(self, points: np.ndarray, spray: bool, altitude: float = np.nan) -> PathBuilder:
        """Fly through ``points`` (``(m, 2)`` or one point) with the sprayer on or off, at
        ``altitude``."""
        points = np.asarray(points, float).reshape(-1, 2)
        if len(points):
            self._points.append(points)
            self._counts.append(len(points))
            self._spray.append(bool(spray))
            self._altitudes.append(altitude)
        return self

    @property
    def last(self) -> np.ndarray:
        return self._points[-1][-1]

    def _flags(self) -> np.ndarray:
        return np.repeat(np.array(self._spray, bool), self._counts[1:])

    def build(self) -> tuple[np.ndarray, np.ndarray]:
        """Waypoints ``(N, 2)`` and spray flags ``(N - 1,)``, zero-length segments removed."""
        return drop_zero_segments(np.concatenate(self._points), self._flags())

    def build_profile(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Waypoints, spray flags and altitudes ``(N,)`` (NaN: nominal); segments that
        neither move nor climb are removed."""
        altitudes = np.repeat(np.array(self._altitudes, float), self._counts)
        return drop_zero_segments(np.concatenate(self._points), self._flags(), altitudes)


def dedupe(points: np.ndarray) -> np.ndarray:
    """Drop points repeating their predecessor."""
    points = np.asarray(points, float)
    if len(points) < 2:
        return points
    return points[np.concatenate([[True], segment_lengths(points) > _DUPLICATE_M])]
