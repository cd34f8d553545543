"""Fewer, longer legs for the polygonal arcs of a path (ENU metres, radians).

An eroded region's boundary rounds every reflex corner and every obstacle corner with an
arc of the footprint radius, drawn as many short chords (16 per quarter circle). An
autopilot flies each leg as its own speed profile from rest to rest (ArduCopter's
S-curves), so a chain of 25 cm legs is crawled at a fraction of the cruise speed. Such a
chain is replaced by the polygon of a few of its legs' lines, each new vertex where two
kept lines cross: the new path lies outside the arc, on the side away from its centre (the
obstacle or the field's corner), so it stays inside the region the arc bounds, and no
point of it is further than ``tolerance`` from the old chain. Every new leg is checked to
lie in the region allowed for it: one for sprayed legs (where the footprint stays on its
target) and one for the others (where the vehicle may fly).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from .coverage import flag_runs

ARC_TURN_MAX = math.radians(30.0)
"""A vertex turning by more than this is a corner, not part of an arc."""
ARC_TURN_MIN = math.radians(0.05)
"""A vertex turning by less than this goes straight on (a vertex of a straight stretch)."""
LOOK_AHEAD = 8
"""Later legs first tested from a kept leg (doubled while all pass): the same new legs as
testing all at once, for a fraction of the tests (a kept leg reaches four on average)."""


def _turns(points: np.ndarray) -> np.ndarray:
    """Signed heading change (rad) at each interior vertex (counter-clockwise positive)."""
    a = points[1:-1] - points[:-2]
    b = points[2:] - points[1:-1]
    return np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1])


def _arc_runs(
    points: np.ndarray, spray: np.ndarray, altitudes: np.ndarray, short: float
) -> list[tuple[int, int]]:
    """``(first, last)`` interior vertex indices of every chain of gentle turns the same
    way whose legs (those round each of its vertices) are short, share one spray flag and
    stay at one altitude."""
    turns = _turns(points)
    lengths = np.hypot(*np.diff(points, axis=0).T)
    # vertex k (1..n-2) joins legs k - 1 and k; consecutive arc vertices share a leg, so
    # along a run of them the spray flag and the altitude stay one: only the turn's sign
    # can end a run besides a vertex that is no arc vertex
    arc = (
        (np.abs(turns) > ARC_TURN_MIN)
        & (np.abs(turns) <= ARC_TURN_MAX)
        & (np.minimum(lengths[:-1], lengths[1:]) <= short)
        & (spray[:-1] == spray[1:])
        & (altitudes[:-2] == altitudes[1:-1])
        & (altitudes[1:-1] == altitudes[2:])
    )
    return [(first + 1, end) for first, end in flag_runs(arc, np.sign(turns))]


def _cross(p: np.ndarray, u: np.ndarray, q: np.ndarray, w: np.ndarray) -> np.ndarray | None:
    """Where the line through ``p`` along ``u`` meets the one through ``q`` along ``w``."""
    det = u[0] * w[1] - u[1] * w[0]
    if abs(det) < 1e-12:
        return None
    t = ((q[0] - p[0]) * w[1] - (q[1] - p[1]) * w[0]) / det
    return p + t * u


def _simplified_run(points: np.ndarray, first: int, last: int, tolerance: float, allowed, chain) -> list:
    """New vertices for the arc chain of interior vertices ``first..last``: from each kept
    leg, the furthest later leg whose line crosses it within ``tolerance`` of ``chain``
    with the new leg inside ``allowed``, every leg between passing the same tests."""
    legs = np.arange(first - 1, last + 1)  # leg i runs from vertex i to i + 1
    starts, directions = points[legs], points[legs + 1] - points[legs]
    vertices = []
    i = 0
    previous = points[first - 1]
    while i < len(legs) - 1:
        p, u = starts[i], directions[i]
        # the later legs a few at a time, more while all pass: a kept leg reaches a few legs on
        ahead = LOOK_AHEAD
        while True:
            q, w = starts[i + 1 : i + 1 + ahead], directions[i + 1 : i + 1 + ahead]
            det = u[0] * w[:, 1] - u[1] * w[:, 0]
            crossing = np.abs(det) >= 1e-12
            with np.errstate(divide="ignore", invalid="ignore"):
                t = ((q[:, 0] - p[0]) * w[:, 1] - (q[:, 1] - p[1]) * w[:, 0]) / det
                crosses = p + t[:, None] * u  # parallel legs' rows are not used
            near = np.zeros(len(q), bool)
            near[crossing] = shapely.distance(shapely.points(crosses[crossing]), chain) <= tolerance
            if not near.all() or i + 1 + ahead >= len(legs):
                break
            ahead *= 2
        reach = int(np.argmin(near)) if not near.all() else len(near)  # the tests hold up to here
        if allowed is not None and reach:
            inside = shapely.covers(
                allowed,
                shapely.linestrings(np.stack([np.broadcast_to(previous, (reach, 2)), crosses[:reach]], 1)),
            )
            reach = int(np.argmin(inside)) if not inside.all() else reach
        if reach:
            j, cross = i + reach, crosses[reach - 1]
        else:  # consecutive legs meet at their shared vertex: always acceptable
            j, cross = i + 1, points[legs[i] + 1]
        vertices.append(cross)
        previous = cross
        i = j
    end = points[last + 1]
    if allowed is not None and not shapely.covers(allowed, shapely.linestrings([previous, end])):
        return [points[k] for k in range(first, last + 1)]  # keep the chain as it was
    return vertices


def simplify_arcs(
    points: np.ndarray,
    spray: np.ndarray,
    altitudes: np.ndarray,
    tolerance: float,
    allowed_spraying: BaseGeometry | None = None,
    allowed_flying: BaseGeometry | None = None,
    short: float = 1.0,
    known: dict | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The path with each chain of short legs (at most ``short`` metres) turning gently
    the same way replaced by fewer legs outside it, within ``tolerance`` metres of it, inside
    ``allowed_spraying`` where it sprays and ``allowed_flying`` where it does not (see the
    module's text). Returns waypoints, spray flags and altitudes.

    ``known`` keeps each chain's new vertices for later calls with the same tolerance and
    regions (candidate routes of one field fly the same arcs round its rings)."""
    points = np.asarray(points, float)
    spray = np.asarray(spray, bool)
    altitudes = np.asarray(altitudes, float)
    if len(points) < 4 or tolerance <= 0:
        return points, spray, altitudes
    runs = _arc_runs(points, spray, altitudes, short)
    if not runs:
        return points, spray, altitudes
    for region in (allowed_spraying, allowed_flying):
        if region is not None:
            shapely.prepare(region)
    out_points, out_spray, out_alt = [points[0]], [], [altitudes[0]]
    cursor = 0  # last vertex copied
    for first, last in runs:
        for k in range(cursor + 1, first):
            out_points.append(points[k])
            out_spray.append(spray[k - 1])
            out_alt.append(altitudes[k])
        flag, level = spray[first - 1], altitudes[first]
        key = (bool(flag), points[first - 1 : last + 2].tobytes())
        new = None if known is None else known.get(key)
        if new is None:
            chain = shapely.linestrings(points[first - 1 : last + 2])
            allowed = allowed_spraying if flag else allowed_flying
            new = _simplified_run(points, first, last, tolerance, allowed, chain)
            if known is not None:
                known[key] = new
        for vertex in new:
            out_points.append(vertex)
            out_spray.append(flag)
            out_alt.append(level)
        cursor = last
    for k in range(cursor + 1, len(points)):
        out_points.append(points[k])
        out_spray.append(spray[k - 1])
        out_alt.append(altitudes[k])
    return np.array(out_points), np.array(out_spray, bool), np.array(out_alt)


