"""Walks along the boundary of a convex polygon (metres, arc-length positions).

A point on the ring is located by its arc length ``s`` from vertex 0, counter-clockwise.
Walks return the vertices passed between two positions, so a route that follows the
boundary never cuts a corner and never leaves the polygon.
"""

from __future__ import annotations

import numpy as np

from .polyline import cyclic_next

_EPS = 1e-9


class Ring:
    """Counter-clockwise open vertex ring ``(n, 2)`` with cumulative arc lengths."""

    __slots__ = ("vertices", "edge_lengths", "cumulative")

    def __init__(self, vertices: np.ndarray) -> None:
        self.vertices = np.asarray(vertices, float)
        edges = cyclic_next(self.vertices) - self.vertices
        self.edge_lengths = np.hypot(edges[:, 0], edges[:, 1])
        self.cumulative = np.concatenate([[0.0], np.cumsum(self.edge_lengths)])

    @property
    def perimeter(self) -> float:
        return float(self.cumulative[-1])

    def position(self, point: np.ndarray, edge: int | np.ndarray) -> np.ndarray:
        """Arc length of points lying on ring edges ``edge``."""
        edge = np.asarray(edge)
        start = self.vertices[edge]
        along = np.hypot(*(np.asarray(point, float) - start).T)
        return self.cumulative[edge] + np.minimum(along, self.edge_lengths[edge])

    def point_at(self, s: float) -> np.ndarray:
        """The ring point at arc length ``s``."""
        s = float(s) % self.perimeter
        edge = min(int(np.searchsorted(self.cumulative, s, side="right")) - 1, len(self.vertices) - 1)
        t = (s - self.cumulative[edge]) / max(self.edge_lengths[edge], 1e-300)
        following = self.vertices[(edge + 1) % len(self.vertices)]
        return self.vertices[edge] + t * (following - self.vertices[edge])

    def arc(self, s_from: float, s_to: float, ccw: bool) -> float:
        """Length of the walk from ``s_from`` to ``s_to``."""
        delta = (s_to - s_from) if ccw else (s_from - s_to)
        return float(delta % self.perimeter)

    def contains(self, s_from: float, s_to: float, s_x: float, ccw: bool) -> bool:
        """Whether ``s_x`` lies strictly inside the walk from ``s_from`` to ``s_to``."""
        inside = self.arc(s_from, s_x, ccw)
        return _EPS < inside < self.arc(s_from, s_to, ccw) - _EPS

    def walk_indices(self, s_from: float, s_to: float | None, ccw: bool) -> np.ndarray:
        """Indices of the vertices passed walking from ``s_from`` to ``s_to`` (``None``:
        once round, back to ``s_from``), in walk order."""
        perimeter = self.perimeter
        ahead = (self.cumulative[:-1] - s_from) if ccw else (s_from - self.cumulative[:-1])
        ahead = ahead % perimeter
        limit = perimeter if s_to is None else self.arc(s_from, s_to, ccw)
        tol = _EPS * max(perimeter, 1.0)
        take = np.flatnonzero((ahead > tol) & (ahead < limit - tol))
        return take[np.argsort(ahead[take], kind="stable")]

    def walk(self, s_from: float, s_to: float | None, ccw: bool) -> np.ndarray:
        """Vertices passed walking from ``s_from`` to ``s_to`` (``None``: once round, back to
        ``s_from``), in walk order, ``(m, 2)``."""
        return self.vertices[self.walk_indices(s_from, s_to, ccw)]

    def vertex_at(self, s: float) -> int | None:
        """Index of the vertex at arc length ``s``, if ``s`` is (within rounding) a vertex."""
        tol = _EPS * max(self.perimeter, 1.0)
        gap = np.abs((self.cumulative[:-1] - s + self.perimeter / 2) % self.perimeter - self.perimeter / 2)
        k = int(np.argmin(gap))
        return k if gap[k] <= tol else None

    def best_waypoint(self, a: np.ndarray, b: np.ndarray) -> tuple[float, np.ndarray]:
        """Arc length and coordinates of the ring point ``x`` minimising ``|a x| + |x b|``:
        the cheapest place to touch the ring on the way from ``a`` to ``b``."""
        s, x = self.best_waypoints(np.reshape(a, (1, 2)), np.reshape(b, (1, 2)))
        return float(s[0]), x[0]

    def best_waypoints(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`best_waypoint` for many pairs ``a[k], b[k]`` ``(m, 2)`` at once: arc
        lengths ``(m,)`` and points ``(m, 2)``. On each edge the best point is where the
        straight line from ``a`` to ``b`` (or to ``b`` mirrored in the edge's line, when both
        lie on one side) crosses it, clamped to the edge."""
        p = self.vertices[None, :, :]
        d = cyclic_next(self.vertices)[None, :, :] - p
        a = np.asarray(a, float)[:, None, :]
        b = np.asarray(b, float)[:, None, :]
        length2 = np.maximum(np.einsum("...j,...j->...", d, d), 1e-300)
        normal = np.stack([-d[..., 1], d[..., 0]], axis=-1)
        side_a = np.einsum("...j,...j->...", a - p, normal)
        side_b = np.einsum("...j,...j->...", b - p, normal)
        mirror = np.where(
            (side_a * side_b > 0)[..., None], b - 2.0 * (side_b / length2)[..., None] * normal, b
        )
        side_m = np.einsum("...j,...j->...", mirror - p, normal)
        denom = side_a - side_m
        with np.errstate(divide="ignore", invalid="ignore"):
            w = np.where(np.abs(denom) > 1e-300, side_a / denom, 0.0)
        cross = a + w[..., None] * (mirror - a)
        t = (np.einsum("...j,...j->...", cross - p, d) / length2).clip(0.0, 1.0)
        foot = p + t[..., None] * d
        to_a, to_b = foot - a, foot - b
        cost = np.hypot(to_a[..., 0], to_a[..., 1]) + np.hypot(to_b[..., 0], to_b[..., 1])
        edge = np.argmin(cost, axis=1)
        rows = np.arange(len(edge))
        return self.cumulative[edge] + t[rows, edge] * self.edge_lengths[edge], foot[rows, edge]

    def loops(self, s: np.ndarray, ccw: bool) -> np.ndarray:
        """Once round the ring from each position ``s`` ``(m,)`` and back: ``(m, n + 2, 2)``,
        the start point, every vertex in walk order, the start point again (a vertex at the
        start repeats it; such zero-length steps are no move)."""
        n = len(self.vertices)
        s = np.asarray(s, float) % self.perimeter
        edge = np.minimum(np.searchsorted(self.cumulative, s, side="right") - 1, n - 1)
        t = (s - self.cumulative[edge]) / np.maximum(self.edge_lengths[edge], 1e-300)
        start = self.vertices[edge] + t[:, None] * (self.vertices[(edge + 1) % n] - self.vertices[edge])
        step = np.arange(1, n + 1) if ccw else -np.arange(n)
        order = (edge[:, None] + step[None, :]) % n
        return np.concatenate([start[:, None], self.vertices[order], start[:, None]], axis=1)

    def nearest(self, point: np.ndarray) -> tuple[float, np.ndarray]:
        """Arc length and coordinates of the ring point nearest ``point``."""
        a = self.vertices
        d = cyclic_next(a) - a
        denom = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
        t = (np.einsum("ij,ij->i", np.asarray(point, float) - a, d) / denom).clip(0.0, 1.0)
        foot = a + t[:, None] * d
        gap = foot - point
        edge = int(np.argmin(np.hypot(gap[:, 0], gap[:, 1])))
        return float(self.cumulative[edge] + t[edge] * self.edge_lengths[edge]), foot[edge]
