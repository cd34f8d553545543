"""Shortest paths that stay inside a region (polygon with holes, metres).

The shortest path between two points of a polygonal region bends only at the region's
reflex vertices, so it is found on the visibility graph over those vertices (plus the two
end points): an edge joins every pair that sees each other inside the region. Visibility
is tested with shapely on a region grown by a hair (``TOLERANCE``), so paths may run along
the boundary.

An eroded region's reflex vertices are the many short chords of its arcs (round every
obstacle and every reflex corner of the field). With a ``tolerance``, each such arc is
represented by a few vertices on its outer side instead
(:func:`~sprayplan.geometry.arcs.coarse_ring`), at most ``tolerance`` from it: a path
round the arc is then at most a few times ``tolerance`` longer, and it is still checked
against the region itself. The graph's shortest distances between all its vertices are
found once (Dijkstra, ``scipy.sparse.csgraph``); a query then only needs which vertices
its two ends see, which is kept per point.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

from .arcs import coarse_ring

TOLERANCE = 1e-7
TANGENT_SLACK = 1e-7
"""A leg counts as tangent at a node when the product of the sines of its angles to the
node's two edges is at least minus this (rounding puts points on an edge a few 1e-10 m off)."""


def _coarse(region: BaseGeometry, tolerance: float) -> list[list[np.ndarray]]:
    """Each polygon's rings (exterior counter-clockwise, holes clockwise, first vertex not
    repeated) with their arcs coarsened within ``tolerance``."""
    polygons = []
    for polygon in getattr(region, "geoms", [region]):
        polygon = shapely.orient_polygons(polygon)
        polygons.append(
            [
                coarse_ring(np.asarray(r.coords)[:-1], tolerance)
                for r in [polygon.exterior, *polygon.interiors]
            ]
        )
    return polygons


