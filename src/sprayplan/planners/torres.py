"""Baseline: Torres et al. (2016), back-and-forth over the whole field.

Their direction rule: flight lines parallel to the edge across which the polygon is
thinnest (its minimum width, found by rotating calipers), which minimises the number of
lines and turns. Their spacing is a camera's: footprint width times one minus the side
overlap, here ``2 r (1 - overlap)`` with ``overlap`` 0 by default; the first line lies half
a spacing inside the edge and the last half a spacing inside the far side. Like a camera
survey, each line is long enough for its footprint strip to cover the polygon's whole
extent within that strip, so line ends overshoot the boundary where the field widens, and
consecutive lines are joined by straight legs. Of the four ways to fly the lines, the
shortest (with the legs from the start and to the end) is kept. The sprayer runs from the
first line to the last.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..geometry.calipers import min_width_edge
from ..geometry.polyline import PathBuilder
from ..geometry.sweep import chords, edge_frame
from .base import PlanRequest, Route, register
from .common import by_length, cheapest, passes, sweep_variants


def strip_extents(vertices: np.ndarray, frame, offsets: np.ndarray, spacing: float, width: float):
    """``u`` extent of the polygon within each strip ``|v - offset| <= spacing / 2``."""
    uv = frame.to_frame(vertices)
    lo = np.clip(offsets - spacing / 2.0, 0.0, width)
    hi = np.clip(offsets + spacing / 2.0, 0.0, width)
    low_edge = chords(vertices, frame, lo)
    high_edge = chords(vertices, frame, hi)
    inside = (uv[None, :, 1] >= lo[:, None]) & (uv[None, :, 1] <= hi[:, None])
    u_vertices_min = np.where(inside, uv[None, :, 0], np.inf).min(axis=1)
    u_vertices_max = np.where(inside, uv[None, :, 0], -np.inf).max(axis=1)
    u_lo = np.minimum.reduce([low_edge.u_lo, high_edge.u_lo, u_vertices_min])
    u_hi = np.maximum.reduce([low_edge.u_hi, high_edge.u_hi, u_vertices_max])
    return u_lo, u_hi


@register("torres", convex_only=True, options=("overlap",))
def plan_torres(request: PlanRequest) -> Route:
    overlap = float(request.options.get("overlap", 0.0))
    if not 0.0 <= overlap < 1.0:
        raise InputError(f"side overlap must be in [0, 1), got {overlap!r}")
    spacing = 2.0 * request.radius * (1.0 - overlap)
    vertices = request.field.vertices
    edge, width = min_width_edge(vertices)
    frame = edge_frame(vertices, edge)
    count = max(1, math.ceil(width / spacing - 1e-9))
    inset = min(spacing / 2.0, width / 2.0)
    offsets = np.clip(spacing / 2.0 + spacing * np.arange(count), inset, width - inset)
    u_lo, u_hi = strip_extents(vertices, frame, offsets, spacing, width)
    lo = frame.from_frame(np.column_stack([u_lo, offsets]))
    hi = frame.from_frame(np.column_stack([u_hi, offsets]))

    def candidates():
        for reverse, first_forward in sweep_variants():
            lines = passes(lo, hi, reverse, first_forward)
            path = PathBuilder(request.start)
            path.extend(lines[0].entry, spray=False)
            for line in lines:
                path.extend(line.entry, spray=True)
                path.extend(line.exit, spray=True)
            path.extend(request.end, spray=False)
            yield path.build()

    points, spray = cheapest(candidates(), by_length)
    return Route(points, spray, (), {"lines": count, "direction_edge": edge, "spacing": spacing})