def _distance_to_chain(point: np.ndarray, chain: np.ndarray) -> float:
    """Distance (m) from ``point`` to the polyline ``chain`` ``(K, 2)``."""
    if len(chain) == 1:
        return float(np.hypot(*(point - chain[0])))
    a, b = chain[:-1], chain[1:]
    d = b - a
    length2 = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", point - a, d) / np.maximum(length2, 1e-300), 0.0, 1.0)
    return float(np.hypot(*(a + t[:, None] * d - point).T).min())


def coarse_ring(ring: np.ndarray, tolerance: float) -> np.ndarray:
    """A closed ring ``(N, 2)`` (its region on the left, the first vertex not repeated) with
    each arc that bends away from the region (a run of right turns of at most
    :data:`ARC_TURN_MAX` each) replaced by fewer vertices, each where the lines of two of
    the arc's edges cross, at most ``tolerance`` metres from the arc. The new vertices lie
    on the region's side of the arc (away from its centre: the obstacle or the corner it
    rounds), so that a path bending at them round the arc runs along edge lines inside the
    region; the vertices away from such arcs are kept."""
    ring = np.asarray(ring, float)
    n = len(ring)
    if n < 4 or tolerance <= 0:
        return ring
    edges = np.roll(ring, -1, axis=0) - ring  # edge k runs from vertex k to k + 1
    before = np.roll(edges, 1, axis=0)
    turns = np.arctan2(
        before[:, 0] * edges[:, 1] - before[:, 1] * edges[:, 0], np.einsum("ij,ij->i", before, edges)
    )
    arc = (turns < -ARC_TURN_MIN) & (turns >= -ARC_TURN_MAX)
    if not arc.any():
        return ring

    def run_vertices(lines: list[int]) -> list[np.ndarray]:
        """Vertices between the kept lines among edges ``lines`` (indices mod n), the first
        and last always kept."""
        found, cur = [], 0
        while cur < len(lines) - 1:
            best, vertex = cur + 1, ring[(lines[cur] + 1) % n]  # consecutive edges meet at a vertex
            for b in range(cur + 2, len(lines)):
                p, q = lines[cur] % n, lines[b] % n
                cross = _cross(ring[p], edges[p], ring[q], edges[q])
                chain = ring[[(k % n) for k in range(lines[cur] + 1, lines[b] + 1)]]
                if cross is None or _distance_to_chain(cross, chain) > tolerance:
                    break
                best, vertex = b, cross
            found.append(vertex)
            cur = best
        return found

    if arc.all():  # the whole ring is one arc (a round obstacle)
        return np.array(run_vertices(list(range(n + 1))))
    shift = int(np.flatnonzero(~arc)[0])
    order = [(shift + k) % n for k in range(n)]
    out, k = [], 0
    while k < n:
        vertex = order[k]
        if not arc[vertex]:
            out.append(ring[vertex])
            k += 1
            continue
        last = k
        while last + 1 < n and arc[order[last + 1]]:
            last += 1
        first_edge = order[k] - 1  # the edge into the run's first vertex
        out.extend(run_vertices(list(range(first_edge, first_edge + (last - k) + 2))))
        k = last + 1
    return np.array(out)
