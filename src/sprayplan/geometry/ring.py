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

    def edge_at(self, s: float | np.ndarray) -> int | np.ndarray:
        """Index of the edge holding arc length ``s`` (``0 <= s <= perimeter``; a vertex
        belongs to the edge it starts, the last vertex to the last edge)."""
        edge = (np.searchsorted(self.cumulative, s, side="right") - 1).clip(0, len(self.vertices) - 1)
        return int(edge) if np.ndim(edge) == 0 else edge

    def point_at(self, s: float) -> np.ndarray:
        """The ring point at arc length ``s``."""
        s = float(s) % self.perimeter
        edge = self.edge_at(s)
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
        px, py = self.vertices[:, 0], self.vertices[:, 1]  # edge starts (n,), broadcast over pairs
        d = cyclic_next(self.vertices) - self.vertices
        dx, dy = d[:, 0], d[:, 1]
        a = np.asarray(a, float)
        b = np.asarray(b, float)
        ax, ay = a[:, :1], a[:, 1:]  # (m, 1)
        bx, by = b[:, :1], b[:, 1:]
        length2 = np.maximum(dx * dx + dy * dy, 1e-300)
        # the edge's (unnormalised) normal is (-dy, dx)
        side_a = (ay - py) * dx - (ax - px) * dy
        side_b = (by - py) * dx - (bx - px) * dy
        flip = np.where(side_a * side_b > 0, 2.0 * side_b / length2, 0.0)  # mirror b in the edge's line
        mx, my = bx + flip * dy, by - flip * dx
        side_m = (my - py) * dx - (mx - px) * dy
        denom = side_a - side_m
        w = np.divide(side_a, denom, out=np.zeros_like(denom), where=np.abs(denom) > 1e-300)
        cx, cy = ax + w * (mx - ax), ay + w * (my - ay)
        t = (((cx - px) * dx + (cy - py) * dy) / length2).clip(0.0, 1.0)
        fx, fy = px + t * dx, py + t * dy
        cost = np.hypot(fx - ax, fy - ay) + np.hypot(fx - bx, fy - by)
        edge = np.argmin(cost, axis=1)
        rows = np.arange(len(edge))
        foot = np.column_stack([fx[rows, edge], fy[rows, edge]])
        return self.cumulative[edge] + t[rows, edge] * self.edge_lengths[edge], foot

    def loops(self, s: np.ndarray, ccw: bool) -> np.ndarray:
        """Once round the ring from each position ``s`` ``(m,)`` and back: ``(m, n + 2, 2)``,
        the start point, every vertex in walk order, the start point again (a vertex at the
        start repeats it; such zero-length steps are no move)."""
        n = len(self.vertices)
        s = np.asarray(s, float) % self.perimeter
        edge = self.edge_at(s)
        t = (s - self.cumulative[edge]) / np.maximum(self.edge_lengths[edge], 1e-300)
        start = self.vertices[edge] + t[:, None] * (self.vertices[(edge + 1) % n] - self.vertices[edge])
        step = np.arange(1, n + 1) if ccw else -np.arange(n)
        order = (edge[:, None] + step[None, :]) % n
        return np.concatenate([start[:, None], self.vertices[order], start[:, None]], axis=1)

    def nearest(self, point: np.ndarray) -> tuple[float, np.ndarray]:
        """Arc length and coordinates of the ring point nearest ``point``."""
        s, feet = self.nearest_many(np.reshape(point, (1, 2)))
        return float(s[0]), feet[0]

    def nearest_many(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`nearest` for each of ``points`` ``(m, 2)``: arc lengths ``(m,)`` and ring
        points ``(m, 2)``."""
        a = self.vertices
        d = cyclic_next(a) - a
        denom = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
        points = np.asarray(points, float)[:, None, :]  # (m, 1, 2)
        t = (np.einsum("mij,ij->mi", points - a, d) / denom).clip(0.0, 1.0)
        feet = a + t[..., None] * d
        gap = feet - points
        edge = np.argmin(np.hypot(gap[..., 0], gap[..., 1]), axis=1)
        rows = np.arange(len(edge))
        return self.cumulative[edge] + t[rows, edge] * self.edge_lengths[edge], feet[rows, edge]