def _reflex_vertices(rings: list[list[np.ndarray]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices where the region's interior angle exceeds 180 degrees, with their ring
    neighbours before and after."""
    found = []
    for polygon in rings:
        for xy in polygon:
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
    # as sines, so that a point on a node's edge counts as tangent whatever the field's size;
    # a leg let through wrongly costs only a visibility test
    scale = np.hypot(d[..., 0], d[..., 1]) ** 2 * np.hypot(*p.T).T * np.hypot(*q.T).T
    return side_p * side_q >= -TANGENT_SLACK * scale


def _min_plus(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``c[i, j] = min_k a[i, k] + b[k, j]`` and the ``k`` reaching it (``k = 0`` where
    ``a[i]`` has no finite entry). A point sees few nodes, so each row's sum runs over its
    finite entries only."""
    rows, cols = a.shape[0], b.shape[1]
    best = np.full((rows, cols), np.inf)
    via = np.zeros((rows, cols), int)
    columns = np.arange(cols)
    for i, row in enumerate(a):
        k = np.flatnonzero(np.isfinite(row))
        if len(k):
            block = row[k, None] + b[k]
            step = np.argmin(block, axis=0)
            via[i], best[i] = k[step], block[step, columns]
    return best, via


class ShortestPaths:
    """Shortest paths inside ``region`` between arbitrary points of it, bending at its
    reflex vertices (its arcs represented within ``tolerance`` metres; see the module's
    text)."""

    def __init__(self, region: BaseGeometry, tolerance: float = 0.0) -> None:
        self.region = region
        self._inside = shapely.buffer(region, TOLERANCE, quad_segs=1)
        shapely.prepare(self._inside)
        self._edge = shapely.boundary(self._inside)
        shapely.prepare(self._edge)
        rings = _coarse(region, tolerance)
        self.nodes, self._before, self._after = _reflex_vertices(rings)
        # a point between an arc and its coarse vertices may need a leg that is not tangent,
        # or a step onto the coarse ring first (it may see no node past the arc's bulge)
        coarse = shapely.union_all(
            [shapely.make_valid(Polygon(r[0], r[1:])) for r in rings if len(r[0]) >= 3]
        )
        self._on_coarse = shapely.buffer(coarse, TOLERANCE, quad_segs=1)
        shapely.prepare(self._on_coarse)
        self._coarse_edge = shapely.boundary(coarse)
        # a point's step onto the coarse ring, and the nodes it is the shorter way to
        self._steps: dict[tuple[float, float], tuple[np.ndarray, np.ndarray]] = {}
        self._rows: dict[tuple[float, float], np.ndarray] = {}
        self._between: tuple[np.ndarray, np.ndarray] | None = None
        self._paths: dict[tuple[bytes, bytes], np.ndarray] = {}

    def sees(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Whether each segment ``a[i] -> b[i]`` lies inside the region."""
        a = np.atleast_2d(a)
        b = np.atleast_2d(b)
        lines = shapely.linestrings(np.stack([a, b], axis=1))
        same = np.all(np.abs(a - b) <= 1e-8 + 1e-5 * np.abs(b), axis=1)  # as numpy's isclose
        # a segment from a point of the region that meets none of its boundary lies inside:
        # GEOS finds that in the boundary's segment index several times faster than covers
        start_inside = shapely.intersects_xy(self._inside, a[:, 0], a[:, 1])
        return same | (start_inside & ~shapely.intersects(self._edge, lines))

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

    def _graph(self) -> tuple[np.ndarray, np.ndarray]:
        """Shortest distances between the nodes and the predecessor of each on its path."""
        if self._between is None:
            n = len(self.nodes)
            tangent = _tangent_at(self.nodes, self._before, self._after, self.nodes)
            dense = self._visibility(self.nodes, self.nodes, tangent & tangent.T)
            np.fill_diagonal(dense, np.inf)
            finite = np.isfinite(dense)
            # here: scipy is most of sprayplan's import time, and only fields with obstacles need it
            from scipy.sparse import csr_matrix
            from scipy.sparse.csgraph import dijkstra

            graph = csr_matrix((dense[finite], np.nonzero(finite)), shape=(n, n))
            distances, predecessors = dijkstra(graph, directed=False, return_predecessors=True)
            self._between = (distances, predecessors)
        return self._between

    def _seen(self, points: np.ndarray) -> np.ndarray:
        """``(len(points), nodes)``: length of the straight leg from each point to each node
        it sees (inf where it does not), kept per point."""
        rows = np.empty((len(points), len(self.nodes)))
        missing = []
        for k, point in enumerate(points):
            row = self._rows.get((float(point[0]), float(point[1])))
            if row is None:
                missing.append(k)
            else:
                rows[k] = row
        if missing:
            fresh = points[missing]
            useful = _tangent_at(self.nodes, self._before, self._after, fresh).T
            # a point of the coarse region, its boundary included, needs only tangent legs
            pocket = ~shapely.intersects_xy(self._on_coarse, fresh[:, 0], fresh[:, 1])
            useful[pocket] = True
            found = self._visibility(fresh, self.nodes, useful)
            if pocket.any() and len(self.nodes):
                found[pocket] = self._through_step(
                    fresh[pocket], found[pocket], [missing[k] for k in np.flatnonzero(pocket)], points
                )
            for k, row in zip(missing, found, strict=True):
                rows[k] = row
                self._rows[(float(points[k][0]), float(points[k][1]))] = row
        return rows

    def _through_step(self, pocket: np.ndarray, direct: np.ndarray, which: list[int], points) -> np.ndarray:
        """Rows of points between an arc and its coarse vertices, each also by way of its
        nearest point on the coarse ring (within the tolerance of it), which sees the
        coarse vertices either side; the step is kept where it is the shorter way."""
        steps = shapely.get_coordinates(shapely.shortest_line(self._coarse_edge, shapely.points(pocket)))[
            0::2
        ]
        reach = np.hypot(*(pocket - steps).T)
        onward = self._visibility(
            steps, self.nodes, _tangent_at(self.nodes, self._before, self._after, steps).T
        )
        usable = self.sees(pocket, steps)
        onward[~usable] = np.inf
        via = reach[:, None] + onward
        better = via < direct  # only where the step is usable: elsewhere ``via`` is inf
        for k, step, mask, ok in zip(which, steps, better, usable, strict=True):
            if ok and not np.array_equal(step, points[k]):
                self._steps[(float(points[k][0]), float(points[k][1]))] = (step, mask)
        return np.where(better, via, direct)

    def _stepping(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each point's step onto the coarse ring (the point itself where it takes none)
        and whether it takes one (after :meth:`_seen` has seen the points)."""
        steps = points.copy()
        stepping = np.zeros(len(points), bool)
        for k, point in enumerate(points):
            found = self._steps.get((float(point[0]), float(point[1])))
            if found is not None:
                steps[k], stepping[k] = found[0], True
        return steps, stepping

    @staticmethod
    def _stepped(a, b, qa, qb, stepping) -> np.ndarray:
        """Length (m) from ``a`` over its step ``qa``, straight to ``b``'s step ``qb`` and
        on to ``b`` (inf where neither end steps)."""
        length = np.hypot(*(a - qa).T) + np.hypot(*(qa - qb).T) + np.hypot(*(qb - b).T)
        return np.where(stepping, length, np.inf)

    def _step(self, point: np.ndarray, node: int) -> np.ndarray:
        """The step onto the coarse ring that ``point``'s way to ``node`` takes, ``(0, 2)``
        or ``(1, 2)``."""
        found = self._steps.get((float(point[0]), float(point[1])))
        return found[0][None] if found is not None and found[1][node] else np.empty((0, 2))

    def covers(self, point: np.ndarray) -> bool:
        return bool(self._inside.covers(Point(point)))

    def _to_end_nodes(self, sources: np.ndarray, targets: np.ndarray):
        """The ways from each source through the nodes to each node some target sees:
        ``(seen_to, to_end, first, starts, ends)`` (the legs from each target to those end
        nodes, the distances to them, the first node of each way as an index into
        ``starts``, the start and end nodes), or None where no way through the nodes exists."""
        if len(self.nodes) == 0:
            return None
        seen_from, seen_to = self._seen(sources), self._seen(targets)
        # only the nodes some source (some target) sees can start (end) a way through them
        starts = np.flatnonzero(np.isfinite(seen_from).any(axis=0))
        ends = np.flatnonzero(np.isfinite(seen_to).any(axis=0))
        if not len(starts) or not len(ends):
            return None
        between, _ = self._graph()
        to_end, first = _min_plus(seen_from[:, starts], between[np.ix_(starts, ends)])  # source -> end node
        return seen_to[:, ends], to_end, first, starts, ends

    def _through_nodes(self, sources: np.ndarray, targets: np.ndarray):
        """Distances from each source to each target by way of the nodes, with the first
        and last node of each (-1 where no node path exists)."""
        found = self._to_end_nodes(sources, targets)
        if found is None:
            empty = np.full((len(sources), len(targets)), -1)
            return np.full((len(sources), len(targets)), np.inf), empty, empty
        seen_to, to_end, first, starts, ends = found
        # then end node -> target, by target: each sees few end nodes
        total, last = (m.T for m in _min_plus(seen_to, to_end.T))
        first_node = starts[np.take_along_axis(first, last, axis=1)]
        return total, first_node, ends[last]

    def _through_node_pairs(self, sources: np.ndarray, targets: np.ndarray):
        """:meth:`_through_nodes` from each source to its own target only: ``(n,)`` each."""
        count = len(sources)
        found = self._to_end_nodes(sources, targets)
        if found is None:
            return np.full(count, np.inf), np.full(count, -1), np.full(count, -1)
        seen_to, to_end, first, starts, ends = found
        via = seen_to + to_end
        last = np.argmin(via, axis=1)
        rows = np.arange(count)
        return via[rows, last], starts[first[rows, last]], ends[last]

    def pairwise(self, points: np.ndarray) -> np.ndarray:
        """Shortest-path distances (m) between every two of ``points`` (inf where
        disconnected); a straight leg is tested only once per pair, and only where it would
        be shorter than the way through the nodes."""
        points = np.atleast_2d(np.asarray(points, float))
        result = self._through_nodes(points, points)[0]
        i, j = np.triu_indices(len(points), 1)
        straight = np.hypot(*(points[i] - points[j]).T)
        shorter = straight < result[i, j]
        i, j, straight = i[shorter], j[shorter], straight[shorter]
        seen = self.sees(points[i], points[j])
        result[i[seen], j[seen]] = result[j[seen], i[seen]] = straight[seen]
        # a point by an arc may see past it from its step onto the coarse ring
        i, j = i[~seen], j[~seen]
        steps, stepping = self._stepping(points)
        qa, qb = steps[i], steps[j]
        stepped = self._stepped(points[i], points[j], qa, qb, stepping[i] | stepping[j])
        shorter = stepped < result[i, j]
        shorter[shorter] = self.sees(qa[shorter], qb[shorter])
        i, j = i[shorter], j[shorter]
        result[i, j] = result[j, i] = stepped[shorter]
        np.fill_diagonal(result, 0.0)
        return result

    def path(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The shortest path from ``a`` to ``b`` inside the region, ``(k, 2)`` with both ends
        (read-only: kept for the next query between the same points, either way); raises
        ``ValueError`` when none exists (different pieces of the region)."""
        (found,) = self.paths(np.atleast_2d(a), np.atleast_2d(b))
        if found is None:
            raise ValueError("no path inside the region joins these points")
        return found

    def paths(self, a: np.ndarray, b: np.ndarray) -> list[np.ndarray | None]:
        """:meth:`path` from each ``a[i]`` to ``b[i]`` (``(n, 2)`` each), None where no path
        joins them; the straight legs and the ways through the nodes of all pairs not kept
        yet are found together."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        keys = [(p.tobytes(), q.tobytes()) for p, q in zip(a, b, strict=True)]
        found: list[np.ndarray | None] = []
        missing = []
        for k, key in enumerate(keys):
            known = self._paths.get(key)
            if known is None:
                back = self._paths.get(key[::-1])
                if back is None:
                    missing.append(k)
                else:
                    known = back[::-1]
                    self._paths[key] = known
            found.append(known)
        if not missing:
            return found
        missing = np.array(missing)
        seen = self.sees(a[missing], b[missing])
        hidden = missing[~seen]
        for k in missing[seen]:
            found[k] = np.array([a[k], b[k]])
        if len(hidden):
            for k, path in zip(hidden, self._hidden_paths(a[hidden], b[hidden]), strict=True):
                found[k] = path
        for k in missing:
            if found[k] is not None:
                found[k].setflags(write=False)
                self._paths[keys[k]] = found[k]
        return found

    def _hidden_paths(self, a: np.ndarray, b: np.ndarray) -> list[np.ndarray | None]:
        """The shortest paths from each ``a[i]`` to ``b[i]``, which do not see each other:
        through the nodes, or over the ends' steps onto the coarse ring where shorter."""
        total, first, last = self._through_node_pairs(a, b)
        (qa, step_a), (qb, step_b) = self._stepping(a), self._stepping(b)
        stepped = self._stepped(a, b, qa, qb, step_a | step_b)
        over_steps = stepped < total
        over_steps[over_steps] = self.sees(qa[over_steps], qb[over_steps])
        found: list[np.ndarray | None] = []
        for k in range(len(a)):
            if over_steps[k]:
                ends = [(qa[k], a[k]), (qb[k], b[k])]
                found.append(np.array([a[k], *[q for q, end in ends if not np.array_equal(q, end)], b[k]]))
            elif not np.isfinite(total[k]):
                found.append(None)
            else:
                _, predecessors = self._graph()
                i, j = int(first[k]), int(last[k])
                via = [j]
                while via[-1] != i:
                    via.append(int(predecessors[i, via[-1]]))
                found.append(
                    np.vstack([a[k], self._step(a[k], i), self.nodes[via[::-1]], self._step(b[k], j), b[k]])
                )
        return found
