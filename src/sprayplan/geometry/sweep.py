"""Flight lines: parallel chords of a convex polygon (ENU metres, radians).

A sweep frame puts the line direction on the ``u`` axis and measures line offsets along
``v`` (``u`` rotated +90 degrees). Lines are chords of the polygon at given offsets; each
chord knows which ring edge its ends lie on, so routes can walk the boundary between them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .polyline import cyclic_next
from .ragged import owners_and_places


@dataclass(frozen=True)
class SweepFrame:
    """Frame with origin ``origin`` (m) and line direction ``angle`` (rad, from east, CCW)."""

    origin: tuple[float, float]
    angle: float

    @property
    def axes(self) -> np.ndarray:
        c, s = math.cos(self.angle), math.sin(self.angle)
        return np.array([[c, s], [-s, c]])

    def to_frame(self, xy: np.ndarray) -> np.ndarray:
        """ENU ``(..., 2)`` to frame ``(u, v)``."""
        return (np.asarray(xy, float) - self.origin) @ self.axes.T

    def from_frame(self, uv: np.ndarray) -> np.ndarray:
        """Frame ``(u, v)`` to ENU ``(..., 2)``."""
        return np.asarray(uv, float) @ self.axes + self.origin


def edge_frame(ring: np.ndarray, edge: int) -> SweepFrame:
    """Frame whose ``u`` axis runs along ``edge`` of a counter-clockwise ring, so that the
    polygon lies at ``v >= 0``."""
    a = ring[edge]
    b = ring[(edge + 1) % len(ring)]
    return SweepFrame((float(a[0]), float(a[1])), math.atan2(b[1] - a[1], b[0] - a[0]))


@dataclass(frozen=True)
class Chords:
    """Chords of a polygon at offsets ``v`` in a frame: ``u_lo < u_hi`` ends, and the ring
    edge each end lies on (``-1`` where the offset misses the polygon)."""

    frame: SweepFrame
    v: np.ndarray
    u_lo: np.ndarray
    u_hi: np.ndarray
    edge_lo: np.ndarray
    edge_hi: np.ndarray

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """ENU ends ``(L, 2)`` at ``u_lo`` and at ``u_hi``."""
        lo = self.frame.from_frame(np.column_stack([self.u_lo, self.v]))
        hi = self.frame.from_frame(np.column_stack([self.u_hi, self.v]))
        return lo, hi

    @property
    def lengths(self) -> np.ndarray:
        return self.u_hi - self.u_lo


def _crossings(uv: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, ...]:
    """Where each line ``v = offsets[k]`` crosses a convex ring given in its own frame,
    ``uv`` ``(K, n, 2)`` (or ``(1, n, 2)``, one frame for all): the lowest and highest ``u``
    and the edges they lie on (``-1`` where the line misses the ring)."""
    a = uv
    b = np.concatenate((uv[:, 1:], uv[:, :1]), axis=1)
    dv = b[..., 1] - a[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (offsets[:, None] - a[..., 1]) / dv
    hit = (dv != 0) & (t >= 0.0) & (t <= 1.0)
    u = a[..., 0] + t * (b[..., 0] - a[..., 0])
    u_lo_all = np.where(hit, u, np.inf)
    u_hi_all = np.where(hit, u, -np.inf)
    edge_lo = np.argmin(u_lo_all, axis=1)
    edge_hi = np.argmax(u_hi_all, axis=1)
    rows = np.arange(len(offsets))
    missed = ~hit.any(axis=1)
    return (
        u_lo_all[rows, edge_lo],
        u_hi_all[rows, edge_hi],
        np.where(missed, -1, edge_lo),
        np.where(missed, -1, edge_hi),
    )


def chords(ring: np.ndarray, frame: SweepFrame, offsets: np.ndarray) -> Chords:
    """Intersect the lines ``v = offsets`` with a convex ``ring``, vectorised over edges."""
    offsets = np.asarray(offsets, float)
    return Chords(frame, offsets, *_crossings(frame.to_frame(ring)[None], offsets))


def spaced_offsets(width: float, spacing: float) -> np.ndarray:
    """Offsets ``spacing/2 + k spacing`` below ``width``: the rotating calipers path
    planner's placement (first line half a spacing in from the edge)."""
    if width <= 0:
        return np.empty(0)
    count = max(0, math.ceil((width - spacing / 2.0) / spacing - 1e-12))
    return spacing / 2.0 + spacing * np.arange(count)


