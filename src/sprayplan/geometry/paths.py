"""Shortest paths that stay inside a region (polygon with holes, metres).

The shortest path between two points of a polygonal region bends only at the region's
reflex vertices, so it is found on the visibility graph over those vertices (plus the two
end points): an edge joins every pair that sees each other inside the region, and
Dijkstra (``scipy.sparse.csgraph``) does the rest. Visibility is tested with shapely on a
region grown by a hair (``TOLERANCE``), so paths may run along the boundary.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry

TOLERANCE = 1e-7


def _reflex_vertices(region: BaseGeometry) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices where the region's interior angle exceeds 180 degrees, with their ring
    neighbours before and after."""
    found = []
    for polygon in getattr(region, "geoms", [region]):
        polygon = shapely.orient_polygons(polygon)  # exterior counter-clockwise, holes clockwise
        for ring in [polygon.exterior, *polygon.interiors]:
            xy = np.asarray(ring.coords)[:-1]
            if len(xy) < 3:
                continue
            before = np.roll(xy, 1, axis=0)
            after = np.roll(xy, -1, axis=0)
            a, b = xy - before, after - xy
            cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
            reflex = cross < -1e-12  # a right turn walking with the interior on the left
            found.append(np.stack([xy[reflex], before[reflex], after[reflex]]))
    if not found:
        return np.empty((0, 2)), np.empty((0, 2)), np.empty((0, 2))
    nodes, before, after = np.concatenate(found, axis=1)
    return nodes, before, after


def _tangent_at(nodes: np.ndarray, before: np.ndarray, after: np.ndarray, others: np.ndarray) -> np.ndarray:
    """``(len(nodes), len(others))``: whether the line from each node to each other point
    leaves both of the node's neighbours on one side. A shortest path bends round a reflex
    vertex, so only such lines can be the legs on either side of it."""
    d = others[None, :, :] - nodes[:, None, :]
    p = (before - nodes)[:, None, :]
    q = (after - nodes)[:, None, :]
    side_p = d[..., 0] * p[..., 1] - d[..., 1] * p[..., 0]
    side_q = d[..., 0] * q[..., 1] - d[..., 1] * q[..., 0]
    return side_p * side_q >= -1e-12


class ShortestPaths:
    """Shortest paths inside ``region`` between arbitrary points of it."""

    def __init__(self, region: BaseGeometry) -> None:
        self.region = region
        self._inside = shapely.buffer(region, TOLERANCE, quad_segs=1)
        shapely.prepare(self._inside)
        self.nodes, self._before, self._after = _reflex_vertices(region)
        tangent = _tangent_at(self.nodes, self._before, self._after, self.nodes)
        self._graph = self._visibility(self.nodes, self.nodes, tangent & tangent.T)

    def sees(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Whether each segment ``a[i] -> b[i]`` lies inside the region."""
        a = np.atleast_2d(a)
        b = np.atleast_2d(b)
        lines = shapely.linestrings(np.stack([a, b], axis=1))
        same = np.all(np.isclose(a, b), axis=1)
        return same | shapely.covers(self._inside, lines)

    def _visibility(self, a: np.ndarray, b: np.ndarray, useful: np.ndarray | None = None) -> np.ndarray:
        """Matrix of lengths of visible segments between point sets (inf where hidden or
        not ``useful``)."""
        result = np.full((len(a), len(b)), np.inf)
        if len(a) == 0 or len(b) == 0:
            return result
        ia, ib = np.nonzero(np.ones((len(a), len(b)), bool) if useful is None else useful)
        visible = self.sees(a[ia], b[ib])
        result[ia[visible], ib[visible]] = np.hypot(*(a[ia[visible]] - b[ib[visible]]).T)
        return result

    def _to_nodes(self, points: np.ndarray) -> np.ndarray:
        tangent = _tangent_at(self.nodes, self._before, self._after, points)
        return self._visibility(points, self.nodes, tangent.T)

    def covers(self, point: np.ndarray) -> bool:
        return bool(self._inside.covers(Point(point)))

    def paths_from(
        self, sources: np.ndarray, targets: np.ndarray, chains: bool = True
    ) -> tuple[np.ndarray, list[list[np.ndarray]]]:
        """Distances ``(len(sources), len(targets))`` and the points each path bends at
        (``(k, 2)`` arrays, ends excluded)."""
        sources = np.atleast_2d(np.asarray(sources, float))
        targets = np.atleast_2d(np.asarray(targets, float))
        n = len(self.nodes)
        ns, nt = len(sources), len(targets)
        size = n + ns + nt
        dense = np.full((size, size), np.inf)
        dense[:n, :n] = self._graph
        to_nodes_s = self._to_nodes(sources)
        to_nodes_t = self._to_nodes(targets)
        dense[n : n + ns, :n] = to_nodes_s
        dense[:n, n : n + ns] = to_nodes_s.T
        dense[n + ns :, :n] = to_nodes_t
        dense[:n, n + ns :] = to_nodes_t.T
        direct = self._visibility(sources, targets)
        dense[n : n + ns, n + ns :] = direct
        dense[n + ns :, n : n + ns] = direct.T
        np.fill_diagonal(dense, np.inf)
        finite = np.isfinite(dense)
        # here: scipy is most of sprayplan's import time, and only fields with obstacles need it
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import dijkstra

        graph = csr_matrix((dense[finite], np.nonzero(finite)), shape=dense.shape)
        distances, predecessors = dijkstra(
            graph, directed=False, indices=np.arange(n, n + ns), return_predecessors=True
        )
        if not chains:
            return distances[:, n + ns :], []
        points = np.vstack([self.nodes, sources, targets])
        found = []
        for i in range(ns):
            row = []
            for j in range(nt):
                node, via = predecessors[i, n + ns + j], []
                while node >= 0 and node != n + i:
                    via.append(node)
                    node = predecessors[i, node]
                row.append(points[via[::-1]].reshape(-1, 2))
            found.append(row)
        return distances[:, n + ns :], found

    def path(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The shortest path from ``a`` to ``b`` inside the region, ``(k, 2)`` with both ends;
        raises ``ValueError`` when none exists (different pieces of the region)."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        if self.sees(a, b)[0]:
            return np.array([a, b])
        distances, chains = self.paths_from(a, b)
        if not np.isfinite(distances[0, 0]):
            raise ValueError("no path inside the region joins these points")
        return np.vstack([a, chains[0][0], b])

    def distances(self, sources: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Shortest-path distances (m) between point sets (inf where disconnected)."""
        return self.paths_from(sources, targets, chains=False)[0]
