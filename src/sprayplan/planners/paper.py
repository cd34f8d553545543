"""The seed paper's planner (Vazquez-Carmona et al., Algorithm 1), kept faithful.

1. line spacing ``delta = 2 r``;
2. ``M' = erode(M, r)``;
3. rotating calipers path planner over ``M'``: for every edge and its antipodal vertex,
   lines parallel to the edge at ``delta/2 + k delta`` (the original RCPP placement),
   flown back and forth from either side and starting at either end, consecutive lines
   joined along the frontier of ``M'``; every candidate is costed in time (distance /
   speed + heading change / yaw rate) including the legs from the start and to the end;
4. before the end point, a closed tour of the vertices of ``M'`` from the last line's
   end, in the cheaper direction.

Everything from the first line to the end of the tour is sprayed; the legs from the
take-off point and to the landing point are flown with the sprayer off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.polyline import PathBuilder, cyclic_next, cyclic_previous, dedupe, path_length, turns_between
from ..geometry.ring import Ring
from ..geometry.sweep import FrontierSweeps, frontier_sweeps, sweep_body
from ..vehicle.flight import turn_cost
from .base import PlanRequest, Route, register


def closed_tour(ring: Ring, s: float, ccw: bool) -> np.ndarray:
    """Once round the ring from arc length ``s`` back to it: ``(n + 2, 2)`` (a vertex at
    ``s`` repeats the start: a step of no length)."""
    return ring.loops(np.array([s]), ccw)[0]


def _assemble(start, body, tour, end) -> tuple[np.ndarray, np.ndarray]:
    path = PathBuilder(start)
    path.extend(body[:1], spray=False)
    path.extend(body[1:], spray=True)
    path.extend(tour, spray=True)
    path.extend(end, spray=False)
    return path.build()


def _body(vertices: np.ndarray, sweeps: FrontierSweeps, row: int, reverse: bool) -> np.ndarray:
    """The sweep body of row ``row`` of ``sweeps``, flown backwards when ``reverse``."""
    body = dedupe(sweep_body(vertices, sweeps, row))
    return body[::-1] if reverse else body


def tour_only(ring: Ring, start: np.ndarray) -> np.ndarray:
    """The body of a field thinner than half a line spacing across every edge: the point
    of the frontier nearest the start, from which the closing tour covers everything."""
    return ring.nearest(start)[1].reshape(1, 2)


@dataclass(frozen=True)
class _Candidates:
    """The ``8 n`` candidate routes of the paper's planner, flattened: sweep row, reversed,
    tour direction; their ends, and the tour's first and last vertex."""

    row: np.ndarray
    reverse: np.ndarray
    ccw: np.ndarray
    head: np.ndarray  # first point of the body
    second: np.ndarray
    before_foot: np.ndarray  # the body's point before its end
    foot: np.ndarray  # its end, where the closing tour starts and ends
    foot_s: np.ndarray  # the end's arc length on the ring
    tour_first: np.ndarray
    tour_last: np.ndarray
    tour_turning: np.ndarray
    length: np.ndarray  # body length
    turning: np.ndarray  # body heading change


def _candidates(ring: Ring, sweeps) -> _Candidates:
    n = len(ring.vertices)
    vertices = ring.vertices
    before = vertices - cyclic_previous(vertices)
    after = cyclic_next(vertices) - vertices
    exterior = turns_between(before, after)
    tol = 1e-9 * max(ring.perimeter, 1.0)
    place = np.arange(4 * len(sweeps.edge))
    row, reverse, ccw = place // 4, place % 4 >= 2, place % 2 == 0

    def pick(forwards: np.ndarray, backwards: np.ndarray) -> np.ndarray:
        """Per candidate: ``forwards`` of its row, or ``backwards`` where it is reversed."""
        return np.repeat(np.concatenate([forwards, backwards], axis=1).reshape(-1, 2), 2, axis=0)

    head, second = pick(sweeps.first, sweeps.last), pick(sweeps.second, sweeps.penultimate)
    before_foot, foot = pick(sweeps.penultimate, sweeps.second), pick(sweeps.last, sweeps.first)
    foot_s = np.where(reverse, sweeps.first_s[row], sweeps.last_s[row]) % ring.perimeter
    segment = ring.edge_at(foot_s)
    at_start = foot_s - ring.cumulative[segment] <= tol
    at_end = ring.cumulative[segment + 1] - foot_s <= tol
    first = np.where(ccw, segment + 1 + at_end, segment - at_start) % n
    last = np.where(ccw, segment - at_start, segment + 1 + at_end) % n
    skipped = np.where(at_start, exterior[segment], np.where(at_end, exterior[(segment + 1) % n], 0.0))
    return _Candidates(
        row,
        reverse,
        ccw,
        head,
        second,
        before_foot,
        foot,
        foot_s,
        vertices[first],
        vertices[last],
        2.0 * np.pi - skipped,
        sweeps.length[row],
        sweeps.turning[row],
    )


