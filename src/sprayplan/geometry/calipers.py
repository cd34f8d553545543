"""Rotating calipers on a convex polygon (counter-clockwise ring, metres).

For every edge ``i`` (from vertex ``i`` to ``i + 1``) the antipodal vertex is the vertex
farthest from the edge's supporting line; the distance is the polygon's width across that
edge. Rotating calipers find all of them in O(n): the farthest vertex only moves forward
as the edge advances around the ring (here found for all edges at once).
"""

from __future__ import annotations

import numpy as np

from .polyline import cyclic_next


def edge_angles_unwrapped(ring: np.ndarray) -> np.ndarray:
    """Direction (rad) of each edge of a convex counter-clockwise ``ring``, increasing from
    the first edge's: a convex ring turns left by less than half a turn at every vertex, so a
    drop of more than ``pi`` between consecutive ``atan2`` values is a wrap (``np.unwrap``
    without its overhead)."""
    d = cyclic_next(ring) - ring
    angle = np.arctan2(d[:, 1], d[:, 0])
    wraps = np.concatenate(([0.0], np.cumsum(angle[1:] - angle[:-1] < -np.pi)))
    return angle + 2.0 * np.pi * wraps


def edge_heights(ring: np.ndarray, edge: int, vertices: np.ndarray | int) -> np.ndarray:
    """Distance (m) of ``vertices`` (indices) inside the supporting line of ``edge``."""
    n = len(ring)
    a = ring[edge]
    d = ring[(edge + 1) % n] - a
    rel = ring[np.asarray(vertices)] - a
    return (d[0] * rel[..., 1] - d[1] * rel[..., 0]) / np.hypot(d[0], d[1])


def edge_antipodes(ring: np.ndarray) -> np.ndarray:
    """Antipodal vertex index for each edge of a convex counter-clockwise ``ring``.

    The calipers' rotation in closed form: the vertex farthest from edge ``i``'s line is
    the one whose cone of outward normals holds the direction opposite the edge's, i.e.
    the first vertex ``j`` whose following edge turns at least half a turn from edge ``i``
    (edge directions increase monotonically round a convex ring); a binary search over
    the unwrapped edge angles, O(n log n) and vectorised. Of two vertices equally far (an
    edge parallel to ``i``), the first counter-clockwise."""
    n = len(ring)
    if n < 3:
        raise ValueError("rotating calipers need a polygon with at least 3 vertices")
    angle = edge_angles_unwrapped(ring)
    angle = angle - angle[0]
    turns = np.concatenate([angle, angle + 2.0 * np.pi, [angle[0] + 4.0 * np.pi]])
    tolerance = 1e-12 * 2.0 * np.pi
    j = np.searchsorted(turns, angle + np.pi - tolerance, side="left")
    antipodes = j % n
    # a hair of rounding can pick the neighbour of the farthest vertex: settle on the farther
    # (the one before it first)
    before, at, after = edge_heights_many(ring, np.arange(n), (antipodes + np.array([[-1], [0], [1]])) % n)
    margin = at * (1 + 1e-12) + 1e-12
    shift = np.where(before > margin, -1, np.where(after > margin, 1, 0))
    antipodes = (antipodes + shift) % n
    return antipodes


def edge_heights_many(ring: np.ndarray, edges: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Distance (m) of vertex ``vertices[..., k]`` inside the supporting line of ``edges[k]``
    (``vertices`` may stack several rows of vertices per edge)."""
    n = len(ring)
    a = ring[edges]
    d = ring[(edges + 1) % n] - a
    rel = ring[vertices] - a
    return (d[:, 0] * rel[..., 1] - d[:, 1] * rel[..., 0]) / np.hypot(d[:, 0], d[:, 1])


def edge_antipodes_brute_force(ring: np.ndarray) -> np.ndarray:
    """Reference O(n^2) version of :func:`edge_antipodes` for tests."""
    n = len(ring)
    return np.array([int(np.argmax(edge_heights(ring, i, np.arange(n)))) for i in range(n)])


def widths(ring: np.ndarray, antipodes: np.ndarray | None = None) -> np.ndarray:
    """Width (m) of the polygon across each edge."""
    if antipodes is None:
        antipodes = edge_antipodes(ring)
    return edge_heights_many(ring, np.arange(len(ring)), antipodes)


def min_width_edge(ring: np.ndarray) -> tuple[int, float]:
    """Edge index across which the polygon is thinnest, and that width (m)."""
    w = widths(ring)
    i = int(np.argmin(w))
    return i, float(w[i])


def extents(ring: np.ndarray, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least and greatest projection (m) of a convex counter-clockwise ``ring`` onto the
    unit directions ``angles`` (rad), O(log n) each: the farthest vertex in a direction
    ``a`` is where the edge directions pass ``a + pi / 2`` (a binary search over the
    unwrapped edge angles), checked against its neighbours for rounding."""
    ring = np.asarray(ring, float)
    n = len(ring)
    edge_angle = edge_angles_unwrapped(ring)
    base = edge_angle[0]

    def farthest(direction: np.ndarray) -> np.ndarray:
        wanted = (direction + np.pi / 2.0 - base) % (2.0 * np.pi) + base
        j = np.searchsorted(edge_angle, wanted, side="left") % n
        unit = np.column_stack([np.cos(direction), np.sin(direction)])
        around = (j[:, None] + np.arange(-1, 2)[None, :]) % n
        return np.einsum("kmj,kj->km", ring[around], unit).max(axis=1)

    angles = np.asarray(angles, float)
    return -farthest(angles + np.pi), farthest(angles)