def even_counts(span: np.ndarray, max_spacing: float) -> np.ndarray:
    """The fewest strips of width ``<= max_spacing`` that tile each ``span`` (m), at least one."""
    return np.maximum(1, np.ceil(np.asarray(span, float) / max_spacing - 1e-9)).astype(int)


def even_offsets(lo: float, hi: float, max_spacing: float) -> np.ndarray:
    """The fewest offsets whose strips of width ``<= max_spacing`` tile ``[lo, hi]``,
    spread evenly: strip ``k`` is centred at ``lo + (k + 1/2) (hi - lo) / n``."""
    span = hi - lo
    if span <= 0:
        return np.array([(lo + hi) / 2.0])
    count = int(even_counts(span, max_spacing))
    return lo + (np.arange(count) + 0.5) * (span / count)


def side_chains(uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the two boundary chains of a convex counter-clockwise ring between its
    lowest and highest ``v``, each listed upwards (ascending ``v``): the high-``u`` chain
    (walked counter-clockwise) and the low-``u`` chain (walked clockwise)."""
    n = len(uv)
    v = uv[:, 1]
    tol = 1e-9 * max(float(np.ptp(uv, axis=0).max()), 1.0)
    lowest = np.flatnonzero(v <= v.min() + tol)
    highest = np.flatnonzero(v >= v.max() - tol)

    def run_end(members: np.ndarray) -> tuple[int, int]:
        """First and last index of a cyclic run of ring indices, in ring order."""
        member = np.zeros(n, bool)
        member[members] = True
        first = next(k for k in members if not member[(k - 1) % n])
        last = next(k for k in members if not member[(k + 1) % n])
        return int(first), int(last)

    low_first, low_last = run_end(lowest)
    high_first, high_last = run_end(highest)
    hi_chain = [(low_last + k) % n for k in range((high_first - low_last) % n + 1)]
    lo_down = [(high_last + k) % n for k in range((low_first - high_last) % n + 1)]
    return np.array(hi_chain), np.array(lo_down[::-1])


def _chain_ends(ring: np.ndarray, uv: np.ndarray, chain: np.ndarray, offsets: np.ndarray):
    """Where the lines ``v = offsets`` cross a chain of ring vertices listed upwards
    (ascending ``v`` in the frame ``uv``): each crossing's segment (its lower vertex's place in
    the chain) and point (ENU)."""
    height = uv[chain, 1]
    segment = (np.searchsorted(height, offsets, side="right") - 1).clip(0, len(chain) - 2)
    below, above = height[segment], height[segment + 1]
    rise = above - below
    t = ((offsets - below) / np.where(rise > 0, rise, 1.0)).clip(0.0, 1.0)
    a, b = ring[chain[segment]], ring[chain[segment + 1]]
    return segment, a + t[:, None] * (b - a)


def frontier_body(
    ring: np.ndarray, frame: SweepFrame, offsets: np.ndarray, first_forward: bool
) -> np.ndarray:
    """Back-and-forth polyline over a convex ``ring``: chords at ascending ``offsets``,
    flown alternately (the first from its low-``u`` end when ``first_forward``), each joined
    to the next along the boundary on the side where it ends. ENU ``(M, 2)``; a chord end on
    a vertex repeats it (a step of no length).

    Chord ends are found on the ring's two monotone side chains, so the body costs
    ``O(L log n)`` for ``L`` lines over ``n`` vertices."""
    count = len(offsets)
    if count == 0:
        return np.empty((0, 2))
    uv = frame.to_frame(ring)
    hi_chain, lo_chain = side_chains(uv)
    hi_segment, hi = _chain_ends(ring, uv, hi_chain, offsets)
    lo_segment, lo = _chain_ends(ring, uv, lo_chain, offsets)
    forward = (np.arange(count) % 2 == 0) == first_forward  # line flown from its low-u end
    # after line k the join walks up the chain on the side where the line ends, through the
    # chain's vertices above line k's crossing up to line k + 1's (the high-u chain runs
    # counter-clockwise round the ring, the low-u chain clockwise)
    turns = forward[:-1]
    n = len(ring)
    return _joined_lines(
        ring,
        lo,
        hi,
        forward,
        np.where(turns, hi_chain[0] + hi_segment[:-1] + 1, lo_chain[0] - lo_segment[:-1] - 1) % n,
        np.where(turns, 1, -1),
        np.maximum(np.where(turns, hi_segment[1:] - hi_segment[:-1], lo_segment[1:] - lo_segment[:-1]), 0),
    )


def _joined_lines(ring, lo, hi, forward, join_start, join_step, passed) -> np.ndarray:
    """Lines ``lo[k] - hi[k]`` flown in order (from ``lo`` where ``forward``), line ``k``
    joined to the next through ring vertices ``join_start[k] + j join_step[k]`` (mod ``n``)
    for ``j < passed[k]``. ENU ``(M, 2)``."""
    count = len(lo)
    line, place = owners_and_places(2 + np.append(passed, 0))
    vertex = (np.append(join_start, 0)[line] + np.append(join_step, 0)[line] * (place - 2)) % len(ring)
    index = np.where(place == 0, line, np.where(place == 1, count + line, 2 * count + vertex))
    entries, exits = np.where(forward[:, None], lo, hi), np.where(forward[:, None], hi, lo)
    return np.concatenate([entries, exits, ring])[index]


def _covering_spans(uv: np.ndarray, offsets: np.ndarray, spacing: np.ndarray, radius: float):
    """Shortest segments on the lines ``v = offsets[k]`` whose swept disc of ``radius``
    covers a convex ring within each line's strip ``|v - offset| <= spacing[k] / 2``
    (``spacing <= 2 radius``), each line in its own frame: the ring is ``uv`` ``(K, n, 2)``
    in line ``k``'s frame (or ``(1, n, 2)``, one frame for all). Returns the ends ``u0 <=
    u1``.

    A point ``q`` of the strip is covered by the segment ``[u0, u1]`` on ``v = c`` when
    ``u0 - h <= u_q <= u1 + h`` with ``h = sqrt(r^2 - (v_q - c)^2)``. The bound
    ``u_q - h(v_q)`` is convex over the clipped (convex) polygon, so its extremes are at
    the clipped polygon's vertices: the ring's vertices in the strip and the strip edges'
    chord ends.
    """
    v = uv[..., 1]
    v_min, v_max = v.min(axis=1), v.max(axis=1)
    half = spacing / 2.0
    low = np.minimum(np.maximum(offsets - half, v_min), v_max)
    high = np.minimum(np.maximum(offsets + half, v_min), v_max)
    count = len(offsets)
    both = uv if len(uv) == 1 else np.concatenate([uv, uv])
    u_lo, u_hi, _, _ = _crossings(both, np.concatenate([low, high]))
    u_cand = [u_lo[:count], u_hi[:count], u_lo[count:], u_hi[count:]]
    v_cand = [low, low, high, high]
    inside = (v >= low[:, None]) & (v <= high[:, None])
    # columns: the four chord ends, then every vertex (masked outside its strip)
    u_all = np.concatenate([np.column_stack(u_cand), np.broadcast_to(uv[..., 0], inside.shape)], axis=1)
    v_all = np.concatenate([np.column_stack(v_cand), np.broadcast_to(v, inside.shape)], axis=1)
    valid = np.concatenate([np.ones((count, 4), bool), inside], axis=1)
    reach = np.sqrt(np.maximum(radius * radius - (v_all - offsets[:, None]) ** 2, 0.0))
    u1 = np.where(valid, u_all - reach, -np.inf).max(axis=1)
    u0 = np.where(valid, u_all + reach, np.inf).min(axis=1)
    # where u0 > u1 a single point covers the strip: every centre in [u1, u0] does, so the
    # whole interval is returned as the segment (it keeps the sprayer moving)
    return np.minimum(u0, u1), np.maximum(u0, u1)


SPAN_BATCH = 1_000_000
"""Most line-by-vertex entries :func:`even_covering_lines` holds at once (about 8 MB per array)."""


def even_covering_lines(
    ring: np.ndarray,
    angles: np.ndarray,
    radius: float,
    max_spacing: float | None = None,
    cover: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For each direction ``angles[a]`` (rad), the fewest lines at a spacing of at most
    ``max_spacing`` (default ``2 radius``, the widest a disc of ``radius`` covers) spread
    evenly across the convex ``ring`` (as :func:`even_offsets`), each cut to the shortest
    segment whose swept disc covers its strip of the convex ``cover`` (default ``ring``:
    what the lines must wet, where they are placed over a wider ring), each
    cut to the shortest segment whose swept disc covers its strip: their ends at low and high
    ``u`` (ENU, ``(T, 2)`` each, direction after direction), the number of lines per
    direction and the spacing (m) per direction."""
    angles = np.asarray(angles, float)
    c, s = np.cos(angles), np.sin(angles)
    axes = np.stack([np.column_stack([c, s]), np.column_stack([-s, c])], axis=1)  # (A, 2, 2)
    uv = np.asarray(ring, float) @ axes.transpose(0, 2, 1)  # (A, n, 2): each SweepFrame's to_frame
    v_min, v_max = uv[..., 1].min(axis=1), uv[..., 1].max(axis=1)
    if cover is not None:
        uv = np.asarray(cover, float) @ axes.transpose(0, 2, 1)
    span = v_max - v_min
    counts = even_counts(span, 2.0 * radius if max_spacing is None else max_spacing)
    spacing = span / counts  # offsets as even_offsets places them, for every direction
    direction, k = owners_and_places(counts)
    offsets = v_min[direction] + (k + 0.5) * spacing[direction]
    u0, u1 = np.empty(len(offsets)), np.empty(len(offsets))
    rows_at_once = max(1, SPAN_BATCH // max(uv.shape[1], 1))
    for first in range(0, len(offsets), rows_at_once):
        part = slice(first, first + rows_at_once)
        u0[part], u1[part] = _covering_spans(
            uv[direction[part]], offsets[part], spacing[direction[part]], radius
        )
    c, s = c[direction], s[direction]
    lo = np.column_stack([u0 * c - offsets * s, u0 * s + offsets * c])
    hi = np.column_stack([u1 * c - offsets * s, u1 * s + offsets * c])
    return lo, hi, counts, spacing


@dataclass(frozen=True)
class FrontierSweeps:
    """Every rotating-calipers sweep of a convex ring at once (see :func:`frontier_sweeps`):
    one row per edge and first-line direction, with what a route's cost needs and nothing
    more. Points are ENU metres; positions ``*_s`` are arc lengths on the ring."""

    edge: np.ndarray  # (C,) edge the lines are parallel to
    first_forward: np.ndarray  # (C,) bool
    lines: np.ndarray  # (C,)
    first: np.ndarray  # (C, 2) the body's first point
    second: np.ndarray  # (C, 2) its second
    penultimate: np.ndarray  # (C, 2)
    last: np.ndarray  # (C, 2)
    first_s: np.ndarray  # (C,)
    last_s: np.ndarray  # (C,)
    length: np.ndarray  # (C,) m
    turning: np.ndarray  # (C,) rad, total heading change along the body
    exact: np.ndarray  # (C,) bool: False where a chord is too short for the closed forms
    first_line: np.ndarray  # (C,) the row's first line in the per-line arrays below
    line_lo: np.ndarray  # (T, 2) every line's low-u end, edge after edge, line after line
    line_hi: np.ndarray  # (T, 2) its high-u end
    lo_vertex: np.ndarray  # (T,) ring index starting the segment its low-u end lies on
    hi_vertex: np.ndarray  # (T,) likewise for the high-u end


def sweep_body(ring: np.ndarray, sweeps: FrontierSweeps, row: int) -> np.ndarray:
    """The back-and-forth body of row ``row`` of ``sweeps`` over their convex ``ring``,
    from the chord ends the sweeps found (as :func:`frontier_body` flies it). ENU ``(M, 2)``."""
    n = len(ring)
    lines = slice(int(sweeps.first_line[row]), int(sweeps.first_line[row] + sweeps.lines[row]))
    lo_vertex, hi_vertex = sweeps.lo_vertex[lines], sweeps.hi_vertex[lines]
    forward = (np.arange(int(sweeps.lines[row])) % 2 == 0) == bool(sweeps.first_forward[row])
    # the high-u chain rises counter-clockwise from the edge, the low-u chain clockwise
    turns = forward[:-1]
    return _joined_lines(
        ring,
        sweeps.line_lo[lines],
        sweeps.line_hi[lines],
        forward,
        np.where(turns, hi_vertex[:-1] + 1, lo_vertex[:-1]) % n,
        np.where(turns, 1, -1),
        np.where(turns, hi_vertex[1:] - hi_vertex[:-1], lo_vertex[:-1] - lo_vertex[1:]) % n,
    )


def _chain_crossings(ring, base, normal, start, count, level):
    """Vectorised bisection along ring chains: for chain ``j`` (vertices ``start[j] + m``,
    ``m = 0..count[j]``, heights ``normal[j] . (x - base[j])`` rising) the segment where the
    height passes ``level[j]``: the index of its first vertex and the crossing point."""
    n = len(ring)
    x, y = ring[:, 0], ring[:, 1]
    nx, ny = normal[:, 0], normal[:, 1]
    bx, by = base[:, 0], base[:, 1]

    def height(m):
        vertex = (start + m) % n
        return nx * (x[vertex] - bx) + ny * (y[vertex] - by)

    lo = np.zeros(len(start), int)
    hi = np.asarray(count, int).copy()
    for _ in range(int(hi.max(initial=1)).bit_length()):  # halves every gap hi - lo down to 1
        mid = (lo + hi) // 2
        below = height(mid) < level
        lo = np.where(below, mid, lo)  # a closed gap (hi - lo <= 1) has mid == lo: stays
        hi = np.where(below | (mid == lo), hi, mid)
    a, b = (start + lo) % n, (start + hi) % n
    ha, hb = height(lo), height(hi)
    rise = hb - ha
    t = np.divide(level - ha, rise, out=np.zeros_like(rise), where=rise != 0).clip(0.0, 1.0)
    return a, ring[a] + t[:, None] * (ring[b] - ring[a])


def frontier_sweeps(ring: np.ndarray, radius: float) -> FrontierSweeps:
    """The rotating calipers path planner's sweeps of a convex counter-clockwise ``ring``
    (the paper's: lines parallel to each edge at ``r, 3r, ...`` up to its antipodal vertex,
    joined along the frontier, the first flown from either end), summarised in closed
    form: chord ends by bisection along the two monotone chains between each edge and its
    antipode, join lengths as arc lengths, and the heading change of a body with ``L``
    lines ``pi (L - 1)`` (each join turns the vehicle round, always the same way on a convex
    chain). O(n log n) for all ``n`` edges together; :func:`frontier_body` builds the
    winner."""
    from .calipers import edge_antipodes

    ring = np.asarray(ring, float)
    n = len(ring)
    following = cyclic_next(ring)
    direction = following - ring
    direction /= np.hypot(direction[:, 0], direction[:, 1])[:, None]
    normal = np.column_stack([-direction[:, 1], direction[:, 0]])
    apex = edge_antipodes(ring)
    width = np.einsum("ij,ij->i", normal, ring[apex] - ring)
    spacing = 2.0 * radius
    counts = np.where(width > 0, np.maximum(0, np.ceil((width - spacing / 2.0) / spacing - 1e-12)), 0)
    counts = counts.astype(int)  # as spaced_offsets: lines at s/2, 3s/2, ... below the width
    swept = np.flatnonzero(counts)
    if len(swept) == 0:
        points, numbers = np.empty((0, 2)), np.empty(0)
        nothing = np.empty(0, int)
        return FrontierSweeps(
            *(nothing,) * 3,
            *(points,) * 4,
            *(numbers,) * 4,
            np.empty(0, bool),
            nothing,
            points,
            points,
            nothing,
            nothing,
        )
    edge, k = owners_and_places(counts)
    starts = np.cumsum(counts) - counts
    level = spacing / 2.0 + spacing * k
    # the high-u chain runs from the edge's end up to the apex, the low-u chain down from it
    # (its heights fall: negated, both chains are searched in one pass)
    rows = len(edge)
    segments, points = _chain_crossings(
        ring,
        np.concatenate([ring[edge], ring[edge]]),
        np.concatenate([normal[edge], -normal[edge]]),
        np.concatenate([edge + 1, apex[edge]]),
        np.concatenate([(apex[edge] - edge - 1) % n, (edge - apex[edge]) % n]),
        np.concatenate([level, -level]),
    )
    hi_seg, lo_seg = segments[:rows], segments[rows:]
    hi_point, lo_point = points[:rows], points[rows:]
    cumulative = np.concatenate([[0.0], np.cumsum(np.hypot(*(following - ring).T))])
    perimeter = float(cumulative[-1])
    hi_s = cumulative[hi_seg] + np.hypot(*(hi_point - ring[hi_seg]).T)
    lo_s = cumulative[lo_seg] + np.hypot(*(lo_point - ring[lo_seg]).T)
    chord = np.hypot(*(hi_point - lo_point).T)
    more = k < counts[edge] - 1  # a join follows this line
    up = np.where(more, (cyclic_next(hi_s) - hi_s) % perimeter, 0.0)  # along the high-u chain
    down = np.where(more, (lo_s - cyclic_next(lo_s)) % perimeter, 0.0)
    first, last = starts[swept], starts[swept] + counts[swept] - 1
    chords = np.bincount(edge, chord, minlength=n)[swept]
    exact = np.minimum.reduceat(chord, first) > 1e-6
    even = k % 2 == 0
    joins = [np.bincount(edge, np.where(even == ff, up, down), minlength=n)[swept] for ff in (True, False)]
    # rows: every swept edge with its first line flown forwards (from its low-u end), then
    # backwards; ends picked from the pool [low-u ends, high-u ends] of every line
    first_forward = np.arange(2 * len(swept)) % 2 == 0
    row_first, row_last = np.repeat(first, 2), np.repeat(last, 2)
    ends_hi = even[row_last] == first_forward  # the last line is flown towards its high-u end
    total = len(edge)
    ends = np.column_stack(
        [
            row_first + total * ~first_forward,
            row_first + total * first_forward,
            row_last + total * ~ends_hi,
            row_last + total * ends_hi,
        ]
    )
    body_first, body_second, body_penultimate, body_last = np.concatenate([lo_point, hi_point])[ends.T]
    positions = np.concatenate([lo_s, hi_s])
    lines = np.repeat(counts[swept], 2)
    return FrontierSweeps(
        np.repeat(swept, 2),
        first_forward,
        lines,
        body_first,
        body_second,
        body_penultimate,
        body_last,
        positions[ends[:, 0]],
        positions[ends[:, 3]],
        np.repeat(chords, 2) + np.column_stack(joins).ravel(),
        math.pi * (lines - 1),
        np.repeat(exact, 2),
        row_first,
        lo_point,
        hi_point,
        lo_seg,
        hi_seg,
    )