class ShortestFrontierRoute:
    """The shortest of the paper's candidate routes from ``s`` to ``e`` (m) over the convex
    ring ``vertices``: no route the paper's planner can choose is shorter. Its ``length``
    (m) is known in closed form before :meth:`build` makes it (waypoints, spray flags)."""

    def __init__(self, vertices: np.ndarray, radius: float, s: np.ndarray, e: np.ndarray) -> None:
        self._ring = ring = Ring(vertices)
        self._args = (vertices, s, e)
        self._sweeps = sweeps = frontier_sweeps(vertices, radius)
        self._built: tuple[np.ndarray, np.ndarray] | None = None
        if len(sweeps.edge):
            # every sweep flown forwards or backwards (the tour's direction adds nothing)
            head = np.stack([sweeps.first, sweeps.last], axis=1).reshape(-1, 2)
            foot = np.stack([sweeps.last, sweeps.first], axis=1).reshape(-1, 2)
            body = np.repeat(sweeps.length, 2)
            lengths = np.hypot(*(head - s).T) + body + ring.perimeter + np.hypot(*(foot - e).T)
            best = int(np.argmin(lengths))
            self._row, self._reverse = best // 2, bool(best % 2)
            if sweeps.exact.all():
                self.length = float(lengths[best])
                return
        # no line, or a chord too short for the closed forms: measure the route
        self.length = path_length(self.build()[0])

    def build(self) -> tuple[np.ndarray, np.ndarray]:
        if self._built is None:
            vertices, s, e = self._args
            ring, sweeps = self._ring, self._sweeps
            if len(sweeps.edge) == 0:
                body = tour_only(ring, s)
                self._built = _assemble(s, body, closed_tour(ring, ring.nearest(s)[0], True), e)
            else:
                row, reverse = self._row, self._reverse
                foot_s = (sweeps.first_s if reverse else sweeps.last_s)[row] % ring.perimeter
                body = _body(vertices, sweeps, row, reverse)
                self._built = _assemble(s, body, closed_tour(ring, foot_s, True), e)
        return self._built


@register("paper", convex_only=True)
def plan_paper(request: PlanRequest) -> Route:
    """Algorithm 1 of the seed paper over the convex field of ``request``: every candidate
    costed by the paper's cost (distance / speed + heading change / yaw rate), in closed
    form from :func:`~sprayplan.geometry.sweep.frontier_sweeps`; only the cheapest is built."""
    radius = request.radius
    speed, yaw_rate = request.vehicle.speed, request.vehicle.yaw_rate
    vertices = request.field.eroded_ring(radius)
    ring = Ring(vertices)
    s, e = request.start, request.end

    def cost(points: np.ndarray) -> float:
        return turn_cost(points, speed, yaw_rate)

    sweeps = frontier_sweeps(vertices, radius)
    notes: tuple[str, ...] = ()
    if len(sweeps.edge) == 0:
        body = tour_only(ring, s)
        tours = [closed_tour(ring, ring.nearest(s)[0], ccw) for ccw in (True, False)]
        tour = min(tours, key=lambda t: cost(np.vstack([s, t, e])))
        notes = ("eroded field narrower than half a line spacing: covered by the frontier tour",)
        edge = -1
    else:
        c = _candidates(ring, sweeps)
        total = (
            np.hypot(*(c.head - s).T) / speed
            + turns_between(c.head - s, c.second - c.head) / yaw_rate
            + c.length / speed
            + c.turning / yaw_rate
            + turns_between(c.foot - c.before_foot, c.tour_first - c.foot) / yaw_rate
            + ring.perimeter / speed
            + c.tour_turning / yaw_rate
            + np.hypot(*(c.foot - e).T) / speed
            + turns_between(c.foot - c.tour_last, e - c.foot) / yaw_rate
        )
        inexact = ~sweeps.exact[c.row]
        for k in np.flatnonzero(inexact):  # a chord too short for the closed forms: build it
            b = _body(vertices, sweeps, int(c.row[k]), bool(c.reverse[k]))
            tour = closed_tour(ring, c.foot_s[k], bool(c.ccw[k]))
            total[k] = cost(np.vstack([s, b, tour, e]))
        k = int(np.argmin(total))
        edge = int(sweeps.edge[c.row[k]])
        body = _body(vertices, sweeps, int(c.row[k]), bool(c.reverse[k]))
        tour = closed_tour(ring, c.foot_s[k], bool(c.ccw[k]))
    points, spray = _assemble(s, body, tour, e)
    return Route(points, spray, notes, {"direction_edge": edge, "eroded_vertices": len(vertices)})
