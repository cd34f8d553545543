"""Boustrophedon decomposition: a region (polygon with holes, ENU metres) split into cells
that every line of one direction crosses in a single interval (monotone cells), so that
back-and-forth lines cover each cell without leaving it.

The region is cut into slabs between consecutive offsets ``v`` (measured across the line
direction) of its boundary's local extremes in ``v``; inside a slab the boundary neither
turns back nor begins, so each connected piece of the slab is monotone. Pieces of
neighbouring slabs that share a stretch of their common line are adjacent; two adjacent
pieces belong to one cell when each is the other's only neighbour on that side. Where the
region splits or merges (at an obstacle, in a notch) a piece has two neighbours and a new
cell begins: Choset's critical points, found without classifying vertices, so horizontal
edges and touching vertices need no special cases.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon, box
from shapely.geometry.base import BaseGeometry

from .region import polygons_of
from .sweep import SweepFrame

MONOTONE_TOLERANCE = 1e-6
"""Relative size (of the polygon's extent) below which a dent does not break monotonicity."""


@dataclass(frozen=True)
class _Piece:
    slab: int
    polygon: Polygon
    bottom: tuple[float, float]  # u-interval on the slab's lower line
    top: tuple[float, float]


def _interval(uv: np.ndarray, level: float, tolerance: float) -> tuple[float, float]:
    on = np.abs(uv[:, 1] - level) <= tolerance
    if not on.any():
        return (math.nan, math.nan)
    return float(uv[on, 0].min()), float(uv[on, 0].max())


def _critical_levels(uv_region: BaseGeometry, tolerance: float) -> np.ndarray:
    """The offsets ``v`` (sorted) of the boundary's local extremes in ``v``: a vertex, or a
    run of vertices at one offset, whose neighbours on both sides lie above it, or both
    below. Only there does a line of constant ``v`` change how many times it crosses the
    region, so between two such offsets every piece of the region is monotone."""
    levels = []
    for polygon in polygons_of(uv_region):
        for ring in (polygon.exterior, *polygon.interiors):
            v = np.asarray(ring.coords)[:-1, 1]
            changes = np.abs(np.roll(v, -1) - v) > tolerance  # edge k -> k + 1 leaves the offset
            if not changes.any():
                levels.append(v[:1])
                continue
            runs = v[changes]  # one offset per run of vertices at one offset, in ring order
            before, after = np.roll(runs, 1), np.roll(runs, -1)
            extreme = ((before > runs) & (after > runs)) | ((before < runs) & (after < runs))
            levels.append(runs[extreme])
    return np.unique(np.concatenate(levels))


def _pieces(region: BaseGeometry, frame: SweepFrame) -> tuple[list[_Piece], float]:
    """The region in the frame, cut into slabs between the offsets of its critical
    vertices (:func:`_critical_levels`)."""
    uv_region = shapely.transform(region, frame.to_frame)
    coords = shapely.get_coordinates(uv_region)
    scale = max(float(np.ptp(coords, axis=0).max()), 1.0)
    tolerance = 1e-9 * scale
    levels = _critical_levels(uv_region, 100.0 * tolerance)
    levels = levels[np.concatenate([[True], np.diff(levels) > 100.0 * tolerance])]
    u_lo, u_hi = float(coords[:, 0].min()) - 1.0, float(coords[:, 0].max()) + 1.0
    slabs = [box(u_lo, a, u_hi, b) for a, b in zip(levels[:-1], levels[1:], strict=True)]
    cut = shapely.intersection(uv_region, slabs)
    pieces = []
    for k, part in enumerate(cut):
        for polygon in polygons_of(part):
            if polygon.area <= tolerance * scale:
                continue
            uv = shapely.get_coordinates(polygon)
            pieces.append(
                _Piece(
                    k,
                    polygon,
                    _interval(uv, levels[k], 1e3 * tolerance),
                    _interval(uv, levels[k + 1], 1e3 * tolerance),
                )
            )
    return pieces, tolerance


def _overlap(a: tuple[float, float], b: tuple[float, float], tolerance: float) -> bool:
    return min(a[1], b[1]) - max(a[0], b[0]) > 10.0 * tolerance


def monotone_cells(region: BaseGeometry, angle: float) -> list[Polygon]:
    """Cells of ``region`` monotone across lines of direction ``angle`` (rad, from east),
    in ENU metres, ordered by their lowest offset."""
    if region.is_empty:
        return []
    frame = SweepFrame((0.0, 0.0), angle)
    pieces, tolerance = _pieces(region, frame)
    by_slab: dict[int, list[int]] = defaultdict(list)
    for index, piece in enumerate(pieces):
        by_slab[piece.slab].append(index)
    up: dict[int, list[int]] = defaultdict(list)
    down: dict[int, list[int]] = defaultdict(list)
    for index, piece in enumerate(pieces):
        for other in by_slab.get(piece.slab + 1, []):
            if _overlap(piece.top, pieces[other].bottom, tolerance):
                up[index].append(other)
                down[other].append(index)
    parent = list(range(len(pieces)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for index in range(len(pieces)):
        if len(up[index]) == 1 and len(down[up[index][0]]) == 1:
            parent[root(up[index][0])] = root(index)
    groups: dict[int, list[int]] = defaultdict(list)
    for index in range(len(pieces)):
        groups[root(index)].append(index)
    cells = []
    for members in sorted(groups.values(), key=lambda m: min(pieces[i].slab for i in m)):
        union = shapely.union_all([pieces[i].polygon for i in members])
        # slivers between pieces that GEOS did not node exactly are closed by a tiny buffer
        merged = polygons_of(union)
        if len(merged) > 1:
            merged = polygons_of(shapely.buffer(shapely.buffer(union, 1e2 * tolerance), -1e2 * tolerance))
        cells.extend(shapely.transform(p, frame.from_frame) for p in merged)
    return cells


def is_monotone(polygon: BaseGeometry, angle: float) -> bool:
    """Whether every line of direction ``angle`` crosses ``polygon`` in one interval
    (:func:`monotone_directions` for one direction)."""
    return bool(monotone_directions(polygon, [angle])[0])


def monotone_directions(polygon: BaseGeometry, angles: list[float]) -> np.ndarray:
    """For each direction of ``angles`` (rad, from east), whether every line of that
    direction crosses ``polygon`` in one interval: ``(A,)`` booleans.

    True exactly for one polygon without holes whose boundary has no reflex local extreme
    in the offset ``v``: a vertex, or a run of vertices at one offset, with both neighbours
    on the same side where the interior lies on both sides too. O(n) per direction, all
    directions in one pass."""
    parts = polygons_of(polygon)
    if len(parts) != 1 or parts[0].interiors:
        return np.zeros(len(angles), bool)
    ring = np.asarray(shapely.orient_polygons(parts[0]).exterior.coords)[:-1]
    uv = np.stack([SweepFrame((0.0, 0.0), angle).to_frame(ring) for angle in angles])  # (A, n, 2)
    # overlays leave micrometre wiggles where slabs were joined; they are not real dents
    tolerance = MONOTONE_TOLERANCE * np.maximum(np.ptp(uv, axis=1).max(axis=1), 1.0)
    v = uv[..., 1]
    n = v.shape[1]
    after_vertex = np.roll(np.arange(n), -1)
    level = np.abs(v[:, after_vertex] - v) <= tolerance[:, None]  # edge k -> k+1 runs along a line
    # runs of vertices joined by level edges: each ends where a non-level edge leaves it and
    # starts after the non-level edge before that one (cyclically: the ring read twice)
    places = np.where(np.tile(~level, 2), np.arange(2 * n), -1)
    last_leaving = np.maximum.accumulate(places, axis=1)
    rows, ends = np.nonzero(~level)
    starts = (last_leaving[rows, ends + n - 1] + 1) % n
    before, after = v[rows, (starts - 1) % n], v[rows, (ends + 1) % n]
    here, tol = v[rows, starts], tolerance[rows]
    dip = (before > here + tol) & (after > here + tol)  # lowest point of a dip
    peak = (before < here - tol) & (after < here - tol)  # top of a peak
    single = starts == ends
    a = uv[rows, starts] - uv[rows, (starts - 1) % n]
    b = uv[rows, (starts + 1) % n] - uv[rows, starts]
    reflex = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] < 0
    du = uv[rows, ends, 0] - uv[rows, starts, 0]
    bad = (dip | peak) & np.where(single, reflex, np.where(dip, du < 0, du > 0))
    return np.bincount(rows[bad], minlength=len(angles)) == 0
